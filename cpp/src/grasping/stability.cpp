#include "pretouch/grasping/stability.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "pretouch/common/check.hpp"

namespace pretouch::grasping {

void StabilityParams::validate() const {
  if (k < 1) fail_argument("k", ">= 1", k);
  if (!(std::isfinite(threshold) && threshold >= 0.0 && threshold <= 1.0)) fail_argument("threshold", "in [0, 1]", threshold);
  require_non_negative("pad_opening", pad_opening);
  if (pad_opening > gripper.max_opening) fail_argument("pad_opening", "<= gripper.max_opening", pad_opening);
  require_non_negative("probe_backoff", probe_backoff);
  gripper.validate();
}

struct ContactStability::Tree {
  pcl::KdTreeFLANN<pcl::PointXYZ> kd;
};

ContactStability::ContactStability(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& probabilities,
                                   const StabilityParams& params)
    : points_(points), probabilities_(probabilities), params_(params), tree_(std::make_unique<Tree>()) {
  params_.validate();
  if (points_.cols() == 0) throw InputError("points must be non-empty, got 0 points");
  if (!points_.allFinite()) throw InputError("points must be finite");
  require_cloud_coordinate("points", points_.cwiseAbs().maxCoeff());
  if (probabilities_.size() != points_.cols())
    throw InputError("probabilities must have one value per point (" + std::to_string(points_.cols()) + "), got " +
                     std::to_string(probabilities_.size()));
  for (Eigen::Index i = 0; i < probabilities_.size(); ++i)
    if (!(std::isfinite(probabilities_[i]) && probabilities_[i] >= 0.0 && probabilities_[i] <= 1.0))
      fail_argument("probabilities", "in [0, 1]", probabilities_[i]);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(static_cast<std::size_t>(points_.cols()));
  for (Eigen::Index i = 0; i < points_.cols(); ++i)
    (*cloud)[static_cast<std::size_t>(i)] = pcl::PointXYZ(static_cast<float>(points_(0, i)),
                                                          static_cast<float>(points_(1, i)),
                                                          static_cast<float>(points_(2, i)));
  // Exact search: FLANN's single k-d tree with eps 0 and unlimited checks (the deployed
  // code asked FLANN for 90 % precision; docs/decisions.md, grasping).
  tree_->kd.setEpsilon(0.0f);
  tree_->kd.setSortedResults(true);
  tree_->kd.setInputCloud(cloud);
}

ContactStability::~ContactStability() = default;

FingerContact ContactStability::finger(const Eigen::Isometry3d& wrist, bool left) const {
  if (!wrist.matrix().allFinite()) throw InputError("wrist must be finite");
  const world::Gripper gripper(params_.gripper);
  FingerContact c;
  c.left = left;
  c.pad_centre = gripper.fingertip(wrist, params_.pad_opening, left).translation();
  const int k = static_cast<int>(std::min<Eigen::Index>(params_.k, points_.cols()));
  pcl::Indices idx(static_cast<std::size_t>(k));
  std::vector<float> d2(static_cast<std::size_t>(k));
  const pcl::PointXYZ query(static_cast<float>(c.pad_centre.x()), static_cast<float>(c.pad_centre.y()),
                            static_cast<float>(c.pad_centre.z()));
  const int found = tree_->kd.nearestKSearch(query, k, idx, d2);
  idx.resize(static_cast<std::size_t>(found));
  // Distances and order in double from the original points. The tree holds floats, so
  // membership at the k-th distance is exact to about 1e-7 m at tabletop coordinates.
  std::vector<std::pair<double, int>> by_distance;
  for (const auto i : idx) by_distance.push_back({(points_.col(i) - c.pad_centre).norm(), static_cast<int>(i)});
  std::stable_sort(by_distance.begin(), by_distance.end());
  double sum = 0.0;
  for (const auto& [d, i] : by_distance) {
    c.neighbours.push_back(i);
    c.distances.push_back(d);
    sum += probabilities_[i];
    c.centroid += points_.col(i);
  }
  c.stability = sum / static_cast<double>(found);
  c.centroid /= static_cast<double>(found);
  c.needs_probe = c.stability < params_.threshold;

  // The finger closes along -wrist y (left) or +wrist y (right); level it (yaw only).
  const Eigen::Vector3d closing = (left ? -1.0 : 1.0) * wrist.linear().col(1);
  Eigen::Vector3d dir(closing.x(), closing.y(), 0.0);
  if (dir.norm() < 1e-9) dir = closing;  // a vertical closing direction cannot be levelled
  dir.normalize();
  c.direction = dir;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - dir.z() * dir;
  if (up.norm() < 1e-9) up = Eigen::Vector3d::UnitX() - dir.x() * dir;
  up.normalize();
  c.probe_pose = Eigen::Isometry3d::Identity();
  c.probe_pose.linear().col(0) = dir;
  c.probe_pose.linear().col(1) = up.cross(dir);
  c.probe_pose.linear().col(2) = up;
  c.probe_pose.translation() = c.centroid;
  c.probe_start = c.probe_pose;
  c.probe_start.translation() -= params_.probe_backoff * dir;

  // The probing finger's pad looks along its closing direction: wrist y = -dir (left) or
  // +dir (right), wrist z = up, and the pad centre at the probe start.
  Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d wy = (left ? -1.0 : 1.0) * dir;
  w.linear().col(1) = wy;
  w.linear().col(2) = up;
  w.linear().col(0) = wy.cross(up);
  const Eigen::Vector3d pad_local = gripper.fingertip(Eigen::Isometry3d::Identity(), params_.pad_opening, left).translation();
  w.translation() = c.probe_start.translation() - w.linear() * pad_local;
  c.probe_wrist = w;
  return c;
}

StabilityResult ContactStability::evaluate(const Eigen::Isometry3d& wrist) const {
  StabilityResult r;
  r.left = finger(wrist, true);
  r.right = finger(wrist, false);
  r.stable = !r.left.needs_probe && !r.right.needs_probe;
  return r;
}

}  // namespace pretouch::grasping
