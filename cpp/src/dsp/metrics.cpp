#include "pretouch/dsp/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "pretouch/common/check.hpp"

namespace pretouch::dsp {

double spectrum_snr(const double* s, std::size_t n) {
  if (n == 0) fail_argument("spectrum", "non-empty", n);
  double maximum = s[0], sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    maximum = std::max(maximum, s[k]);
    sum += s[k];
  }
  return maximum - sum / static_cast<double>(n);
}

double contrast_to_noise(const std::vector<double>& distances,
                         const std::vector<double>& frequencies) {
  if (distances.size() != frequencies.size())
    fail_argument("frequencies", "the same length as distances", frequencies.size());
  struct Moments { double n = 0, sum = 0, sum_sq = 0; };
  std::map<double, Moments> groups;
  for (std::size_t i = 0; i < distances.size(); ++i) {
    require_finite("distances", distances[i]);
    require_finite("frequencies", frequencies[i]);
    Moments& m = groups[distances[i]];
    m.n += 1;
    m.sum += frequencies[i];
  }
  if (groups.size() < 2) fail_argument("distances", "at least two distinct values", groups.size());
  for (const auto& [d, m] : groups)
    if (m.n < 2) fail_argument("distances", "at least two readings per distance", d);
  // Two-pass variance for accuracy with large frequency offsets.
  for (std::size_t i = 0; i < distances.size(); ++i) {
    Moments& m = groups[distances[i]];
    const double dev = frequencies[i] - m.sum / m.n;
    m.sum_sq += dev * dev;
  }
  double std_sum = 0.0;
  for (const auto& [d, m] : groups) std_sum += std::sqrt(m.sum_sq / (m.n - 1));
  const double mean_std = std_sum / static_cast<double>(groups.size());
  const Moments& nearest = groups.begin()->second;
  const Moments& farthest = groups.rbegin()->second;
  const double contrast = farthest.sum / farthest.n - nearest.sum / nearest.n;
  if (!(mean_std > 0.0)) fail_argument("frequencies", "not constant at every distance", mean_std);
  return contrast / mean_std;
}

double figure_of_merit(double cnr, double sample_rate, std::size_t n) {
  require_finite("cnr", cnr);
  require_positive("sample_rate", sample_rate);
  if (n == 0) fail_argument("samples_per_reading", ">= 1", n);
  return std::sqrt(sample_rate / static_cast<double>(n)) * cnr;
}

}  // namespace pretouch::dsp
