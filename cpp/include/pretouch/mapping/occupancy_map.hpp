#pragma once
/// \file occupancy_map.hpp
/// The chapter-5 probabilistic map on a real octomap::OcTree (Hornung et al. 2013): the
/// Kinect inverse sensor model (a fast path and OctoMap's own insertPointCloud), the
/// occlusion and transparency priors (eqs. 5.1-5.2), the pretouch inverse sensor model, the
/// probabilistic cloud and .bt / .ot files. Points are (x, y, z) in the world frame [m].
///
/// Thread safety: one thread at a time may change a map. A second thread entering any
/// method while another one changes the map (or any changing method while others read)
/// gets pretouch::ConcurrentUseError at once; the map is left as the first thread leaves
/// it. Concurrent reads are allowed.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

#include "pretouch/mapping/map_params.hpp"

namespace octomap {
class OcTree;
}

namespace pretouch::mapping {

struct Point3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// Table plane a x + b y + c z + d = 0; (a, b, c) is normalised on use and must point up,
/// toward the camera (the camera's signed distance must be > 0).
struct Plane {
  double a = 0.0, b = 0.0, c = 1.0, d = 0.0;
};

/// What one insert_scan did.
struct ScanStats {
  std::size_t points = 0;          ///< finite points given
  std::size_t no_return = 0;       ///< NaN rows skipped (organized clouds)
  std::size_t rays = 0;            ///< rays cast
  std::size_t free_cells = 0;      ///< distinct cells given a miss
  std::size_t occupied_cells = 0;  ///< distinct cells given a hit
  double seconds = 0.0;            ///< wall time of the insertion [s]
  InsertMethod method = InsertMethod::kFast;
};

/// What a prior did.
struct PriorStats {
  std::size_t sources = 0;  ///< source cells (occupied object cells) used
  std::size_t rays = 0;     ///< rays walked
  std::size_t cells = 0;    ///< distinct cells changed
  double seconds = 0.0;     ///< [s]
};

/// What a pretouch probe did.
struct ProbeStats {
  std::size_t readings = 0;
  std::size_t detections = 0;
  std::size_t miss_updates = 0;  ///< cell updates with pretouch_miss
  std::size_t hit_updates = 0;   ///< cell updates with pretouch_hit
};

/// The probabilistic cloud: finest cells above the occupancy threshold.
struct ProbabilisticCloud {
  std::vector<Point3> centers;       ///< cell centres [m]
  std::vector<double> probability;   ///< occupancy in (threshold, 1]
};

/// Cell-by-cell comparison of two maps at the finest resolution over the cells known to
/// either; state 0 unknown, 1 free, 2 occupied (OctoMap's isNodeOccupied).
struct MapComparison {
  std::array<std::array<std::uint64_t, 3>, 3> counts{};  ///< counts[state in a][state in b]
  std::uint64_t known_cells() const;                     ///< cells known in a or b
  std::uint64_t same_state() const;                      ///< known cells in the same state
  double agreement() const;                              ///< same_state / known_cells (1 when none)
};

class OccupancyMap {
 public:
  /// \param params validated (InputError naming the field); the tree gets their resolution,
  ///        Kinect hit / miss and clamping.
  explicit OccupancyMap(const MapParams& params = MapParams());
  /// \param resolution leaf size [m], > 0; every other parameter at its MapParams default.
  explicit OccupancyMap(double resolution);
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  const MapParams& params() const { return params_; }
  double resolution() const;
  /// Half-width of OctoMap's key range [m]: coordinates must lie in (-r, r) (32768 cells).
  double key_range() const;

  /// Sets the Kinect inverse sensor model: hit in (0.5, 1), miss in (0, 0.5).
  void set_sensor_model(double hit_probability, double miss_probability);
  /// Clamping bounds of the stored probability, 0 < min < 0.5 < max < 1.
  void set_clamping(double min_probability, double max_probability);

  /// Kinect inverse sensor model: integrates one frame seen from `origin` [m]. `xyz` holds
  /// n points (x, y, z) [m] row-major; with `allow_nan` a row with a NaN is a no-return
  /// (updates nothing); otherwise every coordinate must be finite. Each cell is updated at
  /// most once per frame, occupied winning over free (OctoMap's insertPointCloud rule).
  /// Points or origin outside key_range() are an InputError naming the range.
  /// `width` > 0 says the rows are an organized image of that width (n a multiple of it):
  /// the fast path then casts its outline rays (next to a no-return, the image border or a
  /// depth step of 4 cells) in full and stops the others early (MapParams::early_stop).
  ScanStats insert_scan(const double* xyz, std::size_t n, const Point3& origin, bool allow_nan = false,
                        std::size_t width = 0);
  ScanStats insert_scan(const std::vector<Point3>& points, const Point3& origin);
  /// Old signature: max_range [m], < 0 unlimited, overrides params().max_range for this call.
  ScanStats insert_scan(const std::vector<Point3>& points, const Point3& origin, double max_range);

  /// Occlusion prior, eq. (5.1): behind every occupied cell holding an object point, along
  /// the camera ray, down to the table (or occlusion_max_length), with p0 that cell's
  /// probability and lambda_occ; params().prior_formula says how it reaches a cell.
  PriorStats apply_occlusion_prior(const Point3& origin, const Plane& table,
                                   const std::vector<Point3>& object_points);
  /// Transparency prior, eq. (5.2): cells on camera-to-shadow-point rays that the up/down
  /// rays (along the table normal, transparency_max_length) of the object's occupied cells
  /// cross, with p0 the occupied cell's probability, x the distance from it, lambda_trans.
  PriorStats apply_transparency_prior(const Point3& origin, const Plane& table,
                                      const std::vector<Point3>& object_points,
                                      const std::vector<Point3>& shadow_points);

  /// Pretouch inverse sensor model over one probe: reading k at pipe opening origins[k] [m]
  /// looking along axes[k] (normalised here). A non-detection gives a pretouch_miss to the
  /// cells of the segment [0, pretouch_range] along the axis (on every
  /// pretouch_miss_every-th one); a detection at distances[k] [m] (clamped to
  /// [0, pretouch_range]) gives a pretouch_hit to that cell and a miss to the cells before it.
  ProbeStats insert_pretouch(const std::vector<Point3>& origins, const std::vector<Point3>& axes,
                             const std::vector<bool>& detected, const std::vector<double>& distances);

  /// Adds log-odds ln(p / (1 - p)) to the cell containing `point` (then clamps).
  void add_log_odds(const Point3& point, double log_odds);

  /// Occupancy probability of the cell containing `point`; `unknown` (in [0, 1]) when never
  /// observed.
  double probability(const Point3& point, double unknown = 0.5) const;
  void probabilities(const double* xyz, std::size_t n, double unknown, double* out) const;

  /// Cells with p > threshold (or >= with `inclusive`), at the finest resolution (pruned
  /// leaves are expanded). threshold in [0, 1).
  ProbabilisticCloud probabilistic_cloud(double threshold, bool inclusive) const;
  /// With params().occupancy_threshold and threshold_inclusive.
  ProbabilisticCloud probabilistic_cloud() const;
  /// The cells of probabilistic_cloud(threshold, inclusive) whose centres lie in the closed
  /// box [lo, hi] [m] (bounds may be infinite), in the same order as the whole-map query:
  /// OctoMap's leaf_bbx_iterator walks only the leaves overlapping the box, depth first
  /// like the leaf iterator. InputError ("box") for a NaN bound or lo > hi on an axis; a
  /// box holding no cell centre gives an empty cloud.
  ProbabilisticCloud probabilistic_cloud_in_box(const Point3& lo, const Point3& hi, double threshold,
                                                bool inclusive) const;

  /// Number of leaf nodes stored.
  std::size_t leaf_count() const;

  /// OctoMap's binary .bt (maximum-likelihood occupancy: probabilities are lost). The read
  /// functions return maps with MapParams() except the file's resolution.
  void write_binary(const std::string& path) const;
  static OccupancyMap read_binary(const std::string& path);
  /// OctoMap's full .ot (keeps each cell's log-odds: octovis shows the priors).
  void write_full(const std::string& path) const;
  static OccupancyMap read_full(const std::string& path);

  /// Cell-by-cell states of a and b (same resolution, else InputError).
  static MapComparison compare(const OccupancyMap& a, const OccupancyMap& b);

  /// The underlying tree, for tests and OctoMap interop.
  const octomap::OcTree& tree() const { return *tree_; }

 private:
  void apply_params_to_tree();
  std::unique_ptr<octomap::OcTree> tree_;
  MapParams params_;
  // Packed keys of cells whose value a prior set (kSet): a later prior may raise them (the
  // largest prior wins), while cells a sensor observed keep their measurement.
  std::unordered_set<std::uint64_t> prior_cells_;
  // 0 idle, > 0 readers, -1 a writer (the busy flag of the thread-safety contract).
  std::unique_ptr<std::atomic<int>> busy_;
  friend class WriteGuard;
  friend class ReadGuard;
};

}  // namespace pretouch::mapping
