#include "pretouch/dsp/spectrum.hpp"

#include <algorithm>
#include <cmath>

#include "pretouch/common/check.hpp"

namespace pretouch::dsp {

void subtract_spectra(const double* sensing, const double* reference, std::size_t n,
                      SubtractionMode mode, double* out) {
  if (mode == SubtractionMode::Linear) {
    for (std::size_t k = 0; k < n; ++k) out[k] = sensing[k] - reference[k];
    return;
  }
  // One logarithm per bin: 10 log10(a) - 10 log10(b) = 10 log10(a / b).
  for (std::size_t k = 0; k < n; ++k)
    out[k] = 10.0 * std::log10(std::max(sensing[k], kPowerFloor) /
                               std::max(reference[k], kPowerFloor));
}

void moving_average(const double* in, std::size_t n, std::size_t width, double* out) {
  if (width == 0 || width % 2 == 0) fail_argument("smoothing_width", "an odd number >= 1", width);
  if (n == 0) return;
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
