"""Thesis Figs. 5.3 and 5.6 from a recorded run of Algorithm 1 (matplotlib, Agg backend).

A :class:`Recorder` is the ``observer`` of :func:`pretouch.framework.run_framework`: it keeps a
copy of every stage's arrays. From it:

- :func:`fig5_3`: grasp planning and stability on the first plan -- (a) the probabilistic
  cloud (p 0.5-1.0) with the PCA box of the Kinect object points (red) and the planner's
  weighted-PCA box of the cloud (green); (b) the cloud with the planned grasp's gripper
  outline and the k nearest points of each finger (the contact areas of eq. 5.3); (c) the
  same seen from above.
- :func:`fig5_6`: one trial's states as panels -- the map with its priors, the first plan,
  the first probe (its path and detection), the grasp executed after replanning.

:func:`trial_figures` runs one Table 5.1 trial (:func:`pretouch.experiments.ch5.trial_scene`:
the same seed is the same trial as in the Table 5.1 CSV) and writes both figures; it is
``pretouch reproduce ch5-figures --seed S --output DIR``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402

from ..world.gripper import GripperParams  # noqa: E402

__all__ = ["Recorder", "gripper_outline", "fig5_3", "fig5_6", "trial_figures"]

#: Probability colour scale of the clouds (the map's cells have p > 0.5).
_NORM = Normalize(vmin=0.5, vmax=1.0)
_CMAP = "viridis"


class Recorder:
    """An observer for :func:`pretouch.framework.run_framework` that keeps every stage.

    Attributes
    ----------
    stages : list of (str, dict)
        In call order: the stage name and a copy of its arrays (numpy arrays copied, so a
        later change of the loop's buffers does not alter the record).
    """

    def __init__(self) -> None:
        self.stages: list[tuple[str, dict]] = []

    def __call__(self, stage: str, **arrays) -> None:
        self.stages.append((stage, {k: (np.array(v, copy=True) if isinstance(v, np.ndarray) else v)
                                    for k, v in arrays.items()}))

    def names(self) -> list[str]:
        """The stage names in call order."""
        return [s for s, _ in self.stages]

    def all(self, stage: str) -> list[dict]:
        """Every record of ``stage``, in order."""
        return [a for s, a in self.stages if s == stage]

    def first(self, stage: str, **match) -> dict | None:
        """The first record of ``stage`` whose fields equal ``match`` (None if none)."""
        for a in self.all(stage):
            if all(a.get(k) == v for k, v in match.items()):
                return a
        return None

    def last(self, stage: str) -> dict | None:
        got = self.all(stage)
        return got[-1] if got else None


def gripper_outline(wrist, opening: float, params: GripperParams | None = None) -> list[np.ndarray]:
    """The PR2 gripper's palm and fingers as boxes (the collision model's), world frame.

    Parameters
    ----------
    wrist : array_like, shape (4, 4)
        Wrist -> world (x approach, y closing).
    opening : float
        Pad separation [m] (clipped to the gripper's maximum).
    params : GripperParams, optional
        The gripper's dimensions (the C++ defaults, docs/reference.md section 4).

    Returns
    -------
    list of ndarray, each (8, 3)
        Box corners [m] (bottom face, then top face, in wrist z): palm, left finger (+y),
        right finger.
    """
    g = params or GripperParams()
    w = np.asarray(wrist, float)
    half = min(max(float(opening), 0.0), g.max_opening) / 2

    def box(x0, x1, y0, y1, hz):
        c = np.array([[x, y, z] for z in (-hz, hz) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))], float)
        return c @ w[:3, :3].T + w[:3, 3]

    return [box(g.palm_x_min, g.palm_x_max, -g.palm_half_y, g.palm_half_y, g.palm_half_z),
            box(g.finger_x_min, g.finger_x_max, half, half + g.finger_thickness, g.finger_half_z),
            box(g.finger_x_min, g.finger_x_max, -half - g.finger_thickness, -half, g.finger_half_z)]


_BOX_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]


def _box3(ax, corners, color, label, top=False, lw=1.5):
    """The box's 12 edges (projected on x-y when ``top``)."""
    for n, (i, j) in enumerate(_BOX_EDGES):
        a, b = corners[i], corners[j]
        if top:
            ax.plot([a[0], b[0]], [a[1], b[1]], color=color, lw=lw, label=label if n == 0 else None)
        else:
            ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=color, lw=lw, label=label if n == 0 else None)


def _cloud(ax, points, probs, top=False, s=5):
    if len(points) == 0:
        return None
    if top:
        order = np.argsort(probs)  # the most certain cells drawn last, on top
        return ax.scatter(points[order, 0], points[order, 1], c=probs[order], cmap=_CMAP, norm=_NORM, s=s)
    return ax.scatter(points[:, 0], points[:, 1], points[:, 2], c=probs, cmap=_CMAP, norm=_NORM, s=s,
                      depthshade=False, alpha=0.6)


def _gripper(ax, wrist, opening, top=False, color="k", label="gripper"):
    for n, corners in enumerate(gripper_outline(wrist, opening)):
        _box3(ax, corners, color, label if n == 0 else None, top=top, lw=1.0)


def _contacts(ax, st, top=False):
    for side, color in (("left", "tab:blue"), ("right", "tab:red")):
        p = np.asarray(st[f"{side}_points"], float).reshape(-1, 3)
        s = st["s_l" if side == "left" else "s_r"]
        label = f"{side} contact area, s = {s:.2f}"
        if top:
            ax.scatter(p[:, 0], p[:, 1], s=14, facecolors="none", edgecolors=color, label=label)
        else:
            ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=14, color=color, depthshade=False, label=label)


def _limits(ax, lo, hi, top=False):
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if top:
        ax.set_aspect("equal")
    else:
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(np.asarray(hi) - np.asarray(lo))
        ax.set_zlabel("z [m]")


def _region(box, *arrays, margin=0.04):
    """Around the planner's box (stray cells far from the object do not widen the view),
    grown to hold the fingertips of the given grippers (``arrays``: (8, 3) corners)."""
    box = np.asarray(box, float)
    lo, hi = box.min(axis=0) - margin, box.max(axis=0) + margin
    for a in arrays:
        a = np.asarray(a, float).reshape(-1, 3)
        if len(a):
            lo, hi = np.minimum(lo, a.min(axis=0) - 0.01), np.maximum(hi, a.max(axis=0) + 0.01)
    return lo, hi


def _inside(points, probs, lo, hi):
    keep = np.all((points >= lo) & (points <= hi), axis=1)
    return points[keep], probs[keep]


def _need(record: Recorder, stage: str, **match) -> dict:
    got = record.first(stage, **match)
    if got is None:
        raise ValueError(f"record has no {stage!r} stage{f' with {match}' if match else ''}: "
                         f"the run ended before it (stages seen: {sorted(set(record.names()))})")
    return got


def fig5_3(path, record: Recorder, title: str = "") -> Path:
    """Writes Fig. 5.3 (boxes, planned grasp, k-nearest contact areas) of the first plan.

    Parameters
    ----------
    path : str or Path
        The PNG to write.
    record : Recorder
        A run that reached the first stability check.
    title : str
        Figure title.

    Raises
    ------
    ValueError
        If ``record`` has no cloud, plan or stability stage (named).
    """
    cl, pl, st = _need(record, "cloud", round=0), _need(record, "plan", round=0), _need(record, "stability", round=0)
    fingers = gripper_outline(st["wrist"], st["opening"])
    lo, hi = _region(np.vstack([pl["pca_box"], pl["weighted_box"]]), fingers[1], fingers[2])
    pts, pr = _inside(np.asarray(cl["points"], float), np.asarray(cl["probabilities"], float), lo, hi)
    fig = plt.figure(figsize=(15, 5.2))
    a = fig.add_subplot(1, 3, 1, projection="3d")
    sc = _cloud(a, pts, pr)
    _box3(a, pl["pca_box"], "red", "PCA box, Kinect points")
    _box3(a, pl["weighted_box"], "green", "weighted-PCA box, map cloud")
    a.set_title(f"(a) bounding boxes ({len(pts)} cells)")
    _limits(a, lo, hi)
    a.legend(loc="upper left", fontsize=7)
    b = fig.add_subplot(1, 3, 2, projection="3d")
    _cloud(b, pts, pr, s=3)
    _gripper(b, st["wrist"], st["opening"])
    _contacts(b, st)
    b.set_title(f"(b) planned grasp and contact areas ({'stable' if st['stable'] else 'unstable'})")
    _limits(b, lo, hi)
    b.legend(loc="upper left", fontsize=7)
    c = fig.add_subplot(1, 3, 3)
    _cloud(c, pts, pr, top=True, s=8)
    _box3(c, pl["pca_box"], "red", "PCA", top=True)
    _box3(c, pl["weighted_box"], "green", "weighted PCA", top=True)
    _gripper(c, st["wrist"], st["opening"], top=True)
    _contacts(c, st, top=True)
    c.set_title("(c) seen from above")
    _limits(c, lo, hi, top=True)
    if sc is not None:
        fig.colorbar(sc, ax=c, shrink=0.8, label="occupancy probability")
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.93 if title else 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)


def fig5_6(path, record: Recorder, title: str = "") -> Path:
    """Writes Fig. 5.6: one trial's states (map, plan, probe, replanned grasp) as panels.

    Parameters
    ----------
    path : str or Path
        The PNG to write.
    record : Recorder
        A run that reached the first plan. Without a probe, panel (c) says so; without an
        execution, panel (d) shows the last plan.

    Raises
    ------
    ValueError
        If ``record`` has no cloud or plan stage.
    """
    cl0, pl0 = _need(record, "cloud", round=0), _need(record, "plan", round=0)
    seg = record.first("segmentation")
    # A probe whose start was refused moved nothing: show the first that ran.
    ran = [p for p in record.all("probe") if not str(p["stop_reason"]).startswith("blocked")]
    probe = ran[0] if ran else None
    ex = record.last("execute")
    last_cloud = record.last("cloud")
    kinect = np.asarray(seg["object_points"], float) if seg else np.empty((0, 3))
    grippers = [c for a in ([ex] if ex else []) + ([probe] if probe else [])
                for c in gripper_outline(a["wrist"], a.get("opening", 0.0))[1:]]
    lo, hi = _region(pl0["weighted_box"], *grippers)

    def cloud(rec):
        return _inside(np.asarray(rec["points"], float), np.asarray(rec["probabilities"], float), lo, hi)

    fig = plt.figure(figsize=(20, 5.5))
    ax = fig.add_subplot(1, 4, 1, projection="3d")
    sc = _cloud(ax, *cloud(cl0))
    kinect = kinect[np.all((kinect >= lo) & (kinect <= hi), axis=1)]
    if len(kinect):
        ax.scatter(kinect[:, 0], kinect[:, 1], kinect[:, 2], s=3, color="tab:orange", depthshade=False,
                   label="Kinect object points")
        ax.legend(loc="upper left", fontsize=7)
    ax.set_title("(a) map with the priors")
    _limits(ax, lo, hi)
    ax = fig.add_subplot(1, 4, 2, projection="3d")
    _cloud(ax, *cloud(cl0), s=3)
    _box3(ax, pl0["weighted_box"], "green", "weighted-PCA box")
    st0 = record.first("stability", round=0)
    if st0 is not None:
        _gripper(ax, st0["wrist"], st0["opening"])
        _contacts(ax, st0)
        ax.set_title(f"(b) first plan\ns_l {st0['s_l']:.2f}, s_r {st0['s_r']:.2f}")
    else:
        _gripper(ax, pl0["wrist"], pl0["opening"])
        ax.set_title(f"(b) first plan\n{pl0['family']}, unchecked")
    ax.legend(loc="upper left", fontsize=7)
    _limits(ax, lo, hi)
    ax = fig.add_subplot(1, 4, 3, projection="3d")
    if probe is not None:
        after = record.first("cloud", round=probe["round"] + 1) or record.last("cloud")
        _cloud(ax, *cloud(after), s=3)
        o = np.asarray(probe["origins"], float).reshape(-1, 3)
        if len(o):
            ax.plot(o[:, 0], o[:, 1], o[:, 2], color="red", lw=2, label="pipe opening path")
        det = np.asarray(probe["detected"], bool)
        if det.any():
            k = int(np.flatnonzero(det)[0])
            q = o[k] + np.asarray(probe["axes"], float)[k] * float(np.asarray(probe["distances"])[k])
            ax.scatter([q[0]], [q[1]], [q[2]], marker="*", s=120, color="red", depthshade=False, label="detection")
        _gripper(ax, probe["wrist"], 0.0, color="0.4", label="hand at the probe's start")
        ax.set_title(f"(c) probe 1 of {len(ran)}: {probe['stop_reason']}\nthe map after this round's probes")
        ax.legend(loc="upper left", fontsize=7)
    else:
        _cloud(ax, *cloud(cl0), s=3)
        ax.set_title("(c) no probe ran in this trial")
    _limits(ax, lo, hi)
    ax = fig.add_subplot(1, 4, 4, projection="3d")
    _cloud(ax, *cloud(last_cloud), s=3)
    if ex is not None:
        _gripper(ax, ex["wrist"], ex["opening"])
        held = " / ".join(dict.fromkeys(p for p in ex.get("held", ()) if p))  # "lid", "beaker / handle"
        ax.set_title(f"(d) executed grasp after {len(record.all('plan'))} plan(s)\noutcome: {ex['outcome']}"
                     + (f" ({held})" if held else ""))
    else:
        pl = record.last("plan")
        _gripper(ax, pl["wrist"], pl["opening"], color="0.5")
        ax.set_title("(d) last plan\nnot executed")
    _limits(ax, lo, hi)
    if sc is not None:
        # pad: clear of the 3-D axes' z tick labels.
        fig.colorbar(sc, ax=ax, shrink=0.7, pad=0.12, label="occupancy probability")
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.93 if title else 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)


def trial_figures(output, seed: int = 0, objects=None, preset: str = "thesis",
                  condition: str = "framework") -> list[dict]:
    """Runs one Table 5.1 trial per object with a :class:`Recorder` and writes
    ``fig5_3_<object>.png`` and ``fig5_6_<object>.png`` in ``output``.

    Parameters
    ----------
    output : str or Path
        Folder (created).
    seed : int
        The trial's seed (scene, camera and probe noise), as in the Table 5.1 table.
    objects : sequence of str, optional
        Library kinds; Table 5.1's (:data:`pretouch.experiments.ch5.OBJECTS`) by default.
    preset, condition : str
        :meth:`pretouch.framework.FrameworkParams.preset`'s arguments.

    Returns
    -------
    list of dict
        Per object: ``object``, ``termination``, ``outcome``, ``probes``, ``figures`` (paths
        written; Fig. 5.3 is left out, with ``note``, when the trial ended before a
        stability check).
    """
    from ..experiments.ch5 import OBJECTS, trial_scene
    from ..runs import atomic_path
    from . import FrameworkParams, SimulatedRobot, run_framework

    objects = tuple(OBJECTS.values()) if objects is None else objects
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    params = FrameworkParams.preset(preset, condition)
    rows = []
    for kind in objects:
        rec = Recorder()
        trace = run_framework(SimulatedRobot(trial_scene(kind, seed), target=0, seed=seed, sensor=preset), params,
                              observer=rec)
        title = (f"{kind}, seed {seed} ({preset}, {condition}): {trace.termination}, {trace.outcome}, "
                 f"{trace.probes} probe(s)")
        row = {"object": kind, "termination": trace.termination, "outcome": trace.outcome,
               "probes": trace.probes, "figures": [], "note": ""}
        for name, fn in (("fig5_3", fig5_3), ("fig5_6", fig5_6)):
            try:
                with atomic_path(out / f"{name}_{kind}.png") as p:
                    fn(p, rec, title)
                row["figures"].append(str(out / f"{name}_{kind}.png"))
            except ValueError as e:
                row["note"] += f"{name}: {e}. "
        rows.append(row)
    return rows
