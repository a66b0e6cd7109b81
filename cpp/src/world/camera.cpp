#include "pretouch/world/camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "pretouch/common/check.hpp"

namespace pretouch::world {

void CameraParams::validate() const {
  if (width < 1 || width > 8192) fail_argument("width", "in [1, 8192]", width);
  if (height < 1 || height > 8192) fail_argument("height", "in [1, 8192]", height);
  require_positive("fx", fx);
  require_positive("fy", fy);
  require_finite("cx", cx);
  require_finite("cy", cy);
  require_positive("min_range", min_range);
  if (!(std::isfinite(max_range) && max_range > min_range)) fail_argument("max_range", "finite and > min_range", max_range);
  require_non_negative("noise_k", noise_k);
  require_non_negative("disparity_step", disparity_step);
  require_non_negative("baseline", baseline);
  if (!(grazing_angle > 0.0 && grazing_angle <= M_PI / 2)) fail_argument("grazing_angle", "in (0, pi/2]", grazing_angle);
}

std::size_t DepthFrame::valid_count() const {
  std::size_t n = 0;
  for (PixelStatus s : status) n += s == PixelStatus::Valid;
  return n;
}

DepthCamera::DepthCamera(CameraParams params) : params_(params) {
  params_.validate();
  rays_.resize(3 * std::size_t(params_.width) * std::size_t(params_.height));
  std::size_t i = 0;
  for (int v = 0; v < params_.height; ++v)
    for (int u = 0; u < params_.width; ++u) {
      rays_[i++] = float((u - params_.cx) / params_.fx);
      rays_[i++] = float((v - params_.cy) / params_.fy);
      rays_[i++] = 1.0f;
    }
}

namespace {
// splitmix64: a counter-based generator, so pixel i's noise depends on (seed, i) only and
// not on the order pixels are visited in.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double standard_normal(std::uint64_t seed, std::uint64_t index) {
  const std::uint64_t a = splitmix64(seed ^ splitmix64(2 * index));
  const std::uint64_t b = splitmix64(seed ^ splitmix64(2 * index + 1));
  const double u1 = (double(a >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
  const double u2 = double(b >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}
}  // namespace

namespace {
struct Scratch {
  std::vector<float> dirs, targets;
  std::vector<RawHit> hits;
  std::vector<std::uint32_t> lit;
  std::vector<std::uint8_t> blocked;
};
}  // namespace

DepthFrame DepthCamera::capture(const World& world, const Eigen::Isometry3d& pose, std::uint64_t seed) const {
  if (!pose.matrix().allFinite()) fail_argument("pose", "finite", "non-finite");
  const Eigen::Matrix3d r = pose.linear();
  if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || r.determinant() < 0)
    fail_argument("pose", "a rigid transform (rotation part orthonormal, det +1)", "other");
  require_coordinate("pose (the camera's eye)", pose.translation());
  // The whole frame is one query: the world must not change between its ray batches.
  const ReadScope scope = world.read_scope();
  const CameraParams& p = params_;
  const std::size_t n = std::size_t(p.width) * std::size_t(p.height);
  DepthFrame f;
  f.width = p.width;
  f.height = p.height;
  f.points.assign(3 * n, std::numeric_limits<double>::quiet_NaN());
  f.status.assign(n, PixelStatus::NoSurface);
  f.labels.assign(n, kNothing);

  // The frame's scratch (ray directions, hits, the shadow test's batch: ~15 MB at
  // 640 x 480) is kept per thread from one capture to the next (held while the thread
  // lives): faulting in fresh pages cost more than a third of a capture. Every element
  // read is written first, so the frame is the one fresh buffers give.
  thread_local Scratch scratch;
  // World-frame rays. Rotation keeps length, and each camera ray has z = 1, so the hit
  // distance t along the ray equals the depth z in the camera frame.
  std::vector<float>& dirs = scratch.dirs;
  dirs.resize(3 * n);
  const Eigen::Matrix3f rf = r.cast<float>();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f d = rf * Eigen::Map<const Eigen::Vector3f>(&rays_[3 * i]);
    dirs[3 * i] = d.x();
    dirs[3 * i + 1] = d.y();
    dirs[3 * i + 2] = d.z();
  }
  const Eigen::Vector3d eye = pose.translation();
  const float origin[3] = {float(eye.x()), float(eye.y()), float(eye.z())};
  std::vector<RawHit>& hits = scratch.hits;
  hits.resize(n);
  // Cast a little past max_range: noise may bring a slightly farther surface inside.
  world.cast_batch(origin, dirs.data(), n, float(p.max_range * 1.1), hits.data(), true);

  const Eigen::Vector3d projector = pose * Eigen::Vector3d(-p.baseline, 0.0, 0.0);
  const float proj[3] = {float(projector.x()), float(projector.y()), float(projector.z())};
  const double cos_grazing = std::cos(p.grazing_angle);
  // Pass 1: classify by material and angle; collect the pixels still standing for the
  // projector's shadow test, done in one batch.
  std::vector<std::uint32_t>& lit = scratch.lit;
  std::vector<float>& targets = scratch.targets;
  lit.clear();
  targets.clear();
  lit.reserve(n);
  targets.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const RawHit& h = hits[i];
    if (!std::isfinite(h.t)) continue;
    const auto [obj, part] = world.part_of_geometry(h.geometry);
    f.labels[i] = obj;
    const Material& m = world.material(obj, part);
    if (m.optical == Optical::Transparent) {
      f.status[i] = PixelStatus::Transparent;
      continue;
    }
    const Eigen::Vector3d d(dirs[3 * i], dirs[3 * i + 1], dirs[3 * i + 2]);
    const Eigen::Vector3d ng(h.nx, h.ny, h.nz);
    const double cos_inc = std::abs(d.dot(ng)) / (d.norm() * ng.norm());
    if (cos_inc < cos_grazing) {
      f.status[i] = PixelStatus::Grazing;
      continue;
    }
    if (m.optical == Optical::Specular) {
      const double inc = std::acos(std::min(1.0, cos_inc));
      if (inc < m.mirror_angle || inc > m.specular_grazing_angle) {
        f.status[i] = PixelStatus::Specular;
        continue;
      }
    }
    f.status[i] = PixelStatus::Valid;
    if (p.baseline > 0.0) {
      // Pull the target 1 mm toward the projector so the surface itself never counts as
      // the blocker.
      const Eigen::Vector3d hit = eye + double(h.t) * d;
      const Eigen::Vector3d target = hit + 1e-3 * (projector - hit).normalized();
      lit.push_back(std::uint32_t(i));
      targets.push_back(float(target.x()));
      targets.push_back(float(target.y()));
      targets.push_back(float(target.z()));
    }
  }
  if (!lit.empty()) {
    std::vector<std::uint8_t>& blocked = scratch.blocked;
    blocked.assign(lit.size(), 0);
    world.occluded_batch(proj, targets.data(), lit.size(), blocked.data());
    for (std::size_t k = 0; k < lit.size(); ++k)
      if (blocked[k]) f.status[lit[k]] = PixelStatus::Shadow;
  }
  // Pass 2: noise, quantization and the range gate on what the projector lit.
  const double fb = p.fx * p.baseline;
  for (std::size_t i = 0; i < n; ++i) {
    if (f.status[i] != PixelStatus::Valid) continue;
    double z = double(hits[i].t);
    if (p.noise_k > 0.0) z += p.noise_k * z * z * standard_normal(seed, i);
    if (p.disparity_step > 0.0 && fb > 0.0 && z > 0.0) {
      const double disparity = std::round(fb / z / p.disparity_step) * p.disparity_step;
      z = disparity > 0.0 ? fb / disparity : std::numeric_limits<double>::infinity();
    }
    if (!(z >= p.min_range && z <= p.max_range)) {
      f.status[i] = PixelStatus::OutOfRange;
      continue;
    }
    f.points[3 * i] = double(rays_[3 * i]) * z;
    f.points[3 * i + 1] = double(rays_[3 * i + 1]) * z;
    f.points[3 * i + 2] = z;
  }
  return f;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  require_coordinate("eye", eye);
  require_coordinate("target", target);
  if (!(up.allFinite() && up.norm() > 0.0)) fail_argument("up", "finite and non-zero", up.norm());
  const Eigen::Vector3d fwd = target - eye;
  if (!(fwd.norm() > 1e-9)) fail_argument("target", "different from eye", fwd.norm());
  const Eigen::Vector3d z = fwd.normalized();
  Eigen::Vector3d x = z.cross(up.normalized());  // image right = forward x up (y down in image)
  if (!(x.norm() > 1e-6)) {
    // Looking along `up` (a camera straight down at the table): any image "up" is as
    // good as another, so take world +x (the robot's forward), or +y if the view is
    // along x. See docs/decisions.md.
    const Eigen::Vector3d fallback =
        std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    x = z.cross(fallback);
  }
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

}  // namespace pretouch::world
