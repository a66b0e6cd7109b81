#include "pretouch/perception/cloud_io.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

#include "pretouch/common/check.hpp"

namespace pretouch::perception {

void save_pcd(const std::string& path, const Cloud& cloud, bool binary) {
  if (cloud.xyz.size() % 3 != 0) fail_argument("points", "shaped (N, 3)", cloud.xyz.size());
  if (cloud.width * cloud.height != cloud.size())
    fail_argument("width", "such that width * height is the number of points", cloud.width);
  pcl::PointCloud<pcl::PointXYZ> pc;
  pc.width = static_cast<std::uint32_t>(cloud.width);
  pc.height = static_cast<std::uint32_t>(cloud.height);
  pc.points.resize(cloud.size());
  bool dense = true;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointXYZ& p = pc.points[i];
    p.x = static_cast<float>(cloud.xyz[3 * i]);
    p.y = static_cast<float>(cloud.xyz[3 * i + 1]);
    p.z = static_cast<float>(cloud.xyz[3 * i + 2]);
    dense = dense && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
  pc.is_dense = dense;
  pcl::PCDWriter writer;
  if (writer.write(path, pc, binary) != 0)
    fail_argument("path", "a writable file", "'" + path + "'");
}

Cloud load_pcd(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> pc;
  pcl::PCDReader reader;
  if (reader.read(path, pc) != 0)
    fail_argument("path", "a readable PCD file with x, y, z fields", "'" + path + "'");
  Cloud cloud;
  cloud.width = pc.width;
  cloud.height = pc.height;
  cloud.xyz.resize(3 * pc.size());
  for (std::size_t i = 0; i < pc.size(); ++i) {
    cloud.xyz[3 * i] = pc.points[i].x;
    cloud.xyz[3 * i + 1] = pc.points[i].y;
    cloud.xyz[3 * i + 2] = pc.points[i].z;
  }
  return cloud;
}

}  // namespace pretouch::perception
