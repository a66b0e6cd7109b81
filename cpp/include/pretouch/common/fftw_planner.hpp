#pragma once
/// \file fftw_planner.hpp
/// FFTW plans for the whole library, made the same way everywhere:
/// - FFTW_ESTIMATE: the plan is chosen by FFTW's heuristics, not by timing candidate plans
///   as FFTW_MEASURE does, so two processes (or two runs) get the same plan and therefore
///   bit-identical results. It also makes planning take microseconds instead of seconds to
///   minutes for awkward sizes (a prime length near 1e6, 2^27).
/// - Only the planner calls (fftw_plan_*, fftw_destroy_plan) are serialized, under one
///   process-wide mutex, because FFTW's planner is not thread-safe; executing a plan
///   (fftw_execute*) takes no lock, so threads never wait for each other's transforms.
/// - Lengths are checked against kMaxFftLength before anything is allocated, and every
///   FFTW allocation is checked (std::bad_alloc instead of a null pointer).

#include <cstddef>
#include <mutex>

namespace pretouch {

/// Longest FFT the library plans [samples]: 2^24 (16.8 M points, 128 MiB of input and
/// 128 MiB of spectrum). Far above any sensor setting (the thesis uses 1024) and far below
/// FFTW's int-sized lengths, so no length is ever truncated by a cast to int.
inline constexpr std::size_t kMaxFftLength = std::size_t(1) << 24;

/// The mutex that serializes FFTW planner calls across the library.
std::mutex& fftw_planner_mutex();

/// Throws InputError("<name> must be in [1, 16777216] (the longest FFT planned), got n")
/// unless 1 <= n <= kMaxFftLength.
void require_fft_length(const char* name, std::size_t n);

/// fftw_alloc_real / fftw_alloc_complex that throw std::bad_alloc instead of returning
/// null. `n` is in doubles or in complex values [count].
double* fftw_alloc_real_checked(std::size_t n);
double* fftw_alloc_complex_checked(std::size_t n);  ///< 2 n doubles, interleaved re, im

/// Plans (FFTW_ESTIMATE, under the planner mutex) a real-to-complex transform of n
/// points from `in` (n doubles) to `out` (n/2 + 1 complex values, interleaved), or the
/// complex-to-real inverse. n must pass require_fft_length. Returns an fftw_plan as
/// void* so that this header does not need fftw3.h; never null (throws InputError naming
/// `name` if FFTW cannot plan the length).
void* fftw_plan_r2c(const char* name, std::size_t n, double* in, double* out);
void* fftw_plan_c2r(const char* name, std::size_t n, double* in, double* out);

/// fftw_destroy_plan under the planner mutex; null is ignored.
void fftw_destroy_plan_locked(void* plan);

/// For benchmarks/bench_dsp.py only: mean time of one n-point r2c execution [s] over
/// `repeats` executions, with a plan made by FFTW_ESTIMATE (what the library uses) or by
/// FFTW_MEASURE (what it used before: faster plans for some sizes, chosen by timing, so
/// not the same in every process). Also returns the planning time [s] in *plan_seconds.
double time_r2c(std::size_t n, std::size_t repeats, bool measure, double* plan_seconds);

}  // namespace pretouch
