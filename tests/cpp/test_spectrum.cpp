#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "pretouch/dsp/metrics.hpp"
#include "pretouch/dsp/spectrum.hpp"

using namespace pretouch::dsp;

TEST(Spectrum, DecibelAndLinearSubtraction) {
  const std::vector<double> s = {100.0, 1.0, 0.0}, r = {1.0, 10.0, 0.0};
  std::vector<double> out(3);
  subtract_spectra(s.data(), r.data(), 3, SubtractionMode::Decibel, out.data());
  EXPECT_NEAR(out[0], 20.0, 1e-12);
  EXPECT_NEAR(out[1], -10.0, 1e-12);
  EXPECT_EQ(out[2], 0.0);  // digital silence on both: finite, not NaN
  subtract_spectra(s.data(), r.data(), 3, SubtractionMode::Linear, out.data());
  EXPECT_EQ(out[1], -9.0);
}

TEST(Spectrum, MovingAverageInteriorAndEdges) {
  std::vector<double> x(20), y(20);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 2.0 * i + 1.0;  // a line
  moving_average(x.data(), x.size(), 5, y.data());
  for (std::size_t i = 2; i < 18; ++i) EXPECT_NEAR(y[i], x[i], 1e-12);  // lines are kept
  EXPECT_NEAR(y[0], (1.0 + 3.0 + 5.0) / 3.0, 1e-12);  // shrunken window at the edge
  EXPECT_NEAR(y[19], (35.0 + 37.0 + 39.0) / 3.0, 1e-12);
  EXPECT_THROW(moving_average(x.data(), x.size(), 4, y.data()), std::invalid_argument);
  moving_average(x.data(), x.size(), 1, y.data());
  EXPECT_EQ(y, x);
}

TEST(Metrics, SnrCnrFom) {
  const std::vector<double> s = {0.0, 0.0, 9.0, 3.0};
  EXPECT_DOUBLE_EQ(spectrum_snr(s.data(), s.size()), 9.0 - 3.0);
  // Two distances, means 100 and 200, sample std 1 and 3 -> CNR = 100 / 2.
  const std::vector<double> d = {1, 1, 1, 2, 2, 2};
  const std::vector<double> f = {99, 100, 101, 197, 200, 203};
  EXPECT_NEAR(contrast_to_noise(d, f), 100.0 / 2.0, 1e-12);
  EXPECT_NEAR(figure_of_merit(2.0, 44100.0, 2048), 2.0 * std::sqrt(44100.0 / 2048), 1e-12);
  EXPECT_THROW(contrast_to_noise({1, 1}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(contrast_to_noise({1, 2}, {1, 2}), std::invalid_argument);
}
