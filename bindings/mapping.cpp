// Bindings of pretouch/mapping: the OctoMap-backed occupancy map.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "arrays.hpp"
#include "pretouch/mapping/occupancy_map.hpp"

namespace py = pybind11;
using namespace pretouch::mapping;
using pretouch::bindings::DoubleArray;
using pretouch::bindings::points_arg;
using pretouch::bindings::vector_arg;

namespace {
Point3 point_arg(const py::handle& obj, const char* name) {
  DoubleArray a = vector_arg(obj, name);
  if (a.size() != 3) throw std::invalid_argument(std::string(name) + " must have 3 coordinates (x, y, z)");
  return {a.data()[0], a.data()[1], a.data()[2]};
}
}  // namespace

void pybind_mapping(py::module_& m) {
  py::class_<OccupancyMap>(m, "OccupancyMap")
      .def(py::init<double>(), py::arg("resolution"))
      .def_property_readonly("resolution", &OccupancyMap::resolution)
      .def_property_readonly("leaf_count", &OccupancyMap::leaf_count)
      .def("set_sensor_model", &OccupancyMap::set_sensor_model, py::arg("hit_probability"),
           py::arg("miss_probability"))
      .def("set_clamping", &OccupancyMap::set_clamping, py::arg("min_probability"),
           py::arg("max_probability"))
      .def(
          "insert_scan",
          [](OccupancyMap& map, const py::handle& points_obj, const py::handle& origin_obj,
             double max_range) {
            DoubleArray p = points_arg(points_obj, "points");
            const Point3 origin = point_arg(origin_obj, "origin");
            std::vector<Point3> points(static_cast<std::size_t>(p.shape(0)));
            for (std::size_t i = 0; i < points.size(); ++i)
              points[i] = {p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]};
            py::gil_scoped_release release;
            map.insert_scan(points, origin, max_range);
          },
          py::arg("points"), py::arg("origin"), py::arg("max_range") = -1.0)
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
            for (py::ssize_t i = 0; i < p.shape(0); ++i)
              out.mutable_at(i) = map.probability(
                  {p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]}, unknown);
            return out;
          },
          py::arg("points"), py::arg("unknown") = 0.5)
      .def("write_binary", &OccupancyMap::write_binary, py::arg("path"))
      .def_static("read_binary", &OccupancyMap::read_binary, py::arg("path"));
}
