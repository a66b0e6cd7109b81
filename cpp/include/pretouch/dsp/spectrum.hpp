#pragma once
/// \file spectrum.hpp
/// Spectral noise reduction and smoothing for the seashell pipeline (thesis 3.3.5):
/// power spectral subtraction (Boll 1979) of the reference channel from the sensing
/// channel, then a moving average across frequency bins.

#include <cstddef>

namespace pretouch::dsp {

enum class SubtractionMode {
  Decibel,  ///< 10 log10(P_sensing) - 10 log10(P_reference) [dB], as the deployed code
  Linear,   ///< P_sensing - P_reference [unit^2/Hz], Boll's power subtraction
};

/// Smallest power used before a logarithm, so digital silence gives a finite number.
inline constexpr double kPowerFloor = 1e-300;

/// out[k] = subtraction of reference[k] from sensing[k] for k < n.
void subtract_spectra(const double* sensing, const double* reference, std::size_t n,
                      SubtractionMode mode, double* out);

/// Centred moving average of odd `width` bins (>= 1). At the edges the window shrinks
/// to the bins that exist (mean of what is there), so the ends are not pulled toward
/// zero as a zero-padded convolution would. width = 1 copies; width > n is refused
/// (InputError naming smoothing_width). out may not alias in.
void moving_average(const double* in, std::size_t n, std::size_t width, double* out);

}  // namespace pretouch::dsp
