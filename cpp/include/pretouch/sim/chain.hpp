#pragma once
/// \file chain.hpp
/// The seashell sensor's signal chain, sound pressure in, ADC counts out (thesis 3.3.3,
/// Fig. 3.5): the ambient pressure at the fingertip is filtered by the cavity (sensing
/// channel only; the reference microphone has no pipe), picked up by an electret
/// microphone with self-noise, amplified by a MAX9814-like amplifier (fixed gain, noise,
/// automatic gain control, output swing) and sampled by an 8-bit ADC.
///
/// The cavity's response at the object distance h comes from the acoustics model
/// (pretouch/acoustics/pipe.hpp): H(f) = 1 / cos(k L_eff), k = 2 pi f / c - j alpha, with
/// the object's material reducing the obstacle's end correction (a partly transparent,
/// porous surface restricts the gap less) and adding loss (absorption). h may change
/// every sample; the response is updated every `block` samples from h at the block's
/// centre (probing motions move far less than a micrometre per block).
///
/// Every constant's value and reason is in docs/simulator.md. All quantities SI: pressure
/// [Pa], voltage [V], lengths [m], times [s], frequencies [Hz].
///
/// Thread safety: a SignalChain owns its state; use one per thread.

#include <complex>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "pretouch/acoustics/pipe.hpp"
#include "pretouch/sim/noise.hpp"
#include "pretouch/world/material.hpp"

namespace pretouch::sim {

/// A rigid surface (absorption 0): the facing material of a default-built ChainConfig.
world::Material rigid_material();

/// The sensor: calibrated cavity geometry, microphone, amplifier, ADC.
struct ChainConfig {
  double sample_rate = 44100.0;  ///< ADC rate per channel [Hz] (thesis 3.3.3)
  /// Acoustic cavity: the 5 mm brass pipe plus the 1.0 mm recess of the microphone's
  /// diaphragm behind its front face (the 3 mm capsule), opening in the fingertip's face
  /// (a finite flange of radius 5 mm, whose 2.5 mm annulus is the "wall" w of eq. 3.6).
  acoustics::PipeGeometry pipe = default_pipe();
  /// Radius d of the object facing the opening [m] (eq. 3.6); +inf = large flat object.
  double obstacle_radius = 15.0e-3;
  /// The surface facing the opening: the one Material type of the project (the world's).
  /// The cavity reads only its acoustic `absorption` alpha_abs in [0, 1): the pressure
  /// reflection is |R| = sqrt(1 - alpha_abs). Rigid by default.
  world::Material material = rigid_material();
  /// Additional loss in the pipe [Np/m], >= 0, on top of what the material implies.
  /// Default: the closed end's loss fitted in docs/simulator.md ("Calibration"),
  /// physical range [0, 10] Np/m (the electret's diaphragm and dust cover absorb).
  double extra_attenuation = 5.0;
  double mic_sensitivity = 0.01778;     ///< WM-61A: -35 dB re 1 V/Pa [V/Pa]
  double mic_noise_density = 1.0e-7;    ///< mic self-noise (EIN 32 dB(A) SPL) [V/sqrt(Hz)]
  double amp_gain_db = 40.0;            ///< MAX9814 gain with the AGC idle [dB]
  double amp_noise_density = 30.0e-9;   ///< MAX9814 input-referred noise [V/sqrt(Hz)]
  double agc_threshold = 0.5;           ///< output peak where the AGC starts [V]
  double agc_attack = 1.1e-3;           ///< attack time constant (2.4 ms/uF x 0.47 uF) [s]
  double agc_release = 0.55;            ///< release time constant (attack x 500) [s]
  double agc_max_reduction_db = 20.0;   ///< AGC range [dB]
  double output_bias = 1.25;            ///< amplifier output DC level [V]
  double output_swing = 1.0;            ///< peak swing around the bias before clipping [V]
  int adc_bits = 8;                     ///< ADC resolution (ATmega168PA, left-adjusted) [bits]
  double adc_reference = 5.0;           ///< ADC full scale (AVCC) [V]
  /// Effective number of bits of the ADC as the firmware runs it [bits]: the ATmega's
  /// converter is clocked at 4 MHz, 20 times the datasheet's 200 kHz for full accuracy,
  /// and loses resolution. Modelled as white Gaussian noise at the ADC input whose power
  /// plus the ideal adc_bits quantization equals the quantization power of an ideal
  /// adc_enob-bit converter: sigma^2 = (Vref 2^-enob)^2 / 12 - (Vref 2^-bits)^2 / 12
  /// (none when adc_enob >= adc_bits). A fitted constant (docs/simulator.md,
  /// "Calibration"), physical range [4, 8] bits.
  double adc_enob = 6.25;
  /// RMS reading-to-reading variation of the object distance [m] (vibration and servo
  /// jitter of the held sensor): an Ornstein-Uhlenbeck offset with correlation time
  /// jitter_time, stepped once per `block`, added to every finite distance (clamped to
  /// >= 10 um). A fitted constant, physical range [0, 0.3] mm.
  double distance_jitter = 0.0;
  double jitter_time = 0.05;  ///< correlation time of the distance jitter [s], > 0
  std::size_t block = 256;              ///< samples per cavity-response update
  std::size_t taps = 512;               ///< cavity impulse-response length [samples]

  static acoustics::PipeGeometry default_pipe();
  /// The model before the calibration of docs/simulator.md ("clean" preset): an ideal
  /// 8-bit ADC, a lossless closed end (extra_attenuation 0) and a still sensor; every
  /// other field default-built. The ablation baseline.
  static ChainConfig clean();
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const ChainConfig& config);

/// Pressure reflection |R| = sqrt(1 - material.absorption) of the facing surface.
double reflection(const ChainConfig& config);

/// Effective length of the cavity with the object at `distance` [m] (+inf: none) and
/// the material's reduced obstacle correction: L + dL + |R| dL_obj(h) [m].
double effective_length(const ChainConfig& config, double distance);

/// Loss [Np/m] the material adds at `distance`: the termination's reflection falls by
/// |R|^eta per round trip, eta = dL_obj / (dL + dL_obj) the object's share of the end
/// correction, spread over 2 L_eff; plus extra_attenuation.
double material_attenuation(const ChainConfig& config, double distance);

/// Cavity pressure response at the microphone over the pressure outside, at each
/// frequency [Hz], object at `distance` [m]. Equal to acoustics::transfer_function with
/// the material's effective length and loss.
std::vector<std::complex<double>> cavity_response(const ChainConfig& config,
                                                  const std::vector<double>& frequencies,
                                                  double distance);

/// The cavity response as SignalChain sets it every block: on the FFT grid of nfft points
/// (nfft / 2 + 1 bins at k sample_rate / nfft), object at `distance` [m]. cavity_response's
/// values to a few 1e-15 relative (tested to 1e-13), computed with a few libm calls per block instead of
/// four per bin: sin and cos of k L_eff by rotation from the bin before (re-anchored every
/// 32 bins), cosh and sinh from one expm1 (docs/decisions.md S5).
std::vector<std::complex<double>> grid_cavity_response(const ChainConfig& config, std::size_t nfft,
                                                       double distance);

namespace detail {
struct CavityGrid;  // chain.cpp: the cavity response's per-frequency terms
}  // namespace detail

/// Streaming signal chain for both channels.
class SignalChain {
 public:
  SignalChain(const ChainConfig& config, std::uint64_t seed);
  ~SignalChain();
  SignalChain(const SignalChain&) = delete;
  SignalChain& operator=(const SignalChain&) = delete;

  const ChainConfig& config() const { return config_; }

  /// Processes n samples.
  /// \param ambient_sensing pressure outside the sensing pipe's opening [Pa], n values.
  /// \param ambient_reference pressure at the reference microphone [Pa], n values, or
  ///        nullptr for the same field as the sensing side.
  /// \param distance object distance [m], n values (or one when n_distance == 1); +inf
  ///        for no object.
  /// \param out_sensing, out_reference n ADC codes each, in [0, 2^bits - 1].
  /// There is no latency: input is cut on a fixed grid of `block` samples (a chunk
  /// boundary cuts a block in two), and the cavity response of each piece is set from the
  /// mean distance over it. With a constant distance the output does not depend on how
  /// the input is chunked.
  void process(const double* ambient_sensing, const double* ambient_reference,
               const double* distance, std::size_t n_distance, std::size_t n,
               double* out_sensing, double* out_reference);

  /// AGC gain of each channel now [dB] (0 when idle, down to -agc_max_reduction_db).
  double agc_gain_db_sensing() const;
  double agc_gain_db_reference() const;
  /// The distance jitter's current offset [m] (0 when distance_jitter is 0).
  double distance_offset() const { return jitter_; }

 private:
  struct Channel {
    Rng rng;
    double envelope = 0.0;
    explicit Channel(std::uint64_t seed) : rng(seed) {}
  };
  /// Linear AGC gain for an envelope [V]: 1 below the threshold, threshold / envelope above,
  /// never below the maximum reduction.
  double agc_gain(double envelope) const;
  void update_cavity(double distance);
  void amplify_and_sample(Channel& ch, Rng& adc_rng, const double* pressure, std::size_t n,
                          double* out);

  ChainConfig config_;
  FftConvolver cavity_;
  std::unique_ptr<detail::CavityGrid> grid_;  // H(f)'s per-frequency terms on the FFT grid
  std::vector<double> frequencies_, response_;
  double current_distance_ = std::numeric_limits<double>::quiet_NaN();
  Channel sensing_, reference_;
  Rng adc_sensing_, adc_reference_, jitter_rng_;  // own streams: the clean preset's samples stay
  double jitter_ = 0.0, jitter_a_ = 0.0, adc_sigma_ = 0.0;
  std::size_t position_ = 0;  // samples processed, for the block grid
  std::vector<double> pressure_scratch_;
  double noise_sigma_ = 0.0, gain_ = 1.0, attack_k_ = 0.0, release_k_ = 0.0,
         min_gain_ = 1.0, levels_ = 256.0;
};

}  // namespace pretouch::sim
