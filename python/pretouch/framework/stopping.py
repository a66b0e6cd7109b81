"""What Algorithm 1's stopping rule needs: how many probed cells a finger's contact area
must hold before eq. 5.3's s_m reaches s_t (docs/framework.md, "Why the stopping rule
cannot fire with the text's values").

The map stores log-odds as float32 (OctoMap), a cell's probability is read back in double,
a pretouch detection adds ln(p_hit / (1 - p_hit)) to the cell it ends in and OctoMap clamps
the sum at ``clamping_max``. With the text's single-cell pretouch model a probe that stops
at its first detection raises exactly one cell, so the number of cells to raise is the
number of probes that must land in the area (each at a different cell).
"""

from __future__ import annotations

import math

import numpy as np

from ..mapping import MapParams

__all__ = ["stored_probability", "hit_probability", "hits_needed", "uniform_hits_needed"]


def _logodds32(p: float) -> np.float32:
    return np.float32(math.log(p / (1.0 - p)))


def _open_unit(name: str, p) -> float:
    """``p`` as a float in (0, 1) (NaN fails), else a ValueError naming ``name``."""
    try:
        v = float(p)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in (0, 1), got {p!r}") from None
    if not (0.0 < v < 1.0):
        raise ValueError(f"{name} must be in (0, 1), got {p!r}")
    return v


def _probability(logodds: np.float32) -> float:
    return 1.0 - 1.0 / (1.0 + math.exp(float(logodds)))


def stored_probability(p: float) -> float:
    """The probability a cell reads back after one update of log-odds ln(p / (1 - p))
    from unknown (a Kinect hit, a prior set): float32 storage, so not exactly ``p``
    (0.7 reads 0.69999999725, below the text's s_t = 0.7; 0.9 reads 0.9000000036).

    Parameters
    ----------
    p : float
        In (0, 1).
    """
    return _probability(_logodds32(_open_unit("p", p)))


def hit_probability(p_before: float | None, params: MapParams | None = None) -> float:
    """The cell's probability after one pretouch detection ends in it.

    Parameters
    ----------
    p_before : float or None
        The cell's probability before, in (0, 1) (as read back from the map); None for
        a cell never observed.
    params : MapParams, optional
        ``pretouch_hit`` and ``clamping_max`` (the thesis text's by default).
    """
    params = params or MapParams()
    hit = _logodds32(params.pretouch_hit)
    before = np.float32(0.0) if p_before is None else _logodds32(_open_unit("p_before", p_before))
    return _probability(min(np.float32(before + hit), _logodds32(params.clamping_max)))


def hits_needed(probabilities, threshold: float | None = None, params: MapParams | None = None) -> int | None:
    """The fewest of a contact area's cells that must become pretouch hit cells for its
    mean (eq. 5.3's s_m) to reach ``threshold``.

    Each cell's gain is ``hit_probability(p) - p``, largest for the least certain cells,
    so raising them in that order gives the largest mean for every count (the count is
    exact, not a bound). The area's cells are assumed to stay its k nearest.

    Parameters
    ----------
    probabilities : array_like, shape (k,)
        The area's cells (the k nearest cloud cells of the pad), each in (0, 1).
    threshold : float, optional
        s_t; the text's 0.7 (``StabilityParams().threshold``) by default.
    params : MapParams, optional
        The pretouch model and the clamping (thesis text by default).

    Returns
    -------
    int or None
        0 when the area is stable already; None when raising every cell is not enough.
    """
    from .. import grasping

    p = np.asarray(probabilities, float).ravel()
    if p.size == 0 or not np.all((p > 0) & (p < 1)):
        raise ValueError(f"probabilities must be a non-empty array of values in (0, 1), got {p!r}")
    s_t = grasping.StabilityParams().threshold if threshold is None else float(threshold)
    if not (0.0 <= s_t <= 1.0):
        raise ValueError(f"threshold must be in [0, 1], got {threshold!r}")
    gains = np.sort([hit_probability(float(q), params) - q for q in p])[::-1]
    total = 0.0  # the mean is compared as sum / k >= s_t, as in ContactStability
    for m in range(p.size + 1):
        if (p.sum() + total) / p.size >= s_t:
            return m
        if m < p.size:
            total += gains[m]
    return None


def uniform_hits_needed(k: int, q: float, threshold: float, params: MapParams | None = None) -> int | None:
    """The closed form for an area of k cells all at probability ``q``:
    m = ceil(k (s_t - q) / (h(q) - q)), h = :func:`hit_probability`; None when m > k.

    With the text's values and a contact area on the camera's far side (occlusion prior
    cells, q of 0.60-0.65), m is 7-11: as many probes landing at different cells of one
    finger's 40-cell area, which the loop never makes (a probe explores its area once,
    docs/decisions.md F5)."""
    if not (isinstance(k, (int, np.integer)) and k >= 1):
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    q = _open_unit("q", q)
    if not (0.0 <= threshold <= 1.0):  # NaN fails too
        raise ValueError(f"threshold must be in [0, 1], got {threshold!r}")
    h = hit_probability(q, params)
    if q >= threshold:
        return 0
    m = math.ceil(k * (threshold - q) / (h - q) - 1e-12)
    return m if m <= k else None
