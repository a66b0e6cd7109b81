// pretouch._core.haptics: the growing sphere cloud and the 3-DOF proxy renderer of thesis
// chapter 6. ProxyParams is bound with its C++ defaults (their one home); update() returns
// a bound HapticState. update(), insert() and time_updates() release the GIL, so a Python
// thread can stream points into the cloud while another runs the loop.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>

#include "arrays.hpp"
#include "pretouch/common/errors.hpp"
#include "pretouch/haptics/cloud.hpp"
#include "pretouch/haptics/proxy.hpp"

namespace py = pybind11;
using namespace pretouch::haptics;
using pretouch::InputError;
using pretouch::bindings::as_double_array;
using pretouch::bindings::DoubleArray;
using pretouch::bindings::shape_of;

namespace {

// (N, 3) or (3,) points; non-finite values pass through to the core, which names them.
Eigen::Matrix3Xd cloud_arg(const py::handle& obj, const char* name) {
  DoubleArray a = as_double_array(obj, name);
  if (a.ndim() == 1 && a.shape(0) == 3) return Eigen::Map<const Eigen::Matrix3Xd>(a.data(), 3, 1);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(std::string(name) + " must have shape (N, 3), got shape " + shape_of(a));
  return Eigen::Map<const Eigen::Matrix3Xd>(a.data(), 3, a.shape(0));
}

// A (3,) position; NaN allowed (the renderer turns it into zero force).
Eigen::Vector3d position_arg(const py::handle& obj, const char* name) {
  DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 1 || a.shape(0) != 3)
    throw InputError(std::string(name) + " must have shape (3,), got shape " + shape_of(a));
  return Eigen::Vector3d(a.data()[0], a.data()[1], a.data()[2]);
}

Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> rows_out(const Eigen::Matrix3Xd& m) { return m.transpose(); }

py::tuple nearest_out(long index, double distance) { return py::make_tuple(index, distance); }

}  // namespace

void pybind_haptics(py::module_& m) {
  py::class_<ProxyParams>(m, "ProxyParams",
                          "Proxy and coupling parameters (radius [m], stiffness [N/m], damping [N s/m], "
                          "force_limit [N], max_step [m], max_iterations).")
      .def(py::init<>())
      .def_readwrite("radius", &ProxyParams::radius)
      .def_readwrite("stiffness", &ProxyParams::stiffness)
      .def_readwrite("damping", &ProxyParams::damping)
      .def_readwrite("force_limit", &ProxyParams::force_limit)
      .def_readwrite("max_step", &ProxyParams::max_step)
      .def_readwrite("max_iterations", &ProxyParams::max_iterations)
      .def("validate", &ProxyParams::validate)
      .def("__repr__", [](const ProxyParams& p) {
        return "ProxyParams(radius=" + std::to_string(p.radius) + ", stiffness=" + std::to_string(p.stiffness) +
               ", damping=" + std::to_string(p.damping) + ", force_limit=" + std::to_string(p.force_limit) +
               ", max_step=" + std::to_string(p.max_step) + ", max_iterations=" + std::to_string(p.max_iterations) +
               ")";
      });

  py::class_<HapticState>(m, "HapticState", "One haptic update: hip, proxy [m], force [N] and flags.")
      .def_readonly("hip", &HapticState::hip)
      .def_readonly("proxy", &HapticState::proxy)
      .def_readonly("force", &HapticState::force)
      .def_readonly("valid", &HapticState::valid)
      .def_readonly("saturated", &HapticState::saturated)
      .def_readonly("active_constraints", &HapticState::active_constraints)
      .def_readonly("iterations", &HapticState::iterations)
      .def_readonly("separation", &HapticState::separation);

  py::class_<SphereCloud, std::shared_ptr<SphereCloud>>(m, "SphereCloud",
                                                        "A thread-safe, append-only voxel hash of points [m].")
      .def(py::init<double, double, std::size_t>(), py::arg("cell_size"), py::arg("merge_distance") = 0.0,
           py::arg("reserve_cells") = std::size_t{1} << 16)
      .def(
          "insert",
          [](SphereCloud& c, const py::handle& points) {
            Eigen::Matrix3Xd pts = cloud_arg(points, "points");
            py::gil_scoped_release release;
            return c.insert(pts);
          },
          py::arg("points"))
      .def("__len__", &SphereCloud::size)
      .def_property_readonly("size", &SphereCloud::size)
      .def_property_readonly("cell_size", &SphereCloud::cell_size)
      .def_property_readonly("merge_distance", &SphereCloud::merge_distance)
      .def_property_readonly("points", [](const SphereCloud& c) { return rows_out(c.points()); })
      .def(
          "nearest",
          [](const SphereCloud& c, const py::handle& q) {
            const Eigen::Vector3d v = position_arg(q, "q");
            double d = 0.0;
            long i;
            {
              py::gil_scoped_release release;
              i = c.nearest(v, &d);
            }
            return nearest_out(i, d);
          },
          py::arg("q"))
      .def(
          "nearest_brute_force",
          [](const SphereCloud& c, const py::handle& q) {
            const Eigen::Vector3d v = position_arg(q, "q");
            double d = 0.0;
            long i;
            {
              py::gil_scoped_release release;
              i = c.nearest_brute_force(v, &d);
            }
            return nearest_out(i, d);
          },
          py::arg("q"));

  py::class_<HapticRenderer>(m, "HapticRenderer", "The 3-DOF god-object proxy on a growing sphere cloud.")
      .def(py::init<const ProxyParams&, double>(), py::arg("params") = ProxyParams(),
           py::arg("merge_distance") = 1e-6)
      .def(
          "update",
          [](HapticRenderer& r, const py::handle& hip, double dt) {
            const Eigen::Vector3d h = position_arg(hip, "hip");
            py::gil_scoped_release release;
            return r.update(h, dt);
          },
          py::arg("hip"), py::arg("dt"))
      .def(
          "insert",
          [](HapticRenderer& r, const py::handle& points) {
            Eigen::Matrix3Xd pts = cloud_arg(points, "points");
            py::gil_scoped_release release;
            return r.cloud()->insert(pts);
          },
          py::arg("points"))
      .def("reset", &HapticRenderer::reset)
      .def_property_readonly("params", &HapticRenderer::params)
      .def_property_readonly("cloud", &HapticRenderer::cloud)
      .def_property_readonly("has_proxy", &HapticRenderer::has_proxy)
      .def_property_readonly("proxy", &HapticRenderer::proxy)
      .def(
          "time_updates",
          [](HapticRenderer& r, const py::handle& hips, double dt, double period) {
            Eigen::Matrix3Xd h = cloud_arg(hips, "hips");
            std::vector<std::int64_t> out;
            {
              py::gil_scoped_release release;
              out = r.time_updates(h, dt, period);
            }
            return py::array_t<std::int64_t>(static_cast<py::ssize_t>(out.size()), out.data());
          },
          py::arg("hips"), py::arg("dt"), py::arg("period") = 0.0);
}
