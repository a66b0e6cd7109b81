#pragma once
/// \file stability.hpp
/// Grasp stability under shape uncertainty (thesis eq. 5.3, Subroutine 1) and the probe
/// pose of the pretouch exploration (thesis 5.4.3).
///
/// For each finger m of a grasp, the k points of the probabilistic cloud nearest to the
/// finger's pad centre (an exact PCL KdTree search) are its potential contact area, and
/// s_m = (sum of their occupancy probabilities) / k. A side with s_m < threshold needs a
/// probe: the probe points along that finger's closing direction, levelled (yaw only, as
/// the deployed code does), at the centroid of the k points, starting probe_backoff back.
/// Pad centres: the fingertip frames of pretouch::world::Gripper at pad separation
/// `pad_opening` (the thesis code's wrist x T(0.1615, +-0.040, 0)). Lengths in metres.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <vector>

#include "pretouch/world/gripper.hpp"

namespace pretouch::grasping {

struct StabilityParams {
  int k = 40;                 ///< neighbours per finger (thesis text; the deployed code used 10)
  double threshold = 0.7;     ///< s_t (thesis text; deployed 0.9)
  double pad_opening = 0.080; ///< [m] pad separation at which the pad centres are taken
  double probe_backoff = 0.05;///< [m] probe start behind the contact centroid
  world::GripperParams gripper;
  void validate() const;
};

struct FingerContact {
  bool left = true;
  double stability = 0.0;                       ///< s_m, mean probability of the k points
  bool needs_probe = false;                     ///< stability < threshold
  Eigen::Vector3d pad_centre = Eigen::Vector3d::Zero();  ///< [m] cloud frame
  std::vector<int> neighbours;                  ///< columns of the cloud, nearest first
  std::vector<double> distances;                ///< [m] to the pad centre
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();   ///< [m] of the k points
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< unit, the probe's travel
  /// Probe frame at the target: x = direction, z = up, origin = centroid.
  Eigen::Isometry3d probe_pose = Eigen::Isometry3d::Identity();
  /// Probe frame at the start, probe_backoff behind the target along -x.
  Eigen::Isometry3d probe_start = Eigen::Isometry3d::Identity();
  /// The wrist that puts this finger's pad centre (at pad_opening) at probe_start, the
  /// closing direction along `direction` and wrist z up: what an arm must reach.
  Eigen::Isometry3d probe_wrist = Eigen::Isometry3d::Identity();
};

struct StabilityResult {
  FingerContact left, right;
  bool stable = false;  ///< both sides at or above the threshold
};

/// Holds the KdTree of a probabilistic cloud, built once, for evaluating many grasps.
class ContactStability {
 public:
  /// `points` 3 x N [m], `probabilities` (N) in [0, 1]. Throws InputError for an empty
  /// cloud, a size mismatch, non-finite values or probabilities outside [0, 1].
  ContactStability(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& probabilities,
                   const StabilityParams& params = StabilityParams());
  ~ContactStability();
  ContactStability(const ContactStability&) = delete;
  ContactStability& operator=(const ContactStability&) = delete;

  const StabilityParams& params() const { return params_; }
  Eigen::Index size() const { return points_.cols(); }
  /// Both fingers of the grasp with wrist pose `wrist` (wrist -> cloud frame). With fewer
  /// than k points in the cloud, all of them are used.
  StabilityResult evaluate(const Eigen::Isometry3d& wrist) const;
  /// One finger.
  FingerContact finger(const Eigen::Isometry3d& wrist, bool left) const;

 private:
  struct Tree;
  Eigen::Matrix3Xd points_;
  Eigen::VectorXd probabilities_;
  StabilityParams params_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace pretouch::grasping
