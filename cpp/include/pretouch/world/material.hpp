#pragma once
/// \file material.hpp
/// What a scene part is made of: how the depth camera sees it, how it sounds to the
/// seashell sensor and how it gives under the gripper's pads.

#include <string>

namespace pretouch::world {

/// How a surface returns structured light.
enum class Optical {
  Diffuse,      ///< Lambertian: returns depth up to the camera's grazing limit
  Transparent,  ///< glass, clear plastic: no return, but the ray stops (a shadow behind)
  Specular,     ///< polished metal, foil: fails at mirror and at grazing incidence
  Porous,       ///< foam, cloth: returns depth like Diffuse; differs acoustically
};

/// Parses "diffuse", "transparent", "specular" or "porous"; throws std::invalid_argument
/// naming `field` otherwise.
Optical optical_from_string(const std::string& text, const char* field = "optical");
const char* to_string(Optical optical);

/// A part's material. Angles [rad] are between the surface normal and the direction back
/// to the camera (0 = head-on).
struct Material {
  std::string name = "diffuse";
  Optical optical = Optical::Diffuse;
  /// Specular only: below this incidence the projected pattern is reflected straight back
  /// and saturates the IR camera (a blown-out highlight, no depth). 10 deg.
  double mirror_angle = 10.0 * 3.14159265358979323846 / 180.0;
  /// Specular only: beyond this incidence the pattern is reflected away from the camera.
  /// 50 deg.
  double specular_grazing_angle = 50.0 * 3.14159265358979323846 / 180.0;
  /// Acoustic: energy absorption coefficient of the surface at the pipe's resonance,
  /// in [0, 1] (0 rigid, hard plastic ~0.02, foam ~0.6). For the seashell simulator.
  double absorption = 0.02;
  /// Acoustic: open-pore fraction of the material, in [0, 1].
  double porosity = 0.0;
  /// Contact stiffness [N/m] seen by a gripper pad pressing on the part.
  double stiffness = 5.0e4;
  /// Pad force [N] above which the part is crushed (a rigid part: very large).
  double crush_force = 1.0e4;
  /// Coulomb friction coefficient against the PR2's rubber pads.
  double friction = 0.5;

  /// Throws std::invalid_argument naming the offending field (prefixed by `name`).
  void validate(const char* where = "material") const;
};

}  // namespace pretouch::world
