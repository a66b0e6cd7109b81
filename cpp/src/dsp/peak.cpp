#include "pretouch/dsp/peak.hpp"

#include <algorithm>
#include <cmath>

#include "pretouch/common/check.hpp"
#include "pretouch/dsp/spectrum.hpp"

namespace pretouch::dsp {
namespace {

double to_magnitude(double v, SpectrumScale scale) {
  // |X| from a power value: sqrt(P), or 10^(dB/20); negative powers (linear
  // subtraction) have no magnitude and count as zero.
  return scale == SpectrumScale::Decibel ? std::pow(10.0, v / 20.0) : std::sqrt(std::max(v, 0.0));
}

double to_decibel(double v, SpectrumScale scale) {
  return scale == SpectrumScale::Decibel ? v : 10.0 * std::log10(std::max(v, kPowerFloor));
}

}  // namespace

PeakEstimator parse_peak_estimator(const std::string& name) {
  if (name == "none") return PeakEstimator::None;
  if (name == "jacobsen") return PeakEstimator::Jacobsen;
  if (name == "grandke") return PeakEstimator::Grandke;
  if (name == "log_parabolic") return PeakEstimator::LogParabolic;
  fail_argument("estimator", "one of 'none', 'jacobsen', 'grandke', 'log_parabolic'",
                "'" + name + "'");
}

std::string peak_estimator_name(PeakEstimator estimator) {
  switch (estimator) {
    case PeakEstimator::None: return "none";
    case PeakEstimator::Jacobsen: return "jacobsen";
    case PeakEstimator::Grandke: return "grandke";
    case PeakEstimator::LogParabolic: return "log_parabolic";
  }
  return "unknown";
}

double refine_peak(double left, double centre, double right, SpectrumScale scale,
                   PeakEstimator estimator, double jacobsen_k) {
  // NaN or a non-positive K would give a NaN or mirrored offset, silently.
  require_positive("jacobsen_k", jacobsen_k);
  switch (estimator) {
    case PeakEstimator::None: return 0.0;
    case PeakEstimator::Jacobsen: {
      const double m = to_magnitude(left, scale), c = to_magnitude(centre, scale),
                   p = to_magnitude(right, scale);
      const double denominator = m + c + p;
      if (!(denominator > 0.0)) return 0.0;
      return std::clamp(jacobsen_k * (p - m) / denominator, -1.0, 1.0);
    }
    case PeakEstimator::Grandke: {
      const double m = to_magnitude(left, scale), c = to_magnitude(centre, scale),
                   p = to_magnitude(right, scale);
      if (!(c > 0.0)) return 0.0;
      const bool right_side = p >= m;
      const double r = (right_side ? p : m) / c;
      const double delta = (2.0 * r - 1.0) / (r + 1.0);
      return std::clamp(right_side ? delta : -delta, -1.0, 1.0);
    }
    case PeakEstimator::LogParabolic: {
      const double a = to_decibel(left, scale), b = to_decibel(centre, scale),
                   c = to_decibel(right, scale);
      const double curvature = a - 2.0 * b + c;
      if (!(curvature < 0.0)) return 0.0;  // flat or not a maximum: keep the bin
      return std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
    }
  }
  return 0.0;
}

double refine_jacobsen_centre_bug(double left_db, double centre_db, double right_db, double k) {
  const double m = std::sqrt(std::pow(10.0, left_db / 10.0));
  const double c = std::sqrt(std::pow(10.0, centre_db));  // the slip: no / 10
  const double p = std::sqrt(std::pow(10.0, right_db / 10.0));
  const double delta = k * (p - m) / (m + c + p);
  return std::isfinite(delta) ? delta : 0.0;
}

Peak find_peak(const double* spectrum, std::size_t n, std::size_t first, std::size_t last,
               SpectrumScale scale, PeakEstimator estimator, double jacobsen_k) {
  require_positive("jacobsen_k", jacobsen_k);
  if (n == 0) fail_argument("spectrum", "non-empty", n);
  if (first > last || last >= n) fail_argument("band", "a bin range inside the spectrum", last);
  Peak peak;
  peak.bin = static_cast<std::size_t>(
      std::max_element(spectrum + first, spectrum + last + 1) - spectrum);
  peak.value = spectrum[peak.bin];
  if (peak.bin > 0 && peak.bin + 1 < n)
    peak.offset = refine_peak(spectrum[peak.bin - 1], peak.value, spectrum[peak.bin + 1],
                              scale, estimator, jacobsen_k);
  return peak;
}

}  // namespace pretouch::dsp
