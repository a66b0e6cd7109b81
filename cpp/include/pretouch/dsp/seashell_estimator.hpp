#pragma once
/// \file seashell_estimator.hpp
/// The seashell sensor's reading pipeline (thesis 3.3.5, Fig. 3.7): every N samples of
/// the sensing and reference channels, Welch PSD of each -> spectral subtraction ->
/// moving average -> band-limited peak -> sub-bin refinement -> one reading
/// (time, resonance frequency, SNR).
///
/// Two thesis ambiguities decided here (see docs/decisions.md):
/// - "70 % overlap, N_overlap = 0.7 x N": with N = 2048 samples per reading and
///   1024-sample segments that overlap would exceed the segment; the overlap is 0.7 of the
///   *segment* (716 samples, as the deployed code), giving 4 segments per reading.
/// - eq. (3.19) f = k Fs / N: the bin spacing of an NFFT-point spectrum is Fs / NFFT, so
///   f = (k + delta) Fs / NFFT.
///
/// Thread safety: an estimator owns its buffers and FFTW plans; use one per thread.
/// It refuses concurrent use: a second thread entering push, push_interleaved,
/// process_block or reset while another is inside gets pretouch::ConcurrentUseError
/// (a busy flag, see common/busy_flag.hpp), and the first call completes unharmed.
/// Distinct estimators run in parallel. Construction plans FFTs with FFTW_ESTIMATE
/// (common/fftw_planner.hpp); processing allocates nothing (the caller's output vector
/// may grow).
///
/// Input limits: every sample must be finite with |x| <= kMaxSampleMagnitude (1e100),
/// so that the power spectra (squares of sums of up to 2^24 samples) cannot overflow
/// to inf and turn the dB subtraction and the SNR into NaN.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "pretouch/common/busy_flag.hpp"

#include "pretouch/dsp/peak.hpp"
#include "pretouch/dsp/spectrum.hpp"
#include "pretouch/dsp/welch.hpp"
#include "pretouch/dsp/window.hpp"

namespace pretouch::dsp {

/// Welch overlap as a fraction of the segment (thesis 3.3.5: 70 %).
inline constexpr double kOverlapRatio = 0.7;

/// The default overlap for a segment of `nperseg` samples: int(0.7 x nperseg), truncated as
/// scipy and the deployed code do (716 for 1024) [samples].
constexpr std::size_t default_noverlap(std::size_t nperseg) {
  return static_cast<std::size_t>(kOverlapRatio * static_cast<double>(nperseg));
}

/// Every parameter of the reading pipeline. A default-built config is the thesis's text
/// (preset "thesis"); seashell_preset() gives the deployed nodes' arithmetic. The bindings
/// and the Python package read their defaults from a default-built config.
struct SeashellConfig {
  double sample_rate = 44100.0;           ///< Fs per channel [Hz] (thesis 3.3.3)
  std::size_t samples_per_reading = 2048; ///< N samples per channel per reading (3.3.5)
  std::size_t nperseg = 1024;             ///< Welch segment [samples] (the thesis's NFFT)
  std::size_t noverlap = default_noverlap(1024);  ///< Welch overlap [samples]
  std::size_t nfft = 1024;                ///< FFT length [samples], >= nperseg
  WindowType window = WindowType::Hann;
  /// Taper each segment with the symmetric window (numpy.hanning: 0.5 - 0.5 cos(2 pi n /
  /// (M - 1))) instead of the periodic, DFT-even one that scipy.signal.welch uses. The
  /// deployed nodes tapered with matplotlib's window_hanning, which is numpy.hanning.
  bool symmetric_window = false;
  Detrend detrend = Detrend::Constant;
  SubtractionMode subtraction = SubtractionMode::Decibel;
  std::size_t smoothing_width = 51;       ///< moving average [bins], odd; 1 = none
  double band_low = 6000.0;               ///< peak search band lower edge [Hz]
  double band_high = 12000.0;             ///< peak search band upper edge [Hz], <= Fs/2
  PeakEstimator estimator = PeakEstimator::LogParabolic;
  double jacobsen_k = kJacobsenHann;      ///< K of eq. (3.20)

  // The deployed nodes' arithmetic (docs/reference.md section 1; docs/decisions.md,
  // "Deployed presets"). Each is off in the thesis configuration and on in both deployed
  // presets, so that the deployed readings can be reproduced reading for reading.

  /// Read frequencies with the bin width floor(Fs / nfft) [Hz], as the PR2 node's Python 2
  /// integer division RATE / NSAMPLES (35738 / 1024 = 34 Hz, not 34.90 Hz: every reading
  /// 2.58 % low). It sets the band's bins and the reading's frequency; the spectra's own
  /// bin frequencies stay Fs / nfft. Needs Fs >= nfft.
  bool integer_bin_width = false;
  /// Search bins int(band_low / df) to int(band_high / df) - 1, df the reading bin width
  /// (the nodes' slice Pxx[min_k:max_k]), instead of the bins whose frequency lies in
  /// [band_low, band_high].
  bool truncated_band_bins = false;
  /// Jacobsen refinement with the nodes' centre-bin slip: the side magnitudes are
  /// sqrt(10^(dB/10)) but the centre one sqrt(10^dB) (a missing /10), so the offset is
  /// about 1e-9 bins on a peak of a few dB or more: in effect no refinement. Not clamped,
  /// as the nodes did not clamp. Needs estimator = Jacobsen and decibel subtraction.
  bool jacobsen_centre_bug = false;
};

/// Largest |sample| the estimator accepts (see the file comment).
inline constexpr double kMaxSampleMagnitude = 1e100;
/// Longest reading [samples per channel]: 2^26 (25 minutes at 44.1 kHz), a cap so that
/// a typo cannot allocate gigabytes.
inline constexpr std::size_t kMaxSamplesPerReading = std::size_t(1) << 26;

/// Throws InputError naming the first bad field. Also refuses nperseg and
/// nfft above kMaxFftLength, samples_per_reading above kMaxSamplesPerReading and a
/// smoothing_width wider than the nfft/2 + 1 bins of the spectrum, each with its limit.
void validate(const SeashellConfig& config);

/// Bin width the readings are expressed in [Hz]: Fs / nfft, or floor(Fs / nfft) with
/// integer_bin_width.
double reading_bin_width(const SeashellConfig& config);

/// First and last (inclusive) bins of the peak search band of a valid config.
std::pair<std::size_t, std::size_t> band_bins(const SeashellConfig& config);

/// Names seashell_preset() accepts: "thesis", "deployed_usb", "deployed_pr2".
std::vector<std::string> seashell_preset_names();

/// A named parameter set (InputError naming `name` for an unknown one):
/// - "thesis": the default-built config (the thesis's text).
/// - "deployed_usb": the authors' USB audio node, 44,100 Hz, 2,200-frame blocks, noverlap
///   717 (their float overlap 0.7 x 1024 = 716.8 truncated in slicing: segments every
///   307 samples), symmetric Hann, 51-bin flat smoothing, 6-12 kHz, Jacobsen with the
///   centre-bin slip, truncated band bins, bin width 44100 / 1024 in floats.
/// - "deployed_pr2": the PR2 gripper node, 35,738 Hz (PicoBlaze timer B at 28 us),
///   6 messages x 254 = 1,524 samples per reading, noverlap 716, symmetric Hann, 61-bin
///   flat smoothing, 6-12 kHz, Jacobsen with the centre-bin slip, truncated band bins,
///   bin width 35738 / 1024 = 34 Hz by integer division.
SeashellConfig seashell_preset(const std::string& name);

struct SeashellReading {
  double time = 0.0;        ///< time of the block's end, start_time + samples / Fs [s]
  double frequency = 0.0;   ///< refined resonance frequency [Hz]
  double snr = 0.0;         ///< eq. (3.15) on the smoothed subtracted spectrum [dB]
  double peak_value = 0.0;  ///< smoothed subtracted spectrum at the peak [dB, or power]
  double peak_bin = 0.0;    ///< refined peak position [bins]
};

/// The four spectra of Fig. 3.7 for the latest reading, one value per frequency bin.
struct SeashellSpectra {
  std::vector<double> reference;   ///< (a) Welch PSD of the reference channel [unit^2/Hz]
  std::vector<double> sensing;     ///< (b) Welch PSD of the sensing channel [unit^2/Hz]
  std::vector<double> subtracted;  ///< (c) after spectral subtraction [dB or unit^2/Hz]
  std::vector<double> smoothed;    ///< (d) after the moving average
};

class SeashellEstimator {
 public:
  explicit SeashellEstimator(const SeashellConfig& config, double start_time = 0.0);

  const SeashellConfig& config() const { return config_; }
  /// Bin frequencies of the spectra [Hz].
  const std::vector<double>& frequencies() const { return frequencies_; }
  std::size_t n_frequencies() const { return frequencies_.size(); }
  /// Samples per channel held, waiting for the next reading (< samples_per_reading).
  std::size_t pending() const { return fill_; }
  /// Samples per channel consumed since construction or reset().
  std::size_t samples_seen() const { return samples_seen_; }
  /// Spectra of the most recent reading (all zeros before the first one).
  const SeashellSpectra& last_spectra() const { return spectra_; }

  /// Discards pending samples and restarts the clock at start_time [s].
  void reset(double start_time = 0.0);

  /// Feeds n samples of each channel (any n, including 0); appends one reading to `out`
  /// for every completed block of samples_per_reading. Non-finite samples throw
  /// std::invalid_argument naming the channel, before any state changes.
  void push(const double* sensing, const double* reference, std::size_t n,
            std::vector<SeashellReading>& out);

  /// Feeds an interleaved buffer of n_frames frames x n_channels samples (as the PR2's
  /// EtherCAT buffer, or a multi-channel WAV), taking the sensing and reference channels
  /// by index.
  void push_interleaved(const double* frames, std::size_t n_frames, std::size_t n_channels,
                        std::size_t sensing_channel, std::size_t reference_channel,
                        std::vector<SeashellReading>& out);

  /// Processes exactly samples_per_reading samples of each channel as one reading stamped
  /// `time`, independent of the streaming state.
  SeashellReading process_block(const double* sensing, const double* reference, double time);

  /// The busy flag guarding this estimator: a caller that makes several calls that
  /// belong together (process_block then last_spectra) holds a BusyGuard on it.
  BusyFlag& busy_flag() { return busy_; }

 private:
  SeashellReading run_pipeline(const double* sensing, const double* reference, double time);

  SeashellConfig config_;
  WelchEstimator welch_;
  std::vector<double> frequencies_;
  std::size_t band_first_ = 0, band_last_ = 0;
  SeashellSpectra spectra_;
  std::vector<double> snr_scratch_;
  std::vector<double> sensing_block_, reference_block_;
  std::size_t fill_ = 0;
  std::size_t samples_seen_ = 0;
  double start_time_ = 0.0;
  BusyFlag busy_;
};

/// True when every x[i] is finite (no NaN, no inf); a fast vectorizable scan.
bool all_finite(const double* x, std::size_t n);
/// True when every x[i] is finite with |x[i]| <= bound (NaN fails); vectorizable.
bool all_within(const double* x, std::size_t n, double bound);

}  // namespace pretouch::dsp
