#include "pretouch/perception/tabletop.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include "pretouch/common/check.hpp"
#include "geometry.hpp"

namespace pretouch::perception {

namespace {

using PointCloud = pcl::PointCloud<pcl::PointXYZ>;

void require_count(const char* name, int value, int min) {
  if (value < min) {
    std::ostringstream rule;
    rule << "an integer >= " << min;
    fail_argument(name, rule.str().c_str(), value);
  }
}

PointCloud::Ptr to_pcl(const std::vector<double>& xyz, const std::vector<std::size_t>& idx) {
  PointCloud::Ptr pc(new PointCloud);
  pc->points.resize(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const double* p = &xyz[3 * idx[k]];
    pc->points[k] = pcl::PointXYZ(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  pc->width = static_cast<std::uint32_t>(idx.size());
  pc->height = 1;
  pc->is_dense = true;
  return pc;
}

PointCloud::Ptr voxelize(const PointCloud::Ptr& in, double leaf) {
  PointCloud::Ptr out(new PointCloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  const float l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  grid.filter(*out);
  return out;
}

// The voxel (as PCL's VoxelGrid numbers it: floor(p / leaf) in float) holding p.
struct VoxelKey {
  int i, j, k;
  bool operator==(const VoxelKey& o) const { return i == o.i && j == o.j && k == o.k; }
};
struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& v) const {
    return (static_cast<std::size_t>(v.i) * 73856093u) ^ (static_cast<std::size_t>(v.j) * 19349663u) ^
           (static_cast<std::size_t>(v.k) * 83492791u);
  }
};
VoxelKey voxel_of(float x, float y, float z, float inv) {
  return {static_cast<int>(std::floor(x * inv)), static_cast<int>(std::floor(y * inv)),
          static_cast<int>(std::floor(z * inv))};
}

// A permutation of 0..n-1 from the seed. Fisher-Yates with std::mt19937_64, whose output
// the standard fixes, so the order (and RANSAC's samples) are the same on every platform.
std::vector<int> seeded_order(std::size_t n, std::uint64_t seed) {
  std::vector<int> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[static_cast<std::size_t>(rng() % i)]);
  return order;
}

std::vector<pcl::PointIndices> pcl_clusters(const PointCloud::Ptr& pc, const pcl::IndicesPtr& indices, double tolerance,
                                            int min_size, int max_size) {
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(pc, indices);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(min_size);
  ec.setMaxClusterSize(max_size);
  ec.setSearchMethod(tree);
  ec.setInputCloud(pc);
  if (indices) ec.setIndices(indices);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  return clusters;
}

// Cells per axis at most, so that a cell's three coordinates pack into 63 bits.
constexpr std::int64_t kGridAxisCells = std::int64_t{1} << 21;

// The Euclidean clusters of the points at(i) (float x, y, z), i in `indices`, as PCL's
// EuclideanClusterExtraction finds them, by union-find over a uniform grid instead of
// one radius search per point (which returns hundreds of neighbours on these clouds).
// Two points join when their squared distance, summed in float over x, y, z as FLANN's
// L2_Simple does, is < float(tolerance^2) (FLANN's RadiusResultSet test); the clusters
// are the connected components of that relation, which is what PCL's seed-queue
// expansion computes. A cell's edge is a hair under tolerance / sqrt(3), so any two
// points of one cell pass the test with a margin far above float rounding, and a
// neighbour within tolerance lies at most 2 cells away on each axis. Two cells join at
// the first pair across them that passes. Returns false (and nothing) when the cloud
// spans more than kGridAxisCells cells on an axis; the caller then uses PCL.
template <class At>
bool grid_clusters(At at, const std::vector<int>& indices, double tolerance, int min_size, int max_size,
                   std::vector<std::vector<int>>& clusters) {
  clusters.clear();
  const std::size_t m = indices.size();
  if (m == 0) return true;
  // PCL passes the tolerance as a float; KdTreeFLANN squares it in double, then rounds.
  const float tol = static_cast<float>(tolerance);
  const float r2 = static_cast<float>(static_cast<double>(tol) * static_cast<double>(tol));
  const double edge = static_cast<double>(tol) / std::sqrt(3.0) * (1.0 - 1e-4);
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int i : indices) {
    const float* p = at(i);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], static_cast<double>(p[a]));
      hi[a] = std::max(hi[a], static_cast<double>(p[a]));
    }
  }
  for (int a = 0; a < 3; ++a)
    if (!((hi[a] - lo[a]) / edge < static_cast<double>(kGridAxisCells - 4))) return false;
  auto key_of = [&](const float* p) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a)
      key = (key << 21) | static_cast<std::uint64_t>(std::floor((static_cast<double>(p[a]) - lo[a]) / edge));
    return key;
  };
  // Points sorted by cell; a cell is a run of equal keys.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(m);
  for (std::size_t k = 0; k < m; ++k) order[k] = {key_of(at(indices[k])), static_cast<std::uint32_t>(k)};
  std::sort(order.begin(), order.end());
  std::vector<float> xyz(3 * m);          // points in cell order
  std::vector<std::uint32_t> cell_of(m);  // position in indices -> cell
  std::vector<std::uint32_t> start;       // cell c holds xyz points start[c] .. start[c + 1] - 1
  std::unordered_map<std::uint64_t, std::uint32_t> cell_at;
  cell_at.reserve(m);
  std::vector<std::uint64_t> cell_key;
  for (std::size_t j = 0; j < m; ++j) {
    if (j == 0 || order[j].first != order[j - 1].first) {
      cell_at.emplace(order[j].first, static_cast<std::uint32_t>(start.size()));
      cell_key.push_back(order[j].first);
      start.push_back(static_cast<std::uint32_t>(j));
    }
    cell_of[order[j].second] = static_cast<std::uint32_t>(start.size() - 1);
    const float* p = at(indices[order[j].second]);
    for (int a = 0; a < 3; ++a) xyz[3 * j + static_cast<std::size_t>(a)] = p[a];
  }
  const std::size_t cells = start.size();
  start.push_back(static_cast<std::uint32_t>(m));
  std::vector<std::uint32_t> parent(cells);
  for (std::size_t c = 0; c < cells; ++c) parent[c] = static_cast<std::uint32_t>(c);
  auto find = [&](std::uint32_t c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  // Squared distance exactly as FLANN's L2_Simple<float> sums it.
  auto close = [&](std::size_t a, std::size_t b) {
    float r = 0.0f;
    for (int k = 0; k < 3; ++k) {
      const float d = xyz[3 * a + static_cast<std::size_t>(k)] - xyz[3 * b + static_cast<std::size_t>(k)];
      r += d * d;
    }
    return r < r2;
  };
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
  for (std::size_t c = 0; c < cells; ++c) {
    const std::int64_t ci[3] = {static_cast<std::int64_t>(cell_key[c] >> 42), static_cast<std::int64_t>((cell_key[c] >> 21) & kMask),
                                static_cast<std::int64_t>(cell_key[c] & kMask)};
    // The 62 offsets after (0, 0, 0) in lexicographic order: each cell pair once.
    for (int dx = 0; dx <= 2; ++dx)
      for (int dy = (dx == 0 ? 0 : -2); dy <= 2; ++dy)
        for (int dz = (dx == 0 && dy == 0 ? 1 : -2); dz <= 2; ++dz) {
          const std::int64_t n[3] = {ci[0] + dx, ci[1] + dy, ci[2] + dz};
          if (n[1] < 0 || n[2] < 0) continue;  // n[0] >= ci[0] >= 0; the top stays below 2^21
          const auto it = cell_at.find((static_cast<std::uint64_t>(n[0]) << 42) | (static_cast<std::uint64_t>(n[1]) << 21) |
                                       static_cast<std::uint64_t>(n[2]));
          if (it == cell_at.end()) continue;
          const std::uint32_t d = it->second;
          std::uint32_t rc = find(static_cast<std::uint32_t>(c));
          const std::uint32_t rd = find(d);
          if (rc == rd) continue;
          bool joined = false;
          for (std::size_t a = start[c]; a < start[c + 1] && !joined; ++a)
            for (std::size_t b = start[d]; b < start[d + 1]; ++b)
              if (close(a, b)) {
                joined = true;
                break;
              }
          if (joined) parent[std::max(rc, rd)] = std::min(rc, rd);
        }
  }
  // Clusters numbered in the order PCL discovers them: by their first point in `indices`.
  std::vector<int> id(cells, -1);
  std::vector<std::vector<int>> found;
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t r = find(cell_of[k]);
    if (id[r] < 0) {
      id[r] = static_cast<int>(found.size());
      found.emplace_back();
    }
    found[static_cast<std::size_t>(id[r])].push_back(indices[k]);
  }
  for (auto& f : found) {
    // PCL filters on the seed queue's size, where a repeated index counts once.
    std::sort(f.begin(), f.end());
    f.erase(std::unique(f.begin(), f.end()), f.end());
    if (f.size() >= static_cast<std::size_t>(min_size) && f.size() <= static_cast<std::size_t>(max_size))
      clusters.push_back(std::move(f));
  }
  // PCL's final sort, same algorithm and comparisons, so that ties come out in its order.
  std::sort(clusters.rbegin(), clusters.rend(),
            [](const std::vector<int>& a, const std::vector<int>& b) { return a.size() < b.size(); });
  return true;
}

// The clusters of pc's points at `indices`, by `method`, in PCL's order.
std::vector<pcl::PointIndices> cloud_clusters(const PointCloud::Ptr& pc, const pcl::IndicesPtr& indices,
                                              double tolerance, int min_size, detail::Clustering method) {
  const int max_size = std::numeric_limits<int>::max();
  std::vector<std::vector<int>> grid;
  if (method == detail::Clustering::grid &&
      grid_clusters([&](int i) { return &pc->points[static_cast<std::size_t>(i)].x; }, *indices, tolerance, min_size,
                    max_size, grid)) {
    std::vector<pcl::PointIndices> out(grid.size());
    for (std::size_t c = 0; c < grid.size(); ++c) out[c].indices = std::move(grid[c]);
    return out;
  }
  return pcl_clusters(pc, indices, tolerance, min_size, max_size);
}

}  // namespace

TabletopParams TabletopParams::preset(const std::string& name) {
  TabletopParams p;
  if (name == "deployed") return p;
  if (name == "deployed_base_frame") {
    p.passthrough = true;
    return p;
  }
  fail_argument("preset", "'deployed' or 'deployed_base_frame'", "'" + name + "'");
}

void TabletopParams::validate() const {
  require_positive("plane_voxel", plane_voxel);
  require_positive("cluster_voxel", cluster_voxel);
  require_count("normal_k", normal_k, 3);
  require_positive("plane_distance", plane_distance);
  if (!(normal_weight >= 0.0 && normal_weight <= 1.0)) fail_argument("normal_weight", "in [0, 1]", normal_weight);
  require_count("max_iterations", max_iterations, 1);
  // RANSAC runs all of them on a cloud with no plane: bound the work.
  if (max_iterations > 1'000'000) fail_argument("max_iterations", "at most 1,000,000", max_iterations);
  if (normal_k > 1000) fail_argument("normal_k", "at most 1000", normal_k);
  if (sor_mean_k > 1000) fail_argument("sor_mean_k", "at most 1000", sor_mean_k);
  require_count("min_plane_inliers", min_plane_inliers, 3);
  require_count("sor_mean_k", sor_mean_k, 1);
  require_positive("sor_std", sor_std);
  require_positive("cluster_tolerance", cluster_tolerance);
  require_count("min_cluster_points", min_cluster_points, 1);
  require_positive("min_object_height", min_object_height);
  if (!(std::isfinite(max_object_height) && max_object_height > min_object_height))
    fail_argument("max_object_height", "finite and > min_object_height", max_object_height);
  for (int a = 0; a < 3; ++a) {
    require_finite("passthrough_limits", passthrough_limits[2 * a]);
    require_finite("passthrough_limits", passthrough_limits[2 * a + 1]);
    if (!(passthrough_limits[2 * a] < passthrough_limits[2 * a + 1]))
      fail_argument("passthrough_limits", "(min, max) pairs with min < max", passthrough_limits[2 * a + 1]);
  }
  require_positive("max_median_range", max_median_range);
}

double TablePlane::height(const double* p) const {
  return coefficients[0] * p[0] + coefficients[1] * p[1] + coefficients[2] * p[2] + coefficients[3];
}

std::array<double, 2> TablePlane::plane_uv(const double* p) const {
  const double d[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
  return {d[0] * axis_u[0] + d[1] * axis_u[1] + d[2] * axis_u[2], d[0] * axis_v[0] + d[1] * axis_v[1] + d[2] * axis_v[2]};
}

bool TablePlane::inside_hull(double u, double v) const {
  const std::size_t k = hull.size() / 3;
  if (k < 3) return false;
  std::vector<std::array<double, 2>> poly(k);
  for (std::size_t i = 0; i < k; ++i) poly[i] = plane_uv(&hull[3 * i]);
  return inside_convex(poly, u, v);
}

TabletopResult segment_tabletop(const Cloud& cloud, const TabletopParams& params,
                                const std::array<double, 3>& sensor_origin, std::uint64_t seed) {
  return detail::segment_tabletop(cloud, params, sensor_origin, seed, detail::Clustering::grid);
}

namespace detail {

std::vector<std::vector<int>> euclidean_clusters(const std::vector<float>& xyz, const std::vector<int>& indices,
                                                 double tolerance, int min_size, int max_size, Clustering method) {
  require_positive("tolerance", tolerance);
  require_count("min_size", min_size, 0);
  require_count("max_size", max_size, 0);
  if (xyz.size() % 3 != 0) fail_argument("xyz", "3 floats per point", xyz.size());
  const std::size_t n = xyz.size() / 3;
  for (int i : indices) {
    if (i < 0 || static_cast<std::size_t>(i) >= n) fail_argument("indices", "indices into xyz", i);
    for (int a = 0; a < 3; ++a) require_finite("xyz", xyz[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(a)]);
  }
  std::vector<std::vector<int>> out;
  if (method == Clustering::grid &&
      grid_clusters([&](int i) { return &xyz[3 * static_cast<std::size_t>(i)]; }, indices, tolerance, min_size, max_size,
                    out))
    return out;
  PointCloud::Ptr pc(new PointCloud);
  pc->points.resize(n);
  for (std::size_t i = 0; i < n; ++i) pc->points[i] = pcl::PointXYZ(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  pc->width = static_cast<std::uint32_t>(n);
  pc->height = 1;
  const pcl::IndicesPtr idx(new pcl::Indices(indices));
  for (pcl::PointIndices& c : pcl_clusters(pc, idx, tolerance, min_size, max_size)) out.push_back(std::move(c.indices));
  return out;
}

TabletopResult segment_tabletop(const Cloud& cloud, const TabletopParams& params,
                                const std::array<double, 3>& sensor_origin, std::uint64_t seed, Clustering method) {
  params.validate();
  for (double v : sensor_origin) require_finite("sensor_origin", v);
  if (cloud.xyz.size() % 3 != 0) fail_argument("cloud", "shaped (N, 3)", cloud.xyz.size());
  const std::size_t n = cloud.size();
  if (n == 0) fail_argument("cloud", "a cloud with at least one point", "0 points");
  TabletopResult result;
  result.sensor_origin = sensor_origin;

  // Finite points (NaN = no return), inside the passthrough box when it is on.
  std::vector<std::size_t> valid;
  valid.reserve(n);
  std::vector<double> ranges;
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = &cloud.xyz[3 * i];
    if (std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2])) continue;
    for (int a = 0; a < 3; ++a)
      if (!(std::abs(p[a]) <= kMaxCoordinate)) {
        std::ostringstream s;
        s << "finite with |coordinate| <= " << kMaxCoordinate << " m (NaN for no return); point " << i
          << " has " << p[a];
        fail_argument("cloud", s.str().c_str(), "out of range");
      }
    if (params.passthrough) {
      const auto& l = params.passthrough_limits;
      if (p[0] < l[0] || p[0] > l[1] || p[1] < l[2] || p[1] > l[3] || p[2] < l[4] || p[2] > l[5]) continue;
    }
    valid.push_back(i);
    ranges.push_back(std::hypot(p[0] - sensor_origin[0], p[1] - sensor_origin[1], p[2] - sensor_origin[2]));
  }
  if (ranges.empty() && !params.passthrough)
    fail_argument("cloud", "a cloud with finite points", "all " + std::to_string(n) + " points NaN (no return)");
  result.valid_points = valid.size();
  if (!ranges.empty()) {
    std::nth_element(ranges.begin(), ranges.begin() + static_cast<long>(ranges.size() / 2), ranges.end());
    const double median = ranges[ranges.size() / 2];
    if (median > params.max_median_range) {
      std::ostringstream s;
      s << median << " m from the sensor at the median, beyond max_median_range " << params.max_median_range
        << " m: are the coordinates in millimetres? Pass metres (divide by 1000)";
      fail_argument("cloud", "in metres", s.str());
    }
  }
  if (valid.size() < static_cast<std::size_t>(params.min_plane_inliers)) {
    result.reason = "no table: " + std::to_string(valid.size()) + " valid points" +
                    (params.passthrough ? " inside the passthrough limits" : "") + ", fewer than min_plane_inliers " +
                    std::to_string(params.min_plane_inliers);
    return result;
  }

  // 1. The plane, on a coarse voxel grid, with normals turned toward the sensor.
  const PointCloud::Ptr all = to_pcl(cloud.xyz, valid);
  const PointCloud::Ptr coarse = voxelize(all, params.plane_voxel);
  if (coarse->size() < static_cast<std::size_t>(params.min_plane_inliers)) {
    result.reason = "no table: " + std::to_string(coarse->size()) + " plane voxels, fewer than min_plane_inliers " +
                    std::to_string(params.min_plane_inliers);
    return result;
  }
  if (coarse->size() < static_cast<std::size_t>(params.normal_k) + 1) {
    result.reason = "no table: " + std::to_string(coarse->size()) + " plane voxels, too few for normals from normal_k " +
                    std::to_string(params.normal_k) + " neighbours";
    return result;
  }
  // Collinear (or coincident) voxels define no plane. Decided here, from the voxels'
  // covariance, because PCL's NormalEstimation answers differently by version: 1.13 gives
  // NaN normals on a line, 1.15 an arbitrary finite one, which RANSAC then fails on.
  {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : coarse->points) mean += p.getVector3fMap().cast<double>();
    mean /= static_cast<double>(coarse->size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : coarse->points) {
      const Eigen::Vector3d d = p.getVector3fMap().cast<double>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov, Eigen::EigenvaluesOnly).eigenvalues();
    // Ascending; float rounding of the voxel centres leaves ev(1)/ev(2) near 1e-14 on a line.
    if (!(ev(2) > 0.0) || ev(1) <= 1e-9 * ev(2)) {
      result.reason = "no table: the " + std::to_string(coarse->size()) +
                      " plane voxels are collinear (degenerate cloud)";
      return result;
    }
  }
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    ne.setInputCloud(coarse);
    ne.setSearchMethod(tree);
    ne.setKSearch(params.normal_k);
    ne.setViewPoint(static_cast<float>(sensor_origin[0]), static_cast<float>(sensor_origin[1]),
                    static_cast<float>(sensor_origin[2]));
    ne.compute(*normals);
  }
  // PCL's sample-consensus models draw samples with their own generator, seeded with a
  // constant; the seed permutes the indices they draw from instead.
  pcl::IndicesPtr order(new pcl::Indices);
  for (int i : seeded_order(coarse->size(), seed))
    if (std::isfinite(normals->points[static_cast<std::size_t>(i)].normal_x)) order->push_back(i);
  if (order->size() < 3) {
    // Collinear or repeated points: no normal is defined anywhere.
    result.reason = "no table: " + std::to_string(order->size()) + " plane voxels have a defined normal (degenerate cloud)";
    return result;
  }
  pcl::PointIndices ransac_inliers;
  pcl::ModelCoefficients coeffs;
  {
    pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_NORMAL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setNormalDistanceWeight(params.normal_weight);
    seg.setMaxIterations(params.max_iterations);
    seg.setDistanceThreshold(params.plane_distance);
    seg.setInputCloud(coarse);
    seg.setInputNormals(normals);
    seg.setIndices(order);
    seg.segment(ransac_inliers, coeffs);
  }
  if (coeffs.values.size() != 4 || ransac_inliers.indices.size() < static_cast<std::size_t>(params.min_plane_inliers)) {
    result.reason = "no table: the best plane has " + std::to_string(ransac_inliers.indices.size()) +
                    " inlier voxels, fewer than min_plane_inliers " + std::to_string(params.min_plane_inliers);
    return result;
  }
  // The table is the largest connected patch of the plane's inliers, so that stray
  // coplanar points elsewhere do not stretch its hull.
  {
    pcl::IndicesPtr inl(new pcl::Indices(ransac_inliers.indices));
    const auto patches = cloud_clusters(coarse, inl, 3.0 * params.plane_voxel, 1, method);
    if (!patches.empty()) ransac_inliers = patches.front();  // sorted largest first
  }
  if (ransac_inliers.indices.size() < static_cast<std::size_t>(params.min_plane_inliers)) {
    result.reason = "no table: the largest patch of the plane has " + std::to_string(ransac_inliers.indices.size()) +
                    " inlier voxels, fewer than min_plane_inliers " + std::to_string(params.min_plane_inliers);
    return result;
  }

  TablePlane& t = result.table;
  {
    Eigen::Vector3d nrm(coeffs.values[0], coeffs.values[1], coeffs.values[2]);
    double d = coeffs.values[3];
    const double len = nrm.norm();
    nrm /= len;
    d /= len;
    const Eigen::Vector3d o(sensor_origin[0], sensor_origin[1], sensor_origin[2]);
    if (nrm.dot(o) + d < 0) {
      nrm = -nrm;
      d = -d;
    }
    t.coefficients = {nrm.x(), nrm.y(), nrm.z(), d};
    t.normal = {nrm.x(), nrm.y(), nrm.z()};
    // Centroid and in-plane principal axis of the table voxels.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i : ransac_inliers.indices) mean += coarse->points[static_cast<std::size_t>(i)].getVector3fMap().cast<double>();
    mean /= static_cast<double>(ransac_inliers.indices.size());
    mean -= (nrm.dot(mean) + d) * nrm;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i : ransac_inliers.indices) {
      Eigen::Vector3d q = coarse->points[static_cast<std::size_t>(i)].getVector3fMap().cast<double>() - mean;
      q -= q.dot(nrm) * nrm;
      cov += q * q.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d u = eig.eigenvectors().col(2);
    u -= u.dot(nrm) * nrm;
    u.normalize();
    // A sign that does not depend on the solver: the largest component positive.
    int big = 0;
    for (int a = 1; a < 3; ++a)
      if (std::abs(u[a]) > std::abs(u[big]) + 1e-12) big = a;
    if (u[big] < 0) u = -u;
    const Eigen::Vector3d v = nrm.cross(u);
    t.origin = {mean.x(), mean.y(), mean.z()};
    t.axis_u = {u.x(), u.y(), u.z()};
    t.axis_v = {v.x(), v.y(), v.z()};
  }
  t.ransac_inliers = ransac_inliers.indices.size();
  {
    std::vector<std::array<double, 2>> uv;
    uv.reserve(ransac_inliers.indices.size());
    for (int i : ransac_inliers.indices) {
      const pcl::PointXYZ& p = coarse->points[static_cast<std::size_t>(i)];
      const double q[3] = {p.x, p.y, p.z};
      uv.push_back(t.plane_uv(q));
    }
    const std::vector<std::array<double, 2>> hull = convex_hull(uv);
    for (const auto& h : hull)
      for (int a = 0; a < 3; ++a) t.hull.push_back(t.origin[a] + h[0] * t.axis_u[a] + h[1] * t.axis_v[a]);
  }
  std::vector<std::array<double, 2>> poly;
  for (std::size_t k = 0; k < t.hull.size() / 3; ++k) poly.push_back(t.plane_uv(&t.hull[3 * k]));

  // 2. Table points and object candidates among all input points.
  std::vector<std::size_t> candidates;
  t.extent = {INFINITY, -INFINITY, INFINITY, -INFINITY};
  for (std::size_t i : valid) {
    const double* p = &cloud.xyz[3 * i];
    const double h = t.height(p);
    if (h >= params.max_object_height || h <= -params.min_object_height) continue;
    const auto uv = t.plane_uv(p);
    if (!inside_convex(poly, uv[0], uv[1])) continue;
    if (h < params.min_object_height) {
      t.inliers.push_back(i);
      t.extent = {std::min(t.extent[0], uv[0]), std::max(t.extent[1], uv[0]), std::min(t.extent[2], uv[1]),
                  std::max(t.extent[3], uv[1])};
    } else {
      candidates.push_back(i);
    }
  }
  result.has_table = true;
  if (candidates.empty()) {
    result.reason = "no object above the table: no point between min_object_height and max_object_height over its hull";
    return result;
  }

  // 3. Objects: a fine voxel grid, statistical outlier removal, Euclidean clusters.
  const PointCloud::Ptr cand = to_pcl(cloud.xyz, candidates);
  const PointCloud::Ptr fine = voxelize(cand, params.cluster_voxel);
  pcl::IndicesPtr kept(new pcl::Indices);
  if (fine->size() > static_cast<std::size_t>(params.sor_mean_k)) {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(fine);
    sor.setMeanK(params.sor_mean_k);
    sor.setStddevMulThresh(params.sor_std);
    sor.filter(*kept);
  } else {
    for (std::size_t i = 0; i < fine->size(); ++i) kept->push_back(static_cast<int>(i));
  }
  const auto clusters = cloud_clusters(fine, kept, params.cluster_tolerance, params.min_cluster_points, method);
  if (clusters.empty()) {
    result.reason = "no object above the table: " + std::to_string(kept->size()) +
                    " object voxels form no cluster of min_cluster_points " + std::to_string(params.min_cluster_points);
    return result;
  }
  // Back from voxels to the input points: each candidate joins its voxel's cluster.
  const float inv = 1.0f / static_cast<float>(params.cluster_voxel);
  std::unordered_map<VoxelKey, int, VoxelKeyHash> voxel_cluster;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (int i : clusters[c].indices) {
      const pcl::PointXYZ& p = fine->points[static_cast<std::size_t>(i)];
      voxel_cluster[voxel_of(p.x, p.y, p.z, inv)] = static_cast<int>(c);
    }
  std::vector<ObjectCluster> objects(clusters.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const pcl::PointXYZ& p = cand->points[k];
    const auto it = voxel_cluster.find(voxel_of(p.x, p.y, p.z, inv));
    if (it != voxel_cluster.end()) objects[static_cast<std::size_t>(it->second)].indices.push_back(candidates[k]);
  }
  for (ObjectCluster& o : objects) {
    o.aabb_min = o.table_min = {INFINITY, INFINITY, INFINITY};
    o.aabb_max = o.table_max = {-INFINITY, -INFINITY, -INFINITY};
    o.centroid = {0, 0, 0};
    for (std::size_t i : o.indices) {
      const double* p = &cloud.xyz[3 * i];
      const auto uv = t.plane_uv(p);
      const double tp[3] = {uv[0], uv[1], t.height(p)};
      for (int a = 0; a < 3; ++a) {
        o.points.push_back(p[a]);
        o.centroid[a] += p[a];
        o.aabb_min[a] = std::min(o.aabb_min[a], p[a]);
        o.aabb_max[a] = std::max(o.aabb_max[a], p[a]);
        o.table_min[a] = std::min(o.table_min[a], tp[a]);
        o.table_max[a] = std::max(o.table_max[a], tp[a]);
      }
    }
    for (int a = 0; a < 3; ++a) o.centroid[a] /= static_cast<double>(std::max<std::size_t>(o.indices.size(), 1));
    o.distance = std::hypot(o.centroid[0] - sensor_origin[0], o.centroid[1] - sensor_origin[1],
                            o.centroid[2] - sensor_origin[2]);
  }
  objects.erase(std::remove_if(objects.begin(), objects.end(), [](const ObjectCluster& o) { return o.indices.empty(); }),
                objects.end());
  std::stable_sort(objects.begin(), objects.end(),
                   [](const ObjectCluster& a, const ObjectCluster& b) { return a.distance < b.distance; });
  result.objects = std::move(objects);
  return result;
}

}  // namespace detail

}  // namespace pretouch::perception
