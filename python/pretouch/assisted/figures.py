"""Figures like thesis Fig. 4.4: one object, the same seed without and with pretouch.

Each panel shows the camera's cluster (red), the pretouch points (yellow), the planner's
fitted box (green) and the planned gripper (grey: palm and fingers at the grasp's pose and
the open gripper's width), seen from above and from the side, so that an off-centre grasp
shows. Needs matplotlib (``pip install matplotlib``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import _checks
from ..world.gripper import GraspParams, GripperParams
from .trial import OBJECTS, TrialRecord, run_trial

_G = GripperParams()
#: Box edges as corner index pairs (corners ordered x, y, z bits as in trial.box_corners).
_EDGES = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)]


def gripper_outline(wrist: np.ndarray, opening: float | None = None) -> list[np.ndarray]:
    """Polylines (each (k, 3) [m], world) of the gripper at ``wrist``: the palm's outline in
    its mid plane and the two fingers from the palm's front to the fingertips, ``opening``
    [m] apart (the grasp's opening by default)."""
    w = np.asarray(wrist, float)
    o = GraspParams().opening if opening is None else float(opening)

    def at(x, y, z=0.0):
        return w[:3, 3] + x * w[:3, 0] + y * w[:3, 1] + z * w[:3, 2]

    palm = np.array([at(_G.palm_x_min, -_G.palm_half_y), at(_G.palm_x_max, -_G.palm_half_y),
                     at(_G.palm_x_max, _G.palm_half_y), at(_G.palm_x_min, _G.palm_half_y),
                     at(_G.palm_x_min, -_G.palm_half_y)])
    fingers = [np.array([at(_G.palm_x_max, s * _G.palm_half_y), at(_G.palm_x_max, s * o / 2),
                         at(_G.finger_x_max, s * o / 2)]) for s in (1.0, -1.0)]
    return [palm, *fingers]


def draw_trial(ax_top, ax_side, rec: TrialRecord, title: str = "") -> None:
    """Draws one record on two matplotlib axes: top view (x-y) and side view (x-z)."""
    for ax, (i, j) in ((ax_top, (0, 1)), (ax_side, (0, 2))):
        c = rec.cluster
        if len(c):
            ax.scatter(c[:, i], c[:, j], s=1, c="red", label="camera cloud")
        p = rec.probe_points
        if len(p):
            ax.scatter(p[:, i], p[:, j], s=18, c="gold", edgecolors="k", linewidths=0.3,
                       label="pretouch points", zorder=3)
        b = rec.box_corners
        for k, (a, e) in enumerate(_EDGES if len(b) else []):
            ax.plot(b[[a, e], i], b[[a, e], j], c="green", lw=1, label="fitted box" if k == 0 else None)
        if rec.grasp_wrist is not None:
            for k, line in enumerate(gripper_outline(rec.grasp_wrist)):
                ax.plot(line[:, i], line[:, j], c="0.35", lw=1.5, label="planned gripper" if k == 0 else None)
        if np.all(np.isfinite(rec.true_center)):
            ax.plot(rec.true_center[i], rec.true_center[j], "k+", ms=8, label="true centre")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]" if j == 1 else "z [m]")
    verdict = "success" if rec.success else rec.outcome
    offset = f", closing offset {1e3 * rec.closing_offset:.0f} mm" if np.isfinite(rec.closing_offset) else ""
    ax_top.set_title(f"{title}: {verdict}{offset}", fontsize=9)


def example_seed(rows: list[dict], obj: str, weight: int = 10) -> int:
    """A seed to show for ``obj`` from the experiment's rows: the first where only the
    pretouch condition succeeds, else the first where its grasp differs, else the first."""
    by = {(r["condition"], int(r["seed"])): r for r in rows if r.get("object") == obj and not r.get("error")}
    seeds = sorted({s for (c, s) in by if c == "camera"} & {s for (c, s) in by if c == "pretouch"})
    if not seeds:
        raise ValueError(f"rows hold no paired trials of {obj!r}")
    sx = f"_w{weight}" if f"success_w{weight}" in by[("pretouch", seeds[0])] else ""
    for s in seeds:
        if by[("pretouch", s)][f"success{sx}"] == "true" and by[("camera", s)]["success"] != "true":
            return s
    for s in seeds:
        if by[("pretouch", s)][f"closing_offset_mm{sx}"] != by[("camera", s)]["closing_offset_mm"]:
            return s
    return seeds[0]


def fig44(obj: str, seed: int, path=None, weight: int = 10, probe_params=None):
    """The Fig. 4.4 panel pair of ``obj`` for ``seed``: without pretouch (left) and with it
    (right, W = ``weight``; ``probe_params`` as :func:`run_trial`'s), each as top and side
    views. Saved to ``path`` (PNG) when given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if obj not in OBJECTS:
        raise ValueError(f"obj must be one of {OBJECTS}, got {obj!r}")
    seed = _checks.seed("seed", seed)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(9, 7.5))
    for col, condition in enumerate(("camera", "pretouch")):
        rec = run_trial(obj, condition, weight, seed, probe_params=probe_params)
        name = "without pretouch" if condition == "camera" else f"with pretouch (W = {weight}, {rec.n_points} points)"
        draw_trial(axes[0, col], axes[1, col], rec, name)
    handles, labels = {}, []
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=5, fontsize=8)
    fig.suptitle(f"{obj.replace('_', ' ')}, seed {seed} (like thesis Fig. 4.4): top and side views")
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig
