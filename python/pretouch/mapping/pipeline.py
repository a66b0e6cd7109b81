"""The map of thesis 5.3: a Kinect frame, then the occlusion and transparency priors.

:func:`build_map` takes plain arrays (what any segmentation hands over: the cloud, the
camera origin, the table plane, the object's points, the table-shadow points) and returns
the map with its timings. :func:`simulated_inputs` makes those arrays for a
:mod:`pretouch.world` scene from the simulator's ground truth (labels), standing in for the
segmentation when a test or benchmark needs known inputs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .._core.mapping import MapParams, OccupancyMap, PriorStats, ScanStats

__all__ = ["MapInputs", "MapResult", "SceneMap", "build_map", "scene_map", "simulated_inputs"]


@dataclass
class MapInputs:
    """What the map needs from perception.

    Attributes
    ----------
    points : ndarray, shape (H, W, 3) or (N, 3)
        World frame [m]; NaN for no return (organized only).
    origin : ndarray, shape (3,)
        Camera centre [m].
    table : ndarray, shape (4,)
        a x + b y + c z + d = 0, normal up (toward the camera).
    object_points : ndarray, shape (M, 3)
        The target object's sensed points [m].
    shadow_points : ndarray, shape (K, 3)
        Table points that should have been seen but were not [m].
    """

    points: np.ndarray
    origin: np.ndarray
    table: np.ndarray
    object_points: np.ndarray
    shadow_points: np.ndarray


@dataclass
class MapResult:
    """A built map.

    Attributes
    ----------
    map : OccupancyMap
        After the Kinect update and the priors.
    before : OccupancyMap or None
        After the Kinect update only (``keep_before=True``).
    scan : ScanStats
    occlusion, transparency : PriorStats or None
        None when that prior was not applied.
    seconds : dict
        Wall time [s] of ``"scan"``, ``"occlusion"``, ``"transparency"``, ``"total"``.
    """

    map: OccupancyMap
    before: OccupancyMap | None
    scan: ScanStats
    occlusion: PriorStats | None
    transparency: PriorStats | None
    seconds: dict = field(default_factory=dict)


def build_map(points, origin, table, object_points, shadow_points, params: MapParams | None = None,
              occlusion: bool = True, transparency: bool = True, keep_before: bool = False) -> MapResult:
    """Kinect inverse model, then the occlusion prior (eq. 5.1), then the transparency prior (eq. 5.2).

    Parameters
    ----------
    points : array_like, shape (H, W, 3) or (N, 3)
        The cloud in the world frame [m] (organized: NaN = no return).
    origin : array_like, shape (3,)
        Camera centre [m].
    table : array_like, shape (4,)
        Table plane (a, b, c, d), normal toward the camera.
    object_points : array_like, shape (M, 3)
        The object's points [m] (the cluster); M = 0 skips both priors.
    shadow_points : array_like, shape (K, 3)
        Table-shadow points [m]; K = 0 skips the transparency prior.
    params : MapParams, optional
        ``MapParams()`` (the thesis text) by default.
    occlusion, transparency : bool
        Apply that prior.
    keep_before : bool
        Also return the map before the priors (a second insertion of the frame).

    Returns
    -------
    MapResult

    Raises
    ------
    ValueError
        A bad array or parameter (named).
    """
    params = params or MapParams()
    t0 = time.perf_counter()
    m = OccupancyMap(params)
    scan = m.insert_scan(points, origin)
    t1 = time.perf_counter()
    obj = np.asarray(object_points, dtype=float).reshape(-1, 3)
    shadows = np.asarray(shadow_points, dtype=float).reshape(-1, 3)
    before = None
    if keep_before:
        before = OccupancyMap(params)
        before.insert_scan(points, origin)
    t2 = time.perf_counter()
    occ = m.apply_occlusion_prior(origin, table, obj) if occlusion and len(obj) else None
    t3 = time.perf_counter()
    trans = (m.apply_transparency_prior(origin, table, obj, shadows)
             if transparency and len(obj) and len(shadows) else None)
    t4 = time.perf_counter()
    seconds = {"scan": t1 - t0, "occlusion": t3 - t2, "transparency": t4 - t3, "total": (t1 - t0) + (t4 - t2)}
    return MapResult(m, before, scan, occ, trans, seconds)


def simulated_inputs(scene, frame, target: int = 0) -> MapInputs:
    """Map inputs for a :mod:`pretouch.world` frame from the simulator's ground truth.

    The object's points are the valid pixels labelled ``target``; the shadow points are where
    the camera rays of the no-return pixels whose ray meets the table top (label table, or
    an object whose surface returned nothing, as glass does) cross the table plane.

    Parameters
    ----------
    scene : Scene
    frame : DepthFrame
        Captured from ``scene.camera_pose()``.
    target : int
        Object index.

    Returns
    -------
    MapInputs
    """
    pts = frame.world_points()
    origin = frame.pose[:3, 3].copy()
    h = float(scene.table_height)
    table = np.array([0.0, 0.0, 1.0, -h])
    valid = np.isfinite(pts[..., 0])
    obj = pts[valid & (frame.labels == target)]
    # Camera rays of the no-return pixels, through the pixel centres (pinhole intrinsics).
    v, u = np.nonzero(~valid & (frame.labels != -2))
    intr = _intrinsics(frame)
    d_cam = np.stack([(u - intr[2]) / intr[0], (v - intr[3]) / intr[1], np.ones_like(u, dtype=float)], axis=1)
    d = d_cam @ frame.pose[:3, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (h - origin[2]) / d[:, 2]
    hit = np.isfinite(t) & (t > 0)
    shadow = origin + t[hit, None] * d[hit]
    cx, cy = scene.table_center
    sx, sy = scene.table_size
    on_table = (np.abs(shadow[:, 0] - cx) <= sx / 2) & (np.abs(shadow[:, 1] - cy) <= sy / 2)
    return MapInputs(pts, origin, table, obj, shadow[on_table])


def _intrinsics(frame) -> tuple[float, float, float, float]:
    """(fx, fy, cx, cy) [px] recovered from the frame's valid pixels (x / z and y / z are linear in u, v)."""
    p = frame.points
    valid = np.isfinite(p[..., 2]) & (p[..., 2] > 0)
    v, u = np.nonzero(valid)
    a = p[v, u, 0] / p[v, u, 2]
    b = p[v, u, 1] / p[v, u, 2]
    ku, cu = np.polyfit(u, a, 1)
    kv, cv = np.polyfit(v, b, 1)
    return 1.0 / ku, 1.0 / kv, -cu / ku, -cv / kv


@dataclass
class SceneMap:
    """:func:`scene_map`'s result: the inputs, the built map, and the coverage of the target's
    true volume before and after the priors (:class:`pretouch.mapping.coverage.Coverage`)."""

    inputs: MapInputs
    result: MapResult
    coverage_before: object
    coverage_after: object


def scene_map(scene, target: int = 0, seed: int = 1, params: MapParams | None = None) -> SceneMap:
    """One simulated Kinect frame of ``scene`` through :func:`build_map`, with coverage.

    Parameters
    ----------
    scene : Scene
    target : int
        The object whose priors and coverage are computed.
    seed : int
        Camera noise seed.
    params : MapParams, optional
    """
    from ..world import KinectCamera
    from .coverage import coverage, object_cells

    world = scene.build_world()
    frame = KinectCamera().capture(world, scene.camera_pose(), seed=seed)
    inputs = simulated_inputs(scene, frame, target)
    result = build_map(inputs.points, inputs.origin, inputs.table, inputs.object_points, inputs.shadow_points,
                       params=params, keep_before=True)
    truth = object_cells(world, target, result.map.resolution)
    return SceneMap(inputs, result, coverage(result.before, truth, scene.table_height),
                    coverage(result.map, truth, scene.table_height))
