#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "world_fixtures.hpp"

#include "pretouch/world/sensors.hpp"

using namespace pretouch::world;

using pretouch::world::testing::kTableTop;
using pretouch::world::testing::table_world;

namespace {
int add_box(World& w, double sx, double sy, double sz, double x, double y, Material m = Material()) {
  Object o;
  o.name = "box";
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(x, y, kTableTop));
  o.parts.push_back({"body", make_box(sx, sy, sz), m});
  return w.add_object(o);
}
// Wrist approaching along world +x, closing along world y (left finger at +y), fingertip
// centre at (x_tip, y, z).
Eigen::Isometry3d wrist_at(double x_tip, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x_tip - 0.1615, y, z));
}
}  // namespace

TEST(WorldSensors, SeashellDistanceToAFaceIsTheGap) {
  World w = table_world();
  // A 6 cm box centred at y = 0; the left fingertip at y = 0.03 + 0.004 looks down -y.
  add_box(w, 0.06, 0.06, 0.2, 0.0, 0.0);
  const SeashellGeometry g = seashell_geometry(w, Gripper(), wrist_at(0.0, 0.0, 0.8), 0.068, true);
  EXPECT_NEAR(g.distance_mean, 0.004, 1e-6);
  EXPECT_NEAR(g.distance_min, 0.004, 1e-6);
  EXPECT_NEAR(g.distance_center, 0.004, 1e-6);
  EXPECT_DOUBLE_EQ(g.hit_fraction, 1.0);
  EXPECT_EQ(g.object, 0);
  // The face spans +-3 cm around the opening, beyond the 25 mm measured: infinite.
  EXPECT_TRUE(std::isinf(g.obstacle_radius));
  EXPECT_NEAR(g.direction.y(), -1.0, 1e-12);
}

TEST(WorldSensors, SeashellTipMountLooksAlongTheApproachFromTheEndFace) {
  World w = table_world();
  // The same 6 cm box; the hand beside it approaching along +x, its fingertips' end face
  // (wrist x = 0.185) 7 mm before the box's face at x = -0.03. The left finger's pipe sits
  // on that face 4 mm outward of the pad (y = 0.034 + 0.004 = 0.038 off the wrist axis).
  add_box(w, 0.06, 0.2, 0.2, 0.0, 0.0);
  SeashellParams p;
  p.mount = SeashellMount::Tip;
  const Eigen::Isometry3d wrist(Eigen::Translation3d(-0.03 - 0.007 - 0.185, 0.0, 0.8));
  const SeashellGeometry g = seashell_geometry(w, Gripper(), wrist, 0.068, true, p);
  EXPECT_NEAR(g.distance_mean, 0.007, 1e-6);
  EXPECT_NEAR(g.origin.x(), -0.037, 1e-12);
  EXPECT_NEAR(g.origin.y(), 0.038, 1e-12);
  EXPECT_NEAR(g.direction.x(), 1.0, 1e-12);
  const SeashellGeometry r = seashell_geometry(w, Gripper(), wrist, 0.068, false, p);
  EXPECT_NEAR(r.origin.y(), -0.038, 1e-12);
  // The pad mount of the same pose looks across the gap between the pads: nothing there.
  EXPECT_FALSE(seashell_geometry(w, Gripper(), wrist, 0.068, true).hit());
  // The opening's disk must lie on the finger's end face (33 mm thick).
  p.tip_inset = 0.002;
  EXPECT_THROW(seashell_geometry(w, Gripper(), wrist, 0.068, true, p), std::invalid_argument);
  p.tip_inset = 0.032;
  EXPECT_THROW(seashell_geometry(w, Gripper(), wrist, 0.068, true, p), std::invalid_argument);
}

TEST(WorldSensors, SeashellTiltedPlaneMeanAndMin) {
  World w = table_world();
  // The table seen from 5 mm above through a tilted pipe axis: 30 deg off the normal. Each
  // disk point at height 5 mm + r sin(phi) sin(30) along the axis is (5 mm + ...)/cos(30);
  // the area mean is 5 mm / cos 30, the minimum (a at phi = -90 deg) (5 mm - a sin 30 ...) as
  // computed below.
  const double tilt = 30.0 * 3.14159265358979 / 180.0;
  const Eigen::Vector3d dir(std::sin(tilt), 0.0, -std::cos(tilt));
  const Eigen::Vector3d origin(0.0, 0.0, kTableTop + 0.005);
  const SeashellGeometry g = seashell_geometry(w, origin, dir);
  EXPECT_NEAR(g.distance_center, 0.005 / std::cos(tilt), 1e-6);
  EXPECT_NEAR(g.distance_mean, 0.005 / std::cos(tilt), 1e-6);  // rings symmetric: linear terms cancel
  // The disk point a along the in-plane direction that rises toward the table: the axis ray
  // from it is shorter by a tan(tilt).
  EXPECT_NEAR(g.distance_min, 0.005 / std::cos(tilt) - 2.5e-3 * std::tan(tilt), 1e-6);
  EXPECT_EQ(g.object, kTable);
}

TEST(WorldSensors, SeashellObstacleRadiusOfANarrowObject) {
  World w = table_world();
  // A 1 cm square post (5 mm half width) 5 mm in front of the opening.
  add_box(w, 0.01, 0.01, 0.2, 0.0, 0.0);
  const SeashellGeometry g = seashell_geometry(w, Eigen::Vector3d(0.0, 0.01, 0.8), Eigen::Vector3d(0.0, -1.0, 0.0));
  EXPECT_NEAR(g.distance_mean, 0.005, 1e-6);
  EXPECT_DOUBLE_EQ(g.hit_fraction, 1.0);
  // Extent rings at 5, 10, 15, 20, 25 mm with rays at 22.5 + 45 k deg: the 5 mm ring's
  // widest ray is 5 sin 67.5 = 4.6 mm off the axis, on the post; the 10 mm ring's is 9.2 mm,
  // off it. So the radius is 5 mm.
  EXPECT_DOUBLE_EQ(g.obstacle_radius, 0.005);
  // The post's edge 0.1 mm beside the opening's centre: the centre ray and the two ring rays
  // on the edge line miss, 3 of 8 ring rays hit: (15/16) (3/8) of the area weight.
  const SeashellGeometry half = seashell_geometry(w, Eigen::Vector3d(0.0051, 0.01, 0.8), Eigen::Vector3d(0.0, -1.0, 0.0));
  EXPECT_NEAR(half.hit_fraction, 15.0 / 16.0 * 3.0 / 8.0, 1e-12);
  EXPECT_NEAR(half.obstacle_radius, 2.5e-3 * std::sqrt(half.hit_fraction), 1e-12);
}

TEST(WorldSensors, SeashellPressedSurfaceReadsNegativeAndNothingIsInfinite) {
  World w = table_world();
  add_box(w, 0.06, 0.06, 0.2, 0.0, 0.0);
  // Opening 2 mm inside the face (y = 0.028 < 0.03), looking into the box.
  const SeashellGeometry pressed =
      seashell_geometry(w, Eigen::Vector3d(0.0, 0.028, 0.8), Eigen::Vector3d(0.0, -1.0, 0.0));
  EXPECT_NEAR(pressed.distance_mean, -0.002, 1e-6);
  const SeashellGeometry none = seashell_geometry(w, Eigen::Vector3d(0.0, 0.2, 0.8), Eigen::Vector3d(0.0, 1.0, 0.0));
  EXPECT_FALSE(none.hit());
  EXPECT_TRUE(std::isinf(none.distance_mean));
  EXPECT_DOUBLE_EQ(none.hit_fraction, 0.0);
}

TEST(WorldSensors, BeamsBrokenByABoxBetweenTheFingersOnly) {
  World w = table_world();
  const Gripper g;
  const std::array<BeamReading, 4> clear = ir_beams(w, g, wrist_at(0.0, 0.0, 0.8), 0.08);
  for (const BeamReading& b : clear) {
    EXPECT_FALSE(b.broken);
    EXPECT_EQ(b.byte, 20);
    EXPECT_EQ(b.surfaces, 0);
  }
  // A 1 cm post at x = 0: with the fingertip centre (wrist x 0.1615) at world x = 0 the
  // beams (wrist x 0.180, 0.170, 0.160, 0.150) sit at world x 0.0185, 0.0085, -0.0015,
  // -0.0115; only channel 3 is within the post's |x| <= 5 mm.
  add_box(w, 0.01, 0.01, 0.2, 0.0, 0.0);
  const std::array<BeamReading, 4> b = ir_beams(w, g, wrist_at(0.0, 0.0, 0.8), 0.08);
  EXPECT_FALSE(b[0].broken);  // world x = 0.0185
  EXPECT_FALSE(b[1].broken);  // 0.0085
  EXPECT_TRUE(b[2].broken);   // -0.0015
  EXPECT_FALSE(b[3].broken);  // -0.0115
  EXPECT_EQ(b[2].byte, 250);
  EXPECT_EQ(b[2].object, 0);
}

TEST(WorldSensors, ClearGlassPassesTheBeamADarkWallDoesNot) {
  World w = table_world();
  Material glass;
  glass.optical = Optical::Transparent;
  add_box(w, 0.06, 0.06, 0.2, 0.0, 0.0, glass);
  const std::array<BeamReading, 4> b = ir_beams(w, Gripper(), wrist_at(0.0, 0.0, 0.8), 0.08);
  // Two surfaces at 0.9: 0.81 transmitted, byte 20 + 230 * 0.19 = 63.7 -> 64, x 4 = 256 < 800.
  EXPECT_EQ(b[0].surfaces, 2);
  EXPECT_NEAR(b[0].transmission, 0.81, 1e-12);
  EXPECT_EQ(b[0].byte, 64);
  EXPECT_FALSE(b[0].broken);
  BeamParams dark;
  dark.transparent_transmission = 0.3;  // a frosted or tinted wall: 0.09 passes, byte 229
  EXPECT_TRUE(ir_beams(w, Gripper(), wrist_at(0.0, 0.0, 0.8), 0.08, dark)[0].broken);
}

TEST(WorldSensors, PressureIsStiffnessTimesPenetrationBelowTheCrushForce) {
  World w = table_world();
  Material soft;
  soft.stiffness = 500.0;
  soft.crush_force = 8.0;
  add_box(w, 0.06, 0.06, 0.2, 0.0, 0.0, soft);
  const Gripper g;
  // Opening 0.056 around a 0.06 box: each pad 2 mm into it.
  const PadPressure p = pad_pressure(w, g, wrist_at(0.0, 0.0, 0.8), 0.056, true);
  EXPECT_NEAR(p.penetration, 0.002, 1e-6);
  EXPECT_NEAR(p.total, 500.0 * 0.002, 1e-3);
  EXPECT_FALSE(p.crushed);
  ASSERT_EQ(p.elements.size(), 15u);
  double sum = 0.0;
  for (double e : p.elements) {
    EXPECT_NEAR(e, p.total / 15.0, 1e-6);  // the face covers the whole pad evenly
    sum += e;
  }
  EXPECT_NEAR(sum, p.total, 1e-9);
  EXPECT_NEAR(pad_pressure(w, g, wrist_at(0.0, 0.0, 0.8), 0.056, false).total, 1.0, 1e-3);
  // Not touching: zero. Beyond 8 N / 500 N/m = 16 mm: crushed, force at the plateau.
  EXPECT_DOUBLE_EQ(pad_pressure(w, g, wrist_at(0.0, 0.0, 0.8), 0.07, true).total, 0.0);
  // 0.06 - 2 * 0.017 = 0.026: 17 mm beyond the back offset of 10 mm: use a deeper one.
  PressureParams deep;
  deep.back_offset = 0.025;
  const PadPressure c = pad_pressure(w, g, wrist_at(0.0, 0.0, 0.8), 0.026, true, deep);
  EXPECT_NEAR(c.penetration, 0.017, 1e-6);
  EXPECT_TRUE(c.crushed);
  EXPECT_DOUBLE_EQ(c.total, 8.0);
}

TEST(WorldSensors, PressureSharedByPenetrationOnAPartialContact) {
  World w = table_world();
  Material m;
  m.stiffness = 1000.0;
  // A 1 cm wide slab pressed 1 mm into the pads across their middle: only the elements
  // over it carry force.
  add_box(w, 0.01, 0.06, 0.2, 0.0, 0.0, m);
  const PadPressure p = pad_pressure(w, Gripper(), wrist_at(0.0, 0.0, 0.8), 0.058, true);
  EXPECT_NEAR(p.total, 1.0, 1e-3);
  int loaded = 0;
  for (double e : p.elements) loaded += e > 0.0;
  // Element x pitch 9.4 mm over wrist x 0.138-0.185; the post covers world |x| <= 5 mm,
  // wrist x 0.1565-0.1665: only the middle column (x = 0.1615) of 3 elements.
  EXPECT_EQ(loaded, 3);
}

TEST(WorldSensors, HighPassStepDecaysWithTheTimeConstant) {
  const double tau = 1.0 / (2.0 * 3.14159265358979 * 5.0), dt = 1.0 / 24.4;
  HighPass hp(tau, dt);
  EXPECT_NEAR(hp.alpha(), std::exp(-dt / tau), 1e-15);
  std::vector<double> x(20, 0.0);
  for (std::size_t i = 5; i < x.size(); ++i) x[i] = 2.0;
  const std::vector<double> y = hp.filter(x);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(y[i], 0.0);
  for (std::size_t i = 5; i < x.size(); ++i) EXPECT_NEAR(y[i], 2.0 * std::exp(-(double(i) - 5) * dt / tau), 1e-12);
  // A ramp settles at slope * tau (the reason a slow squeeze hides from the high-passed signal).
  std::vector<double> ramp(400);
  for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = 0.5 * double(i) * dt;
  EXPECT_NEAR(hp.filter(ramp).back(), 0.5 * dt / (1.0 - hp.alpha()), 1e-9);
  EXPECT_THROW(HighPass(0.0, dt), std::invalid_argument);
  EXPECT_THROW(HighPass(tau, -1.0), std::invalid_argument);
}

TEST(WorldSensors, BadParametersThrowNamingThem) {
  World w = table_world();
  SeashellParams s;
  s.pipe_radius = -1.0;
  try {
    seashell_geometry(w, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pipe_radius"), std::string::npos);
  }
  EXPECT_THROW(seashell_geometry(w, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(ir_beams(w, Gripper(), Eigen::Isometry3d::Identity(), 0.2), std::invalid_argument);
  PressureParams p;
  p.elements_x = 0;
  EXPECT_THROW(pad_pressure(w, Gripper(), Eigen::Isometry3d::Identity(), 0.05, true, p), std::invalid_argument);
}
