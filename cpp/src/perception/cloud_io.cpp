#include "pretouch/perception/cloud_io.hpp"

#include <pcl/exceptions.h>
#include <pcl/io/lzf.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include <unistd.h>

#include "pretouch/common/check.hpp"
#include "pretouch/common/errors.hpp"

namespace pretouch::perception {

namespace {

// The largest file load_pcd reads into memory [bytes]: 50 million points of 40 bytes.
constexpr std::uintmax_t kMaxPcdFileBytes = 2ull * 1024 * 1024 * 1024;
// LZF encodes at most 264 bytes in a 3-byte back reference, so no stream expands by more
// than about 88 times; a header claiming more is corrupt (and would make us allocate).
constexpr std::uint64_t kMaxLzfRatio = 100;
constexpr std::uint64_t kMaxFieldCount = 1u << 20;

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw PCDError("PCD file " + name + ": " + what);
}

// A token quoted for a message: at most 40 characters, non-printable bytes as \xNN, so
// that garbage in a file cannot flood or garble the message.
std::string shown(const std::string& s) {
  std::string out = "'";
  const std::size_t n = std::min<std::size_t>(s.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (std::isprint(c)) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (s.size() > n) out += "...";
  return out + "'";
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

bool parse_uint(const std::string& s, std::uint64_t& value) {
  if (s.empty() || s.size() > 19) return false;
  value = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

bool parse_double(const std::string& s, double& value) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(s.c_str(), &end);
  // ERANGE on underflow still gives a usable (tiny) value; on overflow it gives inf, which
  // the caller judges.
  return end == s.c_str() + s.size();
}

// One value of a field element at `p`, converted to double.
double read_value(const unsigned char* p, char type, int size) {
  switch (type) {
    case 'F':
      if (size == 4) {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      }
    case 'I':
      switch (size) {
        case 1: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
        case 2: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
    default:
      switch (size) {
        case 1: return *p;
        case 2: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
  }
}

// The packed colour word of an rgb (F4 or U4) or rgba (U4) element: 0xAARRGGBB.
std::uint32_t read_colour_word(const unsigned char* p) {
  std::uint32_t w;
  std::memcpy(&w, p, 4);
  return w;
}

struct Layout {
  int x = -1, y = -1, z = -1, colour = -1;  // field indices
};

Layout locate_fields(const PcdHeader& h, const std::string& name) {
  Layout l;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    const std::string& n = h.fields[f];
    int* slot = n == "x" ? &l.x : n == "y" ? &l.y : n == "z" ? &l.z
              : (n == "rgb" || n == "rgba") ? &l.colour : nullptr;
    if (!slot) continue;
    if (*slot >= 0) fail(name, "field " + shown(n) + " appears twice in FIELDS");
    *slot = static_cast<int>(f);
  }
  std::string all;
  for (const auto& n : h.fields) all += (all.empty() ? "" : " ") + n;
  for (const char* axis : {"x", "y", "z"}) {
    const int idx = axis[0] == 'x' ? l.x : axis[0] == 'y' ? l.y : l.z;
    if (idx < 0)
      fail(name, std::string("has no field '") + axis + "' (FIELDS " + all +
                     "); a cloud needs x, y and z");
    if (h.counts[idx] != 1)
      fail(name, std::string("field '") + axis + "' has COUNT " + std::to_string(h.counts[idx]) +
                     ", expected 1");
  }
  if (l.colour >= 0) {
    const int c = l.colour;
    const bool ok = h.sizes[c] == 4 && h.counts[c] == 1 &&
                    (h.types[c] == 'U' || (h.types[c] == 'F' && h.fields[c] == "rgb"));
    if (!ok)
      fail(name, "field " + shown(h.fields[c]) + " has SIZE " + std::to_string(h.sizes[c]) + " TYPE " +
                     h.types[c] + " COUNT " + std::to_string(h.counts[c]) +
                     ", expected one packed 4-byte colour (rgb: F or U, rgba: U)");
  }
  return l;
}

void set_colour(Cloud& c, std::size_t i, std::uint32_t w) {
  c.rgb[3 * i] = static_cast<std::uint8_t>((w >> 16) & 0xff);
  c.rgb[3 * i + 1] = static_cast<std::uint8_t>((w >> 8) & 0xff);
  c.rgb[3 * i + 2] = static_cast<std::uint8_t>(w & 0xff);
}

// Binary data, either interleaved (one point after another) or, after LZF decompression,
// field-major (all of field 0, then all of field 1, ...), as PCL's binary_compressed is.
void decode_binary(const unsigned char* data, const PcdHeader& h, const Layout& l, bool field_major,
                   Cloud& c) {
  const std::size_t n = static_cast<std::size_t>(h.points());
  const std::size_t ps = h.point_bytes();
  std::vector<std::size_t> offset(h.fields.size());  // of each field within a point / block
  std::size_t acc = 0;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    offset[f] = field_major ? acc * n : acc;
    acc += static_cast<std::size_t>(h.sizes[f]) * static_cast<std::size_t>(h.counts[f]);
  }
  auto at = [&](int f, std::size_t i) {
    const std::size_t elem = static_cast<std::size_t>(h.sizes[f]);
    return data + offset[f] + (field_major ? i * elem : i * ps);
  };
  const int axes[3] = {l.x, l.y, l.z};
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) c.xyz[3 * i + a] = read_value(at(axes[a], i), h.types[axes[a]], h.sizes[axes[a]]);
    if (l.colour >= 0) set_colour(c, i, read_colour_word(at(l.colour, i)));
  }
}

void decode_ascii(const std::string& bytes, const PcdHeader& h, const Layout& l, std::size_t first_line,
                  const std::string& name, Cloud& c) {
  const std::size_t n = static_cast<std::size_t>(h.points());
  std::size_t values_per_point = 0;
  std::vector<std::size_t> first_value(h.fields.size());
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    first_value[f] = values_per_point;
    values_per_point += static_cast<std::size_t>(h.counts[f]);
  }
  std::size_t pos = h.data_offset, line_no = first_line, read = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> tok = split(line);
    if (tok.empty()) continue;
    if (read == n)
      fail(name, "line " + std::to_string(line_no) + ": data beyond the " + std::to_string(n) +
                     " points that WIDTH x HEIGHT declare");
    if (tok.size() != values_per_point)
      fail(name, "line " + std::to_string(line_no) + ": " + std::to_string(tok.size()) + " values, expected " +
                     std::to_string(values_per_point) + " (one per FIELDS element)");
    auto value_of = [&](int f) {
      double v;
      const std::string& t = tok[first_value[f]];
      if (!parse_double(t, v))
        fail(name, "line " + std::to_string(line_no) + ", field " + shown(h.fields[f]) + ": " + shown(t) +
                       " is not a number");
      return v;
    };
    c.xyz[3 * read] = value_of(l.x);
    c.xyz[3 * read + 1] = value_of(l.y);
    c.xyz[3 * read + 2] = value_of(l.z);
    if (l.colour >= 0) {
      // PCL writes a packed colour as its 32-bit integer; a float literal (older writers)
      // holds the float whose bits are the colour.
      const std::string& t = tok[first_value[l.colour]];
      std::uint64_t u;
      std::uint32_t w = 0;
      if (parse_uint(t, u) && u <= 0xffffffffull) {
        w = static_cast<std::uint32_t>(u);
      } else {
        const double v = value_of(l.colour);
        const float f = static_cast<float>(v);
        std::memcpy(&w, &f, 4);
      }
      set_colour(c, read, w);
    }
    ++read;
  }
  if (read < n)
    fail(name, "truncated: DATA ascii has " + std::to_string(read) + " points, WIDTH x HEIGHT declare " +
                   std::to_string(n));
}

}  // namespace

std::size_t PcdHeader::point_bytes() const {
  std::size_t total = 0;
  for (std::size_t f = 0; f < sizes.size(); ++f)
    total += static_cast<std::size_t>(sizes[f]) * static_cast<std::size_t>(counts[f]);
  return total;
}

namespace {

PcdHeader parse_header(const std::string& bytes, const std::string& name) {
    PcdHeader h;
    if (bytes.empty()) fail(name, "is empty (0 bytes)");
    bool seen[10] = {};
    const char* keys[10] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT",
                            "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    std::uint64_t points = 0;
    std::size_t pos = 0, line_no = 0;
    bool done = false;
    while (!done) {
      if (pos >= bytes.size()) fail(name, "header ends after line " + std::to_string(line_no) + " without a DATA line");
      if (pos >= kMaxPcdHeaderBytes)
        fail(name, "no DATA line in the first " + std::to_string(kMaxPcdHeaderBytes) + " bytes: not a PCD header");
      std::size_t end = bytes.find('\n', pos);
      if (end == std::string::npos) end = bytes.size();
      // A header line may not run past the header limit (a file of garbage is one long line).
      if (end > kMaxPcdHeaderBytes)
        fail(name, "no DATA line in the first " + std::to_string(kMaxPcdHeaderBytes) + " bytes: not a PCD header");
      std::string line = bytes.substr(pos, end - pos);
      pos = std::min(end + 1, bytes.size());
      ++line_no;
      const std::string where = "line " + std::to_string(line_no) + ": ";
      if (!line.empty() && line.back() == '\r') line.pop_back();
      for (char ch : line)
        if (ch != '\t' && !std::isprint(static_cast<unsigned char>(ch)))
          fail(name, where + "binary bytes in the header (" + shown(line) + "): not a PCD file");
      const std::vector<std::string> tok = split(line);
      if (tok.empty() || tok[0][0] == '#') continue;
      int key = -1;
      for (int k = 0; k < 10; ++k)
        if (tok[0] == keys[k]) key = k;
      if (key < 0)
        fail(name, where + "unknown keyword " + shown(tok[0]) +
                       " (expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS or DATA)");
      if (seen[key]) fail(name, where + std::string(keys[key]) + " appears twice");
      seen[key] = true;
      const std::vector<std::string> v(tok.begin() + 1, tok.end());
      const std::string kw = keys[key];
      auto need_fields = [&] {
        if (!seen[1]) fail(name, where + kw + " before FIELDS");
        if (v.size() != h.fields.size())
          fail(name, where + kw + " has " + std::to_string(v.size()) + " values for " +
                         std::to_string(h.fields.size()) + " FIELDS");
      };
      auto unsigned_value = [&](const std::string& what) {
        std::uint64_t u;
        if (v.size() != 1 || !parse_uint(v[0], u))
          fail(name, where + what + " must be one non-negative integer, got " + shown(line.substr(kw.size())));
        return u;
      };
      switch (key) {
        case 0:  // VERSION
          if (v.size() != 1 || (v[0] != "0.7" && v[0] != ".7" && v[0] != "0.6" && v[0] != ".6" &&
                                v[0] != "0.5" && v[0] != ".5"))
            fail(name, where + "VERSION " + shown(v.empty() ? "" : v[0]) + " is not supported (expected 0.7)");
          break;
        case 1:  // FIELDS
          if (v.empty()) fail(name, where + "FIELDS names no field");
          if (v.size() > 1000) fail(name, where + "FIELDS names " + std::to_string(v.size()) + " fields (limit 1000)");
          h.fields = v;
          break;
        case 2:  // SIZE
          need_fields();
          for (std::size_t f = 0; f < v.size(); ++f) {
            std::uint64_t s;
            if (!parse_uint(v[f], s) || (s != 1 && s != 2 && s != 4 && s != 8))
              fail(name, where + "SIZE of field " + shown(h.fields[f]) + " is " + shown(v[f]) +
                             ", expected 1, 2, 4 or 8");
            h.sizes.push_back(static_cast<int>(s));
          }
          break;
        case 3:  // TYPE
          need_fields();
          for (std::size_t f = 0; f < v.size(); ++f) {
            if (v[f] != "F" && v[f] != "I" && v[f] != "U")
              fail(name, where + "TYPE of field " + shown(h.fields[f]) + " is " + shown(v[f]) +
                             ", expected F, I or U");
            h.types.push_back(v[f][0]);
          }
          break;
        case 4:  // COUNT
          need_fields();
          for (std::size_t f = 0; f < v.size(); ++f) {
            std::uint64_t c;
            if (!parse_uint(v[f], c) || c < 1 || c > kMaxFieldCount)
              fail(name, where + "COUNT of field " + shown(h.fields[f]) + " is " + shown(v[f]) +
                             ", expected an integer in [1, " + std::to_string(kMaxFieldCount) + "]");
            h.counts.push_back(static_cast<int>(c));
          }
          break;
        case 5:  // WIDTH
          h.width = unsigned_value("WIDTH");
          break;
        case 6:  // HEIGHT
          h.height = unsigned_value("HEIGHT");
          break;
        case 7:  // VIEWPOINT
          if (v.size() != 7)
            fail(name, where + "VIEWPOINT has " + std::to_string(v.size()) + " values, expected 7 (tx ty tz qw qx qy qz)");
          for (std::size_t k = 0; k < 7; ++k)
            if (!parse_double(v[k], h.viewpoint[k]) || !std::isfinite(h.viewpoint[k]))
              fail(name, where + "VIEWPOINT value " + std::to_string(k + 1) + " is " + shown(v[k]) +
                             ", expected a finite number");
          {
            const double qn = std::sqrt(h.viewpoint[3] * h.viewpoint[3] + h.viewpoint[4] * h.viewpoint[4] +
                                        h.viewpoint[5] * h.viewpoint[5] + h.viewpoint[6] * h.viewpoint[6]);
            if (!(qn > 1e-9)) fail(name, where + "VIEWPOINT quaternion (qw qx qy qz) is zero");
            for (int k = 3; k < 7; ++k) h.viewpoint[k] /= qn;
          }
          break;
        case 8:  // POINTS
          points = unsigned_value("POINTS");
          break;
        default:  // DATA
          if (v.size() != 1 || (v[0] != "ascii" && v[0] != "binary" && v[0] != "binary_compressed"))
            fail(name, where + "DATA must be ascii, binary or binary_compressed, got " +
                           shown(v.empty() ? "" : v[0]));
          h.format = v[0] == "ascii" ? PcdFormat::ascii
                     : v[0] == "binary" ? PcdFormat::binary : PcdFormat::binary_compressed;
          h.data_offset = pos;
          done = true;
      }
    }
    for (int k : {1, 2, 3, 5, 6})
      if (!seen[k]) fail(name, std::string("header has no ") + keys[k] + " line");
    if (h.counts.empty()) h.counts.assign(h.fields.size(), 1);
    for (std::size_t f = 0; f < h.fields.size(); ++f)
      if (h.types[f] == 'F' && h.sizes[f] != 4 && h.sizes[f] != 8)
        fail(name, "field " + shown(h.fields[f]) + " is TYPE F with SIZE " + std::to_string(h.sizes[f]) +
                       ", expected 4 or 8");
    if (h.width > kMaxPcdPoints || h.height > kMaxPcdPoints || h.width * h.height > kMaxPcdPoints)
      fail(name, "WIDTH x HEIGHT = " + std::to_string(h.width) + " x " + std::to_string(h.height) +
                     " points exceeds the limit of " + std::to_string(kMaxPcdPoints));
    if (seen[8] && points != h.width * h.height)
      fail(name, "POINTS " + std::to_string(points) + " differs from WIDTH x HEIGHT = " +
                     std::to_string(h.width * h.height));
    return h;
}

}  // namespace

PcdHeader parse_pcd_header(const std::string& bytes) { return parse_header(bytes, "<memory>"); }

Cloud parse_pcd(const std::string& bytes, const std::string& name) {
  const PcdHeader h = parse_header(bytes, name);
  const Layout l = locate_fields(h, name);
  const std::size_t n = static_cast<std::size_t>(h.points());
  const std::size_t ps = h.point_bytes();
  const std::size_t avail = bytes.size() - h.data_offset;
  std::size_t header_lines = static_cast<std::size_t>(std::count(bytes.begin(), bytes.begin() + h.data_offset, '\n'));
  Cloud c;
  if (h.format == PcdFormat::binary) {
    // Checked before allocating: a header cannot make us reserve more than the file holds.
    const std::uint64_t need = static_cast<std::uint64_t>(n) * ps;
    if (avail < need)
      fail(name, "truncated: DATA binary needs " + std::to_string(need) + " bytes (" + std::to_string(n) +
                     " points x " + std::to_string(ps) + " bytes), the file has " + std::to_string(avail) +
                     " after the header");
    if (avail > need)
      fail(name, "has " + std::to_string(avail - need) + " bytes after the " + std::to_string(n) +
                     " points of " + std::to_string(ps) + " bytes that WIDTH x HEIGHT declare");
    c.xyz.resize(3 * n);
    if (l.colour >= 0) c.rgb.resize(3 * n);
    if (n > 0) decode_binary(reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset, h, l, false, c);
  } else if (h.format == PcdFormat::binary_compressed) {
    if (avail < 8)
      fail(name, "truncated: DATA binary_compressed needs an 8-byte size header, the file has " +
                     std::to_string(avail) + " bytes after the header");
    std::uint32_t csize, usize;
    std::memcpy(&csize, bytes.data() + h.data_offset, 4);
    std::memcpy(&usize, bytes.data() + h.data_offset + 4, 4);
    const std::uint64_t need = static_cast<std::uint64_t>(n) * ps;
    if (usize != need)
      fail(name, "binary_compressed: the uncompressed size is " + std::to_string(usize) + " bytes, " +
                     std::to_string(n) + " points x " + std::to_string(ps) + " bytes need " + std::to_string(need));
    if (csize > avail - 8)
      fail(name, "truncated: binary_compressed data of " + std::to_string(csize) + " bytes, the file has " +
                     std::to_string(avail - 8) + " after the size header");
    if (need > static_cast<std::uint64_t>(csize) * kMaxLzfRatio + 64)
      fail(name, "binary_compressed: " + std::to_string(usize) + " uncompressed bytes cannot come from " +
                     std::to_string(csize) + " compressed bytes (corrupt size header)");
    c.xyz.resize(3 * n);
    if (l.colour >= 0) c.rgb.resize(3 * n);
    if (n > 0) {
      std::vector<unsigned char> raw(need);
      const unsigned int got = pcl::lzfDecompress(bytes.data() + h.data_offset + 8, csize, raw.data(), usize);
      if (got != usize)
        fail(name, "binary_compressed: corrupt LZF data (decompressed " + std::to_string(got) + " of " +
                       std::to_string(usize) + " bytes)");
      decode_binary(raw.data(), h, l, true, c);
    }
  } else {
    // ASCII: at least two bytes ("0 ") per value, so the file bounds what a header can
    // make us reserve.
    const std::size_t bound = avail / 2 + 1;
    c.xyz.reserve(3 * std::min(n, bound));
    c.xyz.resize(3 * n);
    if (l.colour >= 0) c.rgb.resize(3 * n);
    decode_ascii(bytes, h, l, header_lines, name, c);
  }
  c.width = static_cast<std::size_t>(h.width);
  c.height = static_cast<std::size_t>(h.height);
  if (n == 0) {  // an empty cloud is unorganized, whatever its header said (WIDTH 5 HEIGHT 0)
    c.width = 0;
    c.height = 1;
  }
  c.sensor_origin = {h.viewpoint[0], h.viewpoint[1], h.viewpoint[2]};
  c.sensor_orientation = {h.viewpoint[3], h.viewpoint[4], h.viewpoint[5], h.viewpoint[6]};
  return c;
}

Cloud load_pcd(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string name = "'" + path + "'";
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) fail(name, "does not exist");
  // A directory or a FIFO would make a plain read fail oddly or block forever.
  if (fs::is_directory(st)) fail(name, "is a directory, not a file");
  if (!fs::is_regular_file(st)) fail(name, "is not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) fail(name, "cannot be read (" + ec.message() + ")");
  if (size == 0) fail(name, "is empty (0 bytes)");
  if (size > kMaxPcdFileBytes)
    fail(name, "is " + std::to_string(size) + " bytes, more than the limit of " + std::to_string(kMaxPcdFileBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(name, "cannot be opened for reading");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.empty()) fail(name, "is empty (0 bytes)");
  return parse_pcd(bytes, name);
}

namespace {

template <typename PointT>
void fill_pose(pcl::PointCloud<PointT>& pc, const Cloud& cloud) {
  pc.sensor_origin_ = Eigen::Vector4f(static_cast<float>(cloud.sensor_origin[0]),
                                      static_cast<float>(cloud.sensor_origin[1]),
                                      static_cast<float>(cloud.sensor_origin[2]), 0.0f);
  pc.sensor_orientation_ = Eigen::Quaternionf(
      static_cast<float>(cloud.sensor_orientation[0]), static_cast<float>(cloud.sensor_orientation[1]),
      static_cast<float>(cloud.sensor_orientation[2]), static_cast<float>(cloud.sensor_orientation[3]));
}

template <typename PointT>
void write_with_pcl(const std::string& path, const Cloud& cloud, bool binary, bool compressed) {
  pcl::PointCloud<PointT> pc;
  pc.width = static_cast<std::uint32_t>(cloud.width);
  pc.height = static_cast<std::uint32_t>(cloud.height);
  pc.points.resize(cloud.size());
  bool dense = true;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    PointT& p = pc.points[i];
    p.x = static_cast<float>(cloud.xyz[3 * i]);
    p.y = static_cast<float>(cloud.xyz[3 * i + 1]);
    p.z = static_cast<float>(cloud.xyz[3 * i + 2]);
    if constexpr (std::is_same_v<PointT, pcl::PointXYZRGB>) {
      p.r = cloud.rgb[3 * i];
      p.g = cloud.rgb[3 * i + 1];
      p.b = cloud.rgb[3 * i + 2];
    }
    dense = dense && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
  pc.is_dense = dense;
  fill_pose(pc, cloud);
  pcl::PCDWriter writer;
  int rc = 0;
  try {
    rc = compressed ? writer.writeBinaryCompressed(path, pc) : writer.write(path, pc, binary);
  } catch (const pcl::PCLException& e) {
    throw PCDError("PCD file '" + path + "' cannot be written: " + e.what());
  }
  if (rc != 0) throw PCDError("PCD file '" + path + "' cannot be written");
}

// PCL's writers refuse an empty cloud (and older ones misbehave on it); the header of a
// 0-point cloud is written here in PCL's own layout.
void write_empty(const std::string& path, const Cloud& cloud, bool binary) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw PCDError("PCD file '" + path + "' cannot be written");
  const bool colour = !cloud.rgb.empty();
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
      << (colour ? "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                 : "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
      << "WIDTH 0\nHEIGHT 1\nVIEWPOINT";
  for (double v : cloud.sensor_origin) out << ' ' << v;
  for (double v : cloud.sensor_orientation) out << ' ' << v;
  out << "\nPOINTS 0\nDATA " << (binary ? "binary" : "ascii") << "\n";
  if (!out) throw PCDError("PCD file '" + path + "' cannot be written");
}

}  // namespace

void save_pcd(const std::string& path, const Cloud& cloud, bool binary, bool compressed) {
  if (cloud.xyz.size() % 3 != 0) fail_argument("points", "shaped (N, 3)", cloud.xyz.size());
  if (cloud.width * cloud.height != cloud.size())
    fail_argument("width", "such that width * height is the number of points", cloud.width);
  if (!cloud.rgb.empty() && cloud.rgb.size() != cloud.xyz.size())
    fail_argument("colors", "one (r, g, b) per point", cloud.rgb.size() / 3);
  if (compressed && !binary) fail_argument("compressed", "used with binary=true", "binary=false");
  if (cloud.size() > kMaxPcdPoints) fail_argument("points", "at most 50,000,000 points", cloud.size());
  for (double v : cloud.sensor_origin) require_finite("sensor_origin", v);
  double qn = 0;
  for (double v : cloud.sensor_orientation) {
    require_finite("sensor_orientation", v);
    qn += v * v;
  }
  if (!(qn > 1e-18)) fail_argument("sensor_orientation", "a non-zero quaternion (w, x, y, z)", 0.0);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw PCDError("PCD file '" + path + "' cannot be written: it is a directory");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw PCDError("PCD file '" + path + "' cannot be written: the folder '" + parent.string() + "' does not exist");
  // Written beside the target and renamed over it, so that a reader never sees half a
  // file and an interrupted write leaves the old file (or none).
  // The process id and a counter keep concurrent writers of one path apart.
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".part" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  try {
    if (cloud.size() == 0) {
      write_empty(tmp, cloud, binary);
    } else if (cloud.rgb.empty()) {
      write_with_pcl<pcl::PointXYZ>(tmp, cloud, binary, compressed);
    } else {
      write_with_pcl<pcl::PointXYZRGB>(tmp, cloud, binary, compressed);
    }
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw PCDError("PCD file '" + path + "' cannot be written: " + ec.message());
  }
}

}  // namespace pretouch::perception
