#pragma once
/// \file cloud.hpp
/// The growing point cloud of the haptic loop: a voxel hash (cell edge = the forbidden
/// radius r) that takes inserts while the 1 kHz loop queries it.
///
/// Concurrency: one std::mutex guards the hash. The renderer takes it once per update (so
/// an update sees one consistent cloud) and an insert takes it per 64 points it adds.
/// Why a mutex and not a double buffer: pretouch points arrive at about 20 Hz, a few at a
/// time, so an insert holds the lock for microseconds; a double-buffered or copy-on-write
/// index would copy a 300,000-point cloud per insert. The hash's buckets are reserved at
/// construction so the rare rehash (when the cell count passes the reservation) is the only
/// long critical section. Lengths in metres.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace pretouch::haptics {

class HapticRenderer;

/// A thread-safe, append-only set of points in a voxel hash.
class SphereCloud {
 public:
  /// \param cell_size       voxel edge [m], finite and > 0 (the renderer uses its radius)
  /// \param merge_distance  a point closer than this [m] to a stored point is a duplicate
  ///                        and is dropped (finite, >= 0 and < cell_size)
  /// \param reserve_cells   hash buckets reserved up front (bounds rehash pauses), <= 2^26
  explicit SphereCloud(double cell_size, double merge_distance = 0.0, std::size_t reserve_cells = 1 << 16);

  /// Adds `points` (3 x N, metres). A non-finite coordinate or one beyond the hash's range
  /// (|x| < 2^20 cells) throws InputError naming `points` and the column, and nothing is
  /// added (the batch is checked first). The lock is taken per 64 points, so a concurrent
  /// update may see part of a large batch, and waits at most one chunk. Duplicates (within merge_distance, also within the batch) are
  /// dropped. Returns the number of points added. Safe to call from any thread.
  std::size_t insert(const Eigen::Matrix3Xd& points);

  std::size_t size() const;                  ///< stored points
  double cell_size() const { return cell_; } ///< [m]
  double merge_distance() const { return merge_; } ///< [m]
  Eigen::Matrix3Xd points() const;           ///< a copy, in insertion order (3 x N)

  /// Index of the stored point nearest to `q` [m] by scanning every point (the benchmark's
  /// reference); -1 when the cloud is empty. `distance` receives its distance [m].
  long nearest_brute_force(const Eigen::Vector3d& q, double* distance = nullptr) const;
  /// The same answer from the hash, searching cells ring by ring (exact).
  long nearest(const Eigen::Vector3d& q, double* distance = nullptr) const;

 private:
  friend class HapticRenderer;
  using Key = std::uint64_t;
  struct KeyHash {
    std::size_t operator()(Key k) const noexcept;
  };
  Key key_of(const Eigen::Vector3d& p) const;
  static Key pack(long ix, long iy, long iz);
  bool has_duplicate_locked(const Eigen::Vector3d& p) const;
  /// Appends the indices of points in cells overlapping [lo, hi] to `out` (lock held).
  void gather_locked(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<std::uint32_t>& out) const;

  double cell_;
  double inv_cell_;
  double merge_;
  mutable std::mutex mutex_;
  std::vector<Eigen::Vector3d> points_;
  std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> cells_;
};

}  // namespace pretouch::haptics
