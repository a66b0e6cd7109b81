#pragma once
/// \file check.hpp
/// Argument checks shared by every area. Each throws std::invalid_argument whose message
/// names the parameter, the rule it broke and the value it had; pybind11 turns that into
/// a Python ValueError.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace pretouch {

/// Throws std::invalid_argument("<name> must be <rule>, got <value>").
template <typename T>
[[noreturn]] void fail_argument(const char* name, const char* rule, const T& value) {
  std::ostringstream message;
  message << name << " must be " << rule << ", got " << value;
  throw std::invalid_argument(message.str());
}

/// Requires a finite value.
inline void require_finite(const char* name, double value) {
  if (!std::isfinite(value)) fail_argument(name, "finite", value);
}

/// Requires a finite value > 0.
inline void require_positive(const char* name, double value) {
  if (!(std::isfinite(value) && value > 0.0)) fail_argument(name, "finite and > 0", value);
}

/// Requires a finite value >= 0.
inline void require_non_negative(const char* name, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) fail_argument(name, "finite and >= 0", value);
}

}  // namespace pretouch
