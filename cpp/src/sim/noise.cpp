#include "pretouch/sim/noise.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "pretouch/common/check.hpp"
#include "pretouch/common/fftw_planner.hpp"

namespace pretouch::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

std::size_t next_pow2(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// PSD at f from knots: log-log between positive neighbours, linear next to a zero, flat
// below the first knot, zero above the last.
double interpolate_psd(const std::vector<double>& f, const std::vector<double>& p, double x) {
  if (x <= f.front()) return p.front();
  if (x > f.back()) return 0.0;
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(f.begin(), f.end(), x) - f.begin());
  const std::size_t lo = i - 1, hi = std::min(i, f.size() - 1);
  if (hi == lo) return p[lo];
  if (p[lo] > 0.0 && p[hi] > 0.0) {
    const double t = std::log(x / f[lo]) / std::log(f[hi] / f[lo]);
    return std::exp(std::log(p[lo]) + t * (std::log(p[hi]) - std::log(p[lo])));
  }
  const double t = (x - f[lo]) / (f[hi] - f[lo]);
  return p[lo] + t * (p[hi] - p[lo]);
}

void validate_knots(const std::vector<double>& f, const std::vector<double>& p) {
  if (f.empty()) fail_argument("knot_frequencies", "non-empty", "an empty list");
  if (f.size() != p.size())
    fail_argument("knot_psd", "the length of knot_frequencies", p.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    require_positive("knot_frequencies", f[i]);
    require_non_negative("knot_psd", p[i]);
    if (i > 0 && !(f[i] > f[i - 1])) fail_argument("knot_frequencies", "strictly increasing", f[i]);
  }
}
}  // namespace

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) s = splitmix64(x);
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

namespace {
// Marsaglia and Tsang's ziggurat (J. Stat. Softw. 5(8), 2000) in the 256-layer, 52-bit
// form numpy's Generator.standard_normal uses: layer i is the box [0, x_i] x [f(x_i),
// f(x_{i+1})] of f(x) = exp(-x^2 / 2), all of equal area v; a draw takes one 64-bit word
// (8 bits of layer, 1 of sign, 52 of abscissa) and returns at once when the abscissa lies
// inside the layer's inner rectangle (about 99 % of draws); otherwise a wedge test against
// f, or the exact tail beyond r (layer 0, Marsaglia 1964). No libm call on the fast path:
// Box-Muller's log, sqrt and sincos for every pair made audio synthesis ~20 ns a draw.
constexpr int kLayers = 256;
constexpr double kR = 3.6541528853610087963519472518;  // x of the base layer's edge
constexpr double kV = 4.92867323399e-3;                // each layer's area
struct Ziggurat {
  std::uint64_t k[kLayers];  // inner-rectangle bound of each layer, as a 52-bit abscissa
  double w[kLayers];         // abscissa scale: x = u52 * w
  double f[kLayers];         // f at each layer's outer edge
  Ziggurat() {
    const double m = 0x1.0p52;
    double dn = kR, tn = kR;
    const double q = kV / std::exp(-0.5 * dn * dn);
    k[0] = static_cast<std::uint64_t>((dn / q) * m);
    k[1] = 0;
    w[0] = q / m;
    w[kLayers - 1] = dn / m;
    f[0] = 1.0;
    f[kLayers - 1] = std::exp(-0.5 * dn * dn);
    for (int i = kLayers - 2; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(kV / dn + std::exp(-0.5 * dn * dn)));
      k[i + 1] = static_cast<std::uint64_t>((dn / tn) * m);
      tn = dn;
      f[i] = std::exp(-0.5 * dn * dn);
      w[i] = dn / m;
    }
  }
};
// Built at load time (a function-local static would test its guard on every draw).
const Ziggurat kZiggurat;
}  // namespace

double Rng::normal() {
  const Ziggurat& z = kZiggurat;
  for (;;) {
    std::uint64_t r = next();
    const int layer = static_cast<int>(r & 0xff);
    r >>= 8;
    const bool negative = r & 0x1;
    const std::uint64_t u = (r >> 1) & 0x000fffffffffffffull;
    // u < 2^52: the signed conversion is exact and one instruction.
    const double x = static_cast<double>(static_cast<std::int64_t>(u)) * z.w[layer];
    if (u < z.k[layer]) return negative ? -x : x;
    if (layer == 0) {
      // The tail beyond r: x = r + e1 / r accepted when 2 e2 > (e1 / r)^2 (e exponential);
      // 1 - uniform() is in (0, 1], so the logs are finite.
      for (;;) {
        const double xx = -std::log(1.0 - uniform()) / kR;
        const double yy = -std::log(1.0 - uniform());
        if (yy + yy > xx * xx) return negative ? -(kR + xx) : kR + xx;
      }
    }
    // The wedge between the inner rectangle and f.
    if ((z.f[layer - 1] - z.f[layer]) * uniform() + z.f[layer] < std::exp(-0.5 * x * x))
      return negative ? -x : x;
  }
}

void Rng::fill_normal(double* x, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) x[i] = normal();
}

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t x = seed ^ (0xD1B54A32D192ED03ull * (stream + 1));
  return splitmix64(x);
}

FftConvolver::FftConvolver(std::size_t block, std::size_t max_taps)
    : block_(block), max_taps_(max_taps) {
  if (block == 0) fail_argument("block", ">= 1 sample", block);
  if (max_taps == 0) fail_argument("max_taps", ">= 1 sample", max_taps);
  // Bounded before next_pow2, which would never end for sizes above 2^63.
  require_fft_length("block", block);
  require_fft_length("max_taps", max_taps);
  nfft_ = next_pow2(block + max_taps - 1);
  const std::size_t nc = nfft_ / 2 + 1;
  require_fft_length("block + max_taps - 1 (rounded up to a power of 2)", nfft_);
  time_ = fftw_alloc_real_checked(nfft_);
  spectrum_ = fftw_alloc_complex_checked(nc);
  taps_freq_ = fftw_alloc_complex_checked(nc);
  forward_ = fftw_plan_r2c("block", nfft_, time_, spectrum_);
  inverse_ = fftw_plan_c2r("block", nfft_, spectrum_, time_);
  std::fill(taps_freq_, taps_freq_ + 2 * nc, 0.0);
  taps_freq_[0] = 1.0;  // identity until taps are set
  tail_.assign(nfft_, 0.0);
}

FftConvolver::~FftConvolver() {
  fftw_destroy_plan_locked(forward_);
  fftw_destroy_plan_locked(inverse_);
  fftw_free(time_);
  fftw_free(spectrum_);
  fftw_free(taps_freq_);
}

void FftConvolver::set_taps(const double* taps, std::size_t n) {
  if (n == 0 || n > max_taps_) fail_argument("taps", "1 to max_taps long", n);
  std::fill(time_, time_ + nfft_, 0.0);
  std::copy(taps, taps + n, time_);
  fftw_execute(static_cast<fftw_plan>(forward_));
  // Fold the inverse transform's 1/nfft into the stored response once.
  const double scale = 1.0 / static_cast<double>(nfft_);
  for (std::size_t k = 0; k < 2 * (nfft_ / 2 + 1); ++k) taps_freq_[k] = spectrum_[k] * scale;
}

void FftConvolver::set_response(const double* re_im) {
  // Inverse-transform the response sampled on this grid, keep max_taps taps.
  const std::size_t nc = nfft_ / 2 + 1;
  std::copy(re_im, re_im + 2 * nc, spectrum_);
  fftw_execute(static_cast<fftw_plan>(inverse_));
  const double scale = 1.0 / static_cast<double>(nfft_);
  std::vector<double> taps(max_taps_);
  for (std::size_t i = 0; i < max_taps_; ++i) taps[i] = time_[i] * scale;
  set_taps(taps.data(), max_taps_);
}

void FftConvolver::process(const double* in, double* out, std::size_t count) {
  if (count > block_) fail_argument("count", "<= block", count);
  std::copy(in, in + count, time_);
  std::fill(time_ + count, time_ + nfft_, 0.0);
  fftw_execute(static_cast<fftw_plan>(forward_));
  const std::size_t nc = nfft_ / 2 + 1;
  for (std::size_t k = 0; k < nc; ++k) {
    const double a = spectrum_[2 * k], b = spectrum_[2 * k + 1];
    const double c = taps_freq_[2 * k], d = taps_freq_[2 * k + 1];
    spectrum_[2 * k] = a * c - b * d;
    spectrum_[2 * k + 1] = a * d + b * c;
  }
  fftw_execute(static_cast<fftw_plan>(inverse_));
  // time_ holds count + taps - 1 valid samples (nfft >= block + taps - 1): the first
  // count go out with the tail of earlier pieces, the rest joins the tail.
  for (std::size_t i = 0; i < count; ++i) out[i] = time_[i] + tail_[i];
  const std::size_t rest = nfft_ - count;
  for (std::size_t i = 0; i < rest; ++i) tail_[i] = time_[count + i] + tail_[count + i];
  std::fill(tail_.begin() + static_cast<std::ptrdiff_t>(rest), tail_.end(), 0.0);
}

void FftConvolver::reset() { std::fill(tail_.begin(), tail_.end(), 0.0); }

std::vector<double> psd_shaping_filter(const std::vector<double>& f, const std::vector<double>& p,
                                       double fs, std::size_t taps) {
  validate_knots(f, p);
  require_positive("sample_rate", fs);
  if (taps < 16 || taps % 2) fail_argument("taps", "even and >= 16", taps);
  // Zero-phase magnitude on a taps-point grid: unit-variance white noise has one-sided
  // PSD 2 / fs, so |H|^2 = psd * fs / 2. Its inverse DFT, centred and Hann-tapered,
  // is the linear-phase FIR (the taper smooths the response over about two bins).
  const std::size_t m = taps;
  std::vector<double> mag(m / 2 + 1);
  for (std::size_t k = 0; k <= m / 2; ++k) {
    const double fk = static_cast<double>(k) * fs / static_cast<double>(m);
    mag[k] = std::sqrt(interpolate_psd(f, p, std::max(fk, 1e-12)) * fs / 2.0);
  }
  // Real, even spectrum times (-1)^k centres the impulse response at m / 2.
  std::vector<double> h(m);
  {
    require_fft_length("taps", m);
    double* spec = fftw_alloc_complex_checked(m / 2 + 1);
    double* out = fftw_alloc_real_checked(m);
    const auto plan = static_cast<fftw_plan>(fftw_plan_c2r("taps", m, spec, out));
    for (std::size_t k = 0; k <= m / 2; ++k) {
      spec[2 * k] = (k % 2 ? -1.0 : 1.0) * mag[k];
      spec[2 * k + 1] = 0.0;
    }
    fftw_execute(plan);
    for (std::size_t n = 0; n < m; ++n) {
      const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(n) / static_cast<double>(m));
      h[n] = w * out[n] / static_cast<double>(m);
    }
    fftw_destroy_plan_locked(plan);
    fftw_free(spec);
    fftw_free(out);
  }
  // The taper lowers the power of broadband responses slightly; restore the target's
  // total power (sum |H|^2 over the grid) so the output variance is the PSD's integral.
  double target = 0.0, got = 0.0;
  for (std::size_t k = 0; k <= m / 2; ++k) target += mag[k] * mag[k] * ((k == 0 || k == m / 2) ? 1.0 : 2.0);
  target /= static_cast<double>(m);
  for (double v : h) got += v * v;
  if (got > 0.0) {
    const double g = std::sqrt(target / got);
    for (double& v : h) v *= g;
  }
  return h;
}

namespace {
// A shaping filter ready to run: its FIR designed and transformed, its FFTW plans made.
struct PreparedFilter {
  std::vector<double> f, p;
  double fs;
  std::size_t taps;
  std::unique_ptr<FftConvolver> conv;
};

// The convolver of the filter for (f, p, fs, taps), built on first use and kept (per
// thread, the last 8 filters): a probe renders the same two ambient spectra for each
// channel, and designing the filter and planning its FFTs (FFTW recomputes its twiddles
// for every new plan) cost more than rendering a probe's samples. The filter is a pure
// function of its key, and a convolver after reset() is a new one with the same taps, so
// the samples are the same bit for bit.
FftConvolver& prepared_filter(const std::vector<double>& f, const std::vector<double>& p, double fs,
                              std::size_t taps) {
  thread_local std::vector<PreparedFilter> cache;
  for (PreparedFilter& e : cache)
    if (e.fs == fs && e.taps == taps && e.f == f && e.p == p) {
      e.conv->reset();
      return *e.conv;
    }
  const std::vector<double> h = psd_shaping_filter(f, p, fs, taps);
  auto conv = std::make_unique<FftConvolver>(taps, taps);
  conv->set_taps(h.data(), h.size());
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back(PreparedFilter{f, p, fs, taps, std::move(conv)});
  return *cache.back().conv;
}
}  // namespace

std::vector<double> shaped_noise(const std::vector<double>& f, const std::vector<double>& p,
                                 std::size_t n, double fs, std::uint64_t seed) {
  validate_knots(f, p);
  require_positive("sample_rate", fs);
  // Resolve the finest knot spacing with about four grid points.
  double finest = fs / 2.0;
  for (std::size_t i = 1; i < f.size(); ++i) finest = std::min(finest, f[i] - f[i - 1]);
  const std::size_t taps = std::min<std::size_t>(
      4096, std::max<std::size_t>(256, next_pow2(static_cast<std::size_t>(std::ceil(4.0 * fs / finest)))));
  FftConvolver& conv = prepared_filter(f, p, fs, taps);
  Rng rng(seed);
  std::vector<double> white(taps), block(taps);
  // Warm up one filter length so that the first output sample is already stationary.
  rng.fill_normal(white.data(), taps);
  conv.process(white.data(), block.data());
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; i += taps) {
    rng.fill_normal(white.data(), taps);
    conv.process(white.data(), block.data());
    std::copy(block.begin(), block.begin() + static_cast<std::ptrdiff_t>(std::min(taps, n - i)),
              out.begin() + static_cast<std::ptrdiff_t>(i));
  }
  return out;
}

std::vector<double> burst_envelope(std::size_t n, double fs, double mean_on, double mean_off,
                                   double ramp, std::uint64_t seed) {
  require_positive("sample_rate", fs);
  require_positive("mean_on", mean_on);
  require_positive("mean_off", mean_off);
  require_non_negative("ramp", ramp);
  Rng rng(seed);
  std::vector<double> env(n, 0.0);
  const std::size_t ramp_n = static_cast<std::size_t>(std::round(ramp * fs));
  std::size_t i = 0;
  bool on = false;
  while (i < n) {
    const double mean = on ? mean_on : mean_off;
    const std::size_t len = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::round(-mean * std::log(1.0 - rng.uniform()) * fs)));
    const std::size_t end = std::min(n, i + len);
    if (on) {
      const std::size_t r = std::min(ramp_n, len / 2);
      for (std::size_t j = i; j < end; ++j) {
        const std::size_t from_start = j - i, to_end = i + len - 1 - j;
        double g = 1.0;
        if (r > 0 && from_start < r) g = 0.5 - 0.5 * std::cos(kPi * static_cast<double>(from_start) / static_cast<double>(r));
        if (r > 0 && to_end < r) g = std::min(g, 0.5 - 0.5 * std::cos(kPi * static_cast<double>(to_end) / static_cast<double>(r)));
        env[j] = g;
      }
    }
    i = end;
    on = !on;
  }
  return env;
}

}  // namespace pretouch::sim
