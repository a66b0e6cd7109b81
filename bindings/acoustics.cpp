// Bindings of pretouch/acoustics: the pipe geometry and vectorized f0(h), h(f0).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <complex>

#include "arrays.hpp"
#include "pretouch/acoustics/pipe.hpp"

namespace py = pybind11;
using namespace pretouch::acoustics;
using pretouch::bindings::as_double_array;
using pretouch::bindings::DoubleArray;

namespace {

// Applies f elementwise over an array of any shape, returning float64 of that shape.
// NaN inputs are rejected here; the scalar functions reject the rest (h <= 0, ...).
template <typename F>
py::array_t<double> map_array(const py::handle& values, const char* name, F f) {
  DoubleArray in = as_double_array(values, name);
  py::array_t<double> out(std::vector<py::ssize_t>(in.shape(), in.shape() + in.ndim()));
  const double* src = in.data();
  double* dst = out.mutable_data();
  for (py::ssize_t i = 0; i < in.size(); ++i) {
    if (std::isnan(src[i])) throw std::invalid_argument(std::string(name) + " must not be NaN");
    dst[i] = f(src[i]);
  }
  return out;
}

}  // namespace

void pybind_acoustics(py::module_& m) {
  py::enum_<Termination>(m, "Termination")
      .value("UNFLANGED", Termination::Unflanged)
      .value("INFINITE_FLANGE", Termination::InfiniteFlange)
      .value("BAFFLED_PISTON", Termination::BaffledPiston)
      .value("FINITE_FLANGE", Termination::FiniteFlange);

  py::class_<PipeGeometry>(m, "PipeGeometry")
      .def(py::init<>())
      .def_readwrite("length", &PipeGeometry::length, "pipe length L [m]")
      .def_readwrite("radius", &PipeGeometry::radius, "inner radius a [m]")
      .def_readwrite("wall_thickness", &PipeGeometry::wall_thickness, "wall thickness w [m]")
      .def_readwrite("termination", &PipeGeometry::termination)
      .def_readwrite("flange_radius", &PipeGeometry::flange_radius, "flange radius b [m]")
      .def_readwrite("speed_of_sound", &PipeGeometry::speed_of_sound, "c [m/s]")
      .def("validate", [](const PipeGeometry& g) { validate(g); });

  py::class_<DesignCheck>(m, "DesignCheck")
      .def_readonly("frequency", &DesignCheck::frequency)
      .def_readonly("ka", &DesignCheck::ka)
      .def_readonly("kl", &DesignCheck::kl)
      .def_readonly("plane_wave", &DesignCheck::plane_wave)
      .def_readonly("lumped_element", &DesignCheck::lumped_element)
      .def_readonly("warnings", &DesignCheck::warnings);

  m.attr("SPEED_OF_SOUND_20C") = kSpeedOfSound20C;
  m.attr("UNFLANGED_END_CORRECTION") = kUnflangedEndCorrection;
  m.attr("INFINITE_FLANGE_END_CORRECTION") = kInfiniteFlangeEndCorrection;
  m.attr("BAFFLED_PISTON_END_CORRECTION") = kBaffledPistonEndCorrection;
  m.attr("PLANE_WAVE_LIMIT_KA") = kPlaneWaveLimitKa;
  m.attr("LUMPED_ELEMENT_KL") = kLumpedElementKL;

  m.def("radiation_end_correction", &radiation_end_correction, py::arg("geometry"));
  m.def(
      "obstacle_end_correction",
      [](const py::handle& distance, double radius, double wall_thickness, double obstacle_radius) {
        return map_array(distance, "distance", [&](double h) {
          return obstacle_end_correction(h, radius, wall_thickness, obstacle_radius);
        });
      },
      py::arg("distance"), py::arg("radius"), py::arg("wall_thickness"), py::arg("obstacle_radius"));
  m.def(
      "effective_length",
      [](const PipeGeometry& g, const py::handle& distance, double d) {
        validate(g);
        return map_array(distance, "distance", [&](double h) { return effective_length(g, h, d); });
      },
      py::arg("geometry"), py::arg("distance"), py::arg("obstacle_radius"));
  m.def(
      "resonance_frequency",
      [](const PipeGeometry& g, const py::handle& distance, double d) {
        validate(g);
        return map_array(distance, "distance",
                         [&](double h) { return resonance_frequency(g, h, d); });
      },
      py::arg("geometry"), py::arg("distance"), py::arg("obstacle_radius"));
  m.def(
      "distance_from_frequency",
      [](const PipeGeometry& g, const py::handle& frequency, double d) {
        validate(g);
        return map_array(frequency, "frequency",
                         [&](double f) { return distance_from_frequency(g, f, d); });
      },
      py::arg("geometry"), py::arg("frequency"), py::arg("obstacle_radius"));
  m.def(
      "transfer_function",
      [](const PipeGeometry& g, const py::handle& frequency, double h, double d, double extra) {
        validate(g);
        DoubleArray f = as_double_array(frequency, "frequency");
        py::array_t<std::complex<double>> out(std::vector<py::ssize_t>(f.shape(), f.shape() + f.ndim()));
        for (py::ssize_t i = 0; i < f.size(); ++i) {
          const auto [re, im] = transfer_function(g, f.data()[i], h, d, extra);
          out.mutable_data()[i] = {re, im};
        }
        return out;
      },
      py::arg("geometry"), py::arg("frequency"), py::arg("distance"), py::arg("obstacle_radius"),
      py::arg("extra_attenuation"));
  m.def("check_design", &check_design, py::arg("geometry"), py::arg("distance"),
        py::arg("obstacle_radius"));
}
