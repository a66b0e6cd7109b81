#pragma once
/// \file cloud_io.hpp
/// Point clouds to and from PCD files through PCL's own reader and writer, so that
/// pcl_viewer and every PCL tool read what we write. Organized clouds (a depth camera's
/// width x height grid) keep their layout; a missing return is NaN in x, y and z.

#include <cstddef>
#include <string>
#include <vector>

namespace pretouch::perception {

/// A cloud of points as a flat array: xyz[3 i + 0..2] is point i [m].
struct Cloud {
  std::vector<double> xyz;
  std::size_t width = 0;   ///< points per row (= size for an unorganized cloud)
  std::size_t height = 1;  ///< rows (1 for an unorganized cloud)
  std::size_t size() const { return xyz.size() / 3; }
};

/// Writes a PCD file (binary or ASCII) of pcl::PointXYZ. width * height must equal the
/// number of points.
void save_pcd(const std::string& path, const Cloud& cloud, bool binary = true);

/// Reads a PCD file holding at least x, y, z fields.
Cloud load_pcd(const std::string& path);

}  // namespace pretouch::perception
