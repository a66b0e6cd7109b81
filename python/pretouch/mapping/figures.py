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

__all__ = ["fig5_2", "fig5_5", "table_frame"]


def _logodds(p):
    p = np.clip(np.asarray(p, float), 1e-6, 1 - 1e-6)
    return np.log(p / (1 - p))


def table_frame(table, sensor_origin) -> np.ndarray:
    """Rigid transform from a cloud's frame to a drawing frame on the table.

    A camera-frame cloud (a PCD's own frame: z the optical axis, y down) drawn as it is
    shows the table as a wall. In this frame z is the table's normal, pointing to the
    sensor's side, the table is z = 0, the origin is the sensor's foot on the table and x
    is the cloud frame's x axis projected onto the table (the axis closest to the table's
    plane if x is nearly normal to it).

    Parameters
    ----------
    table : array_like, shape (4,)
        Plane coefficients (a, b, c, d) of a x + b y + c z + d = 0, cloud frame [m].
    sensor_origin : array_like, shape (3,)
        The sensor's position, cloud frame [m]; it must not lie on the table plane.

    Returns
    -------
    ndarray, shape (4, 4)
        T with [x', y', z', 1] = T [x, y, z, 1] (a rotation, det +1, and a translation [m]).
    """
    from ..errors import InputError

    plane = np.asarray(table, float).reshape(-1)
    o = np.asarray(sensor_origin, float).reshape(-1)
    if plane.shape != (4,) or not np.all(np.isfinite(plane)):
        raise InputError(f"table must be 4 finite plane coefficients (a, b, c, d), got {table!r}")
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise InputError(f"sensor_origin must be a finite point (x, y, z), got {sensor_origin!r}")
    norm = float(np.linalg.norm(plane[:3]))
    if not norm > 0.0:
        raise InputError(f"table must have a non-zero normal (a, b, c), got {table!r}")
    n, d = plane[:3] / norm, plane[3] / norm
    height = float(n @ o + d)
    if abs(height) < 1e-9:
        raise InputError(f"sensor_origin must lie off the table plane, got {sensor_origin!r} on it")
    if height < 0.0:
        n, d, height = -n, -d, -height
    # The cloud frame's axis least aligned with the normal, projected onto the table.
    e = np.eye(3)[0] if abs(n[0]) < 0.9 else np.eye(3)[int(np.argmin(np.abs(n)))]
    x = e - (e @ n) * n
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    rot = np.vstack([x, y, n])
    foot = o - height * n
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = -rot @ foot
    return t


def _apply(view, xyz):
    return xyz if view is None else xyz @ view[:3, :3].T + view[:3, 3]


def _cells(ax, occupancy_map, lo, hi, threshold=0.5, view=None):
    cloud = occupancy_map.probabilistic_cloud(threshold)
    c, p = _apply(view, cloud.centers), cloud.probability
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
    # pad: clear of the 3-D axes' z tick labels, which sit where a 2-D plot has none.
    cb = fig.colorbar(sc, ax=ax, shrink=0.6, pad=0.12)
    ticks = np.array([0.5, 0.6, 0.7, 0.8, 0.9, 0.97])
    cb.set_ticks(_logodds(ticks))
    cb.set_ticklabels([f"{t:.2f}" for t in ticks])
    cb.set_label("occupancy probability (log-odds scale)")


def fig5_2(path, points, occupancy_map, lo, hi, title: str = "", view=None) -> Path:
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
        The region shown [m] (around the object), in the drawing frame.
    title : str
        Above both panels; none when empty.
    view : ndarray, shape (4, 4), optional
        Rigid transform from the cloud's and map's frame to the drawing frame, applied to
        the points and the cell centres (e.g. ``table_frame(table, sensor_origin)`` for a
        camera-frame cloud); None draws them in their own frame.
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if view is not None:
        view = np.asarray(view, float)
        if view.shape != (4, 4) or not np.all(np.isfinite(view)):
            raise ValueError(f"view must be a finite (4, 4) transform, got shape {view.shape}")
    p = np.asarray(points, float).reshape(-1, 3)
    p = _apply(view, p[np.all(np.isfinite(p), axis=1)])
    p = p[np.all((p >= lo) & (p <= hi), axis=1)]
    fig = plt.figure(figsize=(11, 5))
    a = fig.add_subplot(1, 2, 1, projection="3d")
    a.scatter(p[:, 0], p[:, 1], p[:, 2], c=p[:, 2], cmap="gray", s=1, depthshade=False)
    a.set_title(f"(a) Kinect cloud ({len(p)} points)")
    _box(a, lo, hi)
    b = fig.add_subplot(1, 2, 2, projection="3d")
    sc, n = _cells(b, occupancy_map, lo, hi, view=view)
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
