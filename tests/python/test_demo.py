"""``make demo`` on its quick setting: the files it promises, with plausible numbers."""

import contextlib
import csv
import io
import re

import numpy as np
import pytest

from pretouch.cli import main
from pretouch.demo import DISTANCES_MM, QUICK_SECONDS

FIGURES = ("fig3_2_pipe_radius.png", "fig3_3_pipe_length.png", "readings_vs_distance.png",
           "fig3_7_spectra.png")


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "nested" / "out"  # parents are created
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        status = main(["demo", "--quick", "--output", str(out), "--seed", "3"])
    return status, out, stderr.getvalue()


def _table(summary: str, header_start: str) -> list[list[str]]:
    lines = summary.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header_start))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_demo_writes_every_file(demo):
    status, out, _ = demo
    assert status == 0
    for name in FIGURES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert (out / "summary.md").stat().st_size > 0


def test_demo_reports_progress_on_stderr(demo):
    _, _, stderr = demo
    assert [s for s in ("[1/3]", "[2/3]", "[3/3]") if s in stderr] == ["[1/3]", "[2/3]", "[3/3]"]


def test_readings_csv_parses_with_plausible_readings(demo):
    _, out, _ = demo
    with open(out / "readings.csv") as f:
        rows = list(csv.DictReader(f))
    distance = np.array([int(r["distance_mm"]) for r in rows])
    reading = np.array([float(r["reading_hz"]) for r in rows])
    per_distance = int(QUICK_SECONDS * 44100) // 2048  # one reading per 2048 samples
    assert sorted(set(distance)) == list(DISTANCES_MM)
    assert all((distance == d).sum() == per_distance for d in DISTANCES_MM)
    assert np.all((reading > 6000) & (reading < 14000))
    medians = np.array([np.median(reading[distance == d]) for d in DISTANCES_MM])
    # The seashell effect: the resonance rises as the object moves away, steeply up to
    # 5 mm; beyond, it saturates (thesis 3.4.1) and the medians may wander by a few Hz.
    assert np.all(np.diff(medians[:5]) > 30)
    assert np.all(medians[5:] > medians[3]) and medians[-1] - medians[0] > 1000


def test_summary_numbers_are_plausible(demo):
    _, out, _ = demo
    summary = (out / "summary.md").read_text()
    assert "Quick setting" in summary and "seed 3" in summary
    rows = _table(summary, "| h [mm]")
    assert [int(r[0]) for r in rows] == list(DISTANCES_MM)
    for h, model_f0, peak, median, iqr, snr, n in rows:
        model_f0, peak, median, iqr, snr = map(float, (model_f0, peak, median, iqr, snr))
        # The model f0 and the maximum of |H| agree within the resonance's damping shift.
        assert abs(peak - model_f0) < 0.01 * model_f0
        # Close to the object the reading tracks the maximum of |H| closely.
        if int(h) <= 3:
            assert abs(median - peak) < 0.005 * peak
        assert 0 <= iqr < 300 and 5 < snr < 40 and int(n) > 30
    pipe = _table(summary, "| radius")
    f_5mm = {r[0]: float(re.match(r"(\d+) Hz", r[1]).group(1)) for r in pipe}
    # Thesis Fig. 3.2: about 8,500 Hz (a = 5 mm) and 14,500 Hz (a = 1 mm) at 5 mm.
    assert abs(f_5mm["5 mm"] - 8500) < 500 and abs(f_5mm["1 mm"] - 14500) < 800
    assert re.search(r"Ran in \d+\.\d s\.", summary)


def test_demo_missing_stimulus_is_a_one_line_error(tmp_path, capsys):
    assert main(["demo", "--quick", "--output", str(tmp_path), "--stimulus", str(tmp_path / "no.wav")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("pretouch demo: error: stimulus_path") and "no.wav" in err
    assert len(err.splitlines()) == 1
