import numpy as np
import pytest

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
