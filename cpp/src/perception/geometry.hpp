#pragma once
// Small plane geometry shared by the tabletop segmentation and the shadow search (private
// to cpp/src/perception). A 2-D convex hull is all the table outline needs; PCL's
// ConvexHull would pull in pcl_surface and qhull for it.
#include <algorithm>
#include <array>
#include <vector>

namespace pretouch::perception {

/// Input coordinates beyond this [m] are refused: well inside float range, where PCL's
/// float clouds and voxel indices stay exact enough.
constexpr double kMaxCoordinate = 1e6;

/// Convex hull of 2-D points, counter-clockwise, no repeated first vertex (Andrew's
/// monotone chain).
inline std::vector<std::array<double, 2>> convex_hull(std::vector<std::array<double, 2>> pts) {
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<std::array<double, 2>> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

/// Whether (u, v) lies inside (or on) a counter-clockwise convex polygon.
inline bool inside_convex(const std::vector<std::array<double, 2>>& poly, double u, double v) {
  const std::size_t n = poly.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % n];
    if ((b[0] - a[0]) * (v - a[1]) - (b[1] - a[1]) * (u - a[0]) < 0) return false;
  }
  return true;
}

}  // namespace pretouch::perception
