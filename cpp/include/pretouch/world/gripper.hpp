#pragma once
/// \file gripper.hpp
/// A PR2-like parallel gripper (docs/reference.md section 4): boxes in the wrist frame, x = approach,
/// y = closing (the left finger at +y), z = x cross y. Lengths [m], forces [N].
///
/// Geometry, wrist frame: palm x in [0.04, 0.138], |y| <= 0.0755, |z| <= 0.026; fingers
/// x in [0.138, 0.185], |z| <= 0.0115, inner (pad) face at |y| = opening / 2, 0.033 thick
/// (at opening 0.085 that is the model's |y| in [0.0425, 0.0755]); fingertip frames at
/// (0.1615, +-opening / 2, 0); opening in [0, 0.09].
///
/// A grasp (execute_grasp) runs, in order, and stops at the first failure:
///  1. reach: the wrist at the pregrasp and grasp poses within the arm's reach (below);
///     else Unreachable;
///  2. approach: the open gripper swept from pregrasp_distance behind the grasp pose to it
///     in steps of at most approach_step; any box overlapping a part or the table is a
///     Collision;
///  3. close: each pad's face is sampled by pad_rays_x x pad_rays_z rays along the closing
///     direction; nothing between the pads is a Miss, as is closing on another object than
///     the target; the contact is the patch of rays within contact_tolerance of the first;
///  4. loose part: a pad whose contact part is not fixed (Part::fixed) holds a part that
///     comes away from the body when lifted (a press's plunger knob, its resting lid):
///     LoosePart;
///  5. friction cone: the line joining the two contacts must lie within atan(mu) of each
///     contact's inward normal (mu = the lower of the two parts' friction); else Slip;
///  6. squeeze: the gripper closes to `effort`; effort above either part's crush_force is
///     Crushed;
///  7. lift: held when 2 mu effort >= m g (translation) and the weight's torque about the
///     contact axis <= 2 mu effort torsion_radius (rotation); else Slip.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pretouch/world/world.hpp"

namespace pretouch::world {

/// An oriented box: centre and axes from `pose`, half extents [m].
struct Obb {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

struct GripperParams {
  double palm_x_min = 0.04, palm_x_max = 0.138, palm_half_y = 0.0755, palm_half_z = 0.026;
  double finger_x_min = 0.138, finger_x_max = 0.185, finger_thickness = 0.033, finger_half_z = 0.0115;
  double fingertip_x = 0.1615;
  double max_opening = 0.09;
  void validate() const;
};

/// The arm's reach, simply: the wrist within [min_reach, max_reach] of the shoulder and at
/// a height in [min_height, max_height], and the approach direction not pointing back at
/// the robot by more than max_back_angle from the horizontal shoulder-to-wrist direction.
/// Defaults: a PR2 right arm (shoulder 0.188 m right of the base centre, at mid torso
/// height 0.95 m; shoulder-to-wrist up to about 0.82 m) with the robot 0.6 m behind x = 0.
struct Reachability {
  Eigen::Vector3d shoulder{-0.6, -0.188, 0.95};
  double min_reach = 0.25;
  double max_reach = 0.82;
  double min_height = 0.3;
  double max_height = 1.6;
  double max_back_angle = 100.0 * 3.14159265358979323846 / 180.0;
  void validate() const;
  /// Empty when reachable, else why not.
  std::string check(const Eigen::Isometry3d& wrist) const;
};

struct GraspParams {
  double opening = 0.09;            ///< [m] while approaching
  double pregrasp_distance = 0.10;  ///< [m] (docs/reference.md section 4)
  double approach_step = 0.005;     ///< [m] collision sweep step
  double effort = 25.0;             ///< [N] closing force
  double gravity = 9.81;            ///< [m/s^2]
  double torsion_radius = 0.005;    ///< [m] effective radius of the pads' torsional friction
  double contact_tolerance = 0.001; ///< [m] rays this close to the first contact form the patch
  int pad_rays_x = 9;
  int pad_rays_z = 5;
  void validate() const;
};

/// Which box met what.
struct Collision {
  bool hit = false;
  std::string box;        ///< "palm", "left_finger", "right_finger"
  int object = kNothing;  ///< object index or kTable
  int part = -1;
};

enum class GraspOutcome { Success, Unreachable, Collision, Miss, Slip, Crushed, LoosePart };
const char* to_string(GraspOutcome outcome);

struct GraspResult {
  GraspOutcome outcome = GraspOutcome::Miss;
  std::string reason;             ///< what happened, in words
  int object = kNothing;          ///< the object held (or touched)
  double width = 0.0;             ///< [m] pad separation at contact
  Eigen::Vector3d contact_left = Eigen::Vector3d::Zero(), contact_right = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_left = Eigen::Vector3d::Zero(), normal_right = Eigen::Vector3d::Zero();
  double cone_angle_left = 0.0, cone_angle_right = 0.0;  ///< [rad] off the contact line
  double friction = 0.0;          ///< mu used
  double normal_force = 0.0;      ///< [N]
  double squeeze = 0.0;           ///< [m] pad indentation effort / stiffness (both sides)
  /// Name of the part each pad's contact lies on ("table" for the table), "" when that pad
  /// found no contact (the grasp stopped before closing, or nothing lies before the pad).
  std::string part_left, part_right;
  /// Index of that part in its object's parts (0 for the table), -1 without a contact; its
  /// object is `object` when both pads are on the target.
  int part_index_left = -1, part_index_right = -1;
  Collision collision;
  /// [m] how far before the grasp pose, along the approach, the first contact was found
  /// (collision only; the previous step, approach_step further back, was clear).
  double collision_distance = 0.0;
};

class Gripper {
 public:
  explicit Gripper(GripperParams params = GripperParams());
  const GripperParams& params() const { return params_; }
  /// Palm, left finger (+y), right finger (-y) boxes in the world for wrist pose `wrist`
  /// (wrist frame -> world) and pad separation `opening` [m].
  std::vector<Obb> boxes(const Eigen::Isometry3d& wrist, double opening) const;
  /// Fingertip frame (same axes as the wrist) at (fingertip_x, +-opening / 2, 0).
  Eigen::Isometry3d fingertip(const Eigen::Isometry3d& wrist, double opening, bool left) const;

 private:
  GripperParams params_;
};

/// Whether an oriented box overlaps a triangle (separating-axis test, 13 axes).
bool box_overlaps_triangle(const Obb& box, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c);
/// Whether `point` lies inside the closed mesh (ray parity).
bool point_in_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& point);
/// First box/part overlap among `boxes` against every part and the table.
Collision find_collision(const World& world, const std::vector<Obb>& boxes);

/// The cells a hand sweeps: of a grid of edge `resolution` [m] (cell n spans
/// [n, n + 1) resolution, OctoMap's grid), those whose centre lies inside one of the
/// gripper's boxes at `opening` at one of steps + 1 poses, steps = max(1, ceil(
/// pregrasp_distance / resolution)), from `pregrasp_distance` back along the wrist's x to
/// `wrist` (np.linspace's values). Their indices n, distinct, in lexicographic (x, y, z)
/// order. The arithmetic is pretouch.framework.clearance's numpy sweep's, test for test:
/// each box's world AABB, then (centre - t) R within the half extents. InputError for a
/// wrist beyond 1e4 m, or a resolution and approach asking for more than 5e7 cell tests.
std::vector<std::array<std::int64_t, 3>> hand_cells(const Gripper& gripper, const Eigen::Isometry3d& wrist,
                                                    double opening, double resolution,
                                                    double pregrasp_distance);

/// Runs a grasp of object `target` with the wrist at `wrist` (see the file comment).
GraspResult execute_grasp(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist,
                          int target, const GraspParams& params = GraspParams(),
                          const Reachability& reach = Reachability());

}  // namespace pretouch::world
