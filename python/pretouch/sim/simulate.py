"""Run the seashell signal chain: ambient sources -> two ADC channels -> readings."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .. import _checks
from .._core import sim as _sim
from ..dsp import SeashellConfig, process, welch
from .sensor import SensorModel
from .sources import Source, render_pair


@dataclass(frozen=True)
class Recording:
    """Two simulated ADC channels.

    Attributes
    ----------
    sensing, reference : ndarray, shape (n,)
        ADC codes (0 .. 2^bits - 1) of the sensing (with cavity) and reference channels.
    sample_rate : float
        [Hz]
    distance : ndarray
        The object distance used [m], shape () or (n,).
    """

    sensing: np.ndarray
    reference: np.ndarray
    sample_rate: float
    distance: np.ndarray

    @property
    def duration(self) -> float:
        """Length [s]."""
        return self.sensing.size / self.sample_rate

    def readings(self, config: SeashellConfig | None = None, return_spectra: bool = False):
        """The DSP's readings of this recording (:func:`pretouch.dsp.process`); the
        recording's sample rate replaces ``config.sample_rate``."""
        config = (SeashellConfig() if config is None else config).replace(sample_rate=self.sample_rate)
        return process(self.sensing, self.reference, config, return_spectra=return_spectra)


def _sources(sources) -> list:
    if isinstance(sources, Source):
        sources = [sources]
    sources = list(sources)
    for i, s in enumerate(sources):
        if not isinstance(s, Source):
            raise ValueError(f"sources[{i}] must be a pretouch.sim Source, got {type(s).__name__}")
    return sources


def render_ambient(sources: Sequence[Source], n: int, sample_rate: float, seed: int):
    """Sum of the sources' pressure at the sensing and reference microphones [Pa].

    Each source draws from its own seed stream, so adding a source never changes the
    others' waveforms (common random numbers across experimental conditions).
    """
    n = _checks.positive_int("n", n, minimum=0)
    s_total, r_total = np.zeros(n), np.zeros(n)
    for i, src in enumerate(_sources(sources)):
        s, r = render_pair(src, n, sample_rate, _sim.derive_seed(_checks.seed("seed", seed), 1000 + i))
        s_total += s
        r_total += r
    return s_total, r_total


def _samples(duration, n, fs) -> int:
    if (duration is None) == (n is None):
        raise ValueError("duration or n must be given (one of them)")
    if n is not None:
        return _checks.positive_int("n", n)
    return max(1, int(round(_checks.positive_float("duration", duration) * fs)))


def simulate(sources, distance, duration: float | None = None, n: int | None = None,
             sensor: SensorModel | None = None, seed: int = 0) -> Recording:
    """Simulate both channels of the sensor.

    Parameters
    ----------
    sources : Source or sequence of Source
        The ambient sound (room noise, stimulus, bursts, WAV files).
    distance : float or array_like, shape (n,)
        Object distance [m]: a constant, one value per sample (probing motions), or
        ``inf`` for no object.
    duration : float, optional
        Length [s] (or give ``n`` samples).
    n : int, optional
    sensor : SensorModel, optional
    seed : int
        Same seed, same samples.

    Returns
    -------
    Recording

    Examples
    --------
    >>> from pretouch.sim import QuietRoom, BandLimitedNoise, simulate
    >>> rec = simulate([QuietRoom(), BandLimitedNoise(psd=1e-9)], 3e-3, duration=0.5, seed=1)
    >>> rec.sensing.shape
    (22050,)
    """
    sensor = SensorModel() if sensor is None else sensor
    if not isinstance(sensor, SensorModel):
        raise ValueError(f"sensor must be a SensorModel, got {type(sensor).__name__}")
    fs = sensor.sample_rate
    count = _samples(duration, n, fs)
    raw = np.asarray(distance)
    if raw.dtype.kind not in "fiub":
        # float() of a complex would drop the imaginary part (numpy only warns).
        raise ValueError(f"distance must be real [m], got dtype {raw.dtype}")
    d = raw.astype(float)
    if d.ndim > 1 or (d.ndim == 1 and d.size != count):
        raise ValueError(f"distance must be a scalar or have one value per sample ({count}), "
                         f"got shape {d.shape}")
    seed = _checks.seed("seed", seed)
    ambient_s, ambient_r = render_ambient(sources, count, fs, seed)
    chain = _sim.SignalChain(sensor._native(), _sim.derive_seed(seed, 1))
    s, r = chain.process(ambient_s, ambient_r, d.reshape(-1) if d.ndim else d.reshape(1))
    return Recording(s, r, fs, d)


def average_psd_db(x, sample_rate: float, nperseg: int = 1024) -> float:
    """Average power density of a signal [dB/Hz] as thesis 3.4.3 computes it: the Welch PSD
    averaged over time first, then its dB values averaged over all bins but DC."""
    _, p = welch(x, sample_rate, nperseg=nperseg)
    p = np.maximum(p[1:], np.finfo(float).tiny)
    return float(np.mean(10 * np.log10(p)))


def stimulus_level(base, stimulus: Source, sensor: SensorModel | None = None,
                   duration: float = 5.0, seed: int = 0) -> float:
    """The stimulus's level as thesis 3.4.3 defines it [dB/Hz]: the increase of the average
    power density at the (reference) microphone's ADC output when it plays over ``base``."""
    return _Leveller(base, stimulus, sensor, duration, seed).level(1.0)


class _Leveller:
    """Evaluates the 3.4.3 level of ``gain * stimulus`` with common random numbers."""

    def __init__(self, base, stimulus, sensor, duration, seed):
        self.sensor = SensorModel() if sensor is None else sensor
        fs = self.sensor.sample_rate
        self.n = _samples(duration, None, fs)
        self.seed = seed = _checks.seed("seed", seed)
        _, self.base = render_ambient(base, self.n, fs, seed)
        _, self.stim = render_ambient([stimulus], self.n, fs, _sim.derive_seed(seed, 77))
        self.quiet = self._measure(self.base)

    def _measure(self, ambient) -> float:
        chain = _sim.SignalChain(self.sensor._native(), _sim.derive_seed(self.seed, 1))
        _, r = chain.process(ambient, None, math.inf)
        return average_psd_db(r, self.sensor.sample_rate)

    def level(self, gain: float) -> float:
        return self._measure(self.base + gain * self.stim) - self.quiet


def calibrate_stimulus(base, stimulus: Source, level_db: float, sensor: SensorModel | None = None,
                       duration: float = 5.0, seed: int = 0, tolerance_db: float = 0.005) -> Source:
    """Scale ``stimulus`` so that it raises the average power density by ``level_db`` [dB/Hz].

    As the thesis did (3.4.3: "the amplitude is adjusted such that the total power received
    by the microphone is at the target level"), measured through the whole chain at the
    reference microphone over ``duration`` [s]; the gain is found by bisection on its log.

    Returns
    -------
    Source
        ``stimulus.scaled(g)``.

    Raises
    ------
    ValueError
        ``level_db`` not > 0, or not reachable within 10^8 in pressure gain (the ADC clips).
    """
    target = _checks.positive_float("level_db", level_db)
    lev = _Leveller(base, stimulus, sensor, duration, seed)
    lo, hi = 0.0, 0.0  # log10 gain bracket
    if lev.level(1.0) > target:
        while lev.level(10 ** lo) > target:
            lo -= 1.0
            if lo < -8:
                raise ValueError(f"level_db {target} is below what the stimulus reaches at 1e-8 gain")
        hi = lo + 1.0
    else:
        while lev.level(10 ** hi) < target:
            hi += 1.0
            if hi > 8:
                raise ValueError(f"level_db must be reachable by the stimulus, got {target} dB/Hz")
        lo = hi - 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        got = lev.level(10 ** mid)
        if abs(got - target) < tolerance_db:
            break
        lo, hi = (mid, hi) if got < target else (lo, mid)
    return stimulus.scaled(10 ** mid)
