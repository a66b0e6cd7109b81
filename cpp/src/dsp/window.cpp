#include "pretouch/dsp/window.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "pretouch/common/check.hpp"

namespace pretouch::dsp {

WindowType parse_window(const std::string& name) {
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  if (n == "hann" || n == "hanning") return WindowType::Hann;
  if (n == "hamming") return WindowType::Hamming;
  if (n == "blackman") return WindowType::Blackman;
  if (n == "boxcar" || n == "rect" || n == "rectangular" || n == "ones") return WindowType::Boxcar;
  fail_argument("window", "one of 'hann', 'hamming', 'blackman', 'boxcar' or an array",
                "'" + name + "'");
}

std::string window_name(WindowType type) {
  switch (type) {
    case WindowType::Hann: return "hann";
    case WindowType::Hamming: return "hamming";
    case WindowType::Blackman: return "blackman";
    case WindowType::Boxcar: return "boxcar";
  }
  return "unknown";
}

std::vector<double> make_window(WindowType type, std::size_t length, bool periodic) {
  if (length == 0) fail_argument("nperseg", ">= 1", length);
  std::vector<double> w(length, 1.0);
  if (length == 1 || type == WindowType::Boxcar) return w;
  // scipy builds the periodic window as the symmetric one of length + 1, truncated.
  const double denom = static_cast<double>(periodic ? length : length - 1);
  const double two_pi = 6.283185307179586476925286766559;
  for (std::size_t i = 0; i < length; ++i) {
    const double phase = two_pi * static_cast<double>(i) / denom;
    switch (type) {
      case WindowType::Hann: w[i] = 0.5 - 0.5 * std::cos(phase); break;
      case WindowType::Hamming: w[i] = 0.54 - 0.46 * std::cos(phase); break;
      case WindowType::Blackman:
        w[i] = 0.42 - 0.5 * std::cos(phase) + 0.08 * std::cos(2.0 * phase);
        break;
      case WindowType::Boxcar: break;
    }
  }
  return w;
}

}  // namespace pretouch::dsp
