"""``pretouch reproduce TARGET``: the thesis's experiments from the command line.

Each target is one entry of :data:`TARGETS` (its help line, its default trial count and
the function that runs it), so the parser's choices, its help and the dispatch come from
one table. The trial experiments run on :mod:`pretouch.experiments.runner` (a local Dask
cluster, or ``--scheduler ADDRESS``), are seeded per trial and resume an interrupted run.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import dataclass
from typing import Callable


def _trials(args) -> int:
    return args.trials if args.trials is not None else TARGETS[args.target].trials


def _output(args) -> str:
    return args.output or f"out/{args.target}"


def _ch3(args) -> int:
    from . import run_all

    run_all(_output(args), n_readings=args.readings, workers=args.workers, seed=args.seed,
            only=args.only, fresh=args.fresh)
    return 0


def _ch4(args) -> int:
    from .ch4 import write_ch4

    print(write_ch4(_output(args), _trials(args), args.scheduler, args.workers, args.seed, mount=args.mount))
    return 0


def _ch4_reactive(args) -> int:
    from .ch4_reactive import write_reactive

    # The report names the command that made it.
    command = "pretouch reproduce " + " ".join(shlex.quote(a) for a in sys.argv[2:]) \
        if len(sys.argv) > 2 and sys.argv[1] == "reproduce" else "pretouch reproduce ch4-reactive"
    print(write_reactive(_output(args), _trials(args), args.scheduler, args.workers, args.seed,
                         quick=args.quick, command=command))
    return 0


def _ch5(args) -> int:
    from .ch5 import write_table51

    print(write_table51(_output(args), _trials(args), args.scheduler, args.workers, args.preset, args.seed,
                        pretouch_spread=args.pretouch_spread))
    return 0


def _ch5_figures(args) -> int:
    from ..framework.figures import trial_figures

    for row in trial_figures(_output(args), seed=args.seed, preset=args.preset):
        print(f"{row['object']}: {row['termination']}, {row['outcome']}, {row['probes']} probe(s): "
              + ", ".join(row["figures"]) + (f" ({row['note'].strip()})" if row["note"] else ""))
    return 0


def _ch5_library(args) -> int:
    from .ch5_library import write_library

    print(write_library(_output(args), _trials(args), args.scheduler, args.workers, args.preset, args.seed))
    return 0


def _ch6(args) -> int:
    from .ch6 import write_table61

    print(write_table61(_output(args), _trials(args), args.scheduler, args.workers, args.seed))
    return 0


def _calibrate(args) -> int:
    from .calibration import fit_sensor_model, load_readings_csv

    if not args.csv:
        raise SystemExit("reproduce calibrate needs --csv FILE")
    d, f = load_readings_csv(args.csv, args.distance_unit)
    model = fit_sensor_model(d, f, args.kind, max_distance=args.max_distance * 1e-3,
                             threshold_distance=args.threshold_distance * 1e-3,
                             check_distance=args.check_distance * 1e-3)
    model.save(args.model)
    print(f"{model.kind} model, threshold {model.threshold:.0f} Hz "
          f"(below the minimum at {args.check_distance} mm: {model.threshold_below_check_minimum}), "
          f"RMS error {model.residual_std * 1e3:.2f} mm -> {args.model}")
    return 0


@dataclass(frozen=True)
class Target:
    """One ``pretouch reproduce`` target."""

    help: str
    run: Callable[[argparse.Namespace], int]
    #: --trials when not given (None: the target runs no trials).
    trials: int | None = None


TARGETS: dict[str, Target] = {
    "ch3": Target("chapter 3 on the simulated sensor (Table 3.1, Figs. 3.6-3.9, the noise calibration)", _ch3),
    "ch4": Target("Fig. 4.4: pretouch-assisted grasp planning, with and without pretouch points", _ch4, 100),
    "ch4-reactive": Target("Table 4.1 as a crush map: pads, seashell and IR beam stops", _ch4_reactive, 10),
    "ch5": Target("Table 5.1: baseline planner, weighted PCA on the map, Algorithm 1", _ch5, 10),
    "ch5-figures": Target("Figs. 5.3 and 5.6 of one Table 5.1 trial per object (--seed)", _ch5_figures),
    "ch5-library": Target("Algorithm 1 on the whole object library, alone and in clutter", _ch5_library, 10),
    "ch6": Target("Table 6.1 and Figs. 6.4-6.6: teleoperation with and without haptic fixtures", _ch6, 50),
    "calibrate": Target("fit a sensor model (Hz -> mm) to a CSV of readings", _calibrate),
}


def _reproduce(args) -> int:
    return TARGETS[args.target].run(args)


def add_reproduce_parser(subparsers) -> argparse.ArgumentParser:
    """Adds the ``reproduce`` subcommand to an argparse subparsers object."""
    listing = "\n".join(f"  {name:13s} {t.help}" + (f" (default --trials {t.trials})" if t.trials else "")
                        for name, t in TARGETS.items())
    p = subparsers.add_parser("reproduce", help="reproduce the thesis's experiments (chapters 3-6)",
                              description="Reproduce one of the thesis's experiments. Targets:\n" + listing
                              + "\nOutput goes to out/TARGET unless --output is given.",
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("target", choices=list(TARGETS), metavar="TARGET", help=", ".join(TARGETS))
    p.add_argument("--output", default=None, help="output folder (default out/TARGET)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2, help="threads (ch3) or local Dask worker processes")
    p.add_argument("--trials", type=int, default=None,
                   help="trials per object and condition (default: the target's, listed above)")
    p.add_argument("--scheduler", default=None,
                   help="address of a running Dask scheduler (default: a local cluster)")
    g = p.add_argument_group("ch3")
    g.add_argument("--readings", type=int, default=1000, help="readings per distance (thesis: 1000)")
    g.add_argument("--only", nargs="*", help="fidelity fig36 fig37 fig38 fig39 table31 adaptive")
    g.add_argument("--fresh", action="store_true",
                   help="start over in a folder that holds a run (by default a rerun with the same "
                        "seed and readings resumes it, skipping finished experiments)")
    g = p.add_argument_group("ch4")
    g.add_argument("--mount", choices=("pad", "tip"), default="pad",
                   help="where the probes' seashell pipe is: on the pad (default) or the fingertip's end face "
                        "(chapter 5's; docs/decisions.md A12)")
    g = p.add_argument_group("ch4-reactive")
    g.add_argument("--quick", action="store_true", help="a 4 x 2 grid, one deflection: well under a minute")
    g = p.add_argument_group("ch5, ch5-figures, ch5-library")
    g.add_argument("--preset", choices=("thesis", "deployed"), default="thesis",
                   help="the framework's parameters: the thesis text or the deployed code's")
    g.add_argument("--pretouch-spread", choices=("none", "deployed_rays"), default=None,
                   help="ch5: override the preset's pretouch inverse model: one cell per detection "
                        "(the text) or the deployed code's 50 spreading rays")
    g = p.add_argument_group("calibrate")
    g.add_argument("--csv", help="readings CSV with distance and frequency columns")
    g.add_argument("--distance-unit", choices=["m", "mm"], default="m")
    g.add_argument("--kind", choices=["linear", "monotone"], default="linear")
    g.add_argument("--max-distance", type=float, default=5.0, help="[mm]")
    g.add_argument("--threshold-distance", type=float, default=3.0, help="[mm]")
    g.add_argument("--check-distance", type=float, default=4.0, help="[mm]")
    g.add_argument("--model", default="sensor_model.json", help="output model file")
    p.set_defaults(func=_reproduce)
    return p


def main(argv=None) -> int:
    """Standalone entry: ``python -m pretouch.experiments.cli ch3 --output DIR``."""
    parser = argparse.ArgumentParser(prog="pretouch")
    sub = parser.add_subparsers(dest="command", required=True)
    add_reproduce_parser(sub)
    args = parser.parse_args(["reproduce", *(argv if argv is not None else sys.argv[1:])])
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
