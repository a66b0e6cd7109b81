#pragma once
/// \file check.hpp
/// Argument checks shared by every area. Each throws pretouch::InputError (a
/// std::invalid_argument) whose message names the parameter, the rule it broke and the
/// value it had; the bindings turn that into pretouch.errors.InputError, a ValueError.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "pretouch/common/errors.hpp"

namespace pretouch {

/// Throws InputError("<name> must be <rule>, got <value>").
template <typename T>
[[noreturn]] void fail_argument(const char* name, const char* rule, const T& value) {
  std::ostringstream message;
  message << name << " must be " << rule << ", got " << value;
  throw InputError(message.str());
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
