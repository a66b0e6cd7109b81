"""One pretouch-assisted grasping trial (thesis 4.2.3), a pure function of its inputs.

scene (seeded position, yaw and camera noise) -> Kinect capture -> tabletop segmentation
-> the cluster planner on the camera cluster, or on the point cloud server's cloud after
the pretouch motion planner -> the first reachable grasp executed against the true
geometry -> a :class:`TrialRecord`. The same (object, condition, W, seed) gives the same
record. :func:`run_trial_weights` probes once and plans for several W (the same probe points
for every W: the W sweep compares W alone).

Each record also measures the thesis's qualitative claim (off-centre grasps without
pretouch, centred with it, thesis 4.2.3): the planned grasp's fingertip centre and the
planner's fitted box centre against the object's true centre (x-y).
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
from ..world.gripper import FINGERTIP_X
from .probe import ProbeParams, plan_and_probe
from .server import PointCloudServer

#: The thesis's four objects (Fig. 4.4); the Lego brick stands behind another brick.
OBJECTS = ("coke_bottle", "lego_brick", "milk_box", "snapple_bottle")
CONDITIONS = ("camera", "pretouch")
#: Nominal target position [m] (world x-y) and the seeded jitter around it [m].
NOMINAL_XY = (0.05, 0.0)
POSITION_JITTER = 0.02
#: Centre distance of the Lego brick's blocker, toward the camera [m]: with the blocker's
#: 1.6 cm half depth and the target's at most 3.6 cm (a 6.4 x 3.2 cm brick at any yaw), the
#: gap is 3.8-5.8 cm, over the segmentation's 3 cm cluster tolerance (docs/decisions.md A8).
BLOCKER_DISTANCE = 0.09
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
        "crushed", "loose_part"), or "no_cluster" / "no_grasp" when perception or planning gave nothing.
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
    grasp_offset : float
        x-y distance from the executed grasp's fingertip centre to the object's true centre
        [m] (NaN without a grasp).
    closing_offset : float
        Its component along the closing direction (horizontal part) [m]: how far off the
        middle between the fingers the object sits (NaN without a grasp).
    box_offset : float
        x-y distance from the planner's fitted box centre to the true centre [m].
    true_center : ndarray, shape (3,)
        Centre of the target's axis-aligned world bounds [m] (the bottles' axis, the boxes'
        centre: the shapes are symmetric).
    cluster : ndarray, shape (N, 3)
        The camera's cluster of the target [m].
    box_corners : ndarray, shape (8, 3)
        The planner's fitted box [m] (empty without a plan).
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
    grasp_offset: float = math.nan
    closing_offset: float = math.nan
    box_offset: float = math.nan
    true_center: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    cluster: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    box_corners: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))


def trial_scene(obj: str, seed: int):
    """The trial's scene: ``obj`` near :data:`NOMINAL_XY`, seeded jitter and yaw; the Lego
    brick with a blocking brick :data:`BLOCKER_DISTANCE` in front of it (toward the camera),
    turned across the approach (90 +- 10 degrees): a wall that bars a front grasp, far enough
    that the segmentation's 3 cm cluster tolerance keeps the two bricks apart."""
    if obj not in OBJECTS:
        raise InputError(f"object must be one of {OBJECTS}, got {obj!r}")
    rng = np.random.default_rng([_checks.seed("seed", seed), 42])
    x, y = np.asarray(NOMINAL_XY) + rng.uniform(-POSITION_JITTER, POSITION_JITTER, 2)
    objects = [{"kind": obj, "name": "target", "position": [float(x), float(y)],
                "yaw": float(rng.uniform(-180, 180))}]
    if obj == "lego_brick":
        objects.append({"kind": "lego_brick", "name": "blocker", "position": [float(x) - BLOCKER_DISTANCE, float(y)],
                        "yaw": float(90.0 + rng.uniform(-10, 10))})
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


def true_center(world, index: int = 0) -> np.ndarray:
    """Centre of object ``index``'s axis-aligned world bounds over all its parts [m]."""
    v = np.vstack([np.asarray(world.world_mesh(index, p)[0]) for p in range(world.part_count(index))])
    return 0.5 * (v.min(axis=0) + v.max(axis=0))


def box_corners(box) -> np.ndarray:
    """(8, 3) corners of a planner's ``ObjectBox`` in the world [m]."""
    lo, hi = np.asarray(box.min, float), np.asarray(box.max, float)
    c = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    T = np.asarray(box.object_to_cloud, float)
    return c @ T[:3, :3].T + T[:3, 3]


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
    return run_trial_weights(obj, condition, (weight,), seed, probe_params=probe_params)[0]


def run_trial_weights(obj: str, condition: str, weights=(1, 5, 10, 20), seed: int = 0, *,
                      probe_params: ProbeParams | None = None) -> list[TrialRecord]:
    """One trial planned for each W in ``weights``, probing once: record k is
    ``run_trial(obj, condition, weights[k], seed)``.

    Parameters
    ----------
    obj, condition, seed, probe_params
        As :func:`run_trial`.
    weights : sequence of int
        The W values (each >= 1; for "camera" W does not enter, each record is the same
        but for ``weight``).

    Returns
    -------
    list of TrialRecord
        One per W, in order.
    """
    if condition not in CONDITIONS:
        raise InputError(f"condition must be one of {CONDITIONS}, got {condition!r}")
    seed = _checks.seed("seed", seed)
    weights = list(weights)
    for w in weights:
        if isinstance(w, bool) or not isinstance(w, (int, np.integer)) or w < 1:
            raise InputError(f"weight must be an integer >= 1, got {w!r}")
    weights = [int(w) for w in weights]
    if not weights:
        raise InputError("weights must hold at least one W, got none")
    scene = trial_scene(obj, seed)
    world = scene.build_world()
    centre = true_center(world, 0)
    frame = KinectCamera().capture(world, scene.camera_pose(), seed=seed)
    points = frame.world_points().reshape(-1, 3)
    seg = segment_tabletop(points, sensor_origin=scene.camera_eye, seed=seed)
    cluster = target_cluster(points, seg, NOMINAL_XY)
    records = [TrialRecord(obj, condition, w, seed, true_center=centre) for w in weights]
    if cluster is None or len(cluster) < 5:
        for rec in records:
            rec.outcome, rec.reason = "no_cluster", seg.reason or "no object cluster"
            if cluster is not None:
                rec.cluster = cluster
        return records
    seq = None
    if condition == "pretouch":
        seq = plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, params=probe_params,
                             seed=seed, reach={"shoulder": list(scene.shoulder)})
    for rec in records:
        rec.cluster = cluster
        server = PointCloudServer(cluster, rec.weight)
        if seq is not None:
            server.add(seq.points)
            _probe_summary(rec, seq)
        _plan_and_grasp(rec, server.cloud(), world, scene, seed, centre)
    return records


def _probe_summary(rec: TrialRecord, seq) -> None:
    moving = [p for p in seq.probes if p.sim_time > 0]
    rec.n_probes = len(seq.probes)
    rec.n_points = len(seq.points)
    rec.probe_points = seq.points
    rec.probe_outcomes = {}
    for p in seq.probes:
        rec.probe_outcomes[p.outcome] = rec.probe_outcomes.get(p.outcome, 0) + 1
    if seq.probes:
        rec.time_per_probe = float(np.mean([p.wall_time for p in seq.probes]))
    if moving:
        rec.sim_time_per_probe = float(np.mean([p.sim_time for p in moving]))


def _plan_and_grasp(rec: TrialRecord, cloud, world, scene, seed: int, centre) -> None:
    plan = plan_grasps(cloud, seed=seed % 2**32)
    rec.box_corners = box_corners(plan.box)
    rec.box_offset = float(np.linalg.norm(rec.box_corners.mean(axis=0)[:2] - centre[:2]))
    for g in plan.grasps:
        if reach_check(g.wrist, shoulder=list(scene.shoulder)) == "" and \
                reach_check(g.pregrasp, shoulder=list(scene.shoulder)) == "":
            r = grasp(world, np.asarray(g.wrist), 0, shoulder=scene.shoulder)
            rec.success, rec.outcome, rec.reason = bool(r.success), r.outcome, r.reason
            rec.grasp_wrist, rec.grasp_family = np.asarray(g.wrist), g.family
            tip = rec.grasp_wrist[:3, 3] + FINGERTIP_X * rec.grasp_wrist[:3, 0]
            d = (tip - centre)[:2]
            rec.grasp_offset = float(np.linalg.norm(d))
            y = rec.grasp_wrist[:2, 1]
            # A closing axis near vertical has no horizontal part: the x-y offset is all lateral.
            rec.closing_offset = float(abs(d @ y) / np.linalg.norm(y)) if np.linalg.norm(y) > 1e-6 \
                else rec.grasp_offset
            return
    rec.outcome, rec.reason = "no_grasp", f"none of {len(plan.grasps)} grasps within reach"
