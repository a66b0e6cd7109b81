"""Fig. 5.2 and Fig. 5.5 style pictures (matplotlib, Agg backend).

Fig. 5.2: (a) the raw cloud near the object, (b) the map after the priors, cells with
p > 0.5 coloured by probability 0.5-1.0 on a log-odds scale (as the thesis's colour bar).
Fig. 5.5: the map near a pretouch probe before and after its update.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402

__all__ = ["fig5_2", "fig5_5"]


def _logodds(p):
    p = np.clip(np.asarray(p, float), 1e-6, 1 - 1e-6)
    return np.log(p / (1 - p))


def _cells(ax, occupancy_map, lo, hi, threshold=0.5):
    cloud = occupancy_map.probabilistic_cloud(threshold)
    c, p = cloud.centers, cloud.probability
    keep = np.all((c >= lo) & (c <= hi), axis=1)
    c, p = c[keep], p[keep]
    norm = Normalize(vmin=0.0, vmax=float(_logodds(0.971)))
    sc = ax.scatter(c[:, 0], c[:, 1], c[:, 2], c=_logodds(p), cmap="viridis", norm=norm, s=4, depthshade=False)
    return sc, len(c)


def _box(ax, lo, hi):
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def _colorbar(fig, sc, ax):
    cb = fig.colorbar(sc, ax=ax, shrink=0.6)
    ticks = np.array([0.5, 0.6, 0.7, 0.8, 0.9, 0.97])
    cb.set_ticks(_logodds(ticks))
    cb.set_ticklabels([f"{t:.2f}" for t in ticks])
    cb.set_label("occupancy probability (log-odds scale)")


def fig5_2(path, points, occupancy_map, lo, hi, title: str = "") -> Path:
    """Writes the two-panel Fig. 5.2 picture.

    Parameters
    ----------
    path : str or Path
        PNG to write.
    points : ndarray, shape (H, W, 3) or (N, 3)
        The raw cloud, world frame [m] (NaN dropped).
    occupancy_map : OccupancyMap
        After the priors.
    lo, hi : array_like, shape (3,)
        The region shown [m] (around the object).
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    p = np.asarray(points, float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    p = p[np.all((p >= lo) & (p <= hi), axis=1)]
    fig = plt.figure(figsize=(11, 5))
    a = fig.add_subplot(1, 2, 1, projection="3d")
    a.scatter(p[:, 0], p[:, 1], p[:, 2], c=p[:, 2], cmap="gray", s=1, depthshade=False)
    a.set_title(f"(a) Kinect cloud ({len(p)} points)")
    _box(a, lo, hi)
    b = fig.add_subplot(1, 2, 2, projection="3d")
    sc, n = _cells(b, occupancy_map, lo, hi)
    b.set_title(f"(b) map after the priors ({n} cells, p > 0.5)")
    _box(b, lo, hi)
    _colorbar(fig, sc, b)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig5_5(path, before, after, readings, lo, hi) -> Path:
    """Writes the before/after picture of one pretouch probe.

    Parameters
    ----------
    path : str or Path
    before, after : OccupancyMap
        The map before and after :func:`pretouch.mapping.probe.insert_probe`.
    readings : ProbeReadings
        The probe's readings (the pipe openings are drawn as a line, the detection as a star).
    lo, hi : array_like, shape (3,)
        The region shown [m].
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    fig = plt.figure(figsize=(11, 5))
    for i, (m, name) in enumerate(((before, "(a) before the probe"), (after, "(b) after the probe detects"))):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        sc, n = _cells(ax, m, lo, hi)
        o = readings.origins
        ax.plot(o[:, 0], o[:, 1], o[:, 2], color="red", lw=1.5, label="pipe opening")
        if readings.detected.any():
            k = int(np.flatnonzero(readings.detected)[0])
            q = o[k] + readings.axes[k] * min(float(readings.distances[k]), 0.004)
            ax.scatter([q[0]], [q[1]], [q[2]], marker="*", s=80, color="red")
        ax.set_title(f"{name} ({n} cells, p > 0.5)")
        _box(ax, lo, hi)
    _colorbar(fig, sc, ax)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
