"""Fig. 3.8: readings at 1-10 mm as a box plot, the linear sensor model below 5 mm, the
detection threshold (lower quartile at 3 mm, thesis 9,500 Hz) and its check against the
minimum at 4 mm; plus the monotone model and the saturation of f0 with distance."""

from __future__ import annotations

import numpy as np

from ..sim import SensorModel
from .calibration import fit_sensor_model, save_readings_csv
from .common import (DISTANCES, collect, conditions, ensure_dir, Progress, pyplot,
                     readings_table, savefig, write_json)

THESIS = {"threshold_hz": 9500.0, "saturation_mm": 6.0, "far_frequency_hz": (10500.0, 11000.0)}


def saturation_distance(distances_mm, medians, fraction: float = 0.9) -> float:
    """Smallest distance [mm] where the median has covered ``fraction`` of its rise from
    the nearest to the farthest distance."""
    m = np.asarray(medians, float)
    rise = m - m[0]
    idx = int(np.argmax(rise >= fraction * rise[-1]))
    return float(np.asarray(distances_mm)[idx])


def run(output, n_readings: int = 1000, seed: int = 3, sensor: SensorModel | None = None,
        condition: str = "band_1.5", progress=None, workers: int = 2) -> dict:
    """Runs the experiment; writes fig38_distance.png, fig38_readings.csv,
    fig38_sensor_model_{linear,monotone}.json and fig38.json into ``output``."""
    progress = progress or Progress()
    out = ensure_dir(output)
    sensor = sensor or SensorModel()
    conds, info = conditions(sensor, seed, keys={condition}, progress=progress)
    progress(f"Fig 3.8: {n_readings} readings x {len(DISTANCES)} distances ({condition})")
    by_d = collect(conds[condition].sources, DISTANCES, n_readings, sensor, seed=seed, workers=workers)
    d, f, _ = readings_table(by_d)
    save_readings_csv(out / "fig38_readings.csv", d, f)
    linear = fit_sensor_model(d, f, "linear", max_distance=5e-3)
    monotone = fit_sensor_model(d, f, "monotone", max_distance=np.inf)
    linear.save(out / "fig38_sensor_model_linear.json")
    monotone.save(out / "fig38_sensor_model_monotone.json")
    mm = np.array(DISTANCES) * 1e3
    med = [float(np.median(r.frequency)) for r in by_d.values()]
    stats = {f"{h * 1e3:.0f}": {"median": float(np.median(r.frequency)),
                                "q1": float(np.percentile(r.frequency, 25)),
                                "q3": float(np.percentile(r.frequency, 75)),
                                "min": float(r.frequency.min()), "max": float(r.frequency.max()),
                                "std": float(r.frequency.std(ddof=1))} for h, r in by_d.items()}
    result = {
        "condition": condition, "n_readings": n_readings, "per_distance_hz": stats,
        "threshold_hz": linear.threshold,
        "threshold_below_min_at_4mm": linear.threshold_below_check_minimum,
        "min_at_4mm_hz": stats["4"]["min"],
        "linear_intercept_hz": linear.intercept, "linear_slope_hz_per_mm": linear.slope * 1e-3,
        "linear_rms_error_mm": linear.residual_std * 1e3,
        "monotone_rms_error_mm": monotone.residual_std * 1e3,
        "saturation_mm_90pct": saturation_distance(mm, med),
        "median_at_10mm_hz": stats["10"]["median"],
        "monotonic_medians": bool(np.all(np.diff(med) > 0)),
        "model_f0_hz": {f"{h * 1e3:.0f}": sensor.resonance_frequency(h) for h in DISTANCES},
        "thesis": THESIS, **info,
    }
    write_json(out / "fig38.json", result)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.boxplot([r.frequency for r in by_d.values()], positions=mm, widths=0.5,
               flierprops={"marker": "+", "markeredgecolor": "g", "markersize": 4})
    hh = np.linspace(1, 5, 20)
    ax.plot(hh, linear.frequency(hh * 1e-3), "r-", label=f"linear model (< 5 mm), {linear.slope * 1e-3:.0f} Hz/mm")
    ax.plot(mm, monotone.frequency(mm * 1e-3), "b--", lw=1, label="monotone model")
    ax.plot(mm, [sensor.resonance_frequency(h) for h in DISTANCES], "k:", label="cavity f0 (acoustics)")
    ax.axhline(linear.threshold, color="m", lw=1, label=f"threshold {linear.threshold:.0f} Hz (Q1 at 3 mm)")
    ax.set_xticks(mm, [f"{v:.0f}" for v in mm])
    ax.set_xlabel("object distance [mm]")
    ax.set_ylabel("estimated resonance frequency [Hz]")
    ax.set_title(f"Fig. 3.8 (simulated): {n_readings} readings per distance")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    savefig(fig, out / "fig38_distance.png", dpi=120)
    plt.close(fig)
    progress(f"Fig 3.8: threshold {linear.threshold:.0f} Hz (thesis 9500), below min at 4 mm: "
             f"{linear.threshold_below_check_minimum}")
    return result
