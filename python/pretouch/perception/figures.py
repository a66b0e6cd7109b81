"""Figures of a segmentation: the cloud coloured by table, objects and shadows (matplotlib Agg).

``plot_segmentation(cloud, segmentation, shadows, path)`` writes one PNG with two panels:
the cloud seen along the table normal (table grey, each object its own colour, shadow
nodes dark red, the table hull outlined), and, for an organized cloud, the image grid
labelled the same way (no-return pixels white).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from . import PCDCloud, TableShadows, TabletopSegmentation

_OBJECT_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:cyan", "tab:olive", "tab:pink"]


def labels(segmentation: TabletopSegmentation, n_points: int) -> np.ndarray:
    """Per input point: -3 unlabelled, -1 table, k >= 0 object k (nearest-first order).

    Parameters
    ----------
    segmentation : TabletopSegmentation
    n_points : int
        Points in the segmented cloud (H * W for an organized one).

    Returns
    -------
    ndarray of int32, shape (n_points,)
    """
    out = np.full(n_points, -3, dtype=np.int32)
    if segmentation.has_table:
        out[segmentation.table.inliers] = -1
    for k, o in enumerate(segmentation.objects):
        out[o.indices] = k
    return out


def plot_segmentation(cloud, segmentation: TabletopSegmentation, shadows: TableShadows | None,
                      path: str | os.PathLike, title: str = "") -> Path:
    """Writes the figure to ``path`` (PNG) and returns the path.

    Parameters
    ----------
    cloud : ndarray (N, 3) or (H, W, 3), or PCDCloud
        The segmented cloud [m].
    segmentation : TabletopSegmentation
    shadows : TableShadows or None
    path : str or path-like
    title : str
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = cloud.points if isinstance(cloud, PCDCloud) else np.asarray(cloud, dtype=float)
    organized = pts.ndim == 3
    flat = pts.reshape(-1, 3)
    lab = labels(segmentation, len(flat))
    fig, axes = plt.subplots(1, 2 if organized else 1, figsize=(13 if organized else 7, 6), squeeze=False)
    ax = axes[0, 0]
    if segmentation.has_table:
        t = segmentation.table
        frame = np.stack([t.axis_u, t.axis_v])
        to_uv = lambda p: (p - t.origin) @ frame.T  # noqa: E731
    else:
        to_uv = lambda p: p[:, :2]  # noqa: E731
    finite = np.isfinite(flat).all(axis=1)
    rest = finite & (lab == -3)
    if rest.any():
        uv = to_uv(flat[rest][::5])
        ax.scatter(uv[:, 0], uv[:, 1], s=0.2, c="0.85", label="other")
    table = lab == -1
    if table.any():
        uv = to_uv(flat[table][::3])
        ax.scatter(uv[:, 0], uv[:, 1], s=0.2, c="0.55", label="table")
        hull = to_uv(np.vstack([segmentation.table.hull, segmentation.table.hull[:1]]))
        ax.plot(hull[:, 0], hull[:, 1], "k-", lw=0.8)
    if shadows is not None and len(shadows.points):
        uv = to_uv(shadows.points)
        ax.scatter(uv[:, 0], uv[:, 1], s=0.5, c="darkred", label="shadow nodes")
        for c in shadows.clusters:
            ax.annotate(f"{len(c)}", to_uv(c.centroid[None])[0], color="darkred", fontsize=7)
    for k, o in enumerate(segmentation.objects):
        uv = to_uv(o.points[::2])
        ax.scatter(uv[:, 0], uv[:, 1], s=0.4, c=_OBJECT_COLOURS[k % len(_OBJECT_COLOURS)], label=f"object {k}")
    ax.set(aspect="equal", xlabel="u on the table [m]", ylabel="v on the table [m]",
           title=title or "seen along the table normal")
    ax.legend(loc="upper right", fontsize=7, markerscale=10)
    if organized:
        h, w = pts.shape[:2]
        img = np.ones((h, w, 3))
        img[rest.reshape(h, w)] = 0.85
        img[table.reshape(h, w)] = 0.55
        for k in range(len(segmentation.objects)):
            img[(lab == k).reshape(h, w)] = matplotlib.colors.to_rgb(_OBJECT_COLOURS[k % len(_OBJECT_COLOURS)])
        axes[0, 1].imshow(img, interpolation="nearest")
        axes[0, 1].set(title="image grid (white: no return)", xlabel="column", ylabel="row")
    fig.tight_layout()
    out = Path(path)
    # Written beside the target and renamed over it: no half-written figure on interrupt.
    part = out.with_name(f".{out.name}.{os.getpid()}.part")
    try:
        fig.savefig(part, dpi=110, format=out.suffix.lstrip(".") or "png")
        os.replace(part, out)
    finally:
        plt.close(fig)
        part.unlink(missing_ok=True)
    return out


__all__ = ["labels", "plot_segmentation"]
