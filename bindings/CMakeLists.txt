# pybind11 module pretouch._core: one source file per core area.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core MODULE
  module.cpp
  acoustics.cpp
  dsp.cpp
  mapping.cpp
  perception.cpp
  sim.cpp
  world.cpp
  grasping.cpp
  haptics.cpp
)
target_link_libraries(_core PRIVATE pretouch::core)
target_compile_definitions(_core PRIVATE PRETOUCH_VERSION="${PROJECT_VERSION}")
pretouch_set_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION pretouch)
