#include "pretouch/dsp/welch.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include "pretouch/common/check.hpp"
#include "pretouch/common/fftw_planner.hpp"

namespace pretouch::dsp {

namespace {
// Sum with four independent accumulators: a single running sum is one long chain of
// dependent additions (4 cycles each), the most expensive step of a segment after the FFT.
double sum_of(const double* x, std::size_t n) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += x[i];
    s1 += x[i + 1];
    s2 += x[i + 2];
    s3 += x[i + 3];
  }
  for (; i < n; ++i) s0 += x[i];
  return (s0 + s1) + (s2 + s3);
}
}  // namespace

struct WelchEstimator::Plan {
  fftw_plan plan = nullptr;
  double* in = nullptr;            // nfft real samples (segment, zero padded)
  fftw_complex* out = nullptr;     // nfft/2 + 1 bins
  std::vector<double> accumulator; // nfft/2 + 1 summed periodograms
  std::vector<double> per_segment; // median average only: segments x bins
  double scale = 1.0;
  // Linear detrend: least squares against t = i - mean(i); precomputed sum of t^2.
  double t_mean = 0.0, t_sq_sum = 0.0;

  ~Plan() {
    fftw_destroy_plan_locked(plan);
    fftw_free(in);
    fftw_free(out);
  }
};

WelchEstimator::WelchEstimator(WelchConfig config) : config_(std::move(config)) {
  require_positive("fs", config_.fs);
  const std::size_t nperseg = config_.window.size();
  if (nperseg == 0) fail_argument("nperseg", ">= 1", nperseg);
  for (double w : config_.window)
    if (!std::isfinite(w)) fail_argument("window", "finite in every sample", w);
  if (config_.noverlap >= nperseg)
    fail_argument("noverlap", "less than nperseg", config_.noverlap);
  if (config_.nfft == 0) config_.nfft = nperseg;
  if (config_.nfft < nperseg) fail_argument("nfft", ">= nperseg", config_.nfft);
  // Before any allocation: a huge nfft is refused with the limit, not attempted.
  require_fft_length("nfft", config_.nfft);

  plan_ = std::make_unique<Plan>();
  const std::size_t nfft = config_.nfft, bins = nfft / 2 + 1;
  plan_->in = fftw_alloc_real_checked(nfft);
  plan_->out = reinterpret_cast<fftw_complex*>(fftw_alloc_complex_checked(bins));
  std::fill(plan_->in, plan_->in + nfft, 0.0);
  plan_->accumulator.assign(bins, 0.0);
  // FFTW_ESTIMATE (common/fftw_planner.hpp): the same plan in every process, so readings
  // are bit-identical across runs; only the planner call is serialized.
  plan_->plan = static_cast<fftw_plan>(
      fftw_plan_r2c("nfft", nfft, plan_->in, &plan_->out[0][0]));

  double sum_w = 0.0, sum_w2 = 0.0;
  for (double w : config_.window) {
    sum_w += w;
    sum_w2 += w * w;
  }
  const double norm = config_.scaling == Scaling::Density ? config_.fs * sum_w2 : sum_w * sum_w;
  if (!(norm > 0.0)) fail_argument("window", "not all zero", "an all-zero window");
  plan_->scale = 1.0 / norm;
  plan_->t_mean = 0.5 * static_cast<double>(nperseg - 1);
  for (std::size_t i = 0; i < nperseg; ++i) {
    const double t = static_cast<double>(i) - plan_->t_mean;
    plan_->t_sq_sum += t * t;
  }
}

WelchEstimator::~WelchEstimator() = default;
WelchEstimator::WelchEstimator(WelchEstimator&&) noexcept = default;
WelchEstimator& WelchEstimator::operator=(WelchEstimator&&) noexcept = default;

std::size_t WelchEstimator::n_frequencies() const {
  return config_.onesided ? config_.nfft / 2 + 1 : config_.nfft;
}

std::vector<double> WelchEstimator::frequencies() const {
  const std::size_t nfft = config_.nfft, count = n_frequencies();
  const double df = config_.fs / static_cast<double>(nfft);
  std::vector<double> f(count);
  for (std::size_t k = 0; k < count; ++k) {
    // fftfreq: bins at and above ceil(nfft/2) are the negative frequencies.
    const bool negative = !config_.onesided && k >= (nfft + 1) / 2;
    f[k] = df * (negative ? static_cast<double>(k) - static_cast<double>(nfft)
                          : static_cast<double>(k));
  }
  return f;
}

std::size_t WelchEstimator::n_segments(std::size_t n) const {
  const std::size_t nperseg = config_.window.size();
  if (n < nperseg) return 0;
  return (n - config_.noverlap) / (nperseg - config_.noverlap);
}

void WelchEstimator::estimate(const double* x, std::size_t n, double* psd) {
  const std::size_t nperseg = config_.window.size(), nfft = config_.nfft;
  const std::size_t bins = nfft / 2 + 1, step = nperseg - config_.noverlap;
  const std::size_t segments = n_segments(n);
  if (segments == 0) fail_argument("x", "at least nperseg samples long", n);
  Plan& p = *plan_;
  const bool median = config_.average == Average::Median;
  if (median) p.per_segment.resize(segments * bins);
  std::fill(p.accumulator.begin(), p.accumulator.end(), 0.0);
  const double* w = config_.window.data();

  for (std::size_t s = 0; s < segments; ++s) {
    const double* seg = x + s * step;
    double offset = 0.0, slope = 0.0;
    if (config_.detrend != Detrend::None) {
      offset = sum_of(seg, nperseg) / static_cast<double>(nperseg);
      if (config_.detrend == Detrend::Linear && p.t_sq_sum > 0.0) {
        double cross = 0.0;
        for (std::size_t i = 0; i < nperseg; ++i)
          cross += (static_cast<double>(i) - p.t_mean) * seg[i];
        slope = cross / p.t_sq_sum;
        offset -= slope * p.t_mean;  // line value at i is offset + slope * i
      }
    }
    double* __restrict in = p.in;  // no aliasing: lets the compiler vectorize
    if (slope == 0.0) {
      for (std::size_t i = 0; i < nperseg; ++i) in[i] = (seg[i] - offset) * w[i];
    } else {
      for (std::size_t i = 0; i < nperseg; ++i)
        in[i] = (seg[i] - offset - slope * static_cast<double>(i)) * w[i];
    }
    // p.in[nperseg..nfft) stays zero: FFTW's r2c with a fresh plan does not write input.
    fftw_execute_dft_r2c(p.plan, p.in, p.out);
    double* __restrict dst = median ? p.per_segment.data() + s * bins : p.accumulator.data();
    const double* __restrict spectrum = &p.out[0][0];  // interleaved re, im
    if (median) {
      for (std::size_t k = 0; k < bins; ++k)
        dst[k] = spectrum[2 * k] * spectrum[2 * k] + spectrum[2 * k + 1] * spectrum[2 * k + 1];
    } else {
      for (std::size_t k = 0; k < bins; ++k)
        dst[k] += spectrum[2 * k] * spectrum[2 * k] + spectrum[2 * k + 1] * spectrum[2 * k + 1];
    }
  }

  if (median) {
    // scipy: median over segments, divided by the median bias of chi-square(2).
    std::vector<double>& column = p.accumulator;  // reuse as scratch per bin
    std::vector<double> values(segments);
    const double bias = median_bias(segments);
    for (std::size_t k = 0; k < bins; ++k) {
      for (std::size_t s = 0; s < segments; ++s) values[s] = p.per_segment[s * bins + k];
      const std::size_t mid = segments / 2;
      std::nth_element(values.begin(), values.begin() + mid, values.end());
      double m = values[mid];
      if (segments % 2 == 0) {
        const double lower = *std::max_element(values.begin(), values.begin() + mid);
        m = 0.5 * (m + lower);
      }
      column[k] = m / bias;
    }
  } else {
    const double inv = 1.0 / static_cast<double>(segments);
    for (double& v : p.accumulator) v *= inv;
  }

  const double scale = p.scale;
  if (config_.onesided) {
    // Double every bin but DC and (for even nfft) Nyquist: power of the negative side.
    const std::size_t last_doubled = nfft % 2 == 0 ? bins - 1 : bins;
    for (std::size_t k = 0; k < bins; ++k) {
      const double factor = (k == 0 || k >= last_doubled) ? scale : 2.0 * scale;
      psd[k] = p.accumulator[k] * factor;
    }
  } else {
    for (std::size_t k = 0; k < bins; ++k) psd[k] = p.accumulator[k] * scale;
    for (std::size_t k = bins; k < nfft; ++k) psd[k] = p.accumulator[nfft - k] * scale;
  }
}

double median_bias(std::size_t n) {
  double bias = 1.0;
  for (std::size_t i = 1; i <= (n - 1) / 2; ++i) {
    const double ii2 = 2.0 * static_cast<double>(i);
    bias += 1.0 / (ii2 + 1.0) - 1.0 / ii2;
  }
  return bias;
}

}  // namespace pretouch::dsp
