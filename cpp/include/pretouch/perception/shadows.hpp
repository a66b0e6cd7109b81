#pragma once
/// \file shadows.hpp
/// Table shadows (thesis 5.3.3; the simulated-table-grid method of docs/reference.md
/// section 3): the places on the table where points should have been seen and were not.
/// A grid over the table's extent in its plane; a grid node is a shadow node when it lies
/// inside the table's hull and either no observed table point lies within
/// `observed_radius` of it (absent points: any cloud), or, for an organized cloud, a ray
/// through a no-return (NaN) pixel meets the table plane at it. Shadow nodes are split
/// into Euclidean clusters, and each object gets the cluster nearest to it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "pretouch/perception/cloud_io.hpp"
#include "pretouch/perception/tabletop.hpp"

namespace pretouch::perception {

/// Parameters of find_table_shadows; the defaults are the deployed values (5 mm grid,
/// 2 x 5 mm radius and tolerance, 100 nodes).
struct ShadowParams {
  double resolution = 0.005;       ///< grid spacing on the table [m]
  double observed_radius = 0.01;   ///< a node is seen if a table point lies this close [m]
  double cluster_tolerance = 0.01; ///< Euclidean cluster tolerance of shadow nodes [m]
  int min_cluster_points = 100;    ///< smallest shadow, in grid nodes
  /// For organized clouds, also cast the no-return pixels' rays onto the table.
  bool use_no_return_pixels = true;
  /// A grid of more nodes than this is refused (a table of 10 m x 10 m at 5 mm is 4e6).
  std::size_t max_grid_nodes = 4'000'000;
  /// Throws InputError naming the first parameter out of range.
  void validate() const;
};

/// One connected shadow on the table.
struct ShadowCluster {
  std::vector<std::size_t> indices;  ///< into TableShadows::points
  std::vector<double> points;        ///< the nodes, points[3 i + 0..2], on the plane [m]
  std::array<double, 3> centroid{};  ///< [m]
  /// Extent in plane coordinates: u min, u max, v min, v max [m].
  std::array<double, 4> extent{};
  std::size_t no_return_nodes = 0;   ///< nodes hit by a no-return pixel's ray
  int nearest_object = -1;           ///< index into TabletopResult::objects, or -1
  double object_distance = std::numeric_limits<double>::infinity(); ///< in-plane gap to that object's footprint [m]
};

/// What find_table_shadows found.
struct TableShadows {
  std::vector<double> points;                ///< every shadow node, points[3 i + 0..2] [m]
  std::vector<std::uint8_t> from_no_return;  ///< per node: 1 if a no-return ray hit it
  std::vector<ShadowCluster> clusters;       ///< largest first
  /// Per object of the segmentation: the index of its nearest cluster, or -1.
  std::vector<int> object_shadow;
  std::size_t grid_nodes = 0;                ///< nodes inside the hull
  /// Whether the no-return pixels were used (organized cloud, rays fitted).
  bool used_no_return_pixels = false;
  /// "" when at least one shadow cluster was found; else why not (and notes, such as
  /// why the no-return pixels were not used).
  std::string reason;
};

/// The pixel rays of an organized cloud: direction(r, c) = A (c, r, 1), fitted to the valid
/// pixels' points seen from `origin` (a pinhole camera in any frame).
struct PixelRays {
  std::array<double, 9> a{};   ///< row-major 3 x 3, on pixel coordinates
  double median_error = 0;     ///< median angle between fitted rays and points [rad]
  std::size_t fitted = 0;      ///< valid pixels used
};

/// Fits PixelRays to an organized cloud. Throws InputError if it is not organized or has
/// fewer than 8 valid pixels.
PixelRays fit_pixel_rays(const Cloud& cloud, const std::array<double, 3>& origin);

/// Finds the table's shadows in `cloud`, which segment_tabletop segmented into `seg`.
/// Throws InputError for bad parameters or when seg has no table.
TableShadows find_table_shadows(const Cloud& cloud, const TabletopResult& seg, const ShadowParams& params = {});

}  // namespace pretouch::perception
