#include "pretouch/grasping/box.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "pretouch/common/check.hpp"

namespace pretouch::grasping {

void BoxParams::validate() const {
  if (!(check_fraction > 0.0 && check_fraction < 0.5)) fail_argument("check_fraction", "in (0, 0.5)", check_fraction);
  require_positive("empty_space_width", empty_space_width);
  require_non_negative("edge_width", edge_width);
}

namespace {

void check_cloud(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights) {
  if (points.cols() == 0) throw InputError("points must be non-empty, got 0 points");
  if (!points.allFinite()) throw InputError("points must be finite");
  if (weights.size() == 0) return;
  if (weights.size() != points.cols())
    throw InputError("weights must have one value per point (" + std::to_string(points.cols()) + "), got " +
                     std::to_string(weights.size()));
  for (Eigen::Index i = 0; i < weights.size(); ++i)
    if (!(std::isfinite(weights[i]) && weights[i] >= 0.0)) fail_argument("weights", "finite and >= 0", weights[i]);
  if (!(weights.sum() > 0.0)) fail_argument("weights", "of positive sum", weights.sum());
}

// One dimension of the trim on the kept columns `keep` of `pts`. Sorting is stable on the
// current order, so the result depends only on the input.
void trim_dimension(const Eigen::Matrix3Xd& pts, int dim, const BoxParams& p, std::vector<int>& keep) {
  std::stable_sort(keep.begin(), keep.end(), [&](int a, int b) { return pts(dim, a) < pts(dim, b); });
  auto value = [&](std::size_t i) { return pts(dim, keep[i]); };
  auto first_at_or_above = [&](double v) {
    return static_cast<std::size_t>(
        std::lower_bound(keep.begin(), keep.end(), v, [&](int a, double x) { return pts(dim, a) < x; }) -
        keep.begin());
  };
  std::size_t n = keep.size();
  std::size_t ind = static_cast<std::size_t>(std::floor(static_cast<double>(n) * (1.0 - p.check_fraction)));
  ind = std::min(ind, n - 1);
  if (value(n - 1) - value(ind) > p.empty_space_width) {
    const std::size_t cut = first_at_or_above(value(ind) + p.edge_width);
    if (cut != 0 && cut != n) keep.resize(cut);
  }
  if (dim == 2) return;  // the bottom in z is the table
  n = keep.size();
  ind = std::min(static_cast<std::size_t>(std::floor(static_cast<double>(n) * p.check_fraction)), n - 1);
  if (value(ind) - value(0) > p.empty_space_width) {
    const std::size_t cut = first_at_or_above(value(ind) - p.edge_width);
    if (cut != 0 && cut != n) keep.erase(keep.begin(), keep.begin() + static_cast<std::ptrdiff_t>(cut));
  }
}

}  // namespace

XYMoments weighted_xy_moments(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights) {
  check_cloud(points, weights);
  const Eigen::Index n = points.cols();
  const Eigen::VectorXd w = weights.size() ? weights : Eigen::VectorXd::Ones(n);
  XYMoments m;
  m.weight_sum = w.sum();
  m.mean = points.topRows<2>() * w / m.weight_sum;
  const Eigen::Matrix2Xd centred = points.topRows<2>().colwise() - m.mean;
  m.covariance = centred * w.asDiagonal() * centred.transpose() / m.weight_sum;
  return m;
}

ObjectBox find_object_box(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights, const BoxParams& params) {
  params.validate();
  ObjectBox box;
  box.moments = weighted_xy_moments(points, weights);  // validates the cloud
  const Eigen::Index n = points.cols();
  box.table_height = points.row(2).minCoeff();

  // Yaw from the principal axes; the major axis is object x, signed so that it points
  // into x >= 0 of the cloud frame (the eigen solver's sign is arbitrary).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(box.moments.covariance);
  Eigen::Vector2d major = eig.eigenvectors().col(1);
  if (major.x() < 0.0 || (major.x() == 0.0 && major.y() < 0.0)) major = -major;
  box.eigenvalues = Eigen::Vector2d(eig.eigenvalues()[1], eig.eigenvalues()[0]);
  box.yaw = std::atan2(major.y(), major.x());
  Eigen::Matrix3d rot;
  rot.col(0) = Eigen::Vector3d(major.x(), major.y(), 0.0);
  rot.col(2) = Eigen::Vector3d::UnitZ();
  rot.col(1) = rot.col(2).cross(rot.col(0));

  // Object frame before re-centring: origin at the (weighted) x-y mean on the table.
  const Eigen::Vector3d origin(box.moments.mean.x(), box.moments.mean.y(), box.table_height);
  const Eigen::Matrix3Xd local = rot.transpose() * (points.colwise() - origin);

  std::vector<int> keep(static_cast<std::size_t>(n));
  std::iota(keep.begin(), keep.end(), 0);
  if (params.trim_outliers)
    for (int dim = 0; dim < 3; ++dim) trim_dimension(local, dim, params, keep);
  else
    std::stable_sort(keep.begin(), keep.end(), [&](int a, int b) { return local(2, a) < local(2, b); });

  const Eigen::Index m = static_cast<Eigen::Index>(keep.size());
  box.points.resize(3, m);
  box.weights.resize(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    box.points.col(i) = local.col(keep[static_cast<std::size_t>(i)]);
    box.weights[i] = weights.size() ? weights[keep[static_cast<std::size_t>(i)]] : 1.0;
  }
  box.indices = std::move(keep);
  const Eigen::Vector3d lo = box.points.rowwise().minCoeff(), hi = box.points.rowwise().maxCoeff();
  // Re-centre x and y on the box (z stays on the table).
  const Eigen::Vector3d shift(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0);
  box.points.colwise() -= shift;
  box.min = lo - shift;
  box.max = hi - shift;
  box.dims = hi - lo;
  box.object_to_cloud = Eigen::Isometry3d::Identity();
  box.object_to_cloud.linear() = rot;
  box.object_to_cloud.translation() = origin + rot * shift;
  return box;
}

}  // namespace pretouch::grasping
