"""Chapter 5 beyond the thesis's two objects: the whole object library, alone and in clutter.

Two scenes per library kind that fits the gripper (:func:`fitting_kinds`):

- ``alone``: the object alone on the table, placed as in Table 5.1
  (:func:`pretouch.experiments.ch5.trial_scene`: the same region, a uniform yaw);
- ``clutter``: :func:`pretouch.world.random_scene` with 2-4 objects (the count drawn from
  the trial seed), the kind under test as object 0 near the middle of the table and the
  others drawn from the whole library around it. The target is **given**: the loop is told
  object 0's x-y (``FrameworkParams.target_point``, an operator's pick) and grasps the
  cluster whose centroid is nearest it; the row says whether that cluster was object 0
  (``target_found``: the true object nearest the chosen cluster's centroid).

Each scene runs the ``baseline`` (the original planner on the Kinect points), the
``framework`` (Algorithm 1), the ``framework_plus`` (beyond the thesis:
docs/decisions.md F17-F19) and the ``framework_mobile`` (``framework_plus`` that may
drive to the table's far side, F24) conditions on the same seeds, through the shared runner
(:func:`pretouch.experiments.runner.run_trials`: Dask, resumable CSV, seeded);
:func:`summarize` gives success by object, scene and condition with Wilson 95 % intervals.
``pretouch reproduce ch5-library --trials N``.
"""

from __future__ import annotations


import numpy as np

from .. import _checks
from ..framework import FrameworkParams, SimulatedRobot, derive_seed, run_framework
from ..world import LIBRARY, library_object, random_scene
from ..world.gripper import GripperParams
from .ch5 import CAMERA_TARGET, base_moves, cell_statistics, executions, held_parts, trial_scene
from .runner import run_trials, wilson_interval

__all__ = ["SCENES", "LIBRARY_CONDITIONS", "fitting_kinds", "clutter_scene", "library_trial", "library_tasks",
           "run_library", "summarize", "report", "write_library"]

SCENES = ("alone", "clutter")
LIBRARY_CONDITIONS = ("baseline", "framework", "framework_plus", "framework_mobile")
#: Objects per cluttered scene, the target included (drawn uniformly per trial).
CLUTTER_OBJECTS = (2, 4)


def fitting_kinds(max_opening: float | None = None) -> list[str]:
    """The library kinds the gripper can close on, sorted: those with a part (the press's
    beaker, a bottle's body, a box) whose narrower horizontal extent, in the unscaled
    object's own frame, is at most ``max_opening`` [m] (the gripper's 0.09 m by default,
    ``GripperParams``). Parts, not the whole object: the press's handle makes its
    footprint 0.115 x 0.1 m, yet its 0.09 m beaker is what the thesis grasps."""
    w = GripperParams().max_opening if max_opening is None else float(max_opening)
    out = []
    for kind in sorted(LIBRARY):
        for part in library_object(kind).parts:
            v = np.asarray(part.vertices, float)
            extent = v.max(axis=0) - v.min(axis=0)
            if min(extent[0], extent[1]) <= w + 1e-9:
                out.append(kind)
                break
    return out


def clutter_scene(kind: str, seed: int):
    """A random scene of 2-4 objects, ``kind`` as object 0 near the table's middle."""
    rng = np.random.default_rng(derive_seed(seed, 3))
    n = int(rng.integers(CLUTTER_OBJECTS[0], CLUTTER_OBJECTS[1] + 1))
    return random_scene(derive_seed(seed, 4), n_objects=n, target=kind, camera_target=CAMERA_TARGET)


def _true_object(robot, centroid_xy) -> int:
    """The object whose origin is nearest ``centroid_xy``, in the robot's frame where it stands now."""
    d = [np.hypot(*(np.asarray(robot.world.object_pose(i), float)[:2, 3] - centroid_xy))
         for i in range(robot.world.object_count)]
    return int(np.argmin(d))


def library_trial(config: dict, seed: int) -> dict:
    """One trial: ``config`` {"object": library kind, "scene": "alone" | "clutter",
    "condition": one of LIBRARY_CONDITIONS, "preset": "thesis" | "deployed", optionally
    "check_hand" and "exclude_other_objects" (docs/decisions.md F12, F13, overriding the
    preset's)}; the row."""
    kind, where, condition = config["object"], config["scene"], config["condition"]
    preset = config.get("preset", "thesis")
    if where not in SCENES:
        raise ValueError(f"scene must be one of {SCENES}, got {where!r}")
    scene = trial_scene(kind, seed) if where == "alone" else clutter_scene(kind, seed)
    params = FrameworkParams.preset(preset, condition)
    for flag in ("check_hand", "exclude_other_objects"):  # F12, F13 on or off, for before / after comparisons
        if config.get(flag) is not None:
            setattr(params, flag, bool(config[flag]))
    target = scene.objects[0]
    if where == "clutter":
        params.target_point = (float(target.x), float(target.y))
    picked = {}
    robot = SimulatedRobot(scene, target=0, seed=seed, sensor=preset)

    def observer(stage, **a):  # which cluster the loop took (last: after a move, F24), to check it is the target
        if stage == "segmentation":
            picked["found"] = bool(len(a["object_points"])) and _true_object(
                robot, np.asarray(a["object_points"], float)[:, :2].mean(axis=0)) == 0

    trace = run_framework(robot, params, observer=observer)
    found = picked.get("found", False)
    return {"objects": len(scene.objects), "x": round(target.x, 5), "y": round(target.y, 5),
            "yaw_deg": round(target.yaw_deg, 3), "target_found": bool(found), "termination": trace.termination,
            "outcome": trace.outcome, "success": trace.success, "probes": trace.probes, "rounds": trace.rounds,
            "held": held_parts(trace), "executions": executions(trace), "base_moves": base_moves(trace),
            "detail": trace.detail[:200]}  # no wall times: the table is the same bytes on any cluster


def library_tasks(trials: int, objects=None, scenes=SCENES, conditions=LIBRARY_CONDITIONS, preset: str = "thesis",
                  seed: int = 0) -> list[tuple[dict, int]]:
    """Every (config, seed): the same ``trials`` seeds (scenes) for every condition."""
    objects = fitting_kinds() if objects is None else list(objects)
    return [({"object": o, "scene": s, "condition": c, "preset": preset}, seed * 100000 + i)
            for o in objects for s in scenes for c in conditions for i in range(trials)]


def run_library(output, trials: int = 10, scheduler: str | None = None, workers: int | None = None,
                serial: bool = False, preset: str = "thesis", seed: int = 0, objects=None,
                conditions=LIBRARY_CONDITIONS, progress=None) -> list[dict]:
    """Runs the library trials into the CSV ``output`` (resumable); returns its rows."""
    return run_trials(library_trial, library_tasks(trials, objects, conditions=conditions, preset=preset, seed=seed),
                      output,
                      scheduler=scheduler, workers=workers, serial=serial, progress=progress)


def summarize(rows: list[dict]) -> list[dict]:
    """Per (object, scene, condition): trials, successes, rate with its Wilson 95 %
    interval, mean probes, how often the target was found, outcome and termination counts.
    Rows with an ``error`` count as failures."""
    groups: dict[tuple, list] = {}
    for r in rows:
        groups.setdefault((r["object"], r["scene"], r["condition"]), []).append(r)
    out = []
    for (obj, where, cond), rs in groups.items():
        base, counts, _ = cell_statistics(rs, missing="error")
        out.append({"object": obj, "scene": where, "condition": cond, **base,
                    "target_found": sum(r.get("target_found") == "true" for r in rs),
                    "errors": sum(bool(r.get("error")) for r in rs), **counts})
    return out


def _totals(summary: list[dict]) -> list[dict]:
    groups: dict[tuple, list] = {}
    for s in summary:
        groups.setdefault((s["scene"], s["condition"]), []).append(s)
    out = []
    for (where, cond), ss in sorted(groups.items()):
        n, k = sum(s["trials"] for s in ss), sum(s["successes"] for s in ss)
        lo, hi = wilson_interval(k, n)
        out.append({"scene": where, "condition": cond, "trials": n, "successes": k, "wilson_low": lo,
                    "wilson_high": hi})
    return out


def report(summary: list[dict]) -> str:
    """Markdown: one row per object, scene and condition, then the totals per scene and
    condition (pooled over objects)."""
    lines = ["| object | scene | condition | trials | success | rate [Wilson 95 %] | mean probes | target found | "
             "outcomes |", "|---|---|---|---|---|---|---|---|---|"]
    for s in sorted(summary, key=lambda s: (s["object"], s["scene"], s["condition"])):
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(s["outcomes"].items()))
        lines.append(f"| {s['object']} | {s['scene']} | {s['condition']} | {s['trials']} | {s['successes']} | "
                     f"{100 * s['rate']:.0f} % [{100 * s['wilson_low']:.0f}, {100 * s['wilson_high']:.0f}] | "
                     f"{s['mean_probes']:.2f} | {s['target_found']}/{s['trials']} | {outcomes} |")
    lines += ["", "| scene | condition | trials | success | rate [Wilson 95 %] |", "|---|---|---|---|---|"]
    for t in _totals(summary):
        rate = t["successes"] / t["trials"] if t["trials"] else 0.0
        lines.append(f"| {t['scene']} | {t['condition']} | {t['trials']} | {t['successes']} | {100 * rate:.0f} % "
                     f"[{100 * t['wilson_low']:.0f}, {100 * t['wilson_high']:.0f}] |")
    return "\n".join(lines) + "\n"


def write_library(output, trials: int = 10, scheduler: str | None = None, workers: int | None = None,
                  preset: str = "thesis", seed: int = 0, objects=None, serial: bool = False,
                  conditions=LIBRARY_CONDITIONS) -> str:
    """Runs the library experiment into the folder ``output`` (``library_<preset>.csv``,
    resumable, its ``.json`` summary and ``.md`` report); returns the report.

    Raises
    ------
    ValueError
        ``trials`` not an integer >= 1, an unknown object kind or condition.
    """
    import json
    from pathlib import Path

    from ..runs import atomic_write_text

    trials = _checks.positive_int("trials", trials)
    for k in objects or ():
        if k not in LIBRARY:
            raise ValueError(f"objects must be library kinds {sorted(LIBRARY)}, got {k!r}")
    for c in conditions:
        if c not in LIBRARY_CONDITIONS:
            raise ValueError(f"conditions must be among {LIBRARY_CONDITIONS}, got {c!r}")
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    stem = f"library_{preset}"
    rows = run_library(out / f"{stem}.csv", trials, scheduler, workers, serial=serial, preset=preset, seed=seed,
                       objects=objects, conditions=conditions)
    summary = summarize(rows)
    atomic_write_text(out / f"{stem}.json", json.dumps(summary, indent=2) + "\n")
    text = report(summary)
    atomic_write_text(out / f"{stem}.md", text)
    return text
