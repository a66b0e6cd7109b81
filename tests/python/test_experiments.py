"""Chapter 3 experiments at small reading counts, the sensor-model calibration feature,
the adaptive controller and the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pretouch.experiments import (SensorCalibration, fit_sensor_model, load_readings_csv,
                                  run_all, save_readings_csv)
from pretouch.experiments.adaptive import AdaptiveStimulus


def _synthetic(rng, n=200):
    h = np.repeat(np.arange(1, 11) * 1e-3, n)
    f = 11000 - 2500 * np.exp(-h / 2.5e-3) + rng.normal(0, 80, h.size)
    return h, f


def test_calibration_round_trips_through_json_and_csv(tmp_path, rng):
    h, f = _synthetic(rng)
    save_readings_csv(tmp_path / "r.csv", h, f)
    h2, f2 = load_readings_csv(tmp_path / "r.csv")
    assert np.allclose(h2, h) and np.allclose(f2, f, atol=1e-3)
    for kind in ("linear", "monotone"):
        m = fit_sensor_model(h2, f2, kind, max_distance=5e-3 if kind == "linear" else np.inf)
        m.save(tmp_path / f"{kind}.json")
        back = SensorCalibration.load(tmp_path / f"{kind}.json")
        assert back == m
        probe = np.array([1.5e-3, 2.5e-3, 4e-3])
        # The model inverts itself and recovers distance from its own curve.
        assert np.allclose(back.distance(back.frequency(probe)), probe, atol=1e-6)
    lin = fit_sensor_model(h, f, "linear")
    assert lin.threshold == pytest.approx(np.percentile(f[np.isclose(h, 3e-3)], 25))
    assert lin.threshold_below_check_minimum == (lin.threshold < f[np.isclose(h, 4e-3)].min())
    assert lin.detected(lin.threshold - 1) and not lin.detected(lin.threshold + 1)


def test_calibration_reads_millimetre_csv_and_rejects_bad_files(tmp_path):
    p = tmp_path / "mm.csv"
    p.write_text("distance_mm,f0\n1,8000\n1,8100\n3,9000\n3,9100\n4,9500\n4,9600\n5,9900\n")
    h, f = load_readings_csv(p)
    assert h[0] == pytest.approx(1e-3) and f[-1] == 9900
    assert fit_sensor_model(h, f).slope > 0
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n1,2\n")
    with pytest.raises(ValueError, match="distance and frequency"):
        load_readings_csv(bad)
    with pytest.raises(ValueError, match="path"):
        SensorCalibration.load(bad)
    with pytest.raises(ValueError, match="kind"):
        fit_sensor_model(h, f, "cubic")
    with pytest.raises(ValueError, match="threshold_distance"):
        fit_sensor_model(h, f, threshold_distance=2e-3)


def test_adaptive_controller_settles_and_switches_off():
    c = AdaptiveStimulus(target_snr_db=10.0, gain_db=0.0)
    for _ in range(50):  # plant: SNR = 6 dB + gain_db / 2
        c.update(6.0 + c.gain_db / 2)
    assert 6.0 + c.gain_db / 2 == pytest.approx(10.0, abs=0.1)
    for _ in range(100):  # ambient alone beats the target: walk down to off
        c.update(15.0)
    assert c.gain == 0.0
    with pytest.raises(ValueError, match="smoothing"):
        AdaptiveStimulus(smoothing=0.0)


def test_run_all_small_writes_figures_data_and_report(tmp_path):
    res = run_all(tmp_path, n_readings=20, only=["fig37", "fig38", "table31"], progress=lambda m: None)
    for name in ("fig37_spectra.png", "fig38_distance.png", "fig38.json", "table31.csv",
                 "fig311_spectra.png", "fig312_models.png", "report.md",
                 "fig38_sensor_model_linear.json"):
        assert (tmp_path / name).is_file(), name
    t = json.loads((tmp_path / "table31.json").read_text())
    assert len(t["rows"]) == 5 and set(t["findings"]) >= {"corr_cnr_snr_ours"}
    report = (tmp_path / "report.md").read_text()
    assert "Table 3.1" in report and "9,500" in report
    assert res["fig38"]["monotonic_medians"] in (True, False)
    with pytest.raises(ValueError, match="only"):
        run_all(tmp_path, only=["fig99"])


def test_cli_reproduce_calibrate(tmp_path, rng):
    from pretouch.cli import main

    h, f = _synthetic(rng, 50)
    save_readings_csv(tmp_path / "r.csv", h, f)
    model = tmp_path / "m.json"
    assert main(["reproduce", "calibrate", "--csv", str(tmp_path / "r.csv"), "--model", str(model)]) == 0
    assert SensorCalibration.load(model).kind == "linear"


# --- Runs: atomic files, the manifest, resuming, refusing mixed runs ----------------------

def _quiet(_message):
    pass


def test_reproduce_readings_1_is_refused_not_written_as_nan(tmp_path):
    with pytest.raises(ValueError, match="n_readings must be >= 2"):
        run_all(tmp_path, n_readings=1, only=["fig38"], progress=_quiet)
    assert not (tmp_path / "report.md").exists()


def test_report_writes_n_a_with_a_reason_instead_of_nan(tmp_path):
    from pretouch.experiments.common import write_json
    from pretouch.experiments.report import NA_REASON, write_report
    from pretouch.runs import RunManifest
    m = RunManifest.open(tmp_path, "reproduce ch3", 0, {"n_readings": 2})
    with m.piece("fig36"):
        # A grid whose thesis cell (N = 2048, NFFT = 1024) was not computed.
        best = {"n": 512, "nfft": 512, "reading_rate_hz": 86.1, "cnr": 3.0, "fom": 27.8}
        write_json(tmp_path / "fig36.json", {"none": {"best": best, "thesis_cell": None}})
    text = write_report(tmp_path).read_text()
    assert "| 27.8 | n/a |" in text and NA_REASON in text
    assert "nan" not in text.replace(NA_REASON, "")


def test_run_writes_a_manifest_last_and_every_file_whole(tmp_path):
    run_all(tmp_path, n_readings=2, seed=4, only=["fig37", "fig39"], progress=_quiet)
    m = json.loads((tmp_path / "manifest.json").read_text())
    import pretouch
    assert m["seed"] == 4 and m["parameters"] == {"n_readings": 2} and m["version"] == pretouch.__version__
    assert m["started"] <= m["finished"] and set(m["pieces"]) == {"fig37", "fig39"}
    assert "fig37_spectra.png" in m["pieces"]["fig37"]["outputs"]
    # The manifest is the last file written; no temporary file is left behind.
    newest = max(tmp_path.iterdir(), key=lambda p: p.stat().st_mtime_ns)
    assert newest.name == "manifest.json"
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    for name in ("fig37.json", "fig39.json"):
        assert json.loads((tmp_path / name).read_text())["run"]["seed"] == 4


def test_an_interrupted_write_leaves_the_old_file(tmp_path, monkeypatch):
    import os

    from pretouch import runs
    target = tmp_path / "a.json"
    runs.atomic_write_json(target, {"v": 1})

    def interrupted(src, dst):
        raise KeyboardInterrupt

    monkeypatch.setattr(runs.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        runs.atomic_write_json(target, {"v": 2})
    monkeypatch.setattr(runs.os, "replace", os.replace)
    assert json.loads(target.read_text()) == {"v": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_an_interrupted_run_resumes_skipping_finished_pieces(tmp_path):
    lines = []

    def interrupt_at_fig39(message):
        lines.append(message)
        if message.startswith("== [2/2] fig39"):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_all(tmp_path, n_readings=2, only=["fig37", "fig39"], progress=interrupt_at_fig39)
    m = json.loads((tmp_path / "manifest.json").read_text())
    assert m["finished"] is None and set(m["pieces"]) == {"fig37"}  # marked incomplete
    before = (tmp_path / "fig37_spectra.png").stat().st_mtime_ns
    lines.clear()
    run_all(tmp_path, n_readings=2, only=["fig37", "fig39"], progress=lines.append)
    assert any("fig37: finished earlier in this run, skipped" in m for m in lines)
    assert (tmp_path / "fig37_spectra.png").stat().st_mtime_ns == before
    assert json.loads((tmp_path / "manifest.json").read_text())["finished"]
    assert "Fig. 3.9" in (tmp_path / "report.md").read_text()


def test_a_rerun_with_another_seed_is_refused_naming_the_manifest(tmp_path):
    from pretouch.errors import InputError
    run_all(tmp_path, n_readings=2, seed=1, only=["fig37"], progress=_quiet)
    with pytest.raises(InputError, match=r"manifest\.json: the folder holds a run .* seed 1"):
        run_all(tmp_path, n_readings=2, seed=2, only=["fig37"], progress=_quiet)
    run_all(tmp_path, n_readings=2, seed=2, only=["fig37"], progress=_quiet, fresh=True)
    assert json.loads((tmp_path / "fig37.json").read_text())["run"]["seed"] == 2


def test_the_report_refuses_a_mixed_or_incomplete_run_naming_the_file(tmp_path):
    from pretouch.errors import InputError
    from pretouch.experiments.report import write_report
    with pytest.raises(InputError, match=r"manifest\.json: missing"):
        write_report(tmp_path)  # no run at all
    run_all(tmp_path, n_readings=2, seed=1, only=["fig37", "fig39"], progress=_quiet)
    data = json.loads((tmp_path / "fig39.json").read_text())
    data["run"]["seed"] = 7  # another run's result dropped into the folder
    (tmp_path / "fig39.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"fig39\.json: from another run \(seed 7"):
        write_report(tmp_path)
    (tmp_path / "fig39_materials.png").unlink()
    with pytest.raises(InputError, match=r"fig39_materials\.png: missing"):
        write_report(tmp_path)


def test_a_truncated_json_fails_at_once_naming_the_file(tmp_path):
    from pretouch.errors import InputError
    run_all(tmp_path, n_readings=2, only=["fig37"], progress=_quiet)
    text = (tmp_path / "fig37.json").read_text()
    (tmp_path / "fig37.json").write_text(text[: len(text) // 2])
    lines = []
    with pytest.raises(InputError, match=r"fig37\.json: not valid JSON"):
        run_all(tmp_path, n_readings=2, only=["fig37", "fig39"], progress=lines.append)
    assert not lines  # refused before any experiment started
