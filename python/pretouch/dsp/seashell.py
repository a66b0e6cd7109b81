"""The seashell sensor's reading pipeline (thesis 3.3.5): two channels in, readings out.

Every ``samples_per_reading`` samples of the sensing and reference channels give one
reading: Welch PSD of each channel -> power spectral subtraction -> moving average ->
band-limited peak -> sub-bin refinement -> (time, frequency, SNR).

Presets
-------
``SeashellConfig()`` follows the thesis text (44.1 kHz, N = 2048, 1024-point Hann
segments with 70 % overlap, 6-12 kHz band). ``SeashellConfig.preset("deployed_usb")`` and
``SeashellConfig.preset("deployed_pr2")`` reproduce the authors' deployed nodes' arithmetic
reading for reading (docs/reference.md section 1), each of their quirks a named flag, so
the two can be compared. Every default and preset is defined once, in the C++
``pretouch::dsp::SeashellConfig``; this module reads them from the binding.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import _checks
from .._core import dsp as _dsp

#: Peak refinement estimators, see :func:`refine_peak`.
ESTIMATORS = ("none", "jacobsen", "grandke", "log_parabolic")


#: The C++ default-built config: the one home of every default below.
_DEFAULT = _dsp.SeashellConfig()


@dataclass(frozen=True)
class SeashellConfig:
    """Parameters of the seashell reading pipeline.

    Every default is read from the C++ ``SeashellConfig`` (the thesis's text).

    Parameters
    ----------
    sample_rate : float
        Samples per second per channel [Hz] (thesis 3.3.3: 44,100).
    samples_per_reading : int
        N, samples per channel per reading (thesis: 2048, so F = 21.5 readings/s).
    nperseg : int
        Welch segment length [samples] (the thesis's NFFT = 1024).
    noverlap : int, optional
        Overlap [samples]; ``int(0.7 * nperseg)`` when omitted (716). The thesis writes
        "0.7 x N"; with N = 2048 that exceeds the segment, so the overlap is taken as 70 %
        of the segment, as in the deployed code.
    nfft : int, optional
        FFT length >= nperseg; nperseg when omitted.
    window : str
        Segment taper ("hann", "hamming", "blackman", "boxcar").
    detrend : str
        "constant" (mean removal, as deployed), "linear" or "none".
    subtraction : str
        "decibel": 10 log10 P_s - 10 log10 P_r as the deployed code; "linear": P_s - P_r.
    smoothing_width : int
        Moving-average width across bins, odd (the thesis does not state it; the deployed
        USB code used 51 bins = 2.2 kHz, the PR2 code 61).
    band : tuple of float
        Peak search band (low, high) [Hz]; high <= sample_rate / 2.
    estimator : str
        Sub-bin refinement, one of :data:`ESTIMATORS`. "log_parabolic" by default: it
        measured best on the broad, smoothed resonance peaks this pipeline sees
        (``python -m pretouch.analysis.peak_bias``); "jacobsen" is the thesis's eq. (3.20).
    jacobsen_k : float
        K of eq. (3.20), 1.36 for Hann.
    symmetric_window : bool
        Taper with the symmetric window (``numpy.hanning``, as the deployed nodes'
        ``matplotlib.mlab.window_hanning``) instead of scipy's periodic one.
    integer_bin_width : bool
        Express readings in bins of ``floor(sample_rate / nfft)`` Hz, as the PR2 node's
        Python 2 integer division (34 Hz instead of 34.90 Hz at 35,738 Hz).
    truncated_band_bins : bool
        Search bins ``int(low / df)`` to ``int(high / df) - 1`` (the nodes' slice)
        instead of the bins whose frequency lies in the band.
    jacobsen_centre_bug : bool
        Jacobsen refinement with the nodes' slip, the centre magnitude ``sqrt(10**dB)``
        instead of ``sqrt(10**(dB / 10))``: in effect no refinement. Needs
        ``estimator="jacobsen"`` and decibel subtraction.
    """

    sample_rate: float = _DEFAULT.sample_rate
    samples_per_reading: int = _DEFAULT.samples_per_reading
    nperseg: int = _DEFAULT.nperseg
    noverlap: int | None = None
    nfft: int | None = None
    window: str = _DEFAULT.window
    detrend: str = _DEFAULT.detrend
    subtraction: str = _DEFAULT.subtraction
    smoothing_width: int = _DEFAULT.smoothing_width
    band: tuple = (_DEFAULT.band_low, _DEFAULT.band_high)
    estimator: str = _DEFAULT.estimator
    jacobsen_k: float = _DEFAULT.jacobsen_k
    symmetric_window: bool = _DEFAULT.symmetric_window
    integer_bin_width: bool = _DEFAULT.integer_bin_width
    truncated_band_bins: bool = _DEFAULT.truncated_band_bins
    jacobsen_centre_bug: bool = _DEFAULT.jacobsen_centre_bug

    def __post_init__(self) -> None:
        self._native()  # validates every field, naming the first bad one

    @property
    def reading_rate(self) -> float:
        """Readings per second F = sample_rate / samples_per_reading [Hz] (eq. 3.22)."""
        return self.sample_rate / self.samples_per_reading

    @property
    def reading_bin_width(self) -> float:
        """Bin width the readings are expressed in [Hz] (``floor`` with integer_bin_width)."""
        return self._native().reading_bin_width

    @property
    def band_bins(self) -> tuple:
        """First and last (inclusive) bins of the peak search band."""
        return tuple(self._native().band_bins)

    @staticmethod
    def preset_names() -> tuple:
        """Names :meth:`preset` accepts."""
        return tuple(_dsp.seashell_preset_names())

    @classmethod
    def preset(cls, name: str) -> "SeashellConfig":
        """Named parameter sets: "thesis", "deployed_usb", "deployed_pr2".

        "deployed_usb" is the authors' USB audio node: 44,100 Hz, 2,200-frame blocks,
        noverlap 717 (their float 716.8, truncated in slicing), 51-bin smoothing.
        "deployed_pr2" is the PR2 gripper node: 35,738 Hz per channel (PicoBlaze timer B
        at 28 us), 6 x 254 = 1,524 samples per reading, 61-bin smoothing, bin width
        35738 // 1024 = 34 Hz. Both: symmetric Hann, mean detrend, dB subtraction,
        6-12 kHz searched as ``Pxx[int(6000 / df):int(12000 / df)]``, and Jacobsen with
        the centre-bin slip. The presets are defined in C++ (``seashell_preset``).

        Raises
        ------
        ValueError
            An unknown name.
        """
        if not isinstance(name, str):
            raise ValueError(f"name must be one of {list(cls.preset_names())}, got {name!r}")
        return cls._from_native(_dsp.seashell_preset(name))

    @classmethod
    def _from_native(cls, c: "_dsp.SeashellConfig") -> "SeashellConfig":
        # noverlap and nfft stay None where they equal what None means, so that
        # preset("thesis") == SeashellConfig().
        noverlap = None if c.noverlap == _dsp.default_noverlap(c.nperseg) else c.noverlap
        nfft = None if c.nfft == c.nperseg else c.nfft
        return cls(sample_rate=c.sample_rate, samples_per_reading=c.samples_per_reading,
                   nperseg=c.nperseg, noverlap=noverlap, nfft=nfft, window=c.window,
                   detrend=c.detrend, subtraction=c.subtraction,
                   smoothing_width=c.smoothing_width, band=(c.band_low, c.band_high),
                   estimator=c.estimator, jacobsen_k=c.jacobsen_k,
                   symmetric_window=c.symmetric_window, integer_bin_width=c.integer_bin_width,
                   truncated_band_bins=c.truncated_band_bins,
                   jacobsen_centre_bug=c.jacobsen_centre_bug)

    def replace(self, **changes) -> "SeashellConfig":
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)

    def _native(self) -> "_dsp.SeashellConfig":
        c = _dsp.SeashellConfig()
        c.sample_rate = _checks.positive_float("sample_rate", self.sample_rate)
        c.samples_per_reading = _checks.positive_int("samples_per_reading", self.samples_per_reading)
        c.nperseg = _checks.positive_int("nperseg", self.nperseg)
        c.noverlap = (_dsp.default_noverlap(c.nperseg) if self.noverlap is None
                      else _checks.positive_int("noverlap", self.noverlap, minimum=0))
        c.nfft = c.nperseg if self.nfft is None else _checks.positive_int("nfft", self.nfft)
        c.window = self.window
        c.detrend = self.detrend
        c.subtraction = self.subtraction
        c.smoothing_width = _checks.positive_int("smoothing_width", self.smoothing_width)
        try:
            low, high = self.band
        except (TypeError, ValueError):
            raise ValueError(f"band must be a pair (low, high) in Hz, got {self.band!r}") from None
        c.band_low = _checks.non_negative_float("band_low", low)
        c.band_high = _checks.positive_float("band_high", high)
        c.estimator = self.estimator
        c.jacobsen_k = _checks.positive_float("jacobsen_k", self.jacobsen_k)
        for flag in ("symmetric_window", "integer_bin_width", "truncated_band_bins",
                     "jacobsen_centre_bug"):
            value = getattr(self, flag)
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{flag} must be True or False, got {value!r}")
            setattr(c, flag, bool(value))
        c.validate()
        return c


#: Readings of the seashell pipeline (a bound C++ result class): ``time`` [s] (block ends),
#: ``frequency`` [Hz], ``snr`` [dB], ``peak_value`` [dB] (power for linear subtraction) and
#: ``peak_bin`` [bins], each shape (n,); ``spectra``, with ``return_spectra``, a dict of
#: ``"frequencies"`` (n_freq,) and the four stages of Fig. 3.7, ``"reference_psd"``,
#: ``"sensing_psd"``, ``"subtracted"``, ``"smoothed"``, each (n, n_freq). ``len()`` is n;
#: ``Readings.concatenate(parts)`` joins readings in order.
Readings = _dsp.Readings


class SeashellEstimator:
    """Streaming seashell estimator: feed samples in chunks of any size.

    FFTW plans and buffers are made once, at construction; processing allocates only the
    returned arrays. One estimator per thread (the GIL is released while it computes, so
    several estimators in several threads run in parallel).

    Parameters
    ----------
    config : SeashellConfig, optional
        Pipeline parameters (the thesis's by default).
    start_time : float
        Time of the first sample [s].

    Examples
    --------
    >>> import numpy as np
    >>> from pretouch.dsp import SeashellEstimator
    >>> est = SeashellEstimator()
    >>> rng = np.random.default_rng(1)
    >>> r = est.push(rng.standard_normal(5000), rng.standard_normal(5000))
    >>> len(r), est.pending  # two readings of 2048 samples, 904 samples waiting
    (2, 904)
    """

    def __init__(self, config: SeashellConfig | None = None, start_time: float = 0.0) -> None:
        self.config = SeashellConfig() if config is None else config
        if not isinstance(self.config, SeashellConfig):
            raise ValueError(f"config must be a SeashellConfig, got {type(config).__name__}")
        self._native = _dsp.SeashellEstimator(self.config._native(), float(start_time))

    @property
    def frequencies(self) -> np.ndarray:
        """Bin frequencies of the spectra [Hz], shape (nfft // 2 + 1,)."""
        return self._native.frequencies

    @property
    def pending(self) -> int:
        """Samples per channel waiting for the next reading."""
        return self._native.pending

    @property
    def samples_seen(self) -> int:
        """Samples per channel consumed since construction or :meth:`reset`."""
        return self._native.samples_seen

    def reset(self, start_time: float = 0.0) -> None:
        """Drops pending samples and restarts the clock at ``start_time`` [s]."""
        self._native.reset(float(start_time))

    def push(self, sensing, reference) -> Readings:
        """Feeds equal-length 1-D chunks of both channels; returns the completed readings.

        Raises
        ------
        ValueError
            Non-finite samples, non-real dtypes, wrong shapes or unequal lengths; the
            estimator's state is unchanged.
        """
        return self._native.push(sensing, reference)

    def push_interleaved(self, frames, n_channels: int = 2, sensing_channel: int = 0,
                         reference_channel: int = 1) -> Readings:
        """Feeds an interleaved buffer: 1-D ``[s0 r0 s1 r1 ...]`` or 2-D (frames, channels).

        Parameters
        ----------
        frames : array_like
            Interleaved samples, as the PR2 EtherCAT buffer or a multi-channel WAV.
        n_channels : int
            Samples per frame.
        sensing_channel, reference_channel : int
            Which channel of each frame is which.
        """
        return self._native.push_interleaved(
            frames, _checks.positive_int("n_channels", n_channels),
            _checks.positive_int("sensing_channel", sensing_channel, minimum=0),
            _checks.positive_int("reference_channel", reference_channel, minimum=0))

    def last_spectra(self) -> "_dsp.SeashellSpectra":
        """The four spectra of the latest reading (Fig. 3.7): ``reference_psd``,
        ``sensing_psd``, ``subtracted``, ``smoothed``, each (n_freq,) at
        :attr:`frequencies`."""
        return self._native.last_spectra()


def process(sensing, reference, config: SeashellConfig | None = None, start_time: float = 0.0,
            return_spectra: bool = False) -> Readings:
    """Readings from two whole channels (a trailing partial block is ignored).

    Parameters
    ----------
    sensing, reference : array_like, shape (n,)
        The two channels' samples (any unit; the ADC's counts work).
    config : SeashellConfig, optional
    start_time : float
        Time of the first sample [s].
    return_spectra : bool
        Also return the four spectra of every reading (Fig. 3.7) in ``Readings.spectra``.

    Returns
    -------
    Readings

    Raises
    ------
    ValueError
        Channels shorter than one reading, of unequal length, non-finite or non-real.
    """
    est = SeashellEstimator(config)
    return est._native.process(sensing, reference, float(start_time), bool(return_spectra))


def process_wav(path, config: SeashellConfig | None = None, sensing_channel: int = 0,
                reference_channel: int = 1, return_spectra: bool = False) -> Readings:
    """Readings from a two-channel (or wider) WAV file.

    The file's sample rate replaces ``config.sample_rate``.

    Raises
    ------
    ValueError
        The file is not a WAV file, has fewer channels than the indices need, or is too
        short for one reading.
    """
    from ..io.wav import read_wav

    rate, data = read_wav(path)
    if data.ndim == 1 or data.shape[1] < 2:
        raise ValueError(f"path must be a WAV file with at least 2 channels, got {path!s} with 1")
    for name, index in (("sensing_channel", sensing_channel), ("reference_channel", reference_channel)):
        if not 0 <= index < data.shape[1]:
            raise ValueError(f"{name} must be in [0, {data.shape[1]}), got {index}")
    if sensing_channel == reference_channel:
        # A channel subtracted from itself reads the band edge with SNR 0, silently.
        raise ValueError("sensing_channel must differ from reference_channel, got "
                         f"{sensing_channel} for both")
    config = (SeashellConfig() if config is None else config).replace(sample_rate=float(rate))
    if data.shape[0] < config.samples_per_reading:
        raise ValueError(f"path must hold at least {config.samples_per_reading} frames for one "
                         f"reading, got {data.shape[0]}")
    return process(data[:, sensing_channel], data[:, reference_channel], config,
                   return_spectra=return_spectra)


def subtract_spectra(sensing_psd, reference_psd, mode: str = "decibel") -> np.ndarray:
    """Power spectral subtraction: dB difference (default) or linear difference."""
    return _dsp.subtract_spectra(sensing_psd, reference_psd, mode)


def moving_average(spectrum, width: int) -> np.ndarray:
    """Centred moving average of odd ``width`` bins; shrinks to what exists at the ends."""
    return _dsp.moving_average(spectrum, _checks.positive_int("width", width))


def find_peak(spectrum, band_bins: tuple, scale: str = "decibel",
              estimator: str = _DEFAULT.estimator,
              jacobsen_k: float = _DEFAULT.jacobsen_k) -> float:
    """Refined peak position [bins] of the largest value in bins ``band_bins = (first, last)``.

    Parameters
    ----------
    spectrum : array_like, shape (n,)
    band_bins : tuple of int
        Inclusive bin range searched.
    scale : {"decibel", "power"}
        What the spectrum's values are.
    estimator : str
        One of :data:`ESTIMATORS`.
    """
    first, last = band_bins
    b, offset, _ = _dsp.find_peak(spectrum, _checks.positive_int("first", first, minimum=0),
                                  _checks.positive_int("last", last, minimum=0), scale, estimator,
                                  jacobsen_k)
    return b + offset


def refine_peak(left: float, centre: float, right: float, scale: str = "power",
                estimator: str = "jacobsen", jacobsen_k: float = _DEFAULT.jacobsen_k) -> float:
    """Sub-bin offset of a maximum from three consecutive spectrum values.

    ``"jacobsen"`` is eq. (3.20) on magnitudes; ``"grandke"`` is exact for a pure tone
    under Hann; ``"log_parabolic"`` fits a parabola to the dB values (Gaussian
    interpolation); ``"none"`` returns 0.
    """
    return _dsp.refine_peak(float(left), float(centre), float(right), scale, estimator, jacobsen_k)
