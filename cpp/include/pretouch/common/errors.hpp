#pragma once
/// \file errors.hpp
/// The exception types of the core. Bad input is an InputError (a std::invalid_argument),
/// or one of its subclasses when a file format or description is at fault; misuse of an
/// object that refuses concurrent calls is a ConcurrentUseError. The bindings translate
/// each to the Python class of the same name in pretouch.errors (all under PretouchError).

#include <stdexcept>
#include <string>

namespace pretouch {

/// A parameter or an input broke its rule; the message names it, the rule and the value.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A PCD file is missing, malformed or lacks what we need (which field, which line).
class PCDError : public InputError {
 public:
  using InputError::InputError;
};

/// A WAV file is missing or malformed.
class WavError : public InputError {
 public:
  using InputError::InputError;
};

/// A scene description is invalid (which field, what was expected).
class SceneError : public InputError {
 public:
  using InputError::InputError;
};

/// An object that is not thread-safe was entered by a second thread while busy.
class ConcurrentUseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pretouch
