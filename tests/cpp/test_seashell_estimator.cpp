#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "pretouch/dsp/seashell_estimator.hpp"

using namespace pretouch::dsp;

namespace {
struct Channels {
  std::vector<double> sensing, reference;
};
// Reference: white noise. Sensing: the same noise plus a tone at `tone_hz`, so the
// subtracted spectrum peaks at the tone.
Channels tone_over_noise(std::size_t n, double tone_hz, double fs, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Channels c{std::vector<double>(n), std::vector<double>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    c.reference[i] = normal(rng);
    c.sensing[i] = normal(rng) + 3.0 * std::sin(2 * M_PI * tone_hz * i / fs);
  }
  return c;
}
}  // namespace

TEST(SeashellEstimator, RefinesAToneOverASilentReference) {
  // Digital silence on the reference: the floor keeps the subtraction finite, and the
  // subtracted spectrum is the sensing PSD in dB plus a constant. log_parabolic's bias on
  // a pure tone under Hann is below 0.016 bins.
  SeashellConfig cfg;
  cfg.smoothing_width = 1;
  SeashellEstimator e(cfg);
  Channels c = tone_over_noise(2048, 9123.0, cfg.sample_rate, 3);
  for (std::size_t i = 0; i < c.sensing.size(); ++i) {
    c.sensing[i] = 3.0 * std::sin(2 * M_PI * 9123.0 * i / cfg.sample_rate) + 1e-3 * c.reference[i];
    c.reference[i] = 0.0;
  }
  const SeashellReading r = e.process_block(c.sensing.data(), c.reference.data(), 0.0);
  EXPECT_NEAR(r.frequency, 9123.0, 0.02 * cfg.sample_rate / cfg.nfft);
  EXPECT_TRUE(std::isfinite(r.snr));
}

TEST(SeashellEstimator, FindsAToneOverNoise) {
  SeashellConfig cfg;
  cfg.smoothing_width = 1;
  SeashellEstimator e(cfg);
  const Channels c = tone_over_noise(2048 * 4, 9123.0, cfg.sample_rate, 3);
  std::vector<SeashellReading> out;
  e.push(c.sensing.data(), c.reference.data(), c.sensing.size(), out);
  ASSERT_EQ(out.size(), 4u);
  for (const auto& r : out) {
    // The reference's own bin-to-bin scatter (4 segments) moves the subtracted peak by a
    // fraction of a bin; one bin is the honest bound here.
    EXPECT_NEAR(r.frequency, 9123.0, cfg.sample_rate / cfg.nfft);
    EXPECT_GT(r.snr, 10.0);
  }
  EXPECT_NEAR(out[0].time, 2048 / 44100.0, 1e-12);
  EXPECT_NEAR(out[3].time, 4 * 2048 / 44100.0, 1e-12);
}

TEST(SeashellEstimator, ChunkedStreamEqualsOneBlockAndInterleaved) {
  SeashellConfig cfg;
  const Channels c = tone_over_noise(2048 * 3 + 100, 10500.0, cfg.sample_rate, 4);
  SeashellEstimator whole(cfg), chunked(cfg), interleaved(cfg);
  std::vector<SeashellReading> a, b, d;
  whole.push(c.sensing.data(), c.reference.data(), c.sensing.size(), a);
  for (std::size_t i = 0; i < c.sensing.size(); i += 777) {
    const std::size_t n = std::min<std::size_t>(777, c.sensing.size() - i);
    chunked.push(c.sensing.data() + i, c.reference.data() + i, n, b);
  }
  std::vector<double> frames;
  for (std::size_t i = 0; i < c.sensing.size(); ++i) {
    frames.push_back(c.reference[i]);
    frames.push_back(c.sensing[i]);
  }
  interleaved.push_interleaved(frames.data(), c.sensing.size(), 2, 1, 0, d);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  ASSERT_EQ(d.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(a[i].frequency, b[i].frequency);
    EXPECT_DOUBLE_EQ(a[i].frequency, d[i].frequency);
    EXPECT_DOUBLE_EQ(a[i].time, d[i].time);
  }
  EXPECT_EQ(whole.pending(), 100u);
  const SeashellReading block = whole.process_block(c.sensing.data(), c.reference.data(), 0.5);
  EXPECT_DOUBLE_EQ(block.frequency, a[0].frequency);
}

TEST(SeashellEstimator, NonFiniteInputThrowsAndKeepsState) {
  SeashellConfig cfg;
  SeashellEstimator e(cfg);
  std::vector<double> ok(1000, 0.1), bad(1000, 0.1);
  std::vector<SeashellReading> out;
  e.push(ok.data(), ok.data(), ok.size(), out);
  bad[10] = std::nan("");
  EXPECT_THROW(e.push(bad.data(), ok.data(), bad.size(), out), std::invalid_argument);
  EXPECT_EQ(e.pending(), 1000u);
  bad[10] = INFINITY;
  EXPECT_THROW(e.push(ok.data(), bad.data(), bad.size(), out), std::invalid_argument);
  EXPECT_EQ(e.samples_seen(), 1000u);
}

TEST(SeashellEstimator, ConfigValidationNamesTheField) {
  auto field_of = [](SeashellConfig c) -> std::string {
    try {
      validate(c);
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      return m.substr(0, m.find(' '));
    }
    return "";
  };
  SeashellConfig c;
  c.band_high = 30000.0;
  EXPECT_EQ(field_of(c), "band_high");
  c = SeashellConfig();
  c.samples_per_reading = 512;
  EXPECT_EQ(field_of(c), "samples_per_reading");
  c = SeashellConfig();
  c.smoothing_width = 50;
  EXPECT_EQ(field_of(c), "smoothing_width");
  c = SeashellConfig();
  c.sample_rate = 0.0;
  EXPECT_EQ(field_of(c), "sample_rate");
  EXPECT_EQ(field_of(SeashellConfig()), "");
}

TEST(SeashellEstimator, AllFiniteScan) {
  std::vector<double> x(13, 1.0);
  EXPECT_TRUE(all_finite(x.data(), x.size()));
  x[12] = -INFINITY;
  EXPECT_FALSE(all_finite(x.data(), x.size()));
  x[12] = 1e308;
  EXPECT_TRUE(all_finite(x.data(), x.size()));
}

TEST(SeashellPresets, DeployedNodesArithmetic) {
  const SeashellConfig thesis = seashell_preset("thesis");
  EXPECT_FALSE(thesis.symmetric_window || thesis.integer_bin_width || thesis.truncated_band_bins ||
               thesis.jacobsen_centre_bug);
  const SeashellConfig pr2 = seashell_preset("deployed_pr2");
  EXPECT_EQ(pr2.samples_per_reading, 1524u);
  EXPECT_EQ(pr2.noverlap, 716u);
  EXPECT_EQ(pr2.smoothing_width, 61u);
  EXPECT_DOUBLE_EQ(reading_bin_width(pr2), 34.0);  // 35738 / 1024 in Python 2
  EXPECT_EQ(band_bins(pr2), std::make_pair(std::size_t{176}, std::size_t{351}));
  const SeashellConfig usb = seashell_preset("deployed_usb");
  EXPECT_EQ(usb.noverlap, 717u);
  EXPECT_DOUBLE_EQ(reading_bin_width(usb), 44100.0 / 1024.0);
  EXPECT_EQ(band_bins(usb), std::make_pair(std::size_t{139}, std::size_t{277}));
  EXPECT_EQ(band_bins(thesis), std::make_pair(std::size_t{140}, std::size_t{278}));
  EXPECT_THROW(seashell_preset("ros"), std::invalid_argument);
  // A tone over noise: the offset is the slipped form of the smoothed spectrum's three
  // bins, small (the centre's |X0| = 10^(dB0/2) dwarfs the sides), read in 34 Hz bins.
  SeashellEstimator e(pr2);
  const Channels c = tone_over_noise(1524, 9000.0, pr2.sample_rate, 5);
  const SeashellReading r = e.process_block(c.sensing.data(), c.reference.data(), 0.0);
  const auto k = static_cast<std::size_t>(std::round(r.peak_bin));
  const std::vector<double>& sm = e.last_spectra().smoothed;
  EXPECT_EQ(k, static_cast<std::size_t>(std::max_element(sm.begin() + 176, sm.begin() + 352) - sm.begin()));
  EXPECT_NEAR(r.peak_bin - static_cast<double>(k),
              refine_jacobsen_centre_bug(sm[k - 1], sm[k], sm[k + 1], 1.36), 1e-12);
  EXPECT_LT(std::abs(r.peak_bin - static_cast<double>(k)), 1e-3);
  // A line smoothed flat over 61 bins is a 61-bin plateau: the maximum lies on it.
  EXPECT_NEAR(r.frequency, 9000.0 * 34.0 / (35738.0 / 1024.0), 30 * 34.0);
  EXPECT_DOUBLE_EQ(r.frequency, r.peak_bin * 34.0);
}

TEST(SeashellPresets, JacobsenCentreSlipClosedForm) {
  // Sides at 10 dB and 4 dB, centre at 12 dB: |X0| = sqrt(10^12) = 1e6.
  const double m = std::sqrt(std::pow(10.0, 0.4)), p = std::sqrt(10.0);
  EXPECT_DOUBLE_EQ(refine_jacobsen_centre_bug(4.0, 12.0, 10.0, 1.36),
                   1.36 * (p - m) / (m + 1e6 + p));
  EXPECT_LT(std::abs(refine_jacobsen_centre_bug(4.0, 12.0, 10.0, 1.36)), 3e-6);
  EXPECT_EQ(refine_jacobsen_centre_bug(0.0, 700.0, 0.0, 1.36), 0.0);  // |X0| overflows
}
