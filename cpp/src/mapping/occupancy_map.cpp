#include "pretouch/mapping/occupancy_map.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "guard.hpp"
#include "pretouch/common/check.hpp"
#include "scan_integrator.hpp"

namespace pretouch::mapping {
namespace {

using Clock = std::chrono::steady_clock;

void require_point(const char* name, const Point3& p) {
  if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
    fail_argument(name, "finite in x, y and z", "a non-finite coordinate");
}

void require_probability(const char* name, double p, double lo, double hi) {
  if (!(p > lo && p < hi)) {
    std::ostringstream rule;
    rule << "in (" << lo << ", " << hi << ")";
    fail_argument(name, rule.str().c_str(), p);
  }
}

std::string in_row(const std::string& value, std::size_t row) { return value + " in row " + std::to_string(row); }

// For the valid pixels of an organized frame (in order), whether each is on the outline of
// the seen region: at the image border, next to a no-return, or across a range step larger
// than `step` [m] from a 4-neighbour (a silhouette).
std::vector<std::uint8_t> outline_pixels(const double* xyz, std::size_t n, std::size_t width, const Point3& origin,
                                         double step) {
  const std::size_t height = n / width;
  std::vector<double> range(n, -1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = xyz[3 * i] - origin.x, y = xyz[3 * i + 1] - origin.y, z = xyz[3 * i + 2] - origin.z;
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) range[i] = std::sqrt(x * x + y * y + z * z);
  }
  std::vector<std::uint8_t> out;
  out.reserve(n);
  for (std::size_t r = 0; r < height; ++r)
    for (std::size_t c = 0; c < width; ++c) {
      const std::size_t i = r * width + c;
      if (range[i] < 0.0) continue;
      bool edge = r == 0 || c == 0 || r + 1 == height || c + 1 == width;
      if (!edge)
        for (const std::size_t j : {i - 1, i + 1, i - width, i + width})
          if (range[j] < 0.0 || std::fabs(range[j] - range[i]) > step) edge = true;
      out.push_back(edge ? 1 : 0);
    }
  return out;
}

}  // namespace

std::uint64_t MapComparison::known_cells() const {
  std::uint64_t n = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (a || b) n += counts[a][b];
  return n;
}
std::uint64_t MapComparison::same_state() const { return counts[1][1] + counts[2][2]; }
double MapComparison::agreement() const {
  const std::uint64_t n = known_cells();
  return n ? double(same_state()) / double(n) : 1.0;
}

OccupancyMap::OccupancyMap(const MapParams& params) : params_(params), busy_(std::make_unique<std::atomic<int>>(0)) {
  params_.validate();
  tree_ = std::make_unique<octomap::OcTree>(params_.resolution);
  apply_params_to_tree();
}

OccupancyMap::OccupancyMap(double resolution) : busy_(std::make_unique<std::atomic<int>>(0)) {
  require_positive("resolution", resolution);
  params_.resolution = resolution;
  tree_ = std::make_unique<octomap::OcTree>(resolution);
  apply_params_to_tree();
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

void OccupancyMap::apply_params_to_tree() {
  tree_->setProbHit(params_.kinect_hit);
  tree_->setProbMiss(params_.kinect_miss);
  tree_->setClampingThresMin(params_.clamping_min);
  tree_->setClampingThresMax(params_.clamping_max);
  tree_->setOccupancyThres(params_.occupancy_threshold);
}

double OccupancyMap::resolution() const { return tree_->getResolution(); }

double OccupancyMap::key_range() const { return 32768.0 * tree_->getResolution(); }

void OccupancyMap::set_sensor_model(double hit, double miss) {
  WriteGuard guard(*this);
  require_probability("hit_probability", hit, 0.5, 1.0);
  require_probability("miss_probability", miss, 0.0, 0.5);
  params_.kinect_hit = hit;
  params_.kinect_miss = miss;
  apply_params_to_tree();
}

void OccupancyMap::set_clamping(double min_p, double max_p) {
  WriteGuard guard(*this);
  require_probability("min_probability", min_p, 0.0, 0.5);
  require_probability("max_probability", max_p, 0.5, 1.0);
  params_.clamping_min = min_p;
  params_.clamping_max = max_p;
  apply_params_to_tree();
}

ScanStats OccupancyMap::insert_scan(const std::vector<Point3>& points, const Point3& origin) {
  return insert_scan(reinterpret_cast<const double*>(points.data()), points.size(), origin, false);
}

ScanStats OccupancyMap::insert_scan(const std::vector<Point3>& points, const Point3& origin, double max_range) {
  if (std::isnan(max_range)) fail_argument("max_range", "a number (< 0 for unlimited)", max_range);
  const double saved = params_.max_range;
  params_.max_range = max_range;
  try {
    ScanStats s = insert_scan(points, origin);
    params_.max_range = saved;
    return s;
  } catch (...) {
    params_.max_range = saved;
    throw;
  }
}

ScanStats OccupancyMap::insert_scan(const double* xyz, std::size_t n, const Point3& origin, bool allow_nan,
                                    std::size_t width) {
  static_assert(sizeof(Point3) == 3 * sizeof(double), "Point3 must be three packed doubles");
  WriteGuard guard(*this);
  const auto start = Clock::now();
  ScanStats stats;
  require_point("origin", origin);
  const double range = key_range();
  std::ostringstream rule;
  rule << "within OctoMap's key range [" << -range << ", " << range << ") m in x, y and z (32768 cells of "
       << resolution() << " m each way)";
  // coordToKeyChecked's rule, tested before OctoMap sees the point (it would print a warning
  // and drop it).
  auto in_range = [&](float v) { return double(v) >= -range && double(v) < range; };
  auto check = [&](const char* name, float x, float y, float z, const char* suffix) {
    if (!(in_range(x) && in_range(y) && in_range(z))) {
      std::ostringstream got;
      got << "(" << x << ", " << y << ", " << z << ")" << suffix;
      fail_argument(name, rule.str().c_str(), got.str());
    }
  };
  const float ox = float(origin.x), oy = float(origin.y), oz = float(origin.z);
  check("origin", ox, oy, oz, "");
  if (width > 0 && n % width != 0)
    fail_argument("width", ("a divisor of the point count " + std::to_string(n)).c_str(), width);
  std::vector<float> pts;
  pts.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) {
      if (allow_nan && (std::isnan(x) || std::isnan(y) || std::isnan(z))) {
        ++stats.no_return;
        continue;
      }
      fail_argument("points",
                    allow_nan ? "finite or NaN (no return)" : "finite (an organized (H, W, 3) cloud may hold NaN for no return)",
                    in_row(std::isnan(x) || std::isnan(y) || std::isnan(z) ? "NaN" : "inf", i));
    }
    if (!(in_range(float(x)) && in_range(float(y)) && in_range(float(z))))
      check("points", float(x), float(y), float(z), in_row("", i).c_str());
    pts.push_back(float(x));
    pts.push_back(float(y));
    pts.push_back(float(z));
  }
  stats.points = pts.size() / 3;
  const octomap::point3d o(ox, oy, oz);
  bool done = false;
  if (params_.insert_method == InsertMethod::kFast) {
    detail::Organized image;
    if (width > 0 && params_.early_stop > 0) image.outline = outline_pixels(xyz, n, width, origin, 4.0 * resolution());
    const detail::FastScanCounts c =
        detail::fast_insert(*tree_, pts.data(), stats.points, o, params_.max_range, params_.early_stop, image,
                            params_.threads);
    if (c.done) {
      done = true;
      stats.method = InsertMethod::kFast;
      stats.rays = c.rays;
      stats.free_cells = c.free_cells;
      stats.occupied_cells = c.occupied_cells;
    }
  }
  if (!done) {
    octomap::Pointcloud cloud;
    cloud.reserve(stats.points);
    for (std::size_t i = 0; i < stats.points; ++i) cloud.push_back(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
    tree_->insertPointCloud(cloud, o, params_.max_range);
    stats.method = InsertMethod::kOctomap;
    stats.rays = stats.points;
  }
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return stats;
}

void OccupancyMap::add_log_odds(const Point3& p, double log_odds) {
  WriteGuard guard(*this);
  require_point("point", p);
  require_finite("log_odds", log_odds);
  if (!(std::fabs(p.x) < key_range() && std::fabs(p.y) < key_range() && std::fabs(p.z) < key_range()))
    fail_argument("point", "within OctoMap's key range", "a coordinate outside it");
  tree_->updateNode(octomap::point3d(float(p.x), float(p.y), float(p.z)), float(log_odds));
}

double OccupancyMap::probability(const Point3& p, double unknown) const {
  double out = 0.0;
  probabilities(&p.x, 1, unknown, &out);
  return out;
}

void OccupancyMap::probabilities(const double* xyz, std::size_t n, double unknown, double* out) const {
  ReadGuard guard(*this);
  if (!(unknown >= 0.0 && unknown <= 1.0)) fail_argument("unknown", "in [0, 1]", unknown);
  for (std::size_t i = 0; i < n; ++i) {
    const Point3 p{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
    require_point("points", p);
    // Through float coordinates, as every update (OctoMap's point3d) goes: a point on a cell
    // boundary then finds the cell it was inserted into.
    octomap::OcTreeKey key;
    const octomap::OcTreeNode* node = nullptr;
    if (tree_->coordToKeyChecked(octomap::point3d(float(p.x), float(p.y), float(p.z)), key)) node = tree_->search(key);
    out[i] = node ? node->getOccupancy() : unknown;
  }
}

ProbabilisticCloud OccupancyMap::probabilistic_cloud() const {
  return probabilistic_cloud(params_.occupancy_threshold, params_.threshold_inclusive);
}

namespace {

// Appends the finest cells of leaf `it` (pruned leaves expanded, x fastest) with p above
// the threshold and, when `box` is given, centres in the closed box {lo, hi}.
template <class Iterator>
void append_leaf(const Iterator& it, double res, double threshold, bool inclusive, const Point3* box,
                 ProbabilisticCloud& cloud) {
  const double p = it->getOccupancy();
  if (!(p > threshold || (inclusive && p == threshold))) return;
  const int side = int(std::lround(it.getSize() / res));
  const octomap::point3d c = it.getCoordinate();
  const double x0 = c.x() - 0.5 * it.getSize() + 0.5 * res, y0 = c.y() - 0.5 * it.getSize() + 0.5 * res,
               z0 = c.z() - 0.5 * it.getSize() + 0.5 * res;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        const Point3 q{x0 + i * res, y0 + j * res, z0 + k * res};
        if (box && !(q.x >= box[0].x && q.x <= box[1].x && q.y >= box[0].y && q.y <= box[1].y && q.z >= box[0].z &&
                     q.z <= box[1].z))
          continue;
        cloud.centers.push_back(q);
        cloud.probability.push_back(p);
      }
}

}  // namespace

ProbabilisticCloud OccupancyMap::probabilistic_cloud(double threshold, bool inclusive) const {
  ReadGuard guard(*this);
  if (!(threshold >= 0.0 && threshold < 1.0)) fail_argument("threshold", "in [0, 1)", threshold);
  ProbabilisticCloud cloud;
  const double res = tree_->getResolution();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it)
    append_leaf(it, res, threshold, inclusive, nullptr, cloud);
  return cloud;
}

ProbabilisticCloud OccupancyMap::probabilistic_cloud_in_box(const Point3& lo, const Point3& hi, double threshold,
                                                            bool inclusive) const {
  ReadGuard guard(*this);
  if (!(threshold >= 0.0 && threshold < 1.0)) fail_argument("threshold", "in [0, 1)", threshold);
  const double l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
  for (int a = 0; a < 3; ++a)
    if (!(l[a] <= h[a])) {  // also false for a NaN bound
      std::ostringstream v;
      v << "lo (" << lo.x << ", " << lo.y << ", " << lo.z << "), hi (" << hi.x << ", " << hi.y << ", " << hi.z << ")";
      fail_argument("box", "lo <= hi on every axis, without NaN", v.str());
    }
  ProbabilisticCloud cloud;
  const double res = tree_->getResolution();
  // The key box is one cell wider than the box on every side (clamped to the tree), so it
  // holds every leaf with a cell centre in the box whatever the rounding; the exact test is
  // append_leaf's on the same double centres as the whole-map query.
  const double half = double(1u << (tree_->getTreeDepth() - 1));  // OctoMap's tree_max_val
  const double top = 2.0 * half - 1.0;
  auto key = [&](double v) {
    const double k = std::floor(v / res) + half;
    return octomap::key_type(std::clamp(k, 0.0, top));
  };
  const octomap::OcTreeKey kmin(key(lo.x - res), key(lo.y - res), key(lo.z - res));
  const octomap::OcTreeKey kmax(key(hi.x + res), key(hi.y + res), key(hi.z + res));
  const Point3 box[2] = {lo, hi};
  for (auto it = tree_->begin_leafs_bbx(kmin, kmax), end = tree_->end_leafs_bbx(); it != end; ++it)
    append_leaf(it, res, threshold, inclusive, box, cloud);
  return cloud;
}

std::size_t OccupancyMap::leaf_count() const {
  ReadGuard guard(*this);
  return tree_->getNumLeafNodes();
}

void OccupancyMap::write_binary(const std::string& path) const {
  ReadGuard guard(*this);
  std::ofstream file(path, std::ios::binary);
  if (!file || !tree_->writeBinaryConst(file)) fail_argument("path", "a writable file", "'" + path + "'");
}

OccupancyMap OccupancyMap::read_binary(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) fail_argument("path", "a readable .bt file", "'" + path + "'");
  OccupancyMap map(0.1);
  if (!map.tree_->readBinary(file)) fail_argument("path", "an OctoMap binary (.bt) file", "'" + path + "'");
  map.params_.resolution = map.tree_->getResolution();
  map.apply_params_to_tree();
  return map;
}

void OccupancyMap::write_full(const std::string& path) const {
  ReadGuard guard(*this);
  std::ofstream file(path, std::ios::binary);
  if (!file || !tree_->write(file)) fail_argument("path", "a writable file", "'" + path + "'");
}

OccupancyMap OccupancyMap::read_full(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) fail_argument("path", "a readable .ot file", "'" + path + "'");
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(file));
  auto* oc = dynamic_cast<octomap::OcTree*>(tree.get());
  if (!oc) fail_argument("path", "an OctoMap full (.ot) file of an OcTree", "'" + path + "'");
  tree.release();
  OccupancyMap map(oc->getResolution());
  map.tree_.reset(oc);
  map.apply_params_to_tree();
  return map;
}

namespace {

void compare_nodes(const octomap::OcTree& ta, const octomap::OcTreeNode* a, const octomap::OcTree& tb,
                   const octomap::OcTreeNode* b, int level, MapComparison& out) {
  if (!a && !b) return;
  const bool a_leaf = !a || !ta.nodeHasChildren(a);
  const bool b_leaf = !b || !tb.nodeHasChildren(b);
  if (a_leaf && b_leaf) {
    const int sa = a ? (ta.isNodeOccupied(a) ? 2 : 1) : 0;
    const int sb = b ? (tb.isNodeOccupied(b) ? 2 : 1) : 0;
    out.counts[sa][sb] += std::uint64_t(1) << (3 * level);
    return;
  }
  for (unsigned c = 0; c < 8; ++c) {
    // A leaf stands for all its children.
    const octomap::OcTreeNode* ca = a_leaf ? a : (ta.nodeChildExists(a, c) ? ta.getNodeChild(a, c) : nullptr);
    const octomap::OcTreeNode* cb = b_leaf ? b : (tb.nodeChildExists(b, c) ? tb.getNodeChild(b, c) : nullptr);
    compare_nodes(ta, ca, tb, cb, level - 1, out);
  }
}

}  // namespace

MapComparison OccupancyMap::compare(const OccupancyMap& a, const OccupancyMap& b) {
  ReadGuard ga(a), gb(b);
  if (a.resolution() != b.resolution())
    fail_argument("b", ("a map of a's resolution " + std::to_string(a.resolution()) + " m").c_str(), b.resolution());
  MapComparison out;
  compare_nodes(*a.tree_, a.tree_->getRoot(), *b.tree_, b.tree_->getRoot(), int(a.tree_->getTreeDepth()), out);
  return out;
}

}  // namespace pretouch::mapping
