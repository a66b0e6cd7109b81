# C++ units (GoogleTest), one executable per core area, each test registered with ctest.
include(GoogleTest)

function(pretouch_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pretouch::core GTest::gtest GTest::gtest_main)
  pretouch_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "PRETOUCH_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}")
endfunction()

pretouch_add_gtest(test_acoustics cpp/test_acoustics.cpp)
pretouch_add_gtest(test_dsp cpp/test_welch.cpp cpp/test_spectrum.cpp cpp/test_peak.cpp
                   cpp/test_seashell_estimator.cpp)
pretouch_add_gtest(test_mapping cpp/test_occupancy_map.cpp cpp/test_mapping_scan.cpp
                   cpp/test_mapping_priors.cpp cpp/test_mapping_pretouch.cpp)
pretouch_add_gtest(test_perception cpp/test_cloud_io.cpp cpp/test_perception_tabletop.cpp
                   cpp/test_perception_shadows.cpp)
pretouch_add_gtest(test_sim cpp/test_sim.cpp)
# The octomap/PCL headers are needed by tests that check the files with the libraries
# themselves.
target_link_libraries(test_mapping PRIVATE pretouch_octomap)
target_link_libraries(test_perception PRIVATE pcl_common pcl_io)
# The real Kinect cloud shipped as package data, read by the perception tests.
target_compile_definitions(test_perception PRIVATE
  PRETOUCH_PERCEPTION_DATA="${PROJECT_SOURCE_DIR}/python/pretouch/data/perception")
pretouch_add_gtest(test_world cpp/test_world_mesh.cpp cpp/test_world_camera.cpp
                   cpp/test_world_gripper.cpp cpp/test_world_sensors.cpp)
pretouch_add_gtest(test_grasping cpp/test_grasping_box.cpp cpp/test_grasping_planner.cpp
                   cpp/test_grasping_stability.cpp)
# Reliability: busy flags, size and coordinate limits, FFTW planning (no area of its own).
pretouch_add_gtest(test_reliability cpp/test_reliability.cpp)
find_package(Threads REQUIRED)
target_link_libraries(test_reliability PRIVATE Threads::Threads)
# haptics: proxy closed forms, continuity, inserts from a second thread
pretouch_add_gtest(test_haptics cpp/test_haptics.cpp)
target_link_libraries(test_haptics PRIVATE Threads::Threads)
