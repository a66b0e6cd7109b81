// Tabletop segmentation on synthetic scenes whose answer is known: the table plane, the
// boxes (which points, how tall, in which order), the seed's determinism, and the
// refusals (empty, all NaN, infinite, millimetres) and empty results (no table, no object).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "perception_fixtures.hpp"
#include "pretouch/common/errors.hpp"
#include "pretouch/perception/cloud_io.hpp"
#include "pretouch/perception/tabletop.hpp"

using namespace pretouch::perception;
using namespace perception_fixtures;

namespace {

const std::array<double, 3> kSensor{-0.6, 0.0, 1.4};  // above and behind the table's near edge

struct Scene {
  std::vector<double> xyz;
  std::vector<int> label;  // -1 table, k box k
};

Scene two_boxes(std::uint64_t noise_seed = 1) {
  Scene s;
  std::mt19937_64 rng(noise_seed);
  const std::vector<Box> boxes = {{0.30, 0.15, 0.10, 0.06, 0.15}, {-0.10, -0.15, 0.08, 0.08, 0.25}};
  add_table(s.xyz, s.label, -0.4, 0.6, -0.4, 0.4, 0.005, 0.001, rng, boxes);
  add_box(s.xyz, s.label, boxes[0], 0, 0.003);
  add_box(s.xyz, s.label, boxes[1], 1, 0.003);
  return s;
}

std::string error_of(const Cloud& c, const TabletopParams& p = {}) {
  try {
    segment_tabletop(c, p, kSensor);
  } catch (const pretouch::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Tabletop, FindsThePlaneAndBothBoxesNearestFirst) {
  const Scene s = two_boxes();
  const TabletopResult r = segment_tabletop(unorganized(s.xyz), {}, kSensor, 7);
  ASSERT_TRUE(r.has_table) << r.reason;
  EXPECT_EQ(r.reason, "");
  // z = 0.7 with the normal toward the sensor (above): (0, 0, 1, -0.7).
  EXPECT_NEAR(r.table.coefficients[2], 1.0, 1e-4);
  EXPECT_NEAR(r.table.coefficients[3], -kTableZ, 2e-3);
  ASSERT_EQ(r.objects.size(), 2u);
  // The tall box at x = -0.10 is nearer the sensor at x = -0.6 than the one at x = 0.30.
  const int expected_label[2] = {1, 0};
  const double expected_height[2] = {0.25, 0.15};
  const double expected_cx[2] = {-0.10, 0.30};
  for (int k = 0; k < 2; ++k) {
    const ObjectCluster& o = r.objects[static_cast<std::size_t>(k)];
    std::size_t above = 0;  // points of the box higher than min_object_height
    for (std::size_t i = 0; i < s.label.size(); ++i)
      above += s.label[i] == expected_label[k] && s.xyz[3 * i + 2] - kTableZ >= 0.0105;
    for (std::size_t i : o.indices) ASSERT_EQ(s.label[i], expected_label[k]) << "point " << i << " is not of the box";
    // Nearly every point above the band (outlier removal trims a few edge voxels), none
    // of the table.
    EXPECT_GE(static_cast<double>(o.indices.size()), 0.95 * static_cast<double>(above));
    EXPECT_NEAR(o.table_max[2], expected_height[k], 2e-3);
    EXPECT_GE(o.table_min[2], 0.01);
    EXPECT_NEAR(o.centroid[0], expected_cx[k], 0.01);
    EXPECT_NEAR(o.aabb_max[2], kTableZ + expected_height[k], 2e-3);
  }
  EXPECT_LT(r.objects[0].distance, r.objects[1].distance);
  // Table inliers are table points only (the band excludes the boxes above 1 cm).
  for (std::size_t i : r.table.inliers) ASSERT_LT(s.xyz[3 * i + 2] - kTableZ, 0.01);
  EXPECT_GT(r.table.inliers.size(), 30000u);
  // The extent covers the 1.0 x 0.8 m table (u along the longer side).
  EXPECT_NEAR(r.table.extent[1] - r.table.extent[0], 1.0, 0.02);
  EXPECT_NEAR(r.table.extent[3] - r.table.extent[2], 0.8, 0.02);
}

TEST(Tabletop, SameSeedSamePlane) {
  // A wide RANSAC threshold and few iterations leave room for the seed to matter.
  const Scene s = two_boxes();
  TabletopParams p;
  p.max_iterations = 5;
  const Cloud c = unorganized(s.xyz);
  const TabletopResult a = segment_tabletop(c, p, kSensor, 11), b = segment_tabletop(c, p, kSensor, 11);
  EXPECT_EQ(a.table.coefficients, b.table.coefficients);
  EXPECT_EQ(a.table.inliers, b.table.inliers);
  EXPECT_EQ(a.table.ransac_inliers, b.table.ransac_inliers);
  std::set<double> distinct;
  for (std::uint64_t seed = 0; seed < 4; ++seed) distinct.insert(segment_tabletop(c, p, kSensor, seed).table.coefficients[3]);
  EXPECT_GT(distinct.size(), 1u);  // the seed does reach RANSAC
}

TEST(Tabletop, NoTableAndNoObjectAreSaidSo) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<double> ball;  // points filling a cube: no plane with normals
  for (int i = 0; i < 3000; ++i) ball.insert(ball.end(), {u(rng), u(rng), 1.0 + u(rng)});
  const TabletopResult none = segment_tabletop(unorganized(ball), {}, {0, 0, 0});
  EXPECT_FALSE(none.has_table);
  EXPECT_EQ(none.reason.rfind("no table", 0), 0u) << none.reason;

  const TabletopResult few = segment_tabletop(unorganized({0, 0, 1, 0.1, 0, 1, 0, 0.1, 1}), {}, {0, 0, 0});
  EXPECT_FALSE(few.has_table);
  EXPECT_NE(few.reason.find("3 valid points, fewer than min_plane_inliers 300"), std::string::npos) << few.reason;

  Scene t;
  std::mt19937_64 r2(5);
  add_table(t.xyz, t.label, -0.4, 0.4, -0.4, 0.4, 0.005, 0.001, r2, {});
  const TabletopResult bare = segment_tabletop(unorganized(t.xyz), {}, kSensor);
  EXPECT_TRUE(bare.has_table);
  EXPECT_TRUE(bare.objects.empty());
  EXPECT_EQ(bare.reason.rfind("no object above the table", 0), 0u) << bare.reason;
}

TEST(Tabletop, BadCloudsAreRefusedWithTheirOwnMessage) {
  EXPECT_NE(error_of(Cloud{}).find("at least one point"), std::string::npos);
  Cloud nan = unorganized(std::vector<double>(30, NAN));
  EXPECT_NE(error_of(nan).find("all 10 points NaN"), std::string::npos);
  Cloud inf = unorganized({0, 0, 1, 0, INFINITY, 1});
  EXPECT_NE(error_of(inf).find("point 1 has inf"), std::string::npos);
  Scene s = two_boxes();
  for (double& v : s.xyz) v *= 1000.0;  // millimetres
  const std::string mm = error_of(unorganized(s.xyz));
  EXPECT_NE(mm.find("millimetres? Pass metres"), std::string::npos) << mm;
  TabletopParams p;
  p.cluster_voxel = 0;
  EXPECT_NE(error_of(unorganized({0, 0, 1}), p).find("cluster_voxel must be finite and > 0"), std::string::npos);
  EXPECT_THROW(TabletopParams::preset("thesis"), pretouch::InputError);
}

TEST(Tabletop, DeployedBaseFramePresetCropsToItsLimits) {
  // In the base frame the table is at x 0.3-1.0; a box at x = 1.4 lies outside the limits.
  Scene s;
  std::mt19937_64 rng(9);
  const std::vector<Box> boxes = {{0.6, 0.0, 0.08, 0.08, 0.12}, {1.4, 0.0, 0.08, 0.08, 0.12}};
  add_table(s.xyz, s.label, 0.3, 1.6, -0.4, 0.4, 0.005, 0.001, rng, boxes);
  add_box(s.xyz, s.label, boxes[0], 0, 0.003);
  add_box(s.xyz, s.label, boxes[1], 1, 0.003);
  const std::array<double, 3> base_sensor{0.0, 0.0, 1.3};
  const TabletopResult all = segment_tabletop(unorganized(s.xyz), {}, base_sensor);
  EXPECT_EQ(all.objects.size(), 2u);
  const TabletopResult cropped =
      segment_tabletop(unorganized(s.xyz), TabletopParams::preset("deployed_base_frame"), base_sensor);
  ASSERT_EQ(cropped.objects.size(), 1u) << cropped.reason;
  EXPECT_NEAR(cropped.objects[0].centroid[0], 0.6, 0.01);
}

// The grid Euclidean clustering (the default) against PCL's EuclideanClusterExtraction,
// which detail::Clustering::pcl runs unchanged: the same clusters, in the same order.
namespace {

using detail::Clustering;

// n points in `blobs` Gaussian blobs (sigma [m]) inside a box of side `span` [m], floats.
std::vector<float> blob_cloud(std::size_t n, int blobs, double sigma, double span, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> where(0.0, span);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<std::array<double, 3>> centres(static_cast<std::size_t>(blobs));
  for (auto& c : centres) c = {where(rng), where(rng), where(rng)};
  std::vector<float> xyz;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = centres[i % centres.size()];
    for (int a = 0; a < 3; ++a) xyz.push_back(static_cast<float>(c[static_cast<std::size_t>(a)] + noise(rng)));
  }
  return xyz;
}

void expect_same_clusters(const std::vector<float>& xyz, const std::vector<int>& idx, double tol, int min_size,
                          int max_size) {
  const auto ours = detail::euclidean_clusters(xyz, idx, tol, min_size, max_size, Clustering::grid);
  const auto pcl = detail::euclidean_clusters(xyz, idx, tol, min_size, max_size, Clustering::pcl);
  ASSERT_EQ(ours.size(), pcl.size()) << "tolerance " << tol;
  for (std::size_t c = 0; c < ours.size(); ++c) EXPECT_EQ(ours[c], pcl[c]) << "cluster " << c << ", tolerance " << tol;
}

Cloud scene_cloud(std::uint64_t seed, int boxes) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-0.3, 0.4), size(0.03, 0.12), height(0.04, 0.3);
  std::vector<Box> bs;
  for (int k = 0; k < boxes; ++k) bs.push_back({pos(rng), pos(rng) - 0.05, size(rng), size(rng), height(rng)});
  Scene s;
  add_table(s.xyz, s.label, -0.4, 0.6, -0.4, 0.4, 0.005, 0.002, rng, bs);
  for (int k = 0; k < boxes; ++k) add_box(s.xyz, s.label, bs[static_cast<std::size_t>(k)], k, 0.003);
  return unorganized(s.xyz);
}

void expect_same_segmentation(const TabletopResult& a, const TabletopResult& b) {
  ASSERT_EQ(a.has_table, b.has_table);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.table.coefficients, b.table.coefficients);
  EXPECT_EQ(a.table.ransac_inliers, b.table.ransac_inliers);
  EXPECT_EQ(a.table.hull, b.table.hull);
  EXPECT_EQ(a.table.inliers, b.table.inliers);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    EXPECT_EQ(a.objects[k].indices, b.objects[k].indices) << "object " << k;
    EXPECT_EQ(a.objects[k].centroid, b.objects[k].centroid) << "object " << k;
  }
}

}  // namespace

TEST(GridClusters, SameClustersAsPclOnRandomClouds) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    // Blobs that touch at some tolerances and not at others, and sparse uniform noise.
    const auto xyz = blob_cloud(4000, 12, 0.01 * static_cast<double>(seed), 0.5, seed);
    std::vector<int> all(xyz.size() / 3);
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    for (double tol : {0.002, 0.007, 0.02, 0.05}) expect_same_clusters(xyz, all, tol, 1, std::numeric_limits<int>::max());
    // A shuffled subset (PCL's discovery order follows the indices), and the size filters.
    std::vector<int> some;
    std::mt19937_64 rng(seed);
    for (int i : all)
      if (rng() % 3 != 0) some.push_back(i);
    std::shuffle(some.begin(), some.end(), rng);
    expect_same_clusters(xyz, some, 0.01, 5, 200);
    expect_same_clusters(xyz, some, 0.03, 1, std::numeric_limits<int>::max());
  }
}

TEST(GridClusters, PairsAtTheToleranceFollowPclsFloatTest) {
  // A float lattice of step `tol`: neighbours sit at the tolerance itself, where only the
  // float rounding of x^2 + y^2 + z^2 against float(tol^2) decides, as in FLANN.
  for (double tol : {0.01, 0.03, 0.0123, 0.1}) {
    std::vector<float> xyz;
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 7; ++j)
        for (int k = 0; k < 3; ++k)
          xyz.insert(xyz.end(), {static_cast<float>(0.3 + i * tol), static_cast<float>(-0.2 + j * tol),
                                 static_cast<float>(0.7 + k * tol)});
    std::vector<int> all(xyz.size() / 3);
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    expect_same_clusters(xyz, all, tol, 1, std::numeric_limits<int>::max());
    // And just off it, both ways.
    expect_same_clusters(xyz, all, tol * (1 + 1e-7), 1, std::numeric_limits<int>::max());
    expect_same_clusters(xyz, all, tol * (1 - 1e-7), 1, std::numeric_limits<int>::max());
  }
}

TEST(GridClusters, KnownComponentsAndEdgeCases) {
  // Three points in a row 1 cm apart and one 5 cm away: {0, 1, 2} and {3} at 1.5 cm.
  const std::vector<float> xyz = {0, 0, 0, 0.01f, 0, 0, 0.02f, 0, 0, 0.07f, 0, 0};
  const auto c = detail::euclidean_clusters(xyz, {3, 2, 1, 0}, 0.015, 1, 100);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(c[1], (std::vector<int>{3}));
  EXPECT_TRUE(detail::euclidean_clusters(xyz, {}, 0.015, 1, 100).empty());
  EXPECT_EQ(detail::euclidean_clusters(xyz, {0, 1, 2, 3}, 0.015, 2, 100).size(), 1u);
  // A tolerance so small that the grid would need more than 2^21 cells on an axis: PCL's
  // path answers, the same clusters.
  const auto wide = blob_cloud(500, 3, 0.3, 2.0, 9);
  std::vector<int> all(wide.size() / 3);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  expect_same_clusters(wide, all, 1e-7, 1, std::numeric_limits<int>::max());
  EXPECT_THROW(detail::euclidean_clusters(xyz, {0, 4}, 0.015, 1, 100), pretouch::InputError);
  EXPECT_THROW(detail::euclidean_clusters(xyz, {0}, 0.0, 1, 100), pretouch::InputError);
  EXPECT_THROW(detail::euclidean_clusters({0.0f, 1.0f}, {0}, 0.01, 1, 100), pretouch::InputError);
  EXPECT_THROW(detail::euclidean_clusters({0.0f, NAN, 0.0f}, {0}, 0.01, 1, 100), pretouch::InputError);
  EXPECT_THROW(detail::euclidean_clusters(xyz, {0}, 0.01, -1, 100), pretouch::InputError);
}

TEST(GridClusters, SegmentationIdenticalToPclsClusteringOnScenes) {
  // Synthetic cluttered scenes (both clusterings: the table's patch and the objects).
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Cloud c = scene_cloud(seed, 4 + static_cast<int>(seed));
    const auto a = detail::segment_tabletop(c, {}, kSensor, seed, Clustering::grid);
    const auto b = detail::segment_tabletop(c, {}, kSensor, seed, Clustering::pcl);
    ASSERT_TRUE(a.has_table);
    EXPECT_GE(a.objects.size(), 2u);
    expect_same_segmentation(a, b);
  }
  // The real Kinect frame shipped with the package.
  const Cloud real = load_pcd(std::string(PRETOUCH_PERCEPTION_DATA) + "/kinect_box_on_table.pcd");
  const auto a = detail::segment_tabletop(real, {}, real.sensor_origin, 0, Clustering::grid);
  const auto b = detail::segment_tabletop(real, {}, real.sensor_origin, 0, Clustering::pcl);
  ASSERT_TRUE(a.has_table);
  ASSERT_FALSE(a.objects.empty());
  expect_same_segmentation(a, b);
  // The public entry point is the grid path.
  expect_same_segmentation(segment_tabletop(real, {}, real.sensor_origin, 0), a);
}
