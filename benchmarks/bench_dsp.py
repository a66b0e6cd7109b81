"""Readings per second of the two-channel seashell pipeline (N = 2048, NFFT = 1024).

pretouch (C++ + FFTW) against the same steps written with scipy.signal and numpy
(tests/python/scipy_reference.py, the tests' reference), in the same run, on one core. Prints both and the ratio.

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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
