#pragma once
/// \file cloud_io.hpp
/// Point clouds to and from PCD files. Writing goes through PCL's own writer, so that
/// pcl_viewer and every PCL tool read what we write. Reading goes through our own parser:
/// PCL 1.13's reader crashes on empty, truncated or garbage files, allocates whatever a
/// header claims, and returns zeros when x, y, z are missing or not floats. Ours validates
/// the header line by line, checks the data size against WIDTH x HEIGHT x point size
/// before allocating, converts x, y, z from any numeric type, and throws PCDError with the
/// field, line and what was expected. Organized clouds (a depth camera's width x height
/// grid) keep their layout; a missing return is NaN in x, y and z.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pretouch::perception {

/// The most points load_pcd accepts (50 million: 1.2 GB as doubles). A header claiming
/// more is refused before anything is allocated.
constexpr std::uint64_t kMaxPcdPoints = 50'000'000;

/// The longest PCD header load_pcd reads [bytes]; a file with no DATA line within it is
/// not a PCD file.
constexpr std::size_t kMaxPcdHeaderBytes = 64 * 1024;

/// A cloud of points as a flat array: xyz[3 i + 0..2] is point i [m].
struct Cloud {
  std::vector<double> xyz;
  std::size_t width = 0;   ///< points per row (= size for an unorganized cloud)
  std::size_t height = 1;  ///< rows (1 for an unorganized cloud)
  /// Colours, rgb[3 i + 0..2] for point i (0-255), or empty when the cloud has none.
  std::vector<std::uint8_t> rgb;
  /// The sensor's origin in the cloud's frame [m] (PCD VIEWPOINT tx ty tz).
  std::array<double, 3> sensor_origin{0.0, 0.0, 0.0};
  /// The sensor's orientation as a unit quaternion (w, x, y, z) (PCD VIEWPOINT qw qx qy qz).
  std::array<double, 4> sensor_orientation{1.0, 0.0, 0.0, 0.0};
  std::size_t size() const { return xyz.size() / 3; }
  bool organized() const { return height > 1; }
};

/// How the data section of a PCD file is stored.
enum class PcdFormat { ascii, binary, binary_compressed };

/// What a PCD header said (after validation), for reports and tests.
struct PcdHeader {
  std::vector<std::string> fields;   ///< FIELDS, in order
  std::vector<int> sizes;            ///< SIZE [bytes] per field
  std::vector<char> types;           ///< TYPE per field: 'F', 'I' or 'U'
  std::vector<int> counts;           ///< COUNT per field (1 when the line is absent)
  std::uint64_t width = 0;           ///< WIDTH [points]
  std::uint64_t height = 0;          ///< HEIGHT [rows]
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};  ///< tx ty tz qw qx qy qz
  PcdFormat format = PcdFormat::binary;
  std::size_t data_offset = 0;       ///< byte offset of the data section in the file
  std::size_t point_bytes() const;   ///< bytes per point (sum of SIZE x COUNT)
  std::uint64_t points() const { return width * height; }
};

/// Writes a PCD file of pcl::PointXYZ (or pcl::PointXYZRGB when cloud.rgb is set) with
/// the cloud's sensor origin and orientation as its VIEWPOINT. `compressed` selects
/// binary_compressed (and needs `binary`). width * height must equal the number of
/// points; a cloud of 0 points gets a header-only file that load_pcd reads back as empty.
/// Throws InputError on a bad shape and PCDError when the file cannot be written.
void save_pcd(const std::string& path, const Cloud& cloud, bool binary = true, bool compressed = false);

/// Parses and validates a PCD header from the start of `bytes` (the whole file, or at
/// least its header). Throws PCDError naming the line and the field at fault.
PcdHeader parse_pcd_header(const std::string& bytes);

/// Reads a PCD file with x, y, z fields of any numeric type (F4, F8, I1-I8, U1-U8), in
/// ascii, binary or binary_compressed; rgb (F4 or U4) or rgba (U4) when present; the
/// VIEWPOINT as the sensor pose. Throws PCDError for a missing, non-regular, empty,
/// truncated, oversized or malformed file, each fault with its own message.
Cloud load_pcd(const std::string& path);

/// load_pcd on bytes already in memory (`name` only labels the messages).
Cloud parse_pcd(const std::string& bytes, const std::string& name = "<memory>");

}  // namespace pretouch::perception
