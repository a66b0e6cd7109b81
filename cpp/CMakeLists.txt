# The C++ core: one static library, knows nothing of Python. Each area lists its own
# sources; a new area adds one block here and one header folder under include/pretouch.
add_library(pretouch_core STATIC
  # common: FFTW planning shared by dsp and sim (one mutex, one flag, checked sizes)
  src/common/fftw_planner.cpp
  # acoustics: closed-open pipe physics (thesis 3.2)
  src/acoustics/pipe.cpp
  # dsp: Welch PSD, spectral subtraction, smoothing, peak refinement, streaming (3.3.5)
  src/dsp/window.cpp
  src/dsp/welch.cpp
  src/dsp/spectrum.cpp
  src/dsp/peak.cpp
  src/dsp/metrics.cpp
  src/dsp/seashell_estimator.cpp
  # mapping: OctoMap occupancy, Kinect / pretouch inverse models, priors (chapter 5)
  src/mapping/map_params.cpp
  src/mapping/occupancy_map.cpp
  src/mapping/scan_integrator.cpp
  src/mapping/priors.cpp
  src/mapping/pretouch_model.cpp
  # perception: PCL clouds and files (chapters 4-5)
  src/perception/cloud_io.cpp
  src/perception/tabletop.cpp
  src/perception/shadows.cpp
  # sim: the seashell signal chain (noise, cavity, microphone, amplifier, ADC)
  src/sim/noise.cpp
  src/sim/chain.cpp
  # world: scenes, Embree ray casting, Kinect-like camera, PR2-like gripper
  src/world/mesh.cpp
  src/world/material.cpp
  src/world/world.cpp
  src/world/camera.cpp
  src/world/gripper.cpp
  src/world/sensors.cpp
)
add_library(pretouch::core ALIAS pretouch_core)
target_include_directories(pretouch_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pretouch_core
  PUBLIC Eigen3::Eigen
  PRIVATE FFTW3::fftw3 pcl_common pcl_io pcl_filters pcl_features pcl_segmentation
          pcl_sample_consensus pcl_search pcl_kdtree pretouch_octomap embree)
# PCL 1.13 is compiled as C++14. In C++17 Eigen switches to over-aligned operator new,
# so objects allocated in our code and freed in PCL's (or the reverse) would use
# mismatched allocators. Keep Eigen's C++14 behaviour in every TU that sees Eigen.
target_compile_definitions(pretouch_core PUBLIC EIGEN_HAS_CXX17_OVERALIGN=0)
pretouch_set_warnings(pretouch_core)
# Position-independent code lets every global function be interposed, so GCC calls even a
# same-file helper (the noise generator's next(), a draw per audio sample) through the PLT
# and never inlines it; the core is linked statically and interposes nothing.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(pretouch_core PRIVATE -fno-semantic-interposition)
endif()
# world: the Embree major version selects the header and API (src/world/embree_compat.hpp).
set_source_files_properties(src/world/world.cpp PROPERTIES
  COMPILE_DEFINITIONS "PRETOUCH_EMBREE_MAJOR=${PRETOUCH_EMBREE_MAJOR}")
# glibc's vector math library gives the spectral subtraction vectorized logarithms.
find_library(PRETOUCH_LIBMVEC mvec)
if(PRETOUCH_LIBMVEC AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_link_libraries(pretouch_core PRIVATE ${PRETOUCH_LIBMVEC})
  target_compile_definitions(pretouch_core PRIVATE PRETOUCH_HAVE_LIBMVEC=1)
endif()
# grasping: weighted-PCA object box, the cluster grasp planner, grasp stability (chapter 5)
target_sources(pretouch_core PRIVATE
  src/grasping/box.cpp
  src/grasping/planner.cpp
  src/grasping/stability.cpp)
target_link_libraries(pretouch_core PRIVATE pcl_kdtree)
# haptics: the 3-DOF god-object proxy on a growing voxel-hashed sphere cloud (chapter 6)
target_sources(pretouch_core PRIVATE
  src/haptics/cloud.cpp
  src/haptics/proxy.cpp)
