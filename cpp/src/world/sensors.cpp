#include "pretouch/world/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pretouch/common/check.hpp"

namespace pretouch::world {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Two unit vectors orthogonal to the (unit) axis, so rings can be laid out around it.
void basis(const Eigen::Vector3d& axis, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d helper = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = axis.cross(helper).normalized();
  v = axis.cross(u);
}

void require_opening(const Gripper& gripper, double opening) {
  if (!(opening >= 0.0 && opening <= gripper.params().max_opening))
    fail_argument("opening", "in [0, max_opening]", opening);
}

}  // namespace

void SeashellParams::validate() const {
  require_positive("pipe_radius", pipe_radius);
  // Capped: rays per reading grow as disk_rings x rays_per_ring (and extent_rings x
  // rays_per_ring), and a typo of 10^8 would run for hours.
  if (disk_rings < 0 || disk_rings > 64) fail_argument("disk_rings", "in [0, 64]", disk_rings);
  if (rays_per_ring < 3 || rays_per_ring > 1024)
    fail_argument("rays_per_ring", "in [3, 1024]", rays_per_ring);
  if (extent_rings < 0 || extent_rings > 64) fail_argument("extent_rings", "in [0, 64]", extent_rings);
  if (extent_rings > 0 && !(std::isfinite(extent_max_radius) && extent_max_radius > 2.0 * pipe_radius))
    fail_argument("extent_max_radius", "finite and > 2 pipe_radius", extent_max_radius);
  require_positive("extent_tolerance", extent_tolerance);
  require_positive("max_range", max_range);
  require_non_negative("back_offset", back_offset);
  require_positive("tip_inset", tip_inset);
}

SeashellGeometry seashell_geometry(const World& world, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                   const SeashellParams& p) {
  p.validate();
  if (!origin.allFinite()) throw std::invalid_argument("origin must be finite");
  if (!(direction.allFinite() && direction.norm() > 0.0)) throw std::invalid_argument("direction must be finite and non-zero");
  SeashellGeometry g;
  g.origin = origin;
  g.direction = direction.normalized();
  Eigen::Vector3d u, v;
  basis(g.direction, u, v);
  const Eigen::Vector3d start = origin - p.back_offset * g.direction;
  const double reach = p.back_offset + p.max_range;
  auto cast_at = [&](double r, double angle) {
    return world.cast(start + r * (std::cos(angle) * u + std::sin(angle) * v), g.direction, reach);
  };

  // The disk: the centre ray and rings at a k / rings. Each ring ray stands for the annulus
  // around it, so rays are weighted by ring radius (area) in the mean; the centre ray gets
  // the weight of the innermost half-annulus.
  double weight_sum = 0.0, weighted = 0.0, hit_weight = 0.0, nearest = kInf;
  RayHit nearest_hit;
  auto add = [&](const RayHit& h, double w) {
    weight_sum += w;
    if (!h.hit()) return;
    const double d = h.distance - p.back_offset;
    hit_weight += w;
    weighted += w * d;
    if (d < nearest) {
      nearest = d;
      nearest_hit = h;
    }
  };
  const double dr = p.disk_rings > 0 ? p.pipe_radius / p.disk_rings : p.pipe_radius;
  const RayHit centre = cast_at(0.0, 0.0);
  add(centre, p.disk_rings > 0 ? kPi * (dr / 2) * (dr / 2) : 1.0);
  if (centre.hit()) g.distance_center = centre.distance - p.back_offset;
  for (int k = 1; k <= p.disk_rings; ++k) {
    const double r = p.pipe_radius * k / p.disk_rings;
    // Annulus of the ring (clipped to the disk for the outermost ring) shared by its rays.
    const double r_in = r - dr / 2, r_out = std::min(r + dr / 2, p.pipe_radius);
    const double w = kPi * (r_out * r_out - r_in * r_in) / p.rays_per_ring;
    for (int j = 0; j < p.rays_per_ring; ++j) add(cast_at(r, 2.0 * kPi * j / p.rays_per_ring), w);
  }
  g.hit_fraction = hit_weight / weight_sum;
  if (hit_weight == 0.0) return g;
  g.distance_mean = weighted / hit_weight;
  g.distance_min = nearest;
  g.object = nearest_hit.object;
  g.part = nearest_hit.part;
  const Material& m = world.material(g.object, g.part);
  g.absorption = m.absorption;
  g.porosity = m.porosity;

  // The facing surface's extent: ring by ring outwards while every ray still meets the same
  // object near the disk's gap (a step or an edge ends it).
  if (g.hit_fraction < 1.0) {
    g.obstacle_radius = p.pipe_radius * std::sqrt(g.hit_fraction);
    return g;
  }
  g.obstacle_radius = p.pipe_radius;
  for (int k = 1; k <= p.extent_rings; ++k) {
    const double r = p.extent_rings == 1
                         ? p.extent_max_radius
                         : 2.0 * p.pipe_radius + (p.extent_max_radius - 2.0 * p.pipe_radius) * (k - 1) / (p.extent_rings - 1);
    for (int j = 0; j < p.rays_per_ring; ++j) {
      const RayHit h = cast_at(r, 2.0 * kPi * (j + 0.5) / p.rays_per_ring);
      if (!h.hit() || h.object != g.object ||
          std::abs(h.distance - p.back_offset - g.distance_mean) > p.extent_tolerance)
        return g;
    }
    g.obstacle_radius = r;
  }
  if (p.extent_rings > 0) g.obstacle_radius = kInf;
  return g;
}

SeashellGeometry seashell_geometry(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist,
                                   double opening, bool left, const SeashellParams& params) {
  require_opening(gripper, opening);
  if (params.mount == SeashellMount::Tip) {
    const GripperParams& gp = gripper.params();
    // The opening's disk must lie on the finger's end face.
    if (!(params.tip_inset >= params.pipe_radius && params.tip_inset <= gp.finger_thickness - params.pipe_radius))
      fail_argument("tip_inset", "in [pipe_radius, finger_thickness - pipe_radius]", params.tip_inset);
    const double side = left ? 1.0 : -1.0;
    const Eigen::Vector3d local(gp.finger_x_max, side * (0.5 * opening + params.tip_inset), 0.0);
    return seashell_geometry(world, wrist * local, wrist.linear() * Eigen::Vector3d::UnitX(), params);
  }
  const Eigen::Isometry3d tip = gripper.fingertip(wrist, opening, left);
  const Eigen::Vector3d closing = wrist.linear() * Eigen::Vector3d::UnitY();
  return seashell_geometry(world, tip.translation(), left ? Eigen::Vector3d(-closing) : closing, params);
}

void BeamParams::validate() const {
  for (double xi : x) require_finite("beam x", xi);
  require_finite("z", z);
  if (!(transparent_transmission >= 0.0 && transparent_transmission <= 1.0))
    fail_argument("transparent_transmission", "in [0, 1]", transparent_transmission);
  if (!(clear_byte >= 0.0 && clear_byte < dark_byte && dark_byte <= 255.0))
    fail_argument("clear_byte", "in [0, dark_byte) with dark_byte <= 255", clear_byte);
  if (!(broken_threshold > 4.0 * clear_byte && broken_threshold < 4.0 * dark_byte))
    fail_argument("broken_threshold", "between 4 clear_byte and 4 dark_byte", broken_threshold);
}

std::array<BeamReading, 4> ir_beams(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist,
                                    double opening, const BeamParams& p) {
  p.validate();
  require_opening(gripper, opening);
  std::array<BeamReading, 4> out;
  const Eigen::Vector3d closing = wrist.linear() * Eigen::Vector3d::UnitY();
  for (std::size_t i = 0; i < 4; ++i) {
    BeamReading& b = out[i];
    const Eigen::Vector3d emitter = wrist * Eigen::Vector3d(p.x[i], -opening / 2, p.z);
    // Walk the segment surface by surface: opaque stops the light; each transparent
    // surface passes a fraction (several parts may lie between the fingers).
    double travelled = 0.0;
    constexpr double kStep = 1e-5;  // past a surface before the next cast [m]
    for (int guard = 0; guard < 64 && travelled < opening; ++guard) {
      const RayHit h = world.cast(emitter + travelled * closing, closing, opening - travelled);
      if (!h.hit()) break;
      if (b.object == kNothing) b.object = h.object;
      ++b.surfaces;
      if (world.material(h.object, h.part).optical == Optical::Transparent) {
        b.transmission *= p.transparent_transmission;
      } else {
        b.transmission = 0.0;
        break;
      }
      travelled += h.distance + kStep;
    }
    const double level = p.clear_byte + (p.dark_byte - p.clear_byte) * (1.0 - b.transmission);
    b.byte = static_cast<int>(std::lround(level));
    b.broken = 4.0 * b.byte > p.broken_threshold;
  }
  return out;
}

void PressureParams::validate() const {
  if (elements_x < 1) fail_argument("elements_x", ">= 1", elements_x);
  if (elements_z < 1) fail_argument("elements_z", ">= 1", elements_z);
  require_positive("back_offset", back_offset);
}

PadPressure pad_pressure(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist, double opening,
                         bool left, const PressureParams& p) {
  p.validate();
  require_opening(gripper, opening);
  const GripperParams& gp = gripper.params();
  PadPressure out;
  out.elements.assign(std::size_t(p.elements_x) * std::size_t(p.elements_z), 0.0);
  const double side = left ? 1.0 : -1.0;
  const Eigen::Vector3d inward = wrist.linear() * Eigen::Vector3d(0.0, -side, 0.0);
  std::vector<double> depth(out.elements.size(), 0.0);
  double sum = 0.0;
  for (int i = 0; i < p.elements_x; ++i) {
    for (int j = 0; j < p.elements_z; ++j) {
      // Element centres tile the pad face: x over the finger, z over its height.
      const double x = gp.finger_x_min + (gp.finger_x_max - gp.finger_x_min) * (i + 0.5) / p.elements_x;
      const double z = -gp.finger_half_z + 2.0 * gp.finger_half_z * (j + 0.5) / p.elements_z;
      const Eigen::Vector3d start = wrist * Eigen::Vector3d(x, side * (opening / 2 + p.back_offset), z);
      const RayHit h = world.cast(start, inward, p.back_offset);
      if (!h.hit()) continue;
      const double d = p.back_offset - h.distance;
      const std::size_t k = std::size_t(i) * std::size_t(p.elements_z) + std::size_t(j);
      depth[k] = d;
      sum += d;
      if (d > out.penetration) {
        out.penetration = d;
        out.object = h.object;
        out.part = h.part;
      }
    }
  }
  if (out.object == kNothing) return out;
  const Material& m = world.material(out.object, out.part);
  const double force = m.stiffness * out.penetration;
  out.crushed = force >= m.crush_force;
  out.total = std::min(force, m.crush_force);
  for (std::size_t k = 0; k < depth.size(); ++k) out.elements[k] = sum > 0.0 ? out.total * depth[k] / sum : 0.0;
  return out;
}

HighPass::HighPass(double tau, double dt) {
  require_positive("tau", tau);
  require_positive("dt", dt);
  alpha_ = std::exp(-dt / tau);
}

double HighPass::step(double x) {
  if (!std::isfinite(x)) fail_argument("x", "finite", x);
  if (!started_) {
    started_ = true;
    x_prev_ = x;
    y_ = 0.0;
    return 0.0;
  }
  y_ = alpha_ * y_ + (x - x_prev_);
  x_prev_ = x;
  return y_;
}

void HighPass::reset() {
  started_ = false;
  y_ = x_prev_ = 0.0;
}

std::vector<double> HighPass::filter(const std::vector<double>& x) {
  reset();
  std::vector<double> y;
  y.reserve(x.size());
  for (double v : x) y.push_back(step(v));
  return y;
}

}  // namespace pretouch::world
