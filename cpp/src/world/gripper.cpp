#include "pretouch/world/gripper.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pretouch/common/check.hpp"

namespace pretouch::world {

void GripperParams::validate() const {
  require_positive("palm_half_y", palm_half_y);
  require_positive("palm_half_z", palm_half_z);
  if (!(palm_x_max > palm_x_min)) fail_argument("palm_x_max", "> palm_x_min", palm_x_max);
  if (!(finger_x_max > finger_x_min)) fail_argument("finger_x_max", "> finger_x_min", finger_x_max);
  require_positive("finger_thickness", finger_thickness);
  require_positive("finger_half_z", finger_half_z);
  require_positive("max_opening", max_opening);
}

void Reachability::validate() const {
  if (!shoulder.allFinite()) fail_argument("shoulder", "finite", "non-finite");
  require_non_negative("min_reach", min_reach);
  if (!(max_reach > min_reach)) fail_argument("max_reach", "> min_reach", max_reach);
  if (!(max_height > min_height)) fail_argument("max_height", "> min_height", max_height);
  if (!(max_back_angle > 0.0 && max_back_angle <= M_PI)) fail_argument("max_back_angle", "in (0, pi]", max_back_angle);
}

std::string Reachability::check(const Eigen::Isometry3d& wrist) const {
  const Eigen::Vector3d p = wrist.translation();
  const double r = (p - shoulder).norm();
  std::ostringstream s;
  if (r > max_reach) {
    s << "wrist " << r << " m from the shoulder, beyond max_reach " << max_reach;
    return s.str();
  }
  if (r < min_reach) {
    s << "wrist " << r << " m from the shoulder, inside min_reach " << min_reach;
    return s.str();
  }
  if (p.z() < min_height || p.z() > max_height) {
    s << "wrist height " << p.z() << " m outside [" << min_height << ", " << max_height << "]";
    return s.str();
  }
  Eigen::Vector3d out = p - shoulder;
  out.z() = 0.0;
  Eigen::Vector3d approach = wrist.linear().col(0);
  approach.z() = 0.0;
  // Vertical approaches (top grasps) have no horizontal direction to judge.
  if (out.norm() > 1e-6 && approach.norm() > 1e-6) {
    const double angle = std::acos(std::clamp(out.normalized().dot(approach.normalized()), -1.0, 1.0));
    if (angle > max_back_angle) {
      s << "approach points back at the robot (" << angle * 180 / M_PI << " deg from outward, limit "
        << max_back_angle * 180 / M_PI << ")";
      return s.str();
    }
  }
  return {};
}

void GraspParams::validate() const {
  require_positive("opening", opening);
  require_non_negative("pregrasp_distance", pregrasp_distance);
  require_positive("approach_step", approach_step);
  require_positive("effort", effort);
  require_non_negative("gravity", gravity);
  require_non_negative("torsion_radius", torsion_radius);
  require_positive("contact_tolerance", contact_tolerance);
  if (pad_rays_x < 1) fail_argument("pad_rays_x", ">= 1", pad_rays_x);
  if (pad_rays_z < 1) fail_argument("pad_rays_z", ">= 1", pad_rays_z);
}

const char* to_string(GraspOutcome o) {
  switch (o) {
    case GraspOutcome::Success: return "success";
    case GraspOutcome::Unreachable: return "unreachable";
    case GraspOutcome::Collision: return "collision";
    case GraspOutcome::Miss: return "miss";
    case GraspOutcome::Slip: return "slip";
    case GraspOutcome::Crushed: return "crushed";
    case GraspOutcome::LoosePart: return "loose_part";
  }
  return "?";
}

Gripper::Gripper(GripperParams params) : params_(params) { params_.validate(); }

namespace {
Obb local_box(const char* name, const Eigen::Isometry3d& wrist, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Obb b;
  b.name = name;
  b.pose = wrist * Eigen::Translation3d((lo + hi) / 2);
  b.half = (hi - lo) / 2;
  return b;
}
}  // namespace

std::vector<Obb> Gripper::boxes(const Eigen::Isometry3d& wrist, double opening) const {
  const GripperParams& g = params_;
  if (!(opening >= 0.0 && opening <= g.max_opening)) fail_argument("opening", "in [0, max_opening]", opening);
  const double in = opening / 2, out = opening / 2 + g.finger_thickness;
  return {
      local_box("palm", wrist, {g.palm_x_min, -g.palm_half_y, -g.palm_half_z}, {g.palm_x_max, g.palm_half_y, g.palm_half_z}),
      local_box("left_finger", wrist, {g.finger_x_min, in, -g.finger_half_z}, {g.finger_x_max, out, g.finger_half_z}),
      local_box("right_finger", wrist, {g.finger_x_min, -out, -g.finger_half_z}, {g.finger_x_max, -in, g.finger_half_z}),
  };
}

std::vector<std::array<std::int64_t, 3>> hand_cells(const Gripper& gripper, const Eigen::Isometry3d& wrist,
                                                    double opening, double resolution,
                                                    double pregrasp_distance) {
  require_positive("resolution", resolution);
  require_non_negative("pregrasp_distance", pregrasp_distance);
  // Beyond 1e4 m a cell index no longer says where a millimetre is (kMaxCloudCoordinate).
  const double far = wrist.translation().cwiseAbs().maxCoeff();
  if (!(far <= kMaxCloudCoordinate)) fail_argument("wrist", "within 1e4 m of the origin", far);
  if (!(pregrasp_distance <= kMaxCloudCoordinate)) fail_argument("pregrasp_distance", "at most 1e4 m", pregrasp_distance);
  const double steps_f = std::max(1.0, std::ceil(pregrasp_distance / resolution));
  // Every step tests the cells of each box's world bounds: bound the work before
  // allocating anything (a 1 um resolution would ask for petabytes).
  constexpr double kMaxCellTests = 5e7;
  // A box's world AABB half extent along axis d: row d of |R| times the half extents.
  const auto reach = [](const Obb& b, int d) {
    const Eigen::Matrix3d& r = b.pose.linear();
    return std::abs(r(d, 0)) * b.half[0] + std::abs(r(d, 1)) * b.half[1] + std::abs(r(d, 2)) * b.half[2];
  };
  double per_step = 0.0;
  for (const Obb& b : gripper.boxes(wrist, opening)) {
    double cells = 1.0;
    for (int d = 0; d < 3; ++d) cells *= std::floor(2.0 * reach(b, d) / resolution) + 2.0;
    per_step += cells;
  }
  if (!(per_step * (steps_f + 1.0) <= kMaxCellTests)) {
    std::ostringstream m;
    m << "resolution (" << resolution << " m) and pregrasp_distance (" << pregrasp_distance << " m) ask for "
      << per_step * (steps_f + 1.0) << " cell tests, more than " << kMaxCellTests
      << ": use a coarser resolution or a shorter pregrasp_distance";
    throw InputError(m.str());
  }
  const auto steps = static_cast<std::int64_t>(steps_f);
  struct Span {
    Eigen::Matrix3d r;
    Eigen::Vector3d t, half;
    std::array<std::int64_t, 3> lo, hi;
  };
  std::vector<Span> spans;
  std::array<std::int64_t, 3> all_lo{}, all_hi{};
  // np.linspace(pregrasp_distance, 0, steps + 1): i * step + start, the last exactly 0.
  const double step = (0.0 - pregrasp_distance) / static_cast<double>(steps);
  for (std::int64_t i = 0; i <= steps; ++i) {
    const double back = i == steps ? 0.0 : static_cast<double>(i) * step + pregrasp_distance;
    Eigen::Isometry3d pose = wrist;
    for (int d = 0; d < 3; ++d) pose.translation()[d] = wrist.translation()[d] - back * wrist.linear()(d, 0);
    for (const Obb& b : gripper.boxes(pose, opening)) {
      Span s{b.pose.linear(), b.pose.translation(), b.half, {}, {}};
      for (int d = 0; d < 3; ++d) {
        const double half = reach(b, d);
        s.lo[d] = static_cast<std::int64_t>(std::floor((s.t[d] - half) / resolution));
        s.hi[d] = static_cast<std::int64_t>(std::floor((s.t[d] + half) / resolution));
        all_lo[d] = spans.empty() ? s.lo[d] : std::min(all_lo[d], s.lo[d]);
        all_hi[d] = spans.empty() ? s.hi[d] : std::max(all_hi[d], s.hi[d]);
      }
      spans.push_back(s);
    }
  }
  // Each cell's flag in a dense grid over the union of the boxes' AABBs (a sweep's union
  // is small: the hand's boxes and 10 cm of approach are ~2e5 cells of 5 mm), or, for a
  // union beyond 2^26 cells, the keys sorted and deduplicated.
  const std::int64_t nx = all_hi[0] - all_lo[0] + 1, ny = all_hi[1] - all_lo[1] + 1, nz = all_hi[2] - all_lo[2] + 1;
  const bool dense = static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(nz) <= 67108864.0;
  std::vector<std::uint8_t> flag(dense ? static_cast<std::size_t>(nx * ny * nz) : 0, 0);
  std::vector<std::array<std::int64_t, 3>> keys;
  for (const Span& s : spans) {
    for (std::int64_t x = s.lo[0]; x <= s.hi[0]; ++x)
      for (std::int64_t y = s.lo[1]; y <= s.hi[1]; ++y)
        for (std::int64_t z = s.lo[2]; z <= s.hi[2]; ++z) {
          const double c[3] = {(static_cast<double>(x) + 0.5) * resolution, (static_cast<double>(y) + 0.5) * resolution,
                               (static_cast<double>(z) + 0.5) * resolution};
          const double d[3] = {c[0] - s.t[0], c[1] - s.t[1], c[2] - s.t[2]};
          bool inside = true;
          for (int j = 0; j < 3 && inside; ++j)
            inside = std::abs(d[0] * s.r(0, j) + d[1] * s.r(1, j) + d[2] * s.r(2, j)) <= s.half[j];
          if (!inside) continue;
          if (dense)
            flag[static_cast<std::size_t>(((x - all_lo[0]) * ny + (y - all_lo[1])) * nz + (z - all_lo[2]))] = 1;
          else
            keys.push_back({x, y, z});
        }
  }
  if (!dense) {
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    return keys;
  }
  for (std::int64_t x = 0; x < nx; ++x)
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t z = 0; z < nz; ++z)
        if (flag[static_cast<std::size_t>((x * ny + y) * nz + z)]) keys.push_back({x + all_lo[0], y + all_lo[1], z + all_lo[2]});
  return keys;
}

Eigen::Isometry3d Gripper::fingertip(const Eigen::Isometry3d& wrist, double opening, bool left) const {
  if (!(opening >= 0.0 && opening <= params_.max_opening)) fail_argument("opening", "in [0, max_opening]", opening);
  return wrist * Eigen::Translation3d(params_.fingertip_x, left ? opening / 2 : -opening / 2, 0.0);
}

namespace {
// The separating-axis test with the triangle already in the box's frame (the box is
// [-h, h] there): the inverse pose is computed once per box, not once per triangle.
bool local_box_overlaps_triangle(const Eigen::Vector3d& h, const Eigen::Vector3d (&v)[3]) {
  // Akenine-Moller's 13 axes: the 3 box faces, the triangle's plane, the 9 edge crosses.
  auto separated = [&](const Eigen::Vector3d& axis) {
    if (axis.squaredNorm() < 1e-24) return false;  // degenerate axis: not a separator
    const double p0 = v[0].dot(axis), p1 = v[1].dot(axis), p2 = v[2].dot(axis);
    const double r = h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  const Eigen::Vector3d e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  for (int i = 0; i < 3; ++i)
    if (separated(Eigen::Vector3d::Unit(i))) return false;
  if (separated(e[0].cross(e[1]))) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (separated(Eigen::Vector3d::Unit(i).cross(e[j]))) return false;
  return true;
}
}  // namespace

bool box_overlaps_triangle(const Obb& box, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c) {
  const Eigen::Isometry3d inv = box.pose.inverse();
  const Eigen::Vector3d v[3] = {inv * a, inv * b, inv * c};
  return local_box_overlaps_triangle(box.half, v);
}

bool point_in_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& point) {
  // Count crossings of a ray in a fixed, generic direction (not axis-aligned, so it does
  // not run along the edges of boxes); odd means inside.
  const Eigen::Vector3d dir = Eigen::Vector3d(0.5773, 0.5774, 0.5772).normalized();
  int crossings = 0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const Eigen::Vector3d a = mesh.vertex(mesh.triangles[3 * t]);
    const Eigen::Vector3d e1 = mesh.vertex(mesh.triangles[3 * t + 1]) - a;
    const Eigen::Vector3d e2 = mesh.vertex(mesh.triangles[3 * t + 2]) - a;
    const Eigen::Vector3d pv = dir.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-15) continue;
    const Eigen::Vector3d tv = point - a;
    const double u = tv.dot(pv) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double w = dir.dot(qv) / det;
    if (w < 0.0 || u + w > 1.0) continue;
    if (e2.dot(qv) / det > 0.0) ++crossings;
  }
  return crossings % 2 == 1;
}

namespace {
// `bounds` are m.bounds(), computed once per collision query rather than once per box.
bool box_hits_mesh(const Obb& box, const TriangleMesh& m,
                   const std::pair<Eigen::Vector3d, Eigen::Vector3d>& bounds) {
  // Cheap rejection on the box's world AABB against the mesh's bounds first.
  const Eigen::Matrix3d absr = box.pose.linear().cwiseAbs();
  const Eigen::Vector3d ext = absr * box.half, c = box.pose.translation();
  const auto& [lo, hi] = bounds;
  if (((c + ext).array() < lo.array()).any() || ((c - ext).array() > hi.array()).any()) return false;
  // A triangle whose world bounds miss the box's world bounds cannot touch the box, so
  // most triangles skip the 13-axis test. The slack keeps this rejection conservative
  // against rounding: it never rejects a triangle the exact test would accept, so the
  // answer is the full test's.
  constexpr double kSlack = 1e-9;  // [m]
  const Eigen::Array3d blo = (c - ext).array() - kSlack, bhi = (c + ext).array() + kSlack;
  const Eigen::Isometry3d inv = box.pose.inverse();
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const Eigen::Vector3d a = m.vertex(m.triangles[3 * t]), b = m.vertex(m.triangles[3 * t + 1]),
                          d = m.vertex(m.triangles[3 * t + 2]);
    const Eigen::Array3d tlo = a.array().min(b.array()).min(d.array());
    const Eigen::Array3d thi = a.array().max(b.array()).max(d.array());
    if ((tlo > bhi).any() || (thi < blo).any()) continue;
    const Eigen::Vector3d v[3] = {inv * a, inv * b, inv * d};
    if (local_box_overlaps_triangle(box.half, v)) return true;
  }
  // No face crosses the box: the box may still sit wholly inside the solid.
  return point_in_mesh(m, c);
}
}  // namespace

Collision find_collision(const World& world, const std::vector<Obb>& boxes) {
  // The meshes in the order they are tested (the table, then every object's parts), each
  // with its bounds, gathered once for all boxes.
  struct Target {
    int object, part;
    const TriangleMesh* mesh;
    std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds;
  };
  std::vector<Target> targets;
  auto add = [&](int o, int p) {
    const TriangleMesh& m = world.world_mesh(o, p);
    targets.push_back({o, p, &m, m.bounds()});
  };
  add(kTable, 0);
  for (int o = 0; o < static_cast<int>(world.objects().size()); ++o)
    for (int p = 0; p < static_cast<int>(world.object(o).parts.size()); ++p) add(o, p);
  Collision out;
  for (const Obb& box : boxes)
    for (const Target& t : targets)
      if (box_hits_mesh(box, *t.mesh, t.bounds)) {
        out = {true, box.name, t.object, t.part};
        return out;
      }
  return out;
}

namespace {
std::string name_of(const World& w, int object) {
  if (object == kTable) return "the table";
  if (object == kNothing) return "nothing";
  return "object " + std::to_string(object) + " '" + w.object(object).name + "'";
}

struct Contact {
  bool found = false;
  int object = kNothing, part = -1;
  double distance = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
};

// Rays from one pad's face along the closing direction; the contact is the patch of rays
// within `tol` of the nearest hit.
Contact pad_contact(const World& world, const GripperParams& g, const GraspParams& gp,
                    const Eigen::Isometry3d& wrist, bool left) {
  const double y = left ? gp.opening / 2 : -gp.opening / 2;
  const Eigen::Vector3d dir = wrist.linear() * Eigen::Vector3d(0, left ? -1.0 : 1.0, 0);
  std::vector<RayHit> hits;
  const double margin = 1e-4;  // keep rays off the pad's edges
  for (int i = 0; i < gp.pad_rays_x; ++i)
    for (int j = 0; j < gp.pad_rays_z; ++j) {
      const double fx = gp.pad_rays_x == 1 ? 0.5 : double(i) / (gp.pad_rays_x - 1);
      const double fz = gp.pad_rays_z == 1 ? 0.5 : double(j) / (gp.pad_rays_z - 1);
      const double x = g.finger_x_min + margin + fx * (g.finger_x_max - g.finger_x_min - 2 * margin);
      const double z = -g.finger_half_z + margin + fz * (2 * g.finger_half_z - 2 * margin);
      RayHit h = world.cast(wrist * Eigen::Vector3d(x, y, z), dir, gp.opening);
      if (h.hit()) hits.push_back(h);
    }
  Contact c;
  if (hits.empty()) return c;
  const auto first = std::min_element(hits.begin(), hits.end(),
                                      [](const RayHit& a, const RayHit& b) { return a.distance < b.distance; });
  c.found = true;
  c.object = first->object;
  c.part = first->part;
  c.distance = first->distance;
  int n = 0;
  for (const RayHit& h : hits)
    if (h.distance <= c.distance + gp.contact_tolerance && h.object == c.object) {
      c.point += h.point;
      c.normal += h.normal;
      ++n;
    }
  c.point /= n;
  c.normal.normalize();
  return c;
}
}  // namespace

GraspResult execute_grasp(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist,
                          int target, const GraspParams& gp, const Reachability& reach) {
  gp.validate();
  reach.validate();
  if (!wrist.matrix().allFinite()) fail_argument("wrist", "finite", "non-finite");
  world.object(target);  // validates the index
  if (gp.opening > gripper.params().max_opening) fail_argument("opening", "<= max_opening", gp.opening);
  GraspResult r;
  std::ostringstream s;
  const Eigen::Vector3d approach = wrist.linear().col(0);
  const Eigen::Isometry3d pregrasp = Eigen::Translation3d(-gp.pregrasp_distance * approach) * wrist;

  // 1. reach
  for (const Eigen::Isometry3d* pose : {&pregrasp, &wrist}) {
    const std::string why = reach.check(*pose);
    if (!why.empty()) {
      r.outcome = GraspOutcome::Unreachable;
      r.reason = (pose == &wrist ? "grasp pose: " : "pregrasp pose: ") + why;
      return r;
    }
  }
  // 2. approach sweep, pregrasp -> grasp, the last step exactly at the grasp pose
  const int steps = std::max(1, int(std::ceil(gp.pregrasp_distance / gp.approach_step)));
  for (int k = 0; k <= steps; ++k) {
    const double back = gp.pregrasp_distance * (1.0 - double(k) / steps);
    const Eigen::Isometry3d pose = Eigen::Translation3d(-back * approach) * wrist;
    const Collision c = find_collision(world, gripper.boxes(pose, gp.opening));
    if (c.hit) {
      r.outcome = GraspOutcome::Collision;
      r.collision = c;
      r.collision_distance = back;
      r.object = c.object;
      s << c.box << " hits " << name_of(world, c.object) << " " << back << " m before the grasp pose";
      r.reason = s.str();
      return r;
    }
  }
  // 3. close
  const Contact cl = pad_contact(world, gripper.params(), gp, wrist, true);
  const Contact cr = pad_contact(world, gripper.params(), gp, wrist, false);
  const auto label = [&](const Contact& c, std::string& name, int& index) {
    if (!c.found) return;
    index = c.part;
    name = c.object == kTable ? "table" : world.object(c.object).parts[static_cast<std::size_t>(c.part)].name;
  };
  label(cl, r.part_left, r.part_index_left);
  label(cr, r.part_right, r.part_index_right);
  if (!cl.found || !cr.found) {
    r.outcome = GraspOutcome::Miss;
    r.reason = "nothing between the pads";
    return r;
  }
  if (cl.object != target || cr.object != target) {
    r.outcome = GraspOutcome::Miss;
    r.object = cl.object != target ? cl.object : cr.object;
    r.reason = "the pads close on " + name_of(world, cl.object) + " and " + name_of(world, cr.object) +
               ", not on the target " + name_of(world, target);
    return r;
  }
  r.object = target;
  r.width = gp.opening - cl.distance - cr.distance;
  r.contact_left = cl.point;
  r.contact_right = cr.point;
  r.normal_left = cl.normal;
  r.normal_right = cr.normal;
  const Material& ml = world.material(target, cl.part);
  const Material& mr = world.material(target, cr.part);
  r.friction = std::min(ml.friction, mr.friction);
  r.normal_force = gp.effort;
  r.squeeze = gp.effort / ml.stiffness + gp.effort / mr.stiffness;
  // 4. loose part: lifting a part that only rests on (or slides in) the body lifts that
  //    part alone, whatever the friction would hold, so this comes before the cone and
  //    lift tests.
  const Object& held = world.object(target);
  const bool loose_l = !held.parts[static_cast<std::size_t>(cl.part)].fixed;
  const bool loose_r = !held.parts[static_cast<std::size_t>(cr.part)].fixed;
  if (loose_l || loose_r) {
    r.outcome = GraspOutcome::LoosePart;
    if (loose_l && loose_r && cl.part == cr.part)
      s << "both pads hold '" << r.part_left << "', which is not fixed to the body: it comes away";
    else if (loose_l && loose_r)
      s << "the left pad holds '" << r.part_left << "' and the right pad '" << r.part_right
        << "', neither fixed to the body: they come away";
    else
      s << "the " << (loose_l ? "left" : "right") << " pad holds '" << (loose_l ? r.part_left : r.part_right)
        << "', which is not fixed to the body: it comes away";
    r.reason = s.str();
    return r;
  }
  // 5. friction cone: the force each pad can push along the contact line must lie in the
  //    cone about the inward normal (-n) at that contact.
  const Eigen::Vector3d line = cr.point - cl.point;  // left pad pushes the object along +line
  const double len = line.norm();
  const Eigen::Vector3d u = len > 1e-9 ? Eigen::Vector3d(line / len) : Eigen::Vector3d(wrist.linear() * Eigen::Vector3d(0, -1, 0));
  r.cone_angle_left = std::acos(std::clamp((-cl.normal).dot(u), -1.0, 1.0));
  r.cone_angle_right = std::acos(std::clamp((-cr.normal).dot(-u), -1.0, 1.0));
  const double half_angle = std::atan(r.friction);
  if (r.cone_angle_left > half_angle || r.cone_angle_right > half_angle) {
    r.outcome = GraspOutcome::Slip;
    s << "contacts outside the friction cone (mu " << r.friction << ", half-angle " << half_angle * 180 / M_PI
      << " deg): left " << r.cone_angle_left * 180 / M_PI << " deg, right " << r.cone_angle_right * 180 / M_PI << " deg";
    r.reason = s.str();
    return r;
  }
  // 6. squeeze
  const double crush = std::min(ml.crush_force, mr.crush_force);
  if (gp.effort > crush) {
    r.outcome = GraspOutcome::Crushed;
    s << "effort " << gp.effort << " N exceeds the crush force " << crush << " N";
    r.reason = s.str();
    return r;
  }
  // 7. lift
  const double weight = world.object(target).mass * gp.gravity;
  const double hold = 2.0 * r.friction * gp.effort;
  if (hold < weight) {
    r.outcome = GraspOutcome::Slip;
    s << "weight " << weight << " N exceeds the friction hold 2 mu F = " << hold << " N";
    r.reason = s.str();
    return r;
  }
  const Eigen::Vector3d arm = world.center_of_mass(target) - 0.5 * (cl.point + cr.point);
  const double torque = std::abs(u.dot(arm.cross(Eigen::Vector3d(0, 0, -weight))));
  const double torque_hold = 2.0 * r.friction * gp.effort * gp.torsion_radius;
  if (torque > torque_hold) {
    r.outcome = GraspOutcome::Slip;
    s << "the object turns about the contact axis: gravity torque " << torque << " N m > torsional hold "
      << torque_hold << " N m";
    r.reason = s.str();
    return r;
  }
  r.outcome = GraspOutcome::Success;
  s << "held: width " << r.width << " m, cone angles " << r.cone_angle_left * 180 / M_PI << " / "
    << r.cone_angle_right * 180 / M_PI << " deg";
  r.reason = s.str();
  return r;
}

}  // namespace pretouch::world
