// The Kinect inverse sensor model: the fast path against OctoMap's own insertPointCloud,
// NaN no-returns, the key range and the busy flag.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "pretouch/common/errors.hpp"
#include "pretouch/mapping/occupancy_map.hpp"

using namespace pretouch::mapping;

namespace {

// A pinhole camera (fx = fy = 525 px, Kinect v1) at `eye` looking at `target`, over a table
// top z = 0.75 m (|x| <= 0.6, |y| <= 0.4) with a box 0.1 x 0.1 x 0.2 m standing at the
// origin; pixels that meet nothing are NaN. Every `stride`-th pixel of 640 x 480.
std::vector<Point3> tabletop_frame(const Point3& eye, const Point3& target, int stride) {
  const double fx = 525.0, cx = 319.5, cy = 239.5;
  double f[3] = {target.x - eye.x, target.y - eye.y, target.z - eye.z};
  double n = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (double& v : f) v /= n;
  // right = f x up(0, 0, 1), down = f x right
  double r[3] = {f[1], -f[0], 0.0};
  n = std::sqrt(r[0] * r[0] + r[1] * r[1]);
  for (double& v : r) v /= n;
  const double dn[3] = {f[1] * r[2] - f[2] * r[1], f[2] * r[0] - f[0] * r[2], f[0] * r[1] - f[1] * r[0]};
  std::vector<Point3> out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int v = 0; v < 480; v += stride)
    for (int u = 0; u < 640; u += stride) {
      const double a = (u - cx) / fx, b = (v - cy) / fx;
      const double d[3] = {f[0] + a * r[0] + b * dn[0], f[1] + a * r[1] + b * dn[1], f[2] + a * r[2] + b * dn[2]};
      const double o[3] = {eye.x, eye.y, eye.z};
      double best = std::numeric_limits<double>::infinity();
      // box [-0.05, 0.05]^2 x [0.75, 0.95]: slab test
      double t0 = 0.0, t1 = best;
      const double lo[3] = {-0.05, -0.05, 0.75}, hi[3] = {0.05, 0.05, 0.95};
      bool hit = true;
      for (int k = 0; k < 3 && hit; ++k) {
        double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit) best = t0;
      const double tt = (0.75 - o[2]) / d[2];
      if (tt > 0 && tt < best) {
        const double x = o[0] + tt * d[0], y = o[1] + tt * d[1];
        if (std::fabs(x) <= 0.6 && std::fabs(y) <= 0.4) best = tt;
      }
      if (std::isfinite(best)) out.push_back({o[0] + best * d[0], o[1] + best * d[1], o[2] + best * d[2]});
      else out.push_back({nan, nan, nan});
    }
  return out;
}

// exact: every ray in full (early_stop 0).
MapParams with(InsertMethod m, bool exact, int threads = MapParams().threads) {
  MapParams p;
  p.insert_method = m;
  p.threads = threads;
  if (exact) p.early_stop = 0;
  return p;
}

ScanStats insert(OccupancyMap& map, const std::vector<Point3>& pts, const Point3& origin, int stride) {
  return map.insert_scan(&pts[0].x, pts.size(), origin, true, std::size_t(640 / stride));
}

const Point3 kEye{-0.75, 0.0, 1.45}, kTarget{0.05, 0.0, 0.75};

}  // namespace

TEST(MappingScan, ExactFastPathReproducesOctomapCellForCell) {
  const std::vector<Point3> frame = tabletop_frame(kEye, kTarget, 4);
  OccupancyMap reference(with(InsertMethod::kOctomap, true)), fast(with(InsertMethod::kFast, true));
  const ScanStats r = insert(reference, frame, kEye, 4), s = insert(fast, frame, kEye, 4);
  EXPECT_EQ(r.method, InsertMethod::kOctomap);
  EXPECT_EQ(s.method, InsertMethod::kFast);
  EXPECT_EQ(s.rays, s.points);
  EXPECT_GT(s.no_return, 0u);  // pixels past the table edge
  const MapComparison c = OccupancyMap::compare(reference, fast);
  EXPECT_GT(c.known_cells(), 100000u);
  // Same keys, same updates: every cell in the same state, and the same log-odds.
  EXPECT_EQ(c.same_state(), c.known_cells());
  EXPECT_EQ(c.known_cells(), s.free_cells + s.occupied_cells);
  for (const Point3& q : {Point3{0.0, 0.0, 0.952}, Point3{-0.3, 0.0, 1.2}, Point3{0.2, 0.1, 0.752}})
    EXPECT_FLOAT_EQ(float(fast.probability(q)), float(reference.probability(q)));
}

TEST(MappingScan, EarlyStoppingFastPathAgreesWithOctomapOnAFullFrame) {
  const std::vector<Point3> frame = tabletop_frame(kEye, kTarget, 1);
  OccupancyMap reference(with(InsertMethod::kOctomap, true)), fast(with(InsertMethod::kFast, false));
  insert(reference, frame, kEye, 1);
  const ScanStats s = insert(fast, frame, kEye, 1);
  EXPECT_EQ(s.rays, s.points);
  const MapComparison c = OccupancyMap::compare(reference, fast);
  EXPECT_GE(c.agreement(), 0.995) << "known " << c.known_cells() << " same " << c.same_state();
  // Occupied cells are the end cells in both: exactly the same set.
  EXPECT_EQ(c.counts[2][2], s.occupied_cells);
  EXPECT_EQ(c.counts[2][1] + c.counts[1][2] + c.counts[0][2] + c.counts[2][0], 0u);
}

TEST(MappingScan, ThreadedExactFastPathReproducesOctomapCellForCell) {
  // Full frame (> 4096 rays per share): the marking really runs on 1, 2 and 3 threads.
  const std::vector<Point3> frame = tabletop_frame(kEye, kTarget, 1);
  OccupancyMap reference(with(InsertMethod::kOctomap, true));
  insert(reference, frame, kEye, 1);
  for (int threads : {1, 2, 3}) {
    OccupancyMap fast(with(InsertMethod::kFast, true, threads));
    const ScanStats s = insert(fast, frame, kEye, 1);
    EXPECT_EQ(s.method, InsertMethod::kFast);
    const MapComparison c = OccupancyMap::compare(reference, fast);
    EXPECT_EQ(c.same_state(), c.known_cells()) << threads << " threads";
    EXPECT_EQ(fast.leaf_count(), reference.leaf_count()) << threads << " threads";
    for (const Point3& q : {Point3{0.0, 0.0, 0.952}, Point3{-0.3, 0.0, 1.2}, Point3{0.2, 0.1, 0.752}})
      EXPECT_FLOAT_EQ(float(fast.probability(q)), float(reference.probability(q))) << threads << " threads";
  }
}

TEST(MappingScan, TwoThreadsWithEarlyStoppingAgreeWithOneThreadAndWithOctomap) {
  // The early stop reads bits the other thread may be writing: the result may vary from run
  // to run, within the bound. Ten runs, each against OctoMap and against one thread.
  const std::vector<Point3> frame = tabletop_frame(kEye, kTarget, 1);
  OccupancyMap reference(with(InsertMethod::kOctomap, true)), one(with(InsertMethod::kFast, false, 1));
  insert(reference, frame, kEye, 1);
  const ScanStats s1 = insert(one, frame, kEye, 1);
  for (int run = 0; run < 10; ++run) {
    OccupancyMap two(with(InsertMethod::kFast, false, 2));
    const ScanStats s2 = insert(two, frame, kEye, 1);
    EXPECT_EQ(s2.rays, s1.rays);
    EXPECT_EQ(s2.occupied_cells, s1.occupied_cells);  // end cells: marked before the threads start
    EXPECT_GE(OccupancyMap::compare(one, two).agreement(), 0.999) << "run " << run;
    const MapComparison c = OccupancyMap::compare(reference, two);
    EXPECT_GE(c.agreement(), 0.995) << "run " << run;
    EXPECT_EQ(c.counts[2][1] + c.counts[1][2] + c.counts[0][2] + c.counts[2][0], 0u);
  }
}

TEST(MappingScan, SecondFrameIntoAnExistingTreeMatchesOctomap) {
  // Pruned leaves, existing inner nodes and clamped cells: the writer's expand/prune path.
  const std::vector<Point3> a = tabletop_frame(kEye, kTarget, 8);
  const Point3 eye2{-0.6, 0.35, 1.35};
  const std::vector<Point3> b = tabletop_frame(eye2, kTarget, 8);
  OccupancyMap reference(with(InsertMethod::kOctomap, true)), fast(with(InsertMethod::kFast, true));
  for (int i = 0; i < 3; ++i) {
    insert(reference, a, kEye, 8);
    insert(fast, a, kEye, 8);
  }
  insert(reference, b, eye2, 8);
  insert(fast, b, eye2, 8);
  const MapComparison c = OccupancyMap::compare(reference, fast);
  EXPECT_EQ(c.same_state(), c.known_cells());
  EXPECT_FLOAT_EQ(float(fast.probability({-0.3, 0.0, 1.2})), float(reference.probability({-0.3, 0.0, 1.2})));
  EXPECT_EQ(fast.leaf_count(), reference.leaf_count());  // pruned the same way
}

TEST(MappingScan, KeptBitmapsCarryNothingFromOneFrameToTheNext) {
  // The fast path keeps its bitmaps per thread between frames: a frame must give the same
  // map whatever frame (of another box) came before it on the thread.
  const std::vector<Point3> a = tabletop_frame(kEye, kTarget, 2);
  const Point3 eye2{-0.6, 0.35, 1.35};
  const std::vector<Point3> b = tabletop_frame(eye2, kTarget, 1);
  OccupancyMap first(with(InsertMethod::kFast, false, 1));
  const ScanStats s1 = insert(first, a, kEye, 2);
  OccupancyMap other(with(InsertMethod::kFast, false, 1));
  insert(other, b, eye2, 1);
  OccupancyMap again(with(InsertMethod::kFast, false, 1));
  const ScanStats s2 = insert(again, a, kEye, 2);
  EXPECT_EQ(s2.free_cells, s1.free_cells);
  EXPECT_EQ(s2.occupied_cells, s1.occupied_cells);
  EXPECT_EQ(again.leaf_count(), first.leaf_count());
  const MapComparison c = OccupancyMap::compare(first, again);
  EXPECT_EQ(c.same_state(), c.known_cells());
  EXPECT_EQ(c.known_cells(), s1.free_cells + s1.occupied_cells);
}

TEST(MappingScan, MaxRangeCutsRaysWithoutAHit) {
  MapParams p;
  p.max_range = 0.5;
  OccupancyMap map(p);
  map.insert_scan({{1.0, 0.0, 0.0}}, {0.0, 0.0, 0.0});
  EXPECT_NEAR(map.probability({0.25, 0.0, 0.0}), 0.4, 1e-6);
  EXPECT_EQ(map.probability({1.0, 0.0, 0.0}, 0.5), 0.5);  // no hit beyond the range
  EXPECT_EQ(map.probability({0.7, 0.0, 0.0}, 0.5), 0.5);
}

TEST(MappingScan, NanIsNoReturnOnlyWhenAllowed) {
  OccupancyMap map(0.01);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Point3> pts = {{0.5, 0.0, 0.0}, {nan, nan, nan}};
  const ScanStats s = map.insert_scan(&pts[0].x, 2, {0, 0, 0}, true);
  EXPECT_EQ(s.points, 1u);
  EXPECT_EQ(s.no_return, 1u);
  EXPECT_THROW(map.insert_scan(pts, {0, 0, 0}), pretouch::InputError);
  const std::vector<Point3> inf = {{std::numeric_limits<double>::infinity(), 0, 0}};
  EXPECT_THROW(map.insert_scan(&inf[0].x, 1, {0, 0, 0}, true), pretouch::InputError);
}

TEST(MappingScan, PointsOutsideTheKeyRangeAreAnInputErrorNamingIt) {
  OccupancyMap map(0.005);
  EXPECT_NEAR(map.key_range(), 163.84, 1e-9);
  try {
    map.insert_scan({{0.1, 0.0, 0.0}, {200.0, 0.0, 0.0}}, {0, 0, 0});
    FAIL() << "no error";
  } catch (const pretouch::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("points must be within OctoMap's key range [-163.84, 163.84)"), std::string::npos) << m;
    EXPECT_NE(m.find("row 1"), std::string::npos) << m;
  }
  EXPECT_EQ(map.leaf_count(), 0u);  // nothing inserted
  EXPECT_THROW(map.insert_scan({{0.1, 0.0, 0.0}}, {-170.0, 0, 0}), pretouch::InputError);
  EXPECT_THROW(map.probability({0, 0, 0}, 5.0), pretouch::InputError);
}

TEST(MappingScan, ConcurrentWritersGetConcurrentUseErrorAndTheMapStaysWhole) {
  // One marking thread: with two, early stopping may differ by a few cells from run to run,
  // and this compares maps for equality.
  const std::vector<Point3> frame = tabletop_frame(kEye, kTarget, 2);
  OccupancyMap map(with(InsertMethod::kFast, false, 1));
  std::atomic<int> ok{0}, refused{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 3; ++i) {
        try {
          insert(map, frame, kEye, 2);
          ++ok;
        } catch (const pretouch::ConcurrentUseError&) {
          ++refused;
        }
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok + refused, 12);
  EXPECT_GE(ok, 1);
  // The map equals `ok` sequential insertions of the frame.
  OccupancyMap sequential(with(InsertMethod::kFast, false, 1));
  for (int i = 0; i < ok; ++i) insert(sequential, frame, kEye, 2);
  EXPECT_EQ(OccupancyMap::compare(map, sequential).agreement(), 1.0);
  EXPECT_FLOAT_EQ(float(map.probability({-0.3, 0.0, 1.2})), float(sequential.probability({-0.3, 0.0, 1.2})));
}
