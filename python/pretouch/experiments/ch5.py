"""Thesis Table 5.1 in the simulator: the coffee press and the partially transparent bottle.

The press is ``glass_press``, transparent above its foot ring as the thesis describes it.

One trial (:func:`table51_trial`) places the object at a random position and yaw on the
table, captures a simulated Kinect frame with its own noise seed and runs one condition of
:data:`pretouch.framework.CONDITIONS` through :func:`pretouch.framework.run_framework`:

- ``baseline``: the original cluster planner (plain PCA) on the segmented Kinect points;
- ``map_no_probe``: weighted PCA on the map with priors, no probing;
- ``framework``: Algorithm 1 (weighted PCA, stability, pretouch exploration);
- ``framework_reactive``: Algorithm 1 with each grasp executed by the PR2's
  contact-reactive approach, its own values (Hsiao et al. 2010; docs/decisions.md F19);
- ``framework_plus``: beyond the thesis, the framework with side grasps around a round
  footprint, up to five executions, each after an approach that met the object, and the
  reactive approach's stops and closes (docs/decisions.md F17-F19);
- ``framework_mobile``: beyond the thesis, ``framework_plus`` on a robot that may drive
  to the table's far side once, when an approach meets something on the robot's side of
  the object (docs/decisions.md F24).

:func:`run_table51` runs the trials through :func:`pretouch.experiments.runner.run_trials`
and :func:`summarize` gives success rates with Wilson 95 % intervals and probe counts.
"""

from __future__ import annotations

from collections import Counter
from functools import lru_cache

import numpy as np

from .. import _checks, grasping
from ..framework import CONDITIONS, FrameworkParams, SimulatedRobot, derive_seed, run_framework
from ..mapping import MapParams
from ..world import Scene
from ..world.objects import LIBRARY
from ..world.scene import ObjectEntry
from .runner import run_trials, wilson_interval

__all__ = ["OBJECTS", "THESIS_TABLE51", "HANDLE_BINS", "trial_scene", "table51_trial", "held_parts", "executions",
           "base_moves", "table51_tasks", "run_table51", "summarize", "report", "handle_direction", "handle_angle",
           "handle_breakdown", "handle_report", "thesis_comparison", "thesis_comparison_report", "plot_table51",
           "plot_handle_breakdown", "write_table51", "write_threshold_sweep"]

#: Table 5.1's objects: the thesis's name -> the library kind. The press is the one the
#: thesis describes, seen by the Kinect only at its bottom (docs/decisions.md entry 31);
#: the library's ``coffee_press``, whose steel top the camera sees, is not the thesis's.
OBJECTS = {"coffee press": "glass_press", "bottle": "juice_bottle"}

#: Table 5.1 (docs/reference.md section 3): mean probes before grasping, trials, successes.
THESIS_TABLE51 = {"glass_press": (1.54, 12, 12), "juice_bottle": (0.40, 10, 9)}

#: Where the object's centre is drawn [m] (world x, y) in front of the robot, and the camera
#: target of ``scenes/coffee_press.toml``.
REGION = (-0.05, 0.15, -0.12, 0.12)
CAMERA_TARGET = (0.05, 0.0, 0.75)


def trial_scene(kind: str, seed: int) -> Scene:
    """The object alone on the table at a position and yaw drawn from ``seed``."""
    rng = np.random.default_rng(derive_seed(seed, 2))
    x = float(rng.uniform(REGION[0], REGION[1]))
    y = float(rng.uniform(REGION[2], REGION[3]))
    yaw = float(rng.uniform(-180.0, 180.0))
    scene = Scene(camera_target=CAMERA_TARGET)
    scene.objects.append(ObjectEntry(kind=kind, name=kind, x=x, y=y, yaw_deg=yaw))
    return scene


def table51_trial(config: dict, seed: int) -> dict:
    """One trial: ``config`` {"object": library kind, "condition": one of CONDITIONS,
    "preset": "thesis" | "deployed", optionally "pretouch_spread": "none" | "deployed_rays"
    (the map's pretouch model, overriding the preset's), "threshold" (s_t, overriding
    the preset's), "check_hand" and "exclude_other_objects" (docs/decisions.md F12, F13,
    overriding the preset's)};
    the result row (scalars)."""
    kind, condition = config["object"], config["condition"]
    preset = config.get("preset", "thesis")
    scene = trial_scene(kind, seed)
    robot = SimulatedRobot(scene, target=0, seed=seed, sensor=preset)
    params = FrameworkParams.preset(preset, condition)
    if config.get("pretouch_spread") is not None:
        params.map.pretouch_spread = config["pretouch_spread"]
    if config.get("threshold") is not None:  # the s_t sweep
        params.stability = grasping.stability_params(params.stability, threshold=float(config["threshold"]))
    for flag in ("check_hand", "exclude_other_objects"):  # F12, F13 on or off, for before / after comparisons
        if config.get(flag) is not None:
            setattr(params, flag, bool(config[flag]))
    trace = run_framework(robot, params)
    e = scene.objects[0]
    return {"x": round(e.x, 5), "y": round(e.y, 5), "yaw_deg": round(e.yaw_deg, 3),
            "termination": trace.termination, "outcome": trace.outcome, "success": trace.success,
            "probes": trace.probes, "rounds": trace.rounds, "held": held_parts(trace),
            "executions": executions(trace), "base_moves": base_moves(trace), "detail": trace.detail[:200]}


def executions(trace) -> int:
    """How many grasps the trial executed: 0, 1, or with ``max_attempts`` (docs/decisions.md
    F18) up to that many at each standpoint (F24), the approaches before the last one
    having met the object (each an ``attempt`` event)."""
    return sum(1 for e in trace.events if e["kind"] in ("attempt", "execute"))


def base_moves(trace) -> int:
    """How many times the robot drove to another standpoint (docs/decisions.md F24)."""
    return sum(1 for e in trace.events if e["kind"] == "move_base")


def held_parts(trace) -> str:
    """What the executed grasp's pads touched, "left/right" part names ("" when nothing was
    executed): the press's successes are only worth counting if they hold its body."""
    ex = [e for e in trace.events if e["kind"] == "execute"]
    return "/".join(ex[-1].get("held", ("", ""))) if ex else ""


def table51_tasks(trials: int, objects=tuple(OBJECTS.values()), conditions=CONDITIONS,
                  preset: str = "thesis", seed: int = 0, pretouch_spread: str | None = None,
                  threshold: float | None = None) -> list[tuple[dict, int]]:
    """Every (config, seed): the same ``trials`` seeds (scenes) for every condition.
    ``pretouch_spread`` and ``threshold`` (None: the preset's) go into the config only when
    given, so the preset's tasks keep their ids."""
    trials = _checks.positive_int("trials", trials)
    seed = _checks.seed("seed", seed)
    extra = {} if pretouch_spread is None else {"pretouch_spread": pretouch_spread}
    if threshold is not None:
        extra["threshold"] = float(threshold)
    # Seed-major order: a run stopped part way has every (object, condition) cell at
    # about the same count (the task ids, and so resuming, do not depend on the order).
    return [({"object": o, "condition": c, "preset": preset, **extra}, seed * 100000 + i)
            for i in range(trials) for o in objects for c in conditions]


def run_table51(output, trials: int = 10, scheduler: str | None = None, workers: int | None = None,
                serial: bool = False, preset: str = "thesis", seed: int = 0, progress=None,
                pretouch_spread: str | None = None) -> list[dict]:
    """Runs Table 5.1's trials into the CSV ``output`` (resumable); returns its rows."""
    return run_trials(table51_trial, table51_tasks(trials, preset=preset, seed=seed, pretouch_spread=pretouch_spread),
                      output, scheduler=scheduler, workers=workers, serial=serial, progress=progress)


def cell_statistics(rs: list[dict], missing: str = "") -> tuple[dict, dict, list[int]]:
    """The statistics one table cell's rows share (Table 5.1 and the library): ``(base,
    counts, probes)`` with base = trials, successes, rate, its Wilson 95 % interval and the
    mean probe count; counts = the outcome and termination counts (an empty value counted
    as ``missing``); probes = the rows' probe counts."""
    n = len(rs)
    s = sum(r.get("success") == "true" for r in rs)
    probes = [int(r["probes"]) for r in rs if r.get("probes", "") != ""]
    lo, hi = wilson_interval(s, n)
    base = {"trials": n, "successes": s, "rate": s / n if n else 0.0, "wilson_low": lo, "wilson_high": hi,
            "mean_probes": float(np.mean(probes)) if probes else 0.0}
    counts = {"outcomes": dict(Counter(r.get("outcome") or missing for r in rs)),
              "terminations": dict(Counter(r.get("termination") or missing for r in rs)),
              "held_by_successes": dict(Counter(_part_pair(r.get("held", "")) for r in rs
                                                if r.get("success") == "true"))}
    return base, counts, probes


def _part_pair(held: str) -> str:
    """"knob/knob" -> "knob"; "beaker/handle" stays; "" -> "unknown" (a row without it)."""
    parts = [p for p in held.split("/") if p]
    return "/".join(dict.fromkeys(parts)) if parts else "unknown"


def summarize(rows: list[dict]) -> list[dict]:
    """Per (object, condition): trials, successes, rate with its Wilson 95 % interval,
    mean probes, the probe-count histogram, how often within 5 probes, outcome counts."""
    groups: dict[tuple, list] = {}
    for r in rows:
        groups.setdefault((r["object"], r["condition"], r.get("threshold") or ""), []).append(r)
    out = []
    for (obj, cond, threshold), rs in groups.items():
        base, counts, probes = cell_statistics(rs)
        execs = [int(r["executions"]) for r in rs if r.get("executions", "") != ""]
        moved = sum(int(r["base_moves"]) > 0 for r in rs if r.get("base_moves", "") != "")
        out.append({"object": obj, "condition": cond, **({"threshold": float(threshold)} if threshold != "" else {}),
                    **base, "probe_histogram": dict(sorted(Counter(probes).items())),
                    "within_5_probes": sum(p <= 5 for p in probes),
                    "mean_executions": float(np.mean(execs)) if execs else None, "moved": moved, **counts})
    return out


def report(summary: list[dict]) -> str:
    """Markdown table of :func:`summarize`'s rows with the thesis's Table 5.1 beside them."""
    lines = ["| object | condition | s_t | trials | success | rate [Wilson 95 %] | mean probes | probes: trials "
             "| within 5 | terminations | outcomes | successes held | executions | moved | thesis |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in summary:
        probes, n, ok = THESIS_TABLE51.get(s["object"], (None, None, None))
        thesis = f"{ok}/{n} ({100 * ok / n:.0f} %), {probes} probes" if s["condition"] == "framework" and n else ""
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(s["outcomes"].items()))
        terms = ", ".join(f"{k} {v}" for k, v in sorted(s["terminations"].items()))
        hist = " ".join(f"{k}:{v}" for k, v in s["probe_histogram"].items())
        held = ", ".join(f"{k} {v}" for k, v in sorted(s["held_by_successes"].items()))
        st = f"{s['threshold']:g}" if "threshold" in s else ""
        execs = f"{s['mean_executions']:.2f}" if s.get("mean_executions") is not None else ""
        lines.append(f"| {s['object']} | {s['condition']} | {st} | {s['trials']} | {s['successes']} | "
                     f"{100 * s['rate']:.0f} % [{100 * s['wilson_low']:.0f}, {100 * s['wilson_high']:.0f}] | "
                     f"{s['mean_probes']:.2f} | {hist} | {s['within_5_probes']} | {terms} | {outcomes} | {held} "
                     f"| {execs} | {s.get('moved', 0)} | {thesis} |")
    return "\n".join(lines) + "\n"


def thesis_comparison(summary: list[dict]) -> list[dict]:
    """Each object's cells (the s_t sweep's left out) against the thesis's count of Table
    5.1: ``object``, ``condition``, ``successes``/``trials`` (ours), ``thesis_successes``/
    ``thesis_trials``, and ``p``, the one-sided Fisher exact test's p-value that the
    thesis's rate is higher than ours (docs/decisions.md F24: the target counts as met when
    the thesis's few trials are no evidence of that)."""
    from scipy.stats import fisher_exact

    out = []
    for s in summary:
        if s["object"] not in THESIS_TABLE51 or "threshold" in s:
            continue
        _, n, ok = THESIS_TABLE51[s["object"]]
        table = [[ok, n - ok], [int(s["successes"]), int(s["trials"]) - int(s["successes"])]]
        out.append({"object": s["object"], "condition": s["condition"], "successes": int(s["successes"]),
                    "trials": int(s["trials"]), "thesis_successes": ok, "thesis_trials": n,
                    "p": float(fisher_exact(table, alternative="greater").pvalue)})
    return out


def thesis_comparison_report(rows: list[dict]) -> str:
    """Markdown table of :func:`thesis_comparison`'s rows."""
    lines = ["Against the thesis's counts: p of a one-sided Fisher exact test that the thesis's rate is higher "
             "than ours (small: the thesis did better).", "",
             "| object | condition | ours | thesis | p |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['object']} | {r['condition']} | {r['successes']}/{r['trials']} | "
                     f"{r['thesis_successes']}/{r['thesis_trials']} | {r['p']:.3g} |")
    return "\n".join(lines) + "\n"


#: The bins of :func:`handle_breakdown` [deg]: the angle between where the object's handle
#: points and the direction from the object to the robot's shoulder, 0 = at the robot.
HANDLE_BINS = (0.0, 45.0, 90.0, 135.0, 180.0)


def handle_direction(kind: str) -> np.ndarray | None:
    """The object-frame x-y unit vector from the object's vertical axis to the centre of
    its part named "handle" (None for an object without one, or a handle on the axis)."""
    if kind not in LIBRARY:
        raise ValueError(f"kind must be one of {sorted(LIBRARY)}, got {kind!r}")
    h = _handle_xy(kind)
    return None if h is None else np.array(h)


@lru_cache(maxsize=None)
def _handle_xy(kind: str) -> tuple[float, float] | None:
    """:func:`handle_direction` of a library kind, built once per kind (a report reads it
    for every row)."""
    parts = [p for p in LIBRARY[kind]().parts if p.name == "handle"]
    if not parts:
        return None
    c = np.asarray(parts[0].vertices, float)[:, :2].mean(axis=0)
    n = float(np.linalg.norm(c))
    return (float(c[0] / n), float(c[1] / n)) if n > 1e-9 else None


def handle_angle(row: dict, shoulder=None) -> float | None:
    """Where a trial's handle pointed [deg, 0-180]: the angle between the handle's
    direction (:func:`handle_direction` turned by the row's ``yaw_deg``) and the direction
    from the object's centre (the row's ``x``, ``y``) to the robot's ``shoulder`` (x-y;
    the scene's default shoulder when omitted). 0: the handle points at the robot, 180:
    away from it. None for an object without a handle."""
    h = handle_direction(row["object"])
    if h is None:
        return None
    yaw = np.radians(float(row["yaw_deg"]))
    c, s = np.cos(yaw), np.sin(yaw)
    world = np.array([c * h[0] - s * h[1], s * h[0] + c * h[1]])
    sh = _checks.point("shoulder", Scene().shoulder if shoulder is None else shoulder)[:2]
    to_robot = sh - np.array([float(row["x"]), float(row["y"])])
    if not np.linalg.norm(to_robot) > 0:
        raise ValueError(f"row x, y must differ from the shoulder's x-y, got {row['x']!r}, {row['y']!r}")
    to_robot /= np.linalg.norm(to_robot)
    return float(np.degrees(np.arccos(np.clip(world @ to_robot, -1.0, 1.0))))


def handle_breakdown(rows: list[dict], bins=HANDLE_BINS) -> list[dict]:
    """Success by where the handle pointed (:func:`handle_angle`), per object with a handle
    and condition (rows of the s_t sweep left out, and rows without a placement: a trial
    that raised records only its ``error``): ``object``, ``condition``, ``bin`` (lo, hi)
    [deg], ``trials``, ``successes``, ``rate`` and its Wilson 95 % interval.

    The press's failures are not spread evenly over its yaw: a handle toward the robot
    stands between the hand and the glass for most grasps within the arm's reach
    (docs/framework.md, "Where the handle points")."""
    edges = np.asarray(bins, float)
    if edges.ndim != 1 or len(edges) < 2 or not np.all(np.diff(edges) > 0):
        raise ValueError(f"bins must be increasing edges [deg], got {bins!r}")
    cells: dict[tuple, list] = {}
    shoulder = Scene().shoulder
    for r in rows:
        if r.get("threshold") or r.get("object") not in LIBRARY or not _has_placement(r):
            continue
        a = handle_angle(r, shoulder)
        if a is None:
            continue
        k = min(int(np.searchsorted(edges, a, side="right")) - 1, len(edges) - 2)
        if k < 0:
            continue
        cells.setdefault((r["object"], r["condition"], k), []).append(r.get("success") == "true")
    out = []
    for (obj, cond, k), ok in sorted(cells.items(), key=lambda kv: (kv[0][0], _condition_rank(kv[0][1]), kv[0][2])):
        lo, hi = wilson_interval(sum(ok), len(ok))
        out.append({"object": obj, "condition": cond, "bin": (float(edges[k]), float(edges[k + 1])),
                    "trials": len(ok), "successes": int(sum(ok)), "rate": sum(ok) / len(ok),
                    "wilson_low": lo, "wilson_high": hi})
    return out


def _has_placement(row: dict) -> bool:
    try:
        return all(np.isfinite(float(row[k])) for k in ("x", "y", "yaw_deg"))
    except (KeyError, TypeError, ValueError):
        return False


def _condition_rank(cond: str) -> int:
    return CONDITIONS.index(cond) if cond in CONDITIONS else len(CONDITIONS)


def handle_report(breakdown: list[dict]) -> str:
    """Markdown table of :func:`handle_breakdown`: one row per object and condition, one
    column per bin that holds trials ("" when there is no object with a handle)."""
    if not breakdown:
        return ""
    bins = sorted({b["bin"] for b in breakdown})
    head = " | ".join(f"handle {lo:.0f}-{hi:.0f} deg" for lo, hi in bins)
    lines = ["Success by where the handle pointed: the angle between the handle and the direction to the "
             "robot's shoulder (0 deg: at the robot).", "",
             f"| object | condition | {head} |", "|---|---|" + "---|" * len(bins)]
    keys = []
    for b in breakdown:
        if (b["object"], b["condition"]) not in keys:
            keys.append((b["object"], b["condition"]))
    for obj, cond in keys:
        cells = []
        for bn in bins:
            b = next((b for b in breakdown if (b["object"], b["condition"], b["bin"]) == (obj, cond, bn)), None)
            cells.append("" if b is None else f"{b['successes']}/{b['trials']} {100 * b['rate']:.0f} % "
                                              f"[{100 * b['wilson_low']:.0f}, {100 * b['wilson_high']:.0f}]")
        lines.append(f"| {obj} | {cond} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot_handle_breakdown(breakdown: list[dict], path) -> bool:
    """Success rate against where the handle pointed, one panel per object with a handle,
    a bar per condition in each bin with its Wilson 95 % interval. Written to ``path``;
    False (nothing written) when ``breakdown`` is empty."""
    if not breakdown:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    objects = sorted({b["object"] for b in breakdown})
    bins = sorted({b["bin"] for b in breakdown})
    conds = sorted({b["condition"] for b in breakdown}, key=_condition_rank)
    fig, axes = plt.subplots(1, len(objects), figsize=(6 * len(objects), 4), squeeze=False)
    width = 0.8 / len(conds)
    for ax, obj in zip(axes[0], objects):
        for j, cond in enumerate(conds):
            for i, bn in enumerate(bins):
                b = next((b for b in breakdown if (b["object"], b["condition"], b["bin"]) == (obj, cond, bn)), None)
                if b is None:
                    continue
                x = i + (j - (len(conds) - 1) / 2) * width
                ax.bar(x, 100 * b["rate"], width, color=f"C{_condition_rank(cond)}", label=cond if i == 0 else None)
                ax.errorbar(x, 100 * b["rate"], yerr=[[max(0.0, 100 * (b["rate"] - b["wilson_low"]))],
                                                      [max(0.0, 100 * (b["wilson_high"] - b["rate"]))]],
                            color="k", capsize=2)
        ax.set_xticks(range(len(bins)), [f"{lo:.0f}-{hi:.0f}" for lo, hi in bins])
        ax.set_xlabel("handle's angle from the direction to the robot [deg] (0: at the robot)")
        ax.set_ylabel("success [%] (Wilson 95 %)")
        ax.set_ylim(0, 105)
        ax.set_title(obj)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def plot_table51(rows: list[dict], path) -> None:
    """The figure of a Table 5.1 run: success rate per object and condition with its Wilson
    95 % interval (the thesis's framework rate marked), and the distribution of probes
    before grasping per object (framework trials; box and points). Written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = summarize(rows)
    objects = [o for o in OBJECTS.values() if any(s["object"] == o for s in summary)]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    width = 0.8 / len(CONDITIONS)
    for j, cond in enumerate(CONDITIONS):
        for i, obj in enumerate(objects):
            s = next((s for s in summary if s["object"] == obj and s["condition"] == cond and "threshold" not in s), None)
            if s is None:
                continue
            x = i + (j - (len(CONDITIONS) - 1) / 2) * width
            ax.bar(x, 100 * s["rate"], width, color=f"C{j}", label=cond if i == 0 else None)
            ax.errorbar(x, 100 * s["rate"], yerr=[[max(0.0, 100 * (s["rate"] - s["wilson_low"]))],
                                                  [max(0.0, 100 * (s["wilson_high"] - s["rate"]))]], color="k", capsize=3)
            if cond == "framework":
                _, n, ok = THESIS_TABLE51[obj]
                ax.plot(x, 100 * ok / n, "k*", markersize=10, label="thesis" if i == 0 else None)
    ax.set_xticks(range(len(objects)), objects)
    ax.set_ylabel("success [%] (Wilson 95 %)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=8)
    data = [[int(r["probes"]) for r in rows if r["object"] == o and r["condition"] == "framework"
             and not r.get("threshold") and r.get("probes", "") != ""] for o in objects]
    if any(data):
        bx.boxplot([d or [0] for d in data])
        for i, d in enumerate(data):
            jitter = np.random.default_rng(i).uniform(-0.15, 0.15, len(d))  # display only
            bx.plot(i + 1 + jitter, d, ".", alpha=0.3, color="C2")
            bx.plot(i + 1, THESIS_TABLE51[objects[i]][0], "k*", markersize=10)
        bx.set_xticks(range(1, len(objects) + 1), objects)
    bx.set_ylabel("probes before grasping (framework; * thesis mean)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_table51(output, trials: int = 10, scheduler: str | None = None, workers: int | None = None,
                  preset: str = "thesis", seed: int = 0, pretouch_spread: str | None = None) -> str:
    """Runs Table 5.1 into the folder ``output`` (``table51_<preset>.csv``, resumable, then
    its ``.json`` summary and ``.md`` report; ``table51_<preset>_spread-<value>.*`` when
    ``pretouch_spread`` overrides the preset's pretouch model); returns the report."""
    import json
    from pathlib import Path

    from ..runs import atomic_write_text

    trials = _checks.positive_int("trials", trials)
    if pretouch_spread is not None:
        MapParams(pretouch_spread=pretouch_spread)  # ValueError naming pretouch_spread, before any trial
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    stem = f"table51_{preset}" + ("" if pretouch_spread is None else f"_spread-{pretouch_spread}")
    rows = run_table51(out / f"{stem}.csv", trials, scheduler, workers, preset=preset, seed=seed,
                       pretouch_spread=pretouch_spread)
    summary = summarize(rows)
    handle = handle_breakdown(rows)
    atomic_write_text(out / f"{stem}.json", json.dumps(summary, indent=2) + "\n")
    text = (report(summary) + "\n" + thesis_comparison_report(thesis_comparison(summary))
            + ("\n" + handle_report(handle) if handle else ""))
    atomic_write_text(out / f"{stem}.md", text)
    plot_table51(rows, out / f"{stem}.png")
    plot_handle_breakdown(handle, out / f"{stem}_handle.png")
    return text


def write_threshold_sweep(output, trials: int = 10, thresholds=(0.5, 0.7, 0.8, 0.9, 0.95),
                          scheduler: str | None = None, workers: int | None = None, preset: str = "thesis",
                          seed: int = 0) -> str:
    """The framework condition with s_t overridden by each of ``thresholds``, on the same
    scenes (the first ``trials`` seeds of Table 5.1), into ``st_sweep_<preset>.csv``
    (resumable), ``.json`` and ``.md`` in the folder ``output``; returns the report."""
    import json
    from pathlib import Path

    from ..runs import atomic_write_text

    trials = _checks.positive_int("trials", trials)
    for t in thresholds:
        grasping.stability_params(threshold=float(t))  # ValueError naming threshold, before any trial
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    tasks = [task for t in thresholds
             for task in table51_tasks(trials, conditions=("framework",), preset=preset, seed=seed, threshold=t)]
    rows = run_trials(table51_trial, tasks, out / f"st_sweep_{preset}.csv", scheduler=scheduler, workers=workers)
    summary = summarize(rows)
    atomic_write_text(out / f"st_sweep_{preset}.json", json.dumps(summary, indent=2) + "\n")
    text = report(summary)
    atomic_write_text(out / f"st_sweep_{preset}.md", text)
    return text


def main(argv=None) -> int:
    """``python -m pretouch.experiments.ch5 [--trials N] [--scheduler ADDRESS] [--output DIR]``
    (the same as ``pretouch reproduce ch5``)."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m pretouch.experiments.ch5", description="Table 5.1 in the simulator")
    ap.add_argument("--trials", type=int, default=10, help="trials per object and condition")
    ap.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: local cluster)")
    ap.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    ap.add_argument("--preset", choices=("thesis", "deployed"), default="thesis")
    ap.add_argument("--pretouch-spread", choices=("none", "deployed_rays"), default=None,
                    help="the map's pretouch model, overriding the preset's (thesis: none; deployed: deployed_rays)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--output", default="out/ch5")
    ap.add_argument("--thresholds", default=None,
                    help="comma-separated s_t values: run the framework condition's s_t sweep instead of the table")
    args = ap.parse_args(argv)
    if args.trials < 1:
        ap.error(f"--trials must be >= 1, got {args.trials}")
    if args.thresholds:
        try:
            values = [float(v) for v in args.thresholds.split(",")]
        except ValueError:
            ap.error(f"--thresholds must be comma-separated numbers, got {args.thresholds!r}")
        print(write_threshold_sweep(args.output, args.trials, values, args.scheduler, args.workers, args.preset,
                                    args.seed))
        return 0
    print(write_table51(args.output, args.trials, args.scheduler, args.workers, args.preset, args.seed,
                        args.pretouch_spread))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
