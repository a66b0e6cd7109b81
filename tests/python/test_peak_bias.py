"""The peak-estimator study behind the pipeline's default (pretouch.analysis.peak_bias)."""

import pytest

from pretouch.analysis import peak_bias
from pretouch.dsp import SeashellConfig


def test_pure_tones_favour_the_tone_estimators():
    worst = peak_bias.pure_tone_errors()
    assert worst["grandke"] < 1e-6           # exact for Hann magnitudes
    assert worst["jacobsen"] < 0.006          # K = 1.36 (Jacobsen and Kootsookos 2007)
    assert worst["log_parabolic"] < 0.02      # Gaussian interpolation's Hann bias
    # eq. (3.20) on |X|^2 instead of |X| errs by about 0.14 bins (docs/reference.md section 1).
    assert worst["jacobsen_on_psd"] == pytest.approx(0.14, abs=0.01)


def test_broad_smoothed_peaks_defeat_the_tone_estimators():
    worst = peak_bias.broad_peak_errors()
    assert worst["log_parabolic"] < 0.01
    assert worst["jacobsen"] > 0.4   # collapses toward zero offset
    assert worst["grandke"] > 0.4


def test_default_estimator_is_the_measured_best():
    broad = peak_bias.broad_peak_errors()
    pipe = peak_bias.pipeline_errors(seed=1, seconds=1.0)
    assert peak_bias.best_estimator(broad, pipe) == SeashellConfig().estimator == "log_parabolic"
    assert pipe["log_parabolic"]["rms_hz"] < pipe["jacobsen"]["rms_hz"]
