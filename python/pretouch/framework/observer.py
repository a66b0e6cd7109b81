"""The read-only observer of :func:`pretouch.framework.run_framework`: where it is called
(:data:`OBSERVER_STAGES`, with the arrays each stage gives) and the wrapper the loop uses.
Figures (:mod:`pretouch.framework.figures`) and debugging tools record runs through it."""

from __future__ import annotations

import numpy as np

__all__ = ["OBSERVER_STAGES", "Observer", "ObserverFailed", "box_corners"]


#: The points where :func:`run_framework` calls its ``observer`` and the arrays each gets
#: (world frame [m]; poses (4, 4) wrist -> world; ``round`` counts replanning rounds).
OBSERVER_STAGES = {
    "segmentation": "points (H, W, 3) frame, origin (3,), object_points (N, 3), shadow_points (S, 3), table (4,)",
    "cloud": "round, points (M, 3) the object's probabilistic cloud, probabilities (M,): after the map "
             "and priors (round 0) and after each round's probes",
    "plan": "round, pca_box (8, 3) PCA of the Kinect object points, weighted_box (8, 3) weighted PCA of "
            "the cloud (the planner's), wrist and opening [m] of the first reachable candidate (else the "
            "best), family, reachable",
    "stability": "round, rank, wrist, opening, left_points / right_points (k, 3) the k nearest cloud "
                 "points, left_pad / right_pad (3,), s_l, s_r, stable",
    "probe": "round, wrist (the start), direction (3,), left, contact (3,) centroid, stop_reason, "
             "origins / axes (R, 3), detected (R,), distances (R,) [m]",
    "map_update": "round, hit_updates, miss_updates (the probe's insertion into the map)",
    "execute": "wrist, opening, outcome, held (the parts under the left and right pads)",
}


class ObserverFailed(Exception):
    """Wraps an observer's exception so that it passes the loop's error handling."""


class Observer:
    """The caller's observer, or nothing (false, so the arrays only it needs are not built)."""

    def __init__(self, fn) -> None:
        if fn is not None and not callable(fn):
            raise ValueError(f"observer must be callable or None, got {fn!r}")
        self.fn = fn

    def __bool__(self) -> bool:
        return self.fn is not None

    def __call__(self, stage: str, **arrays) -> None:
        if self.fn is not None:
            try:
                self.fn(stage, **arrays)
            except Exception as e:
                raise ObserverFailed() from e


def box_corners(box) -> np.ndarray:
    """(8, 3) corners [m] of an :class:`~pretouch.grasping.ObjectBox` in the cloud frame
    (bottom face first, counter-clockwise, then the top face)."""
    lo, hi = np.asarray(box.min, float), np.asarray(box.max, float)
    c = np.array([[x, y, z] for z in (lo[2], hi[2]) for x, y in ((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]),
                                                                   (lo[0], hi[1]))])
    t = np.asarray(box.object_to_cloud, float)
    return c @ t[:3, :3].T + t[:3, 3]
