#include "pretouch/dsp/spectrum.hpp"

#include <algorithm>
#include <cmath>

#include "pretouch/common/check.hpp"

#if defined(PRETOUCH_HAVE_LIBMVEC) && defined(__x86_64__)
#include <immintrin.h>
// glibc's vector math library (libmvec): natural log of 2 (SSE2 ABI, dispatched inside
// glibc to the best SSE variant) or 4 (AVX2 ABI) doubles, within 4 ulp of std::log.
// Declared here because glibc's headers only declare them under -ffast-math, which we
// do not want for the whole translation unit.
extern "C" __m128d _ZGVbN2v_log(__m128d);
extern "C" __m256d _ZGVdN4v_log(__m256d);
#define PRETOUCH_VECTOR_LOG 1
#endif

namespace pretouch::dsp {
namespace {

constexpr double kTenOverLn10 = 4.342944819032518276511289;  // 10 / ln(10)

double ratio(const double* a, const double* b, std::size_t k) {
  return std::max(a[k], kPowerFloor) / std::max(b[k], kPowerFloor);
}

#ifdef PRETOUCH_VECTOR_LOG
__attribute__((target("avx2"))) void log_ratio_db_avx2(const double* a, const double* b,
                                                        std::size_t n, double* out) {
  const __m256d floor = _mm256_set1_pd(kPowerFloor), scale = _mm256_set1_pd(kTenOverLn10);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d num = _mm256_max_pd(_mm256_loadu_pd(a + k), floor);
    const __m256d den = _mm256_max_pd(_mm256_loadu_pd(b + k), floor);
    _mm256_storeu_pd(out + k, _mm256_mul_pd(_ZGVdN4v_log(_mm256_div_pd(num, den)), scale));
  }
  for (; k < n; ++k) out[k] = kTenOverLn10 * std::log(ratio(a, b, k));
}

void log_ratio_db_sse2(const double* a, const double* b, std::size_t n, double* out) {
  const __m128d floor = _mm_set1_pd(kPowerFloor), scale = _mm_set1_pd(kTenOverLn10);
  std::size_t k = 0;
  for (; k + 2 <= n; k += 2) {
    const __m128d num = _mm_max_pd(_mm_loadu_pd(a + k), floor);
    const __m128d den = _mm_max_pd(_mm_loadu_pd(b + k), floor);
    _mm_storeu_pd(out + k, _mm_mul_pd(_ZGVbN2v_log(_mm_div_pd(num, den)), scale));
  }
  for (; k < n; ++k) out[k] = kTenOverLn10 * std::log(ratio(a, b, k));
}
#endif

// out[k] = 10 log10(a[k] / b[k]) with both floored: the one logarithm per bin is the
// pipeline's most expensive arithmetic after the FFTs, so it is vectorized where glibc
// offers vector logs.
void log_ratio_db(const double* a, const double* b, std::size_t n, double* out) {
#ifdef PRETOUCH_VECTOR_LOG
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return log_ratio_db_avx2(a, b, n, out);
  return log_ratio_db_sse2(a, b, n, out);
#else
  for (std::size_t k = 0; k < n; ++k) out[k] = kTenOverLn10 * std::log(ratio(a, b, k));
#endif
}

}  // namespace

void subtract_spectra(const double* sensing, const double* reference, std::size_t n,
                      SubtractionMode mode, double* out) {
  if (mode == SubtractionMode::Linear) {
    for (std::size_t k = 0; k < n; ++k) out[k] = sensing[k] - reference[k];
    return;
  }
  // One logarithm per bin: 10 log10(a) - 10 log10(b) = 10 log10(a / b).
  log_ratio_db(sensing, reference, n, out);
}

void moving_average(const double* in, std::size_t n, std::size_t width, double* out) {
  if (width == 0 || width % 2 == 0) fail_argument("smoothing_width", "an odd number >= 1", width);
  if (n == 0) return;
  // Wider than the spectrum, every output is the same mean: refused, not smeared.
  if (width > n) fail_argument("smoothing_width", "<= the number of bins in the spectrum", width);
  const std::size_t half = width / 2;
  // Running sum over the window [k - half, k + half] clipped to [0, n).
  double sum = 0.0;
  std::size_t lo = 0, hi = 0;  // current window is [lo, hi)
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t want_lo = k > half ? k - half : 0;
    const std::size_t want_hi = std::min(n, k + half + 1);
    while (hi < want_hi) sum += in[hi++];
    while (lo < want_lo) sum -= in[lo++];
    out[k] = sum / static_cast<double>(hi - lo);
  }
}

}  // namespace pretouch::dsp
