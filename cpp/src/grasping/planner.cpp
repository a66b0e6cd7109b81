#include "pretouch/grasping/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#include "pretouch/common/check.hpp"

namespace pretouch::grasping {
namespace {
// A bound that keeps a plan finite on hostile input (with require_cloud_coordinate): the
// depth searches of one sweep, whose count grows with the box over side_step times its
// depth over palm_step (a 1 m object with the defaults: about 1e4; a 10 m cloud: 1e6).
constexpr double kMaxPoses = 1e7;
}  // namespace

const char* to_string(Family family) {
  switch (family) {
    case Family::CentredOverhead: return "centred_overhead";
    case Family::Side: return "side";
    case Family::SweptOverhead: return "swept_overhead";
    case Family::HighPoint: return "high_point";
  }
  return "?";
}

void PlannerParams::validate() const {
  require_non_negative("pregrasp_distance", pregrasp_distance);
  if (min_good_grasp_points < 0) fail_argument("min_good_grasp_points", ">= 0", min_good_grasp_points);
  require_positive("wrist_to_fingertip_center", wrist_to_fingertip_center);
  require_positive("wrist_to_palm", wrist_to_palm);
  require_positive("gripper_opening", gripper_opening);
  require_positive("returned_opening", returned_opening);
  require_non_negative("height_good_for_side_grasps", height_good_for_side_grasps);
  require_non_negative("side_grasp_start_height", side_grasp_start_height);
  require_positive("side_step", side_step);
  require_positive("palm_step", palm_step);
  if (backoff_depth_steps < 1) fail_argument("backoff_depth_steps", ">= 1", backoff_depth_steps);
  require_non_negative("min_edge_distance", min_edge_distance);
  require_non_negative("depth_margin", depth_margin);
  require_non_negative("neighbor_distance", neighbor_distance);
  if (max_high_point_grasps < 0) fail_argument("max_high_point_grasps", ">= 0", max_high_point_grasps);
  require_non_negative("high_point_band", high_point_band);
  require_non_negative("table_tolerance", table_tolerance);
  require_non_negative("collision_margin", collision_margin);
  if (overhead_grasps_only && side_grasps_only)
    throw InputError("overhead_grasps_only and side_grasps_only must not both be set");
  if (!space_min.allFinite() || !space_max.allFinite() || !(space_min.array() < space_max.array()).all())
    throw InputError("space_min must be finite and below space_max on every axis");
  require_positive("point_count_scale", point_count_scale);
  for (double w : {weight_palm_dist, weight_side_dist, weight_overhead, weight_fits_in_hand, weight_not_edge,
                   weight_orthogonality, weight_centred_dist, weight_collision})
    require_finite("quality weights", w);
  require_finite("quality_center", quality_center);
  require_positive("quality_scale", quality_scale);
  require_positive("model_opening", model_opening);
  box.validate();
  gripper.validate();
}

double quality_to_probability(double q, const PlannerParams& p) {
  const double t = (q - p.quality_center) / p.quality_scale;
  if (t < -50.0) return 0.0;  // the original's guard against exp overflow
  return 1.0 / (1.0 + std::exp(-t));
}

namespace {

using Pose = Eigen::Isometry3d;

struct AlignedBox {
  Eigen::Vector3d lo, hi;
  bool contains(const Eigen::Vector3d& q) const { return (q.array() > lo.array()).all() && (q.array() < hi.array()).all(); }
};

Pose pose_from(const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z, const Eigen::Vector3d& t) {
  Pose pose = Pose::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = t;
  return pose;
}

struct Found {
  Pose pose;
  double count;
  double moved;
  double dist;
};

struct Scored {
  Pose pose;
  GraspFeatures f;
  double moved;
  Family family;
};

class Search {
 public:
  Search(const PlannerParams& p, const ObjectBox& box, bool weighted)
      : p_(p), box_(box), weighted_(weighted && p.weight_point_counts) {
    const world::GripperParams& g = p.gripper;
    const double inner = 0.5 * p.model_opening, outer = inner + g.finger_thickness;
    gripper_[0] = {{g.palm_x_min, -g.palm_half_y, -g.palm_half_z}, {g.palm_x_max, g.palm_half_y, g.palm_half_z}};
    gripper_[1] = {{g.finger_x_min, inner, -g.finger_half_z}, {g.finger_x_max, outer, g.finger_half_z}};
    gripper_[2] = {{g.finger_x_min, -outer, -g.finger_half_z}, {g.finger_x_max, -inner, g.finger_half_z}};
    space_ = {p.space_min, p.space_max};
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(p.collision_margin);
    for (int i = 0; i < 3; ++i) grown_[i] = {gripper_[i].lo - margin, gripper_[i].hi + margin};
    max_depth_ = 0.5 * box.dims.maxCoeff() + p.depth_margin;
    union_ = space_;
    for (const AlignedBox& b : grown_) union_ = {union_.lo.cwiseMin(b.lo), union_.hi.cwiseMax(b.hi)};
    // find_object_box sorts its points by z; a box that is not is searched whole.
    for (Eigen::Index i = 1; i < box.points.cols() && z_sorted_; ++i) z_sorted_ = box.points(2, i - 1) <= box.points(2, i);
  }

  int poses_checked() const { return poses_; }

  // A point of a box at a pose lies within rounding (~1e-16 m) of the boxes' world span:
  // the span is widened by far more, so no such point is passed over.
  static constexpr double kSlack = 1e-6;  // [m]

  Eigen::Index first_z_at_or_above(double z) const {
    Eigen::Index lo = 0, hi = box_.points.cols();
    while (lo < hi) {
      const Eigen::Index mid = lo + (hi - lo) / 2;
      if (box_.points(2, mid) < z) lo = mid + 1; else hi = mid;
    }
    return lo;
  }
  Eigen::Index first_z_above(double z) const {
    Eigen::Index lo = 0, hi = box_.points.cols();
    while (lo < hi) {
      const Eigen::Index mid = lo + (hi - lo) / 2;
      if (box_.points(2, mid) <= z) lo = mid + 1; else hi = mid;
    }
    return lo;
  }

  /// Whether a corner of the palm or finger boxes at `pose` lies below the table.
  bool below_table(const Pose& pose) const {
    for (const AlignedBox& b : gripper_)
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1) ? b.hi.x() : b.lo.x(), (c & 2) ? b.hi.y() : b.lo.y(),
                                     (c & 4) ? b.hi.z() : b.lo.z());
        if ((pose * corner).z() < -p_.table_tolerance) return true;
      }
    return false;
  }

  /// (points in the space box, points in the palm or finger boxes) at `pose`; the space
  /// count is -1 when the hand goes through the table (the original's convention). The
  /// counts stop at the first collision (space then partial, collisions 1): every caller
  /// rejects a pose with a collision whatever its count.
  ///
  /// Only the points that can lie in a box are transformed: the box points are z-sorted,
  /// so the index range whose z lies in the world z-span of the boxes at `pose` (widened by
  /// kSlack) is found by binary search and its points are tested in index order, first
  /// against the boxes' world x-y span; those the spans let through get the original test
  /// with the original arithmetic (docs/decisions.md S4). The space sum adds the same
  /// weights in the same order as a pass over every point.
  std::pair<double, int> check(const Pose& pose) {
    ++poses_;
    if (p_.check_table_collisions && below_table(pose)) return {-1.0, 0};
    const Eigen::Matrix3d rt = pose.linear().transpose();
    const Eigen::Vector3d t = pose.translation();
    // World span of the union of the four boxes' corners at the pose.
    Eigen::Vector3d wlo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), whi = -wlo;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1) ? union_.hi.x() : union_.lo.x(), (c & 2) ? union_.hi.y() : union_.lo.y(),
                                   (c & 4) ? union_.hi.z() : union_.lo.z());
      const Eigen::Vector3d w = pose * corner;
      wlo = wlo.cwiseMin(w);
      whi = whi.cwiseMax(w);
    }
    wlo.array() -= kSlack;
    whi.array() += kSlack;
    const Eigen::Matrix3Xd& pts = box_.points;
    Eigen::Index first = 0, last = pts.cols();
    if (z_sorted_) {
      first = first_z_at_or_above(wlo.z());
      last = first_z_above(whi.z());
    }
    double space = 0.0;
    for (Eigen::Index i = first; i < last; ++i) {
      const double px = pts(0, i), py = pts(1, i);
      if (px < wlo.x() || px > whi.x() || py < wlo.y() || py > whi.y()) continue;
      const Eigen::Vector3d q = rt * (pts.col(i) - t);
      if (grown_[0].contains(q) || grown_[1].contains(q) || grown_[2].contains(q)) return {space, 1};
      if (space_.contains(q)) space += weighted_ ? box_.weights[i] : 1.0;
    }
    return {space, 0};
  }

  /// The depth search from `start`: the deepest backoff_depth_steps good poses.
  std::vector<Found> along_palm(const Pose& start, double dist) {
    std::vector<Found> good;
    Pose pose = start;
    double moved = 0.0;
    const Eigen::Vector3d step = start.linear().col(0) * p_.palm_step;
    while (true) {
      const auto [count, collisions] = check(pose);
      if (count < 0 || collisions > 0) break;
      if (count > p_.min_good_grasp_points) good.push_back({pose, count, moved, dist});
      pose.translation() += step;
      moved += p_.palm_step;
      if (moved > max_depth_) break;
    }
    const std::size_t keep = std::min<std::size_t>(good.size(), static_cast<std::size_t>(p_.backoff_depth_steps));
    return std::vector<Found>(good.end() - static_cast<std::ptrdiff_t>(keep), good.end());
  }

  /// Depth searches at offsets 0, +-spacing, +-2 spacing ... along object `axis`, staying
  /// min_edge_distance inside the box; max_side_move < 0 means no limit.
  std::vector<Found> along_direction(const Pose& start, int axis, double max_side_move, bool omit_center) {
    std::vector<Found> out;
    double dist = 0.0;
    bool positive_done = false, negative_done = false;
    Pose pose = start;
    while (!positive_done || !negative_done) {
      pose.translation()[axis] = start.translation()[axis] + dist;
      if (!positive_done && !(dist == 0.0 && omit_center)) {
        const auto found = along_palm(pose, dist);
        out.insert(out.end(), found.begin(), found.end());
      }
      if (dist != 0.0 && !negative_done) {
        pose.translation()[axis] = start.translation()[axis] - dist;
        const auto found = along_palm(pose, dist);
        out.insert(out.end(), found.begin(), found.end());
      }
      dist += p_.side_step;
      if (max_side_move >= 0.0 && dist > max_side_move) break;
      if (start.translation()[axis] - dist < box_.min[axis] + p_.min_edge_distance) negative_done = true;
      if (start.translation()[axis] + dist > box_.max[axis] - p_.min_edge_distance) positive_done = true;
    }
    return out;
  }

  /// Whether the poses neighbor_distance to either side along wrist z are good grasps.
  bool neighbours_good(const Pose& grasp) {
    for (double sign : {-1.0, 1.0}) {
      Pose shifted = grasp;
      shifted.translation() += grasp.linear().col(2) * (sign * p_.neighbor_distance);
      const auto [count, collisions] = check(shifted);
      if (count < p_.min_good_grasp_points || collisions > 0) return false;
    }
    return true;
  }

 private:
  const PlannerParams& p_;
  const ObjectBox& box_;
  bool weighted_;
  AlignedBox gripper_[3];  // the hand, for the table test
  AlignedBox grown_[3];    // the hand grown by collision_margin, for the point test
  AlignedBox space_;
  AlignedBox union_;  // spans the space box and the grown hand boxes
  bool z_sorted_ = true;
  double max_depth_ = 0.0;
  int poses_ = 0;
};

// 1 when the pose's axes are those of the object frame (up to signs and order), falling
// to 0 at pi/6 away: x, then y, are rotated onto their nearest object axes and the
// angle of the remaining relative rotation is measured.
double orthogonality(const Pose& pose) {
  Eigen::Matrix3d aligned = pose.linear();
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d v = aligned.col(axis);
    Eigen::Index closest;
    v.cwiseAbs().maxCoeff(&closest);
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    target[closest] = v[closest] > 0 ? 1.0 : -1.0;
    const double angle = std::acos(std::clamp(target.dot(v), 0.0, 1.0));
    if (std::abs(angle) > 1e-6) {
      const Eigen::Vector3d k = v.cross(target);
      if (k.norm() > 0) aligned = Eigen::AngleAxisd(angle, k.normalized()).toRotationMatrix() * aligned;
    }
  }
  const double rel = Eigen::AngleAxisd(aligned.transpose() * pose.linear()).angle();
  return std::max(0.0, 1.0 - rel / (M_PI / 6.0));
}

}  // namespace

PlanResult plan_grasps(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights, const PlannerParams& p) {
  p.validate();
  PlanResult result;
  result.box = find_object_box(points, weights, p.box);
  const ObjectBox& box = result.box;
  const Eigen::Vector3d& dims = box.dims;
  // find_object_box has checked the points are finite.
  require_cloud_coordinate("points", points.size() ? points.cwiseAbs().maxCoeff() : 0.0);
  const double sweep =
      (dims.maxCoeff() / p.side_step + 1.0) * ((0.5 * dims.maxCoeff() + p.depth_margin) / p.palm_step + 1.0);
  if (sweep > kMaxPoses) {
    std::ostringstream why;
    why << "an object box (longest side " << dims.maxCoeff() << " m) that side_step " << p.side_step
        << " m and palm_step " << p.palm_step << " m sweep in at most 1e7 poses";
    fail_argument("points", why.str().c_str(), sweep);
  }
  Search search(p, box, weights.size() > 0);

  // Which box axes fit in the hand; only half credit for the longer of two fitting axes
  // when one is markedly longer.
  Eigen::Vector3d fits;
  for (int i = 0; i < 3; ++i) fits[i] = p.gripper_opening - dims[i] > 0 ? 1.0 : 0.0;
  if (fits[0] > 0 && fits[1] > 0) {
    const double space0 = p.gripper_opening - dims[0], space1 = p.gripper_opening - dims[1];
    if (space0 > space1 && dims[0] / dims[1] < 0.8) fits[1] *= 0.5;
    else if (space1 > space0 && dims[1] / dims[0] < 0.8) fits[0] *= 0.5;
  }
  result.fits_in_hand = fits;

  // Point density over half the box surface [points / cm^2]; a degenerate box gives the
  // point count no weight.
  const double surface = 1e4 * (dims[0] * dims[1] + dims[0] * dims[2] + dims[1] * dims[2]);
  const double mass = (weights.size() && p.weight_point_counts) ? box.weights.sum() : double(box.points.cols());
  result.points_per_sq_cm = surface > 0 ? mass / surface : 0.0;
  const double count_weight = result.points_per_sq_cm > 0 ? p.point_count_scale / result.points_per_sq_cm : 0.0;

  auto quality = [&](const GraspFeatures& f) {
    return count_weight * f.point_count + p.weight_palm_dist * f.palm_dist + p.weight_side_dist * f.side_dist +
           p.weight_overhead * f.overhead + p.weight_fits_in_hand * f.fits_in_hand + p.weight_not_edge * f.not_edge +
           p.weight_orthogonality * f.orthogonality + p.weight_centred_dist * f.centred_dist +
           p.weight_collision * f.collision_points;
  };

  std::vector<Scored> groups[3];
  // Scores a sweep's list: the last two entries count as edges (as the original does).
  auto add_list = [&](const std::vector<Found>& list, int group, Family family, double palm_base, double overhead,
                      double fit) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      GraspFeatures f;
      f.point_count = list[i].count;
      f.palm_dist = palm_base - list[i].moved;
      f.side_dist = list[i].dist;
      f.overhead = overhead;
      f.fits_in_hand = fit;
      f.not_edge = (i + 2 < list.size()) ? 1.0 : 0.0;
      groups[group].push_back({list[i].pose, f, list[i].moved, family});
    }
  };

  const Eigen::Vector3d down(0, 0, -1);
  // Overhead, closing across y / across x, wrist at height z.
  auto top_y = [&](double z) { return pose_from(down, {0, -1, 0}, {-1, 0, 0}, {0, 0, z}); };
  auto top_x = [&](double z) { return pose_from(down, {-1, 0, 0}, {0, 1, 0}, {0, 0, z}); };

  bool y_center_found = false, x_center_found = false;
  if (!p.side_grasps_only) {
    // Every start pose is backed off by the collision margin, so that a grown hand
    // starts clear of the box (none with the original's margin 0).
    const double z = box.max.z() + p.wrist_to_palm + p.collision_margin;
    const double palm_base = z - p.wrist_to_palm - 0.5 * dims.z();
    if (fits[1] > 0) {
      const auto list = search.along_direction(top_y(z), 0, 0.0, false);
      add_list(list, 0, Family::CentredOverhead, palm_base, 1.0, fits[1]);
      y_center_found = !list.empty();
    }
    if (fits[0] > 0) {
      const auto list = search.along_direction(top_x(z), 1, 0.0, false);
      add_list(list, 1, Family::CentredOverhead, palm_base, 1.0, fits[0]);
      x_center_found = !list.empty();
    }
  }

  if (!p.overhead_grasps_only && dims.z() > p.height_good_for_side_grasps) {
    const double sz = std::max(box.max.z() / 2.0, p.side_grasp_start_height);
    const double sx = box.max.x() + p.wrist_to_palm + p.collision_margin;
    const double sy = box.max.y() + p.wrist_to_palm + p.collision_margin;
    if (fits[1] > 0) {  // from +x and -x, closing across y
      for (const Pose& start : {pose_from({-1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {sx, 0, sz}),
                                pose_from({1, 0, 0}, {0, -1, 0}, {0, 0, -1}, {-sx, 0, sz})})
        add_list(search.along_direction(start, 2, -1.0, false), 0, Family::Side, sx - p.wrist_to_palm, 0.0, fits[1]);
    }
    if (fits[0] > 0) {  // from -y and +y, closing across x
      for (const Pose& start : {pose_from({0, 1, 0}, {-1, 0, 0}, {0, 0, 1}, {0, -sy, sz}),
                                pose_from({0, -1, 0}, {1, 0, 0}, {0, 0, 1}, {0, sy, sz})})
        add_list(search.along_direction(start, 2, -1.0, false), 1, Family::Side, sy - p.wrist_to_palm, 0.0, fits[0]);
    }
  }

  if (!p.side_grasps_only) {
    const double z = box.max.z() + p.wrist_to_fingertip_center + p.collision_margin;
    const double palm_base = z - p.wrist_to_fingertip_center - 0.5 * dims.z();
    add_list(search.along_direction(top_y(z), 0, -1.0, y_center_found), 2, Family::SweptOverhead, palm_base, 1.0,
             dims[1] < p.gripper_opening ? 1.0 : 0.0);
    add_list(search.along_direction(top_x(z), 1, -1.0, x_center_found), 2, Family::SweptOverhead, palm_base, 1.0,
             dims[0] < p.gripper_opening ? 1.0 : 0.0);

    if (p.include_high_point_grasps && p.max_high_point_grasps > 0) {
      // Points are z-sorted: the candidates lie at the end. The highest point first, then
      // random ones from the band (a 32-bit Mersenne Twister, mapped to the index range by
      // multiply-shift so the draw is the same on every platform).
      const Eigen::Index n = box.points.cols();
      const int max_find = static_cast<int>(std::floor(p.max_high_point_grasps * 1.5));
      const double top = box.points(2, n - 1);
      Eigen::Index lowest = 0;
      while (lowest < n && box.points(2, lowest) < top - p.high_point_band) ++lowest;
      std::mt19937 rng(p.seed);
      const std::uint64_t range = static_cast<std::uint64_t>(n - lowest);
      std::vector<Scored> high;
      std::vector<Found> found;
      for (int s = 0; s < 2 * max_find; ++s) {
        const Eigen::Index idx =
            s == 0 ? n - 1 : lowest + static_cast<Eigen::Index>((static_cast<std::uint64_t>(rng()) * range) >> 32);
        const Eigen::Vector3d pt = box.points.col(idx);
        const double mag = std::hypot(pt.x(), pt.y());
        if (!(mag > 1e-9)) continue;  // on the box axis: no direction toward it
        const Eigen::Vector3d y(pt.x() / mag, pt.y() / mag, 0.0);
        const Pose start = pose_from(down, y, down.cross(y), {pt.x(), pt.y(), dims.z() + p.wrist_to_fingertip_center + p.collision_margin});
        const auto list = search.along_palm(start, 0.0);
        found.insert(found.end(), list.begin(), list.end());
        if (static_cast<int>(found.size()) > max_find) break;
      }
      const Eigen::Vector3d centre(0, 0, dims.z() / 2.0);
      for (const Found& g : found) {
        GraspFeatures f;
        f.point_count = g.count;
        const Eigen::Vector3d c = g.pose.inverse() * centre;
        f.palm_dist = c.x() - p.wrist_to_fingertip_center;
        f.side_dist = std::abs(c.y());
        f.centred_dist = std::abs(c.z());
        f.overhead = 1.0;
        // All points within gripper_opening of the wrist's x-z plane (the original's test).
        const Eigen::Matrix3d rt = g.pose.linear().transpose();
        bool fits_all = true;
        for (Eigen::Index i = 0; i < n && fits_all; ++i)
          fits_all = std::abs((rt * (box.points.col(i) - g.pose.translation())).y()) <= p.gripper_opening;
        f.fits_in_hand = fits_all ? 1.0 : 0.0;
        f.not_edge = search.neighbours_good(g.pose) ? 1.0 : 0.0;
        f.orthogonality = orthogonality(g.pose);
        high.push_back({g.pose, f, g.moved, Family::HighPoint});
      }
      std::stable_sort(high.begin(), high.end(),
                       [&](const Scored& a, const Scored& b) { return quality(a.f) > quality(b.f); });
      if (high.size() > static_cast<std::size_t>(p.max_high_point_grasps))
        high.resize(static_cast<std::size_t>(p.max_high_point_grasps));
      groups[2].insert(groups[2].end(), high.begin(), high.end());
    }
  }

  auto by_quality = [&](std::vector<Scored>& v) {
    std::stable_sort(v.begin(), v.end(), [&](const Scored& a, const Scored& b) { return quality(a.f) > quality(b.f); });
  };
  for (auto& g : groups) by_quality(g);
  std::vector<std::pair<const Scored*, int>> order;
  auto append = [&](int g) {
    for (const Scored& s : groups[g]) order.push_back({&s, g});
  };
  if (fits[0] < fits[1]) {
    append(0), append(1);
  } else if (fits[1] < fits[0]) {
    append(1), append(0);
  } else {
    append(0), append(1);
    std::stable_sort(order.begin(), order.end(),
                     [&](const auto& a, const auto& b) { return quality(a.first->f) > quality(b.first->f); });
  }
  append(2);

  Pose back = Pose::Identity();
  back.translation().x() = -p.pregrasp_distance;
  for (const auto& [s, g] : order) {
    GraspCandidate c;
    c.wrist = box.object_to_cloud * s->pose;
    c.pregrasp = c.wrist * back;
    c.opening = p.returned_opening;
    c.quality = quality(s->f);
    c.probability = quality_to_probability(c.quality, p);
    c.depth_moved = s->moved;
    c.family = s->family;
    c.group = g;
    c.features = s->f;
    result.grasps.push_back(c);
  }
  result.poses_checked = search.poses_checked();
  return result;
}

}  // namespace pretouch::grasping
