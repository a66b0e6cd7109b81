"""One Table 5.1 trial's time per stage, one core (goal: 0.5 s for the whole trial).

For each of Table 5.1's objects (the glass press, the partially transparent bottle), the
full framework (Algorithm 1) and, as references in the same run on the same scenes: the
baseline (the original planner on the Kinect points: capture, segmentation, plan, execute)
and the framework with the probes' range gate off (``SimulatedRobot(sensing_range=None)``: every
seashell reading simulated, the probes as before docs/decisions.md S1). The table prints
each stage's median time over the seeds and its share of the trial, for the framework and
the baseline; then the trial's ratio to the 0.5 s goal, to the baseline and to the
ungated framework.
Run: ``python benchmarks/bench_trial.py [--seeds N] [--no-ungated]``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pretouch.experiments.ch5 import OBJECTS, trial_scene  # noqa: E402
from pretouch.framework import FrameworkParams, SimulatedRobot, run_framework  # noqa: E402

STAGES = ("capture", "segment", "shadows", "map", "cloud", "plan", "stability", "clearance", "probe", "map_update", "execute")
GOAL = 0.5  # [s] per trial


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--no-ungated", action="store_true", help="skip the ungated-probe reference")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    runs = {"framework": ("framework", {}), "baseline": ("baseline", {})}
    if not args.no_ungated:
        runs["ungated"] = ("framework", {"sensing_range": None})
    print(f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, load {os.getloadavg()[0]:.1f}, "
          f"one core, {args.seeds} seeds (median)")
    for kind in OBJECTS.values():
        per = {c: {s: [] for s in STAGES + ("total",)} for c in runs}
        probes = []
        for seed in range(args.seeds):
            for name, (cond, robot_kw) in runs.items():
                robot = SimulatedRobot(trial_scene(kind, seed), seed=seed, **robot_kw)
                t0 = time.perf_counter()
                trace = run_framework(robot, FrameworkParams.preset("thesis", cond))
                wall = time.perf_counter() - t0
                for s in STAGES:
                    per[name][s].append(trace.seconds.get(s, 0.0))
                per[name]["total"].append(wall)
                if name == "framework":
                    probes.append(trace.probes)
        med = {c: statistics.median(per[c]["total"]) for c in runs}
        total, base = med["framework"], med["baseline"]
        line = (f"{kind}: framework trial {total:.3f} s (probes {probes}); x{total / GOAL:.2f} the {GOAL} s goal; "
                f"baseline {base:.3f} s (framework / baseline x{total / base:.2f})")
        if "ungated" in med:
            line += f"; ungated probes {med['ungated']:.3f} s (x{med['ungated'] / total:.2f} slower)"
        print(line)
        probe_s = sum(per["framework"]["probe"])
        rest = statistics.median(t - p for t, p in zip(per["framework"]["total"], per["framework"]["probe"]))
        extra = ""
        if "ungated" in med:
            extra = f" (ungated {sum(per['ungated']['probe']) / max(sum(probes), 1):.3f} s)"
        print(f"  per probe {probe_s / max(sum(probes), 1):.3f} s{extra}; the trial without its probes "
              f"{rest:.3f} s (x{rest / GOAL:.2f} the goal)")
        print(f"  {'stage':<11} {'framework':>20} {'baseline':>20}")
        for s in STAGES:
            t, b = statistics.median(per["framework"][s]), statistics.median(per["baseline"][s])
            print(f"  {s:<11} {t * 1e3:8.1f} ms {100 * t / total:5.1f} %   {b * 1e3:8.1f} ms {100 * b / base:5.1f} %")


if __name__ == "__main__":
    main()
