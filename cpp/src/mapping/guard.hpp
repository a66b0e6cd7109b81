#pragma once
// Private to src/mapping: the busy flag behind OccupancyMap's thread-safety contract. A
// writer takes it 0 -> -1, a reader n -> n + 1 (n >= 0); a call that finds it taken the
// other way throws ConcurrentUseError at once instead of waiting, so misuse is loud and
// never corrupts the tree.

#include <atomic>

#include "pretouch/common/errors.hpp"
#include "pretouch/mapping/occupancy_map.hpp"

namespace pretouch::mapping {

class WriteGuard {
 public:
  explicit WriteGuard(const OccupancyMap& map) : flag_(*map.busy_) {
    int idle = 0;
    if (!flag_.compare_exchange_strong(idle, -1))
      throw ConcurrentUseError(
          "OccupancyMap is in use by another thread; a map may be changed by one thread at a time");
  }
  ~WriteGuard() { flag_.store(0); }
  WriteGuard(const WriteGuard&) = delete;
  WriteGuard& operator=(const WriteGuard&) = delete;

 private:
  std::atomic<int>& flag_;
};

class ReadGuard {
 public:
  explicit ReadGuard(const OccupancyMap& map) : flag_(*map.busy_) {
    int n = flag_.load();
    do {
      if (n < 0)
        throw ConcurrentUseError("OccupancyMap is being changed by another thread; read it after that call returns");
    } while (!flag_.compare_exchange_weak(n, n + 1));
  }
  ~ReadGuard() { flag_.fetch_sub(1); }
  ReadGuard(const ReadGuard&) = delete;
  ReadGuard& operator=(const ReadGuard&) = delete;

 private:
  std::atomic<int>& flag_;
};

}  // namespace pretouch::mapping
