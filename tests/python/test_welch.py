"""pretouch.dsp.welch against scipy.signal.welch (scipy is a test dependency only)."""

import numpy as np
import pytest
from scipy import signal

from pretouch.dsp import welch

CASES = [
    dict(nperseg=1024, noverlap=716),                      # the thesis's pipeline
    dict(nperseg=256),                                     # scipy defaults otherwise
    dict(nperseg=500, noverlap=123, nfft=1000),            # odd overlap, zero padding
    dict(nperseg=255, noverlap=100, nfft=255),             # odd nfft: no Nyquist bin
    dict(nperseg=128, window="hamming", detrend="linear"),
    dict(nperseg=128, window="blackman", detrend=False, scaling="spectrum"),
    dict(nperseg=128, window="boxcar", average="median"),
    dict(nperseg=100, noverlap=50, average="median"),      # even segment count
    dict(nperseg=64, return_onesided=False),
    dict(nperseg=129, return_onesided=False, scaling="spectrum"),
]


@pytest.mark.parametrize("kwargs", CASES)
def test_matches_scipy_to_1e9_relative(kwargs, rng):
    x = rng.standard_normal(4096) * 3.0 + 0.7 + np.linspace(0, 2, 4096)
    f_ref, p_ref = signal.welch(x, fs=44100.0, **kwargs)
    f, p = welch(x, fs=44100.0, **kwargs)
    np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=0)
    np.testing.assert_allclose(p, p_ref, rtol=1e-9, atol=1e-12 * p_ref.max())


def test_window_array_and_nd_axis(rng):
    x = rng.standard_normal((3, 2000, 2))
    w = signal.get_window("hann", 300)
    f_ref, p_ref = signal.welch(x, fs=8000.0, window=w, noverlap=200, axis=1)
    f, p = welch(x, fs=8000.0, window=w, noverlap=200, axis=1)
    assert p.shape == p_ref.shape == (3, 151, 2)
    np.testing.assert_allclose(p, p_ref, rtol=1e-9, atol=1e-15)


def test_short_signal_uses_its_length_like_scipy(rng):
    x = rng.standard_normal(100)
    with pytest.warns(UserWarning):
        _, p_ref = signal.welch(x)  # scipy warns and shortens nperseg
    _, p = welch(x)
    np.testing.assert_allclose(p, p_ref, rtol=1e-9)


@pytest.mark.parametrize("kwargs, message", [
    (dict(x=[]), "x must be a non-empty"),
    (dict(x=np.array([1.0, np.nan] * 300)), "x must be finite"),
    (dict(x=np.ones(600), fs=0.0), "fs must be"),
    (dict(x=np.ones(600), nperseg=700), "nperseg must be <="),
    (dict(x=np.ones(600), nperseg=256, nfft=128), "nfft must be >= nperseg"),
    (dict(x=np.ones(600), nperseg=256, noverlap=256), "noverlap must be less than nperseg"),
    (dict(x=np.ones(600), window="tukey"), "window must be one of"),
    (dict(x=np.ones(600), detrend="cubic"), "detrend must be"),
    (dict(x=np.ones(600), scaling="psd"), "scaling must be"),
    (dict(x=np.array(["a"] * 600)), "x must have a real numeric dtype"),
    (dict(x=np.ones(600) * 1j), "x must have a real numeric dtype"),
    (dict(x=np.ones(600), axis=3), "axis must be"),
])
def test_bad_input_names_the_parameter(kwargs, message):
    with pytest.raises(ValueError, match=message):
        welch(**kwargs)
