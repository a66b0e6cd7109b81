#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "pretouch/world/mesh.hpp"
#include "pretouch/world/world.hpp"

using namespace pretouch::world;

TEST(WorldMesh, BoxVolumeAndCentroidAreExact) {
  const TriangleMesh m = make_box(0.1, 0.2, 0.3);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_NEAR(m.volume(), 0.1 * 0.2 * 0.3, 1e-12);
  EXPECT_NEAR(m.centroid().z(), 0.15, 1e-12);
  EXPECT_NEAR(m.centroid().x(), 0.0, 1e-12);
}

TEST(WorldMesh, CylinderAndConeVolumesMatchPolygonFormulas) {
  // A regular n-gon of circumradius r has area n r^2 sin(2 pi / n) / 2.
  const int n = 48;
  const double r = 0.04, h = 0.2, area = n * r * r * std::sin(2 * M_PI / n) / 2;
  EXPECT_NEAR(make_cylinder(r, h, n).volume(), area * h, 1e-12);
  EXPECT_NEAR(make_frustum(r, 0.0, h, n).volume(), area * h / 3, 1e-12);
  EXPECT_NEAR(make_frustum(r, 0.0, h, n).centroid().z(), h / 4, 1e-12);
}

TEST(WorldMesh, GableBoxAndBrickVolumes) {
  // body + triangular prism roof (fin off)
  const TriangleMesh g = make_gable_box(0.07, 0.07, 0.15, 0.03, 0.0, 0.0);
  EXPECT_NEAR(g.volume(), 0.07 * 0.07 * 0.15 + 0.5 * 0.07 * 0.03 * 0.07, 1e-12);
  const TriangleMesh b = make_studded_brick(0.032, 0.016, 0.0096, 4, 2);
  EXPECT_GT(b.volume(), 0.032 * 0.016 * 0.0096);
  EXPECT_LT(b.volume(), 0.032 * 0.016 * 0.0096 + 8 * M_PI * 0.0024 * 0.0024 * 0.0017);
}

TEST(WorldMesh, BadArgumentsNameTheParameter) {
  try {
    make_box(0.1, -1.0, 0.1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sy"), std::string::npos);
  }
  TriangleMesh m = make_box(1, 1, 1);
  m.triangles[4] = 99;
  EXPECT_THROW(m.validate("part"), std::invalid_argument);
  EXPECT_THROW(make_frustum(0.1, 0.1, 0.1, 2), std::invalid_argument);
}

namespace {
World one_box_world() {
  Table t;
  t.height = 0.7;
  World w(t);
  Object o;
  o.name = "box";
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.0, 0.7));
  o.parts.push_back({"body", make_box(0.2, 0.1, 0.3), Material()});
  w.add_object(o);
  return w;
}
}  // namespace

TEST(WorldRay, HitsBoxFaceAtClosedFormDistance) {
  const World w = one_box_world();
  // The box's -x face is at x = 0.0; a ray from x = -1 along +x at the box's height.
  const RayHit h = w.cast({-1.0, 0.01, 0.85}, {1.0, 0.0, 0.0});
  ASSERT_TRUE(h.hit());
  EXPECT_EQ(h.object, 0);
  EXPECT_NEAR(h.distance, 1.0, 1e-6);
  EXPECT_NEAR(h.normal.x(), -1.0, 1e-9);  // outward normal of the -x face
  // Straight down next to the box: the table top at z = 0.7.
  const RayHit t = w.cast({0.4, 0.0, 1.5}, {0.0, 0.0, -2.0});
  EXPECT_EQ(t.object, kTable);
  EXPECT_NEAR(t.distance, 0.8, 1e-6);
  EXPECT_NEAR(t.normal.z(), 1.0, 1e-9);
  // Off the table and past the box: nothing.
  EXPECT_FALSE(w.cast({-1.0, 0.0, 1.2}, {1.0, 0.0, 0.0}).hit());
  // max_distance short of the face: nothing.
  EXPECT_FALSE(w.cast({-1.0, 0.01, 0.85}, {1.0, 0.0, 0.0}, 0.9).hit());
  EXPECT_TRUE(w.occluded({-1.0, 0.0, 0.85}, {1.0, 0.0, 0.85}));
  EXPECT_FALSE(w.occluded({-1.0, 0.0, 1.2}, {1.0, 0.0, 1.2}));
}

TEST(WorldRay, MovingAnObjectRebuildsTheScene) {
  World w = one_box_world();
  w.set_pose(0, Eigen::Isometry3d(Eigen::Translation3d(0.3, 0.0, 0.7)));
  EXPECT_NEAR(w.cast({-1.0, 0.01, 0.85}, {1.0, 0.0, 0.0}).distance, 1.2, 1e-6);
  EXPECT_NEAR(w.center_of_mass(0).x(), 0.3, 1e-12);
  EXPECT_NEAR(w.center_of_mass(0).z(), 0.85, 1e-12);
}

TEST(WorldRay, InvalidObjectsAreRejectedWithTheField) {
  World w;
  Object o;
  o.parts.push_back({"p", make_box(1, 1, 1), Material()});
  o.mass = -1;
  try {
    w.add_object(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("objects[0].mass"), std::string::npos);
  }
  o.mass = 1;
  o.parts[0].material.absorption = 2.0;
  try {
    w.add_object(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("objects[0].parts[0].material.absorption"), std::string::npos);
  }
  EXPECT_THROW(w.cast({0, 0, 0}, {0, 0, 0}), std::invalid_argument);
}
