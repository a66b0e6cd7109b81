"""Ambient sound sources for the seashell simulator, as sound pressure [Pa] at the sensor.

Each source renders ``n`` samples at a sample rate, deterministically for a seed. Noise
sources are diffuse fields: the sensing and reference microphones (on different grippers,
tens of centimetres apart) see independent realizations with the same spectrum; a WAV
source is played by a loudspeaker and reaches both, with a different start (the room's
different paths) unless ``coherent``.

Levels are physical: sound pressure level [dB SPL re 20 uPa] or one-sided power spectral
density [Pa^2/Hz]. The stimulus level of thesis 3.4.3 (the average power-density increase
in dB/Hz at the microphone) is a property of the whole chain, set with
:func:`pretouch.sim.calibrate_stimulus`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import _checks
from .._core import sim as _sim

P_REF = 20e-6  #: reference sound pressure [Pa]

#: NC-30 octave-band levels [dB SPL] (ANSI S12.2 noise criterion curve; a quiet private
#: office or bedroom), band centre [Hz] -> level. The curve is continued one octave up
#: (16 kHz) at its 8 kHz slope of -1 dB/octave.
NC30_OCTAVE_BANDS = {63.0: 57.0, 125.0: 48.0, 250.0: 41.0, 500.0: 35.0, 1000.0: 31.0,
                     2000.0: 29.0, 4000.0: 28.0, 8000.0: 27.0, 16000.0: 26.0}


def _octave_psd(levels: dict, shift_db: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Knots (f [Hz], psd [Pa^2/Hz]) at the band centres of octave-band levels [dB SPL]."""
    f = np.array(sorted(levels))
    bandwidth = f * (2 ** 0.5 - 2 ** -0.5)  # octave band edges fc / sqrt 2 .. fc sqrt 2
    level = np.array([levels[k] for k in f]) + shift_db
    return f, P_REF ** 2 * 10 ** (level / 10) / bandwidth


def _render_knots(f, psd, n, fs, seed) -> np.ndarray:
    f = np.asarray(f, float)
    psd = np.asarray(psd, float)
    keep = f < fs / 2
    if not np.any(keep):
        raise ValueError(f"sample_rate must exceed twice the lowest knot frequency, got {fs}")
    f, psd = f[keep], psd[keep]
    return _sim.shaped_noise(f, psd, int(n), float(fs), int(seed))


@dataclass(frozen=True)
class Source:
    """Base class: a sound at the sensor. ``gain`` scales its pressure (linear)."""

    gain: float = 1.0

    #: True: the reference microphone hears the same waveform (a point source).
    coherent = False

    def __post_init__(self) -> None:
        # Checked at construction so a wrong positional argument (a path given as the
        # gain) fails where it is written, not at the first render.
        _checks.non_negative_float("gain", self.gain)

    def render(self, n: int, sample_rate: float, seed: int) -> np.ndarray:
        """``n`` samples of pressure [Pa] at ``sample_rate`` [Hz] for ``seed``."""
        n = _checks.positive_int("n", n, minimum=0)
        fs = _checks.positive_float("sample_rate", sample_rate)
        return self.gain * self._render(n, fs, _checks.seed("seed", seed))

    def scaled(self, gain: float) -> "Source":
        """This source with its pressure multiplied by ``gain``."""
        return replace(self, gain=self.gain * _checks.non_negative_float("gain", gain))

    def _render(self, n, fs, seed):  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class QuietRoom(Source):
    """Low-frequency-dominated room noise following a noise-criterion (NC) curve.

    Parameters
    ----------
    nc : float
        Noise criterion rating; NC-30 (default) is a quiet office, NC-45 a busy open lab,
        NC-60 a machine room. An NC-N curve is taken as NC-30 shifted by N - 30 dB (true
        of the standard curves within about 3 dB above 250 Hz).
    """

    nc: float = 30.0

    def knots(self):
        return _octave_psd(NC30_OCTAVE_BANDS, float(self.nc) - 30.0)

    def _render(self, n, fs, seed):
        return _render_knots(*self.knots(), n, fs, seed)


@dataclass(frozen=True)
class WhiteNoise(Source):
    """Broadband white noise, flat from 0 to the Nyquist frequency.

    Parameters
    ----------
    psd : float
        One-sided power spectral density [Pa^2/Hz].
    """

    psd: float = 1e-9

    def _render(self, n, fs, seed):
        sigma = math.sqrt(_checks.non_negative_float("psd", self.psd) * fs / 2)
        return sigma * _sim.normal(n, seed)


@dataclass(frozen=True)
class BandLimitedNoise(Source):
    """White noise band-limited to [low, high] (thesis 3.4.3: 6-12 kHz).

    The skirts fall 60 dB within 5 % of each edge, steeper than the thesis's real
    stimulus (:func:`pretouch.data.stimulus_path`; use :class:`WavSource` for that one).

    Parameters
    ----------
    psd : float
        One-sided PSD inside the band [Pa^2/Hz].
    low, high : float
        Band edges [Hz].
    """

    psd: float = 1e-9
    low: float = 6000.0
    high: float = 12000.0

    def _render(self, n, fs, seed):
        low = _checks.positive_float("low", self.low)
        high = _checks.positive_float("high", self.high)
        if not low < high < fs / 2:
            raise ValueError(f"high must be in (low, sample_rate / 2), got low={low}, high={high}")
        p = _checks.non_negative_float("psd", self.psd)
        edge = 0.05
        f = [low * (1 - edge), low, high, min(high * (1 + edge), fs / 2 * 0.999)]
        return _render_knots(f, [p * 1e-6, p, p, p * 1e-6], n, fs, seed)


@dataclass(frozen=True)
class SpeechBursts(Source):
    """Speech-like bursts: long-term speech spectrum noise, syllabic 4 Hz modulation.

    Parameters
    ----------
    level_db : float
        Sound pressure level while talking [dB SPL] (65: conversation at 1 m).
    mean_on, mean_off : float
        Mean talk and pause durations [s] (exponential).
    """

    level_db: float = 65.0
    mean_on: float = 1.5
    mean_off: float = 1.0

    # Long-term average speech spectrum shape (Byrne et al. 1994), octave bands [dB rel].
    _SHAPE = {125.0: -4.0, 250.0: 0.0, 500.0: -1.0, 1000.0: -7.0, 2000.0: -13.0,
              4000.0: -17.0, 8000.0: -22.0, 16000.0: -30.0}

    def _render(self, n, fs, seed):
        f, psd = _octave_psd(self._SHAPE)
        x = _render_knots(f, psd, n, fs, _sim.derive_seed(seed, 1))
        env = _sim.burst_envelope(n, fs, self.mean_on, self.mean_off, 0.05, _sim.derive_seed(seed, 2))
        phase = 2 * np.pi * (_sim.derive_seed(seed, 3) % 1000) / 1000
        syllables = 0.55 + 0.45 * np.sin(2 * np.pi * 4.0 * np.arange(n) / fs + phase)
        y = x * env * syllables
        return _scale_to_spl(y, env, self.level_db)


@dataclass(frozen=True)
class MachineBursts(Source):
    """Machine-like noise: a motor's harmonic series plus broadband, switching on and off.

    Parameters
    ----------
    level_db : float
        Level while running [dB SPL].
    fundamental : float
        Rotation/line harmonic fundamental [Hz].
    harmonics : int
        Number of harmonics (amplitude 1/k).
    mean_on, mean_off : float
        Mean running and idle durations [s].
    broadband : float
        RMS of the broadband part relative to the harmonics' (0: a pure hum).
    """

    level_db: float = 70.0
    fundamental: float = 120.0
    harmonics: int = 40
    mean_on: float = 3.0
    mean_off: float = 2.0
    broadband: float = 0.7

    def _render(self, n, fs, seed):
        t = np.arange(n) / fs
        rng_phase = _sim.normal(self.harmonics, _sim.derive_seed(seed, 4))
        tones = np.zeros(n)
        for k in range(1, int(self.harmonics) + 1):
            fk = k * self.fundamental
            if fk < fs / 2:
                tones += np.sin(2 * np.pi * fk * t + rng_phase[k - 1]) / k
        f, psd = _octave_psd({125.0: 0.0, 500.0: -3.0, 2000.0: -8.0, 8000.0: -14.0, 16000.0: -20.0})
        broad = _render_knots(f, psd, n, fs, _sim.derive_seed(seed, 5))
        broad *= np.std(tones) / max(np.std(broad), 1e-30) * float(self.broadband)
        env = _sim.burst_envelope(n, fs, self.mean_on, self.mean_off, 0.2, _sim.derive_seed(seed, 6))
        return _scale_to_spl((tones + broad) * env, env, self.level_db)


def _scale_to_spl(y, env, level_db):
    on = env > 0.5
    rms = np.sqrt(np.mean(y[on] ** 2)) if np.any(on) else 0.0
    target = P_REF * 10 ** (level_db / 20)
    return y * (target / rms) if rms > 0 else y


@dataclass(frozen=True)
class WavSource(Source):
    """Any sound file or array played into the room (looped to the needed length).

    Parameters
    ----------
    samples : ndarray, shape (n,)
        The waveform (any unit; ``gain`` converts it to pascals at the sensor). Multi-channel
        files are mixed to mono.
    rate : float
        Its sample rate [Hz]; resampled (FFT, band-limited) when it differs from the
        simulation's.
    coherent : bool
        True: both microphones hear the same waveform. False (default): the reference
        side starts at another point of the file, as uncorrelated room paths would give.
    """

    samples: np.ndarray = field(default=None, repr=False)
    rate: float = 44100.0
    coherent: bool = False

    @classmethod
    def from_file(cls, path, gain: float = 1.0, coherent: bool = False) -> "WavSource":
        """Loads a WAV file (see :func:`pretouch.io.read_wav`)."""
        from ..io.wav import read_wav

        rate, data = read_wav(path)
        return cls(gain=gain, samples=np.ascontiguousarray(data.mean(axis=1)), rate=float(rate),
                   coherent=coherent)

    def _render(self, n, fs, seed):
        x = _checks.real_array("samples", self.samples, ndim=1)
        if abs(self.rate - fs) > 1e-9:
            m = max(1, int(round(x.size * fs / self.rate)))
            x = np.fft.irfft(np.fft.rfft(x), m) * (m / x.size)
        # A start drawn from the seed; a coherent source starts at 0 on both sides.
        start = 0 if self.coherent else int(_sim.derive_seed(seed, 7) % x.size)
        reps = -(-(start + n) // x.size)
        return np.tile(x, reps)[start:start + n].copy()


def render_pair(source: Source, n: int, sample_rate: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The source as heard by the sensing and by the reference microphone [Pa]."""
    seed = _checks.seed("seed", seed)
    s = source.render(n, sample_rate, _sim.derive_seed(seed, 11))
    if source.coherent:
        return s, s
    return s, source.render(n, sample_rate, _sim.derive_seed(seed, 12))
