"""Algorithm 1 of the thesis: iterative grasp replanning and pretouch exploration.

capture -> segment (PCL) -> map with the occlusion and transparency priors -> probabilistic
cloud of the object -> weighted-PCA cluster planner -> stability of each finger (eq. 5.3)
-> stable: execute; else probe the unstable finger's contact area with the seashell
sensor, update the map with the pretouch inverse model and replan.

Candidates are walked in planner order (the deployed loop's order): a grasp out of the
arm's reach is skipped; the first stable reachable grasp is executed; the first unstable
one with a reachable probe is probed (both unstable fingers in the thesis text's
Algorithm 1, the first in the deployed code) and the planner runs again. A probe starts
from the planned grasp's hand, opened around the object (docs/decisions.md F9); when
the loop is stuck, the most certain reachable grasp is executed (F11). Before a grasp is
executed, its hand's path is tested against the map's occupied cells and a blocked grasp
is passed over (F12). A round whose map cloud gives the planner no grasp replans on the
object's Kinect points (F14), and the map's cloud is planned as cells, the hand grown by
half a cell (F15). A grasp is reachable when its pregrasp pose is too (F16). With
``move_base`` (F24) a touch on the robot's side of the object sends a robot that has
another standpoint there, and the loop runs again from a new capture. Every way a trial
can end is a named ``termination`` in the :class:`~pretouch.framework.trace.Trace`
(:data:`TERMINATIONS`); no exception of the pipeline escapes :func:`run_framework`.
"""

from __future__ import annotations

import numbers
import time
from dataclasses import dataclass, field, replace

import numpy as np

from .. import _checks, grasping
from ..mapping import MapParams
from ..mapping.pipeline import build_map
from ..mapping.probe import insert_probe
from ..perception import ShadowParams, TabletopParams, find_table_shadows, segment_tabletop
from ..world import Gripper, ReactiveParams
from .clearance import hand_clearance
from .round_footprint import fit_round_footprint, pad_contact_angle, round_side_grasps
from .observer import Observer, ObserverFailed, box_corners
from .trace import Trace

#: A probe whose start pose was refused (a collision), or that ran already, rules out the
#: contact areas within this of its centroid for the rest of the trial [m]: the same pose
#: would be refused again, or read the same surface again.
BLOCKED_RADIUS = 0.01

__all__ = ["BLOCKED_RADIUS", "flipped_probe_wrist", "FrameworkParams", "TERMINATIONS", "CONDITIONS", "object_cloud", "run_framework"]

#: Why the loop stopped. The first four plan no grasp to execute.
TERMINATIONS = {
    "no_table": "segmentation found no table in the frame",
    "no_object": "segmentation found no object on the table",
    "no_candidate": "the planner returned no grasp",
    "no_reachable_grasp": "no candidate is within the arm's reach (after probes: of the replan; F21)",
    "stable_grasp": "a reachable grasp with s_l and s_r >= s_t (executed)",
    "probe_budget": "the probe budget was spent before a stable grasp",
    "no_reachable_probe": "every reachable candidate is unstable and none has a reachable probe",
    "unchecked_grasp": "the first reachable grasp, executed without a stability check (no-probe conditions)",
}

#: Table 5.1's conditions: what the planner sees and whether the loop probes.
CONDITIONS = ("baseline", "map_no_probe", "framework", "framework_reactive", "framework_plus", "framework_mobile")

#: Grasps the ``framework_plus`` condition may try (docs/decisions.md F18).
FRAMEWORK_PLUS_ATTEMPTS = 5
#: ``framework_mobile``'s pad cone [deg] (F24): the friction cone of a planning coefficient
#: of 0.3, below every material's of :mod:`pretouch.world.materials` (0.35-0.8): the loop
#: does not know the object's, and a grasp it puts last would be a poor one on any of them.
FRAMEWORK_MOBILE_PAD_CONE = float(np.degrees(np.arctan(0.3)))
#: ``framework_plus``'s reactive execution (F19): the reactive approach's stops and closes,
#: without its side steps (a fingertip's contact ends the execution; F18 tries the next grasp).
FRAMEWORK_PLUS_REACTIVE = ReactiveParams(num_tries=0)


@dataclass
class FrameworkParams:
    """Every parameter of the loop; defaults are the thesis text's (docs/reference.md section 3).

    Attributes
    ----------
    map : MapParams
        Occupancy map (resolution 5 mm, Kinect and pretouch inverse models, priors).
    planner : PlannerParams
        The cluster planner (docs/reference.md section 4).
    stability : StabilityParams
        k and s_t (thesis text 40 and 0.7; deployed 10 and 0.9).
    probe_budget : int
        Probes allowed before the loop gives up (>= 0). 10 by default, so that the thesis's
        "within 5 probes" can be counted rather than imposed.
    probe_pose : {"tip", "straddle", "levelled"}
        How the probe's start is taken. "tip" (docs/decisions.md F20, the thesis's
        tip-mounted pipe; the robot's ``seashell_mount`` must be "tip"): the hand's approach
        along the contact's probing direction, the left fingertip's pipe aimed at the
        contact centroid, upright, else rolled. With a pad-mounted pipe (F9): "straddle",
        the planned grasp's hand opened wide around the object and shifted along the
        probing finger's closing direction (the levelled pose where that cannot start), or
        "levelled", the pad levelled along the closing direction (upright, else rolled) only.
    probe_overshoot : float
        A probe travels at most this far past the contact centroid [m] (its start is the
        backoff before it): the contact area is the target, a surface not found by then is
        not where the map hypothesised it.
    probe_all_unstable : bool
        Probe every unstable finger of the chosen grasp before replanning (Algorithm 1,
        lines 5-10), or only the first (the deployed code).
    cloud : {"map", "kinect"}
        Plan on the map's probabilistic cloud with weighted PCA (the thesis), or on the
        segmented Kinect points with plain PCA (the original planner, the baseline).
    probe : bool
        Explore (the framework) or execute the first reachable grasp unchecked.
    execute_when_stuck : bool
        On ``probe_budget`` or ``no_reachable_probe``, still execute a reachable grasp
        (``stuck_grasp`` says which; a robot at the table does something; Table 5.1
        counts its outcome); and when a replan after probes has no reachable grasp,
        execute one of the previous round's (docs/decisions.md F21).
    stuck_grasp : {"first", "most_stable"}
        Which reachable grasp ``execute_when_stuck`` executes: the planner's first, or
        the one with the largest min(s_l, s_r) on the final map (docs/decisions.md F11).
    check_hand : bool
        Before executing a grasp, test its hand (the executed opening, the approach from
        the pregrasp pose and the grasp pose) against the map's occupied cells
        (:func:`pretouch.framework.clearance.hand_clearance`); a blocked grasp is passed
        over for the next candidate (docs/decisions.md F12). Framework condition only.
    cell_margin : bool
        On the map's cloud, grow the planner's palm and finger boxes by half a cell
        (``PlannerParams.collision_margin`` + resolution / 2): the cloud's points are cell
        centres, and an occupied cell fills a cube of that edge around its centre, so the
        hand is tested against the cells, not their centres (docs/decisions.md F15). Map
        conditions only; the Kinect points (the baseline, F14's fallback) keep the planner's
        own margin.
    round_side_grasps : bool
        When the object's points have a round outline
        (:func:`pretouch.framework.round_footprint.fit_round_footprint`), put side grasps
        around the fitted footprint before the planner's candidates each round
        (docs/decisions.md F17; beyond the thesis). Map conditions only.
    reactive : ReactiveParams or None
        Execute every grasp with the PR2's contact-reactive approach of the framework the
        thesis built on (Hsiao et al. 2010, its ref. [27]; :func:`pretouch.world.reactive_grasp`):
        a palm contact, both fingertips, a fingertip on the table, or any contact within
        ``goal_threshold`` of the grasp pose closes the hand where it stopped; a single
        fingertip's contact side-steps up to ``num_tries`` times. None (the default): the
        planned approach, whose first contact is a ``collision`` (docs/decisions.md F19;
        ``framework_reactive``: the PR2 code's values; ``framework_plus``: ``num_tries`` 0).
    max_attempts : int
        Grasps tried, >= 1: an execution whose approach met the object (``collision``) is
        followed by the next grasp in the fallback order, up to this many in all
        (docs/decisions.md F18; beyond the thesis: 1, one execution, is Algorithm 1). It
        assumes the robot's ``execute`` stops at the first unexpected contact and leaves the
        object where it stood (a guarded approach, as the PR2's contact-reactive grasping).
    move_base : bool
        When an execution's guarded approach meets something on the robot's side of the
        object (a :class:`~pretouch.world.reactive.Touch` whose point lies nearer the
        shoulder than the object's estimated centre, along the line between them), and the
        robot has another standpoint (its ``standpoints`` and ``move_base``), drive there
        and run the loop again from a new capture, with a new map and probe budget
        (docs/decisions.md F24; beyond the thesis). While a standpoint is left, no
        contact before the grasp pose closes the hand (the reactive approach's
        ``goal_threshold`` 0 and ``close_on_palm`` off): the hand backs away instead.
        Needs ``reactive``.
    pad_cone : float or None
        [deg] With a round footprint (F17), the fallback order puts the grasps whose flat
        pads would meet the fitted cylinder more than this far off their closing line
        (:func:`pretouch.framework.round_footprint.pad_contact_angle`) after the others
        (docs/decisions.md F24). None: no such test.
    reach_pregrasp : bool
        A grasp counts as reachable only when its pregrasp pose is too (the execution
        starts there: :func:`pretouch.world.grasp` refuses it otherwise); off, the grasp
        pose alone is checked (docs/decisions.md F16). Every condition.
    plan_on_points_when_empty : bool
        When the planner finds no grasp on the map's cloud, plan that round on the
        object's segmented Kinect points instead (the original planner's input,
        unweighted); stability is still judged on the map's cloud (docs/decisions.md F14).
        Map conditions only.
    object_margin : float
        The object's map cells: within this of the x-y box of its points and its table
        shadow [m], above the table's layer of cells.
    exclude_other_objects : bool
        Of those cells, drop the ones whose x-y lies nearer another object's points than
        the object's (docs/decisions.md F13; another object: a cluster with no point within
        ``object_margin`` of the x-y box of the object's points): the table shadows of
        neighbours join the object's, and the box then spans them.
    merge_radius : float
        Clusters whose centroids lie within this (x-y) of the largest one's are parts of
        the same object [m].
    segmentation : TabletopParams
    shadows : ShadowParams
    target_point : tuple of 2 float, optional
        The object to grasp in a cluttered scene: the cluster whose centroid is nearest
        this world x-y [m] (an operator's pick). None: the robot's ``target_point`` where
        it offers one (:class:`SimulatedRobot`'s in a scene of several objects,
        docs/decisions.md F22), else the largest cluster (the deployed segmentation keeps
        only it).
    """

    map: MapParams = field(default_factory=MapParams)
    planner: grasping.PlannerParams = field(default_factory=grasping.PlannerParams)
    stability: grasping.StabilityParams = field(default_factory=grasping.StabilityParams)
    probe_budget: int = 10
    probe_pose: str = "tip"
    probe_overshoot: float = 0.02
    probe_all_unstable: bool = True
    cloud: str = "map"
    probe: bool = True
    execute_when_stuck: bool = True
    stuck_grasp: str = "most_stable"
    check_hand: bool = True
    cell_margin: bool = True
    round_side_grasps: bool = False
    reactive: ReactiveParams | None = None
    max_attempts: int = 1
    move_base: bool = False
    pad_cone: float | None = None
    reach_pregrasp: bool = True
    plan_on_points_when_empty: bool = True
    object_margin: float = 0.02
    exclude_other_objects: bool = True
    merge_radius: float = 0.08
    segmentation: TabletopParams = field(default_factory=TabletopParams)
    shadows: ShadowParams = field(default_factory=ShadowParams)
    target_point: tuple | None = None

    def validate(self) -> "FrameworkParams":
        """Raises ValueError naming the first bad field; returns self."""
        # The nested parameter sets first: a wrong type would otherwise surface as an
        # AttributeError here, or a TypeError inside the first trial.
        for name, cls in (("map", MapParams), ("planner", grasping.PlannerParams),
                          ("stability", grasping.StabilityParams), ("segmentation", TabletopParams),
                          ("shadows", ShadowParams)):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"{name} must be a {cls.__name__}, got {getattr(self, name)!r}")
        if isinstance(self.probe_budget, bool) or not isinstance(self.probe_budget, (int, np.integer)) \
                or self.probe_budget < 0:
            raise ValueError(f"probe_budget must be an integer >= 0, got {self.probe_budget!r}")
        if self.probe_pose not in ("tip", "straddle", "levelled"):
            raise ValueError(f"probe_pose must be 'tip', 'straddle' or 'levelled', got {self.probe_pose!r}")
        if not (isinstance(self.probe_overshoot, (int, float)) and np.isfinite(self.probe_overshoot)
                and 0 <= self.probe_overshoot <= 0.5):
            raise ValueError(f"probe_overshoot must be in [0, 0.5] m, got {self.probe_overshoot!r}")
        if self.stuck_grasp not in ("first", "most_stable"):
            raise ValueError(f"stuck_grasp must be 'first' or 'most_stable', got {self.stuck_grasp!r}")
        if not isinstance(self.exclude_other_objects, (bool, np.bool_)):
            raise ValueError(f"exclude_other_objects must be a bool, got {self.exclude_other_objects!r}")
        if not isinstance(self.check_hand, (bool, np.bool_)):
            raise ValueError(f"check_hand must be a bool, got {self.check_hand!r}")
        if not isinstance(self.cell_margin, (bool, np.bool_)):
            raise ValueError(f"cell_margin must be a bool, got {self.cell_margin!r}")
        if not isinstance(self.round_side_grasps, (bool, np.bool_)):
            raise ValueError(f"round_side_grasps must be a bool, got {self.round_side_grasps!r}")
        if self.reactive is not None:
            if not isinstance(self.reactive, ReactiveParams):
                raise ValueError(f"reactive must be None or a ReactiveParams, got {self.reactive!r}")
            self.reactive.validate()
        if isinstance(self.max_attempts, bool) or not isinstance(self.max_attempts, (int, np.integer)) \
                or self.max_attempts < 1:
            raise ValueError(f"max_attempts must be an integer >= 1, got {self.max_attempts!r}")
        if not isinstance(self.move_base, (bool, np.bool_)):
            raise ValueError(f"move_base must be a bool, got {self.move_base!r}")
        if self.move_base and self.reactive is None:
            raise ValueError("move_base needs reactive (the guarded approach whose touches trigger the move)")
        if self.pad_cone is not None and (isinstance(self.pad_cone, bool) or not isinstance(self.pad_cone, numbers.Real)
                                          or not 0 < self.pad_cone <= 90):
            raise ValueError(f"pad_cone must be None or in (0, 90] deg, got {self.pad_cone!r}")
        if not isinstance(self.reach_pregrasp, (bool, np.bool_)):
            raise ValueError(f"reach_pregrasp must be a bool, got {self.reach_pregrasp!r}")
        if not isinstance(self.plan_on_points_when_empty, (bool, np.bool_)):
            raise ValueError(f"plan_on_points_when_empty must be a bool, got {self.plan_on_points_when_empty!r}")
        if self.cloud not in ("map", "kinect"):
            raise ValueError(f"cloud must be 'map' or 'kinect', got {self.cloud!r}")
        for name, hi in (("object_margin", 0.5), ("merge_radius", 1.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (np.isfinite(v) and 0 <= v <= hi):
                raise ValueError(f"{name} must be in [0, {hi:g}] m, got {v!r}")
        _pick("target_point", self.target_point)
        self.map.validate()
        self.planner.validate()
        self.stability.validate()
        return self

    @classmethod
    def preset(cls, name: str = "thesis", condition: str = "framework") -> "FrameworkParams":
        """``"thesis"`` (the text's values) or ``"deployed"`` (the PR2 code's: its map
        preset, k = 10, s_t = 0.9, one probe per round), for one of :data:`CONDITIONS`."""
        if name == "thesis":
            p = cls()
        elif name == "deployed":
            p = cls(map=MapParams.preset("deployed"),
                    stability=grasping.stability_params(**grasping.DEPLOYED_STABILITY), probe_all_unstable=False)
        else:
            raise ValueError(f"name must be 'thesis' or 'deployed', got {name!r}")
        # The no-probe conditions keep the planner's first reachable grasp unchecked: they
        # are Table 5.1's comparisons as the thesis ran them.
        if condition == "baseline":
            p = replace(p, cloud="kinect", probe=False, check_hand=False)
        elif condition == "map_no_probe":
            p = replace(p, probe=False, check_hand=False)
        elif condition == "framework_reactive":  # Algorithm 1 on the PR2's reactive execution (F19)
            p = replace(p, reactive=ReactiveParams())
        elif condition in ("framework_plus", "framework_mobile"):  # beyond the thesis: F17, F18, F19 (and F24)
            p = replace(p, round_side_grasps=True, max_attempts=FRAMEWORK_PLUS_ATTEMPTS,
                        reactive=FRAMEWORK_PLUS_REACTIVE)
            if condition == "framework_mobile":
                p = replace(p, move_base=True, pad_cone=FRAMEWORK_MOBILE_PAD_CONE)
        elif condition != "framework":
            raise ValueError(f"condition must be one of {CONDITIONS}, got {condition!r}")
        return p.validate()


def object_cloud(cloud, table_height: float, footprint: np.ndarray, resolution: float, margin: float,
                 own_points: np.ndarray | None = None, other_points: np.ndarray | None = None):
    """The probabilistic cloud's cells of one object: x-y within ``margin`` of the
    ``footprint`` points' box [m], centres above the table's layer of cells; with
    ``other_points`` (the other clusters' points), only the cells whose x-y lies at least
    as near ``own_points`` (the object's) as the other clusters (docs/decisions.md F13).

    Parameters
    ----------
    cloud : OccupancyMap or ProbabilisticCloud
        A map is asked for the cells in that box only
        (:meth:`~pretouch.mapping.OccupancyMap.probabilistic_cloud_in_box`, the same cells
        in the same order as its whole cloud filtered here: docs/decisions.md S3); a cloud
        (anything with ``centers`` (N, 3) and ``probability`` (N,)) is filtered.

    Returns
    -------
    (points (M, 3), probabilities (M,))
    """
    lo = footprint[:, :2].min(axis=0) - margin
    hi = footprint[:, :2].max(axis=0) + margin
    z_min = table_height + 1.5 * resolution
    if hasattr(cloud, "probabilistic_cloud_in_box"):
        # z > z_min is z >= the next double above it: the closed box is the same test.
        box = cloud.probabilistic_cloud_in_box([lo[0], lo[1], np.nextafter(z_min, np.inf)], [hi[0], hi[1], np.inf])
        c, p = np.asarray(box.centers, float).reshape(-1, 3), np.asarray(box.probability, float)
        keep = np.ones(len(p), bool)
    else:
        c, p = np.asarray(cloud.centers, float).reshape(-1, 3), np.asarray(cloud.probability, float)
        keep = np.all((c[:, :2] >= lo) & (c[:, :2] <= hi), axis=1) & (c[:, 2] > z_min)
    if other_points is not None and len(other_points) and own_points is not None and len(own_points) and keep.any():
        from scipy.spatial import cKDTree

        idx = np.flatnonzero(keep)
        d_own, _ = cKDTree(np.asarray(own_points, float)[:, :2]).query(c[idx, :2])
        d_other, _ = cKDTree(np.asarray(other_points, float)[:, :2]).query(c[idx, :2])
        keep[idx[d_other < d_own]] = False
    return c[keep], p[keep]


def _reachable(g, reach: dict, pregrasp: bool) -> bool:
    """The grasp's wrist, and with ``pregrasp`` its pregrasp pose, within the arm's reach
    (docs/decisions.md F16): the robot moves to the pregrasp pose before the approach."""
    return grasping.reach_check(g.wrist, **reach) == "" and (
        not pregrasp or grasping.reach_check(g.pregrasp, **reach) == "")


def _contact(c) -> dict:
    return {"left": bool(c.left), "stability": float(c.stability), "needs_probe": bool(c.needs_probe),
            "centroid": [float(v) for v in c.centroid], "direction": [float(v) for v in c.direction]}


def _grasp(g) -> dict:
    return {"family": g.family, "quality": float(g.quality), "probability": float(g.probability),
            "opening": float(g.opening), "wrist": np.asarray(g.wrist, float).round(6).tolist()}


class _Clock:
    def __init__(self, trace: Trace) -> None:
        self.trace = trace
        self.observe = Observer(None)

    def __call__(self, stage: str):
        clock = self

        class _Span:
            def __enter__(self):
                self.t0 = time.perf_counter()

            def __exit__(self, *exc):
                clock.trace.add_time(stage, time.perf_counter() - self.t0)
                return False

        return _Span()


def run_framework(robot, params: FrameworkParams | None = None, segmentation_seed: int = 0,
                  observer=None) -> Trace:
    """Runs Algorithm 1 once against ``robot`` (a :class:`~pretouch.framework.robot.Robot`).

    Parameters
    ----------
    robot : Robot
    params : FrameworkParams, optional
        ``FrameworkParams()`` (the thesis text, the full framework) by default.
    segmentation_seed : int
        RANSAC's seed in the tabletop segmentation.
    observer : callable, optional
        ``observer(stage, **arrays)``, called at the named points of
        :data:`pretouch.framework.observer.OBSERVER_STAGES` with the arrays of that state (figures, debugging). It only reads: the trace is
        the same with or without it; an exception it raises propagates.

    Returns
    -------
    Trace
        ``termination`` (:data:`TERMINATIONS`), ``outcome`` (the executed grasp's, or
        "not_executed"), ``probes``, every plan, stability, probe and map update, and the
        time of each stage [s]. A failure inside the pipeline (a bad frame, a planner
        error) ends the trial with termination ``"error"`` and the message.

    Raises
    ------
    ValueError
        Bad ``params`` (before anything runs), a ``probe_pose`` that does not fit the
        robot's ``seashell_mount`` (where it says: "tip" with "tip", the pad poses with
        "pad"), a robot ``target_point`` that is not a finite x-y, or (with
        ``move_base``) robot ``standpoints`` that are not an integer >= 1.
    """
    params = (params or FrameworkParams()).validate()
    mount = getattr(robot, "seashell_mount", None)
    if params.probe and mount is not None and (params.probe_pose == "tip") != (mount == "tip"):
        raise ValueError(f"probe_pose {params.probe_pose!r} does not fit the robot's seashell_mount {mount!r} "
                         "('tip' probes need the tip-mounted pipe, the others the pad's)")
    _robot_target_point(robot)  # a bad pick is the caller's error, before anything runs
    standpoints = _standpoints(robot) if params.move_base else 1  # so is a bad standpoint count
    trace = Trace()
    clock = _Clock(trace)
    clock.observe = Observer(observer)  # travels with the clock to every stage
    t_start = time.perf_counter()
    try:
        # F24: another standpoint, when a touch on the robot's side of the object asks
        # for one; each pass is the whole loop in that standpoint's frame.
        standpoint, pick = 0, params.target_point
        while True:
            move = _run(robot, params, segmentation_seed, trace, clock, can_move=standpoint + 1 < standpoints,
                        pick=pick)
            if not isinstance(move, _BaseMove):
                break
            standpoint += 1
            trace.event("move_base", standpoint=standpoint, round=trace.rounds, attempt=move.attempt,
                        touch=_touch(move.touch), centre=[round(float(v), 5) for v in move.centre])
            with clock("move_base"):
                turn = _base_transform(robot.move_base(standpoint))
            if pick is not None:  # the operator's pick, in the new base frame
                pick = tuple(float(v) for v in (turn @ np.array([pick[0], pick[1], 0.0, 1.0]))[:2])
    except ObserverFailed as e:  # the caller's bug, not a trial outcome
        raise e.__cause__ from None
    except Exception as e:  # a worker must return a trace, never raise: the error is the outcome
        trace.finish("error", f"{type(e).__name__}: {e}")
    trace.add_time("total", time.perf_counter() - t_start)
    return trace


def _standpoints(robot) -> int:
    """The robot's optional ``standpoints`` (>= 1; 1 when it has none or no ``move_base``)."""
    n = getattr(robot, "standpoints", 1)
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ValueError(f"robot.standpoints must be an integer >= 1, got {n!r}")
    return int(n) if callable(getattr(robot, "move_base", None)) else 1


def _base_transform(turn) -> np.ndarray:
    """``robot.move_base``'s answer: the (4, 4) rigid transform from the previous base
    frame to the new one (so that an operator's pick follows the robot), checked."""
    try:
        t = _checks.pose("robot.move_base's transform", turn)
    except ValueError:
        raise ValueError(f"robot.move_base must return the (4, 4) transform from the old base frame to the new one, "
                         f"got {turn!r}") from None
    return t


@dataclass
class _BaseMove:
    """_run's answer when an execution asked for the next standpoint (F24): the touch on
    the robot's side of the object, the execution's number and the object centre used."""

    touch: object
    attempt: int
    centre: np.ndarray


@dataclass
class _NearSide:
    """F24's test: a touch is on the robot's side when its x-y lies beyond ``centre`` (the
    object's estimated centre) toward ``shoulder``."""

    centre: np.ndarray
    shoulder: np.ndarray

    def first(self, touches):
        u = self.shoulder - self.centre
        n = float(np.linalg.norm(u))
        if not n > 0:
            return None
        for t in touches:
            if float(np.dot(np.asarray(t.point, float)[:2] - self.centre, u / n)) > 0:
                return t
        return None


def _touch(t) -> dict:
    return {"link": str(t.link), "point": [round(float(v), 5) for v in t.point], "short": round(float(t.short), 5),
            "part": str(getattr(t, "part", ""))}


def _pick(name: str, point):
    """An operator's pick, None or a finite x-y [m] (``FrameworkParams.target_point``, a
    robot's ``target_point``): returned, else a ValueError naming ``name``."""
    if point is not None:
        try:
            _checks.point(name, point, n=2)
        except ValueError:
            raise ValueError(f"{name} must be None or a finite (x, y) [m], got {point!r}") from None
    return point


def _robot_target_point(robot):
    """The robot's optional ``target_point`` (x-y [m] or None), checked."""
    return _pick("robot.target_point", getattr(robot, "target_point", None))


def _run(robot, params: FrameworkParams, seg_seed: int, trace: Trace, clock: _Clock, can_move: bool = False,
         pick=None):
    """One pass of the loop at the robot's standpoint; a :class:`_BaseMove` when an
    execution asked for the next one (``can_move``, F24), else None (the trace finished).
    ``pick``: ``params.target_point`` in this standpoint's frame."""
    observe = clock.observe
    with clock("capture"):
        frame = robot.capture()
    with clock("segment"):
        seg = segment_tabletop(frame.points, params.segmentation, sensor_origin=frame.origin, seed=seg_seed)
    if not seg.has_table:
        return trace.finish("no_table", seg.reason)
    if not seg.objects:
        return trace.finish("no_object", seg.reason)
    # The largest cluster is the target (the deployed segmentation keeps only it), with the
    # clusters whose centroids lie within merge_radius of it: a transparent object's opaque
    # parts (the press's base, handle and lid) come out as separate clusters.
    sizes = [len(o.indices) for o in seg.objects]
    i_obj = int(np.argmax(sizes))
    if pick is None:
        pick = _robot_target_point(robot)
    if pick is not None:  # the cluster nearest the operator's pick
        i_obj = int(np.argmin([np.linalg.norm(np.asarray(o.centroid, float)[:2] - np.asarray(pick, float))
                               for o in seg.objects]))
    c0 = np.asarray(seg.objects[i_obj].centroid, float)
    members = [i for i, o in enumerate(seg.objects)
               if np.linalg.norm(np.asarray(o.centroid, float)[:2] - c0[:2]) <= params.merge_radius]
    obj = np.vstack([np.asarray(seg.objects[i].points, float).reshape(-1, 3) for i in members])
    # F13: other objects are the clusters with no point within object_margin of the x-y box
    # of the object's points (an unmerged part of the object overlaps that box).
    lo, hi = obj[:, :2].min(axis=0) - params.object_margin, obj[:, :2].max(axis=0) + params.object_margin
    others = [p for p in (np.asarray(o.points, float).reshape(-1, 3) for i, o in enumerate(seg.objects)
                          if i not in members)
              if not np.any(np.all((p[:, :2] >= lo) & (p[:, :2] <= hi), axis=1))]
    others = np.vstack(others) if (others and params.exclude_other_objects) else None
    with clock("shadows"):
        sh = find_table_shadows(frame.points, seg, params.shadows)
    k_sh = sorted({int(sh.object_shadow[i]) for i in members if i < len(sh.object_shadow)} - {-1})
    shadow = (np.vstack([np.asarray(sh.clusters[k].points, float).reshape(-1, 3) for k in k_sh]) if k_sh
              else np.empty((0, 3)))
    table = np.asarray(seg.table.coefficients, float)
    table_height = float(-table[3] / table[2])
    trace.event("segmentation", objects=len(seg.objects), merged=len(members), object_points=len(obj), shadow_points=len(shadow),
                table=table.round(6).tolist(),
                **({"pick": [round(float(v), 6) for v in pick]} if pick is not None else {}))
    observe("segmentation", points=frame.points, origin=frame.origin, object_points=obj, shadow_points=shadow,
            table=table)

    # F17: a round outline of the object's points (None: not round, or the option off).
    round_fp = (fit_round_footprint(obj, seed=seg_seed) if params.round_side_grasps and params.cloud == "map"
                else None)
    if params.round_side_grasps:
        trace.event("round_footprint", found=round_fp is not None,
                    centre=list(round_fp.centre) if round_fp else None,
                    radius=round_fp.radius if round_fp else None)

    # F24: while another standpoint is left, no contact before the grasp pose closes the
    # hand (the goal threshold is 0, the palm's stop backs away too): the hand backs away,
    # and a touch on the robot's side moves the base.
    execution = _Execution(params.reactive, params.max_attempts)
    if can_move:
        centre = (np.asarray(round_fp.centre, float)[:2] if round_fp is not None
                  else 0.5 * (obj[:, :2].min(axis=0) + obj[:, :2].max(axis=0)))
        execution = _Execution(replace(params.reactive, close_on_palm=False, goal_threshold=0.0), params.max_attempts,
                               _NearSide(centre, np.asarray(robot.reach["shoulder"], float)[:2]))

    occ_map = None
    if params.cloud == "map":
        with clock("map"):
            built = build_map(frame.points, frame.origin, table, obj, shadow, params.map)
        occ_map = built.map
        trace.event("map", cells_scan=int(built.scan.occupied_cells),
                    occlusion_cells=int(built.occlusion.cells) if built.occlusion else 0,
                    transparency_cells=int(built.transparency.cells) if built.transparency else 0)
    footprint = np.vstack([obj, shadow]) if len(shadow) else obj
    stab_params = params.stability
    # F15: the map's cloud is cell centres; test the hand against the cells' cubes.
    map_planner = params.planner
    if occ_map is not None and params.cell_margin:
        map_planner = grasping.planner_params(
            params.planner, collision_margin=params.planner.collision_margin + 0.5 * occ_map.resolution)
    gripper = Gripper()  # the robot's hand, whose boxes the world's collision test uses

    def hand_ok(g) -> bool:
        """F12: the executed hand's path enters no occupied map cell (always true without
        a map or with the check off)."""
        if not params.check_hand or occ_map is None:
            return True
        with clock("clearance"):
            c = hand_clearance(occ_map, g.wrist, min(float(g.opening), gripper.max_opening), table_height, gripper,
                               params.planner.pregrasp_distance)
        if not c.clear:
            trace.event("hand_blocked", round=trace.rounds, occupied=c.occupied, cells=c.cells, grasp=_grasp(g))
        return c.clear

    def pads_ok(g) -> bool:
        """F24's pad cone: the grasp's flat pads meet the fitted footprint's cylinder within
        ``pad_cone`` of their closing line (always true without a footprint or the option)."""
        if params.pad_cone is None or round_fp is None:
            return True
        return pad_contact_angle(round_fp, g.wrist, gripper) <= np.radians(params.pad_cone)

    probes = 0
    blocked: list[np.ndarray] = []  # contact centroids whose probe could not start
    explored: list[np.ndarray] = []  # contact centroids probed already
    last_reachable: list = []  # the previous round's reachable candidates (F21)
    while True:
        if occ_map is not None:
            with clock("cloud"):
                points, probs = object_cloud(occ_map, table_height, footprint,
                                             occ_map.resolution, params.object_margin, obj, others)
            weights = probs
        else:
            points, probs, weights = obj, np.ones(len(obj)), None
        observe("cloud", round=trace.rounds, points=points, probabilities=probs)
        if len(points) == 0:
            return trace.finish("no_object", "the object's map cloud is empty")
        with clock("plan"):
            plan = grasping.plan_grasps(points, weights, map_planner)
        trace.event("plan", round=trace.rounds, cloud_points=len(points), candidates=len(plan.grasps),
                    best=_grasp(plan.grasps[0]) if len(plan.grasps) else None)
        if not len(plan.grasps) and occ_map is not None and params.plan_on_points_when_empty:
            # F14: the priors made the object's cloud ungraspable (an opaque object's camera
            # shadow filled down to the table); the observed points still bound it.
            with clock("plan"):
                plan = grasping.plan_grasps(obj, None, params.planner)
            trace.event("plan", round=trace.rounds, cloud_points=len(obj), candidates=len(plan.grasps),
                        best=_grasp(plan.grasps[0]) if len(plan.grasps) else None, source="kinect_points")
        grasps = list(plan.grasps)
        if round_fp is not None and len(points):
            # F17: the side grasps the round outline allows come first.
            best = grasps[0] if grasps else None
            extra = round_side_grasps(round_fp, table_height, float(np.max(points[:, 2])), params.planner,
                                      quality=float(best.quality) if best else 0.0,
                                      probability=float(best.probability) if best else 0.5, gripper=gripper)
            trace.event("round_side_grasps", round=trace.rounds, candidates=len(extra))
            grasps = extra + grasps
        if not grasps:
            return trace.finish("no_candidate", "the planner returned no grasp")
        reachable = [g for g in grasps if _reachable(g, robot.reach, params.reach_pregrasp)]
        if observe:
            g0 = (reachable or grasps)[0]
            observe("plan", round=trace.rounds, pca_box=box_corners(grasping.find_object_box(obj)),
                    weighted_box=box_corners(plan.box), wrist=np.asarray(g0.wrist, float), opening=float(g0.opening),
                    family=g0.family, reachable=bool(reachable))
        if not reachable and last_reachable and params.probe and params.execute_when_stuck:
            # F21: the probes moved the plan out of reach; the previous round's grasps are
            # still where the arm goes, judged on the map as it is now.
            trace.event("skip", round=trace.rounds, reason=f"none of {len(grasps)} replanned candidates is reachable: "
                        f"the previous round's {len(last_reachable)}")
            with clock("stability"):
                judge = grasping.ContactStability(points, probs, stab_params)
            return _stuck(robot, last_reachable, judge, params, trace, clock, "no_reachable_grasp", execution,
                          hand_ok, pads_ok)
        if not reachable:
            return trace.finish("no_reachable_grasp", f"none of {len(grasps)} candidates is reachable")
        last_reachable = reachable
        if not params.probe:
            return _execute(robot, reachable[0], trace, clock, "unchecked_grasp", _Execution(params.reactive))
        with clock("stability"):
            judge = grasping.ContactStability(points, probs, stab_params)
        probed = 0
        for rank, g in enumerate(reachable):
            with clock("stability"):
                s = judge.evaluate(g.wrist)
            trace.event("stability", round=trace.rounds, rank=rank, stable=bool(s.stable),
                        s_l=float(s.left.stability), s_r=float(s.right.stability))
            if observe:
                observe("stability", round=trace.rounds, rank=rank, wrist=np.asarray(g.wrist, float),
                        opening=float(g.opening), left_points=points[np.asarray(s.left.neighbours, int)],
                        right_points=points[np.asarray(s.right.neighbours, int)],
                        left_pad=np.asarray(s.left.pad_centre, float), right_pad=np.asarray(s.right.pad_centre, float),
                        s_l=float(s.left.stability), s_r=float(s.right.stability), stable=bool(s.stable))
            if s.stable:
                if hand_ok(g):
                    return _execute(robot, g, trace, clock, "stable_grasp", execution,
                                    _fallback_order(reachable, judge, params, hand_ok, pads_ok))
                continue  # a stable grasp whose hand would enter the object: the next candidate
            for c, other in ((s.left, s.right), (s.right, s.left)):
                if not c.needs_probe or (probed and not params.probe_all_unstable):
                    continue
                centroid = np.asarray(c.centroid, float)
                if any(np.linalg.norm(centroid - b) < BLOCKED_RADIUS for b in blocked + explored):
                    continue
                pose = _probe_pose(g.wrist, c, other, stab_params, robot.reach, params.probe_pose)
                if pose is None:
                    continue
                wrist, direction, opening, backoff, kind = pose
                if probes >= params.probe_budget:
                    return _stuck(robot, reachable, judge, params, trace, clock, "probe_budget", execution,
                                  hand_ok, pads_ok)
                # The tip-mounted pipe is on the left finger whichever contact it probes (F20).
                sensing_left = True if kind.startswith("tip") else bool(c.left)
                with clock("probe"):
                    result = robot.probe(wrist, direction, sensing_left, opening,
                                         max_distance=backoff + params.probe_overshoot)
                observe("probe", round=trace.rounds, wrist=wrist, direction=np.asarray(direction, float),
                        left=bool(c.left), contact=centroid, stop_reason=result.stop_reason,
                        origins=result.readings.origins, axes=result.readings.axes,
                        detected=result.readings.detected, distances=result.readings.distances)
                if result.stop_reason.startswith("blocked"):
                    blocked.append(centroid)
                    trace.event("probe_blocked", round=trace.rounds, left=bool(c.left), reason=result.stop_reason,
                                pose=kind, contact=_contact(c))
                    continue
                probes += 1
                probed += 1
                explored.append(centroid)
                with clock("map_update"):
                    stats = insert_probe(occ_map, result.readings) if len(result.readings.detected) else None
                trace.probe(round=trace.rounds, left=bool(c.left), pose=kind, stop_reason=result.stop_reason,
                            detected=result.detected, readings=int(len(result.readings.detected)),
                            travel=float(result.travel), contact=_contact(c),
                            hit_updates=int(stats.hit_updates) if stats else 0,
                            miss_updates=int(stats.miss_updates) if stats else 0)
                observe("map_update", round=trace.rounds, hit_updates=int(stats.hit_updates) if stats else 0,
                        miss_updates=int(stats.miss_updates) if stats else 0)
            if probed:
                break
            trace.event("skip", round=trace.rounds, rank=rank, reason="no reachable probe")
        if not probed:
            return _stuck(robot, reachable, judge, params, trace, clock, "no_reachable_probe", execution,
                          hand_ok, pads_ok)
        trace.rounds += 1


def flipped_probe_wrist(wrist, pad_centre) -> np.ndarray:
    """The same probe with the hand rolled half a turn about the probing direction (wrist
    y) through the pad centre: the pad and its direction stay, the wrist and palm go to the
    other side (z down). Where the upright hand's wrist is beyond the arm's reach (it
    lies on the far side of the object), the rolled one is nearer the shoulder."""
    w = _checks.pose("wrist", wrist)
    if not np.linalg.norm(w[:3, 1]) > 0:
        raise ValueError("wrist must have a non-zero probing direction (its y column)")
    a = w[:3, 1] / np.linalg.norm(w[:3, 1])
    r = 2.0 * np.outer(a, a) - np.eye(3)
    p = _checks.point("pad_centre", pad_centre)
    out = np.eye(4)
    out[:3, :3] = r @ w[:3, :3]
    out[:3, 3] = p + r @ (w[:3, 3] - p)
    return out


def _probe_pose(grasp_wrist, c, other, stab_params, reach: dict, mode: str):
    """The probe of contact ``c``: (wrist, direction, opening [m], backoff [m], kind) or None.

    ``mode`` "tip" (F20, the thesis's tip-mounted pipe): the hand's approach along the
    contact's probing direction, level, the left finger's pipe on the line through the
    centroid (:func:`pretouch.grasping.tip_probe`), upright, else rolled half a turn.
    ``mode`` "straddle" (the thesis text, docs/decisions.md F9): the planned grasp's hand,
    opened wide around the object and shifted along the closing direction
    (:func:`pretouch.grasping.straddle_probe`); where the object is too wide or that wrist
    is out of reach, the levelled probe. "levelled" (the deployed code's pose): the pad
    levelled along the closing direction, upright, else rolled half a turn (F4)."""
    if mode == "tip":
        d = np.asarray(c.direction, float)
        if np.hypot(d[0], d[1]) < 1e-9:  # a vertical closing direction: no level probe of it
            return None
        for rolled, kind in ((False, "tip"), (True, "tip_rolled")):
            wrist, opening, backoff = grasping.tip_probe(c, stab_params, rolled=rolled)
            if grasping.reach_check(wrist, **reach) == "":
                return wrist, wrist[:3, 0].copy(), opening, backoff, kind
        return None
    if mode == "straddle":
        s = grasping.straddle_probe(grasp_wrist, c, other, stab_params)
        if s is not None and grasping.reach_check(s[0], **reach) == "":
            y = np.asarray(grasp_wrist, float)[:3, 1]
            direction = (-1.0 if c.left else 1.0) * y / np.linalg.norm(y)
            return s[0], direction, s[1], s[2], "straddle"
    upright = np.asarray(c.probe_wrist, float)
    for wrist, kind in ((upright, "levelled"),
                        (flipped_probe_wrist(upright, np.asarray(c.probe_start, float)[:3, 3]), "rolled")):
        if grasping.reach_check(wrist, **reach) == "":
            return wrist, np.asarray(c.direction, float), stab_params.pad_opening, stab_params.probe_backoff, kind
    return None


@dataclass
class _Execution:
    """How the loop executes a grasp: the reactive approach's values (None: the planned
    approach; F19), the executions allowed (F18), and F24's near-side test (None: no
    standpoint left to move to)."""

    reactive: ReactiveParams | None = None
    max_attempts: int = 1
    near_side: _NearSide | None = None


def _execute(robot, g, trace: Trace, clock: _Clock, termination: str, how: _Execution = _Execution(), more=()):
    """Executes ``g`` (with ``how.reactive``, the reactive approach: F19); with
    ``how.max_attempts`` > 1 (F18), an approach that met the object (``collision``) is
    followed by the next grasp of ``more`` (skipping ``g``), up to ``max_attempts``
    executions, each failed one an ``attempt`` event. With ``how.near_side`` (F24) such an
    approach that touched on the robot's side returns a :class:`_BaseMove` instead, the
    trace left open."""
    reactive = how.reactive
    more = (c for c in more if c is not g)
    attempt = 1
    while True:
        with clock("execute"):
            # Robots without the reactive execution keep the one-argument call.
            out = robot.execute(g) if reactive is None else robot.execute(g, reactive=reactive)
        near = (how.near_side.first(getattr(out, "touches", ())) if how.near_side is not None
                and out.outcome == "collision" else None)
        if near is not None:
            trace.event("attempt", attempt=attempt, grasp=_grasp(g), outcome=out.outcome, reason=out.reason,
                        **_reactive_steps(out, reactive))
            return _BaseMove(near, attempt, how.near_side.centre)
        if out.outcome != "collision" or attempt >= how.max_attempts:
            break
        nxt = next(more, None)
        if nxt is None:
            break
        trace.event("attempt", attempt=attempt, grasp=_grasp(g), outcome=out.outcome, reason=out.reason,
                    **_reactive_steps(out, reactive))
        g, attempt = nxt, attempt + 1
    if clock.observe:
        clock.observe("execute", wrist=np.asarray(g.wrist, float), opening=float(g.opening), outcome=out.outcome,
                      held=tuple(out.held))
    extra = {"attempts": attempt} if how.max_attempts > 1 else {}
    trace.event("execute", grasp=_grasp(g), outcome=out.outcome, reason=out.reason, held=list(out.held), **extra,
                **_reactive_steps(out, reactive))
    trace.finish(termination, "", outcome=out.outcome)


def _reactive_steps(out, reactive) -> dict:
    """The trace's record of a reactive execution's steps (F19) and touches (F24):
    {"reactive_steps": [...], "touches": [...]}, or nothing for the planned approach (a
    robot's outcome may lack both)."""
    if reactive is None:
        return {}
    return {"reactive_steps": list(getattr(out, "steps", ())),
            "touches": [_touch(t) for t in getattr(out, "touches", ())]}


def _fallback_order(reachable, judge, params: FrameworkParams, hand_ok=lambda g: True, pads_ok=lambda g: True):
    """The reachable grasps in the order the loop executes them when stuck: the planner's
    order, or (``stuck_grasp`` = "most_stable") by the less certain finger's certainty,
    min(s_l, s_r) on the current map, most certain first (the first of equals first);
    with ``hand_ok`` (F12) those whose hand is clear before the others, and of those with
    ``pads_ok`` (F24's ``pad_cone``) the ones whose pads meet the footprint within the
    cone first. A generator: a hand is tested only when its grasp is asked for."""
    order = list(range(len(reachable)))
    if params.stuck_grasp == "most_stable":
        scores = []
        for g in reachable:
            s = judge.evaluate(g.wrist)
            scores.append(min(float(s.left.stability), float(s.right.stability)))
        order.sort(key=lambda i: -scores[i])  # stable: the first of equals stays first
    off_cone, blocked = [], []
    for i in order:
        if not hand_ok(reachable[i]):
            blocked.append(i)
        elif pads_ok(reachable[i]):
            yield reachable[i]
        else:
            off_cone.append(i)
    for i in off_cone + blocked:
        yield reachable[i]


def _fallback(reachable, judge, params: FrameworkParams, hand_ok=lambda g: True, pads_ok=lambda g: True):
    """The grasp executed when stuck: the first of :func:`_fallback_order`."""
    return next(_fallback_order(reachable, judge, params, hand_ok, pads_ok))


def _stuck(robot, reachable, judge, params: FrameworkParams, trace: Trace, clock: _Clock, termination: str,
           how: _Execution, hand_ok=lambda g: True, pads_ok=lambda g: True):
    if params.execute_when_stuck:
        order = _fallback_order(reachable, judge, params, hand_ok, pads_ok)
        return _execute(robot, next(order), trace, clock, termination, how, order)
    trace.finish(termination, "")
