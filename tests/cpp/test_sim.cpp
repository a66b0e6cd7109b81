// Units of pretouch/sim: the generator, the convolver, shaped noise, the cavity response
// against the acoustics model, and the signal chain's determinism and invariants.
#include <gtest/gtest.h>

#include <random>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "pretouch/acoustics/pipe.hpp"
#include "pretouch/dsp/welch.hpp"
#include "pretouch/dsp/window.hpp"
#include "pretouch/sim/chain.hpp"
#include "pretouch/sim/noise.hpp"

using namespace pretouch;
using namespace pretouch::sim;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

double mean(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}
double variance(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}
}  // namespace

TEST(SimRng, SameSeedSameNumbersDifferentSeedDifferent) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    EXPECT_NE(x, c.normal());
  }
}

TEST(SimRng, NormalHasUnitVarianceAndZeroMean) {
  Rng rng(7);
  std::vector<double> x(200000);
  rng.fill_normal(x.data(), x.size());
  EXPECT_NEAR(mean(x), 0.0, 0.01);     // 4.5 sigma of the mean
  EXPECT_NEAR(variance(x), 1.0, 0.015);  // 4.7 sigma of the variance
}

TEST(SimConvolver, MatchesDirectConvolutionWithAnyChunking) {
  Rng rng(3);
  std::vector<double> x(1000), h(37);
  rng.fill_normal(x.data(), x.size());
  rng.fill_normal(h.data(), h.size());
  std::vector<double> direct(x.size(), 0.0);
  for (std::size_t n = 0; n < x.size(); ++n)
    for (std::size_t k = 0; k < h.size() && k <= n; ++k) direct[n] += h[k] * x[n - k];
  FftConvolver conv(64, 40);
  conv.set_taps(h.data(), h.size());
  std::vector<double> y(x.size());
  std::size_t i = 0, step = 1;
  while (i < x.size()) {  // chunks of 1, 2, ..., 64 samples
    const std::size_t count = std::min({step, x.size() - i, std::size_t{64}});
    conv.process(x.data() + i, y.data() + i, count);
    i += count;
    step = step % 64 + 1;
  }
  for (std::size_t n = 0; n < x.size(); ++n) EXPECT_NEAR(y[n], direct[n], 1e-10) << n;
}

TEST(SimShapedNoise, VarianceIsThePsdIntegralAndBandIsRespected) {
  const double fs = 44100.0, psd = 2e-6;
  const std::vector<double> f{5700.0, 6000.0, 12000.0, 12600.0}, p{psd * 1e-6, psd, psd, psd * 1e-6};
  const auto x = shaped_noise(f, p, 441000, fs, 11);
  // In-band integral 6 kHz x psd, plus the skirts (log-log ramps, < 1 % of it).
  EXPECT_NEAR(variance(x), psd * 6000.0, psd * 6000.0 * 0.04);
  dsp::WelchConfig wc;
  wc.fs = fs;
  wc.window = dsp::make_window(dsp::WindowType::Hann, 1024);
  wc.noverlap = 512;
  dsp::WelchEstimator welch(wc);
  std::vector<double> out(welch.n_frequencies());
  welch.estimate(x.data(), x.size(), out.data());
  const auto freqs = welch.frequencies();
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (freqs[k] > 6500.0 && freqs[k] < 11500.0) EXPECT_NEAR(out[k] / psd, 1.0, 0.15) << freqs[k];
    if (freqs[k] < 4000.0 || freqs[k] > 14000.0) EXPECT_LT(out[k] / psd, 1e-3) << freqs[k];
  }
}

TEST(SimShapedNoise, RejectsBadKnots) {
  EXPECT_THROW(shaped_noise({}, {}, 10, 44100.0, 1), std::invalid_argument);
  EXPECT_THROW(shaped_noise({100.0, 50.0}, {1.0, 1.0}, 10, 44100.0, 1), std::invalid_argument);
  EXPECT_THROW(shaped_noise({100.0}, {-1.0}, 10, 44100.0, 1), std::invalid_argument);
  EXPECT_THROW(shaped_noise({100.0}, {1.0}, 10, 0.0, 1), std::invalid_argument);
}

TEST(SimBurstEnvelope, DutyCycleFollowsTheMeans) {
  const auto env = burst_envelope(44100 * 200, 44100.0, 1.0, 3.0, 0.01, 5);
  double on = 0.0;
  for (double v : env) {
    ASSERT_GE(v, 0.0);
    ASSERT_LE(v, 1.0);
    on += v;
  }
  EXPECT_NEAR(on / static_cast<double>(env.size()), 0.25, 0.07);  // 50 cycles: ~0.03 sigma
}

TEST(SimCavity, RigidObjectResponseIsTheAcousticsModels) {
  ChainConfig c;
  const std::vector<double> f{100.0, 5000.0, 10000.0, 10500.0, 15000.0};
  for (double h : {1e-3, 4e-3, kInf}) {
    const auto r = cavity_response(c, f, h);
    for (std::size_t i = 0; i < f.size(); ++i) {
      // The default's closed-end loss is the acoustics model's extra attenuation.
      const auto ref = acoustics::transfer_function(c.pipe, f[i], h, c.obstacle_radius, c.extra_attenuation);
      EXPECT_NEAR(r[i].real(), ref.first, 1e-9 * std::abs(r[i]));
      EXPECT_NEAR(r[i].imag(), ref.second, 1e-9 * std::abs(r[i]));
    }
  }
}

TEST(SimCavity, GridResponseIsTheExactOneTo1e13) {
  // The chain's per-block form (rotation and expm1) against cavity_response's libm form,
  // on the chain's own grid (1024 points), over the range of distances and materials a
  // probe meets; the peak (where |H| is largest and the denominator smallest) included.
  for (double absorption : {0.0, 0.5}) {
    ChainConfig c;
    c.material.absorption = absorption;
    const std::size_t nfft = 1024;
    std::vector<double> f(nfft / 2 + 1);
    for (std::size_t k = 0; k < f.size(); ++k) f[k] = static_cast<double>(k) * c.sample_rate / nfft;
    for (double h : {5e-5, 3e-4, 1e-3, 2.5e-3, 1e-2, kInf}) {
      const auto exact = cavity_response(c, f, h);
      const auto fast = grid_cavity_response(c, nfft, h);
      ASSERT_EQ(fast.size(), exact.size());
      double worst = 0.0;
      for (std::size_t k = 0; k < f.size(); ++k)
        worst = std::max(worst, std::abs(fast[k] - exact[k]) / std::abs(exact[k]));
      EXPECT_LT(worst, 1e-13) << "h " << h << " absorption " << absorption;
      EXPECT_EQ(fast[0].imag(), 0.0);
    }
  }
  EXPECT_THROW(grid_cavity_response(ChainConfig{}, 1, 1e-3), std::invalid_argument);
}

TEST(SimCavity, CalibratedSensorReadsInTheThesisBand) {
  // Thesis 3.3.1: 6-12 kHz for 0-10 mm (not fitted: what the calibrated cavity then gives).
  ChainConfig c;
  const double f1 = c.pipe.speed_of_sound / (4.0 * effective_length(c, 1e-3));
  const double f10 = c.pipe.speed_of_sound / (4.0 * effective_length(c, 10e-3));
  EXPECT_GT(f1, 6000.0);
  EXPECT_LT(f10, 12000.0);
}

TEST(SimCavity, RegressionFittedRecessReads10700HzAt10mm) {
  // A regression of the one fitted cavity constant (docs/simulator.md, "Cavity"): the 1.0 mm
  // diaphragm recess was chosen so that the sensor reads about 10.7 kHz at 10 mm (Fig. 3.11).
  // Pinned to the value it gives, so that a change to the cavity model shows here.
  ChainConfig c;
  EXPECT_DOUBLE_EQ(c.pipe.length, 6.0e-3);
  const double f10 = c.pipe.speed_of_sound / (4.0 * effective_length(c, 10e-3));
  EXPECT_NEAR(f10, 10691.0, 1.0);
  EXPECT_NEAR(f10, 10700.0, 300.0);
}

TEST(SimCavity, PorousMaterialLowersAndBroadensThePeak) {
  // On the clean preset (no closed-end loss), so that the material's loss stands alone.
  ChainConfig rigid = ChainConfig::clean(), porous = ChainConfig::clean();
  porous.material.absorption = 0.85;
  std::vector<double> f;
  for (double x = 6000.0; x <= 12000.0; x += 5.0) f.push_back(x);
  auto peak = [&](const ChainConfig& c) {
    const auto r = cavity_response(c, f, 2e-3);
    double best = 0.0;
    for (const auto& v : r) best = std::max(best, std::abs(v));
    return best;
  };
  EXPECT_LT(peak(porous), 0.8 * peak(rigid));
  EXPECT_GT(material_attenuation(porous, 2e-3), 1.0);
  EXPECT_EQ(material_attenuation(rigid, 2e-3), 0.0);
  // The default's closed-end loss adds to the material's.
  const ChainConfig def;
  EXPECT_DOUBLE_EQ(material_attenuation(def, 2e-3), def.extra_attenuation);
  // Less confinement: a porous surface reads as if farther away.
  EXPECT_LT(effective_length(porous, 2e-3), effective_length(rigid, 2e-3));
}

namespace {

// Feeds `amb` to `chain` in blocks of varying size (1, 4, 13, ...), at fixed distance h.
void process_in_chunks(SignalChain& chain, const std::vector<double>& amb, double h, std::vector<double>& s,
                       std::vector<double>& r) {
  std::size_t i = 0, step = 1;
  while (i < amb.size()) {
    const std::size_t count = std::min(step, amb.size() - i);
    chain.process(amb.data() + i, nullptr, &h, 1, count, s.data() + i, r.data() + i);
    i += count;
    step = step * 3 % 1000 + 1;
  }
}

}  // namespace

TEST(SimChain, SameSeedSameSamplesAndChunkingDoesNotMatter) {
  ChainConfig c;
  const std::vector<double> fk{100.0, 20000.0}, pk{1e-8, 1e-8};
  const auto amb = shaped_noise(fk, pk, 20000, c.sample_rate, 9);
  const double h = 3e-3;
  std::vector<double> s1(amb.size()), r1(amb.size()), s2(amb.size()), r2(amb.size());
  SignalChain a(c, 77), b(c, 77);
  a.process(amb.data(), nullptr, &h, 1, amb.size(), s1.data(), r1.data());
  process_in_chunks(b, amb, h, s2, r2);
  EXPECT_EQ(s1, s2);
  EXPECT_EQ(r1, r2);
  SignalChain other(c, 78);
  std::vector<double> s3(amb.size()), r3(amb.size());
  other.process(amb.data(), nullptr, &h, 1, amb.size(), s3.data(), r3.data());
  EXPECT_NE(s1, s3);
}

TEST(SimChain, CodesStayInRangeAndLoudSoundEngagesTheAgc) {
  ChainConfig c;
  // 100 dB SPL white noise (2 Pa rms): far above the AGC threshold.
  const std::vector<double> fk{100.0, 20000.0}, pk{4.0 / 19900.0, 4.0 / 19900.0};
  const auto amb = shaped_noise(fk, pk, 44100, c.sample_rate, 4);
  std::vector<double> s(amb.size()), r(amb.size());
  const double h = kInf;
  SignalChain chain(c, 1);
  chain.process(amb.data(), nullptr, &h, 1, amb.size(), s.data(), r.data());
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_GE(s[i], 0.0);
    ASSERT_LE(s[i], 255.0);
    ASSERT_EQ(s[i], std::floor(s[i]));
  }
  EXPECT_LT(chain.agc_gain_db_reference(), -10.0);
  EXPECT_GE(chain.agc_gain_db_reference(), -20.0 - 1e-12);
}

TEST(SimChain, TimeVaryingDistanceWorksAndBadInputThrows) {
  ChainConfig c;
  const std::size_t n = 4096;
  std::vector<double> amb(n), d(n), s(n), r(n), s_fixed(n), r_fixed(n);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 0.05);  // about 68 dB SPL of ambient noise [Pa]
  for (std::size_t i = 0; i < n; ++i) {
    amb[i] = normal(rng);
    d[i] = 1e-3 + 9e-3 * static_cast<double>(i) / n;
  }
  SignalChain chain(c, 2);
  chain.process(amb.data(), nullptr, d.data(), n, n, s.data(), r.data());
  // The same seed and sound with the gap held at 1 mm: the reference channel (no pipe) is
  // identical, the sensing channel mostly not (the ramp moves the cavity block by block).
  const double one_mm = 1e-3;
  SignalChain fixed(c, 2);
  fixed.process(amb.data(), nullptr, &one_mm, 1, n, s_fixed.data(), r_fixed.data());
  EXPECT_EQ(r, r_fixed);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < n; ++i) differ += s[i] != s_fixed[i];
  EXPECT_GT(differ, n / 2);
  for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(s[i] >= 0.0 && s[i] <= 255.0 && s[i] == std::floor(s[i]));
  d[10] = -1.0;
  EXPECT_THROW(chain.process(amb.data(), nullptr, d.data(), n, n, s.data(), r.data()),
               std::invalid_argument);
  EXPECT_THROW(chain.process(amb.data(), nullptr, d.data(), 7, n, s.data(), r.data()),
               std::invalid_argument);
  ChainConfig bad;
  bad.material.absorption = 1.0;
  EXPECT_THROW(SignalChain(bad, 1), std::invalid_argument);
  bad = ChainConfig{};
  bad.adc_bits = 0;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

namespace {
// Codes of a silent input (no sound, no microphone or amplifier noise) at distance h.
std::vector<double> silent_codes(const ChainConfig& c, std::size_t n, std::uint64_t seed) {
  const std::vector<double> amb(n, 0.0);
  std::vector<double> s(n), r(n);
  const double h = 3e-3;
  SignalChain chain(c, seed);
  chain.process(amb.data(), nullptr, &h, 1, n, s.data(), r.data());
  return r;
}

ChainConfig quiet_electronics() {
  ChainConfig c;
  c.mic_noise_density = 0.0;
  c.amp_noise_density = 0.0;
  return c;
}
}  // namespace

TEST(SimAdcEnob, ExcessNoiseHasTheEnobQuantizationPowerAndIsWhite) {
  // An ideal 6-bit converter's error power is (4 LSB8)^2 / 12 = 16/12 LSB8^2: the added
  // Gaussian (15/12) plus the 8-bit truncation's own 1/12 (uniform for sigma >~ 1 LSB).
  ChainConfig c = quiet_electronics();
  c.adc_enob = 6.0;
  const auto r = silent_codes(c, 200000, 3);
  EXPECT_NEAR(variance(r), 16.0 / 12.0, 0.03 * 16.0 / 12.0);
  // White: a one-sample lag carries no correlation (SE 1/sqrt(n) = 0.0022).
  const double m = mean(r);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i + 1 < r.size(); ++i) num += (r[i] - m) * (r[i + 1] - m);
  for (double v : r) den += (v - m) * (v - m);
  EXPECT_LT(std::abs(num / den), 0.01);
}

TEST(SimAdcEnob, CleanPresetIsAnIdealConverterAndBadEnobThrows) {
  const ChainConfig clean = ChainConfig::clean();
  EXPECT_EQ(clean.adc_enob, static_cast<double>(clean.adc_bits));
  EXPECT_EQ(clean.extra_attenuation, 0.0);
  EXPECT_EQ(clean.distance_jitter, 0.0);
  ChainConfig c = clean;
  c.mic_noise_density = 0.0;
  c.amp_noise_density = 0.0;
  // Silence reads the bias code floor(1.25 V x 256 / 5 V) = 64, every sample.
  for (double v : silent_codes(c, 4096, 1)) ASSERT_EQ(v, 64.0);
  c.adc_enob = 0.5;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.adc_enob = std::nan("");
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = clean;
  c.distance_jitter = -1e-4;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = clean;
  c.jitter_time = 0.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(SimDistanceJitter, OffsetIsAnOrnsteinUhlenbeckProcessOnTheBlockGrid) {
  ChainConfig c = quiet_electronics();
  c.distance_jitter = 0.2e-3;
  c.jitter_time = 0.05;
  const std::size_t blocks = 6000;
  const std::vector<double> amb(c.block, 0.0);
  std::vector<double> s(c.block), r(c.block), x(blocks);
  const double h = 3e-3;
  SignalChain chain(c, 5);
  for (std::size_t k = 0; k < blocks; ++k) {
    chain.process(amb.data(), nullptr, &h, 1, c.block, s.data(), r.data());
    x[k] = chain.distance_offset();
  }
  // Stationary std sigma; lag-one correlation a = exp(-block / (tau fs)) = 0.890.
  const double a = std::exp(-static_cast<double>(c.block) / (c.jitter_time * c.sample_rate));
  EXPECT_NEAR(std::sqrt(variance(x)), c.distance_jitter, 0.15 * c.distance_jitter);
  const double m = mean(x);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) num += (x[i] - m) * (x[i + 1] - m);
  for (double v : x) den += (v - m) * (v - m);
  EXPECT_NEAR(num / den, a, 0.03);
}

TEST(SimDistanceJitter, ChunkingDoesNotMatterAndTheReadingsMove) {
  ChainConfig c;
  c.distance_jitter = 0.3e-3;
  c.adc_enob = 6.5;
  const std::vector<double> fk{100.0, 20000.0}, pk{1e-8, 1e-8};
  const auto amb = shaped_noise(fk, pk, 20000, c.sample_rate, 9);
  const double h = 3e-3;
  std::vector<double> s1(amb.size()), r1(amb.size()), s2(amb.size()), r2(amb.size());
  SignalChain a(c, 77), b(c, 77);
  a.process(amb.data(), nullptr, &h, 1, amb.size(), s1.data(), r1.data());
  process_in_chunks(b, amb, h, s2, r2);
  EXPECT_EQ(s1, s2);
  EXPECT_EQ(r1, r2);
  // The jitter moves only the cavity: the same seed without it changes the sensing
  // channel, not the reference.
  c.distance_jitter = 0.0;
  SignalChain still(c, 77);
  std::vector<double> s3(amb.size()), r3(amb.size());
  still.process(amb.data(), nullptr, &h, 1, amb.size(), s3.data(), r3.data());
  EXPECT_EQ(r1, r3);
  EXPECT_NE(s1, s3);
}
