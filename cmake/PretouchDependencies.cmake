# Every Debian dependency the core needs, found once here so that later areas only
# link targets. Install them with `make deps` (apt-get).

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(FFTW3 REQUIRED)

# Debian's PCLConfig pulls VTK (and through it Qt and MPI) into the link interface of
# pcl_io and friends, and configuring then fails on a machine without every VTK module.
# Disabling the VTK lookup gives VTK-free pcl_* targets (docs/reference.md section 8).
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
# perception uses exactly these: io (PCD writer, LZF), filters (voxel grid, outlier
# removal), features (normals), sample_consensus + segmentation (RANSAC plane with normals,
# Euclidean clusters), kdtree + search (neighbours). No surface: the hull is our own 2-D one.
find_package(PCL 1.12 REQUIRED COMPONENTS common io kdtree search sample_consensus
             filters features segmentation)

find_package(octomap 1.9 REQUIRED)
# OctoMap exports plain targets `octomap` and `octomath` with no include directory set on
# them in some Debian builds; wrap them in one interface target.
if(NOT TARGET pretouch_octomap)
  add_library(pretouch_octomap INTERFACE)
  target_include_directories(pretouch_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(pretouch_octomap INTERFACE ${OCTOMAP_LIBRARIES})
endif()

if(PRETOUCH_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# world: Embree ray casting. Debian 12 ships Embree 3.13, Debian 13 Embree 4; both
# export a target `embree`. src/world/embree_compat.hpp hides the API differences.
find_package(embree 4 QUIET)
if(NOT embree_FOUND)
  find_package(embree 3 QUIET)
endif()
if(NOT embree_FOUND OR NOT TARGET embree)
  message(FATAL_ERROR "pretouch needs Embree 3 or 4 for the world simulator's ray casting: "
                      "install the Debian package libembree-dev (`make deps`).")
endif()
string(REGEX MATCH "^[0-9]+" PRETOUCH_EMBREE_MAJOR "${embree_VERSION}")
message(STATUS "pretouch: Embree ${embree_VERSION}")
