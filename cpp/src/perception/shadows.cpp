#include "pretouch/perception/shadows.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "geometry.hpp"
#include "pretouch/common/check.hpp"

namespace pretouch::perception {

namespace {

// The fitted rays are trusted up to this median angle to the points [rad]: a pinhole
// camera's cloud fits to well under a milliradian; a cloud that is not one (resampled,
// stitched) does not.
constexpr double kMaxRayError = 0.01;

bool is_missing(const double* p) { return std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2]); }

}  // namespace

void ShadowParams::validate() const {
  require_positive("resolution", resolution);
  require_positive("observed_radius", observed_radius);
  require_positive("cluster_tolerance", cluster_tolerance);
  if (min_cluster_points < 1) fail_argument("min_cluster_points", "an integer >= 1", min_cluster_points);
  if (max_grid_nodes < 1) fail_argument("max_grid_nodes", "an integer >= 1", max_grid_nodes);
}

PixelRays fit_pixel_rays(const Cloud& cloud, const std::array<double, 3>& origin) {
  if (!cloud.organized() || cloud.width * cloud.height != cloud.size())
    fail_argument("cloud", "organized (height > 1) to fit pixel rays", cloud.height);
  const double w = static_cast<double>(cloud.width), h = static_cast<double>(cloud.height);
  const double s = std::max(w, h);
  // Normalized pixel coordinates keep the 9 x 9 system well conditioned.
  Eigen::Matrix3d norm;
  norm << 1 / s, 0, -0.5 * w / s, 0, 1 / s, -0.5 * h / s, 0, 0, 1;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) valid += !is_missing(&cloud.xyz[3 * i]);
  if (valid < 8) fail_argument("cloud", "an organized cloud with >= 8 valid pixels to fit pixel rays", valid);
  const std::size_t stride = std::max<std::size_t>(1, valid / 20000);
  Eigen::Matrix<double, 9, 9> mtm = Eigen::Matrix<double, 9, 9>::Zero();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> samples;  // (m, d)
  std::size_t seen = 0;
  const Eigen::Vector3d o(origin[0], origin[1], origin[2]);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double* p = &cloud.xyz[3 * i];
    if (is_missing(p) || (seen++ % stride) != 0) continue;
    Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - o;
    if (d.norm() <= 0) continue;
    d.normalize();
    const Eigen::Vector3d m = norm * Eigen::Vector3d(static_cast<double>(i % cloud.width),
                                                     static_cast<double>(i / cloud.width), 1.0);
    Eigen::Matrix3d x;
    x << 0, -d.z(), d.y(), d.z(), 0, -d.x(), -d.y(), d.x(), 0;
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix<double, 9, 1> row;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) row[3 * a + b] = x(k, a) * m[b];
      mtm += row * row.transpose();
    }
    samples.emplace_back(m, d);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(mtm);
  const Eigen::Matrix<double, 9, 1> a = eig.eigenvectors().col(0);
  Eigen::Matrix3d an;
  an << a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8];
  std::size_t forward = 0;
  for (const auto& [m, d] : samples) forward += (an * m).dot(d) > 0;
  if (2 * forward < samples.size()) an = -an;
  std::vector<double> err;
  err.reserve(samples.size());
  for (const auto& [m, d] : samples) {
    const Eigen::Vector3d r = (an * m).normalized();
    err.push_back(std::atan2(r.cross(d).norm(), r.dot(d)));
  }
  std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
  PixelRays rays;
  const Eigen::Matrix3d ap = an * norm;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rays.a[static_cast<std::size_t>(3 * r + c)] = ap(r, c);
  rays.median_error = err[err.size() / 2];
  rays.fitted = samples.size();
  return rays;
}

TableShadows find_table_shadows(const Cloud& cloud, const TabletopResult& seg, const ShadowParams& params) {
  params.validate();
  if (!seg.has_table) fail_argument("segmentation", "a result with a table", "'" + seg.reason + "'");
  const TablePlane& t = seg.table;
  const std::size_t n = cloud.size();
  for (std::size_t i : t.inliers)
    if (i >= n) fail_argument("cloud", "the cloud that was segmented (table inlier beyond its size)", n);
  TableShadows out;
  if (t.inliers.empty() || !(t.extent[1] >= t.extent[0])) {
    out.reason = "no shadow: the table has no observed points";
    return out;
  }
  const double res = params.resolution;
  const double u0 = t.extent[0], v0 = t.extent[2];
  const double nu_d = std::floor((t.extent[1] - u0) / res) + 1, nv_d = std::floor((t.extent[3] - v0) / res) + 1;
  if (nu_d * nv_d > static_cast<double>(params.max_grid_nodes)) {
    std::ostringstream s;
    s << "a resolution giving at most max_grid_nodes " << params.max_grid_nodes << " nodes over the table's "
      << (t.extent[1] - u0) << " m x " << (t.extent[3] - v0) << " m extent (it gives " << nu_d * nv_d << ")";
    fail_argument("resolution", s.str().c_str(), res);
  }
  const std::size_t nu = static_cast<std::size_t>(nu_d), nv = static_cast<std::size_t>(nv_d);
  std::vector<std::array<double, 2>> poly;
  for (std::size_t k = 0; k < t.hull.size() / 3; ++k) poly.push_back(t.plane_uv(&t.hull[3 * k]));

  // Observed table points, bucketed in cells of observed_radius (compressed rows).
  const double cell = params.observed_radius;
  if ((std::floor((t.extent[1] - u0) / cell) + 1) * (std::floor((t.extent[3] - v0) / cell) + 1) >
      static_cast<double>(params.max_grid_nodes)) {
    std::ostringstream s;
    s << "large enough for at most max_grid_nodes " << params.max_grid_nodes << " cells over the table's extent";
    fail_argument("observed_radius", s.str().c_str(), cell);
  }
  const std::size_t cu = static_cast<std::size_t>(std::floor((t.extent[1] - u0) / cell)) + 1;
  const std::size_t cv = static_cast<std::size_t>(std::floor((t.extent[3] - v0) / cell)) + 1;
  std::vector<std::array<double, 2>> seen_uv;
  seen_uv.reserve(t.inliers.size());
  for (std::size_t i : t.inliers) seen_uv.push_back(t.plane_uv(&cloud.xyz[3 * i]));
  auto cell_of = [&](const std::array<double, 2>& uv) {
    const std::size_t a = std::min(cu - 1, static_cast<std::size_t>(std::max(0.0, std::floor((uv[0] - u0) / cell))));
    const std::size_t b = std::min(cv - 1, static_cast<std::size_t>(std::max(0.0, std::floor((uv[1] - v0) / cell))));
    return a * cv + b;
  };
  std::vector<std::size_t> start(cu * cv + 1, 0), order(seen_uv.size());
  for (const auto& uv : seen_uv) ++start[cell_of(uv) + 1];
  for (std::size_t c = 0; c < cu * cv; ++c) start[c + 1] += start[c];
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < seen_uv.size(); ++k) order[fill[cell_of(seen_uv[k])]++] = k;
  }
  auto observed_near = [&](double u, double v) {
    const long a = static_cast<long>(std::floor((u - u0) / cell)), b = static_cast<long>(std::floor((v - v0) / cell));
    for (long da = -1; da <= 1; ++da)
      for (long db = -1; db <= 1; ++db) {
        const long x = a + da, y = b + db;
        if (x < 0 || y < 0 || x >= static_cast<long>(cu) || y >= static_cast<long>(cv)) continue;
        const std::size_t c = static_cast<std::size_t>(x) * cv + static_cast<std::size_t>(y);
        for (std::size_t k = start[c]; k < start[c + 1]; ++k) {
          const auto& q = seen_uv[order[k]];
          if ((q[0] - u) * (q[0] - u) + (q[1] - v) * (q[1] - v) <= cell * cell) return true;
        }
      }
    return false;
  };

  // No-return pixels: where their rays meet the table plane.
  std::vector<std::uint8_t> hit(nu * nv, 0);
  if (params.use_no_return_pixels && cloud.organized()) {
    PixelRays rays;
    bool ok = true;
    try {
      rays = fit_pixel_rays(cloud, seg.sensor_origin);
    } catch (const InputError& e) {
      ok = false;
      out.reason = std::string("no-return pixels not used: ") + e.what();
    }
    if (ok && rays.median_error > kMaxRayError) {
      ok = false;
      std::ostringstream s;
      s << "no-return pixels not used: the cloud is not a pinhole image seen from the sensor origin (median ray error "
        << rays.median_error << " rad)";
      out.reason = s.str();
    }
    if (ok) {
      out.used_no_return_pixels = true;
      const Eigen::Vector3d o(seg.sensor_origin[0], seg.sensor_origin[1], seg.sensor_origin[2]);
      const Eigen::Vector3d nrm(t.normal[0], t.normal[1], t.normal[2]);
      const double side = nrm.dot(o) + t.coefficients[3];
      Eigen::Matrix3d a;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a(r, c) = rays.a[static_cast<std::size_t>(3 * r + c)];
      for (std::size_t i = 0; i < n; ++i) {
        if (!is_missing(&cloud.xyz[3 * i])) continue;
        const Eigen::Vector3d dir =
            a * Eigen::Vector3d(static_cast<double>(i % cloud.width), static_cast<double>(i / cloud.width), 1.0);
        const double denom = nrm.dot(dir);
        if (std::abs(denom) < 1e-12) continue;
        const double s = -side / denom;
        if (!(s > 0)) continue;
        const Eigen::Vector3d q = o + s * dir;
        const double qp[3] = {q.x(), q.y(), q.z()};
        const auto uv = t.plane_uv(qp);
        const double fu = std::round((uv[0] - u0) / res), fv = std::round((uv[1] - v0) / res);
        if (fu < 0 || fv < 0 || fu >= nu_d || fv >= nv_d) continue;
        hit[static_cast<std::size_t>(fu) * nv + static_cast<std::size_t>(fv)] = 1;
      }
    }
  }

  // Shadow nodes: inside the hull, and unseen or met by a no-return ray.
  pcl::PointCloud<pcl::PointXYZ>::Ptr nodes(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::array<double, 2>> node_uv;
  for (std::size_t a = 0; a < nu; ++a)
    for (std::size_t b = 0; b < nv; ++b) {
      const double u = u0 + static_cast<double>(a) * res, v = v0 + static_cast<double>(b) * res;
      if (!inside_convex(poly, u, v)) continue;
      ++out.grid_nodes;
      const bool from_ray = hit[a * nv + b] != 0;
      if (!from_ray && observed_near(u, v)) continue;
      node_uv.push_back({u, v});
      out.from_no_return.push_back(from_ray ? 1 : 0);
      for (int k = 0; k < 3; ++k) out.points.push_back(t.origin[k] + u * t.axis_u[k] + v * t.axis_v[k]);
      nodes->points.emplace_back(static_cast<float>(u), static_cast<float>(v), 0.0f);
    }
  nodes->width = static_cast<std::uint32_t>(nodes->size());
  nodes->height = 1;
  if (nodes->empty()) {
    out.reason = out.reason.empty() ? "no shadow: every table node was observed" : "no shadow; " + out.reason;
    out.object_shadow.assign(seg.objects.size(), -1);
    return out;
  }
  std::vector<pcl::PointIndices> found;
  {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(nodes);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(params.cluster_tolerance);
    ec.setMinClusterSize(params.min_cluster_points);
    ec.setMaxClusterSize(std::numeric_limits<int>::max());
    ec.setSearchMethod(tree);
    ec.setInputCloud(nodes);
    ec.extract(found);
  }
  for (const pcl::PointIndices& f : found) {
    ShadowCluster c;
    c.extent = {INFINITY, -INFINITY, INFINITY, -INFINITY};
    for (int k : f.indices) {
      const std::size_t i = static_cast<std::size_t>(k);
      c.indices.push_back(i);
      for (int a = 0; a < 3; ++a) {
        c.points.push_back(out.points[3 * i + a]);
        c.centroid[a] += out.points[3 * i + a];
      }
      c.extent = {std::min(c.extent[0], node_uv[i][0]), std::max(c.extent[1], node_uv[i][0]),
                  std::min(c.extent[2], node_uv[i][1]), std::max(c.extent[3], node_uv[i][1])};
      c.no_return_nodes += out.from_no_return[i];
    }
    for (double& x : c.centroid) x /= static_cast<double>(c.indices.size());
    out.clusters.push_back(std::move(c));
  }
  // The cluster nearest each object: the smallest in-plane gap between its nodes and the
  // object's footprint (its points projected on the table).
  out.object_shadow.assign(seg.objects.size(), -1);
  for (std::size_t o = 0; o < seg.objects.size(); ++o) {
    const ObjectCluster& obj = seg.objects[o];
    pcl::PointCloud<pcl::PointXYZ>::Ptr foot(new pcl::PointCloud<pcl::PointXYZ>);
    for (std::size_t k = 0; k < obj.points.size() / 3; ++k) {
      const auto uv = t.plane_uv(&obj.points[3 * k]);
      foot->points.emplace_back(static_cast<float>(uv[0]), static_cast<float>(uv[1]), 0.0f);
    }
    if (foot->empty()) continue;
    foot->width = static_cast<std::uint32_t>(foot->size());
    foot->height = 1;
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(foot);
    double best = INFINITY;
    pcl::Indices nn(1);
    std::vector<float> d2(1);
    for (std::size_t c = 0; c < out.clusters.size(); ++c) {
      double gap = INFINITY;
      for (std::size_t i : out.clusters[c].indices)
        if (tree.nearestKSearch(nodes->points[i], 1, nn, d2) == 1) gap = std::min(gap, std::sqrt(static_cast<double>(d2[0])));
      if (gap < best) {
        best = gap;
        out.object_shadow[o] = static_cast<int>(c);
      }
      if (gap < out.clusters[c].object_distance) {
        out.clusters[c].object_distance = gap;
        out.clusters[c].nearest_object = static_cast<int>(o);
      }
    }
  }
  if (out.clusters.empty()) {
    std::ostringstream s;
    s << "no shadow: " << nodes->size() << " unseen table nodes form no cluster of min_cluster_points "
      << params.min_cluster_points;
    out.reason = out.reason.empty() ? s.str() : s.str() + "; " + out.reason;
  }
  return out;
}

}  // namespace pretouch::perception
