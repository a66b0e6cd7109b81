"""The command line: read a WAV into CSV, report errors without a traceback."""

import numpy as np

from pretouch.cli import main
from pretouch.io import write_wav


def test_read_writes_csv(tmp_path):
    rng = np.random.default_rng(5)
    x = rng.uniform(-0.5, 0.5, (4096 * 2, 2))
    write_wav(tmp_path / "a.wav", 44100, x)
    assert main(["read", str(tmp_path / "a.wav"), "--output", str(tmp_path / "r.csv")]) == 0
    lines = (tmp_path / "r.csv").read_text().splitlines()
    assert lines[0] == "time_s,frequency_hz,snr_db" and len(lines) == 1 + 4
    t, f, _ = map(float, lines[1].split(","))
    assert abs(t - 2048 / 44100) < 1e-6 and 6000 <= f <= 12000


def test_bad_input_is_a_clean_error(tmp_path, capsys):
    assert main(["read", str(tmp_path / "missing.wav")]) == 2
    assert "path must be a readable WAV file" in capsys.readouterr().err
