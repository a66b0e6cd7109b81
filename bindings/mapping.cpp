// Bindings of pretouch/mapping: MapParams, the OctoMap-backed OccupancyMap and its result
// classes. Every default comes from a default-built MapParams.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "arrays.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/mapping/occupancy_map.hpp"

namespace py = pybind11;
using namespace pretouch::mapping;
using pretouch::bindings::as_double_array;
using pretouch::bindings::DoubleArray;
using pretouch::bindings::points_arg;
using pretouch::bindings::shape_of;
using pretouch::bindings::vector_arg;

namespace {

Point3 point_arg(const py::handle& obj, const char* name) {
  DoubleArray a = vector_arg(obj, name);
  if (a.size() != 3) throw std::invalid_argument(std::string(name) + " must have 3 coordinates (x, y, z)");
  return {a.data()[0], a.data()[1], a.data()[2]};
}

Plane plane_arg(const py::handle& obj) {
  DoubleArray a = vector_arg(obj, "table");
  if (a.size() != 4)
    throw std::invalid_argument("table must have 4 coefficients (a, b, c, d) of a x + b y + c z + d = 0, got " +
                                std::to_string(a.size()));
  return {a.data()[0], a.data()[1], a.data()[2], a.data()[3]};
}

std::vector<Point3> point_list(const py::handle& obj, const char* name) {
  DoubleArray p = points_arg(obj, name);
  std::vector<Point3> out(static_cast<std::size_t>(p.shape(0)));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]};
  return out;
}

py::array_t<double> points_out(const std::vector<Point3>& pts) {
  py::array_t<double> out({static_cast<py::ssize_t>(pts.size()), py::ssize_t(3)});
  double* d = out.mutable_data();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    d[3 * i] = pts[i].x;
    d[3 * i + 1] = pts[i].y;
    d[3 * i + 2] = pts[i].z;
  }
  return out;
}

std::string formula_name(PriorFormula f) { return f == PriorFormula::kSet ? "set" : "add_log_odds"; }
PriorFormula formula_of(const std::string& s) {
  if (s == "set") return PriorFormula::kSet;
  if (s == "add_log_odds") return PriorFormula::kAddLogOdds;
  pretouch::fail_argument("prior_formula", "'set' (thesis text) or 'add_log_odds' (deployed)", "'" + s + "'");
}
std::string spread_name(PretouchSpread s) { return s == PretouchSpread::kNone ? "none" : "deployed_rays"; }
PretouchSpread spread_of(const std::string& s) {
  if (s == "none") return PretouchSpread::kNone;
  if (s == "deployed_rays") return PretouchSpread::kDeployedRays;
  pretouch::fail_argument("pretouch_spread", "'none' (thesis text) or 'deployed_rays' (deployed)", "'" + s + "'");
}
std::string method_name(InsertMethod m) { return m == InsertMethod::kFast ? "fast" : "octomap"; }
InsertMethod method_of(const std::string& s) {
  if (s == "fast") return InsertMethod::kFast;
  if (s == "octomap") return InsertMethod::kOctomap;
  pretouch::fail_argument("insert_method", "'fast' or 'octomap'", "'" + s + "'");
}

}  // namespace

void pybind_mapping(py::module_& m) {
  const MapParams d;  // the one home of the defaults
  py::class_<MapParams>(m, "MapParams", "Map parameters; defaults are the thesis text's (docs/reference.md section 3).")
      .def(py::init([](double resolution, double kinect_hit, double kinect_miss, double pretouch_hit,
                       double pretouch_miss, double pretouch_range, int pretouch_miss_every, double lambda_occ,
                       double lambda_trans, double occlusion_max_length, double transparency_max_length,
                       const std::string& prior_formula, double clamping_min, double clamping_max,
                       double occupancy_threshold, bool threshold_inclusive, const std::string& insert_method,
                       int early_stop, double max_range, const std::string& pretouch_spread,
                       double pretouch_spread_length, double pretouch_spread_lambda_hit,
                       double pretouch_spread_lambda_miss, int threads) {
             MapParams p;
             p.resolution = resolution;
             p.kinect_hit = kinect_hit;
             p.kinect_miss = kinect_miss;
             p.pretouch_hit = pretouch_hit;
             p.pretouch_miss = pretouch_miss;
             p.pretouch_range = pretouch_range;
             p.pretouch_miss_every = pretouch_miss_every;
             p.lambda_occ = lambda_occ;
             p.lambda_trans = lambda_trans;
             p.occlusion_max_length = occlusion_max_length;
             p.transparency_max_length = transparency_max_length;
             p.prior_formula = formula_of(prior_formula);
             p.clamping_min = clamping_min;
             p.clamping_max = clamping_max;
             p.occupancy_threshold = occupancy_threshold;
             p.threshold_inclusive = threshold_inclusive;
             p.insert_method = method_of(insert_method);
             p.early_stop = early_stop;
             p.max_range = max_range;
             p.pretouch_spread = spread_of(pretouch_spread);
             p.pretouch_spread_length = pretouch_spread_length;
             p.pretouch_spread_lambda_hit = pretouch_spread_lambda_hit;
             p.pretouch_spread_lambda_miss = pretouch_spread_lambda_miss;
             p.threads = threads;
             p.validate();
             return p;
           }),
           py::arg("resolution") = d.resolution, py::arg("kinect_hit") = d.kinect_hit,
           py::arg("kinect_miss") = d.kinect_miss, py::arg("pretouch_hit") = d.pretouch_hit,
           py::arg("pretouch_miss") = d.pretouch_miss, py::arg("pretouch_range") = d.pretouch_range,
           py::arg("pretouch_miss_every") = d.pretouch_miss_every, py::arg("lambda_occ") = d.lambda_occ,
           py::arg("lambda_trans") = d.lambda_trans, py::arg("occlusion_max_length") = d.occlusion_max_length,
           py::arg("transparency_max_length") = d.transparency_max_length,
           py::arg("prior_formula") = formula_name(d.prior_formula), py::arg("clamping_min") = d.clamping_min,
           py::arg("clamping_max") = d.clamping_max, py::arg("occupancy_threshold") = d.occupancy_threshold,
           py::arg("threshold_inclusive") = d.threshold_inclusive,
           py::arg("insert_method") = method_name(d.insert_method),
           py::arg("early_stop") = d.early_stop, py::arg("max_range") = d.max_range,
           py::arg("pretouch_spread") = spread_name(d.pretouch_spread),
           py::arg("pretouch_spread_length") = d.pretouch_spread_length,
           py::arg("pretouch_spread_lambda_hit") = d.pretouch_spread_lambda_hit,
           py::arg("pretouch_spread_lambda_miss") = d.pretouch_spread_lambda_miss, py::arg("threads") = d.threads)
      .def_static("preset", &MapParams::preset, py::arg("name"), "'thesis' (the defaults) or 'deployed'.")
      .def_static("preset_names", &MapParams::preset_names)
      .def("validate", &MapParams::validate)
      .def_readwrite("resolution", &MapParams::resolution)
      .def_readwrite("kinect_hit", &MapParams::kinect_hit)
      .def_readwrite("kinect_miss", &MapParams::kinect_miss)
      .def_readwrite("pretouch_hit", &MapParams::pretouch_hit)
      .def_readwrite("pretouch_miss", &MapParams::pretouch_miss)
      .def_readwrite("pretouch_range", &MapParams::pretouch_range)
      .def_readwrite("pretouch_miss_every", &MapParams::pretouch_miss_every)
      .def_property(
          "pretouch_spread", [](const MapParams& p) { return spread_name(p.pretouch_spread); },
          [](MapParams& p, const std::string& s) { p.pretouch_spread = spread_of(s); })
      .def_readwrite("pretouch_spread_length", &MapParams::pretouch_spread_length)
      .def_readwrite("pretouch_spread_lambda_hit", &MapParams::pretouch_spread_lambda_hit)
      .def_readwrite("pretouch_spread_lambda_miss", &MapParams::pretouch_spread_lambda_miss)
      .def_readwrite("lambda_occ", &MapParams::lambda_occ)
      .def_readwrite("lambda_trans", &MapParams::lambda_trans)
      .def_readwrite("occlusion_max_length", &MapParams::occlusion_max_length)
      .def_readwrite("transparency_max_length", &MapParams::transparency_max_length)
      .def_property(
          "prior_formula", [](const MapParams& p) { return formula_name(p.prior_formula); },
          [](MapParams& p, const std::string& s) { p.prior_formula = formula_of(s); })
      .def_readwrite("clamping_min", &MapParams::clamping_min)
      .def_readwrite("clamping_max", &MapParams::clamping_max)
      .def_readwrite("occupancy_threshold", &MapParams::occupancy_threshold)
      .def_readwrite("threshold_inclusive", &MapParams::threshold_inclusive)
      .def_property(
          "insert_method", [](const MapParams& p) { return method_name(p.insert_method); },
          [](MapParams& p, const std::string& s) { p.insert_method = method_of(s); })
      .def_readwrite("early_stop", &MapParams::early_stop)
      .def_readwrite("max_range", &MapParams::max_range)
      .def_readwrite("threads", &MapParams::threads)
      .def("__repr__", [](const MapParams& p) {
        std::ostringstream s;
        s << "MapParams(resolution=" << p.resolution << ", kinect_hit=" << p.kinect_hit
          << ", kinect_miss=" << p.kinect_miss << ", pretouch_hit=" << p.pretouch_hit
          << ", pretouch_miss=" << p.pretouch_miss << ", pretouch_spread='" << spread_name(p.pretouch_spread)
          << "', lambda_occ=" << p.lambda_occ
          << ", lambda_trans=" << p.lambda_trans << ", prior_formula='" << formula_name(p.prior_formula)
          << "', clamping=(" << p.clamping_min << ", " << p.clamping_max << "), insert_method='"
          << method_name(p.insert_method) << "', threads=" << p.threads << ")";
        return s.str();
      });

  py::class_<ScanStats>(m, "ScanStats", "What one insert_scan did.")
      .def_readonly("points", &ScanStats::points)
      .def_readonly("no_return", &ScanStats::no_return)
      .def_readonly("rays", &ScanStats::rays)
      .def_readonly("free_cells", &ScanStats::free_cells)
      .def_readonly("occupied_cells", &ScanStats::occupied_cells)
      .def_readonly("seconds", &ScanStats::seconds)
      .def_property_readonly("method", [](const ScanStats& s) { return method_name(s.method); })
      .def("__repr__", [](const ScanStats& s) {
        std::ostringstream o;
        o << "ScanStats(points=" << s.points << ", no_return=" << s.no_return << ", rays=" << s.rays
          << ", free_cells=" << s.free_cells << ", occupied_cells=" << s.occupied_cells << ", seconds=" << s.seconds
          << ", method='" << method_name(s.method) << "')";
        return o.str();
      });
  py::class_<PriorStats>(m, "PriorStats", "What a prior did.")
      .def_readonly("sources", &PriorStats::sources)
      .def_readonly("rays", &PriorStats::rays)
      .def_readonly("cells", &PriorStats::cells)
      .def_readonly("seconds", &PriorStats::seconds)
      .def("__repr__", [](const PriorStats& s) {
        return "PriorStats(sources=" + std::to_string(s.sources) + ", rays=" + std::to_string(s.rays) +
               ", cells=" + std::to_string(s.cells) + ", seconds=" + std::to_string(s.seconds) + ")";
      });
  py::class_<ProbeStats>(m, "ProbeStats", "What a pretouch probe did.")
      .def_readonly("readings", &ProbeStats::readings)
      .def_readonly("detections", &ProbeStats::detections)
      .def_readonly("miss_updates", &ProbeStats::miss_updates)
      .def_readonly("hit_updates", &ProbeStats::hit_updates);
  py::class_<MapComparison>(m, "MapComparison", "Cell states of two maps; counts[a][b], 0 unknown, 1 free, 2 occupied.")
      .def_property_readonly("counts",
                             [](const MapComparison& c) {
                               py::array_t<std::uint64_t> out({3, 3});
                               for (int a = 0; a < 3; ++a)
                                 for (int b = 0; b < 3; ++b) out.mutable_at(a, b) = c.counts[a][b];
                               return out;
                             })
      .def_property_readonly("known_cells", &MapComparison::known_cells)
      .def_property_readonly("same_state", &MapComparison::same_state)
      .def_property_readonly("agreement", &MapComparison::agreement);
  py::class_<ProbabilisticCloud>(m, "ProbabilisticCloud", "Cells above the occupancy threshold.")
      .def_property_readonly("centers", [](const ProbabilisticCloud& c) { return points_out(c.centers); })
      .def_property_readonly("probability",
                             [](const ProbabilisticCloud& c) {
                               return py::array_t<double>(static_cast<py::ssize_t>(c.probability.size()),
                                                          c.probability.data());
                             })
      .def("__len__", [](const ProbabilisticCloud& c) { return c.centers.size(); });

  py::class_<OccupancyMap>(m, "OccupancyMap")
      .def(py::init<double>(), py::arg("resolution"))
      .def(py::init<const MapParams&>(), py::arg("params") = MapParams())
      .def_property_readonly("params", &OccupancyMap::params)
      .def_property_readonly("resolution", &OccupancyMap::resolution)
      .def_property_readonly("key_range", &OccupancyMap::key_range)
      .def_property_readonly("leaf_count", &OccupancyMap::leaf_count)
      .def("set_sensor_model", &OccupancyMap::set_sensor_model, py::arg("hit_probability"),
           py::arg("miss_probability"))
      .def("set_clamping", &OccupancyMap::set_clamping, py::arg("min_probability"), py::arg("max_probability"))
      .def(
          "insert_scan",
          [](OccupancyMap& map, const py::handle& points_obj, const py::handle& origin_obj,
             const py::object& max_range) {
            DoubleArray p = as_double_array(points_obj, "points");
            const bool organized = p.ndim() == 3 && p.shape(2) == 3;
            if (!organized && !(p.ndim() == 2 && p.shape(1) == 3))
              throw std::invalid_argument("points must have shape (N, 3) or (H, W, 3), got shape " + shape_of(p));
            const Point3 origin = point_arg(origin_obj, "origin");
            const std::size_t n = static_cast<std::size_t>(p.size() / 3);
            if (max_range.is_none()) {
              py::gil_scoped_release release;
              return map.insert_scan(p.data(), n, origin, organized,
                                     organized ? static_cast<std::size_t>(p.shape(1)) : 0);
            }
            const double r = max_range.cast<double>();
            std::vector<Point3> pts(n);
            for (std::size_t i = 0; i < n; ++i) pts[i] = {p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]};
            if (organized)
              throw std::invalid_argument(
                  "max_range must be None for an organized (H, W, 3) cloud (set MapParams.max_range), got " +
                  std::to_string(r));
            py::gil_scoped_release release;
            return map.insert_scan(pts, origin, r);
          },
          py::arg("points"), py::arg("origin"), py::arg("max_range") = py::none(),
          R"doc(Kinect inverse sensor model: integrates one frame.

Parameters
----------
points : ndarray, shape (N, 3) or (H, W, 3)
    End points, world frame [m]. An organized (H, W, 3) cloud may hold NaN rows (no return:
    nothing is updated); an (N, 3) cloud must be finite.
origin : array_like, shape (3,)
    Sensor origin [m].
max_range : float, optional
    Beams longer than this [m] are cut there and give no hit ((N, 3) clouds only;
    MapParams.max_range otherwise).

Returns
-------
ScanStats

Raises
------
InputError
    A bad array, or a point outside OctoMap's key range (named with its row).
ConcurrentUseError
    Another thread is using the map.)doc")
      .def(
          "apply_occlusion_prior",
          [](OccupancyMap& map, const py::handle& origin, const py::handle& table, const py::handle& object_points) {
            const Point3 o = point_arg(origin, "origin");
            const Plane t = plane_arg(table);
            const std::vector<Point3> obj = point_list(object_points, "object_points");
            py::gil_scoped_release release;
            return map.apply_occlusion_prior(o, t, obj);
          },
          py::arg("origin"), py::arg("table"), py::arg("object_points"),
          R"doc(Occlusion prior, eq. (5.1), behind the object's occupied cells along the camera rays.

Parameters
----------
origin : array_like, shape (3,)
    Camera centre [m].
table : array_like, shape (4,)
    (a, b, c, d) of a x + b y + c z + d = 0, normal toward the camera.
object_points : ndarray, shape (M, 3)
    The object's sensed points [m].

Returns
-------
PriorStats)doc")
      .def(
          "apply_transparency_prior",
          [](OccupancyMap& map, const py::handle& origin, const py::handle& table, const py::handle& object_points,
             const py::handle& shadow_points) {
            const Point3 o = point_arg(origin, "origin");
            const Plane t = plane_arg(table);
            const std::vector<Point3> obj = point_list(object_points, "object_points");
            const std::vector<Point3> sh = point_list(shadow_points, "shadow_points");
            py::gil_scoped_release release;
            return map.apply_transparency_prior(o, t, obj, sh);
          },
          py::arg("origin"), py::arg("table"), py::arg("object_points"), py::arg("shadow_points"),
          R"doc(Transparency prior, eq. (5.2): shadow-ray cells that the up/down rays of the object's
occupied cells cross.

Parameters
----------
origin : array_like, shape (3,)
    Camera centre [m].
table : array_like, shape (4,)
    Table plane, normal toward the camera.
object_points : ndarray, shape (M, 3)
    The object's sensed points [m].
shadow_points : ndarray, shape (K, 3)
    Table points that should have been seen but were not [m].

Returns
-------
PriorStats)doc")
      .def(
          "insert_pretouch",
          [](OccupancyMap& map, const py::handle& origins, const py::handle& axes, const py::handle& detected,
             const py::handle& distances) {
            const std::vector<Point3> o = point_list(origins, "origins");
            const std::vector<Point3> a = point_list(axes, "axes");
            DoubleArray det = vector_arg(detected, "detected", true);
            DoubleArray dist = vector_arg(distances, "distances", true, false);
            std::vector<bool> dv(static_cast<std::size_t>(det.size()));
            for (std::size_t i = 0; i < dv.size(); ++i) dv[i] = det.data()[i] != 0.0;
            const std::vector<double> dd(dist.data(), dist.data() + dist.size());
            return map.insert_pretouch(o, a, dv, dd);
          },
          py::arg("origins"), py::arg("axes"), py::arg("detected"), py::arg("distances"),
          R"doc(Pretouch inverse sensor model over a probe's readings.

Parameters
----------
origins : ndarray, shape (K, 3)
    Pipe opening per reading [m].
axes : ndarray, shape (K, 3)
    Pipe axis per reading (normalised here).
detected : array_like, shape (K,)
    Non-zero where the reading detected.
distances : array_like, shape (K,)
    Measured distance [m] (used where detected; clamped to [0, pretouch_range]).

Returns
-------
ProbeStats)doc")
      .def(
          "add_log_odds",
          [](OccupancyMap& map, const py::handle& point, double log_odds) {
            map.add_log_odds(point_arg(point, "point"), log_odds);
          },
          py::arg("point"), py::arg("log_odds"))
      .def(
          "probability",
          [](const OccupancyMap& map, const py::handle& points_obj, double unknown) {
            DoubleArray p = points_arg(points_obj, "points");
            py::array_t<double> out(p.shape(0));
            map.probabilities(p.data(), static_cast<std::size_t>(p.shape(0)), unknown, out.mutable_data());
            return out;
          },
          py::arg("points"), py::arg("unknown") = 0.5,
          R"doc(Occupancy probability of the cells holding ``points`` ((N, 3) [m]) as an (N,) array;
``unknown`` (in [0, 1]) for cells never observed.)doc")
      .def(
          "probabilistic_cloud",
          [](const OccupancyMap& map, const py::object& threshold, const py::object& inclusive) {
            const double t = threshold.is_none() ? map.params().occupancy_threshold : threshold.cast<double>();
            const bool inc = inclusive.is_none() ? map.params().threshold_inclusive : inclusive.cast<bool>();
            return map.probabilistic_cloud(t, inc);
          },
          py::arg("threshold") = py::none(), py::arg("inclusive") = py::none(),
          R"doc(Cells with p > threshold (>= with ``inclusive``) at the finest resolution: ``centers``
(M, 3) [m] and ``probability`` (M,). Defaults from the map's MapParams.)doc")
      .def(
          "probabilistic_cloud_in_box",
          [](const OccupancyMap& map, const py::object& lo_obj, const py::object& hi_obj, const py::object& threshold,
             const py::object& inclusive) {
            // Infinite bounds are allowed (an open side); NaN is the core's InputError.
            auto corner = [](const py::object& o, const char* name) {
              DoubleArray a = vector_arg(o, name, false, false);
              if (a.size() != 3) throw std::invalid_argument(std::string(name) + " must have 3 coordinates (x, y, z)");
              return Point3{a.data()[0], a.data()[1], a.data()[2]};
            };
            const Point3 lo = corner(lo_obj, "lo"), hi = corner(hi_obj, "hi");
            const double t = threshold.is_none() ? map.params().occupancy_threshold : threshold.cast<double>();
            const bool inc = inclusive.is_none() ? map.params().threshold_inclusive : inclusive.cast<bool>();
            return map.probabilistic_cloud_in_box(lo, hi, t, inc);
          },
          py::arg("lo"), py::arg("hi"), py::arg("threshold") = py::none(), py::arg("inclusive") = py::none(),
          R"doc(The cells of :meth:`probabilistic_cloud` whose centres lie in the closed box
[``lo``, ``hi``] (x, y, z) [m] (bounds may be infinite), in the whole-map query's order,
visiting only the leaves that overlap the box. ValueError naming ``box`` for a NaN bound
or lo > hi on an axis; a box with no cell centre gives an empty cloud.)doc")
      .def("write_binary", &OccupancyMap::write_binary, py::arg("path"))
      .def_static("read_binary", &OccupancyMap::read_binary, py::arg("path"),
                  "Reads an OctoMap .bt file (occupied / free only); parameters are MapParams() with its resolution.")
      .def("write_full", &OccupancyMap::write_full, py::arg("path"))
      .def_static("read_full", &OccupancyMap::read_full, py::arg("path"),
                  "Reads an OctoMap .ot file (log-odds kept); parameters are MapParams() with the file's resolution.")
      .def_static("compare", &OccupancyMap::compare, py::arg("a"), py::arg("b"),
                  "Cell-by-cell states of two maps of one resolution (MapComparison).");
}
