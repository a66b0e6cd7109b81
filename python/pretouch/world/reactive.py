"""The PR2's contact-reactive grasp execution (Hsiao et al., ICRA 2010; thesis ref. [27]).

The thesis built its framework "on top of the PR2 object manipulation framework proposed
in [27]" (4.2.1): Hsiao, Chitta, Ciocarlie and Jones, "Contact-reactive grasping of
objects with partial shape information". Its grasp execution does not abort at the first
touch, as :func:`pretouch.world.grasp` does. It runs a guarded approach watching the
fingertip pressure arrays and the palm, and it reacts to what they feel
(``pr2_gripper_reactive_approach``, ``reactive_approach``):

- no contact: the hand reaches the grasp pose and closes;
- a contact within ``goal_threshold`` of the grasp pose, on the palm, on both fingertips
  at once, or on a fingertip against the table: it stops there and closes (a palm
  contact short of that gives up instead with ``close_on_palm`` off, F24);
- a contact on one fingertip: it backs off ``back_step`` along the approach, steps
  ``side_step`` sideways toward that finger (the object was wider, or further that
  way, than the plan thought), and approaches the goal shifted by the same step,
  guarded again. After contacts on both fingers at some point the side step is halved;
  after ``num_tries`` such steps it gives up ("ran out of tries").

:func:`reactive_grasp` runs that controller in the world: every motion is swept against
the true geometry one ``approach_step`` at a time (the world's
``Gripper.first_collision``), a contact is the first pose whose boxes overlap a surface,
and the hand stops at the pose before it. A close is :func:`pretouch.world.grasp` from
the pose the hand stopped at, with no approach left (its reach, closing and outcome
model). docs/decisions.md F19 gives the values and what our box hand cannot tell.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .gripper import GraspParams, GraspResult, Gripper, grasp, reachability

__all__ = ["ReactiveParams", "ReactiveResult", "Touch", "reactive_grasp"]

_GRASP = GraspParams()


@dataclass(frozen=True)
class ReactiveParams:
    """The reactive approach's values (``pr2_gripper_reactive_approach``'s defaults).

    Attributes
    ----------
    side_step : float
        Sideways step after a one-fingertip contact [m] (0.015).
    back_step : float
        Back-off along the approach before the side step [m] (0.03).
    num_tries : int
        Side steps allowed (10).
    goal_threshold : float
        A contact this near the grasp pose along the approach counts as arrived [m] (0.01).
    close_on_palm : bool
        A palm contact farther than ``goal_threshold`` from the grasp pose closes the hand
        there (True, the PR2 code's rule), or ends the approach like a fingertip contact
        with no side step left, the hand backing away (False: a robot that can approach
        from elsewhere, docs/decisions.md F24).
    """

    side_step: float = 0.015
    back_step: float = 0.03
    num_tries: int = 10
    goal_threshold: float = 0.01
    close_on_palm: bool = True

    def validate(self) -> "ReactiveParams":
        for name in ("side_step", "back_step", "goal_threshold"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and 0 <= v <= 0.2):
                raise ValueError(f"{name} must be in [0, 0.2] m, got {v!r}")
        if isinstance(self.num_tries, bool) or not isinstance(self.num_tries, (int, np.integer)) \
                or not 0 <= self.num_tries <= 100:
            raise ValueError(f"num_tries must be an integer in [0, 100], got {self.num_tries!r}")
        if not isinstance(self.close_on_palm, (bool, np.bool_)):
            raise ValueError(f"close_on_palm must be a bool, got {self.close_on_palm!r}")
        return self


@dataclass
class ReactiveResult:
    """:func:`reactive_grasp`'s answer: the close's ``result`` (a
    :class:`~pretouch.world.gripper.GraspResult`, or the refused approach's), the
    ``closed_at`` wrist (None when it never closed), the ``steps`` in words and the
    ``contacts`` felt on the way, (link, object index) each (object -1: the table), with
    ``touches``, one :class:`Touch` per contact: where it was felt."""

    result: GraspResult
    closed_at: np.ndarray | None
    steps: list[str] = field(default_factory=list)
    contacts: list[tuple[str, int]] = field(default_factory=list)
    touches: list["Touch"] = field(default_factory=list)

    @property
    def outcome(self) -> str:
        return str(self.result.outcome)

    @property
    def reason(self) -> str:
        return "; ".join(self.steps + [str(self.result.reason)])


@dataclass(frozen=True)
class Touch:
    """One contact of a guarded move, as the robot knows it: the touching ``link``;
    ``point`` [m] (world), the centre of that link's leading face (along the approach) at
    the first pose that overlapped, which a fingertip pressure array or a palm contact
    localises to a few millimetres; and ``short`` [m], how far before the move's goal the
    hand stopped, along the approach. ``part`` is the simulator's truth (the touched
    part's name, "" for the table), for reports; a real robot reports ""."""

    link: str
    point: tuple[float, float, float]
    short: float
    part: str = ""


def _path(start: np.ndarray, end: np.ndarray, step: float) -> np.ndarray:
    """Wrist poses from ``start`` to ``end`` (same rotation) at most ``step`` apart, both ends in."""
    d = end[:3, 3] - start[:3, 3]
    n = max(1, int(np.ceil(np.linalg.norm(d) / step)))
    poses = np.repeat(start[None], n + 1, axis=0)
    poses[:, :3, 3] = start[:3, 3] + np.linspace(0.0, 1.0, n + 1)[:, None] * d
    return poses


def _shifted(pose: np.ndarray, v: np.ndarray) -> np.ndarray:
    p = pose.copy()
    p[:3, 3] = pose[:3, 3] + v
    return p


@dataclass
class _Move:
    """A guarded move: the pose it stopped at (the last without contact; None when the
    start already touched), and the first contact's pose, link and object (None: none)."""

    stopped: np.ndarray | None
    contact_pose: np.ndarray | None = None
    link: str = ""
    object: int = -2
    part: int = -1


def reactive_grasp(world, wrist, target: int, gripper: Gripper | None = None, *, opening: float = _GRASP.opening,
                   pregrasp_distance: float = _GRASP.pregrasp_distance, shoulder=None,
                   params: ReactiveParams | None = None) -> ReactiveResult:
    """Executes a grasp of object ``target`` with the contact-reactive approach.

    Without a contact on the way this is :func:`pretouch.world.grasp` (the same sweep,
    the same close); a refused start (the target or the pregrasp pose out of reach, the
    hand touching at the pregrasp pose) is its refusal too.

    Parameters
    ----------
    world : World
    wrist : ndarray, shape (4, 4)
        The planned grasp pose (wrist -> world); the approach is its x axis, the closing
        direction its y axis (the left finger at +y).
    target : int
        Object index.
    gripper : Gripper, optional
    opening : float
        Pad separation while approaching [m].
    pregrasp_distance : float
        The approach's length [m], >= 0.
    shoulder : (3,), optional
        The arm model's shoulder (:func:`pretouch.world.gripper.reachability`).
    params : ReactiveParams, optional

    Returns
    -------
    ReactiveResult
        ``result.outcome`` "collision" when the controller gave up (out of tries, a side
        step or shifted goal out of reach): the hand backs away, the object stays.
    """
    if params is not None and not isinstance(params, ReactiveParams):
        raise ValueError(f"params must be None or a ReactiveParams, got {params!r}")
    params = (params or ReactiveParams()).validate()
    gripper = gripper or Gripper()
    w = np.asarray(wrist, float)
    if w.shape != (4, 4) or not np.all(np.isfinite(w)):
        raise ValueError(f"wrist must be a finite (4, 4) pose, got shape {w.shape}")
    if not (np.isfinite(pregrasp_distance) and pregrasp_distance >= 0):
        raise ValueError(f"pregrasp_distance must be >= 0 m, got {pregrasp_distance!r}")
    reach_kw = {} if shoulder is None else {"shoulder": tuple(float(v) for v in shoulder)}
    reach = reachability(**reach_kw)
    step = float(_GRASP.approach_step)
    a = w[:3, 0] / np.linalg.norm(w[:3, 0])
    y = w[:3, 1] / np.linalg.norm(w[:3, 1])

    # The planned approach, swept as pretouch.world.grasp sweeps it.
    first = grasp(world, w, target, gripper, opening=opening, pregrasp_distance=pregrasp_distance, **reach_kw)
    out = ReactiveResult(result=first, closed_at=None)
    if first.outcome != "collision":
        out.closed_at = None if first.outcome == "unreachable" else w
        return out
    if float(first.collision_distance) >= pregrasp_distance - 1e-12:
        out.steps.append(f"{first.collision_box} touching at the pregrasp pose")
        return out

    def guarded(start: np.ndarray, end: np.ndarray) -> _Move:
        poses = _path(start, end, step)
        hit = gripper.first_collision(world, poses, opening)
        if hit is None:
            return _Move(poses[-1])
        i, link, obj, part = hit
        return _Move(poses[i - 1] if i > 0 else None, poses[i], str(link), int(obj), int(part))

    def touch(move: _Move) -> Touch:
        pose = move.contact_pose
        name, box, half = next(b for b in gripper.boxes(pose, opening) if b[0] == move.link)
        point = np.asarray(box, float)[:3, 3] + float(half[0]) * a  # the leading face's centre
        stop = move.stopped if move.stopped is not None else pose
        part = str(world.part_name(move.object, move.part)) if move.object >= 0 and move.part >= 0 else ""
        return Touch(move.link, tuple(float(v) for v in point), float(np.dot(goal[:3, 3] - stop[:3, 3], a)), part)

    def close(pose: np.ndarray, why: str) -> ReactiveResult:
        out.steps.append(why)
        out.closed_at = pose
        out.result = grasp(world, pose, target, gripper, opening=opening, pregrasp_distance=0.0, **reach_kw)
        return out

    def give_up(why: str) -> ReactiveResult:
        out.steps.append(why)
        out.result = first  # the approach met the object: a collision, the object left in place
        return out

    goal = w
    move = guarded(_shifted(w, -pregrasp_distance * a), goal)
    side = float(params.side_step)
    ever_left = ever_right = False
    tries = 0
    while True:
        if move.contact_pose is None:
            return close(goal, "reached the grasp pose")
        out.contacts.append((move.link, move.object))
        out.touches.append(touch(move))
        if move.stopped is None:
            return give_up(f"{move.link} touching at the start of a move")
        if float(np.dot(goal[:3, 3] - move.stopped[:3, 3], a)) <= params.goal_threshold:
            return close(move.stopped, f"{move.link} contact within {params.goal_threshold} m of the grasp pose")
        if move.link == "palm":
            if not params.close_on_palm:
                return give_up("palm contact; not closing short of the grasp pose")
            return close(move.stopped, "palm contact")
        if {"left_finger", "right_finger"} <= {c[0] for c in gripper.collisions(world, move.contact_pose, opening)}:
            return close(move.stopped, "both fingertips touching")
        if move.object < 0:
            return close(move.stopped, f"{move.link} touching the table")
        if tries >= params.num_tries:
            return give_up(f"{move.link} contact; out of tries after {tries} side steps")
        # One fingertip touched: back off, step toward that finger, approach the shifted goal.
        left = move.link == "left_finger"
        ever_left, ever_right = ever_left or left, ever_right or not left
        if ever_left and ever_right:  # contacts on both sides: the step was too large
            side /= 2.0
            ever_left, ever_right = left, not left
        tries += 1
        out.steps.append(f"{move.link} contact: back {params.back_step} m, {side:.4f} m to the "
                         f"{'left' if left else 'right'}")
        back = _shifted(move.stopped, -params.back_step * a)
        v = (side if left else -side) * y
        goal = _shifted(goal, v)
        for pose, what in ((back, "back-off"), (_shifted(back, v), "side step"), (goal, "shifted goal")):
            why = reach.check(pose)
            if why:
                return give_up(f"{what} out of reach: {why}")
        retreat = guarded(move.stopped, back)
        if retreat.contact_pose is not None:
            return give_up(f"backing off, the {retreat.link} met a surface")
        move = guarded(back, _shifted(back, v))
        if move.contact_pose is None:
            move = guarded(move.stopped, goal)
