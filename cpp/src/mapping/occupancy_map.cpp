#include "pretouch/mapping/occupancy_map.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <fstream>

#include "pretouch/common/check.hpp"

namespace pretouch::mapping {
namespace {

void require_point(const char* name, const Point3& p) {
  if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
    fail_argument(name, "finite in x, y and z", "a non-finite coordinate");
}

void require_probability(const char* name, double p, double lo, double hi) {
  if (!(p > lo && p < hi)) {
    std::string rule = "in (" + std::to_string(lo) + ", " + std::to_string(hi) + ")";
    fail_argument(name, rule.c_str(), p);
  }
}

}  // namespace

OccupancyMap::OccupancyMap(double resolution) {
  require_positive("resolution", resolution);
  tree_ = std::make_unique<octomap::OcTree>(resolution);
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

double OccupancyMap::resolution() const { return tree_->getResolution(); }

void OccupancyMap::set_sensor_model(double hit, double miss) {
  require_probability("hit_probability", hit, 0.5, 1.0);
  require_probability("miss_probability", miss, 0.0, 0.5);
  tree_->setProbHit(hit);
  tree_->setProbMiss(miss);
}

void OccupancyMap::set_clamping(double min_p, double max_p) {
  require_probability("min_probability", min_p, 0.0, 0.5);
  require_probability("max_probability", max_p, 0.5, 1.0);
  tree_->setClampingThresMin(min_p);
  tree_->setClampingThresMax(max_p);
}

void OccupancyMap::insert_scan(const std::vector<Point3>& points, const Point3& origin,
                               double max_range) {
  require_point("origin", origin);
  if (std::isnan(max_range)) fail_argument("max_range", "a number (< 0 for unlimited)", max_range);
  octomap::Pointcloud cloud;
  cloud.reserve(points.size());
  for (const Point3& p : points) {
    require_point("points", p);
    cloud.push_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
  }
  tree_->insertPointCloud(cloud, octomap::point3d(static_cast<float>(origin.x),
                                                  static_cast<float>(origin.y),
                                                  static_cast<float>(origin.z)),
                          max_range);
}

void OccupancyMap::add_log_odds(const Point3& p, double log_odds) {
  require_point("point", p);
  require_finite("log_odds", log_odds);
  tree_->updateNode(octomap::point3d(static_cast<float>(p.x), static_cast<float>(p.y),
                                     static_cast<float>(p.z)),
                    static_cast<float>(log_odds));
}

double OccupancyMap::probability(const Point3& p, double unknown) const {
  require_point("point", p);
  const octomap::OcTreeNode* node =
      tree_->search(static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z));
  return node ? node->getOccupancy() : unknown;
}

std::size_t OccupancyMap::leaf_count() const { return tree_->getNumLeafNodes(); }

void OccupancyMap::write_binary(const std::string& path) const {
  std::ofstream file(path, std::ios::binary);
  if (!file || !tree_->writeBinaryConst(file))
    fail_argument("path", "a writable file", "'" + path + "'");
}

OccupancyMap OccupancyMap::read_binary(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) fail_argument("path", "a readable .bt file", "'" + path + "'");
  OccupancyMap map(0.1);
  if (!map.tree_->readBinary(file))
    fail_argument("path", "an OctoMap binary (.bt) file", "'" + path + "'");
  return map;
}

}  // namespace pretouch::mapping
