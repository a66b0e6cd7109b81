"""Sensor performance metrics of thesis section 3.3.4: SNR (3.15), CNR (3.14), FOM (3.21)."""

from __future__ import annotations

import numpy as np

from .. import _checks
from .._core import dsp as _dsp


def snr(spectrum_db) -> float:
    """SNR (3.15): maximum minus mean of a spectrum in dB [dB].

    Parameters
    ----------
    spectrum_db : array_like, shape (n_freq,)
        A (subtracted, smoothed) power spectrum in dB.
    """
    return _dsp.spectrum_snr(spectrum_db)


def cnr(distances, frequencies) -> float:
    """Contrast-to-noise ratio (3.14) of readings taken at several distances.

    ``(mean f0 at the largest distance - mean f0 at the smallest) / mean_h std(f0 at h)``,
    with the sample standard deviation (ddof = 1) at each distance.

    Parameters
    ----------
    distances : array_like, shape (n,)
        Distance of each reading (any unit; readings are grouped by exact value).
    frequencies : array_like, shape (n,)
        Resonance frequency of each reading [Hz].

    Raises
    ------
    ValueError
        Fewer than two distances, fewer than two readings at a distance, or lengths that
        differ.

    Examples
    --------
    >>> cnr([1, 1, 2, 2], [100.0, 102.0, 200.0, 202.0])
    70.71067811865474
    """
    return _dsp.contrast_to_noise(distances, frequencies)


def fom(cnr_value: float, sample_rate: float, samples_per_reading: int) -> float:
    """Figure of merit (3.21): ``sqrt(F) * CNR`` with ``F = fs / N`` readings per second."""
    return _dsp.figure_of_merit(float(cnr_value), _checks.positive_float("sample_rate", sample_rate),
                                _checks.positive_int("samples_per_reading", samples_per_reading))
