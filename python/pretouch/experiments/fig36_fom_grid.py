"""Fig. 3.6: grid search of FOM = sqrt(F) x CNR (eq. 3.21) over the samples per reading N
and the Welch segment/FFT length NFFT (70 % overlap, Hann). Thesis: N = 2048,
NFFT = 1024, FOM about 11, F about 20 Hz.

Every cell processes the same recordings (one per distance, 1-10 mm), so the cells differ
only in the DSP. The moving average keeps the deployed 51-bin width at NFFT = 1024 in
hertz (2.2 kHz) at every NFFT, so that smoothing does not change with resolution.
"""

from __future__ import annotations

import numpy as np

from ..dsp import SeashellConfig, cnr, fom
from ..sim import SensorModel
from .common import (DISTANCES, collect, conditions, ensure_dir, Progress, pyplot,
                     savefig, write_csv, write_json)

N_VALUES = (512, 1024, 2048, 4096, 8192)
NFFT_VALUES = (256, 512, 1024, 2048, 4096)
THESIS = {"n": 2048, "nfft": 1024, "fom": 11.0, "reading_rate_hz": 20.0}


def cell_config(n: int, nfft: int, sample_rate: float = 44100.0) -> SeashellConfig:
    """The pipeline for one grid cell."""
    width = max(1, int(round(51 * nfft / 1024)))
    width += 1 - width % 2  # odd
    return SeashellConfig(sample_rate=sample_rate, samples_per_reading=n, nperseg=nfft,
                          smoothing_width=width)


def run(output, seconds_per_distance: float = 9.3, seed: int = 7, sensor: SensorModel | None = None,
        condition_keys=("band_1.5", "none"), progress=None, workers: int = 2) -> dict:
    """Runs the grid for each condition (the thesis does not say which ambient sound its
    grid search used); writes fig36_fom_grid_<key>.png/.csv and fig36.json."""
    progress = progress or Progress()
    results = {k: _run_one(output, seconds_per_distance, seed, sensor, k, progress, workers)
               for k in condition_keys}
    write_json(ensure_dir(output) / "fig36.json", results)
    return results


def _run_one(output, seconds_per_distance, seed, sensor, condition, progress, workers) -> dict:
    out = ensure_dir(output)
    sensor = sensor or SensorModel()
    conds, info = conditions(sensor, seed, keys={condition}, progress=progress)
    cells = [(n, k) for n in N_VALUES for k in NFFT_VALUES if k <= n]
    configs = [cell_config(n, k, sensor.sample_rate) for n, k in cells]
    samples = int(seconds_per_distance * sensor.sample_rate)
    progress(f"Fig 3.6: {len(cells)} cells over {seconds_per_distance:.1f} s of audio x "
             f"{len(DISTANCES)} distances ({condition})")
    by_d = collect(conds[condition].sources, DISTANCES, 0, sensor, seed=seed, workers=workers,
                   samples=samples, configs=configs)
    grid = np.full((len(N_VALUES), len(NFFT_VALUES)), np.nan)
    rows = []
    for j, (n, k) in enumerate(cells):
        d = np.concatenate([np.full(len(v[j]), h) for h, v in by_d.items()])
        f = np.concatenate([v[j].frequency for v in by_d.values()])
        c = cnr(d, f)
        value = fom(c, sensor.sample_rate, n)
        grid[N_VALUES.index(n), NFFT_VALUES.index(k)] = value
        rows.append([n, k, sensor.sample_rate / n, c, value, len(f) // len(DISTANCES)])
    best = max(rows, key=lambda r: r[4])
    result = {"condition": condition, "seconds_per_distance": seconds_per_distance,
              "best": {"n": best[0], "nfft": best[1], "reading_rate_hz": best[2], "cnr": best[3],
                       "fom": best[4]},
              "thesis_cell": next(({"cnr": r[3], "fom": r[4]} for r in rows
                                   if r[0] == THESIS["n"] and r[1] == THESIS["nfft"]), None),
              "thesis": THESIS, **info}
    write_csv(out / f"fig36_fom_grid_{condition}.csv", ["n", "nfft", "reading_rate_hz", "cnr", "fom", "readings_per_distance"], rows)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    im = ax.imshow(grid, origin="lower", cmap="viridis")
    ax.set_xticks(range(len(NFFT_VALUES)), [str(v) for v in NFFT_VALUES])
    ax.set_yticks(range(len(N_VALUES)), [str(v) for v in N_VALUES])
    for (i, j), v in np.ndenumerate(grid):
        if np.isfinite(v):
            ax.text(j, i, f"{v:.1f}", ha="center", va="center", color="w", fontsize=8)
    ax.set_xlabel("NFFT (Welch segment) [samples]")
    ax.set_ylabel("N (samples per reading)")
    ax.set_title(f"Fig. 3.6 (simulated, {condition}): FOM = sqrt(F) x CNR", fontsize=9)
    fig.colorbar(im, ax=ax, label="FOM")
    fig.tight_layout()
    savefig(fig, out / f"fig36_fom_grid_{condition}.png", dpi=120)
    plt.close(fig)
    progress(f"Fig 3.6 ({condition}): best N={best[0]}, NFFT={best[1]}, FOM {best[4]:.1f} (thesis 2048/1024, ~11)")
    return result
