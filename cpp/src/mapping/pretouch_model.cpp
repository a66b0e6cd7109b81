// The pretouch inverse sensor model of thesis 5.4.3: cells within the seashell sensor's
// range along the pipe axis.
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "guard.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/mapping/occupancy_map.hpp"
#include "scan_integrator.hpp"

namespace pretouch::mapping {
namespace {

std::string in_row(const std::string& value, std::size_t i) { return value + " in row " + std::to_string(i); }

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
  const double limit = 32768.0 * tree_->getResolution() - range;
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
  }
  return stats;
}

}  // namespace pretouch::mapping
