// pretouch._core: the compiled core. Python code imports the public names from the
// pretouch package, which re-exports them; nothing here runs at import beyond
// registering the functions.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void pybind_acoustics(py::module_& m);
void pybind_dsp(py::module_& m);
void pybind_mapping(py::module_& m);
void pybind_perception(py::module_& m);
void pybind_sim(py::module_& m);
void pybind_world(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "pretouch compiled core (C++17: acoustics, dsp, mapping, perception)";
  m.attr("__version__") = PRETOUCH_VERSION;
  py::module_ acoustics = m.def_submodule("acoustics", "closed-open pipe acoustics");
  py::module_ dsp = m.def_submodule("dsp", "seashell signal processing");
  py::module_ mapping = m.def_submodule("mapping", "OctoMap occupancy");
  py::module_ perception = m.def_submodule("perception", "PCL clouds and files");
  pybind_acoustics(acoustics);
  pybind_dsp(dsp);
  pybind_mapping(mapping);
  pybind_perception(perception);
  py::module_ sim = m.def_submodule("sim", "seashell signal-chain simulator");
  pybind_sim(sim);
  py::module_ world = m.def_submodule("world", "scenes, Embree ray casting, depth camera, gripper");
  pybind_world(world);
}
