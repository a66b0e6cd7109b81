"""The hand's path against the map before a grasp is executed (docs/decisions.md F12).

The cluster planner tests its hand model at the grasp pose against the points of its
object box only, and that box trims outliers (the original planner's rule): on the coffee
press it drops the knob's top, and high-point grasps over the knob press the palm into
it. :func:`hand_clearance` tests what the robot will do, as the PR2 pipeline's arm
planner checked a motion against its collision map: the palm and fingers at the executed
opening, at every cell-sized step of the approach from the pregrasp pose to the grasp
pose, against every occupied map cell (p above the map's occupancy threshold) whose
centre they contain. Unknown cells do not block: the camera-rate insertion leaves free
space far from surfaces unknown (thousands of the hand's cells at grasps that hold).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..world import Gripper

__all__ = ["Clearance", "hand_cells", "hand_clearance"]


@dataclass
class Clearance:
    """:func:`hand_clearance`'s answer: ``occupied`` cells (above the table's layer) the
    hand's path enters, of ``cells`` it enters."""

    occupied: int
    cells: int

    @property
    def clear(self) -> bool:
        """No occupied cell on the path."""
        return self.occupied == 0


def hand_cells(wrist, opening: float, resolution: float, gripper: Gripper | None = None,
               pregrasp_distance: float = 0.10) -> np.ndarray:
    """Centres [m] of the map cells (edge ``resolution``, OctoMap's grid: centres at
    (n + 1/2) res) that contain a point of the hand's boxes, at every step of at most one
    cell from the pregrasp pose (``pregrasp_distance`` back along the wrist's x) to
    ``wrist``. A cell counts when its centre lies inside a box (the planner's rule for
    cloud points).

    Parameters
    ----------
    wrist : array_like, shape (4, 4)
        The grasp's wrist pose (wrist -> world).
    opening : float
        Pad separation during the approach [m].
    resolution : float
        Cell edge [m], > 0.
    gripper : Gripper, optional
        The hand's boxes (``pretouch.world.Gripper()`` by default).
    pregrasp_distance : float
        [m], >= 0.

    Returns
    -------
    ndarray, shape (N, 3)
        Distinct cell centres.
    """
    w = _checks.pose("wrist", wrist)
    opening = _checks.non_negative_float("opening", opening)
    resolution = _checks.positive_float("resolution", resolution)
    pregrasp_distance = _checks.non_negative_float("pregrasp_distance", pregrasp_distance)
    gripper = gripper or Gripper()
    # The sweep in the core (world::hand_cells): numpy's arithmetic test for test (the
    # poses of np.linspace(pregrasp_distance, 0, steps + 1), each box's world AABB, the
    # centre's (c - t) R within the half extents), with the union kept in a dense grid
    # instead of 63 boxes' cell lists and a sort; the same cells in the same order
    # (checked against the numpy sweep on 2,200 random poses, resolutions and openings).
    # It refuses, by name, a wrist beyond 1e4 m and a sweep of more than 5e7 cell tests.
    keys = gripper.hand_cells(w, opening, resolution, pregrasp_distance)
    return (keys + 0.5) * resolution


def hand_clearance(occupancy_map, wrist, opening: float, table_height: float, gripper: Gripper | None = None,
                   pregrasp_distance: float = 0.10) -> Clearance:
    """Whether the approach and the grasp pose of ``wrist`` keep the hand out of the map's
    occupied cells.

    Parameters
    ----------
    occupancy_map : OccupancyMap
    wrist : array_like, shape (4, 4)
        The grasp's wrist pose (wrist -> world).
    opening : float
        The executed opening [m].
    table_height : float
        Cells whose centre lies within 1.5 cells above it are the table's layer, which the
        fingers may skim [m].
    gripper : Gripper, optional
    pregrasp_distance : float
        [m], >= 0.

    Returns
    -------
    Clearance
    """
    if not np.isfinite(table_height):
        raise ValueError(f"table_height must be finite [m], got {table_height!r}")
    res = float(occupancy_map.resolution)
    c = hand_cells(wrist, opening, res, gripper, pregrasp_distance)
    c = c[c[:, 2] > table_height + 1.5 * res]
    if not len(c):
        return Clearance(0, 0)
    mp = occupancy_map.params
    # unknown = 0: a cell no update reached does not block (see the module's docstring).
    p = np.asarray(occupancy_map.probability(c, unknown=0.0), float)
    occupied = (p > mp.occupancy_threshold) | (mp.threshold_inclusive & (p == mp.occupancy_threshold))
    return Clearance(int(np.sum(occupied)), int(len(c)))
