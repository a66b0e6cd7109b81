import numpy as np
import pytest

from pretouch.dsp import SeashellConfig
from pretouch.firmware import cosim  # noqa: E402


def _have():
    try:
        cosim._executable()
        return True
    except FileNotFoundError:
        return False


pytestmark = pytest.mark.skipif(not _have(), reason="pretouch_fw_cosim not built")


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
