// Table shadows on synthetic scenes with closed-form answers: a hole in an unorganized
// table (absent points), and a pinhole camera's organized frame with a patch of
// no-return pixels; the pixel-ray fit against the camera that made the frame.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <string>

#include "perception_fixtures.hpp"
#include "pretouch/common/errors.hpp"
#include "pretouch/perception/shadows.hpp"

using namespace pretouch::perception;
using namespace perception_fixtures;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A 320 x 240 pinhole camera (f = 300 px) at `eye` looking at `target`, as optical frame
// axes (x right, y down, z forward) in the world.
struct Pinhole {
  Eigen::Vector3d eye{-0.6, 0.0, 1.4};
  Eigen::Matrix3d r;  // columns: optical x, y, z in the world
  double f = 300, cx = 160, cy = 120;
  int w = 320, h = 240;
  explicit Pinhole(const Eigen::Vector3d& target) {
    const Eigen::Vector3d z = (target - eye).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    r.col(0) = x;
    r.col(1) = z.cross(x);
    r.col(2) = z;
  }
  Eigen::Vector3d ray(double c, double row) const { return r * Eigen::Vector3d((c - cx) / f, (row - cy) / f, 1.0); }
};

}  // namespace

TEST(Shadows, HoleInAnUnorganizedTableIsFoundWithItsArea) {
  std::vector<double> xyz;
  std::vector<int> label;
  std::mt19937_64 rng(2);
  const Box box{0.35, -0.2, 0.08, 0.08, 0.12};
  add_table(xyz, label, -0.4, 0.6, -0.4, 0.4, 0.004, 0.0005, rng, {box}, 0.0, 0.1, 0.05);
  add_box(xyz, label, box, 0, 0.003);
  const Cloud c = unorganized(xyz);
  const TabletopResult seg = segment_tabletop(c, {}, {-0.6, 0.0, 1.4});
  ASSERT_EQ(seg.objects.size(), 1u) << seg.reason;
  const TableShadows s = find_table_shadows(c, seg);
  EXPECT_FALSE(s.used_no_return_pixels);
  ASSERT_GE(s.clusters.size(), 2u) << s.reason;  // the hole and the box's footprint
  // The hole: nodes with no point within 2 x 5 mm, i.e. a disc of radius 5 - 1 = 4 cm:
  // pi 0.04^2 / 0.005^2 = 201 nodes.
  const ShadowCluster* hole = nullptr;
  for (const auto& k : s.clusters)
    if (std::hypot(k.centroid[0] - 0.0, k.centroid[1] - 0.1) < 0.005) hole = &k;
  ASSERT_NE(hole, nullptr);
  EXPECT_NEAR(static_cast<double>(hole->indices.size()), kPi * 0.04 * 0.04 / (0.005 * 0.005), 20.0);
  for (std::size_t i : hole->indices) EXPECT_NEAR(s.points[3 * i + 2], kTableZ, 2e-3);
  // The box's own footprint is the shadow nearest the box.
  ASSERT_GE(s.object_shadow[0], 0);
  const ShadowCluster& under = s.clusters[static_cast<std::size_t>(s.object_shadow[0])];
  EXPECT_NEAR(under.centroid[0], 0.35, 0.01);
  EXPECT_NEAR(under.centroid[1], -0.2, 0.01);
  EXPECT_EQ(under.nearest_object, 0);
}

TEST(Shadows, PixelRaysFitThePinholeThatMadeTheFrame) {
  const Pinhole cam(Eigen::Vector3d(0.1, 0.0, kTableZ));
  Cloud c;
  c.width = static_cast<std::size_t>(cam.w);
  c.height = static_cast<std::size_t>(cam.h);
  for (int row = 0; row < cam.h; ++row)
    for (int col = 0; col < cam.w; ++col) {
      const Eigen::Vector3d d = cam.ray(col, row);
      const double t = (kTableZ - cam.eye.z()) / d.z();  // every pixel sees the table plane
      const Eigen::Vector3d p = cam.eye + t * d;
      c.xyz.insert(c.xyz.end(), {p.x(), p.y(), p.z()});
    }
  const PixelRays rays = fit_pixel_rays(c, {cam.eye.x(), cam.eye.y(), cam.eye.z()});
  EXPECT_LT(rays.median_error, 1e-9);
  Eigen::Matrix3d a;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a(i, j) = rays.a[static_cast<std::size_t>(3 * i + j)];
  for (auto [col, row] : {std::pair{0.0, 0.0}, {319.0, 239.0}, {17.5, 200.25}})
    EXPECT_LT((a * Eigen::Vector3d(col, row, 1)).normalized().cross(cam.ray(col, row).normalized()).norm(), 1e-9);
  EXPECT_THROW(fit_pixel_rays(unorganized(c.xyz), {0, 0, 0}), pretouch::InputError);
}

TEST(Shadows, NoReturnPixelsOfAnOrganizedFrameMarkTheirPatch) {
  // The camera sees the table; the pixels whose rays meet the table within 4 cm of
  // (0.1, 0.05) return nothing, as behind a glass. A box stands elsewhere.
  const Pinhole cam(Eigen::Vector3d(0.1, 0.0, kTableZ));
  const Box box{0.1, -0.25, 0.08, 0.08, 0.1};
  Cloud c;
  c.width = static_cast<std::size_t>(cam.w);
  c.height = static_cast<std::size_t>(cam.h);
  std::size_t dark = 0;
  for (int row = 0; row < cam.h; ++row)
    for (int col = 0; col < cam.w; ++col) {
      const Eigen::Vector3d d = cam.ray(col, row);
      double t = (kTableZ - cam.eye.z()) / d.z();
      Eigen::Vector3d p = cam.eye + t * d;
      // The box's top face, if the ray meets it first.
      const double tt = (kTableZ + box.sz - cam.eye.z()) / d.z();
      const Eigen::Vector3d q = cam.eye + tt * d;
      if (std::abs(q.x() - box.cx) < box.sx / 2 && std::abs(q.y() - box.cy) < box.sy / 2) p = q;
      const bool glass = std::hypot(p.x() - 0.1, p.y() - 0.05) < 0.04 && std::abs(p.z() - kTableZ) < 1e-9;
      const bool table = std::abs(p.x() - 0.1) < 0.5 && std::abs(p.y()) < 0.45;
      if (glass || !table) {
        c.xyz.insert(c.xyz.end(), {NAN, NAN, NAN});
        dark += glass;
      } else {
        c.xyz.insert(c.xyz.end(), {p.x(), p.y(), p.z()});
      }
    }
  ASSERT_GT(dark, 200u);
  TabletopParams tp;
  tp.min_cluster_points = 20;  // only the box's top face is seen
  const TabletopResult seg = segment_tabletop(c, tp, {cam.eye.x(), cam.eye.y(), cam.eye.z()});
  ASSERT_TRUE(seg.has_table) << seg.reason;
  const TableShadows s = find_table_shadows(c, seg);
  EXPECT_TRUE(s.used_no_return_pixels) << s.reason;
  const ShadowCluster* patch = nullptr;
  for (const auto& k : s.clusters)
    if (std::hypot(k.centroid[0] - 0.1, k.centroid[1] - 0.05) < 0.005) patch = &k;
  ASSERT_NE(patch, nullptr);
  EXPECT_GT(patch->no_return_nodes, 0u);
  // Every node of the patch lies within the dark disc (plus one node of rounding).
  for (std::size_t i : patch->indices)
    EXPECT_LT(std::hypot(s.points[3 * i] - 0.1, s.points[3 * i + 1] - 0.05), 0.04 + 0.005);
  // Without the no-return rays the disc shrinks by the observed radius (4 - 1 = 3 cm).
  ShadowParams grid_only;
  grid_only.use_no_return_pixels = false;
  const TableShadows g = find_table_shadows(c, seg, grid_only);
  EXPECT_FALSE(g.used_no_return_pixels);
  std::size_t g_nodes = 0;
  for (const auto& k : g.clusters)
    if (std::hypot(k.centroid[0] - 0.1, k.centroid[1] - 0.05) < 0.005) g_nodes = k.indices.size();
  EXPECT_LT(g_nodes, patch->indices.size());
}

TEST(Shadows, RefusesBadParametersAndATablelessSegmentation) {
  TabletopResult none;
  none.reason = "no table: test";
  EXPECT_THROW(find_table_shadows(unorganized({0, 0, 1}), none), pretouch::InputError);
  ShadowParams p;
  p.resolution = -1;
  EXPECT_THROW(p.validate(), pretouch::InputError);
}
