#pragma once
/// \file busy_flag.hpp
/// Refusing concurrent use instead of corrupting memory. The bindings release the GIL
/// while the core computes, so two Python threads can enter one C++ object at once; the
/// objects that keep per-call state (a streaming estimator's buffers, a world's lazily
/// built ray-casting structure) guard their entry points with these flags and throw
/// pretouch::ConcurrentUseError on overlap. The check is one atomic exchange at entry and
/// one store at exit: no lock is held, nobody waits, and a correct single-threaded
/// caller pays a few nanoseconds per call.

#include <atomic>
#include <string>
#include <thread>

#include "pretouch/common/errors.hpp"

namespace pretouch {

/// An exclusive busy flag, re-entrant for the thread that holds it (an entry point may
/// call another guarded entry point of the same object).
class BusyFlag {
 public:
  BusyFlag() = default;
  // A moved or copied object starts free: the flag guards an object, not a value.
  BusyFlag(const BusyFlag&) noexcept {}
  BusyFlag& operator=(const BusyFlag&) noexcept { return *this; }

  /// Claims the flag for this thread; returns false when this thread already held it
  /// (nothing to release). Throws ConcurrentUseError naming `what` when another thread
  /// holds it.
  bool acquire(const char* what) {
    const std::thread::id me = std::this_thread::get_id();
    std::thread::id expected{};
    if (owner_.compare_exchange_strong(expected, me)) return true;
    if (expected == me) return false;
    throw ConcurrentUseError(std::string(what) +
                             " is already in use by another thread; it is not thread-safe: "
                             "use one per thread (or a lock around every call)");
  }
  void release() { owner_.store(std::thread::id{}); }

 private:
  std::atomic<std::thread::id> owner_{};
};

/// RAII holder of a BusyFlag for one call.
class BusyGuard {
 public:
  BusyGuard(BusyFlag& flag, const char* what) : flag_(flag), owned_(flag.acquire(what)) {}
  ~BusyGuard() {
    if (owned_) flag_.release();
  }
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  BusyFlag& flag_;
  bool owned_;
};

/// Many readers or one writer, refused rather than waited for: queries (const) may
/// overlap each other; a change (writer) may overlap nothing. Readers and the writer
/// each announce themselves before checking the other side (sequentially consistent
/// atomics), so of two overlapping calls at least one sees the other and throws.
class ReadWriteBusy {
 public:
  ReadWriteBusy() = default;
  ReadWriteBusy(const ReadWriteBusy&) noexcept {}
  ReadWriteBusy& operator=(const ReadWriteBusy&) noexcept { return *this; }

  void begin_read(const char* what) const {
    readers_.fetch_add(1);
    if (writer_.load()) {
      readers_.fetch_sub(1);
      throw ConcurrentUseError(std::string(what) +
                               " was queried while another thread was changing it; "
                               "changes must not overlap queries");
    }
  }
  void end_read() const { readers_.fetch_sub(1); }

  void begin_write(const char* what) {
    if (writer_.exchange(true))
      throw ConcurrentUseError(std::string(what) +
                               " was changed by two threads at once; changes must not overlap");
    if (readers_.load() != 0) {
      writer_.store(false);
      throw ConcurrentUseError(std::string(what) +
                               " was changed while another thread was querying it (casting "
                               "rays or capturing); changes must not overlap queries");
    }
  }
  void end_write() { writer_.store(false); }

 private:
  mutable std::atomic<int> readers_{0};
  std::atomic<bool> writer_{false};
};

/// RAII reader scope of a ReadWriteBusy.
class ReadScope {
 public:
  ReadScope(const ReadWriteBusy& busy, const char* what) : busy_(&busy) { busy.begin_read(what); }
  ~ReadScope() {
    if (busy_) busy_->end_read();
  }
  ReadScope(ReadScope&& other) noexcept : busy_(other.busy_) { other.busy_ = nullptr; }
  ReadScope(const ReadScope&) = delete;
  ReadScope& operator=(const ReadScope&) = delete;
  ReadScope& operator=(ReadScope&&) = delete;

 private:
  const ReadWriteBusy* busy_;
};

/// RAII writer scope of a ReadWriteBusy.
class WriteScope {
 public:
  WriteScope(ReadWriteBusy& busy, const char* what) : busy_(busy) { busy.begin_write(what); }
  ~WriteScope() { busy_.end_write(); }
  WriteScope(const WriteScope&) = delete;
  WriteScope& operator=(const WriteScope&) = delete;

 private:
  ReadWriteBusy& busy_;
};

}  // namespace pretouch
