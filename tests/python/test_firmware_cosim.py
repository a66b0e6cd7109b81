"""The firmware co-simulation driver (needs the firmware build of ``make build``)."""

import shutil

import numpy as np
import pytest

from pretouch.dsp import SeashellConfig
from pretouch.firmware import cosim


def test_the_build_provides_the_cosimulator():
    # No skip: make build compiles it, and a test run without it is a broken build.
    assert cosim._executable()


def test_seashell_buffers_split_into_two_channels(tmp_path):
    rep = cosim.run_cosim("seashell", 0.2, out_dir=str(tmp_path))
    assert "rate 10583" in rep
    ts, ch = cosim.read_buffers(tmp_path / "buffers.bin", "seashell")
    assert ch.shape[1] == 2 and ch.shape[0] == 254 * ts.size
    assert np.all(np.diff(ts) > 0)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="board"):
        cosim.run_cosim("sonar")
    with pytest.raises(ValueError, match="seconds"):
        cosim.run_cosim("seashell", seconds=-1)
    with pytest.raises(ValueError, match="seconds"):
        cosim.run_cosim("seashell", seconds=float("nan"))
    with pytest.raises(ValueError, match="'corrected' is not available for board 'optical'"):
        cosim.run_cosim("optical", variant="corrected")


@pytest.mark.parametrize("seed", [-1, 2**32, 2**64 + 5, 1.0, True])
def test_seeds_that_would_alias_are_refused(seed):
    # The simulator seeds a 32-bit generator: 2**32 would silently run seed 0.
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 4294967295\]"):
        cosim.run_cosim("seashell", 0.1, seed=seed)


def test_missing_cosimulator_says_how_to_build_it(monkeypatch, tmp_path):
    # As installed from a wheel: no environment override, nothing on PATH, no build tree.
    monkeypatch.delenv("PRETOUCH_FW_COSIM", raising=False)
    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.setattr(cosim, "__file__", str(tmp_path / "site" / "pretouch" / "firmware" / "cosim.py"))
    with pytest.raises(FileNotFoundError, match="make build"):
        cosim.run_cosim("seashell", 0.1)


def test_without_out_dir_nothing_is_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    report = cosim.run_cosim("seashell", 0.1)
    assert "rate 10583" in report and "wrote" not in report
    assert list(tmp_path.iterdir()) == []


def test_corrected_stream_feeds_the_dsp(tmp_path):
    # The co-simulation's sensing input carries a 9 kHz tone: at the corrected variant's
    # 43.5 kHz the DSP must find it. No smoothing: a 51-bin average in dB flattens a tone
    # (3 bins wide) to a 2 dB bump, while it suits the broad cavity resonance.
    cosim.run_cosim("seashell", 0.3, variant="corrected", out_dir=str(tmp_path))
    rate, readings = cosim.seashell_readings(tmp_path / "buffers.bin", SeashellConfig(smoothing_width=1))
    assert rate == pytest.approx(43478, rel=0.01)
    assert len(readings) >= 5
    assert np.median(readings.frequency) == pytest.approx(9000.0, abs=rate / 1024)


def test_listing_rate_cannot_carry_the_band(tmp_path):
    # As printed, the listing samples at 10.6 kHz: a 6-12 kHz band is above Nyquist.
    cosim.run_cosim("seashell", 0.3, out_dir=str(tmp_path))
    with pytest.raises(ValueError, match="band_high must be <= the Nyquist"):
        cosim.seashell_readings(tmp_path / "buffers.bin")
