#include "pretouch/world/material.hpp"

#include <cmath>
#include <stdexcept>

#include "pretouch/common/check.hpp"

namespace pretouch::world {

Optical optical_from_string(const std::string& text, const char* field) {
  if (text == "diffuse") return Optical::Diffuse;
  if (text == "transparent") return Optical::Transparent;
  if (text == "specular") return Optical::Specular;
  if (text == "porous") return Optical::Porous;
  fail_argument(field, "one of 'diffuse', 'transparent', 'specular', 'porous'", "'" + text + "'");
}

const char* to_string(Optical optical) {
  switch (optical) {
    case Optical::Diffuse: return "diffuse";
    case Optical::Transparent: return "transparent";
    case Optical::Specular: return "specular";
    case Optical::Porous: return "porous";
  }
  return "?";
}

void Material::validate(const char* where) const {
  const std::string w(where);
  auto in_unit = [&](const char* field, double v) {
    if (!(std::isfinite(v) && v >= 0.0 && v <= 1.0))
      fail_argument((w + "." + field).c_str(), "in [0, 1]", v);
  };
  if (!(mirror_angle >= 0.0 && mirror_angle < specular_grazing_angle))
    fail_argument((w + ".mirror_angle").c_str(), "in [0, specular_grazing_angle)", mirror_angle);
  if (!(specular_grazing_angle <= M_PI / 2))
    fail_argument((w + ".specular_grazing_angle").c_str(), "<= pi/2", specular_grazing_angle);
  in_unit("absorption", absorption);
  in_unit("porosity", porosity);
  require_positive((w + ".stiffness").c_str(), stiffness);
  require_positive((w + ".crush_force").c_str(), crush_force);
  require_positive((w + ".friction").c_str(), friction);
}

}  // namespace pretouch::world
