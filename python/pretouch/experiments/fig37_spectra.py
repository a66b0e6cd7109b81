"""Fig. 3.7: the four spectra of one reading (reference PSD, sensing PSD, subtracted,
smoothed) with an object present, in the quiet room with the band-limited stimulus."""

from __future__ import annotations

import numpy as np

from ..sim import SensorModel, simulate
from .common import conditions, ensure_dir, Progress, pyplot, savefig, write_csv, write_json


def run(output, distance: float = 6e-3, seed: int = 11, sensor: SensorModel | None = None,
        condition: str = "band_1.5", progress=None) -> dict:
    """Writes fig37_spectra.png, fig37_spectra.csv and fig37.json."""
    progress = progress or Progress()
    out = ensure_dir(output)
    sensor = sensor or SensorModel()
    conds, info = conditions(sensor, seed, keys={condition}, progress=progress)
    rec = simulate(list(conds[condition].sources), distance, n=2048 * 4, sensor=sensor, seed=seed)
    r = rec.readings(return_spectra=True)
    sp = {k: v[-1] for k, v in r.spectra.items() if k != "frequencies"}
    f = r.spectra["frequencies"]
    write_csv(out / "fig37_spectra.csv", ["frequency_hz", "reference_psd", "sensing_psd", "subtracted_db", "smoothed_db"],
              np.column_stack([f, sp["reference_psd"], sp["sensing_psd"], sp["subtracted"], sp["smoothed"]]).tolist())
    result = {"distance_mm": distance * 1e3, "reading_hz": float(r.frequency[-1]), "snr_db": float(r.snr[-1]),
              "cavity_f0_hz": sensor.resonance_frequency(distance),
              "raw_sensing_argmax_hz": float(f[np.argmax(sp["sensing_psd"])]),
              "thesis": {"reading_hz": 10500.0}, **info}
    write_json(out / "fig37.json", result)
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
    titles = ["(a) reference PSD", "(b) sensing PSD", "(c) after subtraction", "(d) after smoothing"]
    for ax, key, title in zip(axes.flat, ["reference_psd", "sensing_psd", "subtracted", "smoothed"], titles):
        y = 10 * np.log10(np.maximum(sp[key], 1e-30)) if key.endswith("psd") else sp[key]
        ax.plot(f, y, lw=0.8)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("dB/Hz" if key.endswith("psd") else "dB")
    for ax in axes[1]:
        ax.set_xlabel("frequency [Hz]")
    axes[1][1].axvline(r.frequency[-1], color="r", lw=0.8, label=f"f0 = {r.frequency[-1]:.0f} Hz")
    axes[1][1].legend(fontsize=8)
    fig.suptitle(f"Fig. 3.7 (simulated): one reading, object at {distance * 1e3:.0f} mm", fontsize=10)
    fig.tight_layout()
    savefig(fig, out / "fig37_spectra.png", dpi=120)
    plt.close(fig)
    progress(f"Fig 3.7: reading {r.frequency[-1]:.0f} Hz at {distance * 1e3:.0f} mm (thesis example ~10,500 Hz)")
    return result
