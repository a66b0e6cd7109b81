#include "pretouch/haptics/cloud.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "pretouch/common/check.hpp"
#include "pretouch/common/errors.hpp"

namespace pretouch::haptics {

namespace {
// Cell indices are packed as three 21-bit fields; keep a margin for neighbour lookups.
constexpr long kIndexLimit = (1L << 20) - 8;
constexpr std::uint64_t kMask = (1ULL << 21) - 1;
// Past this many rings the hash's nearest() scans every point instead (a sparse cloud).
constexpr long kMaxRings = 32;
}  // namespace

std::size_t SphereCloud::KeyHash::operator()(Key k) const noexcept {
  // splitmix64 finaliser: packed neighbouring keys differ in few bits.
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  k ^= k >> 31;
  return static_cast<std::size_t>(k);
}

SphereCloud::SphereCloud(double cell_size, double merge_distance, std::size_t reserve_cells) {
  require_positive("cell_size", cell_size);
  require_non_negative("merge_distance", merge_distance);
  if (!(merge_distance < cell_size)) fail_argument("merge_distance", "< cell_size", merge_distance);
  cell_ = cell_size;
  inv_cell_ = 1.0 / cell_size;
  merge_ = merge_distance;
  // A bound on the up-front allocation (2^26 buckets, about 0.5 GiB of bucket array).
  if (reserve_cells > (std::size_t{1} << 26)) fail_argument("reserve_cells", "<= 2^26", reserve_cells);
  cells_.reserve(reserve_cells);
}

SphereCloud::Key SphereCloud::pack(long ix, long iy, long iz) {
  return ((static_cast<std::uint64_t>(ix) & kMask) << 42) | ((static_cast<std::uint64_t>(iy) & kMask) << 21) |
         (static_cast<std::uint64_t>(iz) & kMask);
}

SphereCloud::Key SphereCloud::key_of(const Eigen::Vector3d& p) const {
  return pack(static_cast<long>(std::floor(p.x() * inv_cell_)), static_cast<long>(std::floor(p.y() * inv_cell_)),
              static_cast<long>(std::floor(p.z() * inv_cell_)));
}

bool SphereCloud::has_duplicate_locked(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d lo = p.array() - merge_, hi = p.array() + merge_;
  const double merge2 = merge_ * merge_;
  for (long ix = std::lround(std::floor(lo.x() * inv_cell_)); ix <= std::lround(std::floor(hi.x() * inv_cell_)); ++ix)
    for (long iy = std::lround(std::floor(lo.y() * inv_cell_)); iy <= std::lround(std::floor(hi.y() * inv_cell_)); ++iy)
      for (long iz = std::lround(std::floor(lo.z() * inv_cell_)); iz <= std::lround(std::floor(hi.z() * inv_cell_));
           ++iz) {
        const auto it = cells_.find(pack(ix, iy, iz));
        if (it == cells_.end()) continue;
        for (std::uint32_t i : it->second)
          if ((points_[i] - p).squaredNorm() <= merge2) return true;
      }
  return false;
}

std::size_t SphereCloud::insert(const Eigen::Matrix3Xd& points) {
  // Validate the whole batch before touching the hash (all-or-nothing).
  const double limit = static_cast<double>(kIndexLimit) * cell_;
  for (Eigen::Index j = 0; j < points.cols(); ++j) {
    for (int a = 0; a < 3; ++a) {
      const double v = points(a, j);
      if (!std::isfinite(v) || std::abs(v) >= limit) {
        std::ostringstream rule;
        rule << "finite with |coordinate| < " << limit << " m (column " << j << ")";
        fail_argument("points", rule.str().c_str(), v);
      }
    }
  }
  // The lock is taken per chunk, not per batch: a bulk load while the loop runs then
  // delays an update by one chunk's insert (tens of microseconds), not the whole batch's.
  constexpr Eigen::Index kChunk = 64;
  std::size_t added = 0;
  for (Eigen::Index start = 0; start < points.cols(); start += kChunk) {
    const Eigen::Index end = std::min<Eigen::Index>(points.cols(), start + kChunk);
    std::lock_guard<std::mutex> lock(mutex_);
    if (points_.size() + static_cast<std::size_t>(end - start) > std::numeric_limits<std::uint32_t>::max())
      fail_argument("points", "within the cloud's capacity of 2^32 - 1 points", points.cols());
    for (Eigen::Index j = start; j < end; ++j) {
      const Eigen::Vector3d p = points.col(j);
      if (has_duplicate_locked(p)) continue;
      cells_[key_of(p)].push_back(static_cast<std::uint32_t>(points_.size()));
      points_.push_back(p);
      ++added;
    }
  }
  return added;
}

std::size_t SphereCloud::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return points_.size();
}

Eigen::Matrix3Xd SphereCloud::points() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(points_.size()));
  for (std::size_t i = 0; i < points_.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = points_[i];
  return out;
}

void SphereCloud::gather_locked(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                std::vector<std::uint32_t>& out) const {
  const long x0 = static_cast<long>(std::floor(lo.x() * inv_cell_)), x1 = static_cast<long>(std::floor(hi.x() * inv_cell_));
  const long y0 = static_cast<long>(std::floor(lo.y() * inv_cell_)), y1 = static_cast<long>(std::floor(hi.y() * inv_cell_));
  const long z0 = static_cast<long>(std::floor(lo.z() * inv_cell_)), z1 = static_cast<long>(std::floor(hi.z() * inv_cell_));
  for (long ix = x0; ix <= x1; ++ix)
    for (long iy = y0; iy <= y1; ++iy)
      for (long iz = z0; iz <= z1; ++iz) {
        const auto it = cells_.find(pack(ix, iy, iz));
        if (it != cells_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
      }
}

long SphereCloud::nearest_brute_force(const Eigen::Vector3d& q, double* distance) const {
  require_finite("q", q.x());
  require_finite("q", q.y());
  require_finite("q", q.z());
  std::lock_guard<std::mutex> lock(mutex_);
  long best = -1;
  double best2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const double d2 = (points_[i] - q).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      best = static_cast<long>(i);
    }
  }
  if (distance) *distance = std::sqrt(best2);
  return best;
}

long SphereCloud::nearest(const Eigen::Vector3d& q, double* distance) const {
  require_finite("q", q.x());
  require_finite("q", q.y());
  require_finite("q", q.z());
  const double limit = static_cast<double>(kIndexLimit - kMaxRings) * cell_;
  if (q.cwiseAbs().maxCoeff() >= limit) return nearest_brute_force(q, distance);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (points_.empty()) {
      if (distance) *distance = std::numeric_limits<double>::infinity();
      return -1;
    }
    const long cx = static_cast<long>(std::floor(q.x() * inv_cell_));
    const long cy = static_cast<long>(std::floor(q.y() * inv_cell_));
    const long cz = static_cast<long>(std::floor(q.z() * inv_cell_));
    long best = -1;
    double best2 = std::numeric_limits<double>::infinity();
    for (long k = 0; k <= kMaxRings; ++k) {
      // Ring k: the cells at Chebyshev distance k from q's cell.
      for (long ix = cx - k; ix <= cx + k; ++ix)
        for (long iy = cy - k; iy <= cy + k; ++iy)
          for (long iz = cz - k; iz <= cz + k; ++iz) {
            if (std::max({std::abs(ix - cx), std::abs(iy - cy), std::abs(iz - cz)}) != k) continue;
            const auto it = cells_.find(pack(ix, iy, iz));
            if (it == cells_.end()) continue;
            for (std::uint32_t i : it->second) {
              const double d2 = (points_[i] - q).squaredNorm();
              if (d2 < best2) {
                best2 = d2;
                best = static_cast<long>(i);
              }
            }
          }
      // Points beyond ring k are at least k cells from q.
      const double reach = static_cast<double>(k) * cell_;
      if (best >= 0 && best2 <= reach * reach) {
        if (distance) *distance = std::sqrt(best2);
        return best;
      }
    }
  }
  return nearest_brute_force(q, distance);
}

}  // namespace pretouch::haptics
