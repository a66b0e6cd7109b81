"""Grasp planning of thesis chapter 5: the planner's object box (PCA or weighted PCA), the
cluster grasp planner of Hsiao et al. (2010) and grasp stability (eq. 5.3).

All in the compiled core; this module adds keyword construction of the parameter
structs (their defaults live in C++, docs/reference.md section 4) and the reach check of
probe poses against :mod:`pretouch.world`'s arm model.

Frames: clouds are (N, 3) arrays [m] in a frame with z up (the table normal); poses are
(4, 4) arrays, wrist -> cloud frame, with wrist x = approach and y = closing (the left
finger at +y), as in :mod:`pretouch.world.gripper`.

Example
-------
>>> import numpy as np
>>> from pretouch import grasping
>>> rng = np.random.default_rng(0)
>>> cloud = rng.uniform([-0.02, -0.02, 0.75], [0.02, 0.02, 0.9], (2000, 3))
>>> plan = grasping.plan_grasps(cloud)                 # the original planner
>>> plan.grasps[0].family
'side'
>>> s = grasping.grasp_stability(cloud, np.full(len(cloud), 0.9), plan.grasps[0].wrist)
>>> bool(s.stable)
True
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._core import grasping as _g
from ._core import world as _w
from . import _checks, _params

BoxParams = _g.BoxParams
PlannerParams = _g.PlannerParams
StabilityParams = _g.StabilityParams
ObjectBox = _g.ObjectBox
XYMoments = _g.XYMoments
PlanResult = _g.PlanResult
GraspCandidate = _g.GraspCandidate
GraspFeatures = _g.GraspFeatures
ContactStability = _g.ContactStability
StabilityResult = _g.StabilityResult
FingerContact = _g.FingerContact
#: The tip-mounted pipe's opening outward of the pad face [m]: the world's default (its one home).
_TIP_INSET = _w.SeashellParams().tip_inset

#: Names of the nine quality features, in the order of ``GraspFeatures.as_list()``.
FEATURE_NAMES = ("point_count", "palm_dist", "side_dist", "overhead", "fits_in_hand", "not_edge",
                 "orthogonality", "centred_dist", "collision_points")

#: The deployed code's stability values (docs/reference.md section 3); the struct's
#: defaults are the thesis text's (k = 40, s_t = 0.7).
DEPLOYED_STABILITY = {"k": 10, "threshold": 0.9}


# Parameter structs pickle by their fields (for Dask workers).
_params.picklable(BoxParams, PlannerParams, StabilityParams)


def box_params(**overrides: Any) -> BoxParams:
    """:class:`BoxParams` with ``overrides`` (check_fraction, empty_space_width [m], ...)."""
    return _params.with_overrides(BoxParams, None, overrides, "box")


def planner_params(base: PlannerParams | None = None, **overrides: Any) -> PlannerParams:
    """:class:`PlannerParams` (the facts' values by default) with ``overrides``.

    Raises
    ------
    InputError
        For an unknown name or a value out of range (the message names it).
    """
    return _params.with_overrides(PlannerParams, base, overrides, "planner")


def stability_params(base: StabilityParams | None = None, **overrides: Any) -> StabilityParams:
    """:class:`StabilityParams` (thesis text: k = 40, s_t = 0.7) with ``overrides``;
    ``stability_params(**DEPLOYED_STABILITY)`` gives the deployed code's."""
    return _params.with_overrides(StabilityParams, base, overrides, "stability")


def weighted_xy_moments(points, weights=None) -> XYMoments:
    """Weighted x-y mean [m] and covariance [m^2] (normalised by the weight sum).

    Parameters
    ----------
    points : array_like, shape (N, 3)
    weights : array_like, shape (N,), optional
        >= 0 with a positive sum; unit weights when omitted.
    """
    return _g.weighted_xy_moments(points, weights)


def find_object_box(points, weights=None, params: BoxParams | None = None, **overrides: Any) -> ObjectBox:
    """The planner's object frame and bounding box.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The cluster [m], z up.
    weights : array_like, shape (N,), optional
        Occupancy probabilities for the weighted PCA; the plain PCA when omitted.
    params : BoxParams, optional
        The outlier trim; ``overrides`` set its fields by name.

    Returns
    -------
    ObjectBox
        ``object_to_cloud`` (4, 4), ``min``/``max``/``dims`` [m] in the object frame,
        ``yaw`` [rad], ``table_height`` [m], the kept ``points`` (M, 3, object frame).
    """
    if params is None or overrides:
        params = _params.with_overrides(BoxParams, params, overrides, "box")
    return _g.find_object_box(points, weights, params)


def plan_grasps(points, weights=None, params: PlannerParams | None = None, **overrides: Any) -> PlanResult:
    """Grasp candidates for a cluster, best first.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The cluster [m], z up.
    weights : array_like, shape (N,), optional
        Occupancy probabilities of a probabilistic cloud (the thesis's planner: weighted
        PCA box). Omitted: the original planner.
    params : PlannerParams, optional
        ``overrides`` set its fields by name (e.g. ``seed=3``, ``backoff_depth_steps=5``).

    Returns
    -------
    PlanResult
        ``grasps``: :class:`GraspCandidate` with ``wrist`` and ``pregrasp`` (4, 4),
        ``opening`` [m], ``features``, ``quality``, ``probability``, ``family``.

    Raises
    ------
    ValueError
        For an empty or malformed cloud or bad parameters. A cloud with no graspable
        pose gives an empty ``grasps``.
    """
    if params is None or overrides:
        params = _params.with_overrides(PlannerParams, params, overrides, "planner")
    return _g.plan_grasps(points, weights, params)


def grasp_stability(points, probabilities, wrist, params: StabilityParams | None = None,
                    **overrides: Any) -> StabilityResult:
    """s_l and s_r of one grasp (eq. 5.3) and the probe of each side.

    For many grasps on one cloud, build a :class:`ContactStability` once and call its
    ``evaluate(wrist)``.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        The probabilistic cloud [m].
    probabilities : array_like, shape (N,)
        Occupancy probability of each point, in [0, 1].
    wrist : array_like, shape (4, 4)
        The grasp's wrist pose.
    """
    if params is None or overrides:
        params = _params.with_overrides(StabilityParams, params, overrides, "stability")
    return ContactStability(points, probabilities, params).evaluate(wrist)


def reach_check(wrist, **reach: Any) -> str:
    """``""`` when ``wrist`` (4, 4) is within :mod:`pretouch.world`'s arm reach, else why
    not. ``reach``: shoulder (3,) [m], min_reach, max_reach, min_height, max_height [m],
    max_back_angle [rad]; defaults from the C++ ``world::Reachability``."""
    return _g.reach_check(wrist, **reach)


def probe_reachable(contact: FingerContact, **reach: Any) -> tuple[bool, str]:
    """Whether the probe of ``contact`` can start: its ``probe_wrist`` within reach.

    Returns
    -------
    (bool, str)
        Reachable, and the reason when not.
    """
    why = reach_check(contact.probe_wrist, **reach)
    return why == "", why


def straddle_probe(wrist, contact: FingerContact, other: FingerContact, params: StabilityParams | None = None,
                   clearance: float = 0.01) -> tuple[np.ndarray, float, float] | None:
    """The probe of ``contact`` taken from its planned grasp (thesis 5.4.3): the hand keeps
    the grasp's orientation, opened to the gripper's widest, and is shifted along the
    probing finger's closing direction so that its pad centre lies on the line through the
    contact centroid, up to ``params.probe_backoff`` before it; the object stays between
    the fingers, so only the probing pad approaches the surface (the other finger moves
    away from the far side). The backoff shrinks so that the other pad starts ``clearance``
    [m] beyond the other finger's contact centroid.

    Parameters
    ----------
    wrist : array_like, shape (4, 4)
        The planned grasp's wrist pose.
    contact, other : FingerContact
        The probing finger's contact area and the other finger's (from ``evaluate(wrist)``).
    params : StabilityParams, optional
        ``probe_backoff`` [m]; the pad geometry is :mod:`pretouch.world`'s gripper.
    clearance : float
        [m], >= 0.

    Returns
    -------
    (wrist (4, 4), opening [m], backoff [m]) or None
        None when the object is too wide to straddle with ``clearance`` and 5 mm of
        backoff (the hand cannot start outside the contact area).
    """
    from .world.gripper import FINGERTIP_X
    params = params or StabilityParams()
    clearance = _checks.non_negative_float("clearance", clearance)
    w = _checks.pose("wrist", wrist)
    _contact_arg("contact", contact)
    _contact_arg("other", other)
    r = w[:3, :3]
    if not np.linalg.norm(r[:, 1]) > 0:
        raise ValueError("wrist must have a non-zero closing axis (its y column)")
    y = r[:, 1] / np.linalg.norm(r[:, 1])
    direction = -y if contact.left else y  # the probing finger's closing direction
    opening = float(_w.Gripper().max_opening)
    centroid = np.asarray(contact.centroid, float)
    width = float(np.dot(np.asarray(other.centroid, float) - centroid, direction))
    backoff = min(float(params.probe_backoff), opening - max(width, 0.0) - clearance)
    if backoff < 0.005:
        return None
    pad_local = np.array([FINGERTIP_X, (0.5 if contact.left else -0.5) * opening, 0.0])
    out = w.copy()
    out[:3, 3] = centroid - backoff * direction - r @ pad_local
    return out, opening, backoff


def tip_pipe_wrist(pipe_point, approach, opening: float, rolled: bool = False,
                   tip_inset: float | None = None) -> np.ndarray:
    """The level wrist that puts the tip-mounted pipe of the left finger (on its end face,
    ``tip_inset`` outward of the pad face: ``mount="tip"`` of
    :func:`pretouch.world.seashell_geometry`) at ``pipe_point`` looking along ``approach``
    (the wrist's x), the hand open to ``opening``; rolled: half a turn about the approach
    (wrist z down), the same pipe line with the palm and the other finger on the other side.

    Parameters
    ----------
    pipe_point : (3,) [m]
    approach : (3,)
        A horizontal unit vector (the hand is level).
    opening : float
        Pad separation [m].
    rolled : bool
    tip_inset : float, optional
        [m]: where the robot's pipe is; ``SeashellParams().tip_inset`` (4 mm, the robot's
        default) when None.

    Returns
    -------
    (4, 4) wrist -> world
    """
    from .world.gripper import _GRIPPER as gripper

    inset = _tip_inset_arg(tip_inset)
    if not (isinstance(opening, (int, float, np.floating)) and 0 < opening <= gripper.max_opening):
        raise ValueError(f"opening must be in (0, max_opening] m, got {opening!r}")
    try:
        a = _checks.point("approach", approach)
    except ValueError:
        raise ValueError(f"approach must be a horizontal unit vector (3,), got {approach!r}") from None
    if not (abs(a[2]) < 1e-9 and abs(np.hypot(a[0], a[1]) - 1.0) < 1e-9):
        raise ValueError(f"approach must be a horizontal unit vector (3,), got {approach!r}")
    return _tip_wrist(_checks.point("pipe_point", pipe_point), a, float(opening), bool(rolled), inset)


def _tip_inset_arg(tip_inset) -> float:
    """``tip_inset`` checked, the world's default for None."""
    from .world.gripper import _GRIPPER as gripper

    inset = _TIP_INSET if tip_inset is None else tip_inset
    if not (isinstance(inset, (int, float, np.floating)) and np.isfinite(inset)
            and 0 < inset < gripper.finger_thickness):
        raise ValueError(f"tip_inset must be in (0, finger_thickness) m, got {tip_inset!r}")
    return float(inset)


def _tip_wrist(pipe_point: np.ndarray, approach: np.ndarray, opening: float, rolled: bool, inset: float) -> np.ndarray:
    """:func:`tip_pipe_wrist` on checked arguments (tip_probe's, derived from a checked contact)."""
    from .world.gripper import _GRIPPER as gripper

    ax, ay = float(approach[0]), float(approach[1])
    # No np.cross (tip_probe asks this for every unstable contact of every candidate): with
    # z = (0, 0, s), z x x is (-s x_y, s x_x, 0) exactly.
    s = -1.0 if rolled else 1.0  # wrist z: up, or down (rolled)
    r = np.array([[ax, -s * ay, 0.0], [ay, s * ax, 0.0], [0.0, 0.0, s]])
    pipe_local = np.array([gripper.finger_x_max, 0.5 * opening + inset, 0.0])
    out = np.eye(4)
    out[:3, :3] = r
    out[:3, 3] = pipe_point - r @ pipe_local
    return out


def tip_probe(contact: FingerContact, params: StabilityParams | None = None, rolled: bool = False,
              tip_inset: float | None = None) -> tuple[np.ndarray, float, float]:
    """The probe of ``contact`` with the tip-mounted pipe (thesis 5.4.3's "tip-mounted
    pretouch sensor"; docs/decisions.md F20): the hand points its approach (wrist x) along
    the contact's probing direction, level, the left finger's pipe on the line through the
    contact centroid, ``params.probe_backoff`` before it, the hand open to its widest
    (:func:`tip_pipe_wrist`). The probe moves the hand along its own x, fingertips first,
    as the authors' probe does (each reading 0.2 mm along the wrist's x).

    Parameters
    ----------
    contact : FingerContact
        The contact area to probe (its ``centroid`` and horizontal ``direction``).
    params : StabilityParams, optional
        ``probe_backoff`` [m].
    rolled : bool
        The hand rolled half a turn about its approach (wrist z down, the authors' pose).
    tip_inset : float, optional
        As :func:`tip_pipe_wrist`'s: where the robot's pipe is.

    Returns
    -------
    (wrist (4, 4), opening [m], backoff [m])
    """
    from .world.gripper import _GRIPPER as gripper

    params = params or StabilityParams()
    _contact_arg("contact", contact)
    inset = _tip_inset_arg(tip_inset)
    dx, dy, _ = contact.direction
    d = np.array([dx, dy, 0.0])
    n = np.linalg.norm(d)
    if not n > 1e-9:
        raise ValueError("contact.direction must have a horizontal component")
    x = d / n  # wrist x, level
    opening = float(gripper.max_opening)
    backoff = float(params.probe_backoff)
    wrist = _tip_wrist(np.asarray(contact.centroid, float) - backoff * x, x, opening, bool(rolled), inset)
    return wrist, opening, backoff


def _contact_arg(name: str, contact) -> None:
    """A contact area as the probes read it (a :class:`FingerContact`, or anything with its
    ``left``, finite (3,) ``centroid`` and ``direction``): else a ValueError naming it."""
    if not all(hasattr(contact, a) for a in ("left", "centroid", "direction")):
        raise ValueError(f"{name} must be a FingerContact (left, centroid, direction), got {contact!r}")
    _checks.point(f"{name}.centroid", contact.centroid)
    _checks.point(f"{name}.direction", contact.direction)


def features_array(plan: PlanResult) -> np.ndarray:
    """(len(plan.grasps), 9) array of the features, columns :data:`FEATURE_NAMES`."""
    if not hasattr(plan, "grasps"):
        raise ValueError(f"plan must be a PlanResult, got {plan!r}")
    return np.array([g.features.as_list() for g in plan.grasps], dtype=float).reshape(-1, len(FEATURE_NAMES))


__all__ = ["BoxParams", "PlannerParams", "StabilityParams", "ObjectBox", "XYMoments", "PlanResult",
           "GraspCandidate", "GraspFeatures", "ContactStability", "StabilityResult", "FingerContact",
           "FEATURE_NAMES", "DEPLOYED_STABILITY", "box_params", "planner_params", "stability_params",
           "weighted_xy_moments", "find_object_box", "plan_grasps", "grasp_stability", "reach_check",
           "probe_reachable", "straddle_probe", "tip_pipe_wrist", "tip_probe", "features_array"]
