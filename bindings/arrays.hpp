#pragma once
/// \file arrays.hpp
/// Boundary checks for numpy arrays entering the core: shape, dtype (float64, C order,
/// converted when safe) and finiteness, with messages that name the parameter and say
/// what was expected and what came. Every binding validates here, once.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace pretouch::bindings {

namespace py = pybind11;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline std::string shape_of(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

/// Converts `obj` to a C-contiguous float64 array; rejects non-numeric dtypes (strings,
/// objects, complex) rather than letting numpy cast them.
inline DoubleArray as_double_array(const py::handle& obj, const char* name) {
  py::array raw = py::array::ensure(obj);
  if (!raw) throw std::invalid_argument(std::string(name) + " must be array-like of numbers");
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw std::invalid_argument(std::string(name) + " must have a real numeric dtype, got dtype " +
                                std::string(py::str(raw.dtype())));
  return DoubleArray::ensure(raw);
}

/// A 1-D float64 array; `allow_empty` false rejects length 0; `finite` rejects NaN/inf.
inline DoubleArray vector_arg(const py::handle& obj, const char* name, bool allow_empty = false,
                              bool finite = true) {
  DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 1)
    throw std::invalid_argument(std::string(name) + " must be 1-D, got shape " + shape_of(a));
  if (!allow_empty && a.size() == 0) throw std::invalid_argument(std::string(name) + " must not be empty");
  if (finite) {
    const double* p = a.data();
    for (py::ssize_t i = 0; i < a.size(); ++i)
      if (!std::isfinite(p[i])) {
        std::ostringstream s;
        s << name << " must be finite, got " << p[i] << " at index " << i;
        throw std::invalid_argument(s.str());
      }
  }
  return a;
}

/// An (N, 3) float64 array of points [m].
inline DoubleArray points_arg(const py::handle& obj, const char* name, bool finite = true) {
  DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw std::invalid_argument(std::string(name) + " must have shape (N, 3), got shape " + shape_of(a));
  if (finite) {
    const double* p = a.data();
    for (py::ssize_t i = 0; i < a.size(); ++i)
      if (!std::isfinite(p[i])) {
        std::ostringstream s;
        s << name << " must be finite, got " << p[i] << " in row " << i / 3;
        throw std::invalid_argument(s.str());
      }
  }
  return a;
}

}  // namespace pretouch::bindings
