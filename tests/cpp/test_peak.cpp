#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "pretouch/dsp/peak.hpp"
#include "pretouch/dsp/window.hpp"

using namespace pretouch::dsp;

namespace {
// |DFT| of a Hann-windowed complex tone at fractional bin `position`, bins 0..n-1.
std::vector<double> hann_tone_magnitude(std::size_t n, double position) {
  const auto w = make_window(WindowType::Hann, n, true);
  std::vector<double> mag(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::complex<double> acc = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      acc += w[i] * std::polar(1.0, 2 * M_PI * (position - double(k)) * double(i) / double(n));
    mag[k] = std::abs(acc);
  }
  return mag;
}
}  // namespace

TEST(Peak, GrandkeIsExactForHannTone) {
  // Exact in the large-N limit; at N = 64 the DFT-even window leaves ~5e-8 bins.
  for (double delta : {-0.4, -0.1, 0.0, 0.25, 0.45}) {
    const auto mag = hann_tone_magnitude(64, 20.0 + delta);
    std::vector<double> power(mag.size());
    for (std::size_t k = 0; k < mag.size(); ++k) power[k] = mag[k] * mag[k];
    const Peak p = find_peak(power.data(), power.size(), 10, 30, SpectrumScale::Power,
                             PeakEstimator::Grandke);
    EXPECT_NEAR(p.position(), 20.0 + delta, 1e-6) << delta;
  }
}

TEST(Peak, JacobsenWithinItsKnownErrorOnHannTone) {
  // Jacobsen and Kootsookos (2007): with K = 1.36 the magnitude form is accurate to
  // about 0.02 bins for Hann over |delta| <= 0.5.
  for (double delta = -0.5; delta <= 0.5; delta += 0.05) {
    const auto mag = hann_tone_magnitude(64, 20.0 + delta);
    const double offset = refine_peak(mag[19] * mag[19], mag[20] * mag[20], mag[21] * mag[21],
                                      SpectrumScale::Power, PeakEstimator::Jacobsen);
    if (std::abs(delta) < 0.5) {
      EXPECT_NEAR(offset, delta, 0.025) << delta;
    }
  }
}

TEST(Peak, LogParabolicIsExactForGaussianPeak) {
  // A Gaussian in power is a parabola in dB: its vertex is recovered exactly.
  const double centre = 37.3, width = 6.0;
  std::vector<double> db(100);
  for (std::size_t k = 0; k < db.size(); ++k)
    db[k] = 10 * std::log10(std::exp(-0.5 * std::pow((k - centre) / width, 2)));
  const Peak p = find_peak(db.data(), db.size(), 0, 99, SpectrumScale::Decibel,
                           PeakEstimator::LogParabolic);
  EXPECT_EQ(p.bin, 37u);
  EXPECT_NEAR(p.position(), centre, 1e-9);
}

TEST(Peak, BandLimitsTheSearchAndEdgesAreSafe) {
  std::vector<double> s = {5, 1, 2, 3, 2, 1, 9};
  const Peak p = find_peak(s.data(), s.size(), 1, 5, SpectrumScale::Power, PeakEstimator::None);
  EXPECT_EQ(p.bin, 3u);
  const Peak edge = find_peak(s.data(), s.size(), 6, 6, SpectrumScale::Power, PeakEstimator::Jacobsen);
  EXPECT_EQ(edge.bin, 6u);
  EXPECT_EQ(edge.offset, 0.0);  // no right neighbour: no refinement
  EXPECT_THROW(find_peak(s.data(), s.size(), 4, 9, SpectrumScale::Power, PeakEstimator::None),
               std::invalid_argument);
}
