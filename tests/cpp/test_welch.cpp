#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "pretouch/dsp/welch.hpp"
#include "pretouch/dsp/window.hpp"

using namespace pretouch::dsp;

namespace {
std::vector<double> noise(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(n);
  for (double& v : x) v = normal(rng);
  return x;
}
WelchConfig config(std::vector<double> window, std::size_t noverlap, double fs = 1.0) {
  WelchConfig c;
  c.fs = fs;
  c.window = std::move(window);
  c.noverlap = noverlap;
  return c;
}
}  // namespace

TEST(Window, PeriodicHannMatchesClosedForm) {
  const auto w = make_window(WindowType::Hann, 8, true);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_NEAR(w[i], 0.5 - 0.5 * std::cos(2 * M_PI * i / 8.0), 1e-15);
  const auto s = make_window(WindowType::Hann, 8, false);
  EXPECT_NEAR(s[7], 0.0, 1e-15);  // symmetric: both ends zero
  EXPECT_THROW(parse_window("tukey"), std::invalid_argument);
}

TEST(Welch, ParsevalForOneBoxcarPeriodogram) {
  // One segment, boxcar, no detrend, density scaling: sum(P) * df = mean(x^2) exactly.
  const std::size_t n = 256;
  const auto x = noise(n, 1);
  WelchConfig c = config(make_window(WindowType::Boxcar, n), 0, 1000.0);
  c.detrend = Detrend::None;
  WelchEstimator welch(c);
  std::vector<double> p(welch.n_frequencies());
  welch.estimate(x.data(), n, p.data());
  const double power = std::accumulate(p.begin(), p.end(), 0.0) * 1000.0 / n;
  const double mean_sq = std::inner_product(x.begin(), x.end(), x.begin(), 0.0) / n;
  EXPECT_NEAR(power / mean_sq, 1.0, 1e-12);
}

TEST(Welch, SpectrumScalingGivesToneRmsSquared) {
  // A tone on a bin centre under any window: spectrum scaling gives A^2 / 2 at that bin.
  const std::size_t n = 1024, bin = 100;
  const double amplitude = 3.0;
  std::vector<double> x(4 * n);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = amplitude * std::sin(2 * M_PI * bin * i / double(n) + 0.3);
  WelchConfig c = config(make_window(WindowType::Hann, n), 716, 44100.0);
  c.scaling = Scaling::Spectrum;
  WelchEstimator welch(c);
  std::vector<double> p(welch.n_frequencies());
  welch.estimate(x.data(), x.size(), p.data());
  EXPECT_NEAR(p[bin], amplitude * amplitude / 2, 1e-9);
  EXPECT_NEAR(welch.frequencies()[bin], bin * 44100.0 / n, 1e-9);
}

TEST(Welch, SegmentCountFollowsScipy) {
  WelchEstimator welch(config(make_window(WindowType::Hann, 1024), 716));
  EXPECT_EQ(welch.n_segments(2048), 4u);  // (2048 - 716) / 308
  EXPECT_EQ(welch.n_segments(1024), 1u);
  EXPECT_EQ(welch.n_segments(1023), 0u);
  std::vector<double> x(100), p(welch.n_frequencies());
  EXPECT_THROW(welch.estimate(x.data(), x.size(), p.data()), std::invalid_argument);
}

TEST(Welch, MedianBiasMatchesScipy) {
  EXPECT_DOUBLE_EQ(median_bias(1), 1.0);
  EXPECT_DOUBLE_EQ(median_bias(2), 1.0);
  EXPECT_NEAR(median_bias(3), 1.0 + 1.0 / 3 - 0.5, 1e-15);
}

TEST(Welch, TwoSidedMirrorsOneSided) {
  const auto x = noise(512, 2);
  WelchConfig one = config(make_window(WindowType::Hann, 128), 64);
  WelchConfig two = one;
  two.onesided = false;
  WelchEstimator a(one), b(two);
  std::vector<double> pa(a.n_frequencies()), pb(b.n_frequencies());
  a.estimate(x.data(), x.size(), pa.data());
  b.estimate(x.data(), x.size(), pb.data());
  ASSERT_EQ(pb.size(), 128u);
  EXPECT_NEAR(pa[0], pb[0], 1e-15);
  EXPECT_NEAR(pa[10], 2 * pb[10], 1e-12);
  EXPECT_NEAR(pb[10], pb[128 - 10], 1e-15);
  EXPECT_NEAR(b.frequencies()[127], -1.0 / 128, 1e-15);
}

TEST(Welch, RejectsBadConfigurationNamingTheField) {
  auto expect_message = [](WelchConfig c, const std::string& field) {
    try {
      WelchEstimator e(std::move(c));
      FAIL() << "no exception for " << field;
    } catch (const std::invalid_argument& err) {
      EXPECT_EQ(std::string(err.what()).rfind(field, 0), 0u) << err.what();
    }
  };
  expect_message(config(make_window(WindowType::Hann, 64), 64), "noverlap");
  WelchConfig c = config(make_window(WindowType::Hann, 64), 0);
  c.nfft = 32;
  expect_message(c, "nfft");
  expect_message(config(make_window(WindowType::Hann, 64), 0, -1.0), "fs");
  expect_message(config(std::vector<double>(16, 0.0), 0), "window");
}
