"""Shared pieces of the chapter 3 experiments: stimulus conditions, parallel collection of
readings at many distances, output files (atomic, see :mod:`pretouch.runs`)."""

from __future__ import annotations

import csv
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..data import stimulus_path
from .. import runs
from ..dsp import SeashellConfig
from ..progress import Progress  # noqa: F401  (re-exported: it lived here)
from ..sim import (QuietRoom, SensorModel, WavSource, WhiteNoise,
                   calibrate_stimulus, simulate)

#: Distances of the thesis's characterization (3.4.1): 1 to 10 mm [m].
DISTANCES = tuple(k * 1e-3 for k in range(1, 11))


def stimulus_wav_path() -> Path:
    """The real band-limited stimulus of the thesis's experiments, shipped as package data
    (:func:`pretouch.data.stimulus_path`; FileNotFoundError when the install lacks it)."""
    return stimulus_path()


def band_limited_stimulus():
    """The thesis's band-limited stimulus: the authors' recorded WAV (package data; a
    missing file is an error, never silently replaced by generated noise)."""
    path = stimulus_wav_path()
    return WavSource.from_file(path), f"recorded WAV ({path.name})"


@dataclass(frozen=True)
class Condition:
    """One ambient-sound condition of Table 3.1."""

    key: str
    waveform: str
    level_db: float
    sources: tuple
    thesis_cnr: float
    thesis_snr: float


#: Table 3.1 of the thesis: (key, waveform, level dB/Hz, CNR, SNR).
TABLE31 = (("none", "No extra noise", 0.0, 0.90, 1.40),
           ("white_0.5", "White noise", 0.5, 6.57, 7.17),
           ("band_0.5", "Band-limited white noise", 0.5, 9.37, 9.80),
           ("white_1.5", "White noise", 1.5, 8.45, 8.37),
           ("band_1.5", "Band-limited white noise", 1.5, 10.88, 12.56))


def room() -> list:
    """The quiet room of the experiments: an NC-30 background (docs/simulator.md)."""
    return [QuietRoom(nc=30.0)]


def conditions(sensor: SensorModel, seed: int = 0, keys=None, progress=None) -> tuple[dict, dict]:
    """The Table 3.1 conditions with each stimulus calibrated to its 3.4.3 level.

    Returns
    -------
    conditions : dict key -> Condition
    info : dict with the band-limited stimulus's origin and each stimulus gain.
    """
    band, origin = band_limited_stimulus()
    base = room()
    out, gains = {}, {}
    for key, waveform, level, c, s in TABLE31:
        if keys is not None and key not in keys:
            continue
        sources = tuple(base)
        if level > 0:
            stim = WhiteNoise(psd=1e-9) if key.startswith("white") else band
            scaled = calibrate_stimulus(base, stim, level, sensor, duration=5.0, seed=seed + 17)
            gains[key] = scaled.gain
            sources = sources + (scaled,)
            if progress:
                progress(f"  calibrated {key}: gain {scaled.gain:.4g} for {level} dB/Hz")
        out[key] = Condition(key, waveform, level, sources, c, s)
    return out, {"band_limited_stimulus": origin, "stimulus_gains": gains}


def collect(sources, distances, n_readings: int, sensor: SensorModel,
            config: SeashellConfig | None = None, seed: int = 0, workers: int = 2,
            samples: int | None = None, configs=None):
    """Readings at each distance (one continuous recording each), in parallel threads
    (the core releases the GIL).

    Parameters
    ----------
    samples : int, optional
        Recording length [samples]; ``n_readings * N`` by default.
    configs : list of SeashellConfig, optional
        Process each recording with each of these instead of ``config``; the result is
        then ``{distance: [Readings per config]}``.

    Returns
    -------
    dict distance [m] -> Readings (or list of Readings)
    """
    config = SeashellConfig() if config is None else config
    n = samples if samples is not None else n_readings * config.samples_per_reading

    def one(i_d):
        i, d = i_d
        rec = simulate(list(sources), d, n=n, sensor=sensor, seed=seed * 1000 + i)
        if configs is not None:
            return d, [rec.readings(c) for c in configs]
        return d, rec.readings(config)

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        return dict(pool.map(one, enumerate(distances)))


def ensure_dir(path) -> Path:
    p = Path(path)
    p.mkdir(parents=True, exist_ok=True)
    return p


def write_json(path, data) -> None:
    """Writes a result as JSON, atomically; inside a run piece it carries the run's stamp
    (seed and parameters) under "run", which the report checks."""
    stamp = runs.current_stamp()
    if stamp is not None and isinstance(data, dict):
        data = {**data, "run": stamp}
    runs.atomic_write_json(path, data, default=_json_default)


def _json_default(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"not JSON serializable: {type(x).__name__}")


def write_csv(path, header, rows) -> None:
    """Writes a CSV file atomically."""
    with runs.atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def savefig(fig, path, **kwargs) -> None:
    """``fig.savefig`` atomically (the format follows ``path``'s suffix)."""
    with runs.atomic_path(path) as tmp:
        fig.savefig(tmp, format=Path(path).suffix.lstrip(".") or None, **kwargs)


def pyplot():
    """matplotlib's pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def readings_table(by_distance: dict):
    """(distances [m], frequencies [Hz], snr [dB]) concatenated over distances."""
    d = np.concatenate([np.full(len(r), h) for h, r in by_distance.items()])
    f = np.concatenate([r.frequency for r in by_distance.values()])
    s = np.concatenate([r.snr for r in by_distance.values()])
    return d, f, s
