#pragma once
// Constructed clouds for the grasping tests: the five visible faces of a box (no bottom),
// sampled on a regular grid, in a z-up world frame.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <vector>

namespace pretouch::grasping::testing {

/// Faces of a box with sides (sx, sy, sz) [m], yaw [rad] about z, bottom centre `base`,
/// sampled every `step` [m] (the edges included, so the extremes are exact).
inline Eigen::Matrix3Xd box_cloud(double sx, double sy, double sz, double yaw, const Eigen::Vector3d& base,
                                  double step = 0.005) {
  std::vector<Eigen::Vector3d> pts;
  auto grid = [&](double a, double b, auto put) {
    const int na = static_cast<int>(std::round(a / step)), nb = static_cast<int>(std::round(b / step));
    for (int i = 0; i <= na; ++i)
      for (int j = 0; j <= nb; ++j) put(a * i / na, b * j / nb);
  };
  grid(sx, sy, [&](double u, double v) { pts.emplace_back(u - sx / 2, v - sy / 2, sz); });
  for (double sgn : {-1.0, 1.0}) {
    grid(sx, sz, [&](double u, double v) { pts.emplace_back(u - sx / 2, sgn * sy / 2, v); });
    grid(sy, sz, [&](double u, double v) { pts.emplace_back(sgn * sx / 2, u - sy / 2, v); });
  }
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = r * pts[i] + base;
  return m;
}

/// Angle between two yaws modulo pi [rad].
inline double yaw_error(double a, double b) {
  double d = std::fmod(std::abs(a - b), M_PI);
  return std::min(d, M_PI - d);
}

}  // namespace pretouch::grasping::testing
