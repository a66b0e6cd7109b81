#pragma once
/// \file tabletop.hpp
/// Tabletop segmentation on PCL (thesis 4.2 and 5.3; the deployed pipeline of
/// docs/reference.md section 3): a voxel grid, normal estimation, a RANSAC plane with
/// normals (pcl::SACSegmentationFromNormals), then the points above the table inside its
/// hull, voxelized again, cleaned by statistical outlier removal and split into Euclidean
/// clusters. Works on any frame (a camera frame is not z-up): "up" is the plane normal
/// turned toward the sensor. Every index in a result is an index into the input cloud.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pretouch/perception/cloud_io.hpp"

namespace pretouch::perception {

/// Parameters of segment_tabletop. The defaults are the deployed values of
/// docs/reference.md section 3, except the object height band, which that code does not
/// record (docs/decisions.md, perception).
struct TabletopParams {
  double plane_voxel = 0.01;          ///< voxel grid leaf for the plane search [m]
  double cluster_voxel = 0.003;       ///< voxel grid leaf for the object clusters [m]
  int normal_k = 10;                  ///< neighbours per normal estimate (3-1000)
  double plane_distance = 0.05;       ///< RANSAC inlier distance [m]
  double normal_weight = 0.1;         ///< weight of the normal's angle in the RANSAC distance
  int max_iterations = 10000;         ///< RANSAC iterations at most (1-1,000,000)
  int min_plane_inliers = 300;        ///< fewer inliers (plane voxels) = no table
  int sor_mean_k = 50;                ///< statistical outlier removal: neighbours (1-1000)
  double sor_std = 2.0;               ///< statistical outlier removal: std-dev multiplier
  double cluster_tolerance = 0.03;    ///< Euclidean cluster tolerance [m]
  int min_cluster_points = 130;       ///< smallest object, in cluster voxels
  double min_object_height = 0.01;    ///< object points start this far above the plane [m];
                                      ///< table points lie within it of the plane
  double max_object_height = 0.5;     ///< and end this far above it [m]
  /// Keep only points inside the box below before anything else (input frame).
  bool passthrough = false;
  /// x min, x max, y min, y max, z min, z max [m]; the deployed base-frame limits.
  std::array<double, 6> passthrough_limits{0.3, 1.0, -1.2, 1.2, 0.35, 1.0};
  /// A cloud whose median distance from the sensor exceeds this is refused as being in
  /// the wrong unit (a table 750 m away is in millimetres) [m].
  double max_median_range = 20.0;

  /// "deployed" (the defaults) or "deployed_base_frame" (the defaults with the
  /// passthrough limits on, for a z-up robot base-frame cloud). Throws InputError else.
  static TabletopParams preset(const std::string& name);
  /// Throws InputError naming the first parameter out of range.
  void validate() const;
};

/// The table: a plane and where on it the table was seen.
struct TablePlane {
  /// a, b, c, d of a x + b y + c z + d = 0 with (a, b, c) a unit normal toward the sensor.
  std::array<double, 4> coefficients{0, 0, 1, 0};
  std::array<double, 3> origin{};   ///< the table points' centroid, on the plane [m]
  std::array<double, 3> axis_u{};   ///< unit, in the plane: the table points' major axis
  std::array<double, 3> axis_v{};   ///< unit, normal x axis_u
  std::array<double, 3> normal{};   ///< unit, toward the sensor ("up")
  /// Extent of the table points in plane coordinates: u min, u max, v min, v max [m].
  std::array<double, 4> extent{};
  /// Convex hull of the table points on the plane, counter-clockwise about the normal;
  /// hull[3 k + 0..2] is vertex k [m].
  std::vector<double> hull;
  /// Input points within min_object_height of the plane and inside the hull.
  std::vector<std::size_t> inliers;
  std::size_t ransac_inliers = 0;   ///< RANSAC inliers among the plane voxels

  /// Signed distance of p above the plane [m] (positive toward the sensor).
  double height(const double* p) const;
  /// Plane coordinates (u, v) of p's projection [m].
  std::array<double, 2> plane_uv(const double* p) const;
  /// Whether plane coordinates (u, v) lie inside the hull.
  bool inside_hull(double u, double v) const;
};

/// One object above the table.
struct ObjectCluster {
  std::vector<std::size_t> indices;  ///< into the input cloud
  std::vector<double> points;        ///< those points, points[3 i + 0..2] [m]
  std::array<double, 3> centroid{};  ///< [m]
  std::array<double, 3> aabb_min{};  ///< axis-aligned bounds in the input frame [m]
  std::array<double, 3> aabb_max{};
  /// Bounds in the table frame (u, v, height above the plane) [m].
  std::array<double, 3> table_min{};
  std::array<double, 3> table_max{};
  double distance = 0;               ///< centroid to the sensor origin [m]
};

/// What segment_tabletop found.
struct TabletopResult {
  bool has_table = false;
  TablePlane table;                   ///< meaningful when has_table
  std::vector<ObjectCluster> objects; ///< nearest to the sensor first
  /// "" when a table and at least one object were found; else why not.
  std::string reason;
  std::array<double, 3> sensor_origin{};  ///< [m], input frame
  std::size_t valid_points = 0;       ///< finite input points (after the passthrough)
};

/// Segments a cloud (organized or not; NaN = no return) seen from `sensor_origin` [m].
/// `seed` fixes RANSAC's sample order: the same seed gives the same plane. Throws
/// InputError for an empty or all-NaN cloud, an infinite coordinate, or a cloud in the
/// wrong unit; a cloud without a table or without objects returns has_table = false or
/// no objects, with the reason.
TabletopResult segment_tabletop(const Cloud& cloud, const TabletopParams& params = {},
                                const std::array<double, 3>& sensor_origin = {0, 0, 0},
                                std::uint64_t seed = 0);

/// Internals exposed for the equivalence tests and benchmarks/bench_segment.py.
namespace detail {

/// How segment_tabletop finds Euclidean clusters. Both give the same clusters in the same
/// order (docs/decisions.md, perception): `grid` is the default, `pcl` is
/// pcl::EuclideanClusterExtraction on a FLANN kd-tree, kept as the reference.
enum class Clustering { grid, pcl };

/// The Euclidean clusters of the points xyz[3 i + 0..2] [m] whose i is in `indices`: the
/// connected components of "squared float distance < tolerance^2", exactly as
/// pcl::EuclideanClusterExtraction computes them (float coordinates, FLANN's strict test
/// against the float of tolerance squared). Each cluster's indices (into xyz) ascend; the
/// clusters with min_size <= size <= max_size come largest first, ties in PCL's order.
/// Throws InputError for a tolerance <= 0, a negative size bound, an index out of range or
/// a non-finite point.
std::vector<std::vector<int>> euclidean_clusters(const std::vector<float>& xyz, const std::vector<int>& indices,
                                                 double tolerance, int min_size, int max_size,
                                                 Clustering method = Clustering::grid);

/// segment_tabletop with the clustering chosen (the same result for either).
TabletopResult segment_tabletop(const Cloud& cloud, const TabletopParams& params,
                                const std::array<double, 3>& sensor_origin, std::uint64_t seed,
                                Clustering method);

}  // namespace detail

}  // namespace pretouch::perception
