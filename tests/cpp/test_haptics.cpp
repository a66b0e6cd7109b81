// The proxy against closed forms (one sphere, a plane of spheres, a crease, a corner, a gap
// narrower than the proxy), its invariants (never inside a sphere, no jitter, bounded
// force steps), inserts from a second thread, and bad input.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <thread>

#include "pretouch/common/errors.hpp"
#include "pretouch/haptics/cloud.hpp"
#include "pretouch/haptics/proxy.hpp"

using namespace pretouch::haptics;
using Eigen::Vector3d;

namespace {

constexpr double kDt = 1e-3;
constexpr double kPi = 3.14159265358979323846;

ProxyParams spring_only() {
  ProxyParams p;
  p.damping = 0.0;        // closed forms: force = k (proxy - hip)
  p.force_limit = 100.0;  // far above any force here
  return p;
}

Eigen::Matrix3Xd one(const Vector3d& p) { return p; }

// Minimum distance from x to the cloud's points.
double clearance(const SphereCloud& c, const Vector3d& x) {
  double d = 0.0;
  c.nearest_brute_force(x, &d);
  return d;
}

// Moves the HIP from a to b in n equal steps; returns the last state.
HapticState sweep(HapticRenderer& r, const Vector3d& a, const Vector3d& b, int n) {
  HapticState s;
  for (int i = 0; i <= n; ++i) s = r.update(a + (b - a) * (static_cast<double>(i) / n), kDt);
  return s;
}

}  // namespace

TEST(HapticsProxy, OneSphereOnAxisStopsOnTheSurfaceWithForceKTimesDepth) {
  const ProxyParams p = spring_only();
  HapticRenderer r(p);
  r.cloud()->insert(one(Vector3d::Zero()));
  const Vector3d hip(0, 0, 0.001);  // 2 mm deep in a 3 mm sphere
  r.update(Vector3d(0, 0, 0.01), kDt);
  const HapticState s = r.update(hip, kDt);
  EXPECT_NEAR(s.proxy.z(), p.radius, 1e-12);
  EXPECT_NEAR(s.proxy.head<2>().norm(), 0.0, 1e-15);
  EXPECT_NEAR(s.force.z(), p.stiffness * (p.radius - hip.z()), 1e-9);
  EXPECT_EQ(s.active_constraints, 1);
}

TEST(HapticsProxy, OneSphereOffAxisSlidesToTheClosestSurfacePoint) {
  const ProxyParams p = spring_only();
  HapticRenderer r(p);
  r.cloud()->insert(one(Vector3d::Zero()));
  r.update(Vector3d(0.004, 0, 0.004), kDt);
  const Vector3d hip(-0.0004, 0.0003, 0.001);
  HapticState s;
  for (int i = 0; i < 200; ++i) s = r.update(hip, kDt);
  const Vector3d expected = p.radius * hip.normalized();
  EXPECT_LT((s.proxy - expected).norm(), 1e-8);
  EXPECT_LT((s.force - p.stiffness * (expected - hip)).norm(), 1e-5);
  // At rest: repeated updates do not move it (no jitter).
  const Vector3d rest = s.proxy;
  for (int i = 0; i < 1000; ++i) s = r.update(hip, kDt);
  EXPECT_LT((s.proxy - rest).norm(), 1e-12);
}

TEST(HapticsProxy, PlaneOfSpheresProxySlidesWithANormalForce) {
  const ProxyParams p = spring_only();
  HapticRenderer r(p);
  const double s = 0.001;
  Eigen::Matrix3Xd grid(3, 41 * 41);
  int k = 0;
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) grid.col(k++) = Vector3d(i * s, j * s, 0.0);
  r.cloud()->insert(grid);
  // Lowest point of the union's top surface: above a grid square's centre.
  const double z_min = std::sqrt(p.radius * p.radius - 0.5 * s * s);
  r.update(Vector3d(-0.01, 0, 0.01), kDt);
  sweep(r, Vector3d(-0.01, 0, 0.01), Vector3d(-0.01, 0, 0.001), 100);
  // The union of spheres is a bumpy surface (bumps r - z_min = 42 um high, s apart): a
  // deep HIP pulls the proxy into the nearest valley, so it may lead or lag by up to s / 2
  // (a texture, not jitter); on average the force is normal (no drag: frictionless).
  double worst_lag = 0.0, worst_tilt = 0.0, sum_fx = 0.0, sum_fz = 0.0;
  for (int i = 0; i <= 2000; ++i) {
    const Vector3d hip(-0.01 + 0.02 * i / 2000.0, 0.0, 0.001);
    const HapticState st = r.update(hip, kDt);
    ASSERT_GE(st.proxy.z(), z_min - 1e-9);
    ASSERT_LE(st.proxy.z(), p.radius + 1e-9);
    ASSERT_NEAR(st.proxy.y(), 0.0, 1e-12);
    worst_lag = std::max(worst_lag, std::abs(st.proxy.x() - hip.x()));
    worst_tilt = std::max(worst_tilt, std::hypot(st.force.x(), st.force.y()) / st.force.z());
    sum_fx += st.force.x();
    sum_fz += st.force.z();
  }
  EXPECT_LE(worst_lag, s / 2);
  EXPECT_LT(worst_tilt, 0.5 * s / (z_min - 0.001));
  EXPECT_LT(std::abs(sum_fx), 0.02 * sum_fz);
  std::printf("plane of spheres: worst lag %.3g m, worst tilt %.3g, mean Fx/Fz %.3g\n", worst_lag, worst_tilt,
              sum_fx / sum_fz);
}

TEST(HapticsProxy, CreaseOfTwoSpheresHoldsTheProxyAndLetsItSlideAlongTheCrease) {
  const ProxyParams p = spring_only();
  HapticRenderer r(p);
  const double g = 0.004;  // < 2 r: the spheres overlap
  Eigen::Matrix3Xd pts(3, 2);
  pts << -g / 2, g / 2, 0, 0, 0, 0;
  r.cloud()->insert(pts);
  const double crease_z = std::sqrt(p.radius * p.radius - g * g / 4);
  r.update(Vector3d(0, 0, 0.01), kDt);
  HapticState st = sweep(r, Vector3d(0, 0, 0.01), Vector3d(0, 0, -0.01), 400);
  EXPECT_EQ(st.active_constraints, 2);
  EXPECT_NEAR(st.proxy.x(), 0.0, 1e-9);
  EXPECT_NEAR(st.proxy.z(), crease_z, 1e-9);
  // Sideways along y: the proxy follows the crease as far as it runs (a circle of radius
  // crease_z around the x axis), staying on both spheres.
  st = sweep(r, Vector3d(0, 0, -0.01), Vector3d(0, 0.0005, 0.0005), 200);
  for (int i = 0; i < 200; ++i) st = r.update(Vector3d(0, 0.0005, 0.0005), kDt);
  EXPECT_EQ(st.active_constraints, 2);
  EXPECT_NEAR(std::hypot(st.proxy.y(), st.proxy.z()), crease_z, 1e-8);
  EXPECT_NEAR(st.proxy.y() / st.proxy.z(), 1.0, 1e-6);
}

TEST(HapticsProxy, CornerOfThreeSpheresHoldsTheProxyStill) {
  const ProxyParams p = spring_only();
  HapticRenderer r(p);
  const double e = 0.004;  // triangle side < 2 r
  Eigen::Matrix3Xd pts(3, 3);
  pts << 0, e, e / 2, 0, 0, e * std::sqrt(3.0) / 2, 0, 0, 0;
  r.cloud()->insert(pts);
  const Vector3d centroid(e / 2, e * std::sqrt(3.0) / 6, 0);
  const double circum = e / std::sqrt(3.0);
  const double pocket_z = std::sqrt(p.radius * p.radius - circum * circum);
  r.update(centroid + Vector3d(0.0003, -0.0002, 0.01), kDt);
  HapticState st = sweep(r, centroid + Vector3d(0.0003, -0.0002, 0.01), centroid - Vector3d(0, 0, 0.005), 400);
  for (int i = 0; i < 200; ++i) st = r.update(centroid - Vector3d(0, 0, 0.005), kDt);
  EXPECT_EQ(st.active_constraints, 3);
  EXPECT_LT((st.proxy - (centroid + Vector3d(0, 0, pocket_z))).norm(), 1e-8);
  EXPECT_NEAR(st.force.z(), p.stiffness * (pocket_z + 0.005), 1e-4);
}

TEST(HapticsProxy, NoPassThroughAGapNarrowerThanTheProxyButThroughAWiderOne) {
  for (double g : {0.0055, 0.0065}) {  // 2 r = 6 mm
    HapticRenderer r(spring_only());
    Eigen::Matrix3Xd pts(3, 2);
    pts << -g / 2, g / 2, 0, 0, 0, 0;
    r.cloud()->insert(pts);
    r.update(Vector3d(0.0001, 0, 0.01), kDt);
    const HapticState st = sweep(r, Vector3d(0.0001, 0, 0.01), Vector3d(0.0001, 0, -0.01), 50);
    if (g < 0.006)
      EXPECT_GT(st.proxy.z(), 0.0) << "gap " << g;
    else
      EXPECT_NEAR(st.proxy.z(), -0.01, 1e-12) << "gap " << g;
  }
}

TEST(HapticsProxy, FastJumpsNeverCrossAWallOfSpheres) {
  ProxyParams p = spring_only();
  p.max_step = 0.05;  // allow a 2 cm jump per update
  HapticRenderer r(p);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  Eigen::Matrix3Xd wall(3, 2000);
  for (int i = 0; i < 2000; ++i) wall.col(i) = Vector3d(u(rng), u(rng), 0.0);  // mean spacing ~0.9 mm
  r.cloud()->insert(wall);
  r.update(Vector3d(0, 0, 0.01), kDt);
  std::uniform_real_distribution<double> w(-0.01, 0.01);
  for (int i = 0; i < 3000; ++i) {
    const Vector3d hip(w(rng), w(rng), (i % 2 ? -0.01 : 0.01) + 0.5 * w(rng));
    const HapticState st = r.update(hip, kDt);
    ASSERT_GE(clearance(*r.cloud(), st.proxy), p.radius * (1 - 1e-9)) << "update " << i;
    ASSERT_GT(st.proxy.z(), 0.0) << "update " << i;
    ASSERT_TRUE(st.force.allFinite());
  }
}

TEST(HapticsProxy, APocketOfTwelveTouchingSpheresStillHoldsTheProxyOut) {
  // More touching spheres than the projection takes (8): the rest still block the move.
  HapticRenderer r(spring_only());
  const double rho = 0.002;
  Eigen::Matrix3Xd ring(3, 12);
  for (int i = 0; i < 12; ++i) ring.col(i) = Vector3d(rho * std::cos(i * kPi / 6), rho * std::sin(i * kPi / 6), 0);
  r.cloud()->insert(ring);
  r.update(Vector3d(0, 0, 0.01), kDt);
  HapticState st = sweep(r, Vector3d(0, 0, 0.01), Vector3d(0, 0, -0.005), 100);
  EXPECT_GE(st.active_constraints, 9);
  for (int i = 0; i < 500; ++i) {
    const double a = 0.05 * i;
    st = r.update(Vector3d(0.0015 * std::cos(a), 0.0015 * std::sin(a), -0.005), kDt);
    ASSERT_GE(clearance(*r.cloud(), st.proxy), r.params().radius * (1 - 1e-9)) << "update " << i;
  }
}

TEST(HapticsProxy, ForceChangesBoundedlyAsTheHipCrossesOverlappingSpheres) {
  ProxyParams p = spring_only();
  HapticRenderer r(p);
  Eigen::Matrix3Xd row(3, 21);
  for (int i = 0; i <= 20; ++i) row.col(i) = Vector3d((i - 10) * 0.002, 0, 0);  // 2 mm apart, r = 3 mm
  r.cloud()->insert(row);
  r.update(Vector3d(-0.015, 0, 0.01), kDt);
  sweep(r, Vector3d(-0.015, 0, 0.01), Vector3d(-0.015, 0, 0.0015), 100);
  Vector3d last = r.update(Vector3d(-0.015, 0, 0.0015), kDt).force;
  const double step = 1e-4;  // 0.1 m/s at 1 kHz
  double worst = 0.0;
  for (int i = 1; i <= 300; ++i) {
    const HapticState st = r.update(Vector3d(-0.015 + i * step, 0, 0.0015), kDt);
    worst = std::max(worst, (st.force - last).norm());
    last = st.force;
  }
  // The proxy's path over the bumps is at most a few times the HIP's; popping into the
  // next crease would be a step of order k r = 2.4 N.
  EXPECT_LT(worst, 3.0 * p.stiffness * step);
  std::printf("row of spheres: worst force step %.3g N (k |dHIP| = %.3g N)\n", worst, p.stiffness * step);
}

TEST(HapticsProxy, ForceIsSaturatedInMagnitudeKeepingItsDirection) {
  ProxyParams p;
  p.damping = 0.0;
  p.force_limit = 1.0;
  HapticRenderer r(p);
  r.cloud()->insert(one(Vector3d::Zero()));
  r.update(Vector3d(0.01, 0.01, 0.01), kDt);
  const Vector3d hip(0.0005, 0.0005, 0.0005);
  HapticState st;
  for (int i = 0; i < 100; ++i) st = r.update(hip, kDt);
  EXPECT_TRUE(st.saturated);
  EXPECT_NEAR(st.force.norm(), 1.0, 1e-12);
  EXPECT_LT((st.force.normalized() - Vector3d::Ones().normalized()).norm(), 1e-6);
}

TEST(HapticsProxy, DampingOpposesTheRelativeVelocity) {
  ProxyParams p;
  p.damping = 2.0;
  p.force_limit = 100.0;
  HapticRenderer r(p);
  r.cloud()->insert(one(Vector3d::Zero()));
  r.update(Vector3d(0, 0, 0.01), kDt);
  r.update(Vector3d(0, 0, 0.002), kDt);
  // Proxy stays at r; the HIP moves down 0.1 mm: relative velocity +0.1 m/s upward.
  const HapticState st = r.update(Vector3d(0, 0, 0.0019), kDt);
  EXPECT_NEAR(st.force.z(), p.stiffness * (p.radius - 0.0019) + p.damping * 0.1, 1e-9);
}

TEST(HapticsProxy, FreeSpaceProxyTracksTheHipWithZeroForce) {
  HapticRenderer r;
  r.cloud()->insert(one(Vector3d(1, 1, 1)));
  r.update(Vector3d::Zero(), kDt);
  const HapticState st = r.update(Vector3d(0.002, -0.001, 0.003), kDt);
  EXPECT_LT((st.proxy - st.hip).norm(), 1e-15);
  EXPECT_LT(st.force.norm(), 1e-9);
  EXPECT_EQ(st.active_constraints, 0);
}

TEST(HapticsProxy, StepLimitBoundsTheProxysMovePerUpdate) {
  ProxyParams p;
  p.max_step = 0.001;
  HapticRenderer r(p);
  r.update(Vector3d::Zero(), kDt);
  const HapticState st = r.update(Vector3d(0.01, 0, 0), kDt);
  EXPECT_NEAR(st.proxy.x(), 0.001, 1e-12);
}

TEST(HapticsCloud, InsertsFromASecondThreadWhileRendering) {
  ProxyParams p = spring_only();
  HapticRenderer r(p);
  std::atomic<bool> rendering{false};
  std::atomic<int> inserted_while_rendering{0};
  // The loop sweeps the HIP along x at z = 0 while a second thread builds a wall at
  // x = 0.02 (ahead of the HIP) one point at a time.
  std::thread inserter([&] {
    while (!rendering.load()) std::this_thread::yield();
    for (int i = -10; i <= 10; ++i)
      for (int j = -10; j <= 10; ++j) {
        r.cloud()->insert(one(Vector3d(0.02, i * 0.001, j * 0.001)));
        inserted_while_rendering += rendering.load() ? 1 : 0;
      }
  });
  r.update(Vector3d::Zero(), kDt);
  rendering = true;
  long updates = 0;
  while (r.cloud()->size() < 441u || updates < 2000) {
    const double x = std::min(0.00001 * static_cast<double>(updates), 0.01);
    const HapticState st = r.update(Vector3d(x, 0, 0), kDt);
    ASSERT_TRUE(st.force.allFinite());
    ++updates;
  }
  rendering = false;
  inserter.join();
  EXPECT_EQ(r.cloud()->size(), 441u);
  EXPECT_GT(inserted_while_rendering.load(), 0);
  // The wall built while rendering now stops the proxy.
  HapticState st = sweep(r, Vector3d(0.01, 0, 0), Vector3d(0.03, 0, 0), 100);
  EXPECT_NEAR(st.proxy.x(), 0.02 - p.radius, 1e-4);
  EXPECT_NEAR(st.force.x(), p.stiffness * (0.02 - p.radius - 0.03), 0.1);
}

TEST(HapticsCloud, APointInsertedAroundTheProxyDoesNotShoveIt) {
  HapticRenderer r(spring_only());
  r.update(Vector3d::Zero(), kDt);
  r.cloud()->insert(one(Vector3d(0.001, 0, 0)));  // proxy now 1 mm from it, inside
  HapticState st = r.update(Vector3d::Zero(), kDt);
  EXPECT_LT(st.proxy.norm(), 1e-15);  // no jump
  st = r.update(Vector3d(0.0005, 0, 0), kDt);  // deeper: refused
  EXPECT_LT(st.proxy.x(), 1e-12);
  st = sweep(r, Vector3d(0.0005, 0, 0), Vector3d(-0.005, 0, 0), 20);  // outward: free
  EXPECT_NEAR(st.proxy.x(), -0.005, 1e-12);
}

TEST(HapticsCloud, HashNearestMatchesBruteForce) {
  SphereCloud c(0.003);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.05);
  Eigen::Matrix3Xd pts(3, 5000);
  for (int i = 0; i < 5000; ++i) pts.col(i) = Vector3d(n(rng), n(rng), n(rng));
  EXPECT_EQ(c.insert(pts), 5000u);
  for (int i = 0; i < 300; ++i) {
    const Vector3d q(n(rng) * 2, n(rng) * 2, n(rng) * 2);
    double d1 = 0, d2 = 0;
    EXPECT_EQ(c.nearest(q, &d1), c.nearest_brute_force(q, &d2));
    EXPECT_DOUBLE_EQ(d1, d2);
  }
}

TEST(HapticsCloud, DuplicatesAreDroppedAndBadPointsRefusedWhole) {
  SphereCloud c(0.003, 1e-6);
  Eigen::Matrix3Xd pts(3, 3);
  pts << 0, 0, 1e-7, 0, 0, 0, 0, 0, 0;  // an exact and a near duplicate
  EXPECT_EQ(c.insert(pts), 1u);
  Eigen::Matrix3Xd bad(3, 2);
  bad << 0.01, NAN, 0, 0, 0, 0;
  try {
    c.insert(bad);
    FAIL() << "NaN point accepted";
  } catch (const pretouch::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("points"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("column 1"), std::string::npos);
  }
  EXPECT_EQ(c.size(), 1u);  // nothing of the bad batch
  Eigen::Matrix3Xd far(3, 1);
  far << 1e7, 0, 0;
  EXPECT_THROW(c.insert(far), pretouch::InputError);
  EXPECT_THROW(SphereCloud(0.0), pretouch::InputError);
  EXPECT_THROW(SphereCloud(0.003, 0.004), pretouch::InputError);
  EXPECT_THROW(SphereCloud(0.003, 0.0, std::size_t{1} << 40), pretouch::InputError);
}

TEST(HapticsProxy, NonFiniteHipGivesZeroForceAndHoldsTheProxy) {
  HapticRenderer r(spring_only());
  r.cloud()->insert(one(Vector3d::Zero()));
  r.update(Vector3d(0, 0, 0.01), kDt);
  const Vector3d held = r.update(Vector3d(0, 0, 0.001), kDt).proxy;
  for (double bad : {NAN, INFINITY, -INFINITY}) {
    const HapticState st = r.update(Vector3d(0, bad, 0.001), kDt);
    EXPECT_FALSE(st.valid);
    EXPECT_EQ(st.force, Vector3d::Zero());
    EXPECT_EQ(st.proxy, held);
  }
  const HapticState st = r.update(Vector3d(0, 0, 0.001), kDt);
  EXPECT_TRUE(st.valid);
  EXPECT_TRUE(st.force.allFinite());
  EXPECT_EQ(st.proxy, held);
}

TEST(HapticsProxy, ParamsValidationNamesTheField) {
  auto expect_named = [](ProxyParams p, const char* field) {
    try {
      HapticRenderer r(p);
      FAIL() << field << " accepted";
    } catch (const pretouch::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field, 0), 0u) << e.what();
    }
  };
  ProxyParams p;
  p.radius = 0.0;
  expect_named(p, "radius");
  p = ProxyParams();
  p.force_limit = 0.0;
  expect_named(p, "force_limit");
  p = ProxyParams();
  p.stiffness = NAN;
  expect_named(p, "stiffness");
  p = ProxyParams();
  p.damping = -1.0;
  expect_named(p, "damping");
  p = ProxyParams();
  p.max_step = 0.0;
  expect_named(p, "max_step");
  p = ProxyParams();
  p.max_iterations = 0;
  expect_named(p, "max_iterations");
  HapticRenderer r;
  EXPECT_THROW(r.update(Vector3d::Zero(), 0.0), pretouch::InputError);
  EXPECT_THROW(r.update(Vector3d::Zero(), NAN), pretouch::InputError);
}
