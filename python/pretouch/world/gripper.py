"""The PR2-like gripper: geometry, collision, reach and grasp outcome (C++ core).

Wrist frame: x = approach, y = closing (left finger +y), facts.md section 4 dimensions;
opening up to 0.09 m. :func:`grasp` runs reach -> approach sweep -> close -> friction cone
-> squeeze -> lift and reports ``outcome`` in {"success", "unreachable", "collision",
"miss", "slip", "crushed"} with a ``reason``; thresholds in ``docs/world.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._core import world as _w

Gripper = _w.Gripper

#: Wrist x to the palm's front face [m] (facts.md section 4).
PALM_FRONT = 0.138


@dataclass
class GraspResult:
    """What happened. Points [m] and normals (unit, outward) in the world frame."""

    outcome: str
    reason: str
    object: int
    width: float
    contact_left: np.ndarray
    contact_right: np.ndarray
    normal_left: np.ndarray
    normal_right: np.ndarray
    cone_angle_left: float
    cone_angle_right: float
    friction: float
    normal_force: float
    squeeze: float
    collision_box: str
    collision_object: int | None

    @property
    def success(self) -> bool:
        return self.outcome == "success"


def grasp_pose(position, approach, closing) -> np.ndarray:
    """(4, 4) wrist pose whose fingertip centre is at ``position`` [m].

    Parameters
    ----------
    position : array_like, shape (3,)
        Where the fingertips' midpoint goes (the wrist is 0.1615 m behind it).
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
    pose[:3, 3] = np.asarray(position, float) - 0.1615 * x
    return pose


def grasp(world: "_w.World", wrist: np.ndarray, target: int, gripper: "Gripper | None" = None, *,
          opening: float = 0.09, pregrasp_distance: float = 0.10, effort: float = 25.0,
          torsion_radius: float = 0.005, shoulder=(-0.6, -0.188, 0.95), max_reach: float = 0.82,
          min_reach: float = 0.25) -> GraspResult:
    """Executes a grasp of object ``target`` against the true geometry.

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
        The reach model [m].

    Returns
    -------
    GraspResult
    """
    d = _w.execute_grasp(world, gripper or Gripper(), wrist, target, opening=opening,
                         pregrasp_distance=pregrasp_distance, effort=effort, torsion_radius=torsion_radius,
                         shoulder=list(shoulder), max_reach=max_reach, min_reach=min_reach)
    return GraspResult(**d)
