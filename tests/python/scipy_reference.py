"""The seashell reading pipeline written with scipy.signal and numpy, step for step.

It is the reference the C++ pipeline is tested against (tests/python/test_seashell.py)
and timed against (benchmarks/bench_dsp.py). scipy is a test/benchmark dependency only.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal


def moving_average(x: np.ndarray, width: int) -> np.ndarray:
    """Centred moving average whose window shrinks at the ends (as pretouch's)."""
    kernel = np.ones(width)
    return np.convolve(x, kernel, "same") / np.convolve(np.ones_like(x), kernel, "same")


def refine(left: float, centre: float, right: float, estimator: str, k: float = 1.36) -> float:
    """Sub-bin offset from three dB values around a maximum."""
    if estimator == "none":
        return 0.0
    if estimator == "jacobsen":
        m, c, p = (10 ** (v / 20) for v in (left, centre, right))
        return float(np.clip(k * (p - m) / (m + c + p), -1, 1))
    if estimator == "log_parabolic":
        curvature = left - 2 * centre + right
        return float(np.clip(0.5 * (left - right) / curvature, -0.5, 0.5)) if curvature < 0 else 0.0
    raise ValueError(estimator)


def reading(sensing, reference, fs=44100.0, nperseg=1024, noverlap=716, width=51,
            band=(6000.0, 12000.0), estimator="log_parabolic") -> tuple[float, float]:
    """(frequency [Hz], SNR [dB]) of one block, as pretouch.dsp.process computes it."""
    f, ps = signal.welch(sensing, fs, "hann", nperseg, noverlap)
    _, pr = signal.welch(reference, fs, "hann", nperseg, noverlap)
    sub = 10 * np.log10(np.maximum(ps, 1e-300) / np.maximum(pr, 1e-300))
    smooth = moving_average(sub, width)
    df = fs / nperseg
    first, last = math.ceil(band[0] / df - 1e-9), math.floor(band[1] / df + 1e-9)
    k = first + int(np.argmax(smooth[first:last + 1]))
    offset = refine(smooth[k - 1], smooth[k], smooth[k + 1], estimator)
    return (k + offset) * df, float(smooth.max() - smooth.mean())
