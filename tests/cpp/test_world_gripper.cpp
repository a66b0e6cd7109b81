#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "world_fixtures.hpp"

#include "pretouch/world/gripper.hpp"

using namespace pretouch::world;

using pretouch::world::testing::kTableTop;
using pretouch::world::testing::table_world;

namespace {
int add(World& w, TriangleMesh mesh, double x, double y, Material m = Material(), double mass = 0.2) {
  Object o;
  o.name = "object";
  o.mass = mass;
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(x, y, kTableTop));
  o.parts.push_back({"body", std::move(mesh), m});
  return w.add_object(o);
}
// A side grasp approaching along world +x, closing along world y, palm front at x_front.
Eigen::Isometry3d side_wrist(double x_front, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x_front - 0.138, y, z));
}
}  // namespace

TEST(WorldGripper, BoxesFollowFactsSection4) {
  const Gripper g;
  const auto b = g.boxes(Eigen::Isometry3d::Identity(), 0.085);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[1].name, "left_finger");
  EXPECT_NEAR(b[1].pose.translation().y() - b[1].half.y(), 0.0425, 1e-12);
  EXPECT_NEAR(b[1].pose.translation().y() + b[1].half.y(), 0.0755, 1e-12);
  EXPECT_NEAR(b[0].pose.translation().x() + b[0].half.x(), 0.138, 1e-12);
  EXPECT_NEAR(g.fingertip(Eigen::Isometry3d::Identity(), 0.08, true).translation().x(), 0.1615, 1e-12);
  EXPECT_THROW(g.boxes(Eigen::Isometry3d::Identity(), 0.1), std::invalid_argument);
}

TEST(WorldGripper, BoxTriangleSeparatingAxes) {
  Obb box;
  box.half = {0.5, 0.5, 0.5};
  // Crossing the box, clear of it, and clear only along an edge-cross axis (near a corner).
  EXPECT_TRUE(box_overlaps_triangle(box, {-2, 0, 0}, {2, 0.1, 0}, {0, 2, 0.1}));
  EXPECT_FALSE(box_overlaps_triangle(box, {2, 0, 0}, {3, 0, 0}, {2, 1, 0}));
  EXPECT_FALSE(box_overlaps_triangle(box, {1.2, 0.9, -1}, {0.9, 1.2, -1}, {1.05, 1.05, 1}));
  EXPECT_TRUE(box_overlaps_triangle(box, {0.1, 0.1, 0.1}, {0.2, 0.1, 0.1}, {0.1, 0.2, 0.1}));  // inside
  const TriangleMesh m = make_box(1, 1, 1);
  EXPECT_TRUE(point_in_mesh(m, {0.1, 0.2, 0.5}));
  EXPECT_FALSE(point_in_mesh(m, {0.1, 0.2, 1.5}));
}

TEST(WorldGripper, BoxThatFitsIsHeld) {
  World w = table_world();
  const int box = add(w, make_box(0.06, 0.06, 0.2), 0.0, 0.0);
  const GraspResult r = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, 0.8), box);
  EXPECT_EQ(r.outcome, GraspOutcome::Success) << r.reason;
  EXPECT_NEAR(r.width, 0.06, 1e-5);
  EXPECT_NEAR(r.contact_left.y(), 0.03, 1e-5);
  EXPECT_NEAR(r.normal_left.y(), 1.0, 1e-9);
  EXPECT_NEAR(r.cone_angle_left, 0.0, 1e-6);
}

TEST(WorldGripper, TooWideBoxCollidesWithAFinger) {
  World w = table_world();
  const int box = add(w, make_box(0.06, 0.12, 0.2), 0.0, 0.0);
  const GraspResult r = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, 0.8), box);
  EXPECT_EQ(r.outcome, GraspOutcome::Collision) << r.reason;
  EXPECT_EQ(r.collision.object, box);
  EXPECT_NE(r.collision.box.find("finger"), std::string::npos);
  // The fingertips' front (x_front + 0.047 = 0.012 m at the grasp pose) crosses the near
  // face (x = -0.03) between 0.045 and 0.04 m back: the 5 mm sweep meets it 0.04 m back.
  EXPECT_NEAR(r.collision_distance, 0.04, 1e-12);
}

TEST(WorldGripper, TooLowGraspCollidesWithTheTable) {
  World w = table_world();
  const int box = add(w, make_box(0.06, 0.06, 0.2), 0.0, 0.0);
  const GraspResult r = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.01), box);
  EXPECT_EQ(r.outcome, GraspOutcome::Collision);
  EXPECT_EQ(r.collision.object, kTable);
}

TEST(WorldGripper, EmptyGapIsAMiss) {
  World w = table_world();
  const int box = add(w, make_box(0.06, 0.06, 0.2), 0.0, 0.2);
  EXPECT_EQ(execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, 0.8), box).outcome, GraspOutcome::Miss);
}

TEST(WorldGripper, SteepConeSlipsOutOfTheFrictionCone) {
  World w = table_world();
  // Flanks 38.7 deg off vertical: beyond atan(0.5) = 26.6 deg.
  const int cone = add(w, make_frustum(0.04, 0.0, 0.05, 64), 0.0, 0.0);
  const GraspResult r = execute_grasp(w, Gripper(), side_wrist(-0.04, 0.0, kTableTop + 0.03), cone);
  EXPECT_EQ(r.outcome, GraspOutcome::Slip) << r.reason;
  EXPECT_NEAR(r.cone_angle_left, std::atan(0.04 / 0.05), 0.03);
}

TEST(WorldGripper, FragileBoxIsCrushedAndHeavyBoxSlips) {
  Material paper;
  paper.crush_force = 5.0;
  World w = table_world();
  const int fragile = add(w, make_box(0.06, 0.06, 0.2), 0.0, 0.0, paper);
  EXPECT_EQ(execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, 0.8), fragile).outcome, GraspOutcome::Crushed);
  World w2 = table_world();
  const int heavy = add(w2, make_box(0.06, 0.06, 0.2), 0.0, 0.0, Material(), 10.0);  // 98 N > 2 mu 25 N
  const GraspResult r = execute_grasp(w2, Gripper(), side_wrist(-0.035, 0.0, 0.8), heavy);
  EXPECT_EQ(r.outcome, GraspOutcome::Slip);
  EXPECT_NE(r.reason.find("weight"), std::string::npos);
}

TEST(WorldGripper, BarHeldAtOneEndTurnsUnlessLight) {
  // A 0.3 m bar along x held by its near 4.7 cm: the centre of mass is 0.125 m out.
  for (double mass : {0.5, 0.01}) {
    World w = table_world();
    const int bar = add(w, make_box(0.3, 0.05, 0.05), 0.15, 0.0, Material(), mass);
    const GraspResult r = execute_grasp(w, Gripper(), side_wrist(-0.002, 0.0, kTableTop + 0.03), bar);
    EXPECT_EQ(r.outcome, mass > 0.1 ? GraspOutcome::Slip : GraspOutcome::Success) << r.reason;
  }
}

TEST(WorldGripper, FarObjectIsUnreachable) {
  World w = table_world();
  const int box = add(w, make_box(0.06, 0.06, 0.2), 0.5, 0.0);
  const GraspResult r = execute_grasp(w, Gripper(), side_wrist(0.465, 0.0, 0.8), box);
  EXPECT_EQ(r.outcome, GraspOutcome::Unreachable);
  EXPECT_NE(r.reason.find("max_reach"), std::string::npos);
  GraspParams bad;
  bad.effort = -1;
  EXPECT_THROW(execute_grasp(w, Gripper(), side_wrist(0, 0, 0.8), box, bad), std::invalid_argument);
}

// find_collision rejects triangles by their bounds before the separating-axis test and
// gathers each mesh's bounds once per query: a shortcut that must give the plain test's
// answer. The reference here is that plain test: every triangle through
// box_overlaps_triangle, then point_in_mesh for a box wholly inside, in the same order.
TEST(WorldGripper, CollisionShortcutsGiveThePlainTestsAnswer) {
  World w = table_world();
  add(w, make_cylinder(0.033, 0.2), 0.0, 0.0);
  add(w, make_box(0.05, 0.03, 0.1), 0.12, 0.05);
  std::srand(7);
  auto u = [] { return std::rand() / double(RAND_MAX); };
  auto plain = [&](const Obb& box) {
    auto hits = [&](const TriangleMesh& m) {
      for (std::size_t t = 0; t < m.triangle_count(); ++t)
        if (box_overlaps_triangle(box, m.vertex(m.triangles[3 * t]), m.vertex(m.triangles[3 * t + 1]),
                                  m.vertex(m.triangles[3 * t + 2])))
          return true;
      const auto [lo, hi] = m.bounds();
      const Eigen::Vector3d c = box.pose.translation();
      const Eigen::Vector3d ext = box.pose.linear().cwiseAbs() * box.half;
      if (((c + ext).array() < lo.array()).any() || ((c - ext).array() > hi.array()).any()) return false;
      return point_in_mesh(m, c);
    };
    if (hits(w.world_mesh(kTable, 0))) return std::pair<int, int>(kTable, 0);
    for (int o = 0; o < static_cast<int>(w.objects().size()); ++o)
      if (hits(w.world_mesh(o, 0))) return std::pair<int, int>(o, 0);
    return std::pair<int, int>(kNothing, -1);
  };
  int hits = 0, misses = 0;
  for (int i = 0; i < 3000; ++i) {
    Obb box;
    box.name = "probe";
    box.half = {0.002 + 0.03 * u(), 0.002 + 0.03 * u(), 0.002 + 0.03 * u()};
    const Eigen::Vector3d axis = Eigen::Vector3d(u() - 0.5, u() - 0.5, u() - 0.5).normalized();
    box.pose = Eigen::Translation3d(-0.08 + 0.28 * u(), -0.1 + 0.25 * u(), kTableTop - 0.01 + 0.25 * u()) *
               Eigen::AngleAxisd(6.283 * u(), axis);
    const Collision c = find_collision(w, {box});
    const auto expected = plain(box);
    ASSERT_EQ(c.hit, expected.first != kNothing) << "box " << i;
    if (c.hit) {
      EXPECT_EQ(c.object, expected.first) << "box " << i;
      ++hits;
    } else {
      ++misses;
    }
  }
  // Both answers occur often enough for the comparison to mean something.
  EXPECT_GT(hits, 300);
  EXPECT_GT(misses, 300);
}

namespace {
// A 6 x 6 x 20 cm column of two parts: "body" (z 0-0.1 m, fixed) and "cap" (z 0.1-0.2 m),
// the cap fixed or not.
int add_capped(World& w, bool cap_fixed, double mass) {
  Object o;
  o.name = "capped";
  o.mass = mass;
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, kTableTop));
  o.parts.push_back({"body", make_box(0.06, 0.06, 0.1), Material()});
  TriangleMesh cap = make_box(0.06, 0.06, 0.1);
  for (std::size_t v = 0; v < cap.vertex_count(); ++v) cap.vertices[3 * v + 2] += 0.1;
  o.parts.push_back({"cap", std::move(cap), Material(), cap_fixed});
  return w.add_object(o);
}
}  // namespace

TEST(WorldGripper, ResultNamesThePartEachPadHolds) {
  World w = table_world();
  const int obj = add_capped(w, true, 0.2);
  const GraspResult low = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.05), obj);
  EXPECT_EQ(low.outcome, GraspOutcome::Success) << low.reason;
  EXPECT_EQ(low.part_left, "body");
  EXPECT_EQ(low.part_right, "body");
  EXPECT_EQ(low.part_index_left, 0);
  const GraspResult high = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.15), obj);
  EXPECT_EQ(high.part_left, "cap");
  EXPECT_EQ(high.part_index_right, 1);
  // Nothing between the pads: no contact, no part.
  const GraspResult miss = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.3, kTableTop + 0.05), obj);
  EXPECT_EQ(miss.outcome, GraspOutcome::Miss);
  EXPECT_EQ(miss.part_left, "");
  EXPECT_EQ(miss.part_index_right, -1);
  // Stopped before closing (a collision): no contact either.
  const GraspResult low_hit = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.01), obj);
  EXPECT_EQ(low_hit.outcome, GraspOutcome::Collision);
  EXPECT_EQ(low_hit.part_right, "");
}

TEST(WorldGripper, GraspOnALoosePartComesAwayAndOnAFixedOneIsUnchanged) {
  EXPECT_STREQ(to_string(GraspOutcome::LoosePart), "loose_part");
  // Light (held) and heavy (slips): the loose cap is a LoosePart whatever friction would
  // do, because it is tested before the cone and the lift; the fixed body gives exactly the
  // outcome of the same column with a fixed cap.
  for (double mass : {0.2, 10.0}) {
    World loose = table_world(), rigid = table_world();
    const int a = add_capped(loose, false, mass), b = add_capped(rigid, true, mass);
    const GraspResult on_cap = execute_grasp(loose, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.15), a);
    EXPECT_EQ(on_cap.outcome, GraspOutcome::LoosePart) << on_cap.reason;
    EXPECT_NE(on_cap.reason.find("both pads hold 'cap'"), std::string::npos) << on_cap.reason;
    EXPECT_NEAR(on_cap.width, 0.06, 1e-5);  // the contacts are reported as for any closed grasp
    EXPECT_EQ(execute_grasp(rigid, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.15), b).outcome,
              mass > 1.0 ? GraspOutcome::Slip : GraspOutcome::Success);
    const GraspResult on_body = execute_grasp(loose, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.05), a);
    const GraspResult reference = execute_grasp(rigid, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.05), b);
    EXPECT_EQ(on_body.outcome, reference.outcome) << on_body.reason;
    EXPECT_EQ(on_body.reason, reference.reason);
  }
}

TEST(WorldGripper, OnePadOnALoosePartIsEnough) {
  // Two 3 cm halves side by side across the closing direction: the left pad (+y) meets the
  // loose "lid" half, the right pad the fixed "body" half.
  World w = table_world();
  Object o;
  o.name = "halves";
  o.pose = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, kTableTop));
  TriangleMesh left = make_box(0.06, 0.03, 0.2), right = make_box(0.06, 0.03, 0.2);
  for (std::size_t v = 0; v < left.vertex_count(); ++v) {
    left.vertices[3 * v + 1] += 0.015;
    right.vertices[3 * v + 1] -= 0.015;
  }
  o.parts.push_back({"body", std::move(right), Material()});
  o.parts.push_back({"lid", std::move(left), Material(), false});
  const int obj = w.add_object(o);
  const GraspResult r = execute_grasp(w, Gripper(), side_wrist(-0.035, 0.0, kTableTop + 0.1), obj);
  EXPECT_EQ(r.outcome, GraspOutcome::LoosePart) << r.reason;
  EXPECT_EQ(r.part_left, "lid");
  EXPECT_EQ(r.part_right, "body");
  EXPECT_NE(r.reason.find("the left pad holds 'lid', which is not fixed to the body: it comes away"),
            std::string::npos)
      << r.reason;
}
