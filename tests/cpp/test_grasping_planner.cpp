// The cluster planner on boxes with known best grasps, its order and features, bad input
// and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_grasping_clouds.hpp"
#include "pretouch/common/errors.hpp"
#include "pretouch/grasping/planner.hpp"

using namespace pretouch::grasping;
using pretouch::grasping::testing::box_cloud;

namespace {

// |cos| of the angle between the grasp's closing axis and the box's minor (y) axis.
double closing_alignment(const GraspCandidate& g, const ObjectBox& b) {
  return std::abs(g.wrist.linear().col(1).dot(b.object_to_cloud.linear().col(1)));
}

}  // namespace

TEST(GraspingPlanner, LogisticProbability) {
  EXPECT_DOUBLE_EQ(quality_to_probability(50.0), 0.5);
  EXPECT_NEAR(quality_to_probability(200.0), 1.0 / (1.0 + std::exp(-3.6)), 1e-15);
  EXPECT_EQ(quality_to_probability(50.0 - 51.0 * 150.0 / 3.6), 0.0);  // below the -50 guard
}

TEST(GraspingPlanner, TallNarrowBoxSideGraspAcrossTheMinorAxis) {
  const double yaw = 0.4;
  const Eigen::Matrix3Xd p = box_cloud(0.10, 0.05, 0.20, yaw, {0.6, 0.0, 0.75});
  const PlanResult r = plan_grasps(p);
  ASSERT_FALSE(r.grasps.empty());
  const GraspCandidate& best = r.grasps.front();
  EXPECT_EQ(best.family, Family::Side);
  EXPECT_GT(closing_alignment(best, r.box), 1.0 - 1e-9);
  EXPECT_NEAR(best.wrist.linear().col(0).z(), 0.0, 1e-12);  // horizontal approach
  EXPECT_EQ(r.fits_in_hand, Eigen::Vector3d(0.0, 1.0, 0.0));
  // Ranked by probability within the groups, group 0 (across y, the short side) first.
  for (std::size_t i = 1; i < r.grasps.size(); ++i) {
    EXPECT_LE(r.grasps[i - 1].group, r.grasps[i].group);
    if (r.grasps[i - 1].group == r.grasps[i].group) {
      EXPECT_GE(r.grasps[i - 1].probability, r.grasps[i].probability);
    }
  }
  // Every candidate is collision-free and holds enough points.
  for (const GraspCandidate& g : r.grasps) {
    EXPECT_EQ(g.features.collision_points, 0.0);
    EXPECT_GT(g.features.point_count, 15.0);
    EXPECT_DOUBLE_EQ(g.opening, 0.1);
    EXPECT_TRUE(g.pregrasp.translation().isApprox(g.wrist * Eigen::Vector3d(-0.10, 0, 0), 1e-12));
  }
}

TEST(GraspingPlanner, FlatBoxOverheadGrasp) {
  // 3 cm tall: too low for side grasps, and a palm-at-the-top grasp would put the fingers
  // through the table, so the best is the fingertip-started overhead grasp at the centre.
  const Eigen::Matrix3Xd p = box_cloud(0.14, 0.06, 0.03, -0.7, {0.55, 0.1, 0.75});
  const PlanResult r = plan_grasps(p);
  ASSERT_FALSE(r.grasps.empty());
  const GraspCandidate& best = r.grasps.front();
  EXPECT_EQ(best.family, Family::SweptOverhead);
  EXPECT_NEAR(best.wrist.linear().col(0).z(), -1.0, 1e-12);  // straight down
  EXPECT_GT(closing_alignment(best, r.box), 1.0 - 1e-9);
  EXPECT_EQ(best.features.side_dist, 0.0);
  for (const GraspCandidate& g : r.grasps) EXPECT_NE(g.family, Family::Side);  // too low for side grasps
  // Centred on the box: the fingertip centre over the box centre.
  const Eigen::Vector3d tip = best.wrist * Eigen::Vector3d(0.185, 0, 0);
  const Eigen::Vector3d centre = r.box.object_to_cloud * Eigen::Vector3d(0, 0, 0.015);
  EXPECT_LT((tip - centre).head<2>().norm(), 1e-9);
  // Without the table test the original's centred overhead grasp ranks first.
  PlannerParams original;
  original.check_table_collisions = false;
  EXPECT_EQ(plan_grasps(p, Eigen::VectorXd(), original).grasps.front().family, Family::CentredOverhead);
}

TEST(GraspingPlanner, FeaturesReproduceTheQuality) {
  const PlannerParams params;
  const PlanResult r = plan_grasps(box_cloud(0.10, 0.05, 0.20, 0.0, {0.6, 0.0, 0.75}), Eigen::VectorXd(), params);
  const double cw = params.point_count_scale / r.points_per_sq_cm;
  for (const GraspCandidate& g : r.grasps) {
    const GraspFeatures& f = g.features;
    const double q = cw * f.point_count - 1000 * f.palm_dist - 1000 * f.side_dist + 10 * f.overhead +
                     50 * f.fits_in_hand + 50 * f.not_edge + 50 * f.orthogonality - 1000 * f.centred_dist -
                     1000 * f.collision_points;
    EXPECT_NEAR(g.quality, q, 1e-9);
    EXPECT_NEAR(g.probability, quality_to_probability(q), 1e-15);
    EXPECT_GE(f.orthogonality, 0.0);
    EXPECT_LE(f.orthogonality, 1.0);
  }
  // Points per cm^2 of half the box surface.
  const double surface = 10 * 5 + 10 * 20 + 5 * 20;
  EXPECT_NEAR(r.points_per_sq_cm, r.box.points.cols() / surface, 1e-9);
}

TEST(GraspingPlanner, DeterministicAndSeeded) {
  const Eigen::Matrix3Xd p = box_cloud(0.07, 0.05, 0.12, 0.3, {0.6, 0.0, 0.75});
  PlannerParams a;
  const PlanResult r1 = plan_grasps(p, Eigen::VectorXd(), a), r2 = plan_grasps(p, Eigen::VectorXd(), a);
  ASSERT_EQ(r1.grasps.size(), r2.grasps.size());
  for (std::size_t i = 0; i < r1.grasps.size(); ++i) {
    EXPECT_EQ(r1.grasps[i].wrist.matrix(), r2.grasps[i].wrist.matrix());
    EXPECT_EQ(r1.grasps[i].quality, r2.grasps[i].quality);
  }
  int high = 0;
  for (const GraspCandidate& g : r1.grasps) high += g.family == Family::HighPoint;
  EXPECT_GT(high, 0);
  EXPECT_LE(high, a.max_high_point_grasps);
}

TEST(GraspingPlanner, ProbabilisticCloudWeightsTheCounts) {
  const Eigen::Matrix3Xd p = box_cloud(0.10, 0.05, 0.20, 0.0, {0.6, 0.0, 0.75});
  const Eigen::VectorXd w = Eigen::VectorXd::Constant(p.cols(), 0.5);
  PlannerParams params;
  const PlanResult plain = plan_grasps(p, Eigen::VectorXd(), params);
  const PlanResult weighted = plan_grasps(p, w, params);  // counts unweighted: the same plan
  ASSERT_EQ(plain.grasps.size(), weighted.grasps.size());
  for (std::size_t i = 0; i < plain.grasps.size(); ++i)
    EXPECT_TRUE(plain.grasps[i].wrist.isApprox(weighted.grasps[i].wrist, 1e-12));
  params.weight_point_counts = true;
  const PlanResult counted = plan_grasps(p, w, params);
  ASSERT_FALSE(counted.grasps.empty());
  EXPECT_NEAR(counted.points_per_sq_cm, 0.5 * plain.points_per_sq_cm, 1e-12);
  for (const GraspCandidate& g : counted.grasps) EXPECT_GT(g.features.point_count, 15.0);
  EXPECT_LT(counted.grasps.size(), plain.grasps.size());  // half the count: fewer poses pass
}

TEST(GraspingPlanner, BadInputAndNoCandidates) {
  EXPECT_THROW(plan_grasps(Eigen::Matrix3Xd(3, 0)), pretouch::InputError);
  PlannerParams bad;
  bad.palm_step = 0.0;
  EXPECT_THROW(plan_grasps(box_cloud(0.1, 0.05, 0.1, 0, {0, 0, 0}), Eigen::VectorXd(), bad), pretouch::InputError);
  // A box wider than the hand on both axes and too low for side grasps: no candidate.
  EXPECT_TRUE(plan_grasps(box_cloud(0.30, 0.20, 0.03, 0.0, {0.6, 0.0, 0.75})).grasps.empty());
  // A single point: a box of zero size, no candidate, no crash.
  EXPECT_TRUE(plan_grasps(Eigen::Matrix3Xd::Zero(3, 1)).grasps.empty());
}

// Hostile clouds and steps end in an InputError instead of a sweep that never ends: at
// 1e300 a side step does not move the pose, and a 200 m cloud or a 1 nm step asks for
// billions of poses (before the bound, the first hung; the others ran for hours).
TEST(GraspingPlanner, HostileCloudsAndStepsAreRefusedNotSwept) {
  const Eigen::Matrix3Xd box = box_cloud(0.1, 0.05, 0.1, 0, {0.6, 0, 0.75});
  EXPECT_THROW(plan_grasps(Eigen::Matrix3Xd::Constant(3, 10, 1e300)), pretouch::InputError);
  Eigen::Matrix3Xd far = box;
  far.row(0).array() += 2e4;
  EXPECT_THROW(plan_grasps(far), pretouch::InputError);
  Eigen::Matrix3Xd wide = box;
  wide.row(0) *= 2000.0;  // 200 m long: the box's outlier trim keeps it (one far point it drops)
  EXPECT_THROW(plan_grasps(wide), pretouch::InputError);
  for (double PlannerParams::*step : {&PlannerParams::side_step, &PlannerParams::palm_step}) {
    PlannerParams fine;
    fine.*step = 1e-9;
    EXPECT_THROW(plan_grasps(box, Eigen::VectorXd(), fine), pretouch::InputError);
  }
  // A 10 m cloud is still planned (no candidate fits it, and it ends).
  Eigen::Matrix3Xd ten = box;
  ten.row(0) *= 100.0;
  EXPECT_NO_THROW(plan_grasps(ten));
}

TEST(GraspingPlanner, TableCollisionsStopTheDepthSearch) {
  // A brick 3 cm tall: overhead grasps pushed in until the fingers would enter the table.
  const Eigen::Matrix3Xd p = box_cloud(0.07, 0.035, 0.03, 0.2, {0.6, 0.0, 0.75});
  PlannerParams params;
  const pretouch::world::GripperParams& g = params.gripper;
  auto lowest_corner = [&](const GraspCandidate& c) {
    double z = 1e9;
    for (double x : {g.palm_x_min, g.finger_x_max})
      for (double y : {-g.palm_half_y, g.palm_half_y})
        for (double zz : {-g.palm_half_z, g.palm_half_z}) z = std::min(z, (c.wrist * Eigen::Vector3d(x, y, zz)).z());
    return z - 0.75;
  };
  const PlanResult on = plan_grasps(p, Eigen::VectorXd(), params);
  ASSERT_FALSE(on.grasps.empty());
  for (const GraspCandidate& c : on.grasps) EXPECT_GE(lowest_corner(c), -0.005 - 0.026 - 1e-9);
  for (const GraspCandidate& c : on.grasps) {  // the fingertips (the lowest part overhead) stay above
    if (c.wrist.linear().col(0).z() < -0.99) {
      EXPECT_GE((c.wrist * Eigen::Vector3d(0.185, 0, 0)).z() - 0.75, -0.005 - 1e-9);
    }
  }
  params.check_table_collisions = false;
  const PlanResult off = plan_grasps(p, Eigen::VectorXd(), params);
  double deepest = 1e9;
  for (const GraspCandidate& c : off.grasps)
    if (c.wrist.linear().col(0).z() < -0.99) deepest = std::min(deepest, (c.wrist * Eigen::Vector3d(0.185, 0, 0)).z() - 0.75);
  EXPECT_LT(deepest, -0.005);  // the original, without the test, goes through the table
}

TEST(GraspingPlanner, CollisionMarginKeepsPointsOutOfTheGrownHand) {
  const Eigen::Matrix3Xd p = box_cloud(0.10, 0.05, 0.20, 0.3, {0.6, 0.0, 0.75});
  PlannerParams params;
  params.collision_margin = 0.005;
  const pretouch::world::GripperParams& g = params.gripper;
  const double m = params.collision_margin, inner = params.model_opening / 2, outer = inner + g.finger_thickness;
  const PlanResult r = plan_grasps(p, Eigen::VectorXd(), params);
  ASSERT_FALSE(r.grasps.empty());
  for (const GraspCandidate& c : r.grasps) {
    const Eigen::Matrix3Xd q = c.wrist.inverse() * p;
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      const Eigen::Vector3d v = q.col(i);
      const bool palm = v.x() > g.palm_x_min - m && v.x() < g.palm_x_max + m && std::abs(v.y()) < g.palm_half_y + m &&
                        std::abs(v.z()) < g.palm_half_z + m;
      const bool finger = v.x() > g.finger_x_min - m && v.x() < g.finger_x_max + m && std::abs(v.y()) > inner - m &&
                          std::abs(v.y()) < outer + m && std::abs(v.z()) < g.finger_half_z + m;
      ASSERT_FALSE(palm || finger) << "point " << i << " in the grown hand of a " << to_string(c.family) << " grasp";
    }
  }
  // The best side grasp stops a margin earlier: its palm is at least 5 mm farther out.
  const PlanResult plain = plan_grasps(p);
  EXPECT_EQ(plain.grasps.front().family, Family::Side);
  EXPECT_EQ(r.grasps.front().family, Family::Side);
  EXPECT_GE(r.grasps.front().features.palm_dist, plain.grasps.front().features.palm_dist + 0.005 - 1e-9);
}
