"""Elliptic cylinder of a segmented cluster: a direct least-squares ellipse fit to its x-y
footprint (thesis 4.2.1: "fits an elliptic cylinder from the segmented object point cloud").

The fit is Fitzgibbon, Pilu & Fisher (1999), "Direct least square fitting of ellipses"
(IEEE PAMI 21(5)), in the numerically stable form of Halir & Flusser (1998): minimise the
algebraic distance sum (a x^2 + b xy + c y^2 + d x + e y + f)^2 subject to 4ac - b^2 = 1,
which always returns an ellipse (never a hyperbola), in closed form (a 3 x 3 eigenproblem).
The points are centred and scaled to unit RMS radius first, so millimetre and metre clouds
condition alike. Unweighted: every footprint point counts once (docs/decisions.md A1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Ellipse:
    """An ellipse in the x-y plane (the cross-section of an upright elliptic cylinder).

    Attributes
    ----------
    center : ndarray, shape (2,)
        [m]
    semi_axes : ndarray, shape (2,)
        (a, b), a >= b > 0 [m]; a along ``angle``.
    angle : float
        Direction of the major axis from +x [rad], in (-pi/2, pi/2].
    """

    center: np.ndarray
    semi_axes: np.ndarray
    angle: float

    def _axes(self) -> tuple[np.ndarray, np.ndarray]:
        u = np.array([math.cos(self.angle), math.sin(self.angle)])
        return u, np.array([-u[1], u[0]])

    def point(self, theta) -> np.ndarray:
        """Points at parameter ``theta`` [rad] (scalar or (K,)): (2,) or (K, 2) [m]."""
        th = np.asarray(theta, float)
        u, v = self._axes()
        a, b = self.semi_axes
        return self.center + np.multiply.outer(a * np.cos(th), u) + np.multiply.outer(b * np.sin(th), v)

    def normal(self, theta) -> np.ndarray:
        """Outward unit normals at parameter ``theta`` [rad]: (2,) or (K, 2)."""
        th = np.asarray(theta, float)
        u, v = self._axes()
        a, b = self.semi_axes
        n = np.multiply.outer(b * np.cos(th), u) + np.multiply.outer(a * np.sin(th), v)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def parameter(self, xy) -> np.ndarray:
        """The parameter theta [rad] whose point lies on the ray from the centre through
        ``xy`` ((2,) or (K, 2) [m]): the ellipse point 'in the direction of' ``xy``."""
        p = np.asarray(xy, float) - self.center
        u, v = self._axes()
        a, b = self.semi_axes
        return np.arctan2((p @ v) / b, (p @ u) / a)

    def radial_residual(self, xy) -> np.ndarray:
        """Signed distance [m] of ``xy`` from the ellipse along the ray from the centre
        (> 0 outside)."""
        p = np.atleast_2d(np.asarray(xy, float))
        r = np.linalg.norm(p - self.center, axis=1)
        on = np.linalg.norm(self.point(self.parameter(p)) - self.center, axis=-1)
        return r - on

    def conic(self) -> np.ndarray:
        """(A, B, C, D, E, F) with A x^2 + B xy + C y^2 + D x + E y + F = 0, normalised to
        4AC - B^2 = 1."""
        u, v = self._axes()
        a, b = self.semi_axes
        m = np.outer(u, u) / a**2 + np.outer(v, v) / b**2
        c = self.center
        A, B, C = m[0, 0], 2 * m[0, 1], m[1, 1]
        D, E = -2 * (m @ c)
        F = c @ m @ c - 1.0
        coef = np.array([A, B, C, D, E, F])
        return coef / math.sqrt(4 * A * C - B * B)


def _from_conic(coef: np.ndarray) -> Ellipse:
    if coef[0] + coef[2] < 0:  # the eigenvector's sign is arbitrary: make M positive
        coef = -coef
    A, B, C, D, E, F = coef
    m = np.array([[A, B / 2], [B / 2, C]])
    center = np.linalg.solve(m, -0.5 * np.array([D, E]))
    k = center @ m @ center - F  # (x - c)^T M (x - c) = k
    if not k > 0:
        raise InputError("points must lie near an ellipse, got a degenerate conic (an empty or point ellipse)")
    w, vecs = np.linalg.eigh(m / k)  # ascending: the smaller eigenvalue is the major axis
    if not (w[0] > 0 and w[1] > 0):
        raise InputError("points must lie near an ellipse, got a conic that is not one")
    a, b = 1 / math.sqrt(w[0]), 1 / math.sqrt(w[1])
    u = vecs[:, 0]
    angle = math.atan2(u[1], u[0])
    if angle <= -math.pi / 2:
        angle += math.pi
    elif angle > math.pi / 2:
        angle -= math.pi
    return Ellipse(center, np.array([a, b]), angle)


def fit_ellipse(points) -> Ellipse:
    """Direct least-squares ellipse fit (Fitzgibbon et al. 1999; Halir & Flusser 1998).

    Parameters
    ----------
    points : array_like, shape (N, 2) or (N, 3)
        Footprint points [m]; a third column (height) is ignored: the fit is to the x-y
        projection, the cross-section of an upright elliptic cylinder. N >= 5.

    Returns
    -------
    Ellipse

    Raises
    ------
    InputError
        Fewer than 5 points, non-finite values, or points that no ellipse fits (collinear:
        the scatter matrix is singular).
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise InputError(f"points must be an (N, 2) or (N, 3) array, got shape {p.shape}")
    p = p[:, :2]
    if len(p) < 5:
        raise InputError(f"points must hold at least 5 points for an ellipse, got {len(p)}")
    if not np.all(np.isfinite(p)):
        raise InputError("points must be finite, got NaN or inf")
    mean = p.mean(axis=0)
    scale = math.sqrt(np.mean(np.sum((p - mean) ** 2, axis=1)))
    if not scale > 0:
        raise InputError("points must not all coincide")
    q = (p - mean) / scale
    x, y = q[:, 0], q[:, 1]
    d1 = np.column_stack([x * x, x * y, y * y])
    d2 = np.column_stack([x, y, np.ones_like(x)])
    s1, s2, s3 = d1.T @ d1, d1.T @ d2, d2.T @ d2
    if np.linalg.cond(s3) > 1e12:
        raise InputError("points must not be collinear (no ellipse fits a line)")
    t = -np.linalg.solve(s3, s2.T)
    m = s1 + s2 @ t
    # Premultiply by the inverse of the constraint matrix [[0, 0, 2], [0, -1, 0], [2, 0, 0]].
    m = np.array([m[2] / 2, -m[1], m[0] / 2])
    w, vecs = np.linalg.eig(m)
    vecs = np.real(vecs)
    cond = 4 * vecs[0] * vecs[2] - vecs[1] ** 2
    ok = np.flatnonzero(cond > 0)
    if ok.size == 0:
        raise InputError("points must lie near an ellipse, got no elliptical solution")
    a1 = vecs[:, ok[np.argmin(np.abs(np.real(w[ok])))]]
    coef = np.concatenate([a1, t @ a1])
    # Undo the normalisation: q = (p - mean) / scale.
    A, B, C, D, E, F = coef
    s, (mx, my) = scale, mean
    A2, B2, C2 = A / s**2, B / s**2, C / s**2
    D2 = D / s - 2 * A2 * mx - B2 * my
    E2 = E / s - 2 * C2 * my - B2 * mx
    F2 = F + A2 * mx * mx + B2 * mx * my + C2 * my * my - D / s * mx - E / s * my
    return _from_conic(np.array([A2, B2, C2, D2, E2, F2]))


def complete_depth(e: Ellipse, camera_xy, points=None) -> Ellipse:
    """The ellipse widened to the cloud's visible width and stretched along the viewing
    direction until it is as deep as it is wide.

    A camera sees at most the front half of an object, and a direct fit to a noisy front
    arc comes out small (the depth noise lies along the view, and points inside the
    outline, such as a bottle's cap seen from above, pull it in). The thesis's objects
    (bottles, boxes, bricks) are about as deep as they are wide, so the planner first
    widens the fit across the view, about its centre, to the width the points span, then
    stretches it along the horizontal view direction, about its front (visible) edge, to
    a depth equal to that width (docs/decisions.md A2). Affine stretches of an ellipse are
    ellipses: each is found exactly by refitting the stretched points.

    Parameters
    ----------
    e : Ellipse
    camera_xy : array_like, shape (2,)
        The camera's x-y position [m].
    points : array_like, shape (N, 2) or (N, 3), optional
        The footprint the fit came from; without it the fit's own width is kept.
    """
    v = e.center - np.asarray(camera_xy, float)[:2]
    if not np.linalg.norm(v) > 0:
        raise InputError("camera_xy must not be at the ellipse's centre")
    v /= np.linalg.norm(v)
    u = np.array([-v[1], v[0]])
    th = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    q = e.point(th)
    width = np.ptp(q @ u)
    changed = False
    if points is not None:
        seen = np.ptp(np.asarray(points, float)[:, :2] @ u)
        if seen > width:
            mid = e.center @ u
            q = q + np.outer((q @ u - mid) * (seen / width - 1.0), u)
            width, changed = seen, True
    depth = np.ptp(q @ v)
    if depth < width:
        front = np.min(q @ v)
        q = q + np.outer((q @ v - front) * (width / depth - 1.0), v)
        changed = True
    return fit_ellipse(q) if changed else e
