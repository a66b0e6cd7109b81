// Grasp stability (eq. 5.3) on constructed clouds: closed-form means and centroids, the
// exact k nearest against brute force, the probe pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "pretouch/common/errors.hpp"
#include "pretouch/grasping/stability.hpp"

using namespace pretouch::grasping;

namespace {

// `n` points at distances 1..n mm from `c` (along a fixed spiral), probability `p`.
void ring(std::vector<Eigen::Vector3d>& pts, std::vector<double>& probs, const Eigen::Vector3d& c, int n, double r0,
          double p) {
  for (int i = 0; i < n; ++i) {
    const double a = 2.399963 * i, r = r0 + 0.0005 * i;
    pts.push_back(c + r * Eigen::Vector3d(std::cos(a), 0.3 * std::sin(a), std::sin(a)).normalized());
    probs.push_back(p);
  }
}

Eigen::Matrix3Xd to_matrix(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

}  // namespace

TEST(GraspingStability, MeansOfTheNearestPoints) {
  Eigen::Isometry3d wrist = Eigen::Isometry3d::Identity();
  wrist.translation() = Eigen::Vector3d(0.4, 0.1, 0.8);
  const Eigen::Vector3d left = wrist * Eigen::Vector3d(0.1615, 0.040, 0), right = wrist * Eigen::Vector3d(0.1615, -0.040, 0);
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> probs;
  ring(pts, probs, left, 40, 0.001, 0.9);      // the 40 nearest to the left pad
  ring(pts, probs, left, 20, 0.030, 0.1);      // farther: not counted
  ring(pts, probs, right, 20, 0.001, 1.0);     // right: 20 certain ...
  ring(pts, probs, right, 20, 0.011, 0.5);     // ... and 20 uncertain
  ring(pts, probs, right, 10, 0.030, 0.0);
  StabilityParams params;  // k = 40, s_t = 0.7
  const ContactStability cs(to_matrix(pts), Eigen::Map<Eigen::VectorXd>(probs.data(), probs.size()), params);
  const StabilityResult r = cs.evaluate(wrist);
  EXPECT_NEAR(r.left.stability, 0.9, 1e-12);
  EXPECT_NEAR(r.right.stability, 0.75, 1e-12);
  EXPECT_TRUE(r.stable);
  EXPECT_TRUE(r.left.pad_centre.isApprox(left, 1e-12));
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < 40; ++i) centroid += pts[static_cast<std::size_t>(i)];
  EXPECT_TRUE(r.left.centroid.isApprox(centroid / 40, 1e-12));
  std::vector<int> first40(40);
  std::iota(first40.begin(), first40.end(), 0);
  std::vector<int> got = r.left.neighbours;
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, first40);
  EXPECT_TRUE(std::is_sorted(r.left.distances.begin(), r.left.distances.end()));

  params.threshold = 0.8;
  const ContactStability strict(to_matrix(pts), Eigen::Map<Eigen::VectorXd>(probs.data(), probs.size()), params);
  const StabilityResult s = strict.evaluate(wrist);
  EXPECT_FALSE(s.stable);
  EXPECT_FALSE(s.left.needs_probe);
  EXPECT_TRUE(s.right.needs_probe);
}

TEST(GraspingStability, ProbePose) {
  // A grasp closing along world x (wrist y = x), approaching along -y.
  Eigen::Isometry3d wrist = Eigen::Isometry3d::Identity();
  wrist.linear() << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  wrist.translation() = Eigen::Vector3d(0.5, 0.3, 0.8);
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> probs;
  ring(pts, probs, wrist * Eigen::Vector3d(0.1615, 0.04, 0), 40, 0.001, 0.6);
  ring(pts, probs, wrist * Eigen::Vector3d(0.1615, -0.04, 0), 40, 0.001, 0.6);
  const ContactStability cs(to_matrix(pts), Eigen::Map<Eigen::VectorXd>(probs.data(), probs.size()));
  const FingerContact l = cs.finger(wrist, true);
  EXPECT_TRUE(l.needs_probe);
  EXPECT_TRUE(l.direction.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));  // the left finger closes along -wrist y
  EXPECT_TRUE(l.probe_pose.translation().isApprox(l.centroid, 1e-12));
  EXPECT_TRUE(l.probe_pose.linear().col(0).isApprox(l.direction, 1e-12));
  EXPECT_TRUE(l.probe_pose.linear().col(2).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_NEAR(l.probe_pose.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(l.probe_start.translation().isApprox(l.centroid - 0.05 * l.direction, 1e-12));
  // The probing finger's pad sits at the start and closes along the probe direction.
  const pretouch::world::Gripper g;
  EXPECT_TRUE(g.fingertip(l.probe_wrist, 0.08, true).translation().isApprox(l.probe_start.translation(), 1e-12));
  EXPECT_TRUE((-l.probe_wrist.linear().col(1)).isApprox(l.direction, 1e-12));
  const FingerContact r = cs.finger(wrist, false);
  EXPECT_TRUE(r.direction.isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
}

TEST(GraspingStability, ExactNearestAgainstBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.1, 0.1), pu(0.0, 1.0);
  Eigen::Matrix3Xd pts(3, 3000);
  Eigen::VectorXd probs(3000);
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    pts.col(i) = Eigen::Vector3d(0.3 + u(rng), u(rng), 0.8 + u(rng));
    probs[i] = pu(rng);
  }
  StabilityParams params;
  params.k = 25;
  const ContactStability cs(pts, probs, params);
  Eigen::Isometry3d wrist = Eigen::Isometry3d::Identity();
  wrist.translation() = Eigen::Vector3d(0.15, 0.01, 0.79);
  const FingerContact c = cs.finger(wrist, false);
  std::vector<std::pair<double, int>> d;
  for (Eigen::Index i = 0; i < pts.cols(); ++i) d.push_back({(pts.col(i) - c.pad_centre).norm(), static_cast<int>(i)});
  std::sort(d.begin(), d.end());
  double s = 0;
  for (int i = 0; i < 25; ++i) {
    EXPECT_EQ(c.neighbours[static_cast<std::size_t>(i)], d[static_cast<std::size_t>(i)].second);
    s += probs[d[static_cast<std::size_t>(i)].second];
  }
  EXPECT_NEAR(c.stability, s / 25, 1e-12);
}

TEST(GraspingStability, SmallCloudAndBadInput) {
  Eigen::Matrix3Xd pts(3, 3);
  pts << 0, 0.1, 0.2, 0, 0, 0, 0, 0, 0;
  Eigen::VectorXd probs(3);
  probs << 0.2, 0.5, 0.8;
  const ContactStability cs(pts, probs);  // k = 40 > 3: all three
  EXPECT_NEAR(cs.finger(Eigen::Isometry3d::Identity(), true).stability, 0.5, 1e-12);
  EXPECT_THROW(ContactStability(Eigen::Matrix3Xd(3, 0), Eigen::VectorXd()), pretouch::InputError);
  EXPECT_THROW(ContactStability(pts, Eigen::VectorXd::Ones(2)), pretouch::InputError);
  EXPECT_THROW(ContactStability(pts, Eigen::VectorXd::Constant(3, 1.5)), pretouch::InputError);
  StabilityParams bad;
  bad.k = 0;
  EXPECT_THROW(ContactStability(pts, probs, bad), pretouch::InputError);
  // Beyond float32 PCL's tree dropped every point and the finger's stability was a silent NaN.
  EXPECT_THROW(ContactStability(Eigen::Matrix3Xd::Constant(3, 3, 1e300), probs), pretouch::InputError);
  EXPECT_THROW(ContactStability(Eigen::Matrix3Xd::Constant(3, 3, 2e4), probs), pretouch::InputError);
}
