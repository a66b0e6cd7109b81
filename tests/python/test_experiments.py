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
