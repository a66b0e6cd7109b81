"""Thesis Fig. 4.4 measured: pretouch-assisted grasp planning over many randomized trials.

One trial (:func:`ch4_trial`) is :func:`pretouch.assisted.run_trial_weights`: the object
at a seeded position and yaw, a Kinect capture with its own noise, segmentation, then the
cluster planner on the camera cluster ("camera") or on the point cloud server's cloud after
the pretouch motion planner ("pretouch"), the first reachable grasp executed against the
true geometry. A pretouch trial probes once and plans for every W of :data:`WEIGHTS`, so the
W sweep compares the same probe points (common random numbers); the camera condition does
not depend on W. Both conditions use the same seeds, so each seed is a paired comparison.

:func:`run_ch4` runs the trials through :func:`pretouch.experiments.runner.run_trials`
(Dask, resumable CSV, seeded, the same table for any number of workers), :func:`summarize`
gives per (object, condition, W) the success rate with its Wilson 95 % interval, the failure
causes, probes per trial and the robot's time per probe, and the grasp's offset from the
object's true centre (the thesis's qualitative claim: off-centre without pretouch, centred
with it). :func:`report` puts the thesis's statements beside the figures.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np

from .. import _checks
from ..assisted import OBJECTS, ProbeParams, run_trial_weights, trial_scene
from ..runs import atomic_write_text
from ..world.sensors import SEASHELL_MOUNTS
from .runner import run_trials, wilson_interval

__all__ = ["OBJECTS", "WEIGHTS", "PRIMARY_WEIGHT", "MOUNTS", "THESIS_CLAIMS", "ch4_trial", "ch4_tasks", "run_ch4",
           "summarize", "paired", "report", "write_ch4"]

#: The W sweep (issue text: 1, 5, 10, 20).
WEIGHTS = (1, 5, 10, 20)
#: The W of the headline comparison with and without pretouch (the middle of the sweep; the
#: thesis does not give its W, docs/decisions.md A10).
PRIMARY_WEIGHT = 10
#: A grasp is "centred" when the object's true centre lies within this of the middle
#: between the fingers, along the closing direction [m] (docs/decisions.md A10).
CENTRED_TOLERANCE = 0.01
#: Where the probes' seashell pipe is (ProbeParams.mount): the pad (the default) or the
#: fingertip's end face (chapter 5's, docs/decisions.md F20, A12).
MOUNTS = SEASHELL_MOUNTS
#: Probe outcomes counted per trial (pretouch.assisted.Probe.outcome).
PROBE_OUTCOMES = ("seashell", "collision", "distance", "blocked", "unreachable")

#: Thesis 4.2.3 (Fig. 4.4), one example per object: what it says happened.
THESIS_CLAIMS = {
    "coke_bottle": "without: the grasp is off-centre (only the label is seen) and fails on the inclined "
                   "shoulder; with: the box matches the bottle, the grasp is centred and succeeds",
    "lego_brick": "without: forced to a top grasp by the brick in front, the finger hits the studs at the "
                  "back; with: the fingers land on the side walls",
    "milk_box": "without: the back is occluded and the grasp may collide with it; with: a centred grasp",
    "snapple_bottle": "without: an off-centre overhead grasp (the cap out of view, the body transparent); "
                      "with: the grasp shifts to the centre and succeeds",
}


def _weights(config: dict) -> tuple[int, ...]:
    w = config.get("weights", "")
    return tuple(int(x) for x in str(w).split()) if w else (PRIMARY_WEIGHT,)


def ch4_trial(config: dict, seed: int) -> dict:
    """One trial: ``config`` {"object": one of :data:`OBJECTS`, "condition": "camera" |
    "pretouch", "weights": "1 5 10 20" (pretouch; W values separated by spaces), "mount": "tip"
    (pretouch, optional: the probes' pipe on the fingertip, :data:`MOUNTS`)}; the row
    (scalars). Offsets in millimetres; per-W columns end in ``_w<W>``; the columns without a
    suffix are W = :data:`PRIMARY_WEIGHT` (or the first W when it is not swept)."""
    obj, condition = config["object"], config["condition"]
    weights = _weights(config)
    mount = config.get("mount", "pad")
    recs = run_trial_weights(obj, condition, weights, seed,
                             probe_params=None if mount == "pad" else ProbeParams(mount=mount))
    head = next((r for r in recs if r.weight == PRIMARY_WEIGHT), recs[0])
    e = trial_scene(obj, seed).objects[0]
    row = {"x": round(e.x, 5), "y": round(e.y, 5), "yaw_deg": round(e.yaw_deg, 3),
           "cluster_points": int(len(head.cluster))}

    def grasp_cols(r, suffix=""):
        return {f"success{suffix}": r.success, f"outcome{suffix}": r.outcome,
                f"family{suffix}": r.grasp_family,
                f"grasp_offset_mm{suffix}": round(1e3 * r.grasp_offset, 3),
                f"closing_offset_mm{suffix}": round(1e3 * r.closing_offset, 3),
                f"box_offset_mm{suffix}": round(1e3 * r.box_offset, 3)}

    row.update(grasp_cols(head))
    row["reason"] = head.reason[:200]
    if condition == "pretouch":
        for r in recs:
            row.update(grasp_cols(r, f"_w{r.weight}"))
        row["probes"] = head.n_probes
        row["points"] = head.n_points
        for k in PROBE_OUTCOMES:
            row[f"probes_{k}"] = head.probe_outcomes.get(k, 0)
        # The robot's time per moving probe (simulated, deterministic); the computing time
        # per probe is measured in benchmarks/bench_probe.py, not here (it is not a function
        # of the seed, and the table must be).
        row["robot_s_per_probe"] = round(head.sim_time_per_probe, 4) if math.isfinite(head.sim_time_per_probe) \
            else math.nan
    return row


def ch4_tasks(trials: int, objects=OBJECTS, weights=WEIGHTS, seed: int = 0,
              mount: str = "pad") -> list[tuple[dict, int]]:
    """Every (config, seed): the same ``trials`` seeds for both conditions of each object.
    ``mount`` goes into the pretouch configs only when it is not the default "pad", so the
    pad's tasks keep their ids (and a run resumes); the camera condition does not probe."""
    if mount not in MOUNTS:
        raise ValueError(f"mount must be one of {MOUNTS}, got {mount!r}")
    w = " ".join(str(int(x)) for x in weights)
    pre = {"weights": w, **({} if mount == "pad" else {"mount": mount})}
    out = []
    for o in objects:
        for c in ("camera", "pretouch"):
            config = {"object": o, "condition": c, **(pre if c == "pretouch" else {})}
            out += [(config, seed * 100000 + i) for i in range(trials)]
    return out


def run_ch4(output, trials: int = 100, scheduler: str | None = None, workers: int | None = None,
            serial: bool = False, seed: int = 0, objects=OBJECTS, weights=WEIGHTS, progress=None,
            mount: str = "pad") -> list[dict]:
    """Runs the trials into the CSV ``output`` (resumable); returns its rows."""
    return run_trials(ch4_trial, ch4_tasks(trials, objects, weights, seed, mount), output, scheduler=scheduler,
                      workers=workers, serial=serial, progress=progress)


def _f(r, k):
    v = r.get(k, "")
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _stats(values) -> dict:
    v = np.array([x for x in values if math.isfinite(x)])
    if not v.size:
        return {"n": 0, "median": math.nan, "q25": math.nan, "q75": math.nan, "mean": math.nan}
    return {"n": int(v.size), "median": float(np.median(v)), "q25": float(np.percentile(v, 25)),
            "q75": float(np.percentile(v, 75)), "mean": float(np.mean(v))}


def summarize(rows: list[dict]) -> list[dict]:
    """Per (object, condition, W): trials, successes, rate with its Wilson 95 % interval,
    outcome counts (the failure causes), grasp families, the closing and box offsets [mm]
    (median, quartiles), the share of centred grasps; for pretouch also probes and points
    per trial, probe outcomes, the robot's time per probe [s]. The camera condition has
    W = None."""
    out = []
    groups: dict[tuple, list] = {}
    for r in rows:
        if r.get("error"):
            groups.setdefault((r["object"], r["condition"], "error"), []).append(r)
            continue
        if r["condition"] == "camera":
            groups.setdefault((r["object"], "camera", None), []).append((r, ""))
        else:
            for w in _weights(r):
                groups.setdefault((r["object"], "pretouch", w), []).append((r, f"_w{w}"))
    for (obj, cond, w), items in groups.items():
        if w == "error":
            out.append({"object": obj, "condition": cond, "weight": None, "trials": len(items), "errors": len(items),
                        "first_error": items[0]["error"]})
            continue
        n = len(items)
        s = sum(r[f"success{sx}"] == "true" for r, sx in items)
        lo, hi = wilson_interval(s, n)
        closing = [_f(r, f"closing_offset_mm{sx}") for r, sx in items]
        entry = {"object": obj, "condition": cond, "weight": w, "trials": n, "successes": s,
                 "rate": s / n if n else 0.0, "wilson_low": lo, "wilson_high": hi,
                 "outcomes": dict(sorted(Counter(r[f"outcome{sx}"] for r, sx in items).items())),
                 "families": dict(sorted(Counter(r[f"family{sx}"] for r, sx in items).items())),
                 "closing_offset_mm": _stats(closing),
                 "box_offset_mm": _stats([_f(r, f"box_offset_mm{sx}") for r, sx in items]),
                 "centred": sum(c <= 1e3 * CENTRED_TOLERANCE for c in closing if math.isfinite(c))}
        if cond == "pretouch":
            rs = [r for r, _ in items]
            entry["probes"] = _stats([_f(r, "probes") for r in rs])
            entry["points"] = _stats([_f(r, "points") for r in rs])
            entry["probe_outcomes"] = {k: int(sum(_f(r, f"probes_{k}") for r in rs)) for k in PROBE_OUTCOMES}
            entry["robot_s_per_probe"] = _stats([_f(r, "robot_s_per_probe") for r in rs])
            entry["trials_with_points"] = sum(_f(r, "points") > 0 for r in rs)
        out.append(entry)
    order = {o: i for i, o in enumerate(OBJECTS)}
    out.sort(key=lambda e: (order.get(e["object"], 99), e["condition"], e["weight"] or 0))
    return out


def paired(rows: list[dict], weight: int = PRIMARY_WEIGHT) -> list[dict]:
    """Per object, the same seeds with and without pretouch (W = ``weight``): how many
    trials each condition alone succeeded in, and the per-seed change of the closing and
    box offsets [mm] (pretouch minus camera; negative: closer to the centre)."""
    by = {}
    for r in rows:
        if not r.get("error"):
            by[(r["object"], r["condition"], r["seed"])] = r
    out = []
    for obj in OBJECTS:
        seeds = sorted({s for (o, c, s) in by if o == obj and c == "camera"} &
                       {s for (o, c, s) in by if o == obj and c == "pretouch"}, key=int)
        if not seeds:
            continue
        sx = f"_w{weight}"
        cam = [by[(obj, "camera", s)] for s in seeds]
        pre = [by[(obj, "pretouch", s)] for s in seeds]
        if f"success{sx}" not in pre[0]:
            continue
        d_close = [_f(p, f"closing_offset_mm{sx}") - _f(c, "closing_offset_mm") for c, p in zip(cam, pre)]
        d_box = [_f(p, f"box_offset_mm{sx}") - _f(c, "box_offset_mm") for c, p in zip(cam, pre)]
        out.append({"object": obj, "weight": weight, "pairs": len(seeds),
                    "only_pretouch": sum(p[f"success{sx}"] == "true" and c["success"] != "true" for c, p in zip(cam, pre)),
                    "only_camera": sum(c["success"] == "true" and p[f"success{sx}"] != "true" for c, p in zip(cam, pre)),
                    "same_grasp": sum(p[f"closing_offset_mm{sx}"] == c["closing_offset_mm"] and
                                      p[f"box_offset_mm{sx}"] == c["box_offset_mm"] for c, p in zip(cam, pre)),
                    "closing_change_mm": _stats(d_close), "box_change_mm": _stats(d_box),
                    "closer": sum(d < -0.5 for d in d_close if math.isfinite(d)),
                    "farther": sum(d > 0.5 for d in d_close if math.isfinite(d))})
    return out


def _pct(e) -> str:
    return f"{100 * e['rate']:.0f} % [{100 * e['wilson_low']:.0f}, {100 * e['wilson_high']:.0f}]"


def _q(st, digits=1) -> str:
    if not st["n"]:
        return "-"
    return f"{st['median']:.{digits}f} [{st['q25']:.{digits}f}, {st['q75']:.{digits}f}]"


def report(summary: list[dict], pairs: list[dict]) -> str:
    """Markdown: the with/without table (W = :data:`PRIMARY_WEIGHT`), the W sweep, the
    paired comparison and the thesis's statements beside them."""
    lines = ["# Thesis Fig. 4.4 in the simulator: pretouch-assisted grasp planning", "",
             f"W = {PRIMARY_WEIGHT} unless stated. Rates with Wilson 95 % intervals; offsets in mm as "
             "median [quartiles]; closing offset: the true centre's distance from the middle between the "
             f"fingers along the closing direction (centred: <= {1e3 * CENTRED_TOLERANCE:.0f} mm); box offset: "
             "the planner's fitted box centre from the true centre (x-y).", "",
             "| object | condition | trials | success [95 %] | failure causes | families | closing offset | "
             "centred | box offset | probes | points | robot s/probe |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    errors = [e for e in summary if e.get("errors")]
    for e in summary:
        if e.get("errors") or not (e["condition"] == "camera" or e["weight"] == PRIMARY_WEIGHT):
            continue
        fails = ", ".join(f"{k} {v}" for k, v in e["outcomes"].items() if k != "success") or "-"
        fam = ", ".join(f"{k} {v}" for k, v in e["families"].items() if k)
        pre = e["condition"] == "pretouch"
        lines.append(f"| {e['object']} | {e['condition']} | {e['trials']} | {_pct(e)} | {fails} | {fam} | "
                     f"{_q(e['closing_offset_mm'])} | {e['centred']} | {_q(e['box_offset_mm'])} | "
                     f"{_q(e['probes'], 0) if pre else '-'} | {_q(e['points'], 0) if pre else '-'} | "
                     f"{_q(e['robot_s_per_probe'], 2) if pre else '-'} |")
    lines += ["", "## Probe outcomes (all trials, W-independent)", "",
              "| object | trials with points | " + " | ".join(PROBE_OUTCOMES) + " |",
              "|---|---|" + "---|" * len(PROBE_OUTCOMES)]
    for e in summary:
        if e.get("condition") == "pretouch" and e.get("weight") == PRIMARY_WEIGHT:
            lines.append(f"| {e['object']} | {e['trials_with_points']}/{e['trials']} | " +
                         " | ".join(str(e["probe_outcomes"][k]) for k in PROBE_OUTCOMES) + " |")
    lines += ["", "## W sweep (the same probe points for every W)", "",
              "| object | W | success [95 %] | closing offset | centred | box offset | failure causes |",
              "|---|---|---|---|---|---|---|"]
    for e in summary:
        if e.get("condition") == "pretouch" and not e.get("errors"):
            fails = ", ".join(f"{k} {v}" for k, v in e["outcomes"].items() if k != "success") or "-"
            lines.append(f"| {e['object']} | {e['weight']} | {_pct(e)} | {_q(e['closing_offset_mm'])} | "
                         f"{e['centred']} | {_q(e['box_offset_mm'])} | {fails} |")
    lines += ["", f"## Paired by seed (W = {PRIMARY_WEIGHT}), beside the thesis", "",
              "| object | pairs | only with pretouch succeeds | only without | same grasp | closing offset change "
              "(with - without) | closer / farther (> 0.5 mm) | box offset change | thesis (Fig. 4.4, one example) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for p in pairs:
        lines.append(f"| {p['object']} | {p['pairs']} | {p['only_pretouch']} | {p['only_camera']} | "
                     f"{p['same_grasp']} | {_q(p['closing_change_mm'])} | {p['closer']} / {p['farther']} | "
                     f"{_q(p['box_change_mm'])} | {THESIS_CLAIMS[p['object']]} |")
    if errors:
        lines += ["", "## Errors", ""] + [f"- {e['object']} {e['condition']}: {e['errors']} trials, e.g. "
                                           f"{e['first_error']}" for e in errors]
    return "\n".join(lines) + "\n"


def write_ch4(output, trials: int = 100, scheduler: str | None = None, workers: int | None = None,
              seed: int = 0, serial: bool = False, figures: bool = True, objects=OBJECTS,
              progress=None, mount: str = "pad") -> str:
    """Runs the experiment into the folder ``output``: ``fig44_trials.csv`` (resumable),
    ``fig44_summary.json``, ``fig44.md`` (the report, returned) and, with ``figures``,
    ``fig44_<object>.png`` (:mod:`pretouch.assisted.figures`, one seed per object).
    ``mount``: where the probes' pipe is (:data:`MOUNTS`; "tip": chapter 5's, A12)."""
    trials = _checks.positive_int("trials", trials)
    if mount not in MOUNTS:
        raise ValueError(f"mount must be one of {MOUNTS}, got {mount!r}")
    for o in objects:
        if o not in OBJECTS:
            raise ValueError(f"objects must be among {OBJECTS}, got {o!r}")
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    rows = run_ch4(out / "fig44_trials.csv", trials, scheduler, workers, serial=serial, seed=seed,
                   objects=objects, progress=progress, mount=mount)
    summary = summarize(rows)
    pairs = paired(rows)
    atomic_write_text(out / "fig44_summary.json",
                      json.dumps({"summary": summary, "paired": pairs}, indent=2, default=str) + "\n")
    text = report(summary, pairs)
    if mount != "pad":
        title, rest = text.split("\n", 1)
        text = (f"{title}\n\nThe probes' seashell pipe is {mount}-mounted (`ProbeParams(mount={mount!r})`, "
                f"docs/decisions.md A12); the camera condition does not probe.\n{rest}")
    if figures:
        from ..assisted.figures import example_seed, fig44

        lines = ["", "## Figures (like Fig. 4.4)", ""]
        for o in objects:
            s = example_seed(rows, o)
            path = out / f"fig44_{o}.png"
            fig44(o, s, path, probe_params=None if mount == "pad" else ProbeParams(mount=mount))
            lines.append(f"- `{path.name}`: seed {s}")
        text += "\n".join(lines) + "\n"
    atomic_write_text(out / "fig44.md", text)
    return text

