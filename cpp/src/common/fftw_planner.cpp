#include "pretouch/common/fftw_planner.hpp"

#include <fftw3.h>

#include <algorithm>
#include <chrono>
#include <new>
#include <sstream>

#include "pretouch/common/check.hpp"

namespace pretouch {

std::mutex& fftw_planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

void require_fft_length(const char* name, std::size_t n) {
  if (n >= 1 && n <= kMaxFftLength) return;
  std::ostringstream rule;
  rule << "in [1, " << kMaxFftLength << "] (the longest FFT the library plans)";
  fail_argument(name, rule.str().c_str(), n);
}

double* fftw_alloc_real_checked(std::size_t n) {
  double* p = fftw_alloc_real(n);
  if (!p) throw std::bad_alloc();
  return p;
}

double* fftw_alloc_complex_checked(std::size_t n) {
  fftw_complex* p = fftw_alloc_complex(n);
  if (!p) throw std::bad_alloc();
  return &p[0][0];
}

namespace {
void* checked_plan(const char* name, std::size_t n, fftw_plan plan) {
  if (!plan) fail_argument(name, "a length FFTW can plan", n);
  return plan;
}
}  // namespace

void* fftw_plan_r2c(const char* name, std::size_t n, double* in, double* out) {
  require_fft_length(name, n);
  fftw_plan plan;
  {
    // FFTW_ESTIMATE does not touch the arrays while planning, and takes microseconds:
    // the lock is held only for the planner call itself.
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    plan = fftw_plan_dft_r2c_1d(static_cast<int>(n), in, reinterpret_cast<fftw_complex*>(out),
                                FFTW_ESTIMATE);
  }
  return checked_plan(name, n, plan);
}

void* fftw_plan_c2r(const char* name, std::size_t n, double* in, double* out) {
  require_fft_length(name, n);
  fftw_plan plan;
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    plan = fftw_plan_dft_c2r_1d(static_cast<int>(n), reinterpret_cast<fftw_complex*>(in), out,
                                FFTW_ESTIMATE);
  }
  return checked_plan(name, n, plan);
}

void fftw_destroy_plan_locked(void* plan) {
  if (!plan) return;
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  fftw_destroy_plan(static_cast<fftw_plan>(plan));
}

double time_r2c(std::size_t n, std::size_t repeats, bool measure, double* plan_seconds) {
  require_fft_length("n", n);
  if (repeats == 0) fail_argument("repeats", ">= 1", repeats);
  double* in = fftw_alloc_real_checked(n);
  double* out = fftw_alloc_complex_checked(n / 2 + 1);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  fftw_plan plan;
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    plan = fftw_plan_dft_r2c_1d(static_cast<int>(n), in, reinterpret_cast<fftw_complex*>(out),
                                measure ? FFTW_MEASURE : FFTW_ESTIMATE);
  }
  const auto t1 = clock::now();
  if (plan_seconds) *plan_seconds = std::chrono::duration<double>(t1 - t0).count();
  // Planning with FFTW_MEASURE scribbles on the arrays: fill them after.
  for (std::size_t i = 0; i < n; ++i) in[i] = static_cast<double>(i % 7) - 3.0;
  const auto t2 = clock::now();
  for (std::size_t r = 0; r < repeats; ++r)
    fftw_execute_dft_r2c(plan, in, reinterpret_cast<fftw_complex*>(out));
  const auto t3 = clock::now();
  fftw_destroy_plan_locked(plan);
  fftw_free(in);
  fftw_free(out);
  return std::chrono::duration<double>(t3 - t2).count() / static_cast<double>(repeats);
}

}  // namespace pretouch
