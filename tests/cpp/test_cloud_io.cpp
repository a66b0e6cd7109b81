#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "temp_path.hpp"

#include "pretouch/perception/cloud_io.hpp"

using namespace pretouch::perception;


TEST(CloudIo, OrganizedRoundTripKeepsLayoutAndNaN) {
  Cloud c;
  c.width = 3;
  c.height = 2;
  for (int i = 0; i < 6; ++i) {
    c.xyz.push_back(0.1 * i);
    c.xyz.push_back(-0.2 * i);
    c.xyz.push_back(0.8 + 0.01 * i);
  }
  c.xyz[3 * 4 + 2] = NAN;  // a missing return
  for (bool binary : {true, false}) {
    const std::string path = temp_path(binary ? "cloud_bin.pcd" : "cloud_ascii.pcd");
    save_pcd(path, c, binary);
    pcl::PointCloud<pcl::PointXYZ> pc;  // PCL reads it as its own
    ASSERT_EQ(pcl::io::loadPCDFile(path, pc), 0);
    EXPECT_EQ(pc.width, 3u);
    EXPECT_EQ(pc.height, 2u);
    EXPECT_FALSE(pc.is_dense);
    const Cloud back = load_pcd(path);
    ASSERT_EQ(back.size(), 6u);
    EXPECT_TRUE(std::isnan(back.xyz[3 * 4 + 2]));
    EXPECT_NEAR(back.xyz[3 * 5], 0.5, 1e-6);  // stored as float
  }
}

TEST(CloudIo, RejectsBadShapesAndPaths) {
  Cloud c;
  c.xyz = {1, 2, 3};
  c.width = 2;
  EXPECT_THROW(save_pcd(temp_path("bad.pcd"), c), std::invalid_argument);
  EXPECT_THROW(load_pcd(temp_path("missing.pcd")), std::invalid_argument);
}
