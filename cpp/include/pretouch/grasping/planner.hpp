#pragma once
/// \file planner.hpp
/// The cluster grasp planner of Hsiao et al. (ICRA 2010), as the PR2's
/// pr2_gripper_grasp_planner_cluster runs it (docs/reference.md section 4), on a plain
/// cloud (the original planner: unit weights) or on a probabilistic cloud (the thesis's
/// variant: the box from the weighted PCA, weights = occupancy probability).
///
/// Frames: the input cloud's frame must have z up (the table normal). Candidates come out
/// in that frame. Wrist frame as in pretouch/world/gripper.hpp: x = approach, y = closing.
/// The gripper's palm and finger boxes are pretouch::world::GripperParams' (one home for
/// the geometry); the "space" box between the pads, which must hold points, is the
/// planner's own. Lengths in metres.
///
/// Candidate families, in the object frame of box.hpp:
///  - centred overhead: wrist straight down, closing across y (if the box's y fits the hand)
///    or across x (if x fits), palm starting at the box top;
///  - side: approach along -+x closing across y, and along -+y closing across x, for boxes
///    taller than height_good_for_side_grasps, swept along z in side_step steps;
///  - swept overhead: fingertips starting at the box top, swept along x (closing across y)
///    or along y (closing across x) in side_step steps, keeping min_edge_distance from the
///    box's ends;
///  - high point: straight down on up to max_high_point_grasps random points within
///    high_point_band of the top, one finger toward the box axis (seeded).
/// Each start pose is pushed in along the approach in palm_step steps (the depth search)
/// while no point lies in the palm or finger boxes (grown by collision_margin) and the
/// hand stays above the table (check_table_collisions), for at most half the largest box
/// dimension + depth_margin; poses with more than min_good_grasp_points in the space box
/// are kept, the deepest backoff_depth_steps of them.
/// Quality q = w . features, probability = 1 / (1 + exp(-(q - 50) / (150 / 3.6))) (0 when
/// the argument is below -50). Order: the two side groups (closing across y, closing
/// across x) and the swept/high-point group are each sorted by probability; the group
/// closing across the box's short side comes first (docs/decisions.md, grasping).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

#include "pretouch/grasping/box.hpp"
#include "pretouch/world/gripper.hpp"

namespace pretouch::grasping {

struct PlannerParams {
  double pregrasp_distance = 0.10;       ///< [m] pregrasp = grasp backed off along -x
  int min_good_grasp_points = 15;        ///< points in the space box for a grasp
  double wrist_to_fingertip_center = 0.185;  ///< [m] along wrist x
  double wrist_to_palm = 0.143;          ///< [m] wrist to just past the palm's face
  double gripper_opening = 0.083;        ///< [m] a box dimension below this "fits in hand"
  double returned_opening = 0.1;         ///< [m] the opening reported with each grasp
  double height_good_for_side_grasps = 0.05;  ///< [m] side grasps only on taller boxes
  double side_grasp_start_height = 0.04; ///< [m] lowest start height of side grasps
  double side_step = 0.02;               ///< [m] sweep step
  double palm_step = 0.005;              ///< [m] depth-search step
  int backoff_depth_steps = 8;           ///< deepest poses kept per depth search (code default 5)
  double min_edge_distance = 0.02;       ///< [m] sweeps stop this far inside the box ends
  double depth_margin = 0.06;            ///< [m] depth search limit beyond half the largest dimension
  double neighbor_distance = 0.02;       ///< [m] wrist-z shift of the high-point edge check
  int max_high_point_grasps = 40;
  double high_point_band = 0.02;         ///< [m] high points lie this close to the top
  bool include_high_point_grasps = true;
  bool overhead_grasps_only = false;
  bool side_grasps_only = false;
  /// Probabilistic cloud only: count the space-box points as the sum of their
  /// probabilities (collisions are always counted one per point). Off by default.
  bool weight_point_counts = false;
  std::uint32_t seed = 0;                ///< the high-point draw
  /// Treat a pose with any corner of the palm or finger boxes more than table_tolerance
  /// below the table (z = 0 of the object frame) as a collision. The original has this
  /// test but disabled, leaving the table to the PR2 pipeline's later collision checks
  /// (docs/decisions.md, grasping).
  bool check_table_collisions = true;
  double table_tolerance = 0.005;        ///< [m]
  /// [m] The palm and finger boxes grow by this on every side in the point-collision
  /// test (not in the table test), and every start pose backs off by it: 0 is the
  /// original, whose deepest pose may leave the palm touching a surface that lies
  /// between the sampled points.
  double collision_margin = 0.0;

  /// The space box between the pads, wrist frame [m].
  Eigen::Vector3d space_min{0.138, -0.0405, -0.005};
  Eigen::Vector3d space_max{0.180, 0.0405, 0.005};

  /// Quality weights. The point count's weight is point_count_scale / (points per cm^2 of
  /// half the box surface).
  double point_count_scale = 5.0;
  double weight_palm_dist = -1000.0;
  double weight_side_dist = -1000.0;
  double weight_overhead = 10.0;
  double weight_fits_in_hand = 50.0;
  double weight_not_edge = 50.0;
  double weight_orthogonality = 50.0;
  double weight_centred_dist = -1000.0;
  double weight_collision = -1000.0;
  double quality_center = 50.0;
  double quality_scale = 150.0 / 3.6;

  /// Pad separation of the gripper model's open fingers [m]: the finger boxes span
  /// |y| in [model_opening / 2, model_opening / 2 + gripper.finger_thickness].
  double model_opening = 0.085;

  BoxParams box;
  world::GripperParams gripper;  ///< palm and finger boxes
  void validate() const;
};

enum class Family { CentredOverhead, Side, SweptOverhead, HighPoint };
const char* to_string(Family family);

struct GraspFeatures {
  double point_count = 0.0;  ///< points in the space box (or their probability sum)
  double palm_dist = 0.0;    ///< [m] signed palm-or-fingertip to box-centre distance
  double side_dist = 0.0;    ///< [m] sweep offset
  double overhead = 0.0;     ///< 1 = straight down, 0 = sideways
  double fits_in_hand = 0.0; ///< 1, 0.5 (the longer of two fitting sides) or 0
  double not_edge = 0.0;     ///< 1 unless at the end of its sweep (or failing the neighbour check)
  double orthogonality = 1.0;
  double centred_dist = 0.0; ///< [m]
  double collision_points = 0.0;
};

struct GraspCandidate {
  Eigen::Isometry3d wrist = Eigen::Isometry3d::Identity();     ///< wrist -> cloud frame at the grasp
  Eigen::Isometry3d pregrasp = Eigen::Isometry3d::Identity();  ///< pregrasp_distance behind it
  double opening = 0.0;       ///< [m]
  double quality = 0.0;       ///< q = weights . features
  double probability = 0.0;   ///< logistic of q
  double depth_moved = 0.0;   ///< [m] how far the depth search pushed the wrist
  Family family = Family::Side;
  int group = 0;              ///< 0: closing across box y, 1: across box x, 2: swept / high point
  GraspFeatures features;
};

struct PlanResult {
  ObjectBox box;
  std::vector<GraspCandidate> grasps;  ///< best first
  double points_per_sq_cm = 0.0;
  Eigen::Vector3d fits_in_hand = Eigen::Vector3d::Zero();  ///< per box axis
  int poses_checked = 0;               ///< gripper poses tested (work done)
};

/// Plans on a plain cloud (unit weights, PCA box) when `weights` is empty, else on a
/// probabilistic cloud (weighted PCA box). `points` is 3 x N [m]. Throws InputError for an
/// empty cloud or bad parameters; a cloud with no graspable pose gives no candidates.
PlanResult plan_grasps(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights = Eigen::VectorXd(),
                       const PlannerParams& params = PlannerParams());

/// The probability of quality `q` under `params` (the planner's logistic).
double quality_to_probability(double q, const PlannerParams& params = PlannerParams());

}  // namespace pretouch::grasping
