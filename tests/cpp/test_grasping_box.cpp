// The planner's object box: weighted moments (closed forms), PCA yaw and dimensions of a
// box cloud, equal weights == unweighted, the outlier trim.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "test_grasping_clouds.hpp"
#include "pretouch/common/errors.hpp"
#include "pretouch/grasping/box.hpp"

using namespace pretouch::grasping;
using pretouch::grasping::testing::box_cloud;
using pretouch::grasping::testing::yaw_error;

TEST(GraspingBox, WeightedMomentsClosedForm) {
  // Two points, weights 1 and 3: mean at 3/4 of the way, variance w1 w2 d^2 / (w1 + w2)^2.
  Eigen::Matrix3Xd p(3, 2);
  p << 0.0, 0.4, 0.0, 0.0, 1.0, 2.0;
  Eigen::VectorXd w(2);
  w << 1.0, 3.0;
  const XYMoments m = weighted_xy_moments(p, w);
  EXPECT_NEAR(m.mean.x(), 0.3, 1e-15);
  EXPECT_NEAR(m.mean.y(), 0.0, 1e-15);
  EXPECT_NEAR(m.covariance(0, 0), 3.0 / 16.0 * 0.16, 1e-15);
  EXPECT_NEAR(m.covariance(1, 1), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(m.weight_sum, 4.0);
}

TEST(GraspingBox, BoxDimensionsYawAndFrame) {
  const double yaw = 0.5;
  const Eigen::Vector3d base(0.6, 0.1, 0.75);
  const ObjectBox b = find_object_box(box_cloud(0.20, 0.08, 0.10, yaw, base));
  EXPECT_NEAR(b.dims.x(), 0.20, 1e-9);
  EXPECT_NEAR(b.dims.y(), 0.08, 1e-9);
  EXPECT_NEAR(b.dims.z(), 0.10, 1e-9);
  EXPECT_LT(yaw_error(b.yaw, yaw), 1e-9);
  EXPECT_NEAR(b.table_height, 0.75, 1e-12);
  EXPECT_TRUE(b.object_to_cloud.translation().isApprox(base, 1e-9));
  EXPECT_TRUE(b.min.isApprox(Eigen::Vector3d(-0.10, -0.04, 0.0), 1e-9));
  // Right-handed, z up, y the minor axis.
  EXPECT_NEAR(b.object_to_cloud.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(b.object_to_cloud.linear().col(2).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_GT(b.eigenvalues[0], b.eigenvalues[1]);
  // Points kept are z-sorted.
  for (Eigen::Index i = 1; i < b.points.cols(); ++i) EXPECT_LE(b.points(2, i - 1), b.points(2, i));
}

TEST(GraspingBox, EqualWeightsAreThePlainPCA) {
  const Eigen::Matrix3Xd p = box_cloud(0.15, 0.06, 0.12, -1.1, {0.5, -0.2, 0.7});
  const ObjectBox plain = find_object_box(p);
  const ObjectBox weighted = find_object_box(p, Eigen::VectorXd::Constant(p.cols(), 0.73));
  EXPECT_NEAR(plain.yaw, weighted.yaw, 1e-12);
  EXPECT_TRUE(plain.dims.isApprox(weighted.dims, 1e-12));
  EXPECT_TRUE(plain.object_to_cloud.matrix().isApprox(weighted.object_to_cloud.matrix(), 1e-12));
  // The same points kept (their z order may differ where z agrees to rounding).
  std::vector<int> a = plain.indices, b = weighted.indices;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
}

TEST(GraspingBox, WeightsTurnTheBoxTowardTheLikelyPoints) {
  // A 0.12 x 0.05 box along x plus an unlikely slab along y that dominates the plain PCA.
  Eigen::Matrix3Xd a = box_cloud(0.12, 0.05, 0.08, 0.0, {0.6, 0.0, 0.7});
  Eigen::Matrix3Xd s = box_cloud(0.04, 0.30, 0.08, 0.0, {0.6, 0.0, 0.7}, 0.004);
  Eigen::Matrix3Xd p(3, a.cols() + s.cols());
  p << a, s;
  Eigen::VectorXd w(p.cols());
  w << Eigen::VectorXd::Constant(a.cols(), 1.0), Eigen::VectorXd::Constant(s.cols(), 1e-3);
  BoxParams no_trim;
  no_trim.trim_outliers = false;
  EXPECT_LT(yaw_error(find_object_box(p, Eigen::VectorXd(), no_trim).yaw, M_PI / 2), 1e-6);
  EXPECT_LT(yaw_error(find_object_box(p, w, no_trim).yaw, 0.0), 1e-6);
}

TEST(GraspingBox, TrimDropsAStrayPointButKeepsTheTableHeight) {
  const Eigen::Vector3d base(0.6, 0.0, 0.75);
  Eigen::Matrix3Xd box = box_cloud(0.10, 0.06, 0.10, 0.0, base);
  for (const Eigen::Vector3d& stray : {Eigen::Vector3d(0.6, 0.0, 0.95), Eigen::Vector3d(0.75, 0.0, 0.8),
                                       Eigen::Vector3d(0.6, -0.2, 0.8)}) {
    Eigen::Matrix3Xd p(3, box.cols() + 1);
    p << box, stray;
    const ObjectBox b = find_object_box(p);
    EXPECT_TRUE(b.dims.isApprox(Eigen::Vector3d(0.10, 0.06, 0.10), 1e-9)) << b.dims.transpose();
    EXPECT_EQ(b.points.cols(), box.cols());
    BoxParams off;
    off.trim_outliers = false;
    EXPECT_GT(find_object_box(p, Eigen::VectorXd(), off).dims.maxCoeff(), 0.14);
  }
  // A stray point below: z is never trimmed from the bottom, and it sets the table height.
  Eigen::Matrix3Xd p(3, box.cols() + 1);
  p << box, Eigen::Vector3d(0.6, 0.0, 0.70);
  const ObjectBox b = find_object_box(p);
  EXPECT_NEAR(b.table_height, 0.70, 1e-12);
  EXPECT_NEAR(b.dims.z(), 0.15, 1e-9);
}

TEST(GraspingBox, BadInput) {
  EXPECT_THROW(find_object_box(Eigen::Matrix3Xd(3, 0)), pretouch::InputError);
  const Eigen::Matrix3Xd p = box_cloud(0.1, 0.05, 0.05, 0.0, {0, 0, 0});
  EXPECT_THROW(find_object_box(p, Eigen::VectorXd::Constant(p.cols(), -1.0)), pretouch::InputError);
  EXPECT_THROW(find_object_box(p, Eigen::VectorXd::Zero(p.cols())), pretouch::InputError);
  EXPECT_THROW(find_object_box(p, Eigen::VectorXd::Ones(3)), pretouch::InputError);
  BoxParams bad;
  bad.check_fraction = 0.7;
  EXPECT_THROW(find_object_box(p, Eigen::VectorXd(), bad), pretouch::InputError);
}
