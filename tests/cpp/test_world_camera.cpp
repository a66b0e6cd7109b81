#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "pretouch/world/camera.hpp"

using namespace pretouch::world;

namespace {
World table_world(double height = 0.7, double size = 4.0) {
  Table t;
  t.height = height;
  t.size_x = size;
  t.size_y = size;
  return World(t);
}
CameraParams ideal() {
  CameraParams p;
  p.noise_k = 0.0;
  p.disparity_step = 0.0;
  p.baseline = 0.0;
  return p;
}
// Straight down from `h` above the table top at the origin.
Eigen::Isometry3d down(double z) { return look_at({0, 0, z}, {0, 0, 0}, {1, 0, 0}); }
int add_box(World& w, double x, double y, double z0, double sx, double sy, double sz, Material m) {
  Object o;
  o.name = "box";
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(x, y, z0));
  o.parts.push_back({"body", make_box(sx, sy, sz), m});
  return w.add_object(o);
}
std::size_t count(const DepthFrame& f, PixelStatus s) {
  std::size_t n = 0;
  for (PixelStatus x : f.status) n += x == s;
  return n;
}
}  // namespace

TEST(WorldCamera, LookAtBuildsAnOpticalFrame) {
  const Eigen::Isometry3d p = look_at({-1, 0, 1}, {0, 0, 1});
  EXPECT_TRUE(p.linear().col(2).isApprox(Eigen::Vector3d(1, 0, 0)));   // z forward
  EXPECT_TRUE(p.linear().col(0).isApprox(Eigen::Vector3d(0, -1, 0)));  // x right
  EXPECT_TRUE(p.linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1)));  // y down
  // Straight down along up: accepted, image up is world +x (optical y = -x).
  const Eigen::Isometry3d down = look_at({0, 0, 1}, {0, 0, 0});
  EXPECT_TRUE(down.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  EXPECT_TRUE(down.linear().col(1).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  EXPECT_NEAR(down.linear().determinant(), 1.0, 1e-12);
  EXPECT_THROW(look_at({-1e39, 0, 1.45}, {0, 0, 0}), pretouch::InputError);  // beyond range
}

TEST(WorldCamera, ProjectsAPlaneAtKnownDepth) {
  const World w = table_world();
  const DepthCamera cam(ideal());
  const DepthFrame f = cam.capture(w, down(1.7), 1);
  ASSERT_EQ(f.points.size(), 640u * 480u * 3u);
  EXPECT_EQ(f.valid_count(), 640u * 480u);
  const CameraParams& p = cam.params();
  for (int v : {0, 100, 479})
    for (int u : {0, 319, 639}) {
      const std::size_t i = std::size_t(v) * 640 + std::size_t(u);
      EXPECT_NEAR(f.points[3 * i + 2], 1.0, 1e-5);
      EXPECT_NEAR(f.points[3 * i], (u - p.cx) / p.fx, 1e-5);
      EXPECT_NEAR(f.points[3 * i + 1], (v - p.cy) / p.fy, 1e-5);
      EXPECT_EQ(f.labels[i], kTable);
    }
}

TEST(WorldCamera, DepthIsQuantizedInDisparity) {
  const World w = table_world();
  CameraParams p = ideal();
  p.disparity_step = 0.125;
  p.baseline = 0.075;
  const DepthFrame f = DepthCamera(p).capture(w, down(0.7 + 1.3), 0);
  const double fb = p.fx * p.baseline;
  const double z = f.points[3 * (240 * 640 + 320) + 2];
  const double steps = fb / z / p.disparity_step;
  EXPECT_NEAR(steps, std::round(steps), 1e-6);                     // on the disparity grid
  EXPECT_LE(std::abs(z - 1.3), 1.3 * 1.3 * p.disparity_step / fb);  // within one step
  EXPECT_GT(std::abs(z - 1.3), 1e-6);  // 1.3 m is not itself on the grid
}

TEST(WorldCamera, NoiseGrowsWithTheSquareOfRange) {
  const World w = table_world(0.7, 8.0);
  CameraParams p = ideal();
  p.noise_k = 1.6e-3;
  for (double range : {1.0, 2.0}) {
    const DepthFrame f = DepthCamera(p).capture(w, down(0.7 + range), 7);
    double sum = 0, sum2 = 0;
    const std::size_t n = 640 * 480;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = f.points[3 * i + 2] - range;
      sum += e;
      sum2 += e * e;
    }
    const double sigma = std::sqrt(sum2 / n - (sum / n) * (sum / n));
    EXPECT_NEAR(sigma, 1.6e-3 * range * range, 0.02 * 1.6e-3 * range * range);
    EXPECT_NEAR(sum / n, 0.0, 1e-4 * range * range);
  }
}

TEST(WorldCamera, SameSeedSameFrameOtherSeedOtherFrame) {
  World w = table_world();
  add_box(w, 0.0, 0.0, 0.7, 0.1, 0.1, 0.2, Material());
  const DepthCamera cam;
  const Eigen::Isometry3d pose = look_at({-0.8, 0.1, 1.5}, {0, 0, 0.75});
  const DepthFrame a = cam.capture(w, pose, 42), b = cam.capture(w, pose, 42), c = cam.capture(w, pose, 43);
  std::size_t same = 0, differ = 0;
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const bool nan_a = std::isnan(a.points[i]);
    ASSERT_EQ(nan_a, std::isnan(b.points[i]));
    if (!nan_a) {
      ASSERT_EQ(a.points[i], b.points[i]);
      same += a.points[i] == c.points[i];
      differ += a.points[i] != c.points[i];
    }
  }
  EXPECT_GT(differ, same / 10);
}

TEST(WorldCamera, TransparentObjectReturnsNothingAndShadowsTheTable) {
  Material glass;
  glass.optical = Optical::Transparent;
  const Eigen::Isometry3d pose = look_at({-0.8, 0.0, 1.4}, {0, 0, 0.7});
  const DepthCamera cam(ideal());
  World empty = table_world();
  World with_glass = table_world();
  add_box(with_glass, 0.0, 0.0, 0.7, 0.08, 0.08, 0.25, glass);
  const DepthFrame f0 = cam.capture(empty, pose, 0), f1 = cam.capture(with_glass, pose, 0);
  std::size_t glass_pixels = 0;
  for (std::size_t i = 0; i < f1.status.size(); ++i) {
    if (f1.labels[i] != 0) continue;
    ++glass_pixels;
    EXPECT_EQ(f1.status[i], PixelStatus::Transparent);
    EXPECT_TRUE(std::isnan(f1.points[3 * i + 2]));
    EXPECT_EQ(f0.status[i], PixelStatus::Valid);  // the table was seen there without it
  }
  EXPECT_GT(glass_pixels, 1000u);
  // Every pixel that saw the table without the glass and something else with it is a
  // hole: no depth at all, not the table behind.
  EXPECT_EQ(f0.valid_count() - f1.valid_count(), glass_pixels);
}

TEST(WorldCamera, SpecularFailsAtMirrorAndGrazingAngles) {
  World w = table_world();
  Material foil;
  foil.optical = Optical::Specular;  // mirror below 10 deg, away beyond 50 deg
  add_box(w, 0.0, 0.0, 0.7, 2.0, 2.0, 0.01, foil);
  const DepthCamera cam(ideal());
  auto centre_status = [&](double incidence_deg) {
    const double a = incidence_deg * M_PI / 180, d = 1.0;
    const Eigen::Vector3d target(0, 0, 0.71);
    const Eigen::Vector3d eye = target + d * Eigen::Vector3d(-std::sin(a), 0, std::cos(a));
    const DepthFrame f = cam.capture(w, look_at(eye, target, {1, 0, 0.0001}), 0);
    return f.status[240 * 640 + 320];
  };
  EXPECT_EQ(centre_status(0.5), PixelStatus::Specular);
  EXPECT_EQ(centre_status(30), PixelStatus::Valid);
  EXPECT_EQ(centre_status(70), PixelStatus::Specular);
}

TEST(WorldCamera, ProjectorParallaxShadowsBesideTallObjects) {
  World w = table_world();
  add_box(w, 0.0, 0.0, 0.7, 0.1, 0.1, 0.3, Material());
  CameraParams p = ideal();
  EXPECT_EQ(count(DepthCamera(p).capture(w, down(1.9), 0), PixelStatus::Shadow), 0u);
  p.baseline = 0.075;
  EXPECT_GT(count(DepthCamera(p).capture(w, down(1.9), 0), PixelStatus::Shadow), 500u);
}

TEST(WorldCamera, RangeGateAndBadParameters) {
  const World w = table_world();
  const DepthFrame f = DepthCamera(ideal()).capture(w, down(0.7 + 0.3), 0);
  EXPECT_EQ(count(f, PixelStatus::OutOfRange), 640u * 480u);
  CameraParams p;
  p.fx = -1;
  try {
    DepthCamera c(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos);
  }
  p = CameraParams();
  p.max_range = 0.2;
  EXPECT_THROW(DepthCamera c(p), std::invalid_argument);
}
