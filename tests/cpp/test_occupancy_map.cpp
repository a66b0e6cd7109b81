#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "temp_path.hpp"

#include "pretouch/mapping/occupancy_map.hpp"

using namespace pretouch::mapping;


TEST(OccupancyMap, ScanMarksHitOccupiedAndRayFree) {
  OccupancyMap map(0.005);
  map.set_sensor_model(0.7, 0.4);
  map.insert_scan({{1.0, 0.0, 0.0}}, {0.0, 0.0, 0.0});
  // One update each: hit cell logodds(0.7), cells on the ray logodds(0.4).
  EXPECT_NEAR(map.probability({1.0, 0.0, 0.0}), 0.7, 1e-6);
  EXPECT_NEAR(map.probability({0.5, 0.0, 0.0}), 0.4, 1e-6);
  EXPECT_EQ(map.probability({0.0, 1.0, 0.0}, 0.25), 0.25);  // never observed
}

TEST(OccupancyMap, LogOddsAddAndClampLikeOctomap) {
  OccupancyMap map(0.01);
  map.add_log_odds({0.2, 0.2, 0.2}, std::log(0.9 / 0.1));
  EXPECT_NEAR(map.probability({0.2, 0.2, 0.2}), 0.9, 1e-6);
  map.add_log_odds({0.2, 0.2, 0.2}, 10.0);  // clamped at OctoMap's default 0.971
  EXPECT_NEAR(map.probability({0.2, 0.2, 0.2}), 0.971, 1e-3);
  EXPECT_THROW(map.add_log_odds({NAN, 0, 0}, 1.0), std::invalid_argument);
  EXPECT_THROW(map.set_sensor_model(0.4, 0.4), std::invalid_argument);
}

TEST(OccupancyMap, BinaryRoundTripReadableByOctomap) {
  OccupancyMap map(0.005);
  map.insert_scan({{0.3, 0.1, 0.0}, {0.3, -0.1, 0.0}}, {0.0, 0.0, 0.0});
  const std::string path = temp_path("pretouch_map.bt");
  map.write_binary(path);
  octomap::OcTree tree(path);  // OctoMap itself reads what we wrote
  EXPECT_EQ(tree.getNumLeafNodes(), map.leaf_count());
  OccupancyMap back = OccupancyMap::read_binary(path);
  EXPECT_DOUBLE_EQ(back.resolution(), 0.005);
  EXPECT_GT(back.probability({0.3, 0.1, 0.0}), 0.5);
  EXPECT_THROW(OccupancyMap::read_binary(temp_path("does_not_exist.bt")), std::invalid_argument);
}

TEST(OccupancyMap, APointOnACellBoundaryReadsTheCellItWasWrittenTo) {
  OccupancyMap map(0.005);
  const Point3 p{0.05, 0.0454, 0.84};  // z = 168 cells exactly
  map.add_log_odds(p, 1.0);
  EXPECT_NEAR(map.probability(p, 0.25), 1.0 / (1.0 + std::exp(-1.0)), 1e-6);
}
