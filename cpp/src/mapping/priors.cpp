// The occlusion and transparency priors of thesis 5.3.2-5.3.3 (eqs. 5.1-5.2) on the map.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "guard.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/mapping/occupancy_map.hpp"
#include "scan_integrator.hpp"

namespace pretouch::mapping {
namespace {

using Clock = std::chrono::steady_clock;
using octomap::OcTreeKey;
using octomap::point3d;

std::uint64_t pack(const OcTreeKey& k) {
  return std::uint64_t(k[0]) | (std::uint64_t(k[1]) << 16) | (std::uint64_t(k[2]) << 32);
}

struct UnitPlane {
  double n[3];
  double d;
  double signed_distance(const point3d& p) const { return n[0] * p.x() + n[1] * p.y() + n[2] * p.z() + d; }
};

UnitPlane unit_plane(const Plane& t, const Point3& origin) {
  for (double v : {t.a, t.b, t.c, t.d})
    if (!std::isfinite(v)) fail_argument("table", "finite coefficients (a, b, c, d)", v);
  const double norm = std::sqrt(t.a * t.a + t.b * t.b + t.c * t.c);
  if (!(norm > 0.0)) fail_argument("table", "a plane with a non-zero normal (a, b, c)", norm);
  UnitPlane u{{t.a / norm, t.b / norm, t.c / norm}, t.d / norm};
  const double s = u.n[0] * origin.x + u.n[1] * origin.y + u.n[2] * origin.z + u.d;
  if (!(s > 0.0))
    fail_argument("table", "a plane whose normal points toward the camera (origin's signed distance > 0, m)", s);
  return u;
}

struct Source {
  OcTreeKey key;
  point3d point;   // the first object point in the cell
  double p0 = 0.0; // the cell's occupancy
};

class PriorContext {
 public:
  PriorContext(octomap::OcTree& tree, const MapParams& params, const std::unordered_set<std::uint64_t>& prior_cells)
      : tree_(tree), params_(params), prior_cells_(prior_cells) {}

  bool in_range(const Point3& p) const {
    const double r = 32768.0 * tree_.getResolution();
    return std::fabs(p.x) < r && std::fabs(p.y) < r && std::fabs(p.z) < r;
  }
  void require_origin(const Point3& origin) const {
    if (!(std::isfinite(origin.x) && std::isfinite(origin.y) && std::isfinite(origin.z)) || !in_range(origin))
      fail_argument("origin", "finite and within OctoMap's key range", "a point outside it");
  }
  void require_points(const char* name, const std::vector<Point3>& pts) const {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Point3& p = pts[i];
      if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
        fail_argument(name, "finite", "a NaN or inf in row " + std::to_string(i));
      if (!in_range(p))
        fail_argument(name, "within OctoMap's key range", "a coordinate outside it in row " + std::to_string(i));
    }
  }

  bool occupied(double p) const {
    return p > params_.occupancy_threshold || (params_.threshold_inclusive && p == params_.occupancy_threshold);
  }

  // Distinct occupied cells holding object points.
  std::vector<Source> sources(const std::vector<Point3>& object_points) const {
    std::vector<Source> out;
    std::unordered_set<std::uint64_t> seen;
    for (const Point3& q : object_points) {
      const point3d p(float(q.x), float(q.y), float(q.z));
      const OcTreeKey k = tree_.coordToKey(p);
      if (!seen.insert(pack(k)).second) continue;
      const octomap::OcTreeNode* node = tree_.search(k);
      if (!node || !occupied(node->getOccupancy())) continue;
      out.push_back({k, p, node->getOccupancy()});
    }
    return out;
  }

  // One prior value p for cell k, n voxel steps and x metres from its source.
  void offer(const OcTreeKey& k, double p) {
    if (params_.prior_formula == PriorFormula::kSet) {
      const std::uint64_t key = pack(k);
      const bool eligible = !tree_.search(k) || prior_cells_.count(key);
      if (!eligible) return;
      auto it = best_.find(key);
      if (it == best_.end()) best_.emplace(key, std::make_pair(k, p));
      else if (p > it->second.second) it->second.second = p;
    } else {
      adds_.push_back({k, p});
    }
  }

  double prior(double p0, double lambda, const OcTreeKey& source, const OcTreeKey& cell, int steps) const {
    double x;
    if (params_.prior_formula == PriorFormula::kSet) {
      const point3d a = tree_.keyToCoord(source), b = tree_.keyToCoord(cell);
      x = double((b - a).norm());
    } else {
      x = steps * tree_.getResolution();
    }
    return p0 * std::exp(-lambda * x);
  }

  // Writes the collected priors (lazily, then one inner update); returns cells changed.
  std::size_t apply(std::unordered_set<std::uint64_t>& prior_cells, bool transparency_rule) {
    std::unordered_set<std::uint64_t> changed;
    auto logodds = [](double p) { return float(std::log(p / (1.0 - p))); };
    if (params_.prior_formula == PriorFormula::kSet) {
      for (const auto& [key, kp] : best_) {
        const octomap::OcTreeNode* node = tree_.search(kp.first);
        // A cell an earlier prior set keeps the larger of the two.
        if (node && node->getOccupancy() >= kp.second) continue;
        tree_.setNodeValue(kp.first, logodds(kp.second), true);
        prior_cells.insert(key);
        changed.insert(key);
      }
    } else {
      for (const auto& [k, p] : adds_) {
        if (transparency_rule) {
          // Deployed rule: the transparency prior only goes to cells not believed occupied.
          const octomap::OcTreeNode* node = tree_.search(k);
          if (node && node->getLogOdds() > 0.0f) continue;
        }
        tree_.updateNode(k, logodds(p), true);
        changed.insert(pack(k));
      }
    }
    if (!changed.empty()) tree_.updateInnerOccupancy();
    return changed.size();
  }

  octomap::OcTree& tree() { return tree_; }

 private:
  octomap::OcTree& tree_;
  const MapParams& params_;
  const std::unordered_set<std::uint64_t>& prior_cells_;
  std::unordered_map<std::uint64_t, std::pair<OcTreeKey, double>> best_;
  std::vector<std::pair<OcTreeKey, double>> adds_;
};

// Walks the cells after `start`'s along `dir` (unit) up to `length` [m], calling
// visit(key, steps) -> bool (false stops); steps counts cells from the start cell.
template <typename Visit>
void walk(const octomap::OcTree& tree, const point3d& start, const point3d& dir, double length, Visit&& visit) {
  const point3d end = start + dir * float(length);
  int steps = 0;
  const OcTreeKey first = tree.coordToKey(start);
  detail::for_each_ray_key(tree, start, end, [&](const OcTreeKey& k) {
    if (k == first) return true;
    return visit(k, ++steps);
  });
}

}  // namespace

PriorStats OccupancyMap::apply_occlusion_prior(const Point3& origin, const Plane& table,
                                               const std::vector<Point3>& object_points) {
  WriteGuard guard(*this);
  const auto start = Clock::now();
  PriorContext ctx(*tree_, params_, prior_cells_);
  ctx.require_origin(origin);
  const UnitPlane plane = unit_plane(table, origin);
  ctx.require_points("object_points", object_points);
  const double res = tree_->getResolution();
  const double limit = 32768.0 * res * 0.999;
  PriorStats stats;
  const point3d o(float(origin.x), float(origin.y), float(origin.z));
  for (const Source& s : ctx.sources(object_points)) {
    point3d dir = s.point - o;
    if (dir.norm() == 0.0) continue;
    dir.normalize();
    // Stop at the table: the cells within half a voxel of the plane are the table's own.
    double length = params_.occlusion_max_length;
    const double along = plane.n[0] * dir.x() + plane.n[1] * dir.y() + plane.n[2] * dir.z();
    if (along < 0.0) length = std::min(length, plane.signed_distance(s.point) / -along);
    const point3d end = s.point + dir * float(length);
    if (std::fabs(end.x()) > limit || std::fabs(end.y()) > limit || std::fabs(end.z()) > limit) continue;
    ++stats.sources;
    ++stats.rays;
    walk(*tree_, s.point, dir, length, [&](const OcTreeKey& k, int n) {
      if (plane.signed_distance(tree_->keyToCoord(k)) < 0.5 * res) return false;
      ctx.offer(k, ctx.prior(s.p0, params_.lambda_occ, s.key, k, n));
      return true;
    });
  }
  stats.cells = ctx.apply(prior_cells_, false);
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return stats;
}

PriorStats OccupancyMap::apply_transparency_prior(const Point3& origin, const Plane& table,
                                                  const std::vector<Point3>& object_points,
                                                  const std::vector<Point3>& shadow_points) {
  WriteGuard guard(*this);
  const auto start = Clock::now();
  PriorContext ctx(*tree_, params_, prior_cells_);
  ctx.require_origin(origin);
  const UnitPlane plane = unit_plane(table, origin);
  ctx.require_points("object_points", object_points);
  ctx.require_points("shadow_points", shadow_points);
  const double res = tree_->getResolution();
  const double reach = params_.transparency_max_length;
  PriorStats stats;
  const std::vector<Source> sources = ctx.sources(object_points);
  if (sources.empty() || shadow_points.empty()) {
    stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return stats;
  }
  // Only shadow-ray cells that an up/down ray can reach matter: the sources' box grown by
  // the rays' length bounds them, and keeps the key set small.
  int lo[3], hi[3];
  for (int d = 0; d < 3; ++d) lo[d] = hi[d] = sources[0].key[d];
  for (const Source& s : sources)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], int(s.key[d]));
      hi[d] = std::max(hi[d], int(s.key[d]));
    }
  const int grow = int(std::ceil(reach / res)) + 1;
  for (int d = 0; d < 3; ++d) {
    lo[d] -= grow;
    hi[d] += grow;
  }
  auto inside = [&](const OcTreeKey& k) {
    return k[0] >= lo[0] && k[0] <= hi[0] && k[1] >= lo[1] && k[1] <= hi[1] && k[2] >= lo[2] && k[2] <= hi[2];
  };
  std::unordered_set<std::uint64_t> shadow_cells;
  const point3d o(float(origin.x), float(origin.y), float(origin.z));
  // World corners of the key box, for clipping each shadow ray before walking it.
  double box_lo[3], box_hi[3];
  for (int d = 0; d < 3; ++d) {
    box_lo[d] = tree_->keyToCoord(octomap::key_type(std::max(lo[d], 0))) - 0.5 * res;
    box_hi[d] = tree_->keyToCoord(octomap::key_type(std::min(hi[d], 65535))) + 0.5 * res;
  }
  for (const Point3& q : shadow_points) {
    const point3d p(float(q.x), float(q.y), float(q.z));
    ++stats.rays;
    // Slab clipping of o -> p to the box: only that stretch can hold cells that matter.
    double t0 = 0.0, t1 = 1.0;
    for (int d = 0; d < 3 && t0 <= t1; ++d) {
      const double a = o(d), b = p(d) - o(d);
      if (b == 0.0) {
        if (a < box_lo[d] || a > box_hi[d]) t1 = -1.0;
        continue;
      }
      double ta = (box_lo[d] - a) / b, tb = (box_hi[d] - a) / b;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 > t1) continue;
    const point3d entry = o + (p - o) * float(std::max(0.0, t0 - 1e-6));
    detail::for_each_ray_key(*tree_, entry, p, [&](const OcTreeKey& k) {
      if (inside(k)) shadow_cells.insert(pack(k));
      return true;
    });
    const OcTreeKey end = tree_->coordToKey(p);
    if (inside(end)) shadow_cells.insert(pack(end));
  }
  const point3d up(float(plane.n[0]), float(plane.n[1]), float(plane.n[2]));
  for (const Source& s : sources) {
    ++stats.sources;
    const point3d centre = tree_->keyToCoord(s.key);
    for (const point3d& dir : {up, -up}) {
      ++stats.rays;
      walk(*tree_, centre, dir, reach, [&](const OcTreeKey& k, int n) {
        if (plane.signed_distance(tree_->keyToCoord(k)) < 0.5 * res) return false;  // the table
        if (shadow_cells.count(pack(k))) ctx.offer(k, ctx.prior(s.p0, params_.lambda_trans, s.key, k, n));
        return true;
      });
    }
  }
  stats.cells = ctx.apply(prior_cells_, true);
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return stats;
}

}  // namespace pretouch::mapping
