// Bindings of pretouch/perception: PCD files through PCL.
#include <algorithm>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "arrays.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/perception/cloud_io.hpp"

namespace py = pybind11;
using namespace pretouch::perception;
using pretouch::bindings::as_double_array;
using pretouch::bindings::DoubleArray;
using pretouch::bindings::shape_of;

void pybind_perception(py::module_& m) {
  m.def(
      "save_pcd",
      [](const std::string& path, const py::handle& points_obj, bool binary) {
        // (N, 3) unorganized or (H, W, 3) organized; NaN marks a missing return.
        DoubleArray p = as_double_array(points_obj, "points");
        Cloud cloud;
        if (p.ndim() == 2 && p.shape(1) == 3) {
          cloud.width = static_cast<std::size_t>(p.shape(0));
          cloud.height = 1;
        } else if (p.ndim() == 3 && p.shape(2) == 3) {
          cloud.height = static_cast<std::size_t>(p.shape(0));
          cloud.width = static_cast<std::size_t>(p.shape(1));
        } else {
          throw std::invalid_argument("points must have shape (N, 3) or (H, W, 3), got shape " + shape_of(p));
        }
        cloud.xyz.assign(p.data(), p.data() + p.size());
        for (double v : cloud.xyz)
          if (std::isinf(v)) pretouch::fail_argument("points", "finite or NaN (no inf)", v);
        save_pcd(path, cloud, binary);
      },
      py::arg("path"), py::arg("points"), py::arg("binary") = true);
  m.def(
      "load_pcd",
      [](const std::string& path) {
        Cloud c = load_pcd(path);
        std::vector<py::ssize_t> shape;
        if (c.height > 1)
          shape = {static_cast<py::ssize_t>(c.height), static_cast<py::ssize_t>(c.width), 3};
        else
          shape = {static_cast<py::ssize_t>(c.size()), 3};
        py::array_t<double> out(shape);
        std::copy(c.xyz.begin(), c.xyz.end(), out.mutable_data());
        return out;
      },
      py::arg("path"));
}
