#pragma once
/// \file metrics.hpp
/// Sensor performance metrics of thesis section 3.3.4.

#include <cstddef>
#include <vector>

namespace pretouch::dsp {

/// SNR (3.15) of a spectrum in dB: its maximum minus its mean [dB].
double spectrum_snr(const double* spectrum_db, std::size_t n);

/// CNR (3.14) from readings at several distances:
/// (mean f0 at the largest distance - mean f0 at the smallest) / mean over distances of
/// the standard deviation of f0 (ddof = 1). Readings are grouped by exact distance value;
/// at least two distinct distances with two readings each are required.
/// \param distances object distance of each reading [m] (any unit works: only grouping
///        and order matter).
/// \param frequencies resonance frequency of each reading [Hz].
double contrast_to_noise(const std::vector<double>& distances,
                         const std::vector<double>& frequencies);

/// FOM (3.21) = sqrt(F) * CNR with F = fs / N readings per second (3.22).
double figure_of_merit(double cnr, double sample_rate, std::size_t samples_per_reading);

}  // namespace pretouch::dsp
