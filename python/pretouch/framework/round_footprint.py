"""Side grasps around a round footprint (docs/decisions.md F17; beyond the thesis).

The cluster planner places its side grasps on the axes of the box it fits to the map's
cloud. Of a transparent round object the camera sees the front arc of its opaque foot, the
priors extend that crescent upward, and the box is the crescent's: its side grasps close
across 3 cm of a 75 mm beaker and put the far finger in the glass (docs/framework.md,
"Results: the glass press"). The seen arc itself says more: fitted with a circle, it gives
the footprint's centre and radius to a millimetre. :func:`fit_round_footprint` fits it
(RANSAC, then least squares on the inliers) and refuses an outline that is not round
(a box's two faces, a scatter); :func:`round_side_grasps` puts horizontal side grasps
around it, the pads on a line through the centre, the palm a margin off the rim, from
every approach direction and at the heights of the planner's side sweep.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..world import Gripper

__all__ = ["RoundFootprint", "RoundSideGrasp", "fit_round_footprint", "pad_contact_angle", "round_side_grasps"]


@dataclass(frozen=True)
class RoundFootprint:
    """A circle fitted to an object's points seen from above: ``centre`` (x, y) [m],
    ``radius`` [m], ``rms`` [m] of the inliers' distances to it, ``inliers`` (their share
    of the points, 0-1)."""

    centre: tuple[float, float]
    radius: float
    rms: float
    inliers: float


@dataclass(frozen=True)
class RoundSideGrasp:
    """A side grasp of :func:`round_side_grasps`, with the attributes of the planner's
    :class:`pretouch.grasping.GraspCandidate` that the loop reads."""

    wrist: np.ndarray
    pregrasp: np.ndarray
    opening: float
    quality: float
    probability: float
    family: str = "round_side"


def _real(v) -> bool:
    """A real number (not a bool): what the fit's and the grasps' scalar arguments must be."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _circle_through(a: np.ndarray, b: np.ndarray, c: np.ndarray):
    """Centre and radius of the circle through three points (None when collinear)."""
    d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    if abs(d) < 1e-12:
        return None
    aa, bb, cc = a @ a, b @ b, c @ c
    ux = (aa * (b[1] - c[1]) + bb * (c[1] - a[1]) + cc * (a[1] - b[1])) / d
    uy = (aa * (c[0] - b[0]) + bb * (a[0] - c[0]) + cc * (b[0] - a[0])) / d
    return np.array([ux, uy]), float(np.hypot(a[0] - ux, a[1] - uy))


def _least_squares_circle(xy: np.ndarray, centre: np.ndarray, radius: float, iterations: int = 10):
    """Gauss-Newton on the geometric distances |p - c| - r from a start (c, r)."""
    c, r = centre.astype(float).copy(), float(radius)
    for _ in range(iterations):
        d = np.hypot(xy[:, 0] - c[0], xy[:, 1] - c[1])
        d = np.maximum(d, 1e-12)
        jac = np.column_stack([-(xy[:, 0] - c[0]) / d, -(xy[:, 1] - c[1]) / d, -np.ones(len(xy))])
        step, *_ = np.linalg.lstsq(jac, -(d - r), rcond=None)
        c, r = c + step[:2], r + float(step[2])
        if np.linalg.norm(step) < 1e-9:
            break
    return c, r


def fit_round_footprint(points, tolerance: float = 0.004, min_inliers: float = 0.7,
                        radius_range: tuple[float, float] = (0.01, 0.15), iterations: int = 200,
                        seed: int = 0) -> RoundFootprint | None:
    """A circle through the x-y of ``points``, or None when their outline is not round.

    Parameters
    ----------
    points : array_like, shape (N, 3) or (N, 2)
        The object's points [m] (z up; only x, y are used).
    tolerance : float
        [m], > 0: a point within it of the circle is an inlier. 4 mm: the Kinect's range
        noise at the table's distance (docs/world.md) and a map cell's half-width.
    min_inliers : float
        In (0, 1]: the inliers' smallest share for a round outline.
    radius_range : (float, float)
        [m]: the radii a tabletop object's footprint may have (0 < lo < hi).
    iterations : int
        RANSAC draws (>= 1), from ``seed``.
    seed : int

    Returns
    -------
    RoundFootprint or None
        None with fewer than 10 points, no circle of a radius in range, fewer inliers than
        ``min_inliers``, or an inlier rms above ``tolerance``.
    """
    try:
        p = _checks.real_array("points", points, ndim=2, allow_empty=True)
    except ValueError:
        raise ValueError(f"points must be a finite (N, 2) or (N, 3) array, got {points!r}") from None
    if p.shape[1] not in (2, 3):
        raise ValueError(f"points must be a finite (N, 2) or (N, 3) array, got shape {p.shape}")
    if not (_real(tolerance) and np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance must be > 0 m, got {tolerance!r}")
    if not (_real(min_inliers) and 0 < min_inliers <= 1):
        raise ValueError(f"min_inliers must be in (0, 1], got {min_inliers!r}")
    if not (np.shape(radius_range) == (2,) and all(_real(v) for v in radius_range)
            and 0 < radius_range[0] < radius_range[1] and np.isfinite(radius_range[1])):
        raise ValueError(f"radius_range must be 0 < lo < hi [m], got {radius_range!r}")
    lo, hi = (float(v) for v in radius_range)
    if isinstance(iterations, bool) or not isinstance(iterations, (int, np.integer)) or iterations < 1:
        raise ValueError(f"iterations must be an integer >= 1, got {iterations!r}")
    seed = _checks.seed("seed", seed)
    xy = p[:, :2]
    n = len(xy)
    if n < 10:
        return None
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(int(iterations)):
        fit = _circle_through(*xy[rng.choice(n, 3, replace=False)])
        if fit is None or not lo < fit[1] < hi:
            continue
        inl = np.abs(np.hypot(xy[:, 0] - fit[0][0], xy[:, 1] - fit[0][1]) - fit[1]) < tolerance
        if best is None or inl.sum() > best[2].sum():
            best = (fit[0], fit[1], inl)
    if best is None or best[2].mean() < min_inliers:
        return None
    c, r = _least_squares_circle(xy[best[2]], best[0], best[1])
    if not lo < r < hi:
        return None
    d = np.hypot(xy[best[2], 0] - c[0], xy[best[2], 1] - c[1]) - r
    rms = float(np.sqrt(np.mean(d * d)))
    if rms > tolerance:
        return None
    return RoundFootprint((float(c[0]), float(c[1])), float(r), rms, float(best[2].mean()))


def round_side_grasps(footprint: RoundFootprint, table_height: float, top: float, planner,
                      quality: float = 0.0, probability: float = 0.5, yaw_step_deg: float = 15.0,
                      palm_margin: float = 0.005, gripper: Gripper | None = None) -> list[RoundSideGrasp]:
    """Horizontal side grasps around ``footprint``: for every approach direction (every
    ``yaw_step_deg`` about the vertical through the centre) and every height of the
    planner's side sweep (wrist ``side_grasp_start_height`` above the table, then every
    ``side_step``, while the pads stay below ``top``), the hand approaching the centre
    with the pads on a line through it and the palm ``palm_margin`` off the rim.

    Parameters
    ----------
    footprint : RoundFootprint
    table_height : float
        [m].
    top : float
        The object's highest point the map holds [m]: the pads' top edge stays below it.
    planner : PlannerParams
        Its ``side_grasp_start_height``, ``side_step``, ``pregrasp_distance`` and
        ``returned_opening``.
    quality, probability : float
        Given to every grasp (the loop orders candidates, it does not compare these).
    yaw_step_deg : float
        In (0, 180].
    palm_margin : float
        [m], >= 0.
    gripper : Gripper, optional
        The hand whose palm face and pads place the wrist (``pretouch.world.Gripper()``).

    Returns
    -------
    list of RoundSideGrasp
        Height by height, approach directions counter-clockwise from world +x.
    """
    for name, v in (("table_height", table_height), ("top", top)):
        if not (_real(v) and np.isfinite(v)):
            raise ValueError(f"{name} must be finite [m], got {v!r}")
    if not (np.all(np.isfinite(footprint.centre)) and np.isfinite(footprint.radius) and footprint.radius > 0):
        raise ValueError(f"footprint must have a finite centre and a radius > 0 m, got {footprint!r}")
    if not (_real(yaw_step_deg) and np.isfinite(yaw_step_deg) and 0 < yaw_step_deg <= 180):
        raise ValueError(f"yaw_step_deg must be in (0, 180], got {yaw_step_deg!r}")
    if not (_real(palm_margin) and np.isfinite(palm_margin) and palm_margin >= 0):
        raise ValueError(f"palm_margin must be >= 0 m, got {palm_margin!r}")
    gripper = gripper or Gripper()
    boxes = {name: (np.asarray(b, float), np.asarray(h, float))
             for name, b, h in gripper.boxes(np.eye(4), gripper.max_opening)}
    palm_face = float(boxes["palm"][0][0, 3] + boxes["palm"][1][0])  # wrist x of the palm's front
    pad_half_height = float(boxes["left_finger"][1][2])
    centre = np.array([footprint.centre[0], footprint.centre[1]])
    # The wrist stands back from the centre by radius + margin + the palm face's offset.
    back = footprint.radius + palm_margin + palm_face
    heights = []
    z = float(planner.side_grasp_start_height)
    while z + pad_half_height <= top - table_height + 1e-9:
        heights.append(z)
        z += float(planner.side_step)
    out = []
    for h in heights:
        for deg in np.arange(0.0, 360.0, yaw_step_deg):
            t = np.radians(deg)
            a = np.array([np.cos(t), np.sin(t), 0.0])   # the approach: wrist x, toward the centre
            y = np.array([-a[1], a[0], 0.0])             # the closing axis, horizontal
            wrist = np.eye(4)
            wrist[:3, 0], wrist[:3, 1], wrist[:3, 2] = a, y, np.cross(a, y)
            wrist[:3, 3] = np.array([centre[0], centre[1], table_height + h]) - back * a
            pregrasp = wrist.copy()
            pregrasp[:3, 3] -= float(planner.pregrasp_distance) * a
            out.append(RoundSideGrasp(wrist, pregrasp, float(planner.returned_opening), float(quality),
                                      float(probability)))
    return out


def pad_contact_angle(footprint: RoundFootprint, wrist, gripper: Gripper | None = None) -> float:
    """How far off its closing line [rad] a horizontal grasp's flat pads would meet the
    fitted footprint's vertical cylinder (docs/decisions.md F24): 0 when the cylinder's
    widest line across the closing direction falls within the pads' length along the
    approach, else asin(e / r) for a pad edge e short of (or beyond) it, r the radius
    (pi / 2 when the pads miss the cylinder). 0 for a grasp whose approach is not
    horizontal (more than 30 deg from it), which this does not judge."""
    if not isinstance(footprint, RoundFootprint):
        raise ValueError(f"footprint must be a RoundFootprint, got {type(footprint).__name__}")
    centre = _checks.point("footprint.centre", footprint.centre, n=2)
    radius = _checks.positive_float("footprint.radius", footprint.radius)
    if gripper is not None and not isinstance(gripper, Gripper):
        raise ValueError(f"gripper must be None or a pretouch.world.Gripper, got {type(gripper).__name__}")
    w = _checks.pose("wrist", wrist)
    if not np.linalg.norm(w[:3, 0]) > 0:
        raise ValueError("wrist must have a non-zero approach axis (its x column)")
    gp = (gripper or Gripper()).params
    a = w[:3, 0] / np.linalg.norm(w[:3, 0])
    if abs(a[2]) > 0.5:
        return 0.0
    a_xy = a[:2] / np.linalg.norm(a[:2])
    mid = w[:2, 3] + gp.fingertip_x * a[:2]
    d = float(np.dot(centre - mid, a_xy))  # the widest line ahead of the pads' centre
    e = abs(d) - 0.5 * (gp.finger_x_max - gp.finger_x_min)
    if e <= 0:
        return 0.0
    return float(np.arcsin(min(1.0, e / radius)))
