"""Fig. 3.9: readings at 2 mm for several materials; porous ones (cloth, foam) are
expected noisier (thesis 3.4.2)."""

from __future__ import annotations

import numpy as np

from ..sim import MATERIALS, SensorModel
from .common import collect, conditions, ensure_dir, Progress, pyplot, savefig, write_csv, write_json

ORDER = ("glass", "plastic", "metal foil", "paper", "wood", "cloth", "foam")
POROUS = ("cloth", "foam")


def run(output, n_readings: int = 1000, distance: float = 2e-3, seed: int = 13,
        sensor: SensorModel | None = None, condition: str = "band_1.5", progress=None,
        workers: int = 2) -> dict:
    """Writes fig39_materials.png, fig39_materials.csv and fig39.json."""
    progress = progress or Progress()
    out = ensure_dir(output)
    sensor = sensor or SensorModel()
    conds, info = conditions(sensor, seed, keys={condition}, progress=progress)
    progress(f"Fig 3.9: {n_readings} readings at {distance * 1e3:.0f} mm for {len(ORDER)} materials")
    readings = {}
    for i, name in enumerate(ORDER):
        s = sensor.with_material(name)
        readings[name] = collect(conds[condition].sources, [distance], n_readings, s,
                                 seed=seed + i, workers=workers)[distance]
    stats = {m: {"median": float(np.median(r.frequency)), "std": float(r.frequency.std(ddof=1)),
                 "iqr": float(np.subtract(*np.percentile(r.frequency, [75, 25]))),
                 "snr_db": float(r.snr.mean()), "absorption": MATERIALS[m].absorption}
             for m, r in readings.items()}
    rigid = [stats[m]["iqr"] for m in ORDER if m not in POROUS]
    result = {"distance_mm": distance * 1e3, "n_readings": n_readings, "materials": stats,
              "porous_noisier": bool(min(stats[m]["iqr"] for m in POROUS) > max(rigid)),
              "thesis": {"finding": "porous materials (cloth, foam) noisier"}, **info}
    write_json(out / "fig39.json", result)
    write_csv(out / "fig39_materials.csv", ["material", "absorption", "median_hz", "std_hz", "iqr_hz", "snr_db"],
              [[m, s["absorption"], s["median"], s["std"], s["iqr"], s["snr_db"]] for m, s in stats.items()])
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.boxplot([readings[m].frequency for m in ORDER], widths=0.5,
               flierprops={"marker": "+", "markersize": 3})
    ax.set_xticks(range(1, len(ORDER) + 1), ORDER)
    ax.set_ylabel("reading [Hz]")
    ax.set_title(f"Fig. 3.9 (simulated): {n_readings} readings at {distance * 1e3:.0f} mm")
    fig.tight_layout()
    savefig(fig, out / "fig39_materials.png", dpi=120)
    plt.close(fig)
    progress(f"Fig 3.9: porous noisier: {result['porous_noisier']}")
    return result
