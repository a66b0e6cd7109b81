#include "pretouch/sim/chain.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <vector>

#include "pretouch/common/check.hpp"
#include "pretouch/common/fftw_planner.hpp"

namespace pretouch::sim {
namespace {

double check_distance(double h) {
  if (std::isnan(h) || !(h > 0.0)) fail_argument("distance", "> 0 m (or +inf for no object)", h);
  return h;
}
}  // namespace

world::Material rigid_material() {
  world::Material m;
  m.name = "rigid";
  m.absorption = 0.0;
  m.porosity = 0.0;
  return m;
}

double reflection(const ChainConfig& c) { return std::sqrt(1.0 - c.material.absorption); }

acoustics::PipeGeometry ChainConfig::default_pipe() {
  acoustics::PipeGeometry g;
  g.length = 6.0e-3;  // 5 mm brass pipe + 1.0 mm microphone front-cavity recess
  g.radius = 2.5e-3;
  g.wall_thickness = 2.5e-3;  // fingertip face annulus b - a facing the object
  g.termination = acoustics::Termination::FiniteFlange;
  g.flange_radius = 5.0e-3;
  return g;
}

ChainConfig ChainConfig::clean() {
  ChainConfig c;
  c.adc_enob = static_cast<double>(c.adc_bits);
  c.distance_jitter = 0.0;
  c.extra_attenuation = 0.0;
  return c;
}

void validate(const ChainConfig& c) {
  require_positive("sample_rate", c.sample_rate);
  acoustics::validate(c.pipe);
  if (std::isnan(c.obstacle_radius) || !(c.obstacle_radius > 0.0))
    fail_argument("obstacle_radius", "> 0 m (or +inf)", c.obstacle_radius);
  c.material.validate("material");
  if (!(c.material.absorption < 1.0))
    fail_argument("absorption", "< 1 (a surface that reflects nothing closes no cavity)",
                  c.material.absorption);
  require_non_negative("extra_attenuation", c.extra_attenuation);
  require_positive("mic_sensitivity", c.mic_sensitivity);
  require_non_negative("mic_noise_density", c.mic_noise_density);
  require_finite("amp_gain_db", c.amp_gain_db);
  require_non_negative("amp_noise_density", c.amp_noise_density);
  require_positive("agc_threshold", c.agc_threshold);
  require_positive("agc_attack", c.agc_attack);
  require_positive("agc_release", c.agc_release);
  require_non_negative("agc_max_reduction_db", c.agc_max_reduction_db);
  require_positive("output_swing", c.output_swing);
  require_positive("adc_reference", c.adc_reference);
  if (!(c.output_bias - c.output_swing >= 0.0 && c.output_bias + c.output_swing <= c.adc_reference))
    fail_argument("output_bias", "such that bias +- swing stays within [0, adc_reference] V",
                  c.output_bias);
  if (c.adc_bits < 1 || c.adc_bits > 24) fail_argument("adc_bits", "in [1, 24]", c.adc_bits);
  if (std::isnan(c.adc_enob) || !(c.adc_enob >= 1.0 && c.adc_enob <= 24.0))
    fail_argument("adc_enob", "in [1, 24] bits", c.adc_enob);
  require_non_negative("distance_jitter", c.distance_jitter);
  require_positive("jitter_time", c.jitter_time);
  if (c.block < 1) fail_argument("block", ">= 1 sample", c.block);
  if (c.taps < 16) fail_argument("taps", ">= 16 samples", c.taps);
}

double effective_length(const ChainConfig& c, double h) {
  check_distance(h);
  const double dl = acoustics::radiation_end_correction(c.pipe);
  const double dl_obj = acoustics::obstacle_end_correction(h, c.pipe.radius, c.pipe.wall_thickness,
                                                           c.obstacle_radius);
  return c.pipe.length + dl + reflection(c) * dl_obj;
}

double material_attenuation(const ChainConfig& c, double h) {
  check_distance(h);
  const double dl = acoustics::radiation_end_correction(c.pipe);
  const double dl_obj = acoustics::obstacle_end_correction(h, c.pipe.radius, c.pipe.wall_thickness,
                                                           c.obstacle_radius);
  const double eta = dl_obj / (dl + dl_obj);
  return eta * -std::log(reflection(c)) / (2.0 * effective_length(c, h)) + c.extra_attenuation;
}

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

// The acoustics model's H(f) (acoustics::cavity_transfer_function) with the material's
// effective length and added loss computed once per distance, and the terms that depend
// on the frequency alone (wall loss, wavenumber, (ka)^2) once per frequency grid.
// operator() performs the same operations in the same order as cavity_transfer_function,
// so the same values bit for bit (tests/python/test_trial_speed.py compares it with
// acoustics.transfer_function). fill() is the chain's per-block form on an equally spaced
// grid (bin k at k df): the chain sets a new response every block of a probing motion over
// ~500 bins, and four libm calls per bin were a fifth of a probe's audio.
struct detail::CavityGrid {
  std::vector<double> wall, wavenumber, ka2;
  CavityGrid() = default;
  CavityGrid(const acoustics::PipeGeometry& pipe, const std::vector<double>& frequencies)
      : wall(frequencies.size()), wavenumber(frequencies.size()), ka2(frequencies.size()) {
    for (std::size_t i = 0; i < frequencies.size(); ++i) {
      require_non_negative("frequencies", frequencies[i]);
      wall[i] = acoustics::wall_attenuation(pipe, frequencies[i]);
      // acoustics' wavenumber(): 2 pi f / c; radiation_loss's ka = k a.
      wavenumber[i] = 2.0 * kPi * frequencies[i] / pipe.speed_of_sound;
      const double ka = wavenumber[i] * pipe.radius;
      ka2[i] = ka * ka;
    }
  }
  // H at bin i for effective length l_eff [m] and added loss extra [Np/m].
  std::complex<double> operator()(std::size_t i, double l_eff, double extra) const {
    const double alpha = wall[i] + ka2[i] / (4.0 * l_eff) + extra;
    const double x = wavenumber[i] * l_eff, y = alpha * l_eff;
    const double re = std::cos(x) * std::cosh(y), im = std::sin(x) * std::sinh(y);
    const double norm = re * re + im * im;
    return {re / norm, -im / norm};
  }
  // H at every bin of a grid whose bin k is at k df, into re_im (interleaved). cos and sin
  // of x_k = k dx come from x_{k-1} by one rotation by dx (each adds ~1e-16 of error, so
  // exact values every kAnchor bins bound the drift), and with E = expm1(y):
  // cosh y = 1 + E^2 / (2 (1 + E)), sinh y = (E + E / (1 + E)) / 2, both without
  // cancellation for y > 0 (the loss is positive).
  void fill(double l_eff, double extra, double* re_im) const {
    constexpr std::size_t kAnchor = 32;
    const std::size_t n = wavenumber.size();
    const double dx = n > 1 ? wavenumber[1] * l_eff : 0.0;
    const double cd = std::cos(dx), sd = std::sin(dx);
    double c = 1.0, s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (i % kAnchor == 0) {
        const double x = wavenumber[i] * l_eff;
        c = std::cos(x);
        s = std::sin(x);
      } else {
        const double c1 = c * cd - s * sd;
        s = s * cd + c * sd;
        c = c1;
      }
      const double y = (wall[i] + ka2[i] / (4.0 * l_eff) + extra) * l_eff;
      const double e = std::expm1(y), q = e / (1.0 + e);
      const double re = c * (1.0 + 0.5 * e * q), im = s * (0.5 * (e + q));
      const double norm = re * re + im * im;
      re_im[2 * i] = re / norm;
      re_im[2 * i + 1] = -im / norm;
    }
  }
};

std::vector<std::complex<double>> cavity_response(const ChainConfig& c,
                                                  const std::vector<double>& frequencies,
                                                  double h) {
  validate(c);
  const double l_eff = effective_length(c, h), extra = material_attenuation(c, h);
  const detail::CavityGrid grid(c.pipe, frequencies);
  std::vector<std::complex<double>> out(frequencies.size());
  for (std::size_t i = 0; i < frequencies.size(); ++i) out[i] = grid(i, l_eff, extra);
  return out;
}

namespace {
std::vector<double> grid_frequencies(double sample_rate, std::size_t nfft) {
  std::vector<double> f(nfft / 2 + 1);
  for (std::size_t k = 0; k < f.size(); ++k)
    f[k] = static_cast<double>(k) * sample_rate / static_cast<double>(nfft);
  return f;
}
}  // namespace

std::vector<std::complex<double>> grid_cavity_response(const ChainConfig& c, std::size_t nfft, double h) {
  validate(c);
  if (nfft < 2) fail_argument("nfft", ">= 2 points", nfft);
  require_fft_length("nfft", nfft);
  const double l_eff = effective_length(c, h), extra = material_attenuation(c, h);
  const detail::CavityGrid grid(c.pipe, grid_frequencies(c.sample_rate, nfft));
  std::vector<std::complex<double>> out(nfft / 2 + 1);
  grid.fill(l_eff, extra, reinterpret_cast<double*>(out.data()));
  return out;
}

SignalChain::SignalChain(const ChainConfig& config, std::uint64_t seed)
    : config_((validate(config), config)),
      cavity_(config.block, config.taps),
      sensing_(derive_seed(seed, 101)),
      reference_(derive_seed(seed, 202)),
      adc_sensing_(derive_seed(seed, 303)),
      adc_reference_(derive_seed(seed, 404)),
      jitter_rng_(derive_seed(seed, 505)) {
  const std::size_t nc = cavity_.fft_size() / 2 + 1;
  frequencies_ = grid_frequencies(config_.sample_rate, cavity_.fft_size());
  grid_ = std::make_unique<detail::CavityGrid>(config_.pipe, frequencies_);
  response_.resize(2 * nc);
  pressure_scratch_.resize(config_.block);
  // White noise of one-sided density D [V/sqrt(Hz)] sampled at fs has variance D^2 fs / 2.
  noise_sigma_ = std::hypot(config_.mic_noise_density, config_.amp_noise_density) *
                 std::sqrt(config_.sample_rate / 2.0);
  gain_ = std::pow(10.0, config_.amp_gain_db / 20.0);
  // One-pole envelope: attack follows rising peaks with time constant agc_attack, decay
  // falls with agc_release (the MAX9814's CT capacitor charge/discharge).
  attack_k_ = 1.0 - std::exp(-1.0 / (config_.agc_attack * config_.sample_rate));
  release_k_ = std::exp(-1.0 / (config_.agc_release * config_.sample_rate));
  min_gain_ = std::pow(10.0, -config_.agc_max_reduction_db / 20.0);
  levels_ = std::ldexp(1.0, config_.adc_bits);
  // Excess ADC noise: an ideal enob-bit converter's quantization power less the ideal
  // adc_bits one (uniform quantization error of step q has variance q^2 / 12).
  const double q_enob = config_.adc_reference / std::pow(2.0, config_.adc_enob);
  const double q_bits = config_.adc_reference / levels_;
  adc_sigma_ = std::sqrt(std::max(0.0, (q_enob * q_enob - q_bits * q_bits) / 12.0));
  // Ornstein-Uhlenbeck offset stepped once per block: x <- a x + sqrt(1 - a^2) sigma n,
  // stationary from the start (x_0 ~ N(0, sigma^2)).
  jitter_a_ = std::exp(-static_cast<double>(config_.block) / (config_.jitter_time * config_.sample_rate));
  if (config_.distance_jitter > 0.0) jitter_ = config_.distance_jitter * jitter_rng_.normal();
}

SignalChain::~SignalChain() = default;

void SignalChain::update_cavity(double h) {
  // A change below 1 nm moves f0 by far less than 0.01 Hz: keep the FIR.
  if (h == current_distance_ || (std::isfinite(h) && std::isfinite(current_distance_) &&
                                 std::abs(h - current_distance_) < 1e-9))
    return;
  const double l_eff = effective_length(config_, h), extra = material_attenuation(config_, h);
  const std::size_t nc = frequencies_.size();
  grid_->fill(l_eff, extra, response_.data());
  // The Nyquist bin of a real signal's spectrum is real.
  response_[2 * nc - 1] = 0.0;
  cavity_.set_response(response_.data());
  current_distance_ = h;
}

void SignalChain::amplify_and_sample(Channel& ch, Rng& adc_rng, const double* p, std::size_t n,
                                     double* out) {
  const double lo = -config_.output_swing, hi = config_.output_swing;
  const double to_codes = levels_ / config_.adc_reference, top = levels_ - 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    // Electret: pressure -> volts plus self-noise; amplifier: its input noise, gain.
    // The two are independent white noises: one draw of their combined sigma.
    const double v = config_.mic_sensitivity * p[i] + noise_sigma_ * ch.rng.normal();
    const double x = gain_ * v;
    const double a = std::abs(x);
    ch.envelope = a > ch.envelope ? ch.envelope + attack_k_ * (a - ch.envelope) : ch.envelope * release_k_;
    const double g = agc_gain(ch.envelope);
    double y = std::min(hi, std::max(lo, x * g)) + config_.output_bias;
    // The converter's own noise acts at its input, after the amplifier's clipping.
    if (adc_sigma_ > 0.0) y += adc_sigma_ * adc_rng.normal();
    // ADC: truncating conversion of 0..Vref into 2^bits codes.
    out[i] = std::min(top, std::max(0.0, std::floor(y * to_codes)));
  }
}

void SignalChain::process(const double* ambient_s, const double* ambient_r, const double* distance,
                          std::size_t n_distance, std::size_t n, double* out_s, double* out_r) {
  if (n_distance != 1 && n_distance != n)
    fail_argument("distance", "one value or one per sample", n_distance);
  if (n_distance == 0) fail_argument("distance", "one value or one per sample", n_distance);
  for (std::size_t i = 0; i < n_distance; ++i) check_distance(distance[i]);
  if (!ambient_r) ambient_r = ambient_s;
  std::size_t i = 0;
  while (i < n) {
    const std::size_t in_block = position_ % config_.block;
    const std::size_t count = std::min(n - i, config_.block - in_block);
    double h;
    if (n_distance == 1) {
      h = distance[0];
    } else {
      // Mean over the piece; any +inf (no object) in it makes it free space.
      double sum = 0.0;
      bool inf = false;
      for (std::size_t j = i; j < i + count; ++j) {
        if (std::isinf(distance[j])) inf = true;
        sum += distance[j];
      }
      h = inf ? std::numeric_limits<double>::infinity() : sum / static_cast<double>(count);
    }
    // The jitter steps on the block grid, so chunking does not change it.
    if (config_.distance_jitter > 0.0) {
      if (in_block == 0 && position_ > 0)
        jitter_ = jitter_a_ * jitter_ +
                  std::sqrt(1.0 - jitter_a_ * jitter_a_) * config_.distance_jitter * jitter_rng_.normal();
      if (std::isfinite(h)) h = std::max(h + jitter_, 1.0e-5);
    }
    update_cavity(h);
    cavity_.process(ambient_s + i, pressure_scratch_.data(), count);
    amplify_and_sample(sensing_, adc_sensing_, pressure_scratch_.data(), count, out_s + i);
    amplify_and_sample(reference_, adc_reference_, ambient_r + i, count, out_r + i);
    i += count;
    position_ += count;
  }
}

double SignalChain::agc_gain(double envelope) const {
  const double th = config_.agc_threshold;
  return envelope > th ? std::max(th / envelope, min_gain_) : 1.0;
}

double SignalChain::agc_gain_db_sensing() const { return 20.0 * std::log10(agc_gain(sensing_.envelope)); }

double SignalChain::agc_gain_db_reference() const {
  return 20.0 * std::log10(agc_gain(reference_.envelope));
}

}  // namespace pretouch::sim
