// Inputs shared by the host and simavr harness tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "scripted_master.hpp"

namespace pretouch::firmware {

/// 8-bit codes of a synthetic microphone: a 9 kHz resonance plus seeded noise around
/// mid-scale, sampled at 44.1 kHz (only the sequence matters to the tests).
inline std::vector<uint8_t> microphone_codes(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 12.0);
  std::vector<uint8_t> c(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double v = 128.0 + 60.0 * std::sin(2 * M_PI * 9000.0 * k / 44100.0) + noise(rng);
    c[static_cast<size_t>(k)] = static_cast<uint8_t>(std::lround(std::fmin(255.0, std::fmax(0.0, v))));
  }
  return c;
}

/// Voltage in the middle of 8-bit code b (10-bit code 4b+2): unambiguous for any
/// rounding of the 10-bit conversion, in our model and in simavr's.
inline double mid_code_volts(uint8_t b) { return (4.0 * b + 2.5) * 5.0 / 1024.0; }

/// Input held at codes[k] from transaction k's select to transaction k+1's select.
inline std::function<double(double)> held_input(const std::vector<SpiTransaction>& s,
                                                const std::vector<uint8_t>& codes) {
  return [s, codes](double t) {
    size_t k = 0;
    while (k + 1 < s.size() && t >= s[k + 1].t_cs_fall) ++k;
    return mid_code_volts(codes[std::min(k, codes.size() - 1)]);
  };
}

}  // namespace pretouch::firmware
