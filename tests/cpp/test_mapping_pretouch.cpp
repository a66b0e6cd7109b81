// The deployed code's spreading of a pretouch reading (MapParams::pretouch_spread) against
// its closed form along the +z column, for a detection (lambda 20) and a miss (lambda 40).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pretouch/common/errors.hpp"
#include "pretouch/mapping/occupancy_map.hpp"

using namespace pretouch::mapping;

namespace {

constexpr double kRes = 0.005;
double logodds(double p) { return std::log(p / (1.0 - p)); }
Point3 cell(int i, int j, int k) { return {(i + 0.5) * kRes, (j + 0.5) * kRes, (k + 0.5) * kRes}; }

// Spreading on, clamping wide enough that ten accumulated rays stay below it.
MapParams spreading() {
  MapParams p;
  p.pretouch_spread = PretouchSpread::kDeployedRays;
  p.clamping_min = 1e-7;
  p.clamping_max = 1.0 - 1e-7;
  return p;
}

}  // namespace

TEST(MappingPretouchSpread, OffInTheTextOnInTheDeployedPreset) {
  EXPECT_EQ(MapParams().pretouch_spread, PretouchSpread::kNone);
  const MapParams d = MapParams::preset("deployed");
  EXPECT_EQ(d.pretouch_spread, PretouchSpread::kDeployedRays);
  EXPECT_EQ(d.pretouch_spread_length, 0.015);
  EXPECT_EQ(d.pretouch_spread_lambda_hit, 20.0);
  EXPECT_EQ(d.pretouch_spread_lambda_miss, 40.0);
  MapParams bad;
  bad.pretouch_spread_length = 0.0;
  EXPECT_THROW(bad.validate(), pretouch::InputError);
  bad = MapParams();
  bad.pretouch_spread_lambda_miss = NAN;
  EXPECT_THROW(bad.validate(), pretouch::InputError);
}

TEST(MappingPretouchSpread, ADetectionSpreadsP95ExpMinus20NResAlongEachRay) {
  // A detection at distance 0 from a cell centre: no miss cells, the centre gets the hit.
  const Point3 c = cell(10, 10, 10);
  OccupancyMap map(spreading());
  map.insert_pretouch({c}, {{1, 0, 0}}, {true}, {0.0});
  EXPECT_NEAR(logodds(map.probability(c)), logodds(0.95), 1e-4);
  // Two cells up: only the ten beta = 0 rays (alpha 0..5.4) reach it, each at n = 2; the
  // beta = 0.6 rays have left the column 1.7 mm above the centre cell.
  const double n2 = 10.0 * logodds(0.95 * std::exp(-20.0 * 2 * kRes));
  EXPECT_NEAR(logodds(map.probability(cell(10, 10, 12))), n2, 1e-3);
  // One up: those ten at n = 1 and the beta = 0.6 rays as well, up to the clamp.
  EXPECT_GT(logodds(map.probability(cell(10, 10, 11))), n2);
  // The 15 mm ray's end cell (n = 3, exactly 15 mm up) is not written, as OctoMap's ray keys
  // leave out the end; no ray points within 0.74 rad of -z, so two cells down stays unknown.
  EXPECT_EQ(map.probability(cell(10, 10, 13), 1.0), 1.0);
  EXPECT_EQ(map.probability(cell(10, 10, 8), 1.0), 1.0);
  // A sideways neighbour gets something from the tilted rays: the detection is spread.
  EXPECT_GT(map.probability(cell(11, 10, 10)), 0.5);
  // The text's model: the one cell only.
  OccupancyMap single(0.005);
  single.insert_pretouch({c}, {{1, 0, 0}}, {true}, {0.0});
  EXPECT_EQ(single.probability(cell(10, 10, 12), 1.0), 1.0);
  EXPECT_EQ(single.probability(cell(11, 10, 10), 1.0), 1.0);
}

TEST(MappingPretouchSpread, AMissSpreadsP48ExpMinus40NResAroundTheRangesEnd) {
  // A quiet reading from a cell centre along +x: misses to the start cell and to the end
  // cell 4 mm on, then the spread around that end point (x = 56.5 mm), which leaves the
  // end cell alone and reaches back into the start cell.
  const Point3 c = cell(10, 10, 10);
  OccupancyMap map(spreading());
  map.insert_pretouch({c}, {{1, 0, 0}}, {false}, {NAN});
  EXPECT_LT(logodds(map.probability(c)), logodds(0.48) - 0.1);
  EXPECT_NEAR(logodds(map.probability(cell(11, 10, 10))), logodds(0.48), 1e-4);
  const double n2 = 10.0 * logodds(0.48 * std::exp(-40.0 * 2 * kRes));
  EXPECT_NEAR(logodds(map.probability(cell(11, 10, 12))), n2, 1e-3);
  EXPECT_LT(map.probability(cell(11, 10, 11)), 0.5);
}
