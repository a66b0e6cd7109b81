#include "pretouch/acoustics/pipe.hpp"

#include <cmath>
#include <sstream>

#include "pretouch/common/check.hpp"

namespace pretouch::acoustics {
namespace {
constexpr double kPi = 3.14159265358979323846;

double wavenumber(const PipeGeometry& g, double frequency) {
  return 2.0 * kPi * frequency / g.speed_of_sound;
}
}  // namespace

void validate(const PipeGeometry& g) {
  require_positive("length", g.length);
  require_positive("radius", g.radius);
  require_non_negative("wall_thickness", g.wall_thickness);
  require_positive("speed_of_sound", g.speed_of_sound);
  if (g.termination == Termination::FiniteFlange) {
    if (!(std::isfinite(g.flange_radius) && g.flange_radius >= g.radius))
      fail_argument("flange_radius", "finite and >= radius for a finite flange",
                    g.flange_radius);
  }
}

double radiation_end_correction(const PipeGeometry& g) {
  validate(g);
  switch (g.termination) {
    case Termination::Unflanged: return kUnflangedEndCorrection * g.radius;
    case Termination::InfiniteFlange: return kInfiniteFlangeEndCorrection * g.radius;
    case Termination::BaffledPiston: return kBaffledPistonEndCorrection * g.radius;
    case Termination::FiniteFlange: {
      // Dalmont, Nederveen and Joly (2001): interpolates between the unflanged value at
      // b = a and the infinite flange as b -> infinity.
      const double r = g.radius / g.flange_radius;
      const double delta = kInfiniteFlangeEndCorrection +
                           r * (kUnflangedEndCorrection - kInfiniteFlangeEndCorrection) +
                           0.057 * r * (1.0 - std::pow(r, 5.0));
      return delta * g.radius;
    }
  }
  fail_argument("termination", "a known Termination", static_cast<int>(g.termination));
}

double obstacle_end_correction(double h, double a, double w, double d) {
  if (!(h > 0.0) || std::isnan(h)) fail_argument("distance", "> 0 (or +inf)", h);
  require_positive("radius", a);
  require_non_negative("wall_thickness", w);
  if (!(d > 0.0) || std::isnan(d)) fail_argument("obstacle_radius", "> 0 (or +inf)", d);
  if (std::isinf(h)) return 0.0;
  const double x = h / a;
  double denominator = 3.5 * std::pow(x, 0.8) * std::pow(x + 3.0 * w / a, -0.4);
  if (std::isfinite(d)) denominator += 30.0 * std::pow(h / d, 2.6);
  return a / denominator;
}

double effective_length(const PipeGeometry& g, double h, double d) {
  return g.length + radiation_end_correction(g) +
         obstacle_end_correction(h, g.radius, g.wall_thickness, d);
}

double resonance_frequency(const PipeGeometry& g, double h, double d) {
  return g.speed_of_sound / (4.0 * effective_length(g, h, d));
}

double distance_from_frequency(const PipeGeometry& g, double f, double d) {
  const double f_free = resonance_frequency(g, std::numeric_limits<double>::infinity(), d);
  if (!(f > 0.0 && f < f_free)) {
    std::ostringstream rule;
    rule << "in (0, " << f_free << ") Hz, the range of f0(h) for this pipe";
    fail_argument("frequency", rule.str().c_str(), f);
  }
  // Bracket on log h: f0 -> 0 as h -> 0 and f0 -> f_free as h -> inf.
  double lo = std::log(g.radius * 1e-9), hi = std::log(g.radius);
  while (resonance_frequency(g, std::exp(hi), d) < f) hi += std::log(10.0);
  while (resonance_frequency(g, std::exp(lo), d) > f) lo -= std::log(10.0);
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (resonance_frequency(g, std::exp(mid), d) < f ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

double wall_attenuation(const PipeGeometry& g, double f) {
  validate(g);
  require_non_negative("frequency", f);
  return 2.95e-5 * std::sqrt(f) / g.radius;
}

namespace {
// (ka)^2 / (4 L_eff): an unflanged opening reflects |R| = exp(-(ka)^2 / 2), spread over
// the round trip 2 L_eff.
double radiation_loss(const PipeGeometry& g, double f, double l_eff) {
  const double ka = wavenumber(g, f) * g.radius;
  return ka * ka / (4.0 * l_eff);
}
}  // namespace

double radiation_attenuation(const PipeGeometry& g, double f, double h, double d) {
  require_non_negative("frequency", f);
  return radiation_loss(g, f, effective_length(g, h, d));
}

std::pair<double, double> cavity_transfer_function(const PipeGeometry& g, double f, double l_eff,
                                                   double extra) {
  require_non_negative("extra_attenuation", extra);
  require_positive("effective_length", l_eff);
  const double alpha = wall_attenuation(g, f) + radiation_loss(g, f, l_eff) + extra;
  // cos(x - j y) = cos x cosh y + j sin x sinh y, with x = k L_eff, y = alpha L_eff.
  const double x = wavenumber(g, f) * l_eff, y = alpha * l_eff;
  const double re = std::cos(x) * std::cosh(y), im = std::sin(x) * std::sinh(y);
  const double norm = re * re + im * im;  // > 0: sinh(y) > 0 whenever cos(x) = 0
  return {re / norm, -im / norm};
}

std::pair<double, double> transfer_function(const PipeGeometry& g, double f, double h, double d,
                                            double extra) {
  require_non_negative("extra_attenuation", extra);
  return cavity_transfer_function(g, f, effective_length(g, h, d), extra);
}

DesignCheck check_design(const PipeGeometry& g, double h, double d) {
  DesignCheck check;
  check.frequency = resonance_frequency(g, h, d);
  const double k = wavenumber(g, check.frequency);
  check.ka = k * g.radius;
  check.kl = k * g.length;
  check.plane_wave = check.ka < kPlaneWaveLimitKa;
  check.lumped_element = check.kl < kLumpedElementKL;
  if (!check.plane_wave) {
    std::ostringstream s;
    s << "ka = " << check.ka << " >= " << kPlaneWaveLimitKa
      << ": higher modes propagate, the plane-wave model does not hold";
    check.warnings.push_back(s.str());
  }
  if (check.lumped_element) {
    std::ostringstream s;
    s << "kL = " << check.kl << " < " << kLumpedElementKL
      << ": the pipe is short against the wavelength (lumped-element regime); "
         "end corrections dominate and f0 is hard to predict";
    check.warnings.push_back(s.str());
  }
  return check;
}

}  // namespace pretouch::acoustics
