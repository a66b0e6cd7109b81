// Bindings of pretouch/dsp: Welch PSD, spectral subtraction and smoothing, peak
// refinement, metrics and the streaming seashell estimator. Enum-valued options cross as
// strings ("hann", "constant", "decibel", "log_parabolic") so Python users never import
// an enum.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "pretouch/common/check.hpp"
#include "pretouch/common/fftw_planner.hpp"
#include "pretouch/dsp/metrics.hpp"
#include "pretouch/dsp/peak.hpp"
#include "pretouch/dsp/seashell_estimator.hpp"
#include "pretouch/dsp/spectrum.hpp"
#include "pretouch/dsp/welch.hpp"
#include "pretouch/dsp/window.hpp"

namespace py = pybind11;
using namespace pretouch::dsp;
using pretouch::fail_argument;
using pretouch::bindings::as_double_array;
using pretouch::bindings::DoubleArray;
using pretouch::bindings::shape_of;
using pretouch::bindings::vector_arg;

namespace {

Detrend parse_detrend(const std::string& s) {
  if (s == "constant") return Detrend::Constant;
  if (s == "linear") return Detrend::Linear;
  if (s == "none") return Detrend::None;
  fail_argument("detrend", "'constant', 'linear' or False", "'" + s + "'");
}
std::string detrend_name(Detrend d) {
  return d == Detrend::Constant ? "constant" : d == Detrend::Linear ? "linear" : "none";
}
Scaling parse_scaling(const std::string& s) {
  if (s == "density") return Scaling::Density;
  if (s == "spectrum") return Scaling::Spectrum;
  fail_argument("scaling", "'density' or 'spectrum'", "'" + s + "'");
}
Average parse_average(const std::string& s) {
  if (s == "mean") return Average::Mean;
  if (s == "median") return Average::Median;
  fail_argument("average", "'mean' or 'median'", "'" + s + "'");
}
SubtractionMode parse_subtraction(const std::string& s) {
  if (s == "decibel") return SubtractionMode::Decibel;
  if (s == "linear") return SubtractionMode::Linear;
  fail_argument("subtraction", "'decibel' or 'linear'", "'" + s + "'");
}
std::string subtraction_name(SubtractionMode m) {
  return m == SubtractionMode::Decibel ? "decibel" : "linear";
}
SpectrumScale parse_scale(const std::string& s) {
  if (s == "decibel") return SpectrumScale::Decibel;
  if (s == "power") return SpectrumScale::Power;
  fail_argument("scale", "'decibel' or 'power'", "'" + s + "'");
}

py::array_t<double> to_array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// The readings of one call, bound as one object (Open3D style) with a numpy column per
// field; `spectra` holds the Fig. 3.7 stages when asked for (a dict of arrays, keyed as
// the stage names).
struct Readings {
  py::array_t<double> time, frequency, snr, peak_value, peak_bin;
  py::dict spectra;
};

Readings make_readings(const std::vector<SeashellReading>& readings) {
  const auto n = static_cast<py::ssize_t>(readings.size());
  Readings out{py::array_t<double>(n), py::array_t<double>(n), py::array_t<double>(n),
               py::array_t<double>(n), py::array_t<double>(n), py::dict()};
  for (py::ssize_t i = 0; i < n; ++i) {
    const SeashellReading& r = readings[static_cast<std::size_t>(i)];
    out.time.mutable_at(i) = r.time;
    out.frequency.mutable_at(i) = r.frequency;
    out.snr.mutable_at(i) = r.snr;
    out.peak_value.mutable_at(i) = r.peak_value;
    out.peak_bin.mutable_at(i) = r.peak_bin;
  }
  return out;
}

py::array_t<double> join(const std::vector<const py::array_t<double>*>& parts) {
  py::ssize_t n = 0;
  for (const auto* p : parts) n += p->size();
  py::array_t<double> out(n);
  double* o = out.mutable_data();
  for (const auto* p : parts) o = std::copy(p->data(), p->data() + p->size(), o);
  return out;
}

// A 1-D channel of samples; finiteness is checked by the estimator itself (fast scan).
DoubleArray channel_arg(const py::handle& obj, const char* name) {
  return vector_arg(obj, name, /*allow_empty=*/true, /*finite=*/false);
}

}  // namespace

void pybind_dsp(py::module_& m) {
  m.def(
      "get_window",
      [](const std::string& name, std::size_t length, bool periodic) {
        return to_array(make_window(parse_window(name), length, periodic));
      },
      py::arg("name"), py::arg("length"), py::arg("periodic") = true,
      "Window of `length` samples; periodic (DFT-even, scipy's fftbins=True) by default.");

  m.def(
      "welch_rows",
      [](const py::handle& x_obj, double fs, const py::handle& window_obj, std::size_t noverlap,
         std::size_t nfft, const std::string& detrend, bool onesided, const std::string& scaling,
         const std::string& average) {
        DoubleArray x = as_double_array(x_obj, "x");
        if (x.ndim() != 2) throw std::invalid_argument("x must be 2-D (rows, samples), got shape " + shape_of(x));
        DoubleArray w = vector_arg(window_obj, "window");
        WelchConfig c;
        c.fs = fs;
        c.window.assign(w.data(), w.data() + w.size());
        c.noverlap = noverlap;
        c.nfft = nfft;
        c.detrend = parse_detrend(detrend);
        c.onesided = onesided;
        c.scaling = parse_scaling(scaling);
        c.average = parse_average(average);
        WelchEstimator estimator(std::move(c));
        const auto rows = x.shape(0), n = x.shape(1);
        if (static_cast<std::size_t>(n) < estimator.nperseg())
          fail_argument("nperseg", "<= the number of samples along axis", estimator.nperseg());
        const double* xp = x.data();
        for (py::ssize_t i = 0; i < x.size(); ++i)
          if (!std::isfinite(xp[i])) fail_argument("x", "finite (no NaN or inf)", xp[i]);
        const auto bins = static_cast<py::ssize_t>(estimator.n_frequencies());
        py::array_t<double> psd({rows, bins});
        double* out = psd.mutable_data();
        {
          py::gil_scoped_release release;
          for (py::ssize_t r = 0; r < rows; ++r)
            estimator.estimate(xp + r * n, static_cast<std::size_t>(n), out + r * bins);
        }
        return py::make_tuple(to_array(estimator.frequencies()), psd);
      },
      py::arg("x"), py::arg("fs"), py::arg("window"), py::arg("noverlap"), py::arg("nfft"),
      py::arg("detrend"), py::arg("onesided"), py::arg("scaling"), py::arg("average"));

  m.def(
      "_time_r2c",
      [](std::size_t n, std::size_t repeats, bool measure) {
        double plan = 0.0, run = 0.0;
        {
          py::gil_scoped_release release;
          run = pretouch::time_r2c(n, repeats, measure, &plan);
        }
        return py::make_tuple(plan, run);
      },
      py::arg("n"), py::arg("repeats"), py::arg("measure"),
      "Benchmarks only: (planning [s], one execution [s]) of an n-point r2c FFT planned "
      "with FFTW_MEASURE or FFTW_ESTIMATE.");

  m.def(
      "subtract_spectra",
      [](const py::handle& s_obj, const py::handle& r_obj, const std::string& mode) {
        DoubleArray s = vector_arg(s_obj, "sensing"), r = vector_arg(r_obj, "reference");
        if (s.size() != r.size()) fail_argument("reference", "the same length as sensing", r.size());
        py::array_t<double> out(s.size());
        subtract_spectra(s.data(), r.data(), static_cast<std::size_t>(s.size()),
                         parse_subtraction(mode), out.mutable_data());
        return out;
      },
      py::arg("sensing"), py::arg("reference"), py::arg("mode") = "decibel");

  m.def(
      "moving_average",
      [](const py::handle& x_obj, std::size_t width) {
        DoubleArray x = vector_arg(x_obj, "spectrum");
        py::array_t<double> out(x.size());
        moving_average(x.data(), static_cast<std::size_t>(x.size()), width, out.mutable_data());
        return out;
      },
      py::arg("spectrum"), py::arg("width"));

  m.def(
      "find_peak",
      [](const py::handle& s_obj, std::size_t first, std::size_t last, const std::string& scale,
         const std::string& estimator, double jacobsen_k) {
        DoubleArray s = vector_arg(s_obj, "spectrum");
        const Peak p = find_peak(s.data(), static_cast<std::size_t>(s.size()), first, last,
                                 parse_scale(scale), parse_peak_estimator(estimator), jacobsen_k);
        return py::make_tuple(p.bin, p.offset, p.value);
      },
      py::arg("spectrum"), py::arg("first"), py::arg("last"), py::arg("scale"),
      py::arg("estimator"), py::arg("jacobsen_k") = kJacobsenHann);

  m.def(
      "refine_peak",
      [](double left, double centre, double right, const std::string& scale,
         const std::string& estimator, double jacobsen_k) {
        pretouch::require_finite("left", left);
        pretouch::require_finite("centre", centre);
        pretouch::require_finite("right", right);
        return refine_peak(left, centre, right, parse_scale(scale), parse_peak_estimator(estimator),
                           jacobsen_k);
      },
      py::arg("left"), py::arg("centre"), py::arg("right"), py::arg("scale"),
      py::arg("estimator"), py::arg("jacobsen_k") = kJacobsenHann);

  m.def(
      "spectrum_snr",
      [](const py::handle& s_obj) {
        DoubleArray s = vector_arg(s_obj, "spectrum");
        return spectrum_snr(s.data(), static_cast<std::size_t>(s.size()));
      },
      py::arg("spectrum"));
  m.def(
      "contrast_to_noise",
      [](const py::handle& d_obj, const py::handle& f_obj) {
        DoubleArray d = vector_arg(d_obj, "distances"), f = vector_arg(f_obj, "frequencies");
        return contrast_to_noise(std::vector<double>(d.data(), d.data() + d.size()),
                                 std::vector<double>(f.data(), f.data() + f.size()));
      },
      py::arg("distances"), py::arg("frequencies"));
  m.def("figure_of_merit", &figure_of_merit, py::arg("cnr"), py::arg("sample_rate"),
        py::arg("samples_per_reading"));

  py::class_<SeashellConfig>(m, "SeashellConfig")
      .def(py::init<>())
      .def_readwrite("sample_rate", &SeashellConfig::sample_rate)
      .def_readwrite("samples_per_reading", &SeashellConfig::samples_per_reading)
      .def_readwrite("nperseg", &SeashellConfig::nperseg)
      .def_readwrite("noverlap", &SeashellConfig::noverlap)
      .def_readwrite("nfft", &SeashellConfig::nfft)
      .def_property(
          "window", [](const SeashellConfig& c) { return window_name(c.window); },
          [](SeashellConfig& c, const std::string& s) { c.window = parse_window(s); })
      .def_property(
          "detrend", [](const SeashellConfig& c) { return detrend_name(c.detrend); },
          [](SeashellConfig& c, const std::string& s) { c.detrend = parse_detrend(s); })
      .def_property(
          "subtraction", [](const SeashellConfig& c) { return subtraction_name(c.subtraction); },
          [](SeashellConfig& c, const std::string& s) { c.subtraction = parse_subtraction(s); })
      .def_readwrite("smoothing_width", &SeashellConfig::smoothing_width)
      .def_readwrite("band_low", &SeashellConfig::band_low)
      .def_readwrite("band_high", &SeashellConfig::band_high)
      .def_property(
          "estimator", [](const SeashellConfig& c) { return peak_estimator_name(c.estimator); },
          [](SeashellConfig& c, const std::string& s) { c.estimator = parse_peak_estimator(s); })
      .def_readwrite("jacobsen_k", &SeashellConfig::jacobsen_k)
      .def_readwrite("symmetric_window", &SeashellConfig::symmetric_window)
      .def_readwrite("integer_bin_width", &SeashellConfig::integer_bin_width)
      .def_readwrite("truncated_band_bins", &SeashellConfig::truncated_band_bins)
      .def_readwrite("jacobsen_centre_bug", &SeashellConfig::jacobsen_centre_bug)
      .def_property_readonly("reading_bin_width",
                             [](const SeashellConfig& c) { return reading_bin_width(c); },
                             "Bin width the readings are expressed in [Hz].")
      .def_property_readonly(
          "band_bins",
          [](const SeashellConfig& c) {
            validate(c);
            const auto [first, last] = band_bins(c);
            return py::make_tuple(first, last);
          },
          "First and last (inclusive) bins of the peak search band.")
      .def("validate", [](const SeashellConfig& c) { validate(c); });

  m.def("seashell_preset", &seashell_preset, py::arg("name"),
        "A named SeashellConfig: 'thesis', 'deployed_usb' or 'deployed_pr2'.");
  m.def("seashell_preset_names", &seashell_preset_names);
  m.def("default_noverlap", &default_noverlap, py::arg("nperseg"),
        "int(0.7 x nperseg) [samples], the default Welch overlap.");

  py::class_<SeashellEstimator>(m, "SeashellEstimator")
      .def(py::init<const SeashellConfig&, double>(), py::arg("config"), py::arg("start_time") = 0.0)
      .def_property_readonly("frequencies",
                             [](const SeashellEstimator& e) { return to_array(e.frequencies()); })
      .def_property_readonly("pending", &SeashellEstimator::pending)
      .def_property_readonly("samples_seen", &SeashellEstimator::samples_seen)
      .def("reset", &SeashellEstimator::reset, py::arg("start_time") = 0.0)
      .def(
          "push",
          [](SeashellEstimator& e, const py::handle& s_obj, const py::handle& r_obj) {
            DoubleArray s = channel_arg(s_obj, "sensing"), r = channel_arg(r_obj, "reference");
            if (s.size() != r.size())
              fail_argument("reference", "the same length as sensing", r.size());
            std::vector<SeashellReading> out;
            {
              py::gil_scoped_release release;
              e.push(s.data(), r.data(), static_cast<std::size_t>(s.size()), out);
            }
            return make_readings(out);
          },
          py::arg("sensing"), py::arg("reference"))
      .def(
          "push_interleaved",
          [](SeashellEstimator& e, const py::handle& f_obj, std::size_t n_channels,
             std::size_t sensing_channel, std::size_t reference_channel) {
            DoubleArray f = as_double_array(f_obj, "frames");
            if (f.ndim() == 2 && static_cast<std::size_t>(f.shape(1)) != n_channels)
              fail_argument("n_channels", "the number of columns of frames", n_channels);
            if (f.ndim() != 1 && f.ndim() != 2)
              throw std::invalid_argument("frames must be 1-D interleaved or 2-D (frames, channels), got shape " + shape_of(f));
            if (n_channels == 0) fail_argument("n_channels", ">= 1", n_channels);
            if (static_cast<std::size_t>(f.size()) % n_channels != 0)
              fail_argument("frames", "a whole number of frames of n_channels samples", f.size());
            std::vector<SeashellReading> out;
            {
              py::gil_scoped_release release;
              e.push_interleaved(f.data(), static_cast<std::size_t>(f.size()) / n_channels,
                                 n_channels, sensing_channel, reference_channel, out);
            }
            return make_readings(out);
          },
          py::arg("frames"), py::arg("n_channels"), py::arg("sensing_channel"),
          py::arg("reference_channel"))
      .def(
          "process",
          [](SeashellEstimator& e, const py::handle& s_obj, const py::handle& r_obj,
             double start_time, bool return_spectra) {
            DoubleArray s = channel_arg(s_obj, "sensing"), r = channel_arg(r_obj, "reference");
            if (s.size() != r.size())
              fail_argument("reference", "the same length as sensing", r.size());
            pretouch::require_finite("start_time", start_time);
            const SeashellConfig& c = e.config();
            const std::size_t n = c.samples_per_reading;
            if (static_cast<std::size_t>(s.size()) < n) {
              const std::string rule = "at least samples_per_reading = " + std::to_string(n) +
                                       " samples long for one reading";
              fail_argument("sensing", rule.c_str(), s.size());
            }
            const std::size_t count = static_cast<std::size_t>(s.size()) / n;
            const auto bins = static_cast<py::ssize_t>(e.n_frequencies());
            const auto rows = static_cast<py::ssize_t>(return_spectra ? count : 0);
            py::array_t<double> ref({rows, bins}), sen({rows, bins}), sub({rows, bins}),
                smo({rows, bins});
            std::vector<SeashellReading> out;
            out.reserve(count);
            double *pr = ref.mutable_data(), *ps = sen.mutable_data(), *pb = sub.mutable_data(),
                   *pm = smo.mutable_data();
            {
              py::gil_scoped_release release;
              // Held across the loop: each block's spectra are copied out after it.
              pretouch::BusyGuard guard(e.busy_flag(), "SeashellEstimator");
              for (std::size_t i = 0; i < count; ++i) {
                const double t = start_time + static_cast<double>((i + 1) * n) / c.sample_rate;
                out.push_back(e.process_block(s.data() + i * n, r.data() + i * n, t));
                if (return_spectra) {
                  const SeashellSpectra& sp = e.last_spectra();
                  const std::size_t o = i * static_cast<std::size_t>(bins);
                  std::copy(sp.reference.begin(), sp.reference.end(), pr + o);
                  std::copy(sp.sensing.begin(), sp.sensing.end(), ps + o);
                  std::copy(sp.subtracted.begin(), sp.subtracted.end(), pb + o);
                  std::copy(sp.smoothed.begin(), sp.smoothed.end(), pm + o);
                }
              }
            }
            Readings result = make_readings(out);
            if (return_spectra) {
              result.spectra["frequencies"] = to_array(e.frequencies());
              result.spectra["reference_psd"] = ref;
              result.spectra["sensing_psd"] = sen;
              result.spectra["subtracted"] = sub;
              result.spectra["smoothed"] = smo;
            }
            return result;
          },
          py::arg("sensing"), py::arg("reference"), py::arg("start_time") = 0.0,
          py::arg("return_spectra") = false)
      .def("last_spectra", [](const SeashellEstimator& e) { return e.last_spectra(); });

  py::class_<SeashellSpectra>(m, "SeashellSpectra",
                              "The four stages of Fig. 3.7 for one reading, each (n_freq,).")
      .def_property_readonly("reference_psd", [](const SeashellSpectra& s) { return to_array(s.reference); },
                             "(a) Welch PSD of the reference channel [unit^2/Hz]")
      .def_property_readonly("sensing_psd", [](const SeashellSpectra& s) { return to_array(s.sensing); },
                             "(b) Welch PSD of the sensing channel [unit^2/Hz]")
      .def_property_readonly("subtracted", [](const SeashellSpectra& s) { return to_array(s.subtracted); },
                             "(c) after spectral subtraction [dB or unit^2/Hz]")
      .def_property_readonly("smoothed", [](const SeashellSpectra& s) { return to_array(s.smoothed); },
                             "(d) after the moving average");

  py::class_<Readings>(m, "Readings", R"doc(Readings of the seashell pipeline, one per block of N samples.

Attributes: time [s] (block ends), frequency [Hz], snr [dB] (eq. 3.15 of the smoothed
subtracted spectrum), peak_value [dB, or power for linear subtraction], peak_bin [bins],
each an ndarray of shape (n,); spectra, with return_spectra, a dict of "frequencies"
(n_freq,) and the four stages of Fig. 3.7, "reference_psd", "sensing_psd", "subtracted",
"smoothed", each (n, n_freq), else empty.)doc")
      .def_readonly("time", &Readings::time)
      .def_readonly("frequency", &Readings::frequency)
      .def_readonly("snr", &Readings::snr)
      .def_readonly("peak_value", &Readings::peak_value)
      .def_readonly("peak_bin", &Readings::peak_bin)
      .def_readonly("spectra", &Readings::spectra)
      .def("__len__", [](const Readings& r) { return r.time.size(); })
      .def("__repr__", [](const Readings& r) { return "Readings(n=" + std::to_string(r.time.size()) + ")"; })
      .def_static(
          "concatenate",
          [](const std::vector<const Readings*>& parts) {
            auto column = [&](py::array_t<double> Readings::*field) {
              std::vector<const py::array_t<double>*> cols;
              for (const Readings* p : parts) cols.push_back(&(p->*field));
              return join(cols);
            };
            return Readings{column(&Readings::time), column(&Readings::frequency), column(&Readings::snr),
                            column(&Readings::peak_value), column(&Readings::peak_bin), py::dict()};
          },
          py::arg("parts"), "Joins readings in order (spectra are dropped).");
}
