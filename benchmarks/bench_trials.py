"""Table 5.1 trials of one object through the Dask runner: wall time against the goal of
200 trials of one object in under 2 minutes on the 2-core machine.

The same trials as ``pretouch reproduce ch5 --trials N`` (its tasks, seeds and trial
function, :func:`pretouch.experiments.ch5.table51_trial`), restricted to one object and to
the given conditions, run by :func:`pretouch.experiments.runner.run_trials` on a fresh
``LocalCluster`` (its startup included) into a new CSV. Prints the wall time, the time
per trial, the 200-trial time at that rate and the successes per condition.
Run: ``python benchmarks/bench_trials.py [--object juice_bottle] [--trials 200]
[--conditions framework] [--workers 2] [--output /tmp/bench_trials.csv]``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import time
from collections import Counter
from pathlib import Path

from pretouch.experiments.ch5 import table51_tasks, table51_trial
from pretouch.experiments.runner import run_trials
from pretouch.framework import CONDITIONS
from pretouch.world import LIBRARY

GOAL = 120.0  # [s] for 200 trials of one object


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--object", default="juice_bottle", choices=sorted(LIBRARY))
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--conditions", default="framework", help=f"comma-separated, of {', '.join(CONDITIONS)}")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--output", default="/tmp/bench_trials.csv")
    args = ap.parse_args()
    conditions = tuple(c.strip() for c in args.conditions.split(","))
    out = Path(args.output)
    if out.exists():
        out.unlink()  # a fresh run: the runner would skip the tasks already there
    tasks = table51_tasks(args.trials, objects=(args.object,), conditions=conditions)
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    rows = run_trials(table51_trial, tasks, out, workers=args.workers, progress=lambda line: None)
    wall = time.perf_counter() - t0
    n = len(rows)
    print(f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, load {load:.1f} at the start, "
          f"{args.workers} workers: {n} trials of {args.object} ({', '.join(conditions)}) in {wall:.1f} s "
          f"({wall / n:.3f} s per trial); 200 trials at that rate {200 * wall / n:.0f} s, "
          f"x{200 * wall / n / GOAL:.2f} the {GOAL:.0f} s goal")
    for c in conditions:
        mine = [r for r in rows if r["condition"] == c]
        outcomes = Counter(r["outcome"] for r in mine)
        print(f"  {c}: {sum(r['success'] == 'true' for r in mine)}/{len(mine)} success; {dict(sorted(outcomes.items()))}")


if __name__ == "__main__":
    main()
