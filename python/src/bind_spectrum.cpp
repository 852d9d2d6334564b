// Spectra (spectrum.hpp): amplitude spectrum with its dominant peak, Welch PSD, spectrogram, windows.
#include "common.hpp"

#include <limits>

#include "scanbound/error.hpp"
#include "scanbound/spectrum.hpp"

namespace scanbound::python {

namespace {
template <class R, std::vector<double> R::*member>
py::array_t<double> view(py::object self) {
  return member_array(self.cast<const R&>().*member, self);
}
}  // namespace

void bind_spectrum(py::module_& m) {
  py::enum_<Window>(m, "Window", "Spectral windows; functions also take the name ('hann', 'flat-top', 'rectangular').")
      .value("rectangular", Window::rectangular)
      .value("hann", Window::hann)
      .value("flat_top", Window::flat_top);
  m.def("parse_window", &parse_window, py::arg("name"));
  m.def("window_samples", [](py::object w, std::size_t n) { return to_array(window_samples(to_window(w), n)); },
        py::arg("window"), py::arg("n"), "The periodic window's n samples.");
  m.def("coherent_gain", [](py::object w) { return coherent_gain(to_window(w)); }, py::arg("window"));
  m.def("equivalent_noise_bandwidth_bins", [](py::object w) { return equivalent_noise_bandwidth_bins(to_window(w)); },
        py::arg("window"));

  py::class_<SpectralPeak>(m, "SpectralPeak", "Unpacks as `frequency_hz, amplitude = peak`.")
      .def_readonly("frequency_hz", &SpectralPeak::frequency_hz, "[Hz]")
      .def_readonly("amplitude", &SpectralPeak::amplitude, "[signal unit]")
      .def_readonly("bin", &SpectralPeak::bin)
      .def_readonly("bin_offset", &SpectralPeak::bin_offset, "[bins]")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"frequency_hz", "amplitude"}); })
      .def("__repr__", [](const SpectralPeak& p) {
        return "<scanbound.SpectralPeak " + format_value(p.frequency_hz) + " Hz, " + format_value(p.amplitude) + ">";
      });

  py::class_<AmplitudeSpectrum>(m, "AmplitudeSpectrum", "Unpacks as `frequency_hz, amplitude = spectrum`.")
      .def_property_readonly("frequency_hz", &view<AmplitudeSpectrum, &AmplitudeSpectrum::frequency_hz>, "[Hz]")
      .def_property_readonly("amplitude", &view<AmplitudeSpectrum, &AmplitudeSpectrum::amplitude>, "[signal unit]")
      .def_readonly("bin_spacing_hz", &AmplitudeSpectrum::bin_spacing_hz, "[Hz]")
      .def_readonly("frequency_resolution_hz", &AmplitudeSpectrum::frequency_resolution_hz, "[Hz]")
      .def_readonly("sample_rate_hz", &AmplitudeSpectrum::sample_rate_hz, "[Hz]")
      .def_readonly("samples", &AmplitudeSpectrum::samples)
      .def_readonly("fft_length", &AmplitudeSpectrum::fft_length)
      .def_readonly("window", &AmplitudeSpectrum::window)
      .def_readonly("dominant", &AmplitudeSpectrum::dominant)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"frequency_hz", "amplitude"}); });
  m.def(
      "amplitude_spectrum",
      [](const InArray& x, double time_step_s, py::object window, double zero_padding, bool remove_mean,
         double min_frequency_hz, double max_frequency_hz) {
        const auto xs = as_span(x, "x");
        SpectrumOptions opt;
        opt.window = to_window(window);
        opt.zero_padding = zero_padding;
        opt.remove_mean = remove_mean;
        opt.min_frequency_hz = min_frequency_hz;
        opt.max_frequency_hz = max_frequency_hz;
        py::gil_scoped_release nogil;
        return amplitude_spectrum(xs, time_step_s, opt);
      },
      py::arg("x"), py::arg("time_step_s"), py::kw_only(), py::arg("window") = "hann", py::arg("zero_padding") = 1.0,
      py::arg("remove_mean") = true, py::arg("min_frequency_hz") = 0.0,
      py::arg("max_frequency_hz") = std::numeric_limits<double>::infinity(),
      "One-sided amplitude spectrum of x sampled at time_step_s [s] (SpectrumOptions' fields as keywords); x is\n"
      "read in place when C-contiguous float64, else converted once. The GIL is released.\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> t = np.arange(4096) * 1e-3\n"
      ">>> s = scanbound.amplitude_spectrum(2e-6 * np.sin(2 * np.pi * 37.3 * t), 1e-3)\n"
      ">>> f, a = s.dominant\n"
      ">>> round(f, 6), round(a * 1e6, 6)\n"
      "(37.3, 2.0)\n");
  m.def("interpolate_peak", &interpolate_peak, py::arg("spectrum"), py::arg("bin"));
  m.def("spectral_peaks", &spectral_peaks, py::arg("spectrum"), py::arg("max_count"), py::arg("threshold") = 1e-3,
        py::arg("min_separation_bins") = 3.0, "Up to max_count local maxima, largest first.");

  py::class_<PowerSpectralDensity>(m, "PowerSpectralDensity", "Unpacks as `frequency_hz, psd = result`.")
      .def_property_readonly("frequency_hz", &view<PowerSpectralDensity, &PowerSpectralDensity::frequency_hz>, "[Hz]")
      .def_property_readonly("psd", &view<PowerSpectralDensity, &PowerSpectralDensity::psd>, "[signal unit^2/Hz]")
      .def_readonly("bin_spacing_hz", &PowerSpectralDensity::bin_spacing_hz, "[Hz]")
      .def_readonly("segments", &PowerSpectralDensity::segments)
      .def_readonly("segment_length", &PowerSpectralDensity::segment_length)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"frequency_hz", "psd"}); });
  m.def(
      "welch_psd",
      [](const InArray& x, double time_step_s, py::object window, std::optional<std::size_t> segment_length,
         double overlap, bool remove_mean) {
        const auto xs = as_span(x, "x");
        WelchOptions opt;
        opt.window = to_window(window);
        opt.segment_length = segment_length;
        opt.overlap = overlap;
        opt.remove_mean = remove_mean;
        py::gil_scoped_release nogil;
        return welch_psd(xs, time_step_s, opt);
      },
      py::arg("x"), py::arg("time_step_s"), py::kw_only(), py::arg("window") = "hann",
      py::arg("segment_length") = py::none(), py::arg("overlap") = 0.5, py::arg("remove_mean") = true,
      "Welch power spectral density (WelchOptions' fields as keywords). The GIL is released.");

  py::class_<Spectrogram>(m, "Spectrogram",
                          "amplitude has shape (frames, bins), a view of the result's storage. Unpacks as\n"
                          "`time_s, frequency_hz, amplitude = result`.")
      .def_property_readonly("time_s", &view<Spectrogram, &Spectrogram::time_s>, "frame centres [s]")
      .def_property_readonly("frequency_hz", &view<Spectrogram, &Spectrogram::frequency_hz>, "[Hz]")
      .def_property_readonly("amplitude",
                             [](py::object self) {
                               const auto& s = self.cast<const Spectrogram&>();
                               const auto b = static_cast<py::ssize_t>(s.bins);
                               return py::array_t<double>({static_cast<py::ssize_t>(s.frames), b},
                                                          {b * static_cast<py::ssize_t>(sizeof(double)),
                                                           static_cast<py::ssize_t>(sizeof(double))},
                                                          s.amplitude.data(), self);
                             })
      .def_readonly("frames", &Spectrogram::frames)
      .def_readonly("bins", &Spectrogram::bins)
      .def_readonly("segment_duration_s", &Spectrogram::segment_duration_s, "[s]")
      .def_readonly("hop_s", &Spectrogram::hop_s, "[s]")
      .def_readonly("frequency_resolution_hz", &Spectrogram::frequency_resolution_hz, "[Hz]")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"time_s", "frequency_hz", "amplitude"}); });
  m.def(
      "spectrogram",
      [](const InArray& x, double time_step_s, double start_time_s, py::object window, std::size_t segment_length,
         double overlap, double zero_padding, bool remove_mean) {
        const auto xs = as_span(x, "x");
        StftOptions opt;
        opt.window = to_window(window);
        opt.segment_length = segment_length;
        opt.overlap = overlap;
        opt.zero_padding = zero_padding;
        opt.remove_mean = remove_mean;
        py::gil_scoped_release nogil;
        return spectrogram(xs, time_step_s, start_time_s, opt);
      },
      py::arg("x"), py::arg("time_step_s"), py::arg("start_time_s") = 0.0, py::kw_only(), py::arg("window") = "hann",
      py::arg("segment_length") = StftOptions{}.segment_length, py::arg("overlap") = 0.5, py::arg("zero_padding") = 1.0,
      py::arg("remove_mean") = true, "Short-time Fourier transform (StftOptions' fields as keywords).");
}

}  // namespace scanbound::python
