#include "pretouch/dsp/seashell_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "pretouch/common/check.hpp"
#include "pretouch/common/fftw_planner.hpp"
#include "pretouch/dsp/metrics.hpp"

namespace pretouch::dsp {
namespace {

WelchConfig welch_config(const SeashellConfig& c) {
  validate(c);
  WelchConfig w;
  w.fs = c.sample_rate;
  w.window = make_window(c.window, c.nperseg, /*periodic=*/!c.symmetric_window);
  w.noverlap = c.noverlap;
  w.nfft = c.nfft;
  w.detrend = c.detrend;
  w.onesided = true;
  w.scaling = Scaling::Density;
  w.average = Average::Mean;
  return w;
}

}  // namespace

bool all_finite(const double* x, std::size_t n) {
  // x * 0 is 0 for finite x and NaN for inf or NaN; four independent sums let the
  // compiler pipeline the loop without reassociating a single sum.
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += x[i] * 0.0;
    s1 += x[i + 1] * 0.0;
    s2 += x[i + 2] * 0.0;
    s3 += x[i + 3] * 0.0;
  }
  for (; i < n; ++i) s0 += x[i] * 0.0;
  return (s0 + s1 + s2 + s3) == 0.0;
}

bool all_within(const double* x, std::size_t n, double bound) {
  // !(|x| <= bound) is true for NaN too; an OR of flags vectorizes like the sum above.
  bool bad = false;
  for (std::size_t i = 0; i < n; ++i) bad |= !(std::fabs(x[i]) <= bound);
  return !bad;
}

namespace {
// The message for a sample outside the accepted range, naming the channel.
[[noreturn]] void fail_samples(const char* name) {
  std::ostringstream rule;
  rule << "finite with |x| <= " << kMaxSampleMagnitude
       << " (larger values overflow the power spectra)";
  fail_argument(name, rule.str().c_str(), "a sample outside that range");
}

void require_samples(const char* name, const double* x, std::size_t n) {
  if (!all_within(x, n, kMaxSampleMagnitude)) fail_samples(name);
}

// Size caps, checked before anything is allocated or planned.
void validate_sizes(const SeashellConfig& c) {
  require_fft_length("nperseg", c.nperseg);
  require_fft_length("nfft", c.nfft);
  if (c.samples_per_reading > kMaxSamplesPerReading) {
    std::ostringstream rule;
    rule << "<= " << kMaxSamplesPerReading << " samples";
    fail_argument("samples_per_reading", rule.str().c_str(), c.samples_per_reading);
  }
  const std::size_t bins = c.nfft / 2 + 1;
  if (c.smoothing_width > bins) {
    // Wider than the spectrum, the average is one constant and the peak pins to the
    // band edge: a silent wrong reading.
    std::ostringstream rule;
    rule << "<= the " << bins << " bins of the spectrum (nfft/2 + 1)";
    fail_argument("smoothing_width", rule.str().c_str(), c.smoothing_width);
  }
}
}  // namespace

void validate(const SeashellConfig& c) {
  require_positive("sample_rate", c.sample_rate);
  if (c.nperseg == 0) fail_argument("nperseg", ">= 1", c.nperseg);
  if (c.nfft < c.nperseg) fail_argument("nfft", ">= nperseg", c.nfft);
  if (c.noverlap >= c.nperseg) fail_argument("noverlap", "less than nperseg", c.noverlap);
  if (c.samples_per_reading < c.nperseg) {
    std::ostringstream rule;
    rule << ">= nperseg (" << c.nperseg << "): a reading needs at least one segment";
    fail_argument("samples_per_reading", rule.str().c_str(), c.samples_per_reading);
  }
  if (c.smoothing_width == 0 || c.smoothing_width % 2 == 0)
    fail_argument("smoothing_width", "an odd number >= 1", c.smoothing_width);
  require_non_negative("band_low", c.band_low);
  require_positive("band_high", c.band_high);
  if (!(c.band_high > c.band_low)) fail_argument("band_high", "> band_low", c.band_high);
  const double nyquist = 0.5 * c.sample_rate;
  if (c.band_high > nyquist) {
    std::ostringstream rule;
    rule << "<= the Nyquist frequency " << nyquist << " Hz";
    fail_argument("band_high", rule.str().c_str(), c.band_high);
  }
  if (c.integer_bin_width && c.sample_rate < static_cast<double>(c.nfft))
    fail_argument("integer_bin_width", "used with sample_rate >= nfft (a bin width of at least 1 Hz)",
                  "true");
  if (c.jacobsen_centre_bug && c.estimator != PeakEstimator::Jacobsen)
    fail_argument("jacobsen_centre_bug", "used with estimator 'jacobsen'", "true");
  if (c.jacobsen_centre_bug && c.subtraction != SubtractionMode::Decibel)
    fail_argument("jacobsen_centre_bug", "used with decibel subtraction (it reads dB values)",
                  "true");
  const auto [first, last] = band_bins(c);
  if (last < first)
    fail_argument("band_low", "a band wide enough to hold one frequency bin", c.band_low);
  require_positive("jacobsen_k", c.jacobsen_k);
  validate_sizes(c);
}

double reading_bin_width(const SeashellConfig& c) {
  const double df = c.sample_rate / static_cast<double>(c.nfft);
  return c.integer_bin_width ? std::floor(df) : df;
}

std::pair<std::size_t, std::size_t> band_bins(const SeashellConfig& c) {
  const double df = reading_bin_width(c);
  const std::size_t n_bins = c.nfft / 2 + 1;
  double first = 0.0, last = 0.0;
  if (c.truncated_band_bins) {
    // The nodes' Pxx[int(low / df):int(high / df)], an exclusive end.
    first = std::floor(c.band_low / df);
    last = std::floor(c.band_high / df) - 1.0;
  } else {
    // Every bin whose frequency lies in the band; the 1e-9 keeps an edge that falls on a
    // bin (6000 Hz at df = 10 Hz) inside despite rounding.
    first = std::ceil(c.band_low / df - 1e-9);
    last = std::floor(c.band_high / df + 1e-9);
  }
  last = std::min(last, static_cast<double>(n_bins - 1));
  if (last < first) return {1, 0};  // empty: validate() names it
  return {static_cast<std::size_t>(first), static_cast<std::size_t>(last)};
}

std::vector<std::string> seashell_preset_names() {
  return {"thesis", "deployed_usb", "deployed_pr2"};
}

SeashellConfig seashell_preset(const std::string& name) {
  SeashellConfig c;  // the thesis's text
  if (name == "thesis") return c;
  if (name != "deployed_usb" && name != "deployed_pr2")
    fail_argument("name", "one of 'thesis', 'deployed_usb', 'deployed_pr2'", "'" + name + "'");
  // Shared by both nodes (docs/reference.md section 1): matplotlib's mlab.psd with
  // window_hanning (symmetric), mean detrend, dB subtraction, a flat moving average,
  // 6-12 kHz searched as a Python slice of bins, Jacobsen with the centre-bin slip.
  c.symmetric_window = true;
  c.detrend = Detrend::Constant;
  c.subtraction = SubtractionMode::Decibel;
  c.band_low = 6000.0;
  c.band_high = 12000.0;
  c.estimator = PeakEstimator::Jacobsen;
  c.jacobsen_k = kJacobsenHann;
  c.truncated_band_bins = true;
  c.jacobsen_centre_bug = true;
  if (name == "deployed_usb") {
    c.sample_rate = 44100.0;
    c.samples_per_reading = 2200;  // one PyAudio chunk
    // 0.7 x 1024 = 716.8 as a float: segment starts floor(k x 307.2) = 0, 307, 614, 921,
    // the same four as noverlap 717 gives in a 2,200-sample block.
    c.noverlap = 717;
    c.smoothing_width = 51;
    c.integer_bin_width = false;  // 44100 / 1024 in floats
  } else {
    c.sample_rate = 35738.0;          // PicoBlaze timer B at 28 us per frame
    c.samples_per_reading = 6 * 254;  // six EtherCAT messages of 254 samples per channel
    c.noverlap = default_noverlap(c.nperseg);  // int(0.7 x 1024) = 716
    c.smoothing_width = 61;
    c.integer_bin_width = true;  // 35738 / 1024 = 34 in Python 2
  }
  return c;
}

SeashellEstimator::SeashellEstimator(const SeashellConfig& config, double start_time)
    : config_(config), welch_(welch_config(config)), start_time_(start_time) {
  require_finite("start_time", start_time);
  frequencies_ = welch_.frequencies();
  std::tie(band_first_, band_last_) = band_bins(config_);
  const std::size_t bins = frequencies_.size();
  spectra_.reference.assign(bins, 0.0);
  spectra_.sensing.assign(bins, 0.0);
  spectra_.subtracted.assign(bins, 0.0);
  spectra_.smoothed.assign(bins, 0.0);
  snr_scratch_.assign(bins, 0.0);
  sensing_block_.assign(config_.samples_per_reading, 0.0);
  reference_block_.assign(config_.samples_per_reading, 0.0);
}

void SeashellEstimator::reset(double start_time) {
  BusyGuard guard(busy_, "SeashellEstimator");
  require_finite("start_time", start_time);
  fill_ = 0;
  samples_seen_ = 0;
  start_time_ = start_time;
}

SeashellReading SeashellEstimator::run_pipeline(const double* sensing, const double* reference,
                                                double time) {
  const std::size_t n = config_.samples_per_reading, bins = frequencies_.size();
  welch_.estimate(reference, n, spectra_.reference.data());
  welch_.estimate(sensing, n, spectra_.sensing.data());
  subtract_spectra(spectra_.sensing.data(), spectra_.reference.data(), bins,
                   config_.subtraction, spectra_.subtracted.data());
  moving_average(spectra_.subtracted.data(), bins, config_.smoothing_width,
                 spectra_.smoothed.data());
  const bool decibel = config_.subtraction == SubtractionMode::Decibel;
  const SpectrumScale scale = decibel ? SpectrumScale::Decibel : SpectrumScale::Power;
  // With the nodes' slip the refinement is theirs, transcribed; otherwise find_peak's.
  const bool slip = config_.jacobsen_centre_bug;
  Peak peak = find_peak(spectra_.smoothed.data(), bins, band_first_, band_last_, scale,
                        slip ? PeakEstimator::None : config_.estimator, config_.jacobsen_k);
  if (slip && peak.bin > 0 && peak.bin + 1 < bins) {
    const double* s = spectra_.smoothed.data();
    peak.offset = refine_jacobsen_centre_bug(s[peak.bin - 1], s[peak.bin], s[peak.bin + 1],
                                             config_.jacobsen_k);
  }
  SeashellReading reading;
  reading.time = time;
  reading.peak_bin = peak.position();
  reading.frequency = reading.peak_bin * reading_bin_width(config_);
  reading.peak_value = peak.value;
  if (decibel) {
    reading.snr = spectrum_snr(spectra_.smoothed.data(), bins);
  } else {
    for (std::size_t k = 0; k < bins; ++k)
      snr_scratch_[k] = 10.0 * std::log10(std::max(spectra_.smoothed[k], kPowerFloor));
    reading.snr = spectrum_snr(snr_scratch_.data(), bins);
  }
  return reading;
}

SeashellReading SeashellEstimator::process_block(const double* sensing, const double* reference,
                                                 double time) {
  BusyGuard guard(busy_, "SeashellEstimator");
  const std::size_t n = config_.samples_per_reading;
  require_samples("sensing", sensing, n);
  require_samples("reference", reference, n);
  require_finite("time", time);
  return run_pipeline(sensing, reference, time);
}

void SeashellEstimator::push(const double* sensing, const double* reference, std::size_t n,
                             std::vector<SeashellReading>& out) {
  BusyGuard guard(busy_, "SeashellEstimator");
  require_samples("sensing", sensing, n);
  require_samples("reference", reference, n);
  const std::size_t block = config_.samples_per_reading;
  std::size_t i = 0;
  while (i < n) {
    const std::size_t take = std::min(block - fill_, n - i);
    std::copy(sensing + i, sensing + i + take, sensing_block_.begin() + fill_);
    std::copy(reference + i, reference + i + take, reference_block_.begin() + fill_);
    fill_ += take;
    samples_seen_ += take;
    i += take;
    if (fill_ == block) {
      const double t = start_time_ + static_cast<double>(samples_seen_) / config_.sample_rate;
      out.push_back(run_pipeline(sensing_block_.data(), reference_block_.data(), t));
      fill_ = 0;
    }
  }
}

void SeashellEstimator::push_interleaved(const double* frames, std::size_t n_frames,
                                         std::size_t n_channels, std::size_t sensing_channel,
                                         std::size_t reference_channel,
                                         std::vector<SeashellReading>& out) {
  BusyGuard guard(busy_, "SeashellEstimator");
  if (n_channels == 0) fail_argument("n_channels", ">= 1", n_channels);
  if (sensing_channel >= n_channels)
    fail_argument("sensing_channel", "< n_channels", sensing_channel);
  if (reference_channel >= n_channels)
    fail_argument("reference_channel", "< n_channels", reference_channel);
  if (sensing_channel == reference_channel) {
    // The same channel twice subtracts a spectrum from itself: every reading would be
    // the band edge with SNR 0.
    std::ostringstream got;
    got << sensing_channel << " for both sensing_channel and reference_channel";
    fail_argument("sensing_channel", "different from reference_channel", got.str());
  }
  if (n_frames > 0 && n_channels > static_cast<std::size_t>(-1) / n_frames)
    fail_argument("n_frames", "small enough that n_frames * n_channels fits in memory", n_frames);
  require_samples("frames", frames, n_frames * n_channels);
  const std::size_t block = config_.samples_per_reading;
  for (std::size_t f = 0; f < n_frames; ++f) {
    sensing_block_[fill_] = frames[f * n_channels + sensing_channel];
    reference_block_[fill_] = frames[f * n_channels + reference_channel];
    ++fill_;
    ++samples_seen_;
    if (fill_ == block) {
      const double t = start_time_ + static_cast<double>(samples_seen_) / config_.sample_rate;
      out.push_back(run_pipeline(sensing_block_.data(), reference_block_.data(), t));
      fill_ = 0;
    }
  }
}

}  // namespace pretouch::dsp
