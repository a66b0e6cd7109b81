// Occlusion and transparency priors (eqs. 5.1-5.2) against their closed forms along a ray,
// both formulas, OctoMap's clamping; the pretouch inverse model; the probabilistic cloud
// and .ot / .bt files.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <string>
#include <vector>

#include "pretouch/common/errors.hpp"
#include "pretouch/mapping/occupancy_map.hpp"
#include "temp_path.hpp"

using namespace pretouch::mapping;

namespace {

constexpr double kRes = 0.005;
const Plane kTable{0.0, 0.0, 1.0, 0.0};  // z = 0, normal up
double logodds(double p) { return std::log(p / (1.0 - p)); }
// Centre of cell (i, j, k) at 5 mm.
Point3 cell(int i, int j, int k) { return {(i + 0.5) * kRes, (j + 0.5) * kRes, (k + 0.5) * kRes}; }

MapParams params(PriorFormula f) {
  MapParams p;
  p.prior_formula = f;
  return p;
}

}  // namespace

TEST(MappingPriors, OcclusionAlongAVerticalRayIsP0ExpMinusLambdaX) {
  for (PriorFormula f : {PriorFormula::kSet, PriorFormula::kAddLogOdds}) {
    OccupancyMap map(params(f));
    const Point3 eye = cell(0, 0, 400), point = cell(0, 0, 100);  // 2 m above; 0.5 m up
    map.insert_scan({point}, eye);
    ASSERT_NEAR(map.probability(point), 0.7, 1e-6);
    const PriorStats s = map.apply_occlusion_prior(eye, kTable, {point});
    EXPECT_EQ(s.sources, 1u);
    EXPECT_GE(s.cells, 98u);  // cells 99 .. 1: down to the table
    // On an axis x = k res both ways (Euclidean distance and voxel steps).
    for (int k : {1, 10, 50, 80})
      EXPECT_NEAR(map.probability(cell(0, 0, 100 - k)), 0.7 * std::exp(-4.0 * k * kRes), 2e-6) << k;
    // 0.7 exp(-4 x 0.495) = 0.097: raised to OctoMap's lower clamp.
    EXPECT_NEAR(map.probability(cell(0, 0, 1)), 0.1192, 1e-4);
    EXPECT_EQ(map.probability(cell(0, 0, -1), 0.5), 0.5);  // below the table: nothing
  }
}

TEST(MappingPriors, TextUsesEuclideanDistanceDeployedCountsVoxelSteps) {
  // A 45-degree ray in x-z: after n DDA steps the cell is (a, b) with a + b = n.
  const Point3 eye = cell(-200, 0, 300), point = cell(0, 0, 100);
  for (PriorFormula f : {PriorFormula::kSet, PriorFormula::kAddLogOdds}) {
    MapParams p = params(f);
    p.lambda_occ = 10.0;
    p.clamping_min = 0.001;  // no clamping in the range checked
    OccupancyMap map(p);
    map.insert_scan({point}, eye);
    map.apply_occlusion_prior(eye, kTable, {point});
    int checked = 0;
    for (int i = 1; i <= 25; ++i)
      for (int down = i - 1; down <= i + 1; ++down) {
        const double pr = map.probability(cell(i, 0, 100 - down), 0.0);
        if (pr == 0.0) continue;  // not on this ray
        const int steps = i + down;  // the DDA moves one axis a step
        const double euclid = kRes * std::sqrt(double(i * i + down * down));
        const double x = f == PriorFormula::kSet ? euclid : steps * kRes;
        EXPECT_NEAR(pr, 0.7 * std::exp(-10.0 * x), 2e-6) << int(f) << " " << i << " " << down;
        ++checked;
      }
    EXPECT_GE(checked, 40);
  }
}

TEST(MappingPriors, SetKeepsObservedCellsAndTheLargestPrior) {
  OccupancyMap map(params(PriorFormula::kSet));
  const Point3 eye = cell(0, 0, 400);
  // Two stacked object points: both rays reach cell 90; the nearer source's prior wins.
  map.insert_scan({cell(0, 0, 100)}, eye);
  map.add_log_odds(cell(0, 0, 95), logodds(0.9));  // an occupied cell the first ray crosses
  map.insert_scan({cell(50, 0, 80)}, cell(-100, 0, 80));  // a horizontal beam: (0, 0, 80) seen free
  ASSERT_NEAR(map.probability(cell(0, 0, 80)), 0.4, 1e-6);
  map.apply_occlusion_prior(eye, kTable, {cell(0, 0, 100), cell(0, 0, 95)});
  EXPECT_NEAR(map.probability(cell(0, 0, 80)), 0.4, 1e-6);  // a measurement beats a prior
  EXPECT_NEAR(map.probability(cell(0, 0, 90)), std::max(0.7 * std::exp(-4.0 * 10 * kRes), 0.9 * std::exp(-4.0 * 5 * kRes)),
              2e-6);
  EXPECT_NEAR(map.probability(cell(0, 0, 95)), 0.9, 1e-6);  // observed: unchanged
}

TEST(MappingPriors, ClampingRaisesSmallPriorsUnlessChanged) {
  // p0 exp(-lambda x) below OctoMap's 0.1192 is stored as 0.1192 by both formulas.
  for (PriorFormula f : {PriorFormula::kSet, PriorFormula::kAddLogOdds}) {
    MapParams p = params(f);
    p.lambda_occ = 40.0;
    OccupancyMap clamped(p);
    p.clamping_min = 0.001;
    OccupancyMap wide(p);
    for (OccupancyMap* m : {&clamped, &wide}) {
      m->insert_scan({cell(0, 0, 100)}, cell(0, 0, 400));
      m->apply_occlusion_prior(cell(0, 0, 400), kTable, {cell(0, 0, 100)});
    }
    const double exact = 0.7 * std::exp(-40.0 * 10 * kRes);  // 0.0947 at 10 cells
    ASSERT_LT(exact, 0.1192);
    EXPECT_NEAR(clamped.probability(cell(0, 0, 90)), 0.1192, 1e-4);
    EXPECT_NEAR(wide.probability(cell(0, 0, 90)), exact, 2e-6);
  }
}

TEST(MappingPriors, TransparencyOnShadowRaysUpAndDownFromOccupiedCells) {
  for (PriorFormula f : {PriorFormula::kSet, PriorFormula::kAddLogOdds}) {
    OccupancyMap map(params(f));
    const Point3 source = cell(0, 0, 20);  // an opaque base 0.1 m above the table
    map.add_log_odds(source, logodds(0.7));
    // The camera straight above and a shadow point below: the shadow ray is the column.
    const Point3 eye = cell(0, 0, 400), shadow{source.x, source.y, 0.0};
    const PriorStats s = map.apply_transparency_prior(eye, kTable, {source}, {shadow});
    EXPECT_EQ(s.sources, 1u);
    for (int k : {1, 10, 39})  // up to 0.20 m
      EXPECT_NEAR(map.probability(cell(0, 0, 20 + k)), 0.7 * std::exp(-4.0 * k * kRes), 2e-6) << k;
    EXPECT_EQ(map.probability(cell(0, 0, 60), 0.5), 0.5);  // beyond transparency_max_length
    for (int k : {1, 19})                                   // down to the table
      EXPECT_NEAR(map.probability(cell(0, 0, 20 - k)), 0.7 * std::exp(-4.0 * k * kRes), 2e-6) << k;
  }
  // A shadow ray that misses the column gives nothing.
  OccupancyMap map(params(PriorFormula::kSet));
  map.add_log_odds(cell(0, 0, 20), logodds(0.7));
  EXPECT_EQ(map.apply_transparency_prior(cell(0, 0, 400), kTable, {cell(0, 0, 20)}, {{0.5, 0.5, 0.0}}).cells, 0u);
}

TEST(MappingPriors, BadTablesAndPointsAreNamed) {
  OccupancyMap map(0.005);
  const Point3 eye{0, 0, 1};
  EXPECT_THROW(map.apply_occlusion_prior(eye, {0, 0, 0, 0}, {}), pretouch::InputError);
  try {
    map.apply_occlusion_prior(eye, {0, 0, -1, 0}, {});  // normal pointing away from the camera
    FAIL();
  } catch (const pretouch::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("table must be a plane whose normal points toward the camera"),
              std::string::npos);
  }
  EXPECT_THROW(map.apply_transparency_prior(eye, kTable, {{NAN, 0, 0}}, {}), pretouch::InputError);
}

TEST(MappingPretouch, AProbeTowardAPlaneRaisesThePlaneAndLowersTheCellsBefore) {
  OccupancyMap map(0.005);
  // Readings every 1 mm from x = 50.3 mm toward a plane at x = 102.5 mm (mid-cell),
  // detected below 0.8 mm: at x = 102.3 mm.
  std::vector<Point3> origins, axes;
  std::vector<bool> detected;
  std::vector<double> distances;
  for (int k = 0; k <= 52; ++k) {
    const double x = 0.0503 + 0.001 * k;
    origins.push_back({x, 0.0025, 0.0025});
    axes.push_back({2.0, 0.0, 0.0});  // normalised inside
    detected.push_back(0.1025 - x < 0.0008);
    distances.push_back(0.1025 - x);
  }
  const ProbeStats s = map.insert_pretouch(origins, axes, detected, distances);
  EXPECT_EQ(s.detections, 1u);
  EXPECT_EQ(s.hit_updates, 1u);
  // The plane's cell [100, 105) mm: the hit, after 6 misses from the quiet readings at
  // x = 96.3 .. 101.3 mm whose 4 mm range reached into it.
  EXPECT_NEAR(map.probability({0.1025, 0.0025, 0.0025}), 1.0 / (1.0 + std::exp(-(6 * logodds(0.48) + logodds(0.95)))),
              1e-5);
  EXPECT_GT(map.probability({0.1025, 0.0025, 0.0025}), 0.9);
  // Cell [70, 75) mm is inside [x, x + 4 mm] for x in [66, 75) mm: 9 readings, 9 misses.
  EXPECT_NEAR(map.probability({0.0725, 0.0025, 0.0025}), 1.0 / (1.0 + std::exp(-9 * logodds(0.48))), 1e-5);
  for (double x = 0.051; x < 0.099; x += 0.005) EXPECT_LT(map.probability({x, 0.0025, 0.0025}), 0.5) << x;
  // Deployed: a miss on every 11th quiet reading only.
  MapParams dp = MapParams::preset("deployed");
  dp.pretouch_spread = PretouchSpread::kNone;  // the sparse misses alone (spreading: test_mapping_pretouch)
  OccupancyMap sparse(dp);
  const ProbeStats d = sparse.insert_pretouch(origins, axes, detected, distances);
  EXPECT_LT(d.miss_updates, s.miss_updates / 5);
  EXPECT_NEAR(sparse.probability({0.1025, 0.0025, 0.0025}), 0.9, 1e-6);
  EXPECT_THROW(map.insert_pretouch(origins, {}, detected, distances), pretouch::InputError);
  axes[3] = {0, 0, 0};
  EXPECT_THROW(map.insert_pretouch(origins, axes, detected, distances), pretouch::InputError);
}

TEST(MappingCloud, CellsAboveTheThresholdAtFinestResolutionAndOtKeepsProbabilities) {
  OccupancyMap map(0.005);
  map.set_clamping(0.01, 0.99);
  map.add_log_odds(cell(1, 1, 1), logodds(0.8));
  map.add_log_odds(cell(2, 1, 1), logodds(0.6));
  map.add_log_odds(cell(3, 1, 1), 0.0);  // p = 0.5 exactly
  map.add_log_odds(cell(4, 1, 1), logodds(0.3));
  ProbabilisticCloud strict = map.probabilistic_cloud(0.5, false);
  ProbabilisticCloud inclusive = map.probabilistic_cloud(0.5, true);
  ASSERT_EQ(strict.centers.size(), 2u);  // thesis: p > 0.5
  EXPECT_EQ(inclusive.centers.size(), 3u);  // deployed: p >= 0.5
  double total = 0.0;
  for (double p : strict.probability) total += p;
  EXPECT_NEAR(total, 1.4, 1e-5);
  // A pruned 2 x 2 x 2 leaf counts as its 8 cells.
  OccupancyMap block(0.005);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) block.add_log_odds(cell(i, j, k), logodds(0.7));
  EXPECT_EQ(block.leaf_count(), 1u);
  EXPECT_EQ(block.probabilistic_cloud(0.5, false).centers.size(), 8u);
  // .ot keeps the probabilities; .bt only occupied / free.
  const std::string ot = temp_path("pretouch_map.ot"), bt = temp_path("pretouch_map2.bt");
  map.write_full(ot);
  map.write_binary(bt);
  OccupancyMap full = OccupancyMap::read_full(ot), binary = OccupancyMap::read_binary(bt);
  EXPECT_NEAR(full.probability(cell(2, 1, 1)), 0.6, 1e-6);
  EXPECT_NEAR(full.probability(cell(4, 1, 1)), 0.3, 1e-6);
  EXPECT_GT(binary.probability(cell(2, 1, 1)), 0.9);  // maximum likelihood: clamped occupied
  std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(ot));  // OctoMap reads it
  ASSERT_TRUE(t);
  EXPECT_EQ(t->getTreeType(), "OcTree");
  EXPECT_THROW(OccupancyMap::read_full(bt), pretouch::InputError);
  EXPECT_THROW(OccupancyMap::read_full(temp_path("missing.ot")), pretouch::InputError);
}
