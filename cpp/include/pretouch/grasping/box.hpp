#pragma once
/// \file box.hpp
/// The cluster planner's object frame and bounding box (docs/reference.md section 4): the
/// cloud is taken in a z-up frame, the table height is the lowest z, a 2-D PCA on x-y gives
/// the yaw (object y = minor axis, z up, x = y cross z), outliers are trimmed per
/// dimension, and the box is axis-aligned in that frame with x and y re-centred on it.
///
/// The thesis replaces the PCA with a weighted PCA over the probabilistic cloud (weights =
/// occupancy probability): mean = sum(w p) / sum(w), C = sum(w (p - mean)(p - mean)^T) /
/// sum(w). With unit weights both reduce to the original planner's (population) moments.
/// Lengths in metres.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace pretouch::grasping {

/// The outlier trim of the original bounding-box finder. Per dimension (x, y, z, in that
/// order, on the points kept so far): if the top `check_fraction` of the points spans more
/// than `empty_space_width`, every point from the first at or above
/// (value at the (1 - check_fraction) quantile + edge_width) is dropped; for x and y the
/// bottom is trimmed the same way (quantile check_fraction, minus edge_width).
struct BoxParams {
  bool trim_outliers = true;
  double check_fraction = 0.02;    ///< fraction of the points tested at each end, in (0, 0.5)
  double empty_space_width = 0.02; ///< [m] span of that fraction that marks outliers
  double edge_width = 0.005;       ///< [m] kept beyond the quantile
  void validate() const;
};

/// Weighted mean and covariance of the x-y coordinates (population normalisation, 1/sum(w)).
struct XYMoments {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();       ///< [m]
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero(); ///< [m^2]
  double weight_sum = 0.0;
};

/// `points` (3 x N) [m]; `weights` (N) >= 0 with a positive sum, or empty for unit weights.
XYMoments weighted_xy_moments(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights);

struct ObjectBox {
  /// Object frame -> the cloud's frame: origin at the box's x-y centre on the table (the
  /// cloud's lowest z), z up, y along the minor principal axis.
  Eigen::Isometry3d object_to_cloud = Eigen::Isometry3d::Identity();
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  ///< [m] box corner, object frame
  Eigen::Vector3d max = Eigen::Vector3d::Zero();  ///< [m] opposite corner (min.xy = -max.xy)
  Eigen::Vector3d dims = Eigen::Vector3d::Zero(); ///< [m] max - min
  double table_height = 0.0;                      ///< [m] min z of the cloud before trimming
  double yaw = 0.0;                               ///< [rad] of the object x axis, in (-pi, pi]
  XYMoments moments;                              ///< of the whole cloud, in the cloud's frame
  Eigen::Vector2d eigenvalues = Eigen::Vector2d::Zero(); ///< [m^2] major, minor
  /// The points kept by the trim, in the object frame, sorted by z (ties by index).
  Eigen::Matrix3Xd points;
  Eigen::VectorXd weights;   ///< their weights (ones for an unweighted box)
  std::vector<int> indices;  ///< their columns in the input
};

/// The box of `points` (3 x N, z up) [m], with `weights` (N, empty = unit weights).
/// Throws InputError for an empty cloud, non-finite values, negative weights or a zero
/// weight sum.
ObjectBox find_object_box(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights = Eigen::VectorXd(),
                          const BoxParams& params = BoxParams());

}  // namespace pretouch::grasping
