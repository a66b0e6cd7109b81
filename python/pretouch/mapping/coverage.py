"""How much of an object's true volume the map covers: recall and precision of occupied cells.

The true volume is the object's meshes voxelised on the map's own key grid: a cell belongs
to the object when its centre lies inside one of the object's closed part meshes, tested by
the parity of the crossings of a vertical line through the centre with the part's triangles
(parts are unioned). The map's occupied cells (p above the threshold) are compared with
those cells inside the object's bounding box grown by ``margin``. The layer of cells that
holds the table top (centres within one cell above it) is left out of both sets: the
table's own Kinect hits fall there, so neither side can be told from the other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Coverage", "coverage", "object_cells"]


def _key_grid(lo: float, hi: float, res: float) -> np.ndarray:
    """Cell centres (k + 0.5) res covering [lo, hi] (OctoMap's grid)."""
    k0, k1 = int(np.floor(lo / res)), int(np.floor(hi / res))
    return (np.arange(k0, k1 + 1) + 0.5) * res


def _inside_mesh(vertices: np.ndarray, triangles: np.ndarray, xs, ys, zs) -> np.ndarray:
    """(nx, ny, nz) bool: grid centres inside the closed mesh (vertical-ray parity)."""
    tri = vertices[triangles]  # (T, 3, 3)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    px, py = gx.ravel()[:, None], gy.ravel()[:, None]  # (C, 1)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    det = (b[:, 1] - c[:, 1]) * (a[:, 0] - c[:, 0]) + (c[:, 0] - b[:, 0]) * (a[:, 1] - c[:, 1])
    ok = np.abs(det) > 1e-18  # triangles seen edge-on from above never count
    det = np.where(ok, det, 1.0)
    l1 = ((b[:, 1] - c[:, 1]) * (px - c[:, 0]) + (c[:, 0] - b[:, 0]) * (py - c[:, 1])) / det
    l2 = ((c[:, 1] - a[:, 1]) * (px - c[:, 0]) + (a[:, 0] - c[:, 0]) * (py - c[:, 1])) / det
    l3 = 1.0 - l1 - l2
    # Half-open edges so that a line through a shared edge counts once.
    hit = ok & (l1 >= 0) & (l2 >= 0) & (l3 > 0)
    z = l1 * a[:, 2] + l2 * b[:, 2] + l3 * c[:, 2]  # (C, T)
    z = np.where(hit, z, np.nan)
    above = (z[:, :, None] > zs[None, None, :]).sum(axis=1)  # crossings above each centre
    return (above % 2 == 1).reshape(len(xs), len(ys), len(zs))


def object_cells(world, index: int, resolution: float) -> np.ndarray:
    """Centres [m], shape (M, 3), of the map cells inside object ``index`` of ``world``.

    Parameters
    ----------
    world : pretouch.world.World
    index : int
        Object index.
    resolution : float
        Cell edge [m] (the map's).
    """
    if not (0 <= index < world.object_count):
        raise ValueError(f"index must be in [0, {world.object_count}), got {index}")
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be finite and > 0, got {resolution}")
    meshes = [world.world_mesh(index, p) for p in range(world.part_count(index))]
    lo = np.min([v.min(axis=0) for v, _ in meshes], axis=0)
    hi = np.max([v.max(axis=0) for v, _ in meshes], axis=0)
    xs, ys, zs = (_key_grid(lo[k], hi[k], resolution) for k in range(3))
    inside = np.zeros((len(xs), len(ys), len(zs)), bool)
    for v, t in meshes:
        inside |= _inside_mesh(np.asarray(v, float), np.asarray(t), xs, ys, zs)
    i, j, k = np.nonzero(inside)
    return np.stack([xs[i], ys[j], zs[k]], axis=1)


@dataclass
class Coverage:
    """Occupied cells against the true ones.

    Attributes
    ----------
    recall : float
        True cells the map marks occupied / true cells.
    precision : float
        Occupied cells that are true / occupied cells near the object (1 when none).
    true_cells, occupied_cells, hits : int
    """

    recall: float
    precision: float
    true_cells: int
    occupied_cells: int
    hits: int


def coverage(occupancy_map, true_centres, table_height: float, margin: float = 0.02,
             threshold: float | None = None) -> Coverage:
    """Recall and precision of the map's occupied cells against ``true_centres``.

    Parameters
    ----------
    occupancy_map : OccupancyMap
    true_centres : ndarray, shape (M, 3)
        From :func:`object_cells` at the map's resolution.
    table_height : float
        Table top z [m]; cells with centres at or below it + one resolution are the table's
        layer and are left out of both sets.
    margin : float
        Growth of the object's bounding box [m] for the cells that count as "near".
    threshold : float, optional
        Occupancy threshold (the map's parameters by default: p > 0.5).
    """
    true_centres = np.asarray(true_centres, float).reshape(-1, 3)
    if len(true_centres) == 0:
        raise ValueError("true_centres must not be empty")
    res = occupancy_map.resolution
    cloud = occupancy_map.probabilistic_cloud(threshold)
    occ = cloud.centers
    lo, hi = true_centres.min(axis=0) - margin, true_centres.max(axis=0) + margin
    near = np.all((occ >= lo) & (occ <= hi), axis=1) & (occ[:, 2] > table_height + res)
    keys = lambda c: set(map(tuple, np.floor(c / res).astype(np.int64)))  # noqa: E731
    truth, occupied = keys(true_centres[true_centres[:, 2] > table_height + res]), keys(occ[near])
    if not truth:
        raise ValueError("true_centres must reach above the table's layer of cells")
    hits = len(truth & occupied)
    return Coverage(hits / len(truth), hits / len(occupied) if occupied else 1.0, len(truth), len(occupied), hits)
