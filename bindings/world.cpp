// Bindings of pretouch/world: meshes, materials, the Embree scene, the depth camera and
// the gripper and its sensors. Poses cross as (4, 4) float64 homogeneous matrices (frame -> world).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "arrays.hpp"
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
using pretouch::bindings::shape_of;
using pretouch::bindings::vector_arg;

namespace {

Eigen::Isometry3d pose_arg(const py::handle& obj, const char* name) {
  DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw std::invalid_argument(std::string(name) + " must have shape (4, 4), got shape " + shape_of(a));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = a.at(r, c);
  if (!m.allFinite()) throw std::invalid_argument(std::string(name) + " must be finite");
  if (!m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9))
    throw std::invalid_argument(std::string(name) + " must have last row [0, 0, 0, 1]");
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || r.determinant() < 0)
    throw std::invalid_argument(std::string(name) + " must be a rigid transform (orthonormal rotation, det +1)");
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = r;
  p.translation() = m.topRightCorner<3, 1>();
  return p;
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

py::dict grasp_out(const GraspResult& r) {
  py::dict d;
  d["outcome"] = to_string(r.outcome);
  d["reason"] = r.reason;
  d["object"] = r.object;
  d["width"] = r.width;
  auto v = [](const Eigen::Vector3d& x) {
    py::array_t<double> a(3);
    std::copy(x.data(), x.data() + 3, a.mutable_data());
    return a;
  };
  d["contact_left"] = v(r.contact_left);
  d["contact_right"] = v(r.contact_right);
  d["normal_left"] = v(r.normal_left);
  d["normal_right"] = v(r.normal_right);
  d["cone_angle_left"] = r.cone_angle_left;
  d["cone_angle_right"] = r.cone_angle_right;
  d["friction"] = r.friction;
  d["normal_force"] = r.normal_force;
  d["squeeze"] = r.squeeze;
  d["collision_box"] = r.collision.box;
  d["collision_object"] = r.collision.hit ? py::object(py::int_(r.collision.object)) : py::object(py::none());
  return d;
}

}  // namespace

void pybind_world(py::module_& m) {
  // The coordinate range the world accepts [m] (scene files check against it).
  m.attr("MAX_COORDINATE") = pretouch::world::kMaxCoordinate;
  m.attr("TABLE") = kTable;
  m.attr("NOTHING") = kNothing;

  m.def("make_box", [](double sx, double sy, double sz) { return mesh_out(make_box(sx, sy, sz)); },
        py::arg("sx"), py::arg("sy"), py::arg("sz"));
  m.def("make_frustum",
        [](double rb, double rt, double h, int n) { return mesh_out(make_frustum(rb, rt, h, n)); },
        py::arg("r_bottom"), py::arg("r_top"), py::arg("height"), py::arg("segments") = 32);
  m.def("make_cylinder", [](double r, double h, int n) { return mesh_out(make_cylinder(r, h, n)); },
        py::arg("radius"), py::arg("height"), py::arg("segments") = 32);
  m.def("make_gable_box",
        [](double sx, double sy, double bh, double gh, double fh, double ft) {
          return mesh_out(make_gable_box(sx, sy, bh, gh, fh, ft));
        },
        py::arg("sx"), py::arg("sy"), py::arg("body_height"), py::arg("gable_height"),
        py::arg("fin_height") = 0.01, py::arg("fin_thickness") = 0.004);
  m.def("make_studded_brick",
        [](double sx, double sy, double sz, int nx, int ny, double r, double h, int n) {
          return mesh_out(make_studded_brick(sx, sy, sz, nx, ny, r, h, n));
        },
        py::arg("sx"), py::arg("sy"), py::arg("sz"), py::arg("nx"), py::arg("ny"),
        py::arg("stud_radius") = 0.0024, py::arg("stud_height") = 0.0017, py::arg("segments") = 16);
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
           py::arg("name") = "diffuse", py::arg("optical") = "diffuse",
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
           py::arg("table_height") = 0.75, py::arg("table_center") = std::vector<double>{0.0, 0.0},
           py::arg("table_size") = std::vector<double>{1.2, 0.8}, py::arg("table_thickness") = 0.03,
           py::arg("table_material") = Material())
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
              if (p.size() != 4) throw std::invalid_argument(where + " must be (name, vertices, triangles, material)");
              Part part;
              part.name = p[0].cast<std::string>();
              part.mesh = mesh_arg(p[1], p[2], where);
              part.material = p[3].cast<Material>();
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
            py::dict r;
            r["distance"] = dist;
            r["points"] = pts;
            r["normals"] = nrm;
            r["object"] = obj;
            r["part"] = part;
            return r;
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
           py::arg("width") = 640, py::arg("height") = 480, py::arg("fx") = 525.0, py::arg("fy") = 525.0,
           py::arg("cx") = 319.5, py::arg("cy") = 239.5, py::arg("min_range") = 0.5, py::arg("max_range") = 4.0,
           py::arg("noise_k") = 1.6e-3, py::arg("disparity_step") = 0.125, py::arg("baseline") = 0.075,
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
            py::array_t<double> pts({h, wd, py::ssize_t(3)});
            std::copy(f.points.begin(), f.points.end(), pts.mutable_data());
            py::array_t<std::uint8_t> st({h, wd});
            for (std::size_t i = 0; i < f.status.size(); ++i) st.mutable_data()[i] = static_cast<std::uint8_t>(f.status[i]);
            py::array_t<std::int32_t> lb({h, wd});
            std::copy(f.labels.begin(), f.labels.end(), lb.mutable_data());
            return py::make_tuple(pts, st, lb);
          },
          py::arg("world"), py::arg("pose"), py::arg("seed"));

  m.def("look_at",
        [](const py::handle& eye, const py::handle& target, const py::handle& up) {
          return pose_out(look_at(vec3_arg(eye, "eye"), vec3_arg(target, "target"), vec3_arg(up, "up")));
        },
        py::arg("eye"), py::arg("target"), py::arg("up") = std::vector<double>{0.0, 0.0, 1.0});

  py::class_<Gripper>(m, "Gripper")
      .def(py::init([](double max_opening) {
             GripperParams p;
             p.max_opening = max_opening;
             return Gripper(p);
           }),
           py::arg("max_opening") = 0.09)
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
          py::arg("world"), py::arg("wrist"), py::arg("opening"));

  m.def(
      "execute_grasp",
      [](const World& w, const Gripper& g, const py::handle& wrist, int target, double opening,
         double pregrasp_distance, double effort, double torsion_radius, const py::handle& shoulder,
         double max_reach, double min_reach) {
        GraspParams gp;
        gp.opening = opening;
        gp.pregrasp_distance = pregrasp_distance;
        gp.effort = effort;
        gp.torsion_radius = torsion_radius;
        Reachability r;
        r.shoulder = vec3_arg(shoulder, "shoulder");
        r.max_reach = max_reach;
        r.min_reach = min_reach;
        return grasp_out(execute_grasp(w, g, pose_arg(wrist, "wrist"), target, gp, r));
      },
      py::arg("world"), py::arg("gripper"), py::arg("wrist"), py::arg("target"), py::arg("opening") = 0.09,
      py::arg("pregrasp_distance") = 0.10, py::arg("effort") = 25.0, py::arg("torsion_radius") = 0.005,
      py::arg("shoulder") = std::vector<double>{-0.6, -0.188, 0.95}, py::arg("max_reach") = 0.82,
      py::arg("min_reach") = 0.25);

  // Fingertip sensors (sensors.hpp). Results cross as dicts of plain values; the time
  // sampling and the motions live in python/pretouch/world/sensors.py.
  auto geometry_out = [](const SeashellGeometry& g) {
    py::dict d;
    d["origin"] = std::vector<double>{g.origin.x(), g.origin.y(), g.origin.z()};
    d["direction"] = std::vector<double>{g.direction.x(), g.direction.y(), g.direction.z()};
    d["distance_mean"] = g.distance_mean;
    d["distance_min"] = g.distance_min;
    d["distance_center"] = g.distance_center;
    d["hit_fraction"] = g.hit_fraction;
    d["object"] = g.object;
    d["part"] = g.part;
    d["obstacle_radius"] = g.obstacle_radius;
    d["absorption"] = g.absorption;
    d["porosity"] = g.porosity;
    return d;
  };
  auto seashell_params = [](double pipe_radius, int disk_rings, int rays_per_ring, int extent_rings,
                            double extent_max_radius, double extent_tolerance, double max_range, double back_offset) {
    SeashellParams p;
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
          double max_range, double back_offset) {
        const SeashellParams p = seashell_params(pipe_radius, disk_rings, rays_per_ring, extent_rings,
                                                 extent_max_radius, extent_tolerance, max_range, back_offset);
        return geometry_out(seashell_geometry(w, g, pose_arg(wrist, "wrist"), opening, left, p));
      },
      py::arg("world"), py::arg("gripper"), py::arg("wrist"), py::arg("opening"), py::arg("left"),
      py::arg("pipe_radius") = sp.pipe_radius, py::arg("disk_rings") = sp.disk_rings,
      py::arg("rays_per_ring") = sp.rays_per_ring, py::arg("extent_rings") = sp.extent_rings,
      py::arg("extent_max_radius") = sp.extent_max_radius, py::arg("extent_tolerance") = sp.extent_tolerance,
      py::arg("max_range") = sp.max_range, py::arg("back_offset") = sp.back_offset);
  m.def(
      "seashell_geometry_at",
      [=](const World& w, const py::handle& origin, const py::handle& direction, double pipe_radius, int disk_rings,
          int rays_per_ring, int extent_rings, double extent_max_radius, double extent_tolerance, double max_range,
          double back_offset) {
        const SeashellParams p = seashell_params(pipe_radius, disk_rings, rays_per_ring, extent_rings,
                                                 extent_max_radius, extent_tolerance, max_range, back_offset);
        return geometry_out(seashell_geometry(w, vec3_arg(origin, "origin"), vec3_arg(direction, "direction"), p));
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
        const std::array<BeamReading, 4> r = ir_beams(w, g, pose_arg(wrist, "wrist"), opening, p);
        py::array_t<double> transmission(4);
        py::array_t<std::int32_t> byte(4), surfaces(4), object(4);
        py::array_t<bool> broken(4);
        for (std::size_t i = 0; i < 4; ++i) {
          transmission.mutable_data()[i] = r[i].transmission;
          byte.mutable_data()[i] = r[i].byte;
          surfaces.mutable_data()[i] = r[i].surfaces;
          object.mutable_data()[i] = r[i].object;
          broken.mutable_data()[i] = r[i].broken;
        }
        py::dict d;
        d["transmission"] = transmission;
        d["byte"] = byte;
        d["broken"] = broken;
        d["surfaces"] = surfaces;
        d["object"] = object;
        return d;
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
        const PadPressure r = pad_pressure(w, g, pose_arg(wrist, "wrist"), opening, left, p);
        py::array_t<double> el({py::ssize_t(elements_x), py::ssize_t(elements_z)});
        std::copy(r.elements.begin(), r.elements.end(), el.mutable_data());
        py::dict d;
        d["elements"] = el;
        d["total"] = r.total;
        d["penetration"] = r.penetration;
        d["crushed"] = r.crushed;
        d["object"] = r.object;
        d["part"] = r.part;
        return d;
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
