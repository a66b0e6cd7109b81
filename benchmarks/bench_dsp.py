"""Readings per second of the two-channel seashell pipeline (N = 2048, NFFT = 1024).

pretouch (C++ + FFTW) against the same steps written with scipy.signal and numpy
(tests/python/scipy_reference.py, the tests' reference), in the same run, on one core. Prints both and the
ratio, then the cost of deterministic FFTW plans (FFTW_ESTIMATE against FFTW_MEASURE).

    make bench        # or: .venv/bin/python benchmarks/bench_dsp.py [--readings 4000]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

import numpy as np

# The reference lives with the tests that check the C++ pipeline against it.
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "python"))
import scipy_reference  # noqa: E402

from pretouch.dsp import SeashellConfig, SeashellEstimator, process  # noqa: E402


def best_of(repeats: int, fn) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--readings", type=int, default=4000, help="readings timed for pretouch")
    parser.add_argument("--scipy-readings", type=int, default=300, help="readings timed for scipy")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core

    cfg = SeashellConfig()
    n = cfg.samples_per_reading
    rng = np.random.default_rng(args.seed)
    sensing = rng.standard_normal(n * args.readings)
    reference = rng.standard_normal(n * args.readings)

    t_batch = best_of(3, lambda: process(sensing, reference, cfg))

    def stream():
        est = SeashellEstimator(cfg)
        for i in range(0, len(sensing), n):
            est.push(sensing[i:i + n], reference[i:i + n])
    t_stream = best_of(3, stream)

    m = args.scipy_readings
    def scipy_pipeline():
        for i in range(m):
            block = slice(i * n, (i + 1) * n)
            scipy_reference.reading(sensing[block], reference[block])
    t_scipy = best_of(3, scipy_pipeline)

    rate_batch = args.readings / t_batch
    rate_stream = args.readings / t_stream
    rate_scipy = m / t_scipy
    print(f"pretouch batch  (process):        {rate_batch:10.0f} readings/s  ({1e6 / rate_batch:6.1f} us/reading)")
    print(f"pretouch stream (push per block): {rate_stream:10.0f} readings/s  ({1e6 / rate_stream:6.1f} us/reading)")
    print(f"scipy.signal reference pipeline:  {rate_scipy:10.0f} readings/s  ({1e6 / rate_scipy:6.1f} us/reading)")
    print(f"ratio batch / scipy:  {rate_batch / rate_scipy:6.1f}x")
    print(f"ratio stream / scipy: {rate_stream / rate_scipy:6.1f}x")
    print(f"real time: {rate_batch / cfg.reading_rate:.0f}x the sensor's {cfg.reading_rate:.1f} readings/s")
    plan_cost(cfg.nfft or cfg.nperseg, t_batch / args.readings)
    return 0


def plan_cost(nfft: int, seconds_per_reading: float, repeats: int = 20000) -> None:
    """The price of deterministic plans: FFTW_ESTIMATE (used) against FFTW_MEASURE (the
    library's plans before; chosen by timing, so they differ between processes), timed
    alternately in this run. A reading runs 2 x 4 transforms (two channels, 4 segments)."""
    from pretouch._core import dsp as _dsp

    # Planning time is the first plan's: FFTW keeps what FFTW_MEASURE learned (wisdom) for
    # the rest of the process, so later plans of the same size are quick.
    best = {}
    for _ in range(5):  # alternate, keep the best run of each: the machine is shared
        for measure in (False, True):
            plan, run = _dsp._time_r2c(nfft, repeats, measure)
            first_plan = best.get(measure, (plan, run))[0]
            best[measure] = (first_plan, min(best.get(measure, (plan, run))[1], run))
    (pe, re), (pm, rm) = best[False], best[True]
    per_reading = 8 * (re - rm)
    print(f"FFT {nfft} r2c, FFTW_ESTIMATE: {re * 1e6:6.2f} us/transform, planned in {pe * 1e6:8.0f} us")
    print(f"FFT {nfft} r2c, FFTW_MEASURE:  {rm * 1e6:6.2f} us/transform, planned in {pm * 1e6:8.0f} us")
    print(f"ratio ESTIMATE / MEASURE per transform: {re / rm:5.2f}; per reading that is "
          f"{per_reading * 1e6:+.2f} us, {100 * per_reading / seconds_per_reading:+.1f} % of a reading")


if __name__ == "__main__":
    raise SystemExit(main())
