"""How accurate is each sub-bin peak estimator on the peaks the seashell pipeline sees?

Three measurements, each deterministic (the stochastic one takes a seed):

1. Pure tones under a Hann window, at fractional bin offsets in [-0.5, 0.5]: the case
   Jacobsen's K = 1.36 and Grandke's formula are designed for.
2. Broad peaks: Lorentzian (damped-resonance) power peaks 2-20 bins wide, sampled on the
   bin grid and smoothed with the pipeline's moving average, in dB.
3. The full pipeline on noise through the pipe's transfer function at several distances:
   bias and spread of the readings against the true maximum of |H(f)|.

``python -m pretouch.analysis.peak_bias`` prints the table; the seashell pipeline's
default estimator is the one with the smallest errors in 2 and 3 (log_parabolic), and the
test suite checks that this still holds.
"""

from __future__ import annotations

import argparse

import numpy as np

from ..acoustics import Pipe
from ..dsp import SeashellConfig, moving_average, process, refine_peak

ESTIMATORS = ("none", "jacobsen", "grandke", "log_parabolic")


def pure_tone_errors(n: int = 1024, offsets=None) -> dict:
    """Largest |error| [bins] of each estimator on Hann-windowed pure tones.

    Also reports ``jacobsen_on_psd``: eq. (3.20) fed power values (|X|^2) as if they were
    magnitudes, the mistake docs/reference.md section 1 warns about.
    """
    offsets = np.linspace(-0.49, 0.49, 99) if offsets is None else np.asarray(offsets)
    window = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
    worst = {name: 0.0 for name in ESTIMATORS + ("jacobsen_on_psd",)}
    centre = n // 8
    for delta in offsets:
        x = np.cos(2 * np.pi * (centre + delta) * np.arange(n) / n + 0.4)
        power = np.abs(np.fft.rfft(x * window)) ** 2
        left, mid, right = power[centre - 1:centre + 2]
        for name in ESTIMATORS:
            err = abs(refine_peak(left, mid, right, scale="power", estimator=name) - delta)
            worst[name] = max(worst[name], err)
        misuse = refine_peak(left ** 2, mid ** 2, right ** 2, scale="power", estimator="jacobsen")
        worst["jacobsen_on_psd"] = max(worst["jacobsen_on_psd"], abs(misuse - delta))
    return worst


def broad_peak_errors(widths=(2.0, 5.0, 10.0, 20.0), smoothing_width: int = 51,
                      n_bins: int = 513) -> dict:
    """Largest |error| [bins] on Lorentzian peaks of half-width ``widths`` [bins], smoothed."""
    worst = {name: 0.0 for name in ESTIMATORS}
    k = np.arange(n_bins, dtype=float)
    for gamma in widths:
        for delta in np.linspace(-0.49, 0.49, 25):
            centre = n_bins // 2 + delta
            power = 1.0 / (1.0 + ((k - centre) / gamma) ** 2) + 1e-3
            db = moving_average(10 * np.log10(power), smoothing_width)
            b = int(np.argmax(db))
            for name in ESTIMATORS:
                offset = refine_peak(db[b - 1], db[b], db[b + 1], scale="decibel", estimator=name)
                worst[name] = max(worst[name], abs(b + offset - centre))
    return worst


def pipeline_errors(seed: int = 0, distances=(1e-3, 2e-3, 3e-3, 5e-3), seconds: float = 2.0,
                    fs: float = 44100.0) -> dict:
    """Bias and standard deviation [Hz] of full-pipeline readings per estimator.

    The sensing channel is white noise through ``Pipe().transfer_function`` at each
    distance, the reference the noise itself; the truth is the maximum of |H(f)|.
    """
    rng = np.random.default_rng(seed)
    pipe = Pipe()
    n = int(seconds * fs)
    fine = np.linspace(5000.0, 15000.0, 100001)
    errors = {name: [] for name in ESTIMATORS}
    for h in distances:
        ambient = rng.standard_normal(n)
        f = np.fft.rfftfreq(n, 1 / fs)
        sensing = np.fft.irfft(np.fft.rfft(ambient) * pipe.transfer_function(f, h), n)
        sensing += 0.01 * rng.standard_normal(n)
        truth = fine[np.argmax(np.abs(pipe.transfer_function(fine, h)))]
        for name in ESTIMATORS:
            cfg = SeashellConfig(estimator=name, band=(5000.0, 15000.0))
            errors[name].append(process(sensing, ambient, cfg).frequency - truth)
    out = {}
    for name, errs in errors.items():
        e = np.concatenate(errs)
        out[name] = {"bias_hz": float(np.mean(e)), "std_hz": float(np.std(e, ddof=1)),
                     "rms_hz": float(np.sqrt(np.mean(e ** 2)))}
    return out


def best_estimator(broad: dict, pipeline: dict) -> str:
    """The estimator with the smallest sum of ranks on broad-peak error and pipeline RMS."""
    names = [n for n in ESTIMATORS if n != "none"]
    rank_broad = {n: r for r, n in enumerate(sorted(names, key=lambda n: broad[n]))}
    rank_pipe = {n: r for r, n in enumerate(sorted(names, key=lambda n: pipeline[n]["rms_hz"]))}
    return min(names, key=lambda n: (rank_broad[n] + rank_pipe[n], broad[n]))


def report(seed: int = 0) -> str:
    """The three measurements as a Markdown table."""
    tone, broad, pipe = pure_tone_errors(), broad_peak_errors(), pipeline_errors(seed)
    lines = ["| estimator | pure tone max err [bins] | broad peak max err [bins] | "
             "pipeline bias [Hz] | pipeline std [Hz] |", "|---|---|---|---|---|"]
    for name in ESTIMATORS:
        lines.append(f"| {name} | {tone[name]:.4f} | {broad[name]:.4f} | "
                     f"{pipe[name]['bias_hz']:+.1f} | {pipe[name]['std_hz']:.1f} |")
    lines.append(f"| jacobsen on PSD values | {tone['jacobsen_on_psd']:.4f} | | | |")
    lines.append("")
    lines.append(f"Best on the seashell's peaks: **{best_estimator(broad, pipe)}** "
                 f"(seed {seed}; one bin = 43.07 Hz at 44.1 kHz, NFFT 1024).")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="seed of the pipeline noise")
    args = parser.parse_args(argv)
    print(report(args.seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
