// Bindings of pretouch/perception: PCD files, tabletop segmentation and table shadows.
// Results are bound classes whose array properties are numpy copies; parameter classes
// take their defaults from a default-built C++ struct.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "arrays.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/common/errors.hpp"
#include "pretouch/perception/cloud_io.hpp"
#include "pretouch/perception/shadows.hpp"
#include "pretouch/perception/tabletop.hpp"

namespace py = pybind11;
using namespace pretouch::perception;
using pretouch::InputError;
using pretouch::bindings::as_double_array;
using pretouch::bindings::DoubleArray;
using pretouch::bindings::shape_of;

namespace {

py::array_t<double> rows3(const std::vector<double>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size() / 3), py::ssize_t{3}});
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

template <std::size_t N>
py::array_t<double> vec(const std::array<double, N>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(N));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<std::int64_t> index_array(const std::vector<std::size_t>& v) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(v.size()));
  std::transform(v.begin(), v.end(), out.mutable_data(), [](std::size_t i) { return static_cast<std::int64_t>(i); });
  return out;
}

// The cloud's layout: (H, W, 3) when organized, else (N, 3).
std::vector<py::ssize_t> layout(const Cloud& c, py::ssize_t last) {
  if (c.organized()) return {static_cast<py::ssize_t>(c.height), static_cast<py::ssize_t>(c.width), last};
  return {static_cast<py::ssize_t>(c.size()), last};
}

py::array_t<double> points_of(const Cloud& c) {
  py::array_t<double> out(layout(c, 3));
  std::copy(c.xyz.begin(), c.xyz.end(), out.mutable_data());
  return out;
}

py::object colors_of(const Cloud& c) {
  if (c.rgb.empty()) return py::none();
  py::array_t<std::uint8_t> out(layout(c, 3));
  std::copy(c.rgb.begin(), c.rgb.end(), out.mutable_data());
  return std::move(out);
}

// The shared converter raises std::invalid_argument; here bad input is an InputError.
DoubleArray numeric(const py::handle& obj, const char* name) {
  try {
    return as_double_array(obj, name);
  } catch (const InputError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
}

template <std::size_t N>
std::array<double, N> fixed(const py::handle& obj, const char* name) {
  DoubleArray a = numeric(obj, name);
  if (a.ndim() != 1 || a.shape(0) != static_cast<py::ssize_t>(N)) {
    std::ostringstream s;
    s << name << " must have shape (" << N << ",), got shape " << shape_of(a);
    throw InputError(s.str());
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = a.data()[i];
    pretouch::require_finite(name, out[i]);
  }
  return out;
}

// (N, 3) unorganized or (H, W, 3) organized; NaN marks a missing return.
Cloud cloud_from_array(const py::handle& obj, const char* name) {
  DoubleArray p = numeric(obj, name);
  Cloud cloud;
  if (p.ndim() == 2 && p.shape(1) == 3) {
    cloud.width = static_cast<std::size_t>(p.shape(0));
    cloud.height = 1;
  } else if (p.ndim() == 3 && p.shape(2) == 3) {
    cloud.height = static_cast<std::size_t>(p.shape(0));
    cloud.width = static_cast<std::size_t>(p.shape(1));
  } else {
    throw InputError(std::string(name) + " must have shape (N, 3) or (H, W, 3), got shape " + shape_of(p));
  }
  if (cloud.height > 1 && cloud.width == 0) cloud.height = 1;
  cloud.xyz.assign(p.data(), p.data() + p.size());
  return cloud;
}

Cloud cloud_arg(const py::handle& obj, const char* name) {
  if (py::isinstance<Cloud>(obj)) return obj.cast<Cloud>();
  return cloud_from_array(obj, name);
}

std::string params_repr(const TabletopParams& p) {
  std::ostringstream s;
  s << "TabletopParams(plane_voxel=" << p.plane_voxel << ", cluster_voxel=" << p.cluster_voxel
    << ", normal_k=" << p.normal_k << ", plane_distance=" << p.plane_distance << ", normal_weight=" << p.normal_weight
    << ", max_iterations=" << p.max_iterations << ", min_plane_inliers=" << p.min_plane_inliers
    << ", sor_mean_k=" << p.sor_mean_k << ", sor_std=" << p.sor_std << ", cluster_tolerance=" << p.cluster_tolerance
    << ", min_cluster_points=" << p.min_cluster_points << ", min_object_height=" << p.min_object_height
    << ", max_object_height=" << p.max_object_height << ", passthrough=" << (p.passthrough ? "True" : "False") << ")";
  return s.str();
}

}  // namespace

void pybind_perception(py::module_& m) {
  py::class_<Cloud>(m, "PCDCloud", "A cloud read from a PCD file: points, colours and the sensor pose.")
      .def_property_readonly("points", &points_of, "(N, 3) or organized (H, W, 3) float64 [m]; NaN = no return")
      .def_property_readonly("colors", &colors_of, "uint8 (r, g, b) in the points' layout, or None")
      .def_property_readonly("sensor_origin", [](const Cloud& c) { return vec(c.sensor_origin); },
                             "(3,) the VIEWPOINT translation [m]")
      .def_property_readonly("sensor_orientation", [](const Cloud& c) { return vec(c.sensor_orientation); },
                             "(4,) the VIEWPOINT rotation as a unit quaternion (w, x, y, z)")
      .def_readonly("width", &Cloud::width)
      .def_readonly("height", &Cloud::height)
      .def_property_readonly("organized", &Cloud::organized)
      .def("__len__", &Cloud::size)
      .def("__repr__", [](const Cloud& c) {
        std::ostringstream s;
        s << "PCDCloud(" << c.width << " x " << c.height << " points" << (c.rgb.empty() ? "" : ", rgb") << ")";
        return s.str();
      });

  m.def("read_pcd", [](const std::string& path) {
    py::gil_scoped_release nogil;
    return load_pcd(path);
  }, py::arg("path"));
  m.def(
      "parse_pcd",
      [](const py::bytes& data, const std::string& name) {
        std::string bytes = data;
        py::gil_scoped_release nogil;
        return parse_pcd(bytes, name);
      },
      py::arg("data"), py::arg("name") = "<memory>");
  m.def(
      "save_pcd",
      [](const std::string& path, const py::handle& points_obj, bool binary, const py::handle& colors,
         const py::handle& origin, const py::handle& orientation, bool compressed) {
        Cloud cloud = cloud_from_array(points_obj, "points");
        for (double v : cloud.xyz)
          if (std::isinf(v)) pretouch::fail_argument("points", "finite or NaN (no inf)", v);
        if (!colors.is_none()) {
          py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> c =
              py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(colors);
          if (!c || static_cast<std::size_t>(c.size()) != cloud.xyz.size() || c.shape(c.ndim() - 1) != 3)
            throw InputError("colors must be uint8 with the points' shape (one (r, g, b) per point)");
          cloud.rgb.assign(c.data(), c.data() + c.size());
        }
        if (!origin.is_none()) cloud.sensor_origin = fixed<3>(origin, "sensor_origin");
        if (!orientation.is_none()) cloud.sensor_orientation = fixed<4>(orientation, "sensor_orientation");
        py::gil_scoped_release nogil;
        save_pcd(path, cloud, binary, compressed);
      },
      py::arg("path"), py::arg("points"), py::arg("binary") = true, py::arg("colors") = py::none(),
      py::arg("sensor_origin") = py::none(), py::arg("sensor_orientation") = py::none(),
      py::arg("compressed") = false);

  const TabletopParams tp;
  py::class_<TabletopParams>(m, "TabletopParams", "Parameters of segment_tabletop (C++ defaults).")
      .def(py::init([](double plane_voxel, double cluster_voxel, int normal_k, double plane_distance,
                       double normal_weight, int max_iterations, int min_plane_inliers, int sor_mean_k, double sor_std,
                       double cluster_tolerance, int min_cluster_points, double min_object_height,
                       double max_object_height, bool passthrough, const py::handle& limits, double max_median_range) {
             TabletopParams p;
             p.plane_voxel = plane_voxel;
             p.cluster_voxel = cluster_voxel;
             p.normal_k = normal_k;
             p.plane_distance = plane_distance;
             p.normal_weight = normal_weight;
             p.max_iterations = max_iterations;
             p.min_plane_inliers = min_plane_inliers;
             p.sor_mean_k = sor_mean_k;
             p.sor_std = sor_std;
             p.cluster_tolerance = cluster_tolerance;
             p.min_cluster_points = min_cluster_points;
             p.min_object_height = min_object_height;
             p.max_object_height = max_object_height;
             p.passthrough = passthrough;
             if (!limits.is_none()) p.passthrough_limits = fixed<6>(limits, "passthrough_limits");
             p.max_median_range = max_median_range;
             p.validate();
             return p;
           }),
           py::kw_only(), py::arg("plane_voxel") = tp.plane_voxel, py::arg("cluster_voxel") = tp.cluster_voxel,
           py::arg("normal_k") = tp.normal_k, py::arg("plane_distance") = tp.plane_distance,
           py::arg("normal_weight") = tp.normal_weight, py::arg("max_iterations") = tp.max_iterations,
           py::arg("min_plane_inliers") = tp.min_plane_inliers, py::arg("sor_mean_k") = tp.sor_mean_k,
           py::arg("sor_std") = tp.sor_std, py::arg("cluster_tolerance") = tp.cluster_tolerance,
           py::arg("min_cluster_points") = tp.min_cluster_points, py::arg("min_object_height") = tp.min_object_height,
           py::arg("max_object_height") = tp.max_object_height, py::arg("passthrough") = tp.passthrough,
           py::arg("passthrough_limits") = py::none(), py::arg("max_median_range") = tp.max_median_range)
      .def_static("preset", &TabletopParams::preset, py::arg("name"))
      .def_readwrite("plane_voxel", &TabletopParams::plane_voxel)
      .def_readwrite("cluster_voxel", &TabletopParams::cluster_voxel)
      .def_readwrite("normal_k", &TabletopParams::normal_k)
      .def_readwrite("plane_distance", &TabletopParams::plane_distance)
      .def_readwrite("normal_weight", &TabletopParams::normal_weight)
      .def_readwrite("max_iterations", &TabletopParams::max_iterations)
      .def_readwrite("min_plane_inliers", &TabletopParams::min_plane_inliers)
      .def_readwrite("sor_mean_k", &TabletopParams::sor_mean_k)
      .def_readwrite("sor_std", &TabletopParams::sor_std)
      .def_readwrite("cluster_tolerance", &TabletopParams::cluster_tolerance)
      .def_readwrite("min_cluster_points", &TabletopParams::min_cluster_points)
      .def_readwrite("min_object_height", &TabletopParams::min_object_height)
      .def_readwrite("max_object_height", &TabletopParams::max_object_height)
      .def_readwrite("passthrough", &TabletopParams::passthrough)
      .def_property(
          "passthrough_limits", [](const TabletopParams& p) { return vec(p.passthrough_limits); },
          [](TabletopParams& p, const py::handle& v) { p.passthrough_limits = fixed<6>(v, "passthrough_limits"); },
          "(6,) x min, x max, y min, y max, z min, z max [m]")
      .def_readwrite("max_median_range", &TabletopParams::max_median_range)
      .def("__repr__", &params_repr);

  py::class_<TablePlane>(m, "TablePlane", "The table: plane, frame, hull and inliers (input indices).")
      .def_property_readonly("coefficients", [](const TablePlane& t) { return vec(t.coefficients); },
                             "(4,) a, b, c, d; (a, b, c) the unit normal toward the sensor")
      .def_property_readonly("origin", [](const TablePlane& t) { return vec(t.origin); })
      .def_property_readonly("axis_u", [](const TablePlane& t) { return vec(t.axis_u); })
      .def_property_readonly("axis_v", [](const TablePlane& t) { return vec(t.axis_v); })
      .def_property_readonly("normal", [](const TablePlane& t) { return vec(t.normal); })
      .def_property_readonly("extent", [](const TablePlane& t) { return vec(t.extent); },
                             "(4,) u min, u max, v min, v max of the table points [m]")
      .def_property_readonly("hull", [](const TablePlane& t) { return rows3(t.hull); }, "(K, 3) [m]")
      .def_property_readonly("inliers", [](const TablePlane& t) { return index_array(t.inliers); })
      .def_readonly("ransac_inliers", &TablePlane::ransac_inliers)
      .def(
          "height",
          [](const TablePlane& t, const py::handle& pts) {
            DoubleArray p = pretouch::bindings::points_arg(pts, "points", false);
            py::array_t<double> out(p.shape(0));
            for (py::ssize_t i = 0; i < p.shape(0); ++i) out.mutable_data()[i] = t.height(p.data() + 3 * i);
            return out;
          },
          py::arg("points"), "Signed distances above the plane [m] of (N, 3) points.");

  py::class_<ObjectCluster>(m, "ObjectCluster", "One object above the table.")
      .def_property_readonly("indices", [](const ObjectCluster& o) { return index_array(o.indices); })
      .def_property_readonly("points", [](const ObjectCluster& o) { return rows3(o.points); })
      .def_property_readonly("centroid", [](const ObjectCluster& o) { return vec(o.centroid); })
      .def_property_readonly("aabb_min", [](const ObjectCluster& o) { return vec(o.aabb_min); })
      .def_property_readonly("aabb_max", [](const ObjectCluster& o) { return vec(o.aabb_max); })
      .def_property_readonly("table_min", [](const ObjectCluster& o) { return vec(o.table_min); })
      .def_property_readonly("table_max", [](const ObjectCluster& o) { return vec(o.table_max); })
      .def_readonly("distance", &ObjectCluster::distance)
      .def("__len__", [](const ObjectCluster& o) { return o.indices.size(); });

  py::class_<TabletopResult>(m, "TabletopSegmentation", "What segment_tabletop found.")
      .def_readonly("has_table", &TabletopResult::has_table)
      .def_readonly("table", &TabletopResult::table)
      .def_readonly("objects", &TabletopResult::objects)
      .def_readonly("reason", &TabletopResult::reason)
      .def_property_readonly("sensor_origin", [](const TabletopResult& r) { return vec(r.sensor_origin); })
      .def_readonly("valid_points", &TabletopResult::valid_points)
      .def("__repr__", [](const TabletopResult& r) {
        std::ostringstream s;
        s << "TabletopSegmentation(has_table=" << (r.has_table ? "True" : "False") << ", objects=" << r.objects.size()
          << ", reason='" << r.reason << "')";
        return s.str();
      });

  m.def(
      "segment_tabletop",
      [](const py::handle& cloud_obj, const TabletopParams& params, const py::handle& origin, std::uint64_t seed) {
        const Cloud cloud = cloud_arg(cloud_obj, "cloud");
        const std::array<double, 3> o = origin.is_none() ? cloud.sensor_origin : fixed<3>(origin, "sensor_origin");
        py::gil_scoped_release nogil;
        return segment_tabletop(cloud, params, o, seed);
      },
      py::arg("cloud"), py::arg("params") = TabletopParams{}, py::arg("sensor_origin") = py::none(),
      py::arg("seed") = 0);
  // The reference path, for the equivalence tests and benchmarks/bench_segment.py:
  // segment_tabletop with PCL's EuclideanClusterExtraction instead of the grid.
  m.def(
      "_segment_tabletop_pcl_clustering",
      [](const py::handle& cloud_obj, const TabletopParams& params, const py::handle& origin, std::uint64_t seed) {
        const Cloud cloud = cloud_arg(cloud_obj, "cloud");
        const std::array<double, 3> o = origin.is_none() ? cloud.sensor_origin : fixed<3>(origin, "sensor_origin");
        py::gil_scoped_release nogil;
        return pretouch::perception::detail::segment_tabletop(cloud, params, o, seed,
                                                             pretouch::perception::detail::Clustering::pcl);
      },
      py::arg("cloud"), py::arg("params") = TabletopParams{}, py::arg("sensor_origin") = py::none(),
      py::arg("seed") = 0);

  const ShadowParams sp;
  py::class_<ShadowParams>(m, "ShadowParams", "Parameters of find_table_shadows (C++ defaults).")
      .def(py::init([](double resolution, double observed_radius, double cluster_tolerance, int min_cluster_points,
                       bool use_no_return_pixels, std::size_t max_grid_nodes) {
             ShadowParams p;
             p.resolution = resolution;
             p.observed_radius = observed_radius;
             p.cluster_tolerance = cluster_tolerance;
             p.min_cluster_points = min_cluster_points;
             p.use_no_return_pixels = use_no_return_pixels;
             p.max_grid_nodes = max_grid_nodes;
             p.validate();
             return p;
           }),
           py::kw_only(), py::arg("resolution") = sp.resolution, py::arg("observed_radius") = sp.observed_radius,
           py::arg("cluster_tolerance") = sp.cluster_tolerance, py::arg("min_cluster_points") = sp.min_cluster_points,
           py::arg("use_no_return_pixels") = sp.use_no_return_pixels, py::arg("max_grid_nodes") = sp.max_grid_nodes)
      .def_readwrite("resolution", &ShadowParams::resolution)
      .def_readwrite("observed_radius", &ShadowParams::observed_radius)
      .def_readwrite("cluster_tolerance", &ShadowParams::cluster_tolerance)
      .def_readwrite("min_cluster_points", &ShadowParams::min_cluster_points)
      .def_readwrite("use_no_return_pixels", &ShadowParams::use_no_return_pixels)
      .def_readwrite("max_grid_nodes", &ShadowParams::max_grid_nodes);

  py::class_<ShadowCluster>(m, "ShadowCluster", "One connected shadow on the table.")
      .def_property_readonly("indices", [](const ShadowCluster& c) { return index_array(c.indices); })
      .def_property_readonly("points", [](const ShadowCluster& c) { return rows3(c.points); })
      .def_property_readonly("centroid", [](const ShadowCluster& c) { return vec(c.centroid); })
      .def_property_readonly("extent", [](const ShadowCluster& c) { return vec(c.extent); })
      .def_readonly("no_return_nodes", &ShadowCluster::no_return_nodes)
      .def_readonly("nearest_object", &ShadowCluster::nearest_object)
      .def_readonly("object_distance", &ShadowCluster::object_distance)
      .def("__len__", [](const ShadowCluster& c) { return c.indices.size(); });

  py::class_<TableShadows>(m, "TableShadows", "What find_table_shadows found.")
      .def_property_readonly("points", [](const TableShadows& s) { return rows3(s.points); })
      .def_property_readonly("from_no_return", [](const TableShadows& s) {
        py::array_t<bool> out(static_cast<py::ssize_t>(s.from_no_return.size()));
        std::transform(s.from_no_return.begin(), s.from_no_return.end(), out.mutable_data(),
                       [](std::uint8_t v) { return v != 0; });
        return out;
      })
      .def_readonly("clusters", &TableShadows::clusters)
      .def_readonly("object_shadow", &TableShadows::object_shadow)
      .def_readonly("grid_nodes", &TableShadows::grid_nodes)
      .def_readonly("used_no_return_pixels", &TableShadows::used_no_return_pixels)
      .def_readonly("reason", &TableShadows::reason);

  m.def(
      "find_table_shadows",
      [](const py::handle& cloud_obj, const TabletopResult& seg, const ShadowParams& params) {
        const Cloud cloud = cloud_arg(cloud_obj, "cloud");
        py::gil_scoped_release nogil;
        return find_table_shadows(cloud, seg, params);
      },
      py::arg("cloud"), py::arg("segmentation"), py::arg("params") = ShadowParams{});
}
