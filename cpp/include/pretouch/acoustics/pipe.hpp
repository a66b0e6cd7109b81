#pragma once
/// \file pipe.hpp
/// Closed-open cylindrical pipe acoustics of the seashell sensor (thesis section 3.2):
/// radiation end corrections, the obstacle end correction of Dalmont et al. (2001,
/// eq. 48; thesis eq. 3.6), the effective length (3.7), the fundamental f0 = c / (4 L_eff)
/// (3.9) and its inverse h(f0). All lengths in metres, frequencies in hertz.

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace pretouch::acoustics {

/// Speed of sound in air at 20 C [m/s] (thesis 3.2.2).
inline constexpr double kSpeedOfSound20C = 343.2;
/// Unflanged pipe end correction / radius (Levine and Schwinger 1948; thesis 3.5).
inline constexpr double kUnflangedEndCorrection = 0.6133;
/// Infinite-flange end correction / radius at low ka (Norris and Sheng 1989;
/// Dalmont et al. 2001).
inline constexpr double kInfiniteFlangeEndCorrection = 0.8216;
/// Baffled-piston end correction / radius, 8 / (3 pi): the value the thesis quotes as
/// the infinite-flange bound (thesis 3.4).
inline constexpr double kBaffledPistonEndCorrection = 0.84882636315677518;
/// First higher-mode cut-off of a circular pipe: ka = 1.8412 (plane-wave limit).
inline constexpr double kPlaneWaveLimitKa = 1.8412;
/// k L (physical length) below which we call the cavity lumped-element: end corrections
/// then make up more than a third of L_eff and the quarter-wave model stops predicting
/// well (thesis 3.3.1 warns against k L_eff << 1; at resonance k L_eff = pi/2 always, so
/// the physical length is the meaningful measure).
inline constexpr double kLumpedElementKL = 1.0;

/// How the pipe's open end is terminated.
enum class Termination {
  Unflanged,       ///< thin-walled pipe in free space, 0.6133 a
  InfiniteFlange,  ///< opening flush with an infinite baffle, 0.8216 a
  BaffledPiston,   ///< the thesis's infinite-flange value 8a / (3 pi) = 0.8488 a
  FiniteFlange,    ///< flange of radius flange_radius (Dalmont, Nederveen and Joly 2001)
};

/// Geometry of the sensor's cavity.
struct PipeGeometry {
  double length = 5.0e-3;           ///< physical pipe length L [m]
  double radius = 2.5e-3;           ///< inner radius a [m]
  /// Wall thickness w [m] of eq. (3.6). The thesis does not state it; 1.5 mm (with the
  /// unflanged end correction of its design equations and a large flat object)
  /// reproduces its Fig. 3.2 figures within 4 % (docs/acoustics.md).
  double wall_thickness = 1.5e-3;
  Termination termination = Termination::Unflanged;
  double flange_radius = 0.0;       ///< outer flange radius b [m], FiniteFlange only (b >= a)
  double speed_of_sound = kSpeedOfSound20C;  ///< c [m/s]
};

/// Throws std::invalid_argument naming the field when a geometry is not physical.
void validate(const PipeGeometry& geometry);

/// Radiation end correction Delta L of the open end, no obstacle [m].
double radiation_end_correction(const PipeGeometry& geometry);

/// Obstacle end correction Delta L_obj of thesis eq. (3.6) [m].
/// \param distance gap h between the opening and the obstacle [m], > 0; +inf gives 0.
/// \param radius pipe radius a [m].
/// \param wall_thickness pipe wall w [m], >= 0.
/// \param obstacle_radius obstacle radius d [m] (the thesis calls it "width"; Dalmont's
///        formula uses the radius); +inf for a large flat object.
double obstacle_end_correction(double distance, double radius, double wall_thickness,
                               double obstacle_radius);

/// Effective length L + Delta L + Delta L_obj(h) [m] (thesis 3.7).
double effective_length(const PipeGeometry& geometry, double distance,
                        double obstacle_radius = std::numeric_limits<double>::infinity());

/// Fundamental resonance f0 = c / (4 L_eff) [Hz] (thesis 3.9); distance = +inf for free
/// space.
double resonance_frequency(const PipeGeometry& geometry, double distance,
                           double obstacle_radius = std::numeric_limits<double>::infinity());

/// Inverse of resonance_frequency in distance [m]. f0 rises strictly with h (both terms
/// of the denominator of 3.6 grow with h), so the inverse exists for
/// 0 < f0 < f0(free space); outside that range std::invalid_argument is thrown.
/// Solved by bisection on log h to a relative tolerance of 1e-12.
double distance_from_frequency(const PipeGeometry& geometry, double frequency,
                               double obstacle_radius = std::numeric_limits<double>::infinity());

/// Wall (viscothermal boundary-layer) attenuation of a plane wave in a tube [Np/m]:
/// alpha = 2.95e-5 sqrt(f) / a for air at 20 C (Kinsler et al., Fundamentals of
/// Acoustics, 4th ed., eq. 9.5.8 form).
double wall_attenuation(const PipeGeometry& geometry, double frequency);

/// Radiation loss of the open end spread over the effective length [Np/m]: an
/// unflanged opening reflects |R| = exp(-(ka)^2 / 2) (Levine and Schwinger 1948), and a
/// round trip of 2 L_eff at alpha gives exp(-2 alpha L_eff), so alpha = (ka)^2 / (4 L_eff).
double radiation_attenuation(const PipeGeometry& geometry, double frequency, double distance,
                             double obstacle_radius = std::numeric_limits<double>::infinity());

/// Pressure at the closed end (the microphone) over the pressure at the opening,
/// H(f) = 1 / cos(k L_eff) with k = 2 pi f / c - j alpha, alpha = wall + radiation +
/// extra_attenuation [Np/m] (extra: absorbing objects, porous materials). |H| peaks
/// near f0 with height about 1 / (alpha L_eff).
/// \param frequency [Hz], >= 0.
/// \param distance object gap h [m] (+inf for free space).
/// \param extra_attenuation additional loss [Np/m], >= 0.
/// \return real and imaginary parts of H.
std::pair<double, double> transfer_function(const PipeGeometry& geometry, double frequency,
                                            double distance, double obstacle_radius,
                                            double extra_attenuation);

/// The cavity's transfer function for a given effective length: the one home of H(f) =
/// 1 / cos(k L_eff), k = 2 pi f / c - j alpha, alpha = wall_attenuation + (ka)^2 /
/// (4 L_eff) + extra_attenuation. transfer_function() and the simulator's
/// sim::cavity_response() (which shortens L_eff for a porous object) both call it.
/// \param frequency [Hz], >= 0.
/// \param effective_length L_eff [m], > 0.
/// \param extra_attenuation additional loss [Np/m], >= 0.
/// \return real and imaginary parts of H.
std::pair<double, double> cavity_transfer_function(const PipeGeometry& geometry, double frequency,
                                                   double effective_length,
                                                   double extra_attenuation);

/// Regime checks a designer wants to see for one operating point.
struct DesignCheck {
  double frequency = 0.0;    ///< f0 at the operating point [Hz]
  double ka = 0.0;           ///< k a at f0
  double kl = 0.0;           ///< k L (physical length) at f0
  bool plane_wave = true;    ///< ka < 1.8412
  bool lumped_element = false;  ///< kL < kLumpedElementKL
  std::vector<std::string> warnings;  ///< human-readable explanation of each failed check
};

/// Evaluates the plane-wave and lumped-element checks at distance h [m].
DesignCheck check_design(const PipeGeometry& geometry, double distance,
                         double obstacle_radius = std::numeric_limits<double>::infinity());

}  // namespace pretouch::acoustics
