"""What the loop of Algorithm 1 needs from a robot: three calls.

:class:`Robot` is the interface (a :class:`typing.Protocol`): ``capture()`` -> a depth
frame, ``probe(contact, opening)`` -> the seashell readings of one pretouch approach,
``execute(grasp)`` -> the grasp's outcome, plus a ``reach`` attribute (the arm model's
keyword arguments of :func:`pretouch.grasping.reach_check`, standing in for IK). A ROS node
offers the same three calls by wrapping its camera topic, an approach action that logs
the seashell node and a grasp action. :class:`SimulatedRobot` implements them on
:mod:`pretouch.world`: the Kinect camera, :func:`pretouch.world.approach` with a
:class:`pretouch.world.SeashellSensor` on the probing finger, and
:func:`pretouch.world.grasp`'s outcome evaluator against the true geometry.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol, runtime_checkable

import numpy as np

from .. import _checks
from ..mapping.probe import ProbeReadings, probe_readings
from ..world import KinectCamera, ReactiveParams, Scene, SeashellSensor, approach, grasp as world_grasp, move_to, \
    reactive_grasp
from ..world.gripper import GripperParams
from ..world.sensors import SEASHELL_MOUNTS, SENSING_RANGE, PipeAudioModel

__all__ = ["DepthCapture", "ProbeResult", "GraspOutcome", "Robot", "SimulatedRobot", "derive_seed",
           "tabulated_cavity_distance"]


def derive_seed(seed: int, *stream: int) -> int:
    """A 64-bit seed for sub-stream ``stream`` of ``seed`` (numpy's SeedSequence): the
    camera, each probe and each trial get independent, reproducible noise."""
    return int(np.random.SeedSequence([_checks.seed("seed", seed), *stream]).generate_state(1, np.uint64)[0])


#: Gaps of :func:`tabulated_cavity_distance`'s table: log-spaced over the bisection's
#: bracket of :meth:`PipeAudioModel.distance` (1 nm to 1 m) [m].
_TABLE_GAPS = np.geomspace(1e-9, 1.0, 4001)


@lru_cache(maxsize=1)
def tabulated_cavity_distance():
    """Hz -> m through the default fingertip cavity, as
    :func:`pretouch.mapping.probe.cavity_distance` (a large plane, no absorption), from a
    table of the cavity's f0 at 4,001 log-spaced gaps, interpolated in log gap.

    The same conversion (within 1e-5 relative, ``test_tabulated_cavity_distance``) at a
    hundredth of the cost: the exact one bisects f0 per reading, which took ~1 s of a
    probe's ~1.5 s. Built once per process (0.3 s).

    Returns
    -------
    callable
        ``distance(frequency (n,) [Hz]) -> (n,) [m]``: inf at or above the free cavity's
        f0, 0 at or below its f0 at contact, NaN for NaN.
    """
    sensor = PipeAudioModel().facing()
    f_contact, f_free = sensor.resonance_frequency(1e-9), sensor.resonance_frequency(math.inf)
    f_table = np.array([sensor.resonance_frequency(float(h)) for h in _TABLE_GAPS])
    if not np.all(np.diff(f_table) > 0):  # f0 rises strictly with the gap: interp needs it
        raise RuntimeError("the cavity's f0 is not increasing in the gap; cannot tabulate")
    log_gaps = np.log(_TABLE_GAPS)

    def distance(frequency) -> np.ndarray:
        f = np.asarray(frequency, float)
        out = np.full(f.shape, np.inf)
        finite = np.isfinite(f)
        out[~finite] = np.nan
        out[finite & (f <= f_contact)] = 0.0
        inside = finite & (f > f_contact) & (f < f_free)
        out[inside] = np.exp(np.interp(f[inside], f_table, log_gaps))
        return out

    return distance


@dataclass
class DepthCapture:
    """One depth frame.

    Attributes
    ----------
    points : ndarray, shape (H, W, 3)
        Organized cloud in the world frame (z up) [m]; NaN for no return.
    origin : ndarray, shape (3,)
        Camera centre in the world frame [m].
    """

    points: np.ndarray
    origin: np.ndarray


@dataclass
class ProbeResult:
    """One pretouch probe.

    Attributes
    ----------
    readings : ProbeReadings
        Pipe-opening positions, axes, detections and distances per seashell reading.
    stop_reason : str
        Why the approach ended: "seashell" (detected), "distance" (probe length travelled,
        nothing detected), "time", "collision", or "blocked: ..." when the start pose
        was refused (then ``readings`` is empty).
    travel : float
        Distance the sensor moved [m].
    """

    readings: ProbeReadings
    stop_reason: str
    travel: float

    @property
    def detected(self) -> bool:
        return bool(np.any(self.readings.detected))


#: The gripper's widest opening [m] (the world's C++ default); a planner's wider opening is
#: executed at this.
_MAX_OPENING = GripperParams().max_opening


@dataclass
class GraspOutcome:
    """A grasp execution: ``outcome`` in {"success", "unreachable", "collision", "miss",
    "slip", "crushed", "loose_part"} (:func:`pretouch.world.grasp`), ``reason`` in words."""

    outcome: str
    reason: str
    #: The parts the left and right pads touched ("" where none, or where the robot cannot
    #: tell: a real robot may report nothing here).
    held: tuple[str, str] = ("", "")
    #: A reactive execution's steps in words, in order ("palm contact", "left_finger
    #: contact: back 0.03 m, ...", ...; docs/decisions.md F19); empty for the planned approach.
    steps: tuple[str, ...] = ()
    #: Where a reactive execution's guarded moves met something, in order
    #: (:class:`pretouch.world.reactive.Touch`: link, point, how far short of the goal).
    touches: tuple = ()

    @property
    def success(self) -> bool:
        return self.outcome == "success"


@runtime_checkable
class Robot(Protocol):
    """The three calls of Algorithm 1's robot (and its arm model for reach checks)."""

    #: Keyword arguments of :func:`pretouch.grasping.reach_check` (shoulder [m], ...).
    reach: dict
    # Optional, so not declared (a runtime-checkable Protocol would require it): a
    # ``target_point`` attribute, the x-y [m] of the object to grasp (an operator's pick),
    # or None for the largest cluster; FrameworkParams.target_point overrides it (F22).
    # And for FrameworkParams.move_base (F24): ``standpoints``, how many base poses at
    # the table the robot can grasp from (the first is where it stands), and
    # ``move_base(i)``, which drives there and returns the (4, 4) transform from the old
    # base frame to the new one (odometry's estimate will do: it only carries an
    # operator's pick); every later call is in the new frame (a ROS node: a navigation
    # goal around the table).

    def capture(self) -> DepthCapture:
        """One depth frame of the table, world frame."""

    def probe(self, wrist, direction, left: bool, opening: float, max_distance: float | None = None) -> ProbeResult:
        """Moves the hand from ``wrist`` ((4, 4) wrist -> world, the probe's start) along
        ``direction`` ((3,) unit, world) with pad separation ``opening`` [m], the seashell
        sensor of the ``left`` (else right) fingertip reporting, and stops at a detection
        or after ``max_distance`` [m] (None: the robot's own probe length); a start pose it
        cannot take gives stop reason "blocked: ..."."""

    def execute(self, grasp, reactive: ReactiveParams | None = None) -> GraspOutcome:
        """Executes a :class:`pretouch.grasping.GraspCandidate` (its ``wrist``, ``opening``).
        With ``FrameworkParams.max_attempts`` > 1 the loop executes another grasp after a
        ``collision``: a robot offering that stops its approach at the first unexpected
        contact and leaves the object in place (docs/decisions.md F18). ``reactive``
        (F19): execute with the PR2's contact-reactive approach and these values
        (:func:`pretouch.world.reactive_grasp`; a ROS node: the reactive grasp action);
        None: the planned approach, its first contact a ``collision``."""


class SimulatedRobot:
    """:class:`Robot` on a :mod:`pretouch.world` scene.

    Parameters
    ----------
    scene : Scene
        The table, the objects, the camera and the robot's shoulder.
    target : int
        The object to grasp (index in ``scene.objects``): the one the outcome is judged
        on and, in a scene of several objects, the one the loop plans for
        (:attr:`target_point`).
    seed : int
        Every noise draw (camera frames, seashell readings) derives from it.
    camera : KinectCamera, optional
        The Kinect v1 model by default.
    sensor : {"thesis", "deployed"}
        :meth:`pretouch.world.SeashellSensor.preset` of the probing sensor.
    probe_length : float
        Longest probe travel [m] (the start is ``StabilityParams.probe_backoff``, 5 cm,
        behind the contact area, so 0.1 m goes as far past it).
    sensor_model : callable, optional
        The seashell reading model (:class:`pretouch.world.SeashellSensor`'s ``model``).
    sensing_range : float or None
        The probes' range gate [m] (:func:`pretouch.world.approach`'s ``sensing_range``,
        :data:`pretouch.world.sensors.SENSING_RANGE`, 10 mm): the seashell sensor is
        simulated only from the reading before the pipe first comes within it of a
        surface, and the readings before are the free-space readings they stand for (not
        detected, at their poses: the map gets the same misses, docs/decisions.md S1).
        None: every reading simulated, as before the gate.
    seashell_mount : {"tip", "pad"}
        Where the probing finger's pipe opens (:func:`pretouch.world.seashell_geometry`'s
        ``mount``; docs/decisions.md F20): on the finger's end face, looking along the
        approach (the thesis's tip-mounted sensor, for ``FrameworkParams.probe_pose="tip"``,
        the default), or on the pad face, looking along the closing direction (for the
        "straddle" and "levelled" probe poses).
    standpoints : {1, 2}
        Base poses the robot can grasp from (:meth:`move_base`; docs/decisions.md F24): the
        scene's, at the table's near edge, and with 2 also the far edge's, the robot
        driven round to face the scene from the other side, as far behind that edge and
        as far off the table's centre line (the scene turned 180 deg about the table's
        vertical centre axis, in the robot's frame; the table maps onto itself).
    """

    def __init__(self, scene, target: int = 0, seed: int = 0, camera: KinectCamera | None = None,
                 sensor: str = "thesis", probe_length: float = 0.1, sensor_model=None,
                 sensing_range: float | None = SENSING_RANGE, seashell_mount: str = "tip",
                 standpoints: int = 2) -> None:
        if not isinstance(scene, Scene):
            raise ValueError(f"scene must be a pretouch.world.Scene, got {type(scene).__name__}")
        if isinstance(target, bool) or not isinstance(target, numbers.Integral) \
                or not 0 <= int(target) < len(scene.objects):
            raise ValueError(f"target must index scene.objects (0..{len(scene.objects) - 1}), got {target!r}")
        if camera is not None and not isinstance(camera, KinectCamera):
            raise ValueError(f"camera must be None or a KinectCamera, got {type(camera).__name__}")
        if sensor not in ("thesis", "deployed"):
            raise ValueError(f"sensor must be 'thesis' or 'deployed', got {sensor!r}")
        if seashell_mount not in SEASHELL_MOUNTS:
            raise ValueError(f"seashell_mount must be one of {SEASHELL_MOUNTS}, got {seashell_mount!r}")
        if isinstance(standpoints, bool) or not isinstance(standpoints, numbers.Integral) or standpoints not in (1, 2):
            raise ValueError(f"standpoints must be 1 or 2, got {standpoints!r}")
        self.seashell_mount = seashell_mount
        self.standpoints = int(standpoints)
        self.standpoint = 0
        self.scene = scene
        self.target = int(target)
        self.seed = _checks.seed("seed", seed)
        self.camera = camera or KinectCamera()
        self.sensor = sensor
        self.sensor_model = sensor_model
        self.probe_length = _checks.positive_float("probe_length", probe_length)
        self.sensing_range = None if sensing_range is None else _checks.positive_float("sensing_range", sensing_range)
        self.world = scene.build_world()
        self._poses = [np.asarray(self.world.object_pose(i), float) for i in range(self.world.object_count)]
        self.reach = {"shoulder": tuple(float(v) for v in scene.shoulder)}
        self._captures = 0
        self._probes = 0

    @property
    def target_point(self) -> tuple[float, float] | None:
        """The target object's x-y [m] when the scene holds several objects (the operator's
        pick a real robot gets from its user), so that the loop plans for the object the
        outcome is judged on; None for a lone object, whose largest cluster it is (the
        deployed segmentation's rule, Table 5.1's trials; docs/decisions.md F22)."""
        if len(self.scene.objects) < 2:
            return None
        e = self.scene.objects[self.target]
        p = self._base_turn() @ np.array([e.x, e.y, 0.0, 1.0])
        return (float(p[0]), float(p[1]))

    def _base_turn(self) -> np.ndarray:
        """The scene -> robot frame transform at the current standpoint (4, 4)."""
        t = np.eye(4)
        if self.standpoint == 1:  # 180 deg about the table's vertical centre axis
            cx, cy = (float(v) for v in self.scene.table_center)
            t[:2, :2] = -np.eye(2)
            t[:2, 3] = (2.0 * cx, 2.0 * cy)
        return t

    def move_base(self, index: int) -> np.ndarray:
        """Drives to standpoint ``index`` (0: the scene's; 1: the table's far edge): the
        objects stay where they are on the table, so in the robot's frame they turn.
        Returns the (4, 4) transform from the previous base frame to the new one."""
        if isinstance(index, bool) or not isinstance(index, numbers.Integral) \
                or not 0 <= int(index) < self.standpoints:
            raise ValueError(f"index must be a standpoint, 0..{self.standpoints - 1}, got {index!r}")
        before = self._base_turn()
        self.standpoint = int(index)
        t = self._base_turn()
        for i, pose in enumerate(self._poses):
            self.world.set_pose(i, t @ pose)
        return t @ np.linalg.inv(before)

    def capture(self) -> DepthCapture:
        pose = self.scene.camera_pose()
        frame = self.camera.capture(self.world, pose, seed=derive_seed(self.seed, 0, self._captures))
        self._captures += 1
        return DepthCapture(frame.world_points(), np.array(pose[:3, 3], float))

    def probe(self, wrist, direction, left: bool, opening: float, max_distance: float | None = None) -> ProbeResult:
        wrist = np.asarray(wrist, float)
        length = self.probe_length if max_distance is None else min(self.probe_length, float(max_distance))
        start = move_to(self.world, wrist, opening=opening, shoulder=self.reach["shoulder"])
        k = self._probes
        self._probes += 1
        if not start["ok"]:
            empty = ProbeReadings(np.empty((0, 3)), np.empty((0, 3)), np.empty(0, bool), np.empty(0), np.empty(0),
                                  np.empty(0))
            return ProbeResult(empty, f"blocked: {start['reason']}", 0.0)
        kwargs = {} if self.sensor_model is None else {"model": self.sensor_model}
        shell = SeashellSensor.preset(self.sensor, left=bool(left), geometry={"mount": self.seashell_mount}, **kwargs)
        motion = approach(self.world, wrist, np.asarray(direction, float), max_distance=length,
                          opening=opening, sensors=[shell], stop_on=("seashell",),
                          seed=derive_seed(self.seed, 1, k), sensing_range=self.sensing_range)
        # The readings' distances through the fingertip cavity the readings came from
        # (pretouch.mapping.probe.cavity_distance's conversion, tabulated for speed); with
        # the gate, the skipped readings come back as free-space ones for the map's misses.
        readings = probe_readings(motion, self.world, opening=opening, left=bool(left),
                                  distance_model=tabulated_cavity_distance(),
                                  reading_period=None if self.sensing_range is None else 1.0 / shell.rate,
                                  geometry=shell.geometry)
        return ProbeResult(readings, motion.stop_reason, motion.travel)

    def execute(self, grasp, reactive: ReactiveParams | None = None) -> GraspOutcome:
        wrist = np.asarray(grasp.wrist, float)
        opening = min(float(grasp.opening), _MAX_OPENING)
        if reactive is None:
            r = world_grasp(self.world, wrist, self.target, opening=opening, shoulder=self.reach["shoulder"])
            return GraspOutcome(str(r.outcome), str(r.reason), (str(r.part_left), str(r.part_right)))
        rr = reactive_grasp(self.world, wrist, self.target, opening=opening, shoulder=self.reach["shoulder"],
                            params=reactive)
        return GraspOutcome(rr.outcome, rr.reason, (str(rr.result.part_left), str(rr.result.part_right)),
                            tuple(rr.steps), tuple(rr.touches))
