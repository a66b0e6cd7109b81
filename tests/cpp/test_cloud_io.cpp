// PCD reading and writing: our reader against PCL's own on files PCL wrote, and each
// malformed file refused with its own PCDError (PCL 1.13's reader crashes on several).
#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "temp_path.hpp"

#include "pretouch/common/errors.hpp"
#include "pretouch/perception/cloud_io.hpp"

using namespace pretouch::perception;

namespace {

Cloud grid_cloud(std::size_t w, std::size_t h) {
  Cloud c;
  c.width = w;
  c.height = h;
  for (std::size_t i = 0; i < w * h; ++i) {
    c.xyz.push_back(0.1 * static_cast<double>(i));
    c.xyz.push_back(-0.2 * static_cast<double>(i));
    c.xyz.push_back(0.8 + 0.01 * static_cast<double>(i));
  }
  return c;
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The message of the PCDError that loading `bytes` raises ("" when none is thrown).
std::string error_of(const std::string& bytes) {
  try {
    parse_pcd(bytes, "t");
  } catch (const pretouch::PCDError& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";

}  // namespace

TEST(CloudIo, OrganizedRoundTripKeepsLayoutAndNaNInEveryFormat) {
  Cloud c = grid_cloud(3, 2);
  c.xyz[3 * 4 + 2] = NAN;  // a missing return
  int k = 0;
  for (auto [binary, compressed] : {std::pair{true, false}, {false, false}, {true, true}}) {
    const std::string path = temp_path(("cloud_rt" + std::to_string(k++) + ".pcd").c_str());
    save_pcd(path, c, binary, compressed);
    pcl::PointCloud<pcl::PointXYZ> pc;  // PCL reads it as its own
    ASSERT_EQ(pcl::io::loadPCDFile(path, pc), 0);
    EXPECT_EQ(pc.width, 3u);
    EXPECT_EQ(pc.height, 2u);
    EXPECT_FALSE(pc.is_dense);
    const Cloud back = load_pcd(path);
    ASSERT_EQ(back.size(), 6u);
    EXPECT_EQ(back.width, 3u);
    EXPECT_EQ(back.height, 2u);
    EXPECT_TRUE(std::isnan(back.xyz[3 * 4 + 2]));
    for (std::size_t i = 0; i < 18; ++i)
      if (i != 14) {
        // Binary stores the float exactly; PCL's ASCII writer prints 8 significant digits.
        EXPECT_NEAR(back.xyz[i], static_cast<double>(static_cast<float>(c.xyz[i])), binary ? 0.0 : 1e-7);
      }
  }
}

TEST(CloudIo, ColoursAndViewpointRoundTripAndMatchPcl) {
  Cloud c = grid_cloud(4, 1);
  c.rgb = {255, 0, 0, 0, 255, 0, 0, 0, 255, 12, 34, 56};
  c.sensor_origin = {0.5, -1.0, 2.0};
  c.sensor_orientation = {0.0, 1.0, 0.0, 0.0};
  int k = 0;
  for (auto [binary, compressed] : {std::pair{true, false}, {false, false}, {true, true}}) {
    const std::string path = temp_path(("cloud_rgb" + std::to_string(k++) + ".pcd").c_str());
    save_pcd(path, c, binary, compressed);
    const Cloud back = load_pcd(path);
    EXPECT_EQ(back.rgb, c.rgb);
    EXPECT_EQ(back.sensor_origin, c.sensor_origin);
    EXPECT_EQ(back.sensor_orientation, c.sensor_orientation);
    pcl::PointCloud<pcl::PointXYZRGB> pc;
    ASSERT_EQ(pcl::io::loadPCDFile(path, pc), 0);
    EXPECT_EQ(pc.points[3].r, 12);
    EXPECT_EQ(pc.points[3].b, 56);
    EXPECT_FLOAT_EQ(pc.sensor_origin_[1], -1.0f);
  }
}

TEST(CloudIo, ZeroPointCloudReadsBackEmpty) {
  Cloud empty;
  for (bool binary : {true, false}) {
    const std::string path = temp_path(binary ? "empty_bin.pcd" : "empty_ascii.pcd");
    save_pcd(path, empty, binary);
    const Cloud back = load_pcd(path);
    EXPECT_EQ(back.size(), 0u);
    EXPECT_EQ(back.width, 0u);
  }
}

TEST(CloudIo, DoublesAndIntegersAreConverted) {
  std::string f8 = "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA binary\n";
  const double xyz[3] = {0.125, -2.5, 1e-3};
  f8.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  Cloud c = parse_pcd(f8);
  EXPECT_EQ(c.xyz, std::vector<double>({0.125, -2.5, 1e-3}));

  std::string i2 = "VERSION 0.7\nFIELDS x y z\nSIZE 2 2 2\nTYPE I I U\nWIDTH 1\nHEIGHT 1\nDATA binary\n";
  const std::int16_t xy[2] = {-7, 300};
  const std::uint16_t z = 65000;
  i2.append(reinterpret_cast<const char*>(xy), sizeof xy);
  i2.append(reinterpret_cast<const char*>(&z), sizeof z);
  c = parse_pcd(i2);
  EXPECT_EQ(c.xyz, std::vector<double>({-7.0, 300.0, 65000.0}));
}

TEST(CloudIo, AsciiWithExtraFieldsAndComments) {
  const std::string text =
      "# a comment\nVERSION .7\nFIELDS intensity x y z\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n5 1 2 3\n\n6 nan 0.5 -1e2\n";
  const Cloud c = parse_pcd(text);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.xyz[2], 3.0);
  EXPECT_TRUE(std::isnan(c.xyz[3]));
  EXPECT_EQ(c.xyz[5], -100.0);
}

TEST(CloudIo, EachFaultHasItsOwnMessage) {
  const float two[6] = {0, 0, 1, 0, 0, 1};
  const std::string body(reinterpret_cast<const char*>(two), sizeof two);
  const std::pair<std::string, std::string> cases[] = {
      {"", "is empty"},
      {"\x7f" "ELF\x01\x02", "binary bytes in the header"},
      {"ply\nformat ascii 1.0\n", "unknown keyword 'ply'"},
      {"VERSION 0.7\n# " + std::string(70000, 'a'), "no DATA line in the first 65536 bytes"},
      {kHeader, "without a DATA line"},
      {kHeader + "DATA binary\n" + body.substr(0, 10), "truncated: DATA binary needs 24 bytes"},
      {kHeader + "DATA binary\n" + body + "xx", "2 bytes after the 2 points"},
      {kHeader + "DATA jpeg\n", "DATA must be ascii, binary or binary_compressed, got 'jpeg'"},
      {kHeader + "DATA binary_compressed\n", "needs an 8-byte size header"},
      {kHeader + "DATA ascii\n1 2 3\n", "truncated: DATA ascii has 1 points"},
      {kHeader + "DATA ascii\n1 2 3\n4 5\n", "line 12: 2 values, expected 3"},
      {kHeader + "DATA ascii\n1 2 3\n4 five 6\n", "line 12, field 'y': 'five' is not a number"},
      {kHeader + "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n", "line 13: data beyond the 2 points"},
      {"VERSION 0.7\nFIELDS x y rgb\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "has no field 'z' (FIELDS x y rgb)"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "field 'z' is TYPE F with SIZE 2"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n", "SIZE of field 'z' is '3'"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F D\nWIDTH 1\nHEIGHT 1\nDATA ascii\n", "TYPE of field 'z' is 'D'"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\n", "line 3: SIZE has 2 values for 3 FIELDS"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 2 1\nWIDTH 1\nHEIGHT 1\nDATA ascii\n",
       "field 'y' has COUNT 2, expected 1"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2000000000\nHEIGHT 1\nDATA binary\n",
       "exceeds the limit of 50000000"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2e9\nHEIGHT 1\nDATA binary\n",
       "WIDTH must be one non-negative integer, got ' 2e9'"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 4\nDATA binary\n",
       "POINTS 4 differs from WIDTH x HEIGHT = 3"},
      {"VERSION 0.9\n", "VERSION '0.9' is not supported"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n", "header has no HEIGHT line"},
      {"VERSION 0.7\nVERSION 0.7\n", "line 2: VERSION appears twice"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 0 0 0 0\n",
       "VIEWPOINT quaternion (qw qx qy qz) is zero"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 nan 1 0 0 0\n",
       "VIEWPOINT value 3 is 'nan'"},
      {"VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3 4\n",
       "field 'rgb' has SIZE 1 TYPE U COUNT 1, expected one packed 4-byte colour"},
  };
  for (const auto& [bytes, expected] : cases) {
    const std::string what = error_of(bytes);
    EXPECT_NE(what.find(expected), std::string::npos) << "expected '" << expected << "', got '" << what << "'";
  }
}

TEST(CloudIo, CorruptCompressedDataIsRefused) {
  const Cloud c = grid_cloud(50, 2);
  const std::string path = temp_path("cloud_lzf.pcd");
  save_pcd(path, c, true, true);
  std::string bytes = read_file(path);
  const std::size_t data = bytes.find("DATA binary_compressed\n") + 23;
  std::string wrong_size = bytes;
  wrong_size[data + 4] ^= 0x01;  // uncompressed size off by one
  EXPECT_NE(error_of(wrong_size).find("the uncompressed size is"), std::string::npos);
  std::string cut = bytes.substr(0, bytes.size() - 5);
  EXPECT_NE(error_of(cut).find("truncated: binary_compressed data"), std::string::npos);
  std::string garbage = bytes;
  for (std::size_t i = data + 8; i < bytes.size(); ++i) garbage[i] = static_cast<char>(0xff);
  EXPECT_NE(error_of(garbage).find("corrupt LZF data"), std::string::npos);
}

TEST(CloudIo, PathsThatAreNotFilesAreRefused) {
  const std::string dir = temp_path("folder.pcd");
  std::filesystem::create_directories(dir);
  EXPECT_THROW(
      try { load_pcd(dir); } catch (const pretouch::PCDError& e) {
        EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos);
        throw;
      },
      pretouch::PCDError);
  EXPECT_THROW(load_pcd(temp_path("missing.pcd")), pretouch::PCDError);
  const std::string empty = temp_path("empty_file.pcd");
  write_file(empty, "");
  EXPECT_THROW(load_pcd(empty), pretouch::PCDError);
}

TEST(CloudIo, RejectsBadShapes) {
  Cloud c;
  c.xyz = {1, 2, 3};
  c.width = 2;
  EXPECT_THROW(save_pcd(temp_path("bad.pcd"), c), pretouch::InputError);
  c.width = 1;
  c.rgb = {1, 2};
  EXPECT_THROW(save_pcd(temp_path("bad.pcd"), c), pretouch::InputError);
}

TEST(CloudIo, RealKinectCloudMatchesPclsReader) {
  // A binary_compressed x y z rgba frame from a real camera, which PCL reads correctly.
  const std::string path = std::string(PRETOUCH_PERCEPTION_DATA) + "/kinect_box_on_table.pcd";
  const Cloud ours = load_pcd(path);
  pcl::PointCloud<pcl::PointXYZRGBA> theirs;
  ASSERT_EQ(pcl::io::loadPCDFile(path, theirs), 0);
  ASSERT_EQ(ours.width, 640u);
  ASSERT_EQ(ours.height, 480u);
  ASSERT_EQ(ours.size(), theirs.size());
  ASSERT_EQ(ours.rgb.size(), 3 * theirs.size());
  std::size_t nan = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const pcl::PointXYZRGBA& p = theirs.points[i];
    const float xyz[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a) {
      if (std::isnan(xyz[a])) {
        ASSERT_TRUE(std::isnan(ours.xyz[3 * i + a]));
      } else {
        ASSERT_EQ(ours.xyz[3 * i + a], static_cast<double>(xyz[a]));
      }
    }
    nan += std::isnan(xyz[2]);
    ASSERT_EQ(ours.rgb[3 * i], p.r);
    ASSERT_EQ(ours.rgb[3 * i + 1], p.g);
    ASSERT_EQ(ours.rgb[3 * i + 2], p.b);
  }
  EXPECT_GT(nan, 0u);  // it has no-return pixels
  // Its VIEWPOINT is "0 0 0 0 1 0 0": qw = 0, qx = 1, as PCL reads it too.
  EXPECT_EQ(ours.sensor_orientation, (std::array<double, 4>{0, 1, 0, 0}));
  EXPECT_EQ(theirs.sensor_orientation_.w(), 0.0f);
  EXPECT_EQ(theirs.sensor_orientation_.x(), 1.0f);
}
