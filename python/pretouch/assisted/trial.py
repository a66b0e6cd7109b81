"""One pretouch-assisted grasping trial (thesis 4.2.3), a pure function of its inputs.

scene (seeded position, yaw and camera noise) -> Kinect capture -> tabletop segmentation
-> the cluster planner on the camera cluster, or on the point cloud server's cloud after
the pretouch motion planner -> the first reachable grasp executed against the true
geometry -> a :class:`TrialRecord`. The same (object, condition, W, seed) gives the same
record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import _checks
from ..errors import InputError
from ..grasping import plan_grasps, reach_check
from ..perception import segment_tabletop
from ..world import KinectCamera, grasp, parse_scene
from .probe import ProbeParams, plan_and_probe
from .server import PointCloudServer

#: The thesis's four objects (Fig. 4.4); the Lego brick stands behind another brick.
OBJECTS = ("coke_bottle", "lego_brick", "milk_box", "snapple_bottle")
CONDITIONS = ("camera", "pretouch")
#: Nominal target position [m] (world x-y) and the seeded jitter around it [m].
NOMINAL_XY = (0.05, 0.0)
POSITION_JITTER = 0.02
#: Clusters whose centroids lie this close (x-y) to the nearest one are the same object
#: (a transparent bottle splits into label and cap) [m].
MERGE_RADIUS = 0.04


@dataclass
class TrialRecord:
    """The outcome of one trial.

    Attributes
    ----------
    object, condition : str
    weight : int
        W of the pretouch points.
    seed : int
    success : bool
    outcome : str
        The grasp's outcome ("success", "unreachable", "collision", "miss", "slip",
        "crushed"), or "no_cluster" / "no_grasp" when perception or planning gave nothing.
    reason : str
    n_probes : int
    n_points : int
        Pretouch points detected (each once).
    time_per_probe : float
        Mean computing time per probe [s] (NaN without probes).
    sim_time_per_probe : float
        Mean simulated probe duration [s] (NaN without probes).
    probe_outcomes : dict
        Count per probe outcome.
    probe_points : ndarray, shape (K, 3)
        [m]
    grasp_wrist : ndarray, shape (4, 4) or None
    grasp_family : str
    """

    object: str
    condition: str
    weight: int
    seed: int
    success: bool = False
    outcome: str = ""
    reason: str = ""
    n_probes: int = 0
    n_points: int = 0
    time_per_probe: float = math.nan
    sim_time_per_probe: float = math.nan
    probe_outcomes: dict = field(default_factory=dict)
    probe_points: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    grasp_wrist: np.ndarray | None = None
    grasp_family: str = ""


def trial_scene(obj: str, seed: int):
    """The trial's scene: ``obj`` near :data:`NOMINAL_XY`, seeded jitter and yaw; the Lego
    brick with a blocking brick 8 cm in front of it (toward the camera)."""
    if obj not in OBJECTS:
        raise InputError(f"object must be one of {OBJECTS}, got {obj!r}")
    rng = np.random.default_rng([_checks.seed("seed", seed), 42])
    x, y = np.asarray(NOMINAL_XY) + rng.uniform(-POSITION_JITTER, POSITION_JITTER, 2)
    objects = [{"kind": obj, "name": "target", "position": [float(x), float(y)],
                "yaw": float(rng.uniform(-180, 180))}]
    if obj == "lego_brick":
        objects.append({"kind": "lego_brick", "name": "blocker", "position": [float(x) - 0.08, float(y)],
                        "yaw": float(rng.uniform(-10, 10))})
    return parse_scene({"objects": objects})


def target_cluster(points: np.ndarray, segmentation, near_xy) -> np.ndarray | None:
    """The cluster nearest ``near_xy`` (x-y) merged with clusters within
    :data:`MERGE_RADIUS` of it; None when there is none."""
    if not segmentation.objects:
        return None
    cents = np.array([np.asarray(o.centroid)[:2] for o in segmentation.objects])
    first = int(np.argmin(np.linalg.norm(cents - np.asarray(near_xy), axis=1)))
    keep = np.linalg.norm(cents - cents[first], axis=1) <= MERGE_RADIUS
    idx = np.concatenate([np.asarray(o.indices) for o, k in zip(segmentation.objects, keep) if k])
    return points[idx]


def run_trial(obj: str, condition: str, weight: int = 10, seed: int = 0, *,
              probe_params: ProbeParams | None = None) -> TrialRecord:
    """One trial; the same arguments give the same record.

    Parameters
    ----------
    obj : str
        One of :data:`OBJECTS`.
    condition : {"camera", "pretouch"}
        Plan on the camera cluster alone, or after the pretouch motion planner.
    weight : int
        W of each pretouch point (>= 1).
    seed : int
        Scene, camera noise, segmentation and probe readings all derive from it.
    probe_params : ProbeParams, optional

    Returns
    -------
    TrialRecord
    """
    if condition not in CONDITIONS:
        raise InputError(f"condition must be one of {CONDITIONS}, got {condition!r}")
    seed = _checks.seed("seed", seed)
    rec = TrialRecord(obj, condition, weight, seed)
    scene = trial_scene(obj, seed)
    world = scene.build_world()
    frame = KinectCamera().capture(world, scene.camera_pose(), seed=seed)
    points = frame.world_points().reshape(-1, 3)
    seg = segment_tabletop(points, sensor_origin=scene.camera_eye, seed=seed)
    cluster = target_cluster(points, seg, NOMINAL_XY)
    server = PointCloudServer(cluster if cluster is not None else np.empty((0, 3)), weight)
    if cluster is None or len(cluster) < 5:
        rec.outcome, rec.reason = "no_cluster", seg.reason or "no object cluster"
        return rec
    if condition == "pretouch":
        seq = plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, params=probe_params,
                             seed=seed, reach={"shoulder": list(scene.shoulder)})
        server.add(seq.points)
        moving = [p for p in seq.probes if p.sim_time > 0]
        rec.n_probes = len(seq.probes)
        rec.n_points = len(seq.points)
        rec.probe_points = seq.points
        for p in seq.probes:
            rec.probe_outcomes[p.outcome] = rec.probe_outcomes.get(p.outcome, 0) + 1
        if seq.probes:
            rec.time_per_probe = float(np.mean([p.wall_time for p in seq.probes]))
        if moving:
            rec.sim_time_per_probe = float(np.mean([p.sim_time for p in moving]))
    plan = plan_grasps(server.cloud(), seed=seed % 2**32)
    for g in plan.grasps:
        if reach_check(g.wrist, shoulder=list(scene.shoulder)) == "" and \
                reach_check(g.pregrasp, shoulder=list(scene.shoulder)) == "":
            r = grasp(world, np.asarray(g.wrist), 0, shoulder=scene.shoulder)
            rec.success, rec.outcome, rec.reason = bool(r.success), r.outcome, r.reason
            rec.grasp_wrist, rec.grasp_family = np.asarray(g.wrist), g.family
            return rec
    rec.outcome, rec.reason = "no_grasp", f"none of {len(plan.grasps)} grasps within reach"
    return rec
