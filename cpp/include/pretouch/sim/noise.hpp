#pragma once
/// \file noise.hpp
/// Deterministic noise for the seashell signal-chain simulator: a seeded generator of our
/// own (xoshiro256** with splitmix64 seeding and a ziggurat normal, whose fast path calls
/// no libm function; std::normal_distribution is implementation-defined), Gaussian noise
/// shaped to any one-sided power spectral density, burst envelopes, and the FFT
/// overlap-add convolver that both the noise shaping and the cavity filter use.
///
/// Thread safety: every object owns its state; use one per thread. FFTW plans are made
/// with FFTW_ESTIMATE under the library's planner mutex (pretouch/common/fftw_planner.hpp).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pretouch::sim {

/// xoshiro256** (Blackman and Vigna 2018), seeded through splitmix64.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Standard normal (the ziggurat: one 64-bit draw for ~99 % of the samples).
  double normal();
  /// Fills x[0..n) with standard normal samples.
  void fill_normal(double* x, std::size_t n);

 private:
  std::uint64_t s_[4];
};

/// Derives an independent stream seed from a base seed and a stream index (splitmix64 of
/// their combination), so that sources and channels never share random numbers.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

/// Streaming FFT overlap-add convolution with an FIR that may change between blocks:
/// each input block is convolved with the FIR current at the time it is pushed and its
/// tail is added to the following output, so a time-varying system is modelled as
/// "the response in force when the sound entered" (exact for a fixed FIR).
class FftConvolver {
 public:
  /// \param block input samples per block [samples], > 0.
  /// \param max_taps longest FIR that will be set [samples], > 0.
  FftConvolver(std::size_t block, std::size_t max_taps);
  ~FftConvolver();
  FftConvolver(const FftConvolver&) = delete;
  FftConvolver& operator=(const FftConvolver&) = delete;

  std::size_t block() const { return block_; }
  std::size_t fft_size() const { return nfft_; }
  /// Sets the FIR from taps (length <= max_taps).
  void set_taps(const double* taps, std::size_t n);
  /// Sets the FIR from its frequency response on this convolver's FFT grid:
  /// nfft/2 + 1 complex values (re, im interleaved) at k fs / nfft. The response is
  /// turned into max_taps taps (the IFFT truncated; callers make responses whose impulse
  /// responses fit).
  void set_response(const double* re_im);
  /// Filters count <= block() samples: out receives count samples. Shorter pieces are
  /// exact too (the linear convolution's tail carries over).
  void process(const double* in, double* out, std::size_t count);
  void process(const double* in, double* out) { process(in, out, block_); }
  /// Clears the overlap tail.
  void reset();

 private:
  std::size_t block_, max_taps_, nfft_;
  double* time_;       // fftw real buffer, nfft
  double* spectrum_;   // fftw complex buffer, (nfft/2+1) x 2
  double* taps_freq_;  // FIR spectrum, (nfft/2+1) x 2
  void* forward_;
  void* inverse_;
  std::vector<double> tail_;
};

/// Linear-phase FIR whose magnitude response, applied to unit-variance white Gaussian
/// noise at sample_rate, gives the one-sided PSD `psd(f)`; the PSD is interpolated
/// log-log between knots (f [Hz] ascending, > 0; psd [unit^2/Hz] >= 0, linear between
/// a zero and its neighbour) and held flat below the first knot; zero above the last.
/// \param taps FIR length [samples], even, >= 16.
std::vector<double> psd_shaping_filter(const std::vector<double>& knot_frequencies,
                                       const std::vector<double>& knot_psd, double sample_rate,
                                       std::size_t taps);

/// n samples of stationary Gaussian noise with the one-sided PSD of the knots
/// [unit^2/Hz], deterministic for `seed`. The shaping FIR's length follows the knots'
/// finest spacing (at most 4096 taps).
std::vector<double> shaped_noise(const std::vector<double>& knot_frequencies,
                                 const std::vector<double>& knot_psd, std::size_t n,
                                 double sample_rate, std::uint64_t seed);

/// Random on/off envelope in [0, 1]: exponential on and off durations with the given
/// means [s], raised-cosine ramps of `ramp` [s]; starts off.
std::vector<double> burst_envelope(std::size_t n, double sample_rate, double mean_on,
                                   double mean_off, double ramp, std::uint64_t seed);

}  // namespace pretouch::sim
