"""The pretouch motion planner of thesis 4.2.1.

An elliptic cylinder is fitted to the segmented cluster (:func:`fit_ellipse`). The first
probe is at the farthest reachable point of the unseen side (the ellipse point farthest
from the camera whose start pose the arm reaches); the fingertip's seashell sensor
approaches along that point's inward normal at constant speed (:func:`pretouch.world.approach`),
and where it detects (frequency below the threshold) the point at the gap the reading means
(:meth:`PipeAudioModel.distance`) is added. The probe then lowers by a fixed step, down to
the lowest height at which the palm clears the table, moves back to the start height and
steps along the ellipse toward the camera, until a new point lies within ``meet_distance``
of the camera's cloud (or the half periphery is covered).

Each probe's axis is the fitted ellipse's inward normal at that probe, so the probe
follows a curved surface. With the pad-mounted pipe (``ProbeParams.mount`` "pad", the
default here) the sensor sits on the pad, 23.5 mm in front of the palm, and the object
must pass between the fingers; for a round object wider than that the palm would meet the
body, so the probe's axis tilts off the normal, toward the palm's side, by the least angle
at which the palm clears the fitted ellipse (docs/decisions.md A3). With the tip-mounted pipe of chapter 5's probes ("tip";
F20, A12) the hand moves fingertips first along the normal, the left finger's pipe on it,
untilted. What the fit misses, the true-geometry collision check of the approach catches:
such a probe stops with outcome "collision".
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .. import _checks
from ..errors import InputError
from ..grasping import reach_check, tip_pipe_wrist
from ..world import sensors as S
from ..world.gripper import FINGERTIP_X, PALM_FRONT, Gripper, grasp_pose
from .ellipse import Ellipse, complete_depth, fit_ellipse

_GRIPPER_PARAMS = S._w.GripperParams()
#: How far the palm's front face is behind the fingertip (sensor) along the approach [m].
PALM_SETBACK = FINGERTIP_X - PALM_FRONT
#: Palm half height [m]: the fingertip may go no lower than this plus ``table_clearance``.
PALM_HALF_Z = _GRIPPER_PARAMS.palm_half_z


@dataclass
class ProbeParams:
    """The probe planner's settings (SI units).

    Attributes
    ----------
    start_gap : float
        Sensor-to-ellipse distance at each probe's start, along its axis [m]: 0.02
        (the fit of a camera arc can be centimetres short of the true surface).
    overshoot : float
        Travel past the fitted ellipse before the probe gives up [m] ("distance"): 0.02.
    z_step : float
        Lowering step between probes at one periphery position [m]: 0.02.
    top_margin : float
        First probe height below the cluster's top [m]: 0.01.
    table_clearance : float
        Lowest probe height above the palm's reach of the table [m]: 0.005.
    arc_step : float
        Step along the periphery between probe columns [m]: 0.02.
    meet_distance : float
        A new point this close to a camera point ends the sequence [m]: 0.01.
    max_probes : int
        Give up after this many probes: 40.
    opening : float
        Pad separation while probing [m]: 0.09, the widest.
    palm_margin : float
        Clearance kept between the palm's front and the fitted ellipse [m]: 0.001 (each
        millimetre more tilts a 3.3 cm bottle's probe about 2 degrees further, which brings
        the finger's front edge nearer the label, docs/decisions.md A4).
    max_tilt : float
        Largest tilt of the probe's axis off the normal [rad]: 40 deg.
    fit_margin : float
        The palm clears the fitted ellipse grown by this [m]: 0 (the depth-completed fit
        is within 2 mm on the bottles, docs/decisions.md A2; 5 mm tilted Coke bottle probes
        to 29 degrees, where every probe collided).
    backoff_step, max_backoffs : float, int
        A start pose in collision moves along the axis by ``backoff_step`` [m] (0.01), at
        most ``max_backoffs`` (2) times, before the probe is recorded "blocked": outward
        when the palm or the sensor's pad collides, inward when the far (right) pad does
        (the pad mount; the tip mount's hand is all behind its fingertips: outward).
    mount : {"pad", "tip"}
        Where the seashell pipe is (:func:`pretouch.world.seashell_geometry`'s ``mount``):
        "pad" (the default), on the pad face, the hand straddling the object (A3); "tip"
        (chapter 5's, docs/decisions.md F20 and A12), on the finger's end face, the hand
        approaching fingertips first along the normal.
    speed : float, optional
        Approach speed [m/s]; the deployed 0.2 mm per reading when None.
    sensing_range : float, optional
        The seashell sensor is simulated only where the pipe is within this of a surface
        [m] (:data:`pretouch.world.sensors.SENSING_RANGE`, 10 mm; docs/decisions.md A9);
        None: along each probe's whole path (7 x slower on a bottle).
    """

    start_gap: float = 0.02
    overshoot: float = 0.02
    z_step: float = 0.02
    top_margin: float = 0.01
    table_clearance: float = 0.005
    arc_step: float = 0.02
    meet_distance: float = 0.01
    max_probes: int = 40
    opening: float = 0.09
    palm_margin: float = 0.001
    max_tilt: float = math.radians(40.0)
    fit_margin: float = 0.0
    backoff_step: float = 0.01
    max_backoffs: int = 2
    speed: float | None = None
    sensing_range: float | None = S.SENSING_RANGE
    mount: str = "pad"

    def validate(self) -> "ProbeParams":
        for n in ("start_gap", "overshoot", "z_step", "arc_step", "meet_distance", "max_tilt"):
            _checks.positive_float(n, getattr(self, n))
        _checks.positive_float("backoff_step", self.backoff_step)
        _checks.positive_int("max_backoffs", self.max_backoffs, minimum=0)
        for n in ("top_margin", "table_clearance", "palm_margin", "fit_margin"):
            _checks.non_negative_float(n, getattr(self, n))
        _checks.positive_int("max_probes", self.max_probes)
        if not 0 < self.opening <= _GRIPPER_PARAMS.max_opening:
            raise InputError(f"opening must be in (0, {_GRIPPER_PARAMS.max_opening}], got {self.opening}")
        if self.speed is not None:
            _checks.positive_float("speed", self.speed)
        if self.mount not in S.SEASHELL_MOUNTS:
            raise InputError(f"mount must be one of {S.SEASHELL_MOUNTS}, got {self.mount!r}")
        if self.sensing_range is not None:
            _checks.positive_float("sensing_range", self.sensing_range)
        return self


@dataclass
class Probe:
    """One probe's outcome.

    Attributes
    ----------
    theta : float
        Ellipse parameter of the probe [rad].
    height : float
        Sensor height [m], world z.
    axis : ndarray, shape (3,)
        The sensor's travel direction (inward, horizontal).
    tilt : float
        Angle of ``axis`` off the ellipse's inward normal [rad].
    start_wrist : ndarray, shape (4, 4)
    outcome : str
        "seashell" (detected), "collision" (the gripper would have hit: stopped by the
        collision check), "distance" (nothing within the overshoot), "unreachable" or
        "blocked" (the start pose is out of reach or in collision; no motion).
    point : ndarray, shape (3,) or None
        The surface point the reading gives [m].
    frequency : float
        The stopping reading [Hz] (NaN without one).
    gap : float
        The gap that reading means [m] (NaN without one).
    travel : float
        Sensor travel [m].
    backoffs : int
        Backoff steps the start moved out of a collision: positive outward (the palm or the
        sensor's pad was in collision), negative inward (the far pad was).
    sim_time : float
        Simulated duration of the motion [s].
    wall_time : float
        Computing time of the probe [s].
    """

    theta: float
    height: float
    axis: np.ndarray
    tilt: float
    start_wrist: np.ndarray
    outcome: str
    point: np.ndarray | None = None
    frequency: float = math.nan
    gap: float = math.nan
    travel: float = 0.0
    backoffs: int = 0
    sim_time: float = 0.0
    wall_time: float = 0.0


@dataclass
class ProbeSequence:
    """A probing sequence: the ellipse probed around (the fit, depth-completed), the fit
    itself, every probe, the points, why it ended ("met_camera_cloud", "half_periphery",
    "max_probes", "unreachable") and the computing time per stage [s]."""

    ellipse: Ellipse
    fitted: Ellipse
    probes: list[Probe] = field(default_factory=list)
    end_reason: str = ""
    stage_times: dict = field(default_factory=dict)

    @property
    def points(self) -> np.ndarray:
        """(K, 3) the detected points [m], each once."""
        pts = [p.point for p in self.probes if p.point is not None]
        return np.array(pts) if pts else np.empty((0, 3))


def _support_min(e: Ellipse, u: np.ndarray) -> float:
    """min over the ellipse of u . q for a unit 2-vector u."""
    ax = np.array([math.cos(e.angle), math.sin(e.angle)])
    bx = np.array([-ax[1], ax[0]])
    return float(e.center @ u - math.hypot(e.semi_axes[0] * (u @ ax), e.semi_axes[1] * (u @ bx)))


def probe_frame(e: Ellipse, theta: float, params: ProbeParams):
    """The probe's axis and wrist axes at ellipse parameter ``theta``.

    Returns (sensor_xy (2,), axis (2,) inward travel, x (2,) the wrist's approach, tilt [rad]),
    or None when no tilt up to ``max_tilt`` clears the palm. The tip mount's probe is the
    normal itself: the approach along it, no tilt.
    """
    p, n = e.point(theta), e.normal(theta)
    if params.mount == "tip":
        return p + params.start_gap * n, -n, -n, 0.0
    t = np.array([-n[1], n[0]])
    grown = Ellipse(e.center, e.semi_axes + params.fit_margin, e.angle)
    best = None
    for tilt in np.arange(0.0, params.max_tilt + 1e-9, math.radians(1.0)):
        for s in (1.0, -1.0):
            # x (the approach) turns from the tangent s t into the object (-n), so the palm
            # behind the fingertip swings out of the body; y (the sensor looks along -y)
            # turns with it, from n toward s t.
            x = math.cos(tilt) * s * t - math.sin(tilt) * n
            y = math.cos(tilt) * n + math.sin(tilt) * s * t
            sensor = p + params.start_gap * y
            # The palm's front plane must stay behind the whole ellipse.
            if x @ sensor - PALM_SETBACK + params.palm_margin <= _support_min(grown, x):
                best = (sensor, -y, x, float(tilt))
                break
        if best is not None:
            return best
    return None


def _probe_wrist(sensor_xy, axis2, x2, z: float, params: ProbeParams) -> np.ndarray:
    """The wrist that puts the sensing pipe at (sensor_xy, z) with the approach x2: the
    left pad's pipe looking along the closing direction (pad mount), or the left finger's
    end-face pipe looking along the approach (tip mount; x2 is then the axis), level."""
    axis = np.r_[axis2, 0.0]
    if params.mount == "pad":
        return grasp_pose(np.r_[sensor_xy, z] + 0.5 * params.opening * axis, np.r_[x2, 0.0], -axis)
    return tip_pipe_wrist(np.r_[sensor_xy, z], np.r_[x2, 0.0], params.opening)


def _camera_xy(camera_position) -> np.ndarray:
    c = np.asarray(camera_position, float)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise InputError(f"camera_position must be a finite 3-vector, got {camera_position!r}")
    return c[:2]


def plan_and_probe(world, cluster, camera_position, table_height: float, *, params: ProbeParams | None = None,
                   sensor: S.SeashellSensor | None = None, seed: int = 0,
                   reach: dict | None = None, ellipse: Ellipse | None = None) -> ProbeSequence:
    """Runs the pretouch motion planner on a segmented cluster.

    Parameters
    ----------
    world : pretouch.world.World
        The true scene the probes move in.
    cluster : array_like, shape (N, 3)
        The camera's cluster of the object [m], world frame, z up (N >= 5).
    camera_position : array_like, shape (3,)
        Where the camera is [m]: the unseen side is the side away from it.
    table_height : float
        Table top, world z [m].
    params : ProbeParams, optional
    sensor : SeashellSensor, optional
        The fingertip sensor (``SeashellSensor()``: the world's default, read through the
        calibrated signal chain ``SimChainModel``). The gap a reading means is
        ``PipeAudioModel.distance`` (the same cavity model) before a large face.
    seed : int
        Probe k reads with seed ``seed`` + k: the same seed, the same sequence.
    reach : dict, optional
        Keyword arguments of :func:`pretouch.grasping.reach_check`.
    ellipse : Ellipse, optional
        Probe around this ellipse instead of the cluster's fit (the cluster still gives
        the heights and the meeting test).

    Returns
    -------
    ProbeSequence
    """
    t0 = time.perf_counter()
    params = (params or ProbeParams()).validate()
    seed = _checks.seed("seed", seed)
    cloud = np.asarray(cluster, float)
    cam = _camera_xy(camera_position)
    fitted = fit_ellipse(cloud)
    e = complete_depth(fitted, cam, cloud) if ellipse is None else ellipse
    reach = reach or {}
    sensor = sensor or S.SeashellSensor(geometry={"mount": params.mount})
    if sensor.geometry.get("mount", "pad") != params.mount:
        raise InputError(f"sensor's mount {sensor.geometry.get('mount', 'pad')!r} does not fit params.mount "
                         f"{params.mount!r} (SeashellSensor(geometry={{'mount': ...}}))")
    reader = sensor.model if hasattr(sensor.model, "distance") else S.PipeAudioModel()
    top = float(np.max(cloud[:, 2])) - params.top_margin
    bottom = float(table_height) + PALM_HALF_Z + params.table_clearance
    if top < bottom:
        top = bottom
    heights = np.arange(top, bottom - 1e-9, -params.z_step) if top > bottom else np.array([top])
    tree = cKDTree(cloud)
    seq = ProbeSequence(e, fitted)
    seq.stage_times["fit"] = time.perf_counter() - t0

    # The farthest reachable point of the unseen side: candidates farthest from the camera first.
    cand = np.linspace(-math.pi, math.pi, 72, endpoint=False)
    dist = np.linalg.norm(e.point(cand) - cam, axis=1)
    theta0 = None
    for th in cand[np.argsort(-dist)]:
        f = probe_frame(e, th, params)
        if f is None:
            continue
        sxy, axis, x, _ = f
        if reach_check(_probe_wrist(sxy, axis, x, heights[0], params), **reach) == "":
            theta0 = float(th)
            break
    if theta0 is None:
        seq.end_reason = "unreachable"
        seq.stage_times["total"] = time.perf_counter() - t0
        return seq
    # Step toward the camera: the direction in which the distance to the camera falls.
    d_plus = np.linalg.norm(e.point(theta0 + 0.1) - cam)
    d_minus = np.linalg.norm(e.point(theta0 - 0.1) - cam)
    direction = 1.0 if d_plus < d_minus else -1.0
    theta = theta0
    swept = 0.0
    k = 0
    t_motion = 0.0
    while True:
        frame = probe_frame(e, theta, params)
        met = False
        for z in heights:
            if k >= params.max_probes:
                seq.end_reason = "max_probes"
                break
            tp = time.perf_counter()
            if frame is None:
                seq.probes.append(Probe(theta, float(z), np.zeros(3), math.nan, np.eye(4), "blocked"))
                break
            sxy, axis2, x2, tilt = frame
            axis = np.r_[axis2, 0.0]
            wrist = _probe_wrist(sxy, axis2, x2, float(z), params)
            probe = Probe(theta, float(z), axis, tilt, wrist, "")
            shift = 0
            for _ in range(params.max_backoffs + 1):
                probe.start_wrist = wrist.copy()
                probe.start_wrist[:3, 3] -= shift * params.backoff_step * axis
                probe.backoffs = shift
                if reach_check(probe.start_wrist, **reach) != "":
                    probe.outcome = "unreachable"
                    break
                hit = Gripper().collision(world, probe.start_wrist, params.opening)
                probe.outcome = "blocked" if hit else ""
                if not probe.outcome:
                    break
                # The right pad is 9 cm in along the axis, past the object's near side: where
                # it is in the object (a deep box), the start moves in, toward the unseen side;
                # the palm or the sensor's pad in the object: out (docs/decisions.md A6).
                way = -1 if (hit[0] == "right_finger" and params.mount == "pad") else 1
                if shift * way < 0:
                    break  # it moved the other way, out of the other collision, into this one
                shift += way
            if not probe.outcome:
                m = S.approach(world, probe.start_wrist, axis, speed=params.speed, opening=params.opening,
                               sensors=[sensor], seed=seed + k, sensing_range=params.sensing_range,
                               max_distance=params.start_gap + params.overshoot + probe.backoffs * params.backoff_step)
                probe.outcome = m.stop_reason
                probe.travel, probe.sim_time = m.travel, m.stop_time
                if m.stop_reason == "seashell":
                    f = float(m.logs["seashell"]["frequency"][-1])
                    probe.frequency = f
                    probe.gap = reader.distance(f)
                    pipe = S.seashell_geometry(world, m.final_wrist, params.opening, left=True, **sensor.geometry)
                    probe.point = np.asarray(pipe.origin, float) + probe.gap * axis
            probe.wall_time = time.perf_counter() - tp
            t_motion += probe.wall_time
            seq.probes.append(probe)
            k += 1
            # The first column is where the unseen side is deepest; meeting the camera's
            # cloud counts from the next one on (a probe near the visible top meets it at once).
            if swept > 0 and probe.point is not None and tree.query(probe.point)[0] <= params.meet_distance:
                met = True
            if probe.outcome == "unreachable":
                break  # lower is out of reach too (the arm's height limit): move back up and on
        if seq.end_reason:
            break
        if met:
            seq.end_reason = "met_camera_cloud"
            break
        # The next column an arc step along the periphery.
        speed = float(np.linalg.norm(e.point(theta + 1e-4) - e.point(theta - 1e-4)) / 2e-4)
        dtheta = params.arc_step / max(speed, 1e-9)
        theta += direction * dtheta
        swept += dtheta
        if swept > math.pi:
            seq.end_reason = "half_periphery"
            break
    seq.stage_times["probes"] = t_motion
    seq.stage_times["total"] = time.perf_counter() - t0
    return seq
