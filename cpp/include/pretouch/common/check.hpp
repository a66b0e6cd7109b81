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

/// The largest coordinate magnitude [m] of an object cloud the grasping core accepts.
/// Beyond it a millimetre step no longer moves a double exactly (at 1e300 it does not
/// move it at all, and a sweep never ends), and the float32 of PCL's k-d tree loses the
/// millimetres (past 3.4e38 it is inf, and the tree drops the point).
inline constexpr double kMaxCloudCoordinate = 1e4;

/// Requires |value| <= kMaxCloudCoordinate for the largest coordinate magnitude `value`
/// of the cloud `name`.
inline void require_cloud_coordinate(const char* name, double value) {
  if (!(value <= kMaxCloudCoordinate))
    fail_argument(name, "within 1e4 m of the origin (an object cloud in metres)", value);
}

}  // namespace pretouch
