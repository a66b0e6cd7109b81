// The pretouch inverse sensor model of thesis 5.4.3: cells within the seashell sensor's
// range along the pipe axis; optionally the deployed code's spreading of the end cell.
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "guard.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/mapping/occupancy_map.hpp"
#include "scan_integrator.hpp"

namespace pretouch::mapping {
namespace {

std::string in_row(const std::string& value, std::size_t i) { return value + " in row " + std::to_string(i); }

// The deployed code's 50 spreading directions: alpha about z, beta the polar angle from +z,
// both in 0.6 rad steps (alpha 0..5.4, beta 0..2.4). Kept as written there, so the ten
// beta = 0 rays coincide (the +z column gets ten times the spread) and no ray points within
// 0.74 rad of -z.
std::vector<octomap::point3d> spread_directions() {
  std::vector<octomap::point3d> dirs;
  for (int ia = 0; ia < 10; ++ia)
    for (int ib = 0; ib < 5; ++ib) {
      const double a = 0.6 * ia, b = 0.6 * ib;
      dirs.emplace_back(float(std::cos(a) * std::sin(b)), float(std::sin(a) * std::sin(b)), float(std::cos(b)));
    }
  return dirs;
}

// Adds the deployed spread of one reading around `centre`: the n-th cell after the centre's
// along each ray gets ln(p / (1 - p)), p = p0 exp(-lambda n res); rays accumulate, each
// update clamped by OctoMap as usual.
void spread(octomap::OcTree& tree, const octomap::point3d& centre, double p0, double lambda, double length) {
  static const std::vector<octomap::point3d> dirs = spread_directions();
  const double res = tree.getResolution();
  const octomap::OcTreeKey first = tree.coordToKey(centre);
  for (const octomap::point3d& dir : dirs) {
    int steps = 0;
    detail::for_each_ray_key(tree, centre, centre + dir * float(length), [&](const octomap::OcTreeKey& k) {
      if (k == first) return true;
      const double p = p0 * std::exp(-lambda * ++steps * res);
      tree.updateNode(k, float(std::log(p / (1.0 - p))));
      return true;
    });
  }
}

}  // namespace

ProbeStats OccupancyMap::insert_pretouch(const std::vector<Point3>& origins, const std::vector<Point3>& axes,
                                         const std::vector<bool>& detected, const std::vector<double>& distances) {
  WriteGuard guard(*this);
  const std::size_t n = origins.size();
  if (axes.size() != n) fail_argument("axes", ("as many rows as origins (" + std::to_string(n) + ")").c_str(), axes.size());
  if (detected.size() != n)
    fail_argument("detected", ("as many values as origins (" + std::to_string(n) + ")").c_str(), detected.size());
  if (distances.size() != n)
    fail_argument("distances", ("as many values as origins (" + std::to_string(n) + ")").c_str(), distances.size());
  const double range = params_.pretouch_range;
  const bool spreading = params_.pretouch_spread == PretouchSpread::kDeployedRays;
  const double limit = 32768.0 * tree_->getResolution() - range - (spreading ? params_.pretouch_spread_length : 0.0);
  // Validate everything before the first update: a bad reading leaves the map unchanged.
  for (std::size_t i = 0; i < n; ++i) {
    const Point3& o = origins[i];
    const Point3& a = axes[i];
    if (!(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z)))
      fail_argument("origins", "finite", in_row("a NaN or inf", i));
    if (!(std::fabs(o.x) < limit && std::fabs(o.y) < limit && std::fabs(o.z) < limit))
      fail_argument("origins", "within OctoMap's key range", in_row("a point outside it", i));
    const double norm = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
    if (!(std::isfinite(norm) && norm > 0.0)) fail_argument("axes", "finite and non-zero", in_row(std::to_string(norm), i));
    if (detected[i] && !std::isfinite(distances[i]))
      fail_argument("distances", "finite where detected [m]", in_row(std::to_string(distances[i]), i));
  }
  const float hit = float(std::log(params_.pretouch_hit / (1.0 - params_.pretouch_hit)));
  const float miss = float(std::log(params_.pretouch_miss / (1.0 - params_.pretouch_miss)));
  ProbeStats stats;
  stats.readings = n;
  std::size_t quiet = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const octomap::point3d o(float(origins[i].x), float(origins[i].y), float(origins[i].z));
    octomap::point3d axis(float(axes[i].x), float(axes[i].y), float(axes[i].z));
    axis.normalize();
    if (!detected[i]) {
      if (++quiet % std::size_t(params_.pretouch_miss_every) != 0) continue;
    } else {
      ++stats.detections;
    }
    const double d = detected[i] ? std::min(std::max(distances[i], 0.0), range) : range;
    const octomap::point3d end = o + axis * float(d);
    const octomap::OcTreeKey end_key = tree_->coordToKey(end);
    // Cells before the end: seen empty. The end cell: the detection, or empty at full range.
    detail::for_each_ray_key(*tree_, o, end, [&](const octomap::OcTreeKey& k) {
      tree_->updateNode(k, miss);
      ++stats.miss_updates;
      return true;
    });
    tree_->updateNode(end_key, detected[i] ? hit : miss);
    ++(detected[i] ? stats.hit_updates : stats.miss_updates);
    // The spread's cell updates are not counted in stats: those count the text model's.
    if (spreading)
      spread(*tree_, end, detected[i] ? params_.pretouch_hit : params_.pretouch_miss,
             detected[i] ? params_.pretouch_spread_lambda_hit : params_.pretouch_spread_lambda_miss,
             params_.pretouch_spread_length);
  }
  return stats;
}

}  // namespace pretouch::mapping
