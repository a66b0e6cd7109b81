// pretouch._core: the compiled core. Python code imports the public names from the
// pretouch package, which re-exports them; nothing here runs at import beyond
// registering the functions.
#include <pybind11/pybind11.h>

#include <exception>

#include "pretouch/common/errors.hpp"

namespace py = pybind11;

void pybind_acoustics(py::module_& m);
void pybind_dsp(py::module_& m);
void pybind_mapping(py::module_& m);
void pybind_perception(py::module_& m);
void pybind_sim(py::module_& m);
void pybind_world(py::module_& m);
void pybind_grasping(py::module_& m);
void pybind_haptics(py::module_& m);

namespace {

// Raises the Python class pretouch.errors.<name> with the C++ message. The classes live in
// Python (one hierarchy under PretouchError, ValueError for bad input); they are looked up
// when an error is raised, by which time the package has imported pretouch.errors.
void raise_pretouch_error(const char* name, const std::exception& e) {
  py::object cls = py::module_::import("pretouch.errors").attr(name);
  PyErr_SetString(cls.ptr(), e.what());
}

void register_error_translator() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pretouch::PCDError& e) {
      raise_pretouch_error("PCDError", e);
    } catch (const pretouch::WavError& e) {
      raise_pretouch_error("WavError", e);
    } catch (const pretouch::SceneError& e) {
      raise_pretouch_error("SceneError", e);
    } catch (const pretouch::InputError& e) {
      raise_pretouch_error("InputError", e);
    } catch (const pretouch::ConcurrentUseError& e) {
      raise_pretouch_error("ConcurrentUseError", e);
    }
  });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "pretouch compiled core (C++17): acoustics, dsp, sim, mapping, perception, world";
  m.attr("__version__") = PRETOUCH_VERSION;
  register_error_translator();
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
  py::module_ grasping = m.def_submodule("grasping", "object box, cluster grasp planner, grasp stability");
  pybind_grasping(grasping);
  py::module_ haptics = m.def_submodule("haptics", "3-DOF proxy, forbidden-region fixtures, growing cloud");
  pybind_haptics(haptics);
}
