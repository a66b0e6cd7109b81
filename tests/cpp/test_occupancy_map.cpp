#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "temp_path.hpp"

#include "pretouch/common/errors.hpp"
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

namespace {

ProbabilisticCloud filtered(const ProbabilisticCloud& whole, const Point3& lo, const Point3& hi) {
  ProbabilisticCloud out;
  for (std::size_t i = 0; i < whole.centers.size(); ++i) {
    const Point3& c = whole.centers[i];
    if (c.x >= lo.x && c.x <= hi.x && c.y >= lo.y && c.y <= hi.y && c.z >= lo.z && c.z <= hi.z) {
      out.centers.push_back(c);
      out.probability.push_back(whole.probability[i]);
    }
  }
  return out;
}

void expect_same(const ProbabilisticCloud& a, const ProbabilisticCloud& b) {
  ASSERT_EQ(a.centers.size(), b.centers.size());
  for (std::size_t i = 0; i < a.centers.size(); ++i) {
    EXPECT_EQ(a.centers[i].x, b.centers[i].x);
    EXPECT_EQ(a.centers[i].y, b.centers[i].y);
    EXPECT_EQ(a.centers[i].z, b.centers[i].z);
    EXPECT_EQ(a.probability[i], b.probability[i]);
  }
}

}  // namespace

TEST(OccupancyMap, BoxCloudIsTheWholeCloudFilteredInItsOrder) {
  OccupancyMap map(0.005);
  // A pruned 1 cm leaf (2 x 2 x 2 equal cells) and a line of single cells.
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) map.add_log_odds({0.0025 + 0.005 * i, 0.0025 + 0.005 * j, 0.0025 + 0.005 * k}, 2.0);
  for (int i = -6; i < 6; ++i) map.add_log_odds({0.005 * i + 0.0025, -0.0175, 0.0125}, 0.2 * (i + 7));
  ASSERT_LT(map.leaf_count(), 8u + 12u);
  const ProbabilisticCloud whole = map.probabilistic_cloud(0.5, false);
  const double inf = std::numeric_limits<double>::infinity();
  expect_same(map.probabilistic_cloud_in_box({-inf, -inf, -inf}, {inf, inf, inf}, 0.5, false), whole);
  // A box through the pruned leaf keeps the cells of it whose centres are inside.
  const Point3 lo{-0.02, -0.02, -1.0}, hi{0.004, 0.02, 0.004};
  const ProbabilisticCloud cut = map.probabilistic_cloud_in_box(lo, hi, 0.5, false);
  expect_same(cut, filtered(whole, lo, hi));
  EXPECT_EQ(cut.centers.size(), 2u);  // x and z centre 2.5 mm, both y
  for (double step : {0.0011, 0.0037, 0.013}) {
    const Point3 a{-0.03 + step, -0.02, -0.01 + step}, b{0.01 - step, 0.01, 0.02 - step};
    expect_same(map.probabilistic_cloud_in_box(a, b, 0.5, true), filtered(map.probabilistic_cloud(0.5, true), a, b));
  }
  EXPECT_EQ(map.probabilistic_cloud_in_box({0.5, 0.5, 0.5}, {0.6, 0.6, 0.6}, 0.5, false).centers.size(), 0u);
  EXPECT_THROW(map.probabilistic_cloud_in_box({0.0, 0.0, 0.1}, {1.0, 1.0, 0.0}, 0.5, false), pretouch::InputError);
  EXPECT_THROW(map.probabilistic_cloud_in_box({std::nan(""), 0.0, 0.0}, {1.0, 1.0, 1.0}, 0.5, false),
               pretouch::InputError);
}
