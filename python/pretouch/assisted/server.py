"""The point cloud server of thesis 4.2: the camera's cluster and the pretouch points.

The thesis's ROS node stores both clouds and hands their concatenation to the grasp
planner; each pretouch point carries a weight W ("how much the grasp planner will take
these new points into account"). The planner of :mod:`pretouch.grasping` reads a plain
cloud, so W enters as W copies of each pretouch point (:meth:`PointCloudServer.cloud`);
:meth:`PointCloudServer.weighted` gives the same cloud once per point with weights for a
weighted planner (a copy counted W times and a point of weight W give the same weighted
moments, which the tests check).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def _points(name: str, pts) -> np.ndarray:
    a = np.asarray(pts, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise InputError(f"{name} must be an (N, 3) array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite, got NaN or inf")
    return a


class PointCloudServer:
    """Keeps a camera cluster and the pretouch points added to it.

    Parameters
    ----------
    camera : array_like, shape (N, 3)
        The segmented cluster from the depth camera [m], world frame (z up).
    weight : int
        W: how many times each pretouch point counts (>= 1; the thesis sweeps 1-20).
    """

    def __init__(self, camera, weight: int = 10) -> None:
        self._camera = _points("camera", camera)
        if isinstance(weight, bool) or not isinstance(weight, (int, np.integer)) or weight < 1:
            raise InputError(f"weight must be an integer >= 1, got {weight!r}")
        self.weight = int(weight)
        self._pretouch: list[np.ndarray] = []

    def add(self, points) -> None:
        """Adds pretouch points [m], (K, 3) or (3,)."""
        self._pretouch.append(_points("points", np.atleast_2d(np.asarray(points, dtype=float))))

    @property
    def camera(self) -> np.ndarray:
        """(N, 3) the camera cluster [m]."""
        return self._camera.copy()

    @property
    def pretouch(self) -> np.ndarray:
        """(K, 3) the pretouch points [m], each once."""
        return np.vstack(self._pretouch) if self._pretouch else np.empty((0, 3))

    def cloud(self) -> np.ndarray:
        """(N + W K, 3): the camera cluster then each pretouch point W times [m]."""
        return np.vstack([self._camera, np.repeat(self.pretouch, self.weight, axis=0)])

    def weighted(self) -> tuple[np.ndarray, np.ndarray]:
        """((N + K, 3) points [m], (N + K,) weights): 1 for camera points, W for pretouch."""
        p = self.pretouch
        return (np.vstack([self._camera, p]),
                np.concatenate([np.ones(len(self._camera)), np.full(len(p), float(self.weight))]))
