"""The PR2-like gripper: geometry, collision, reach and grasp outcome (C++ core).

Wrist frame: x = approach, y = closing (left finger +y), docs/reference.md section 4 dimensions;
opening up to 0.09 m. :func:`grasp` runs reach -> approach sweep -> close -> loose part
-> friction cone -> squeeze -> lift and reports ``outcome`` in {"success", "unreachable",
"collision", "miss", "slip", "crushed", "loose_part"} with a ``reason``; thresholds in
``docs/world.md``. ``"loose_part"``: a pad holds a part that is not fixed to the object's
body (:class:`~pretouch.world.objects.PartSpec` ``fixed=False``, e.g. a press's knob or lid).
"""

from __future__ import annotations

import numpy as np

from .._core import world as _w

Gripper = _w.Gripper
GripperParams = _w.GripperParams
GraspParams = _w.GraspParams
Reachability = _w.Reachability
#: What :func:`grasp` returns (a bound C++ class): ``outcome``, ``success``, ``reason``,
#: ``object``, ``width`` [m], ``contact_left``/``contact_right`` [m] and
#: ``normal_left``/``normal_right`` (3,), ``cone_angle_left``/``cone_angle_right`` [rad],
#: ``friction``, ``normal_force`` [N], ``squeeze`` [m], ``part_left``/``part_right`` (the
#: name of the part each pad's contact lies on, "table" for the table, "" when that pad
#: found no contact), ``part_index_left``/``part_index_right`` (that part's index, -1
#: without a contact), ``collision_box``, ``collision_object``, ``collision_part`` and
#: ``collision_distance`` (how far before the grasp pose the approach met it [m]; None
#: without a collision).
GraspResult = _w.GraspResult

_GRIPPER = GripperParams()
_GRASP = GraspParams()
_REACH = Reachability()

#: Wrist x to the palm's front face [m] (docs/reference.md section 4), from the C++ model.
PALM_FRONT = _GRIPPER.palm_x_max
#: Wrist x to the fingertip pads' centres [m], from the C++ model.
FINGERTIP_X = _GRIPPER.fingertip_x


def grasp_pose(position, approach, closing) -> np.ndarray:
    """(4, 4) wrist pose whose fingertip centre is at ``position`` [m].

    Parameters
    ----------
    position : array_like, shape (3,)
        Where the fingertips' midpoint goes (the wrist is :data:`FINGERTIP_X`, 0.1615 m,
        behind it).
    approach : array_like, shape (3,)
        Wrist x, the approach direction (normalized here).
    closing : array_like, shape (3,)
        Wrist y, the closing direction (made orthogonal to ``approach``).

    Raises
    ------
    ValueError
        If ``approach`` is zero or ``closing`` parallel to it.
    """
    x = np.asarray(approach, float)
    if not np.linalg.norm(x) > 0:
        raise ValueError("approach must be non-zero")
    x = x / np.linalg.norm(x)
    y = np.asarray(closing, float)
    y = y - y.dot(x) * x
    if not np.linalg.norm(y) > 1e-9:
        raise ValueError("closing must not be parallel to approach")
    y /= np.linalg.norm(y)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2] = x, y, np.cross(x, y)
    pose[:3, 3] = np.asarray(position, float) - FINGERTIP_X * x
    return pose


def reachability(shoulder=None, max_reach: float | None = None,
                 min_reach: float | None = None) -> "Reachability":
    """The arm model with some fields changed (the C++ defaults otherwise)."""
    r = Reachability()
    if shoulder is not None:
        r.shoulder = list(shoulder)
    if max_reach is not None:
        r.max_reach = float(max_reach)
    if min_reach is not None:
        r.min_reach = float(min_reach)
    r.validate()
    return r


def grasp(world: "_w.World", wrist: np.ndarray, target: int, gripper: "Gripper | None" = None, *,
          opening: float = _GRASP.opening, pregrasp_distance: float = _GRASP.pregrasp_distance,
          effort: float = _GRASP.effort, torsion_radius: float = _GRASP.torsion_radius,
          shoulder=tuple(_REACH.shoulder), max_reach: float = _REACH.max_reach,
          min_reach: float = _REACH.min_reach) -> GraspResult:
    """Executes a grasp of object ``target`` against the true geometry.

    Every default is the C++ ``GraspParams`` / ``Reachability`` one.

    Parameters
    ----------
    world : World
    wrist : ndarray, shape (4, 4)
        Wrist frame -> world at the grasp.
    target : int
        Object index.
    opening : float
        Pad separation while approaching [m], <= 0.09.
    pregrasp_distance : float
        Approach length [m].
    effort : float
        Closing force [N].
    torsion_radius : float
        Effective radius of the pads' torsional friction [m].
    shoulder, max_reach, min_reach
        The reach model [m] (its height and back-angle limits stay the defaults).

    Returns
    -------
    GraspResult
    """
    params = GraspParams()
    params.opening = float(opening)
    params.pregrasp_distance = float(pregrasp_distance)
    params.effort = float(effort)
    params.torsion_radius = float(torsion_radius)
    return _w.execute_grasp(world, gripper or Gripper(), wrist, target, params,
                            reachability(shoulder, max_reach, min_reach))
