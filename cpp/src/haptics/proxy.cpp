#include "pretouch/haptics/proxy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "pretouch/common/check.hpp"
#include "pretouch/common/errors.hpp"

namespace pretouch::haptics {

namespace {
// At most this many touching spheres enter the projection (the 1-3 subsets of 8 are 92
// small solves); more touching at once is a cloud denser than the proxy can resolve.
constexpr std::size_t kMaxActive = 8;
}  // namespace

void ProxyParams::validate() const {
  require_positive("radius", radius);
  require_positive("stiffness", stiffness);
  require_non_negative("damping", damping);
  require_positive("force_limit", force_limit);
  require_positive("max_step", max_step);
  if (max_iterations < 1 || max_iterations > 1000) fail_argument("max_iterations", "in [1, 1000]", max_iterations);
}

HapticRenderer::HapticRenderer(const ProxyParams& params, double merge_distance) : params_(params) {
  params_.validate();
  cloud_ = std::make_shared<SphereCloud>(params_.radius, merge_distance);
  candidates_.reserve(1024);
  nearby_.reserve(1024);
  normals_.reserve(64);
}

void HapticRenderer::reset() {
  has_proxy_ = false;
  has_previous_ = false;
}

// The least-squares projection of d onto {x : n_i . x >= 0 for the active normals}: the
// optimum lies on the face spanned by some 1-3 of them (plane, crease, corner), so every
// such face's projection is tried and the nearest feasible one kept.
Eigen::Vector3d HapticRenderer::project_move(const Eigen::Vector3d& d) const {
  const std::size_t m = normals_.size();
  bool feasible = true;
  for (const auto& n : normals_) feasible = feasible && n.dot(d) >= 0.0;
  if (feasible) return d;
  const double slack = 1e-12 * d.norm();
  auto is_feasible = [&](const Eigen::Vector3d& x) {
    for (const auto& n : normals_)
      if (n.dot(x) < -slack) return false;
    return true;
  };
  Eigen::Vector3d best = Eigen::Vector3d::Zero();  // the corner: no move is always feasible
  double best_change = d.squaredNorm();
  auto consider = [&](const Eigen::Vector3d& x) {
    const double change = (x - d).squaredNorm();
    if (change < best_change && is_feasible(x)) {
      best_change = change;
      best = x;
    }
  };
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::Vector3d& a = normals_[i];
    if (a.dot(d) < 0.0) consider(d - a.dot(d) * a);  // slide on one tangent plane
    for (std::size_t j = i + 1; j < m; ++j) {
      // The crease of two planes: the move's component along a x b.
      const Eigen::Vector3d axis = a.cross(normals_[j]);
      const double s = axis.squaredNorm();
      if (s < 1e-12) continue;  // (nearly) the same plane: the single-plane case covers it
      consider(axis * (axis.dot(d) / s));
      // Three independent planes meet in the corner x = 0, considered as the default.
    }
  }
  return best;
}

HapticState HapticRenderer::update(const Eigen::Vector3d& hip, double dt) {
  require_positive("dt", dt);
  HapticState state;
  state.hip = hip;
  if (!hip.allFinite()) {
    // A glitching device: zero force, the proxy held, velocities forgotten.
    has_previous_ = false;
    state.proxy = proxy_;
    state.valid = false;
    return state;
  }
  state.valid = true;
  const double r = params_.radius;
  const double tol = 1e-7 * r;
  const double eps = 1e-9 * r;
  std::lock_guard<std::mutex> lock(cloud_->mutex_);
  const std::vector<Eigen::Vector3d>& pts = cloud_->points_;
  if (!has_proxy_) {
    proxy_ = hip;
    has_proxy_ = true;
  }
  Eigen::Vector3d p = proxy_;
  double budget = params_.max_step;
  // Where the iterates can go: no projected move lengthens the distance to the HIP, so
  // they stay in the ball of radius |HIP - proxy| around the HIP, and the path is at most
  // max_step long, so they stay within max_step of the proxy. One gather of the spheres
  // that can touch the smaller of the two balls serves all iterations.
  const double to_hip = (hip - p).norm();
  const Eigen::Vector3d centre = to_hip <= budget ? hip : p;
  const double ball = (to_hip <= budget ? to_hip : budget) + r + tol;
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(ball);
  candidates_.clear();
  cloud_->gather_locked(centre - half, centre + half, candidates_);
  nearby_.clear();
  for (std::uint32_t i : candidates_)
    if ((pts[i] - centre).squaredNorm() <= ball * ball) nearby_.push_back(pts[i]);
  int iterations = 0;
  int touching = 0;
  for (int it = 0; it <= params_.max_iterations; ++it) {
    const Eigen::Vector3d d = hip - p;
    const double reach = std::min({d.norm(), budget, r});
    normals_.clear();
    touching = 0;
    for (const Eigen::Vector3d& c : nearby_) {
      const Eigen::Vector3d off = p - c;
      const double dist = off.norm();
      if (dist < r + tol && dist > 0.0) {
        ++touching;
        if (normals_.size() < kMaxActive) normals_.push_back(off / dist);
      }
    }
    // The final pass only counts the touching spheres.
    if (it == params_.max_iterations || reach <= eps) break;
    const Eigen::Vector3d move_full = project_move(d);
    const double length = move_full.norm();
    if (length <= eps) break;  // at the constrained minimum: stay (no jitter)
    const Eigen::Vector3d move = move_full * (std::min(length, reach) / length);
    // Clip at the first sphere the segment p -> p + move enters.
    double t_hit = 1.0;
    const Eigen::Vector3d* hit = nullptr;
    const double a = move.squaredNorm();
    for (const Eigen::Vector3d& c : nearby_) {
      const Eigen::Vector3d off = p - c;
      const double b = move.dot(off);
      if (b >= 0.0) continue;  // moving away from this centre: no entry
      const double c2 = off.squaredNorm();
      // Touching spheres are in the projection, unless there were more than it takes:
      // then they stay in this test, where a move into one clips to t = 0 (no entry).
      if (c2 < (r + tol) * (r + tol) && touching <= static_cast<int>(kMaxActive)) continue;
      const double disc = b * b - a * (c2 - r * r);
      if (disc < 0.0) continue;
      const double t = (-b - std::sqrt(disc)) / a;
      if (t < t_hit) {
        t_hit = std::max(t, 0.0);
        hit = &c;
      }
    }
    p += t_hit * move;
    if (hit) {
      // Land on the surface, not a rounding error inside it.
      const Eigen::Vector3d off = p - *hit;
      const double dist = off.norm();
      if (dist < r && dist > 0.0) p = *hit + off * (r / dist);
    }
    budget -= t_hit * move.norm();
    ++iterations;
    if (budget <= eps) {
      it = params_.max_iterations - 1;  // one more pass to count the touching spheres
    }
  }
  proxy_ = p;

  Eigen::Vector3d force = params_.stiffness * (p - hip);
  if (has_previous_) {
    const Eigen::Vector3d relative_velocity = ((p - previous_proxy_) - (hip - previous_hip_)) / dt;
    force += params_.damping * relative_velocity;
  }
  const double magnitude = force.norm();
  if (!std::isfinite(magnitude)) {
    force.setZero();
  } else if (magnitude > params_.force_limit) {
    force *= params_.force_limit / magnitude;  // saturate the magnitude, keep the direction
    state.saturated = true;
  }
  previous_hip_ = hip;
  previous_proxy_ = p;
  has_previous_ = true;

  state.proxy = p;
  state.force = force;
  state.iterations = iterations;
  state.active_constraints = touching;
  state.separation = (hip - p).norm();
  return state;
}

std::vector<std::int64_t> HapticRenderer::time_updates(const Eigen::Matrix3Xd& hips, double dt, double period) {
  require_positive("dt", dt);
  require_non_negative("period", period);
  std::vector<std::int64_t> out(static_cast<std::size_t>(hips.cols()));
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  for (Eigen::Index j = 0; j < hips.cols(); ++j) {
    if (period > 0.0)
      std::this_thread::sleep_until(start + std::chrono::duration_cast<clock::duration>(
                                                std::chrono::duration<double>(period * static_cast<double>(j))));
    const auto t0 = clock::now();
    update(hips.col(j), dt);
    out[static_cast<std::size_t>(j)] = std::chrono::duration_cast<std::chrono::nanoseconds>(clock::now() - t0).count();
  }
  return out;
}

}  // namespace pretouch::haptics
