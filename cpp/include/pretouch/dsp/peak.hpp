#pragma once
/// \file peak.hpp
/// Band-limited spectral peak search and sub-bin refinement (thesis 3.16-3.20).
///
/// The estimators differ in what they assume about the peak's shape:
/// - Jacobsen: thesis eq. (3.20), delta = K (|X+| - |X-|) / (|X-| + |X0| + |X+|) on
///   magnitudes, K = 1.36 for Hann (Jacobsen and Kootsookos 2007). Tuned for a pure tone
///   seen through the window's main lobe.
/// - Grandke: delta = +-(2r - 1) / (r + 1), r = |X+-| / |X0| toward the larger
///   neighbour, exact for a pure tone under Hann magnitudes (Grandke 1983).
/// - LogParabolic: vertex of the parabola through the three log-power values (the
///   Gaussian interpolator). Shape-agnostic for any smooth peak that is locally
///   parabolic in dB, which is what smoothed and damped-resonance peaks are.
/// Measured in tests/python/test_peak_bias.py and `python -m pretouch.analysis.peak_bias`;
/// LogParabolic is the seashell pipeline's default because the seashell peak is a
/// damped resonance seen after a moving average, many bins wide.

#include <cstddef>
#include <string>

namespace pretouch::dsp {

enum class PeakEstimator { None, Jacobsen, Grandke, LogParabolic };

/// Parses "none", "jacobsen", "grandke", "log_parabolic" (std::invalid_argument
/// naming `estimator` otherwise).
PeakEstimator parse_peak_estimator(const std::string& name);
std::string peak_estimator_name(PeakEstimator estimator);

/// How the spectrum's values are expressed.
enum class SpectrumScale {
  Power,    ///< linear power (may be negative after linear subtraction)
  Decibel,  ///< 10 log10(power)
};

/// Jacobsen's constant for the Hann window (thesis 3.20).
inline constexpr double kJacobsenHann = 1.36;

struct Peak {
  std::size_t bin = 0;   ///< index of the largest value in the band
  double offset = 0.0;   ///< refinement in bins, within [-1, 1]
  double value = 0.0;    ///< spectrum value at `bin` (in the spectrum's own scale)
  double position() const { return static_cast<double>(bin) + offset; }
};

/// Largest value of spectrum[first..last] (inclusive bins) and its refinement from the
/// neighbours (taken outside the band when they exist, none at the spectrum's ends).
/// \param jacobsen_k the constant K for PeakEstimator::Jacobsen, finite and > 0 (checked
///        whatever the estimator: InputError otherwise).
Peak find_peak(const double* spectrum, std::size_t n, std::size_t first, std::size_t last,
               SpectrumScale scale, PeakEstimator estimator,
               double jacobsen_k = kJacobsenHann);

/// Sub-bin offset from three consecutive values around a maximum (centre is the
/// largest), in the given scale.
double refine_peak(double left, double centre, double right, SpectrumScale scale,
                   PeakEstimator estimator, double jacobsen_k = kJacobsenHann);

/// The deployed nodes' Jacobsen refinement on dB values, transcribed with their slip
/// (docs/reference.md section 1): |X+-| = sqrt(10^(dB+-/10)) but |X0| = sqrt(10^dB0),
/// delta = k (|X+| - |X-|) / (|X-| + |X0| + |X+|), not clamped. On a peak a few dB above
/// zero |X0| dwarfs the sides and delta is about 1e-9 bins. Returns 0 where the
/// arithmetic overflows (|X0| infinite), as the limit of the formula.
/// \param left_db, centre_db, right_db consecutive spectrum values [dB]
/// \param k Jacobsen's constant (1.36 for Hann)
double refine_jacobsen_centre_bug(double left_db, double centre_db, double right_db, double k);

}  // namespace pretouch::dsp
