"""The Kinect v1-like depth camera over a :class:`World` (C++ core, Embree).

See ``cpp/include/pretouch/world/camera.hpp`` and ``docs/world.md`` for the model:
640 x 480, fx = fy = 525 px, depth 0.5-4 m, sigma_z = 1.6e-3 z^2 (4 cm at 5 m),
1/8 px disparity quantization, no return from transparent surfaces (which still cast a
shadow), specular failures at mirror (< 10 deg) and grazing (> 50 deg) incidence, any
surface beyond 85 deg, and the projector's parallax shadow (7.5 cm baseline).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _checks
from .._core import world as _w
from ..perception import save_pcd

#: Pixel status codes of :attr:`DepthFrame.status`.
STATUS = {0: "valid", 1: "no_surface", 2: "transparent", 3: "specular", 4: "grazing", 5: "shadow",
          6: "out_of_range"}
TABLE = _w.TABLE
NOTHING = _w.NOTHING


@dataclass
class DepthFrame:
    """One organized frame.

    Attributes
    ----------
    points : ndarray, shape (H, W, 3)
        Camera optical frame (z forward, x right, y down) [m]; NaN for no return.
    status : ndarray of uint8, shape (H, W)
        Why a pixel has no depth (:data:`STATUS`), 0 when it has.
    labels : ndarray of int32, shape (H, W)
        Ground truth: the object index the ray met (``TABLE`` = -1, ``NOTHING`` = -2), even
        where no depth was returned.
    pose : ndarray, shape (4, 4)
        Camera optical frame -> world.
    """

    points: np.ndarray
    status: np.ndarray
    labels: np.ndarray
    pose: np.ndarray

    @property
    def depth(self) -> np.ndarray:
        """(H, W) depth z [m], NaN for no return."""
        return self.points[..., 2]

    def world_points(self) -> np.ndarray:
        """(H, W, 3) points in the world frame [m], NaN kept."""
        r, t = self.pose[:3, :3], self.pose[:3, 3]
        return self.points @ r.T + t

    def save_pcd(self, path: str | Path, frame: str = "camera", binary: bool = True) -> None:
        """Writes the organized cloud as a PCD file (PCL reads it; NaN = no return).

        Parameters
        ----------
        frame : {"camera", "world"}
        """
        if frame not in ("camera", "world"):
            raise ValueError(f"frame must be 'camera' or 'world', got {frame!r}")
        save_pcd(str(path), self.points if frame == "camera" else self.world_points(), binary)


class KinectCamera:
    """A depth camera; keyword arguments override the Kinect v1 defaults.

    Parameters
    ----------
    width, height : int
        Image size [px].
    fx, fy, cx, cy : float
        Intrinsics [px].
    min_range, max_range : float
        Depth gate [m].
    noise_k : float
        sigma_z = noise_k z^2 [1/m]; 0 disables noise.
    disparity_step : float
        Disparity quantum [px]; 0 disables quantization.
    baseline : float
        Projector-camera baseline [m]; 0 disables the parallax shadow.
    grazing_angle : float
        Incidence [rad] beyond which no surface returns.

    Examples
    --------
    >>> from pretouch.world import Scene, KinectCamera
    >>> scene = Scene()
    >>> frame = KinectCamera().capture(scene.build_world(), scene.camera_pose(), seed=0)
    >>> frame.points.shape
    (480, 640, 3)
    """

    def __init__(self, **params: float) -> None:
        self._camera = _w.DepthCamera(**params)

    @property
    def intrinsics(self) -> dict:
        return dict(self._camera.intrinsics, width=self._camera.width, height=self._camera.height)

    def capture(self, world: "_w.World", pose: np.ndarray, seed: int) -> DepthFrame:
        """Renders one frame from ``pose`` (optical frame -> world, (4, 4)) with noise seed ``seed``."""
        pts, status, labels = self._camera.capture(world, pose, _checks.seed("seed", seed))
        return DepthFrame(pts, status, labels, np.array(pose, dtype=float))


look_at = _w.look_at
