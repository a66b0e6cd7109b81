"""Command-line interface: ``pretouch <command>`` or ``python -m pretouch <command>``.

Commands
--------
demo        the seashell sensor demonstration (``make demo``)
read        readings from a two-channel WAV file, as CSV
peak-bias   the peak-estimator accuracy study
cosim       the firmware co-simulation and its timing report
"""

from __future__ import annotations

import argparse
import sys


def _demo(args) -> int:
    from .demo import run

    run(args.output, args.stimulus, args.seed)
    return 0


def _read(args) -> int:
    from .dsp import SeashellConfig, process_wav

    config = SeashellConfig.preset(args.preset).replace(estimator=args.estimator)
    r = process_wav(args.wav, config, args.sensing_channel, args.reference_channel)
    out = open(args.output, "w") if args.output != "-" else sys.stdout
    try:
        out.write("time_s,frequency_hz,snr_db\n")
        for t, f, s in zip(r.time, r.frequency, r.snr):
            out.write(f"{t:.6f},{f:.3f},{s:.3f}\n")
    finally:
        if out is not sys.stdout:
            out.close()
    return 0


def _peak_bias(args) -> int:
    from .analysis.peak_bias import report

    print(report(args.seed))
    return 0


def _cosim(args) -> int:
    import tempfile

    from .firmware.cosim import run_cosim

    out = args.out or tempfile.mkdtemp(prefix="pretouch_cosim_")
    sys.stdout.write(run_cosim(args.board, args.seconds, args.avr, args.variant, args.seed, out))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pretouch", description="pretouch sensing toolkit")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="seashell sensor demonstration: figures and summary")
    demo.add_argument("--output", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument("--stimulus", default=None, help="stimulus WAV (default: the thesis's)")
    demo.add_argument("--seed", type=int, default=0, help="seed of the simulated noise")
    demo.set_defaults(func=_demo)

    read = sub.add_parser("read", help="readings from a two-channel WAV file, as CSV")
    read.add_argument("wav", help="WAV file with the sensing and reference channels")
    read.add_argument("--sensing-channel", type=int, default=0)
    read.add_argument("--reference-channel", type=int, default=1)
    read.add_argument("--preset", default="thesis", help="thesis, deployed_usb or deployed_pr2")
    read.add_argument("--estimator", default="log_parabolic",
                      help="none, jacobsen, grandke or log_parabolic")
    read.add_argument("--output", default="-", help="CSV path (default: standard output)")
    read.set_defaults(func=_read)

    bias = sub.add_parser("peak-bias", help="accuracy of the sub-bin peak estimators")
    bias.add_argument("--seed", type=int, default=0)
    bias.set_defaults(func=_peak_bias)

    cosim = sub.add_parser("cosim", help="firmware co-simulation: AVR + PicoBlaze timing report")
    cosim.add_argument("--board", default="seashell", choices=("seashell", "optical"))
    cosim.add_argument("--seconds", type=float, default=1.0, help="simulated time [s]")
    cosim.add_argument("--avr", default="host", choices=("host", "simavr"))
    cosim.add_argument("--variant", default="listing", choices=("listing", "corrected"))
    cosim.add_argument("--seed", type=int, default=1)
    cosim.add_argument("--out", default=None, help="folder for buffers.bin and channels.wav")
    cosim.set_defaults(func=_cosim)

    try:  # experiment commands, when that subpackage is installed
        from .experiments.cli import add_reproduce_parser
    except ImportError:
        pass
    else:
        add_reproduce_parser(sub)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ValueError as e:
        print(f"pretouch {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
