#pragma once
/// \file welch.hpp
/// Welch power spectral density estimate (Welch 1967) with scipy.signal.welch's
/// semantics: segments of nperseg samples every nperseg - noverlap samples, no padding
/// ((n - noverlap) / step segments), per-segment detrend, window, FFT of nfft points
/// (zero-padded when nfft > nperseg), density scaling |X|^2 / (fs sum w^2) or spectrum
/// scaling |X|^2 / (sum w)^2, one-sided doubling of every bin but DC and Nyquist, mean
/// or bias-corrected median average over segments.
///
/// Thread safety: FFTW plans are created under a process-wide mutex (the FFTW planner is
/// not thread-safe); estimate() uses only the estimator's own buffers through FFTW's
/// new-array execute, so distinct WelchEstimator objects may run concurrently in
/// different threads. One object must not be used by two threads at once.

#include <cstddef>
#include <memory>
#include <vector>

#include "pretouch/dsp/window.hpp"

namespace pretouch::dsp {

enum class Detrend { None, Constant, Linear };
enum class Scaling { Density, Spectrum };
enum class Average { Mean, Median };

struct WelchConfig {
  double fs = 1.0;             ///< sample rate [Hz], > 0
  std::vector<double> window;  ///< taper of nperseg samples (see make_window)
  std::size_t noverlap = 0;    ///< samples shared by consecutive segments, < nperseg
  std::size_t nfft = 0;        ///< FFT length >= nperseg; 0 means nperseg
  Detrend detrend = Detrend::Constant;
  bool onesided = true;        ///< one-sided spectrum of nfft/2 + 1 bins, else nfft bins
  Scaling scaling = Scaling::Density;
  Average average = Average::Mean;
};

/// Preplanned Welch estimator for one configuration. Construction validates the
/// configuration (std::invalid_argument naming the field) and makes the FFTW plan once;
/// estimate() does not allocate when average is Mean.
class WelchEstimator {
 public:
  explicit WelchEstimator(WelchConfig config);
  ~WelchEstimator();
  WelchEstimator(const WelchEstimator&) = delete;
  WelchEstimator& operator=(const WelchEstimator&) = delete;
  WelchEstimator(WelchEstimator&&) noexcept;
  WelchEstimator& operator=(WelchEstimator&&) noexcept;

  const WelchConfig& config() const { return config_; }
  std::size_t nperseg() const { return config_.window.size(); }
  std::size_t nfft() const { return config_.nfft; }
  /// Number of output bins: nfft/2 + 1 one-sided, nfft two-sided.
  std::size_t n_frequencies() const;
  /// Bin frequencies [Hz] in scipy's order (rfftfreq, or fftfreq two-sided).
  std::vector<double> frequencies() const;
  /// Segments for n samples: (n - noverlap) / (nperseg - noverlap), 0 if n < nperseg.
  std::size_t n_segments(std::size_t n_samples) const;

  /// PSD of x[0..n) into psd[0..n_frequencies()) [unit^2/Hz or unit^2].
  /// Requires n >= nperseg (std::invalid_argument otherwise). Samples are not checked
  /// for NaN here: callers validate at the boundary once.
  void estimate(const double* x, std::size_t n, double* psd);

 private:
  struct Plan;
  WelchConfig config_;
  std::unique_ptr<Plan> plan_;
};

/// Bias of the median of n chi-square(2) periodograms, as scipy's _median_bias.
double median_bias(std::size_t n_segments);

}  // namespace pretouch::dsp
