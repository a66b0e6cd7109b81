#pragma once
// Synthetic tabletop clouds with known answers for the perception tests: a z-up world with
// a table top at z = kTableZ, boxes standing on it, and a pinhole camera looking at it.
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "pretouch/perception/cloud_io.hpp"

namespace perception_fixtures {

constexpr double kTableZ = 0.7;

struct Box {
  double cx, cy, sx, sy, sz;  // centre on the table, sizes [m]
};

// A table top [x0, x1] x [y0, y1] sampled every `step` with N(0, sigma) height noise,
// skipping points within `hole_r` of (hole_x, hole_y) and under the boxes.
inline void add_table(std::vector<double>& xyz, std::vector<int>& label, double x0, double x1, double y0,
                      double y1, double step, double sigma, std::mt19937_64& rng, const std::vector<Box>& boxes,
                      double hole_x = 0, double hole_y = 0, double hole_r = 0) {
  std::normal_distribution<double> noise(0.0, sigma);
  for (double x = x0; x <= x1 + 1e-9; x += step)
    for (double y = y0; y <= y1 + 1e-9; y += step) {
      if (std::hypot(x - hole_x, y - hole_y) < hole_r) continue;
      bool under = false;
      for (const Box& b : boxes) under = under || (std::abs(x - b.cx) < b.sx / 2 && std::abs(y - b.cy) < b.sy / 2);
      if (under) continue;
      xyz.insert(xyz.end(), {x, y, kTableZ + noise(rng)});
      label.push_back(-1);
    }
}

// The box's top and four sides sampled every `step`.
inline void add_box(std::vector<double>& xyz, std::vector<int>& label, const Box& b, int id, double step) {
  const double x0 = b.cx - b.sx / 2, y0 = b.cy - b.sy / 2, z0 = kTableZ;
  auto push = [&](double x, double y, double z) {
    xyz.insert(xyz.end(), {x, y, z});
    label.push_back(id);
  };
  for (double u = 0; u <= b.sx + 1e-9; u += step)
    for (double v = 0; v <= b.sy + 1e-9; v += step) push(x0 + u, y0 + v, z0 + b.sz);
  for (double u = 0; u <= b.sx + 1e-9; u += step)
    for (double w = 0; w < b.sz; w += step) {
      push(x0 + u, y0, z0 + w);
      push(x0 + u, y0 + b.sy, z0 + w);
    }
  for (double v = 0; v <= b.sy + 1e-9; v += step)
    for (double w = 0; w < b.sz; w += step) {
      push(x0, y0 + v, z0 + w);
      push(x0 + b.sx, y0 + v, z0 + w);
    }
}

inline pretouch::perception::Cloud unorganized(const std::vector<double>& xyz) {
  pretouch::perception::Cloud c;
  c.xyz = xyz;
  c.width = xyz.size() / 3;
  c.height = 1;
  return c;
}

}  // namespace perception_fixtures
