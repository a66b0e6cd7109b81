# pretouch: C++17 core (acoustics, DSP, mapping, perception, ...), pybind11 bindings,
# firmware host harnesses and their tests. scikit-build-core drives this file for
# `pip install`; `make test` drives the same file with PRETOUCH_BUILD_TESTS=ON.
cmake_minimum_required(VERSION 3.18)
project(pretouch VERSION 0.1.0 LANGUAGES C CXX)

option(PRETOUCH_BUILD_PYTHON "Build the pybind11 module pretouch._core" ON)
option(PRETOUCH_BUILD_TESTS "Build the GoogleTest units and register them with ctest" OFF)
option(PRETOUCH_BUILD_FIRMWARE "Build the firmware host harnesses (and AVR images when avr-gcc exists)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(PretouchWarnings)
include(PretouchDependencies)
if(PRETOUCH_BUILD_TESTS)
  enable_testing()  # before any add_subdirectory, so every directory's tests register
endif()

add_subdirectory(cpp)
if(PRETOUCH_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
if(PRETOUCH_BUILD_FIRMWARE AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt")
  add_subdirectory(firmware)
endif()
if(PRETOUCH_BUILD_TESTS)
  add_subdirectory(tests)
  if(TARGET pretouch_avr_host)  # the firmware's own tests, kept under tests/ too
    add_subdirectory(tests/firmware)
  endif()
endif()
