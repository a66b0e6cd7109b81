#pragma once
/// \file occupancy_map.hpp
/// Probabilistic occupancy map backed by a real octomap::OcTree (Hornung et al. 2013).
/// Points are (x, y, z) in the world frame [m]. Chapter 5's inverse sensor models and
/// priors are built on this class.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace pretouch::mapping {

struct Point3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

class OccupancyMap {
 public:
  /// \param resolution leaf size [m], > 0 (thesis: 0.005).
  explicit OccupancyMap(double resolution);
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  double resolution() const;

  /// Inverse sensor model of a depth sensor: probability of occupancy for a cell that a
  /// ray ends in (hit, in (0.5, 1)) and for the cells it passes (miss, in (0, 0.5)).
  void set_sensor_model(double hit_probability, double miss_probability);
  /// Clamping bounds of the stored probability, 0 < min < 0.5 < max < 1.
  void set_clamping(double min_probability, double max_probability);

  /// Integrates one scan from `origin` (OctoMap's insertPointCloud: each voxel updated
  /// once per scan). max_range [m] < 0 means unlimited. Points must be finite.
  void insert_scan(const std::vector<Point3>& points, const Point3& origin, double max_range = -1.0);

  /// Adds log-odds ln(p / (1 - p)) to the cell containing `point` (then clamps).
  void add_log_odds(const Point3& point, double log_odds);

  /// Occupancy probability of the cell containing `point`; `unknown` when never observed.
  double probability(const Point3& point, double unknown = 0.5) const;

  /// Number of leaf nodes stored.
  std::size_t leaf_count() const;

  /// Writes / reads OctoMap's binary .bt format (maximum-likelihood occupancy).
  void write_binary(const std::string& path) const;
  static OccupancyMap read_binary(const std::string& path);

 private:
  std::unique_ptr<octomap::OcTree> tree_;
};

}  // namespace pretouch::mapping
