// Bindings of pretouch/world: meshes, materials, the Embree scene, the depth camera and
// the gripper and its sensors. Poses cross as (4, 4) float64 homogeneous matrices (frame -> world).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "poses.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/world/camera.hpp"
#include "pretouch/world/gripper.hpp"
#include "pretouch/world/sensors.hpp"
#include "pretouch/world/world.hpp"

namespace py = pybind11;
using namespace pretouch::world;
using pretouch::bindings::as_double_array;
using pretouch::bindings::DoubleArray;
using pretouch::bindings::points_arg;
using pretouch::bindings::pose_arg;
using pretouch::bindings::rigid_pose;
using pretouch::bindings::shape_of;
using pretouch::bindings::vector_arg;

namespace {

// Part `p` of object `o`; an index out of range is an InputError naming "part".
const Part& checked_part(const World& w, int o, int p) {
  const Object& ob = w.object(o);
  if (p < 0 || p >= static_cast<int>(ob.parts.size())) pretouch::fail_argument("part", "a valid part index", p);
  return ob.parts[static_cast<std::size_t>(p)];
}

py::array_t<double> pose_out(const Eigen::Isometry3d& p) {
  py::array_t<double> out({4, 4});
  auto o = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) o(r, c) = p.matrix()(r, c);
  return out;
}

Eigen::Vector3d vec3_arg(const py::handle& obj, const char* name) {
  DoubleArray a = vector_arg(obj, name);
  if (a.size() != 3) throw std::invalid_argument(std::string(name) + " must have 3 elements, got " + std::to_string(a.size()));
  return {a.data()[0], a.data()[1], a.data()[2]};
}

py::tuple mesh_out(const TriangleMesh& m) {
  py::array_t<double> v({static_cast<py::ssize_t>(m.vertex_count()), py::ssize_t(3)});
  std::copy(m.vertices.begin(), m.vertices.end(), v.mutable_data());
  py::array_t<std::int32_t> t({static_cast<py::ssize_t>(m.triangle_count()), py::ssize_t(3)});
  std::copy(m.triangles.begin(), m.triangles.end(), t.mutable_data());
  return py::make_tuple(v, t);
}

TriangleMesh mesh_arg(const py::handle& vertices, const py::handle& triangles, const std::string& name) {
  TriangleMesh m;
  DoubleArray v = points_arg(vertices, (name + ".vertices").c_str());
  m.vertices.assign(v.data(), v.data() + v.size());
  py::array ta = py::array::ensure(triangles);
  if (!ta || (ta.dtype().kind() != 'i' && ta.dtype().kind() != 'u'))
    throw std::invalid_argument(name + ".triangles must be an integer array of shape (T, 3)");
  auto t = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(ta);
  if (t.ndim() != 2 || t.shape(1) != 3)
    throw std::invalid_argument(name + ".triangles must have shape (T, 3), got shape " + shape_of(t));
  for (py::ssize_t i = 0; i < t.size(); ++i) {
    const std::int64_t k = t.data()[i];
    if (k < 0 || k >= static_cast<std::int64_t>(m.vertex_count()))
      throw std::invalid_argument(name + ".triangles must index vertices in [0, " + std::to_string(m.vertex_count()) +
                                  "), got " + std::to_string(k));
    m.triangles.push_back(static_cast<std::int32_t>(k));
  }
  m.validate(name.c_str());
  return m;
}

// What a batch of rays hit, one row per ray.
struct RayHits {
  py::array_t<double> distance, points, normals;
  py::array_t<std::int32_t> object, part;
};

// The four beams of one reading, bound as one object with a column per field.
struct BeamReadings {
  std::array<BeamReading, 4> beams;
};
template <typename T, typename F>
py::array_t<T> beam_column(const BeamReadings& b, F field) {
  py::array_t<T> a(4);
  for (std::size_t i = 0; i < 4; ++i) a.mutable_data()[i] = static_cast<T>(field(b.beams[i]));
  return a;
}

// A numpy array over a vector's buffer, the vector owned by the array (no copy); `shape`
// in C order, its product the vector's size.
template <typename T>
py::array_t<T> owned_array(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(std::move(shape), heap->data(), owner);
}

// The seashell geometry at many wrist poses, one column per field (a probe's sweep
// queries ~500 poses: one call instead of a Python round trip per pose).
struct SeashellGeometryTrack {
  std::vector<SeashellGeometry> poses;
};

template <typename T, typename F>
py::array_t<T> track_column(const SeashellGeometryTrack& t, F field) {
  py::array_t<T> a(static_cast<py::ssize_t>(t.poses.size()));
  for (std::size_t i = 0; i < t.poses.size(); ++i) a.mutable_data()[i] = static_cast<T>(field(t.poses[i]));
  return a;
}

template <typename F>
py::array_t<double> track_vectors(const SeashellGeometryTrack& t, F field) {
  py::array_t<double> a({static_cast<py::ssize_t>(t.poses.size()), py::ssize_t(3)});
  for (std::size_t i = 0; i < t.poses.size(); ++i)
    for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = field(t.poses[i])(k);
  return a;
}

// One pad's reading with the grid's shape, so its elements cross as (x, z).
struct PadReading {
  PadPressure pad;
  int elements_x = 0, elements_z = 0;
};

py::array_t<double> vec3_out(const Eigen::Vector3d& x) {
  py::array_t<double> a(3);
  std::copy(x.data(), x.data() + 3, a.mutable_data());
  return a;
}

}  // namespace

void pybind_world(py::module_& m) {
  py::class_<RayHits>(m, "RayHits", R"doc(What a batch of n rays hit: distance (n,) [m] (inf: nothing),
points (n, 3) and normals (n, 3) [m] (NaN: nothing), object (n,) (an index, TABLE or NOTHING)
and part (n,).)doc")
      .def_readonly("distance", &RayHits::distance)
      .def_readonly("points", &RayHits::points)
      .def_readonly("normals", &RayHits::normals)
      .def_readonly("object", &RayHits::object)
      .def_readonly("part", &RayHits::part)
      .def("__len__", [](const RayHits& h) { return h.distance.size(); });

  // The coordinate range the world accepts [m] (scene files check against it).
  m.attr("MAX_COORDINATE") = pretouch::world::kMaxCoordinate;
  m.attr("TABLE") = kTable;
  m.attr("NOTHING") = kNothing;

  m.def("make_box", [](double sx, double sy, double sz) { return mesh_out(make_box(sx, sy, sz)); },
        py::arg("sx"), py::arg("sy"), py::arg("sz"));
  m.def("make_frustum",
        [](double rb, double rt, double h, int n) { return mesh_out(make_frustum(rb, rt, h, n)); },
        py::arg("r_bottom"), py::arg("r_top"), py::arg("height"), py::arg("segments") = kRoundSegments);
  m.def("make_cylinder", [](double r, double h, int n) { return mesh_out(make_cylinder(r, h, n)); },
        py::arg("radius"), py::arg("height"), py::arg("segments") = kRoundSegments);
  m.def("make_gable_box",
        [](double sx, double sy, double bh, double gh, double fh, double ft) {
          return mesh_out(make_gable_box(sx, sy, bh, gh, fh, ft));
        },
        py::arg("sx"), py::arg("sy"), py::arg("body_height"), py::arg("gable_height"),
        py::arg("fin_height") = kGableFinHeight, py::arg("fin_thickness") = kGableFinThickness);
  m.def("make_studded_brick",
        [](double sx, double sy, double sz, int nx, int ny, double r, double h, int n) {
          return mesh_out(make_studded_brick(sx, sy, sz, nx, ny, r, h, n));
        },
        py::arg("sx"), py::arg("sy"), py::arg("sz"), py::arg("nx"), py::arg("ny"),
        py::arg("stud_radius") = kStudRadius, py::arg("stud_height") = kStudHeight,
        py::arg("segments") = kStudSegments);
  m.def("mesh_volume",
        [](const py::handle& v, const py::handle& t) { return mesh_arg(v, t, "mesh").volume(); },
        py::arg("vertices"), py::arg("triangles"));

  py::class_<Material>(m, "Material")
      .def(py::init([](const std::string& name, const std::string& optical, double mirror_angle,
                       double specular_grazing_angle, double absorption, double porosity, double stiffness,
                       double crush_force, double friction) {
             Material mat;
             mat.name = name;
             mat.optical = optical_from_string(optical, "optical");
             mat.mirror_angle = mirror_angle;
             mat.specular_grazing_angle = specular_grazing_angle;
             mat.absorption = absorption;
             mat.porosity = porosity;
             mat.stiffness = stiffness;
             mat.crush_force = crush_force;
             mat.friction = friction;
             mat.validate(name.c_str());
             return mat;
           }),
           py::arg("name") = Material().name, py::arg("optical") = std::string(to_string(Material().optical)),
           py::arg("mirror_angle") = Material().mirror_angle,
           py::arg("specular_grazing_angle") = Material().specular_grazing_angle,
           py::arg("absorption") = Material().absorption, py::arg("porosity") = Material().porosity,
           py::arg("stiffness") = Material().stiffness, py::arg("crush_force") = Material().crush_force,
           py::arg("friction") = Material().friction)
      .def_readonly("name", &Material::name)
      .def_property_readonly("optical", [](const Material& x) { return std::string(to_string(x.optical)); })
      .def_readonly("mirror_angle", &Material::mirror_angle)
      .def_readonly("specular_grazing_angle", &Material::specular_grazing_angle)
      .def_readonly("absorption", &Material::absorption)
      .def_readonly("porosity", &Material::porosity)
      .def_readonly("stiffness", &Material::stiffness)
      .def_readonly("crush_force", &Material::crush_force)
      .def_readonly("friction", &Material::friction)
      .def("__repr__", [](const Material& x) {
        std::ostringstream s;
        s << "Material(name='" << x.name << "', optical='" << to_string(x.optical) << "', friction=" << x.friction
          << ", stiffness=" << x.stiffness << ", crush_force=" << x.crush_force << ")";
        return s.str();
      });

  py::class_<World>(m, "World")
      .def(py::init([](double height, const py::handle& center, const py::handle& size, double thickness,
                       const Material& material) {
             Table t;
             t.height = height;
             DoubleArray c = vector_arg(center, "table_center");
             DoubleArray s = vector_arg(size, "table_size");
             if (c.size() != 2) throw std::invalid_argument("table_center must have 2 elements (x, y)");
             if (s.size() != 2) throw std::invalid_argument("table_size must have 2 elements (x, y)");
             t.center_x = c.data()[0];
             t.center_y = c.data()[1];
             t.size_x = s.data()[0];
             t.size_y = s.data()[1];
             t.thickness = thickness;
             t.material = material;
             return World(t);
           }),
           py::arg("table_height") = Table().height,
           py::arg("table_center") = std::vector<double>{Table().center_x, Table().center_y},
           py::arg("table_size") = std::vector<double>{Table().size_x, Table().size_y},
           py::arg("table_thickness") = Table().thickness, py::arg("table_material") = Table().material)
      .def(
          "add_object",
          [](World& w, const std::string& name, const py::handle& pose, const py::list& parts, double mass) {
            Object o;
            o.name = name;
            o.pose = pose_arg(pose, "pose");
            o.mass = mass;
            for (std::size_t i = 0; i < parts.size(); ++i) {
              const std::string where = name + ".parts[" + std::to_string(i) + "]";
              py::tuple p = parts[i].cast<py::tuple>();
              if (p.size() != 4 && p.size() != 5)
                throw std::invalid_argument(where + " must be (name, vertices, triangles, material[, fixed])");
              Part part;
              part.name = p[0].cast<std::string>();
              part.mesh = mesh_arg(p[1], p[2], where);
              part.material = p[3].cast<Material>();
              if (p.size() == 5) {
                // A strict bool: a stray number or string here is a mistake, not a flag.
                if (!py::isinstance<py::bool_>(p[4]))
                  throw std::invalid_argument(where + ".fixed must be a bool, got " +
                                              py::repr(p[4]).cast<std::string>());
                part.fixed = p[4].cast<bool>();
              }
              o.parts.push_back(std::move(part));
            }
            return w.add_object(std::move(o));
          },
          py::arg("name"), py::arg("pose"), py::arg("parts"), py::arg("mass"))
      .def("set_pose", [](World& w, int i, const py::handle& pose) { w.set_pose(i, pose_arg(pose, "pose")); },
           py::arg("index"), py::arg("pose"))
      .def_property_readonly("object_count", [](const World& w) { return w.objects().size(); })
      .def_property_readonly("table_height", [](const World& w) { return w.table().height; })
      .def("object_name", [](const World& w, int i) { return w.object(i).name; }, py::arg("index"))
      .def("object_pose", [](const World& w, int i) { return pose_out(w.object(i).pose); }, py::arg("index"))
      .def("object_mass", [](const World& w, int i) { return w.object(i).mass; }, py::arg("index"))
      .def("part_count", [](const World& w, int i) { return w.object(i).parts.size(); }, py::arg("index"))
      .def("part_name", [](const World& w, int o, int p) { return checked_part(w, o, p).name; },
           py::arg("object"), py::arg("part"))
      .def("part_fixed", [](const World& w, int o, int p) { return checked_part(w, o, p).fixed; },
           py::arg("object"), py::arg("part"), "Whether the part is rigidly attached to its object's body.")
      .def("material", [](const World& w, int o, int p) { return w.material(o, p); }, py::arg("object"),
           py::arg("part"))
      .def("world_mesh", [](const World& w, int o, int p) { return mesh_out(w.world_mesh(o, p)); },
           py::arg("object"), py::arg("part"))
      .def("center_of_mass",
           [](const World& w, int i) {
             const Eigen::Vector3d c = w.center_of_mass(i);
             return std::vector<double>{c.x(), c.y(), c.z()};
           },
           py::arg("index"))
      .def(
          "cast",
          [](const World& w, const py::handle& origins, const py::handle& directions, double max_distance) {
            DoubleArray o = points_arg(origins, "origins");
            DoubleArray d = points_arg(directions, "directions");
            if (o.shape(0) != d.shape(0))
              throw std::invalid_argument("directions must have as many rows as origins (" + std::to_string(o.shape(0)) +
                                          "), got " + std::to_string(d.shape(0)));
            for (py::ssize_t i = 0; i < d.shape(0); ++i) {
              const double* p = d.data() + 3 * i;
              if (!(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] > 0.0))
                throw std::invalid_argument("directions must be non-zero, row " + std::to_string(i) + " is zero");
            }
            if (!(max_distance > 0.0)) pretouch::fail_argument("max_distance", "> 0", max_distance);
            const py::ssize_t n = o.shape(0);
            py::array_t<double> dist(n), pts({n, py::ssize_t(3)}), nrm({n, py::ssize_t(3)});
            py::array_t<std::int32_t> obj(n), part(n);
            double *dp = dist.mutable_data(), *pp = pts.mutable_data(), *np = nrm.mutable_data();
            std::int32_t *op = obj.mutable_data(), *pa = part.mutable_data();
            w.commit();
            {
              py::gil_scoped_release release;
              // One query for the whole batch: a set_pose from another thread is refused
              // until it ends, so every ray sees the same scene.
              const pretouch::ReadScope scope = w.read_scope();
              for (py::ssize_t i = 0; i < n; ++i) {
                const RayHit h = w.cast(Eigen::Map<const Eigen::Vector3d>(o.data() + 3 * i),
                                        Eigen::Map<const Eigen::Vector3d>(d.data() + 3 * i), max_distance);
                dp[i] = h.hit() ? h.distance : std::numeric_limits<double>::infinity();
                for (int k = 0; k < 3; ++k) {
                  pp[3 * i + k] = h.hit() ? h.point[k] : std::numeric_limits<double>::quiet_NaN();
                  np[3 * i + k] = h.hit() ? h.normal[k] : std::numeric_limits<double>::quiet_NaN();
                }
                op[i] = h.object;
                pa[i] = h.part;
              }
            }
            return RayHits{dist, pts, nrm, obj, part};
          },
          py::arg("origins"), py::arg("directions"),
          py::arg("max_distance") = std::numeric_limits<double>::infinity())
      .def(
          "occluded",
          [](const World& w, const py::handle& a, const py::handle& b) {
            DoubleArray pa = points_arg(a, "a"), pb = points_arg(b, "b");
            if (pa.shape(0) != pb.shape(0)) throw std::invalid_argument("b must have as many rows as a");
            py::array_t<bool> out(pa.shape(0));
            for (py::ssize_t i = 0; i < pa.shape(0); ++i)
              out.mutable_data()[i] = w.occluded(Eigen::Map<const Eigen::Vector3d>(pa.data() + 3 * i),
                                                 Eigen::Map<const Eigen::Vector3d>(pb.data() + 3 * i));
            return out;
          },
          py::arg("a"), py::arg("b"));

  py::class_<DepthCamera>(m, "DepthCamera")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy, double min_range,
                       double max_range, double noise_k, double disparity_step, double baseline,
                       double grazing_angle) {
             CameraParams p;
             p.width = width;
             p.height = height;
             p.fx = fx;
             p.fy = fy;
             p.cx = cx;
             p.cy = cy;
             p.min_range = min_range;
             p.max_range = max_range;
             p.noise_k = noise_k;
             p.disparity_step = disparity_step;
             p.baseline = baseline;
             p.grazing_angle = grazing_angle;
             return DepthCamera(p);
           }),
           py::arg("width") = CameraParams().width, py::arg("height") = CameraParams().height,
           py::arg("fx") = CameraParams().fx, py::arg("fy") = CameraParams().fy, py::arg("cx") = CameraParams().cx,
           py::arg("cy") = CameraParams().cy, py::arg("min_range") = CameraParams().min_range,
           py::arg("max_range") = CameraParams().max_range, py::arg("noise_k") = CameraParams().noise_k,
           py::arg("disparity_step") = CameraParams().disparity_step, py::arg("baseline") = CameraParams().baseline,
           py::arg("grazing_angle") = CameraParams().grazing_angle)
      .def_property_readonly("width", [](const DepthCamera& c) { return c.params().width; })
      .def_property_readonly("height", [](const DepthCamera& c) { return c.params().height; })
      .def_property_readonly("intrinsics",
                             [](const DepthCamera& c) {
                               const CameraParams& p = c.params();
                               py::dict d;
                               d["fx"] = p.fx;
                               d["fy"] = p.fy;
                               d["cx"] = p.cx;
                               d["cy"] = p.cy;
                               d["min_range"] = p.min_range;
                               d["max_range"] = p.max_range;
                               d["noise_k"] = p.noise_k;
                               d["disparity_step"] = p.disparity_step;
                               d["baseline"] = p.baseline;
                               d["grazing_angle"] = p.grazing_angle;
                               return d;
                             })
      .def(
          "capture",
          [](const DepthCamera& c, const World& w, const py::handle& pose, std::uint64_t seed) {
            const Eigen::Isometry3d p = pose_arg(pose, "pose");
            w.commit();
            DepthFrame f;
            {
              py::gil_scoped_release release;
              f = c.capture(w, p, seed);
            }
            const py::ssize_t h = f.height, wd = f.width;
            // The points and labels are handed over, not copied (7.4 MB and 1.2 MB a frame).
            py::array_t<double> pts = owned_array(std::move(f.points), {h, wd, py::ssize_t(3)});
            py::array_t<std::uint8_t> st({h, wd});
            for (std::size_t i = 0; i < f.status.size(); ++i) st.mutable_data()[i] = static_cast<std::uint8_t>(f.status[i]);
            py::array_t<std::int32_t> lb = owned_array(std::move(f.labels), {h, wd});
            return py::make_tuple(pts, st, lb);
          },
          py::arg("world"), py::arg("pose"), py::arg("seed"));

  m.def("look_at",
        [](const py::handle& eye, const py::handle& target, const py::handle& up) {
          return pose_out(look_at(vec3_arg(eye, "eye"), vec3_arg(target, "target"), vec3_arg(up, "up")));
        },
        py::arg("eye"), py::arg("target"), py::arg("up") = std::vector<double>{0.0, 0.0, 1.0});

  // Parameter structs, bound field by field: the C++ defaults are the only ones, and
  // Python reads them from default-built instances.
  py::class_<GripperParams>(m, "GripperParams", "PR2-like gripper dimensions, wrist frame [m].")
      .def(py::init<>())
      .def_readwrite("palm_x_min", &GripperParams::palm_x_min)
      .def_readwrite("palm_x_max", &GripperParams::palm_x_max, "the palm's front face [m]")
      .def_readwrite("palm_half_y", &GripperParams::palm_half_y)
      .def_readwrite("palm_half_z", &GripperParams::palm_half_z)
      .def_readwrite("finger_x_min", &GripperParams::finger_x_min)
      .def_readwrite("finger_x_max", &GripperParams::finger_x_max)
      .def_readwrite("finger_thickness", &GripperParams::finger_thickness)
      .def_readwrite("finger_half_z", &GripperParams::finger_half_z)
      .def_readwrite("fingertip_x", &GripperParams::fingertip_x, "wrist to the pad centres [m]")
      .def_readwrite("max_opening", &GripperParams::max_opening, "[m]")
      .def("validate", &GripperParams::validate);

  py::class_<Reachability>(m, "Reachability", "The arm's reach model (gripper.hpp).")
      .def(py::init<>())
      .def_property(
          "shoulder", [](const Reachability& r) { return std::vector<double>{r.shoulder.x(), r.shoulder.y(), r.shoulder.z()}; },
          [](Reachability& r, const py::handle& v) { r.shoulder = vec3_arg(v, "shoulder"); }, "[m], world")
      .def_readwrite("min_reach", &Reachability::min_reach, "[m]")
      .def_readwrite("max_reach", &Reachability::max_reach, "[m]")
      .def_readwrite("min_height", &Reachability::min_height, "[m]")
      .def_readwrite("max_height", &Reachability::max_height, "[m]")
      .def_readwrite("max_back_angle", &Reachability::max_back_angle, "[rad]")
      .def("validate", &Reachability::validate)
      .def(
          "check",
          [](const Reachability& r, const py::handle& wrist) {
            r.validate();
            return r.check(pose_arg(wrist, "wrist"));
          },
          py::arg("wrist"), "Empty string when the wrist pose (4, 4) is reachable, else why not.");

  py::class_<GraspParams>(m, "GraspParams", "How a grasp is executed (gripper.hpp).")
      .def(py::init<>())
      .def_readwrite("opening", &GraspParams::opening, "[m] while approaching")
      .def_readwrite("pregrasp_distance", &GraspParams::pregrasp_distance, "[m]")
      .def_readwrite("approach_step", &GraspParams::approach_step, "[m]")
      .def_readwrite("effort", &GraspParams::effort, "[N]")
      .def_readwrite("gravity", &GraspParams::gravity, "[m/s^2]")
      .def_readwrite("torsion_radius", &GraspParams::torsion_radius, "[m]")
      .def_readwrite("contact_tolerance", &GraspParams::contact_tolerance, "[m]")
      .def_readwrite("pad_rays_x", &GraspParams::pad_rays_x)
      .def_readwrite("pad_rays_z", &GraspParams::pad_rays_z)
      .def("validate", &GraspParams::validate);

  py::class_<GraspResult>(m, "GraspResult", "What a grasp did. Points [m], normals unit, world frame.")
      .def_property_readonly("outcome", [](const GraspResult& r) { return std::string(to_string(r.outcome)); },
                             "'success', 'unreachable', 'collision', 'miss', 'slip', 'crushed' or 'loose_part'")
      .def_property_readonly("success", [](const GraspResult& r) { return r.outcome == GraspOutcome::Success; })
      .def_readonly("reason", &GraspResult::reason)
      .def_readonly("object", &GraspResult::object)
      .def_readonly("width", &GraspResult::width, "[m] pad separation at contact")
      .def_property_readonly("contact_left", [](const GraspResult& r) { return vec3_out(r.contact_left); })
      .def_property_readonly("contact_right", [](const GraspResult& r) { return vec3_out(r.contact_right); })
      .def_property_readonly("normal_left", [](const GraspResult& r) { return vec3_out(r.normal_left); })
      .def_property_readonly("normal_right", [](const GraspResult& r) { return vec3_out(r.normal_right); })
      .def_readonly("cone_angle_left", &GraspResult::cone_angle_left, "[rad]")
      .def_readonly("cone_angle_right", &GraspResult::cone_angle_right, "[rad]")
      .def_readonly("friction", &GraspResult::friction)
      .def_readonly("normal_force", &GraspResult::normal_force, "[N]")
      .def_readonly("squeeze", &GraspResult::squeeze, "[m]")
      .def_readonly("part_left", &GraspResult::part_left,
                    "name of the part the left pad touches ('table' for the table), '' without a contact")
      .def_readonly("part_right", &GraspResult::part_right,
                    "name of the part the right pad touches ('table' for the table), '' without a contact")
      .def_readonly("part_index_left", &GraspResult::part_index_left, "its part index, -1 without a contact")
      .def_readonly("part_index_right", &GraspResult::part_index_right, "its part index, -1 without a contact")
      .def_property_readonly("collision_box", [](const GraspResult& r) { return r.collision.box; })
      .def_property_readonly("collision_object", [](const GraspResult& r) -> py::object {
        return r.collision.hit ? py::object(py::int_(r.collision.object)) : py::object(py::none());
      })
      .def_property_readonly("collision_part", [](const GraspResult& r) -> py::object {
        return r.collision.hit ? py::object(py::int_(r.collision.part)) : py::object(py::none());
      })
      .def_property_readonly(
          "collision_distance",
          [](const GraspResult& r) -> py::object {
            return r.collision.hit ? py::object(py::float_(r.collision_distance)) : py::object(py::none());
          },
          "[m] how far before the grasp pose, along the approach, the first contact was found "
          "(None without a collision; the step approach_step further back was clear)")
      .def("__repr__", [](const GraspResult& r) {
        return "GraspResult(outcome='" + std::string(to_string(r.outcome)) + "', reason='" + r.reason + "')";
      });

  py::class_<Gripper>(m, "Gripper")
      .def(py::init([](const GripperParams& p) {
             p.validate();
             return Gripper(p);
           }),
           py::arg("params") = GripperParams())
      .def(py::init([](double max_opening) {
             GripperParams p;
             p.max_opening = max_opening;
             p.validate();
             return Gripper(p);
           }),
           py::arg("max_opening"))
      .def_property_readonly("params", [](const Gripper& g) { return g.params(); })
      .def_property_readonly("max_opening", [](const Gripper& g) { return g.params().max_opening; })
      .def(
          "boxes",
          [](const Gripper& g, const py::handle& wrist, double opening) {
            py::list out;
            for (const Obb& b : g.boxes(pose_arg(wrist, "wrist"), opening))
              out.append(py::make_tuple(b.name, pose_out(b.pose), std::vector<double>{b.half.x(), b.half.y(), b.half.z()}));
            return out;
          },
          py::arg("wrist"), py::arg("opening"))
      .def(
          "fingertip",
          [](const Gripper& g, const py::handle& wrist, double opening, bool left) {
            return pose_out(g.fingertip(pose_arg(wrist, "wrist"), opening, left));
          },
          py::arg("wrist"), py::arg("opening"), py::arg("left"))
      .def(
          "collision",
          [](const Gripper& g, const World& w, const py::handle& wrist, double opening) -> py::object {
            const Collision c = find_collision(w, g.boxes(pose_arg(wrist, "wrist"), opening));
            if (!c.hit) return py::none();
            return py::make_tuple(c.box, c.object, c.part);
          },
          py::arg("world"), py::arg("wrist"), py::arg("opening"))
      .def(
          "collisions",
          [](const Gripper& g, const World& w, const py::handle& wrist, double opening) {
            // Each box on its own: collision() names only the first box that hits, and a
            // reactive controller needs to know whether both fingertips touch.
            py::list out;
            for (const Obb& box : g.boxes(pose_arg(wrist, "wrist"), opening)) {
              const Collision c = find_collision(w, {box});
              if (c.hit) out.append(py::make_tuple(c.box, c.object, c.part));
            }
            return out;
          },
          py::arg("world"), py::arg("wrist"), py::arg("opening"),
          "Every box (palm, left_finger, right_finger) that overlaps the table or an object at the wrist\n"
          "pose, as a list of (box, object, part): collision() tested box by box.")
      .def(
          "first_collision",
          [](const Gripper& g, const World& w, const py::handle& wrists, double opening) -> py::object {
            // collision() pose after pose, in order, up to the first hit: the same answers
            // without a Python round trip per pose (a probe's sweep checks ~500 poses).
            DoubleArray a = as_double_array(wrists, "wrists");
            if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
              throw std::invalid_argument("wrists must have shape (N, 4, 4), got shape " + shape_of(a));
            for (py::ssize_t i = 0; i < a.shape(0); ++i) {
              Eigen::Matrix4d m;
              for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) m(r, c) = a.at(i, r, c);
              const Collision c =
                  find_collision(w, g.boxes(rigid_pose(m, "wrists[" + std::to_string(i) + "]"), opening));
              if (c.hit) return py::make_tuple(static_cast<long>(i), c.box, c.object, c.part);
            }
            return py::none();
          },
          py::arg("world"), py::arg("wrists"), py::arg("opening"),
          "The first of the (N, 4, 4) wrist poses at which the gripper (at `opening` [m]) collides, as\n"
          "(index, box, object, part), or None: collision() for each pose in order.")
      .def(
          "hand_cells",
          [](const Gripper& g, const py::handle& wrist, double opening, double resolution,
             double pregrasp_distance) {
            const auto keys = hand_cells(g, pose_arg(wrist, "wrist"), opening, resolution, pregrasp_distance);
            py::array_t<std::int64_t> out({static_cast<py::ssize_t>(keys.size()), py::ssize_t{3}});
            auto o = out.mutable_unchecked<2>();
            for (std::size_t i = 0; i < keys.size(); ++i)
              for (int d = 0; d < 3; ++d) o(static_cast<py::ssize_t>(i), d) = keys[i][static_cast<std::size_t>(d)];
            return out;
          },
          py::arg("wrist"), py::arg("opening"), py::arg("resolution"), py::arg("pregrasp_distance"),
          "The (N, 3) int64 indices of the grid cells (edge `resolution` [m]) whose centres the hand's\n"
          "boxes hold on the approach from `pregrasp_distance` back to `wrist`, distinct, in x-major order\n"
          "(world.hpp hand_cells).");

  m.def(
      "execute_grasp",
      [](const World& w, const Gripper& g, const py::handle& wrist, int target, const GraspParams& gp,
         const Reachability& r) {
        gp.validate();
        r.validate();
        return execute_grasp(w, g, pose_arg(wrist, "wrist"), target, gp, r);
      },
      py::arg("world"), py::arg("gripper"), py::arg("wrist"), py::arg("target"),
      py::arg("params") = GraspParams(), py::arg("reach") = Reachability());

  // Fingertip sensors (sensors.hpp). Results are bound classes; the time sampling and the
  // motions live in python/pretouch/world/sensors.py.
  py::class_<SeashellParams>(m, "SeashellParams", "How the pipe opening is sampled by rays (sensors.hpp).")
      .def(py::init<>())
      .def_readwrite("pipe_radius", &SeashellParams::pipe_radius, "[m]")
      .def_readwrite("disk_rings", &SeashellParams::disk_rings)
      .def_readwrite("rays_per_ring", &SeashellParams::rays_per_ring)
      .def_readwrite("extent_rings", &SeashellParams::extent_rings)
      .def_readwrite("extent_max_radius", &SeashellParams::extent_max_radius, "[m]")
      .def_readwrite("extent_tolerance", &SeashellParams::extent_tolerance, "[m]")
      .def_readwrite("max_range", &SeashellParams::max_range, "[m]")
      .def_readwrite("back_offset", &SeashellParams::back_offset, "[m]")
      .def_property(
          "mount", [](const SeashellParams& p) { return std::string(p.mount == SeashellMount::Tip ? "tip" : "pad"); },
          [](SeashellParams& p, const std::string& m) {
            if (m != "pad" && m != "tip") throw pretouch::InputError("mount must be 'pad' or 'tip', got '" + m + "'");
            p.mount = m == "tip" ? SeashellMount::Tip : SeashellMount::Pad;
          },
          "'pad' (the pad face, along the closing direction) or 'tip' (the end face, along the approach)")
      .def_readwrite("tip_inset", &SeashellParams::tip_inset, "[m]")
      .def("validate", &SeashellParams::validate);
  py::class_<BeamParams>(m, "BeamParams", "The IR beam sensor's four beams (sensors.hpp).")
      .def(py::init<>())
      .def_property(
          "x", [](const BeamParams& p) { return std::vector<double>(p.x.begin(), p.x.end()); },
          [](BeamParams& p, const std::vector<double>& x) {
            if (x.size() != 4) pretouch::fail_argument("beam_x", "4 values", x.size());
            std::copy(x.begin(), x.end(), p.x.begin());
          },
          "wrist-frame x of channels 1-4 [m]")
      .def_readwrite("z", &BeamParams::z, "[m]")
      .def_readwrite("transparent_transmission", &BeamParams::transparent_transmission)
      .def_readwrite("clear_byte", &BeamParams::clear_byte)
      .def_readwrite("dark_byte", &BeamParams::dark_byte)
      .def_readwrite("broken_threshold", &BeamParams::broken_threshold)
      .def("validate", &BeamParams::validate);
  py::class_<PressureParams>(m, "PressureParams", "The pad's pressure array (sensors.hpp).")
      .def(py::init<>())
      .def_readwrite("elements_x", &PressureParams::elements_x)
      .def_readwrite("elements_z", &PressureParams::elements_z)
      .def_readwrite("back_offset", &PressureParams::back_offset, "[m]")
      .def("validate", &PressureParams::validate);

  py::class_<SeashellGeometry>(m, "SeashellGeometry",
                               "What the pipe opening sees; distances signed [m], inf: nothing.")
      .def_property_readonly("origin", [](const SeashellGeometry& g) { return vec3_out(g.origin); })
      .def_property_readonly("direction", [](const SeashellGeometry& g) { return vec3_out(g.direction); })
      .def_readonly("distance_mean", &SeashellGeometry::distance_mean, "[m]")
      .def_readonly("distance_min", &SeashellGeometry::distance_min, "[m]")
      .def_readonly("distance_center", &SeashellGeometry::distance_center, "[m]")
      .def_readonly("hit_fraction", &SeashellGeometry::hit_fraction)
      .def_readonly("object", &SeashellGeometry::object)
      .def_readonly("part", &SeashellGeometry::part)
      .def_readonly("obstacle_radius", &SeashellGeometry::obstacle_radius, "[m], inf: beyond 25 mm")
      .def_readonly("absorption", &SeashellGeometry::absorption)
      .def_readonly("porosity", &SeashellGeometry::porosity)
      .def_property_readonly("hit", &SeashellGeometry::hit);

  py::class_<SeashellGeometryTrack>(m, "SeashellGeometryTrack",
                                    "SeashellGeometry at N poses, one array of N (origin, direction: (N, 3)) per field.")
      .def("__len__", [](const SeashellGeometryTrack& t) { return t.poses.size(); })
      .def_property_readonly("origin", [](const SeashellGeometryTrack& t) {
        return track_vectors(t, [](const SeashellGeometry& g) { return g.origin; });
      }, "[m], (N, 3)")
      .def_property_readonly("direction", [](const SeashellGeometryTrack& t) {
        return track_vectors(t, [](const SeashellGeometry& g) { return g.direction; });
      }, "unit, (N, 3)")
#define PRETOUCH_TRACK_COLUMN(T, field, doc)                                                    \
  .def_property_readonly(#field, [](const SeashellGeometryTrack& t) {                           \
    return track_column<T>(t, [](const SeashellGeometry& g) { return g.field; });              \
  }, doc)
      PRETOUCH_TRACK_COLUMN(double, distance_mean, "[m]")
      PRETOUCH_TRACK_COLUMN(double, distance_min, "[m]")
      PRETOUCH_TRACK_COLUMN(double, distance_center, "[m]")
      PRETOUCH_TRACK_COLUMN(double, hit_fraction, "")
      PRETOUCH_TRACK_COLUMN(std::int32_t, object, "")
      PRETOUCH_TRACK_COLUMN(std::int32_t, part, "")
      PRETOUCH_TRACK_COLUMN(double, obstacle_radius, "[m], inf: beyond 25 mm")
      PRETOUCH_TRACK_COLUMN(double, absorption, "")
      PRETOUCH_TRACK_COLUMN(double, porosity, "");
#undef PRETOUCH_TRACK_COLUMN

  py::class_<BeamReadings>(m, "BeamReadings", "The four IR beams, channels 1-4, each an array of 4.")
      .def_property_readonly("transmission", [](const BeamReadings& b) {
        return beam_column<double>(b, [](const BeamReading& r) { return r.transmission; });
      })
      .def_property_readonly("byte", [](const BeamReadings& b) {
        return beam_column<std::int32_t>(b, [](const BeamReading& r) { return r.byte; });
      })
      .def_property_readonly("broken", [](const BeamReadings& b) {
        return beam_column<bool>(b, [](const BeamReading& r) { return r.broken; });
      })
      .def_property_readonly("surfaces", [](const BeamReadings& b) {
        return beam_column<std::int32_t>(b, [](const BeamReading& r) { return r.surfaces; });
      })
      .def_property_readonly("object", [](const BeamReadings& b) {
        return beam_column<std::int32_t>(b, [](const BeamReading& r) { return r.object; });
      });

  py::class_<PadReading>(m, "PadPressure", "One pad's contact force.")
      .def_property_readonly("elements", [](const PadReading& r) {
        py::array_t<double> el({py::ssize_t(r.elements_x), py::ssize_t(r.elements_z)});
        std::copy(r.pad.elements.begin(), r.pad.elements.end(), el.mutable_data());
        return el;
      }, "force per element [N], shape (elements_x, elements_z)")
      .def_property_readonly("total", [](const PadReading& r) { return r.pad.total; }, "[N]")
      .def_property_readonly("penetration", [](const PadReading& r) { return r.pad.penetration; }, "[m]")
      .def_property_readonly("crushed", [](const PadReading& r) { return r.pad.crushed; })
      .def_property_readonly("object", [](const PadReading& r) { return r.pad.object; })
      .def_property_readonly("part", [](const PadReading& r) { return r.pad.part; });

  auto seashell_params = [](double pipe_radius, int disk_rings, int rays_per_ring, int extent_rings,
                            double extent_max_radius, double extent_tolerance, double max_range, double back_offset,
                            const std::string& mount = "pad", double tip_inset = SeashellParams().tip_inset) {
    SeashellParams p;
    if (mount == "pad") {
      p.mount = SeashellMount::Pad;
    } else if (mount == "tip") {
      p.mount = SeashellMount::Tip;
    } else {
      throw pretouch::InputError("mount must be 'pad' or 'tip', got '" + mount + "'");
    }
    p.tip_inset = tip_inset;
    p.pipe_radius = pipe_radius;
    p.disk_rings = disk_rings;
    p.rays_per_ring = rays_per_ring;
    p.extent_rings = extent_rings;
    p.extent_max_radius = extent_max_radius;
    p.extent_tolerance = extent_tolerance;
    p.max_range = max_range;
    p.back_offset = back_offset;
    p.validate();
    return p;
  };
  const SeashellParams sp;
  m.def(
      "seashell_geometry",
      [=](const World& w, const Gripper& g, const py::handle& wrist, double opening, bool left, double pipe_radius,
          int disk_rings, int rays_per_ring, int extent_rings, double extent_max_radius, double extent_tolerance,
          double max_range, double back_offset, const std::string& mount, double tip_inset) {
        const SeashellParams p = seashell_params(pipe_radius, disk_rings, rays_per_ring, extent_rings,
                                                 extent_max_radius, extent_tolerance, max_range, back_offset,
                                                 mount, tip_inset);
        return seashell_geometry(w, g, pose_arg(wrist, "wrist"), opening, left, p);
      },
      py::arg("world"), py::arg("gripper"), py::arg("wrist"), py::arg("opening"), py::arg("left"),
      py::arg("pipe_radius") = sp.pipe_radius, py::arg("disk_rings") = sp.disk_rings,
      py::arg("rays_per_ring") = sp.rays_per_ring, py::arg("extent_rings") = sp.extent_rings,
      py::arg("extent_max_radius") = sp.extent_max_radius, py::arg("extent_tolerance") = sp.extent_tolerance,
      py::arg("max_range") = sp.max_range, py::arg("back_offset") = sp.back_offset, py::arg("mount") = "pad",
      py::arg("tip_inset") = sp.tip_inset);
  m.def(
      "seashell_geometry_track",
      [=](const World& w, const Gripper& g, const py::handle& wrists, double opening, bool left, double pipe_radius,
          int disk_rings, int rays_per_ring, int extent_rings, double extent_max_radius, double extent_tolerance,
          double max_range, double back_offset, const std::string& mount, double tip_inset) {
        const SeashellParams p = seashell_params(pipe_radius, disk_rings, rays_per_ring, extent_rings,
                                                 extent_max_radius, extent_tolerance, max_range, back_offset,
                                                 mount, tip_inset);
        DoubleArray a = as_double_array(wrists, "wrists");
        if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
          throw pretouch::InputError("wrists must have shape (N, 4, 4), got shape " + shape_of(a));
        SeashellGeometryTrack t;
        t.poses.reserve(static_cast<std::size_t>(a.shape(0)));
        for (py::ssize_t i = 0; i < a.shape(0); ++i) {
          Eigen::Matrix4d m4;
          for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m4(r, c) = a.at(i, r, c);
          t.poses.push_back(
              seashell_geometry(w, g, rigid_pose(m4, "wrists[" + std::to_string(i) + "]"), opening, left, p));
        }
        return t;
      },
      py::arg("world"), py::arg("gripper"), py::arg("wrists"), py::arg("opening"), py::arg("left"),
      py::arg("pipe_radius") = sp.pipe_radius, py::arg("disk_rings") = sp.disk_rings,
      py::arg("rays_per_ring") = sp.rays_per_ring, py::arg("extent_rings") = sp.extent_rings,
      py::arg("extent_max_radius") = sp.extent_max_radius, py::arg("extent_tolerance") = sp.extent_tolerance,
      py::arg("max_range") = sp.max_range, py::arg("back_offset") = sp.back_offset, py::arg("mount") = "pad",
      py::arg("tip_inset") = sp.tip_inset,
      "seashell_geometry at each of the (N, 4, 4) wrist poses (one opening [m]), as a SeashellGeometryTrack.");
  m.def(
      "seashell_geometry_at",
      [=](const World& w, const py::handle& origin, const py::handle& direction, double pipe_radius, int disk_rings,
          int rays_per_ring, int extent_rings, double extent_max_radius, double extent_tolerance, double max_range,
          double back_offset) {
        const SeashellParams p = seashell_params(pipe_radius, disk_rings, rays_per_ring, extent_rings,
                                                 extent_max_radius, extent_tolerance, max_range, back_offset);
        return seashell_geometry(w, vec3_arg(origin, "origin"), vec3_arg(direction, "direction"), p);
      },
      py::arg("world"), py::arg("origin"), py::arg("direction"), py::arg("pipe_radius") = sp.pipe_radius,
      py::arg("disk_rings") = sp.disk_rings, py::arg("rays_per_ring") = sp.rays_per_ring,
      py::arg("extent_rings") = sp.extent_rings, py::arg("extent_max_radius") = sp.extent_max_radius,
      py::arg("extent_tolerance") = sp.extent_tolerance, py::arg("max_range") = sp.max_range,
      py::arg("back_offset") = sp.back_offset);

  const BeamParams bp;
  m.def(
      "ir_beams",
      [](const World& w, const Gripper& g, const py::handle& wrist, double opening, const py::handle& x, double z,
         double transparent_transmission, double clear_byte, double dark_byte, double broken_threshold) {
        BeamParams p;
        DoubleArray xa = vector_arg(x, "beam_x");
        if (xa.size() != 4) throw std::invalid_argument("beam_x must have 4 elements, got " + std::to_string(xa.size()));
        for (std::size_t i = 0; i < 4; ++i) p.x[i] = xa.data()[i];
        p.z = z;
        p.transparent_transmission = transparent_transmission;
        p.clear_byte = clear_byte;
        p.dark_byte = dark_byte;
        p.broken_threshold = broken_threshold;
        return BeamReadings{ir_beams(w, g, pose_arg(wrist, "wrist"), opening, p)};
      },
      py::arg("world"), py::arg("gripper"), py::arg("wrist"), py::arg("opening"),
      py::arg("beam_x") = std::vector<double>(bp.x.begin(), bp.x.end()), py::arg("beam_z") = bp.z,
      py::arg("transparent_transmission") = bp.transparent_transmission, py::arg("clear_byte") = bp.clear_byte,
      py::arg("dark_byte") = bp.dark_byte, py::arg("broken_threshold") = bp.broken_threshold);

  const PressureParams pp;
  m.def(
      "pad_pressure",
      [](const World& w, const Gripper& g, const py::handle& wrist, double opening, bool left, int elements_x,
         int elements_z, double back_offset) {
        PressureParams p;
        p.elements_x = elements_x;
        p.elements_z = elements_z;
        p.back_offset = back_offset;
        return PadReading{pad_pressure(w, g, pose_arg(wrist, "wrist"), opening, left, p), elements_x, elements_z};
      },
      py::arg("world"), py::arg("gripper"), py::arg("wrist"), py::arg("opening"), py::arg("left"),
      py::arg("elements_x") = pp.elements_x, py::arg("elements_z") = pp.elements_z,
      py::arg("back_offset") = pp.back_offset);

  m.def(
      "high_pass",
      [](const py::handle& x, double tau, double dt) {
        DoubleArray a = vector_arg(x, "x");
        HighPass hp(tau, dt);
        std::vector<double> in(a.data(), a.data() + a.size());
        for (std::size_t i = 0; i < in.size(); ++i)
          if (!std::isfinite(in[i])) throw std::invalid_argument("x must be finite, x[" + std::to_string(i) + "] is not");
        const std::vector<double> y = hp.filter(in);
        py::array_t<double> out(py::ssize_t(y.size()));
        std::copy(y.begin(), y.end(), out.mutable_data());
        return out;
      },
      py::arg("x"), py::arg("tau"), py::arg("dt"));
}
