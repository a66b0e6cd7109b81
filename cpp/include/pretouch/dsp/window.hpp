#pragma once
/// \file window.hpp
/// Data tapers for spectral estimation, with scipy.signal.get_window's conventions:
/// periodic ("DFT-even", fftbins=True) by default, symmetric on request.

#include <cstddef>
#include <string>
#include <vector>

namespace pretouch::dsp {

enum class WindowType { Hann, Hamming, Blackman, Boxcar };

/// Parses "hann" (also "hanning"), "hamming", "blackman", "boxcar" (also "rect",
/// "rectangular", "ones"); throws std::invalid_argument naming `window` otherwise.
WindowType parse_window(const std::string& name);

/// The window's name as parse_window accepts it.
std::string window_name(WindowType type);

/// Window of `length` samples (>= 1). periodic = true gives the DFT-even form
/// (scipy's default for spectral analysis), false the symmetric form (MATLAB's hann).
std::vector<double> make_window(WindowType type, std::size_t length, bool periodic = true);

}  // namespace pretouch::dsp
