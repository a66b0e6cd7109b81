"""``make demo``: the seashell sensor from physics to readings, in figures and numbers.

1. The closed-open pipe model: f0 and the obstacle end correction against distance for
   several radii (thesis Fig. 3.2) and lengths (Fig. 3.3).
2. The real band-limited stimulus of the thesis's experiments (the authors' recording,
   shipped as package data: :func:`pretouch.data.stimulus_path`) through the pipe's acoustic transfer function H(f, h) at 1-10 mm, plus microphone
   noise, read by the DSP pipeline: readings against distance (cf. Fig. 3.8) and the four
   spectra of one reading (cf. Fig. 3.7).
3. The peak-estimator study that chose the pipeline's default.

The signal chain here is idealized (the bare pipe, no amplifier, AGC or 8-bit ADC) so that
each reading can be checked against |H(f, h)|; the calibrated simulator with the whole
chain is :mod:`pretouch.sim`, and ``make reproduce`` runs thesis chapter 3 with it.
"""

from __future__ import annotations

import math
import pathlib
import sys
import time

import numpy as np

from .acoustics import Pipe
from .analysis import peak_bias
from .data import stimulus_path as packaged_stimulus_path
from .dsp import SeashellConfig, process
from .io import read_wav

DISTANCES_MM = np.arange(1, 11)
#: Seconds of the stimulus that ``quick=True`` reads (about 40 readings per distance).
QUICK_SECONDS = 2.0


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_pipe_model(out: pathlib.Path) -> dict:
    """Figs. 3.2 and 3.3: f0(h) and dL_obj(h) for several radii and lengths."""
    plt = _pyplot()
    h = np.linspace(0.2e-3, 10e-3, 300)
    facts = {}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for a in (1e-3, 2.5e-3, 5e-3):
        pipe = Pipe(length=5e-3, radius=a)
        axes[0].plot(h * 1e3, pipe.resonance_frequency(h), label=f"a = {a * 1e3:g} mm")
        axes[1].plot(h * 1e3, pipe.obstacle_end_correction(h) * 1e3, label=f"a = {a * 1e3:g} mm")
        f5, f_contact = pipe.resonance_frequency([5e-3, 0.5e-3])
        facts[f"a={a * 1e3:g}mm"] = (float(f5), float(f_contact))
    axes[0].set(xlabel="object distance h [mm]", ylabel="f0 [Hz]", title="f0, L = 5 mm (Fig. 3.2)")
    axes[1].set(xlabel="object distance h [mm]", ylabel="dL_obj [mm]", yscale="log",
                title="obstacle end correction (eq. 3.6)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig3_2_pipe_radius.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for length in (2.5e-3, 5e-3, 10e-3):
        pipe = Pipe(length=length, radius=2.5e-3)
        ax.plot(h * 1e3, pipe.resonance_frequency(h), label=f"L = {length * 1e3:g} mm")
    ax.set(xlabel="object distance h [mm]", ylabel="f0 [Hz]", title="f0, a = 2.5 mm (Fig. 3.3)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig3_3_pipe_length.png", dpi=120)
    plt.close(fig)
    return facts


def cavity_recording(stimulus: np.ndarray, fs: float, pipe: Pipe, distance: float,
                     rng: np.random.Generator, noise_rms: float) -> tuple[np.ndarray, np.ndarray]:
    """(sensing, reference): the stimulus through H(f, h), and unfiltered; both noisy.

    Linear (zero-padded) FFT filtering, so the end of the recording does not wrap.
    """
    n = stimulus.size
    m = 2 ** math.ceil(math.log2(2 * n))
    f = np.fft.rfftfreq(m, 1.0 / fs)
    sensing = np.fft.irfft(np.fft.rfft(stimulus, m) * pipe.transfer_function(f, distance), m)[:n]
    return (sensing + noise_rms * rng.standard_normal(n),
            stimulus + noise_rms * rng.standard_normal(n))


def _stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def run(output: str | pathlib.Path = "out/demo", stimulus_path=None, seed: int = 0,
        log=_stderr, quick: bool = False) -> pathlib.Path:
    """Writes the demo's figures and summary into ``output``; returns the folder.

    Parameters
    ----------
    output : path
        Folder for the PNG figures, readings.csv and summary.md (created).
    stimulus_path : path, optional
        A WAV stimulus (mono or the first channel used); the thesis's band-limited
        white noise by default.
    seed : int
        Seed of the microphone noise.
    log : callable
        Receives one progress line per step (standard error by default).
    quick : bool
        Read only the first :data:`QUICK_SECONDS` seconds of the stimulus (about 40
        readings per distance instead of 215): the same figures and tables in a fraction
        of the time, for tests and CI.

    Raises
    ------
    FileNotFoundError
        ``stimulus_path`` does not exist (or the packaged stimulus is missing).
    """
    t_start = time.perf_counter()
    out = pathlib.Path(output)
    out.mkdir(parents=True, exist_ok=True)
    stimulus_path = pathlib.Path(stimulus_path) if stimulus_path else packaged_stimulus_path()
    if not stimulus_path.is_file():
        raise FileNotFoundError(f"stimulus_path: no such WAV file: {str(stimulus_path)!r}")

    log("[1/3] pipe model: Figs. 3.2 and 3.3")
    model_facts = plot_pipe_model(out)

    log(f"[2/3] readings from {stimulus_path.name} through the cavity at 1-10 mm")
    fs, data = read_wav(stimulus_path)
    if quick:
        data = data[:int(QUICK_SECONDS * fs)]
    stimulus = data[:, 0]
    pipe = Pipe()
    config = SeashellConfig(sample_rate=float(fs), band=(6000.0, 14000.0))
    rng = np.random.default_rng(seed)
    noise_rms = 0.02 * float(np.std(stimulus))  # microphone self-noise, 34 dB under the stimulus
    fine = np.linspace(5000.0, 15000.0, 20001)
    rows, readings_by_distance, example = [], [], None
    for h_mm in DISTANCES_MM:
        h = h_mm * 1e-3
        sensing, reference = cavity_recording(stimulus, fs, pipe, h, rng, noise_rms)
        r = process(sensing, reference, config, return_spectra=(h_mm == 3))
        if h_mm == 3:
            example = r
        readings_by_distance.append(r.frequency)
        peak = float(fine[np.argmax(np.abs(pipe.transfer_function(fine, h)))])
        q1, med, q3 = np.percentile(r.frequency, [25, 50, 75])
        rows.append((int(h_mm), float(pipe.resonance_frequency(h)), peak, med, q3 - q1,
                     float(np.median(r.snr)), len(r)))
        log(f"      h = {h_mm:2d} mm: {len(r)} readings, median {med:8.1f} Hz "
            f"(|H| peak {peak:8.1f} Hz), SNR {np.median(r.snr):5.1f} dB")

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.boxplot(readings_by_distance, positions=DISTANCES_MM, widths=0.5, showfliers=True)
    hh = np.linspace(0.8, 10.2, 200)
    ax.plot(hh, pipe.resonance_frequency(hh * 1e-3), "g--", label="model f0 = c / 4 L_eff")
    ax.plot(DISTANCES_MM, [row[2] for row in rows], "rx", label="max of |H(f, h)|")
    ax.set(xlabel="object distance [mm]", ylabel="reading [Hz]",
           title=f"{len(readings_by_distance[0])} readings per distance (cf. Fig. 3.8)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "readings_vs_distance.png", dpi=120)
    plt.close(fig)

    sp = example.spectra
    f = sp["frequencies"] / 1000.0
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    panels = [("(a) reference PSD [dB/Hz]", 10 * np.log10(sp["reference_psd"][0])),
              ("(b) sensing PSD [dB/Hz]", 10 * np.log10(sp["sensing_psd"][0])),
              ("(c) after subtraction [dB]", sp["subtracted"][0]),
              ("(d) after smoothing [dB]", sp["smoothed"][0])]
    for ax, (title, y) in zip(axes.ravel(), panels):
        ax.plot(f, y, lw=0.8)
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[1, 1].axvline(example.frequency[0] / 1000, color="r", ls="--",
                       label=f"f0 = {example.frequency[0]:.0f} Hz")
    axes[1, 1].legend()
    for ax in axes[1]:
        ax.set_xlabel("frequency [kHz]")
    fig.suptitle("The four stages of one reading at 3 mm (cf. Fig. 3.7)")
    fig.tight_layout()
    fig.savefig(out / "fig3_7_spectra.png", dpi=120)
    plt.close(fig)

    with open(out / "readings.csv", "w") as csv:
        csv.write("distance_mm,reading_hz\n")
        for h_mm, freqs in zip(DISTANCES_MM, readings_by_distance):
            csv.writelines(f"{h_mm},{v:.3f}\n" for v in freqs)

    log("[3/3] peak estimators: pure tones, broad peaks, full pipeline")
    bias_table = peak_bias.report(seed)

    lines = [
        "# pretouch demo: the seashell sensor",
        "",
        f"Stimulus: `{stimulus_path.name}` ({data.shape[0] / fs:.1f} s at {fs} Hz). Pipe: L = 5 mm, "
        "a = 2.5 mm, unflanged, wall 1.5 mm, a large flat object. Microphone noise 34 dB "
        f"under the stimulus (seed {seed})." + (" Quick setting: the stimulus's first "
                                                f"{QUICK_SECONDS:g} s only." if quick else ""),
        "",
        "## Pipe model against the thesis (Fig. 3.2, L = 5 mm)",
        "",
        "| radius | f0 at 5 mm (thesis) | f0 at 0.5 mm (thesis) |",
        "|---|---|---|",
        f"| 5 mm | {model_facts['a=5mm'][0]:.0f} Hz (~8,500) | {model_facts['a=5mm'][1]:.0f} Hz (~5,000) |",
        f"| 1 mm | {model_facts['a=1mm'][0]:.0f} Hz (~14,500) | {model_facts['a=1mm'][1]:.0f} Hz (~13,500) |",
        "",
        "## Readings against distance",
        "",
        "| h [mm] | model f0 [Hz] | max of abs H [Hz] | median reading [Hz] | IQR [Hz] | median SNR [dB] | readings |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [f"| {r[0]} | {r[1]:.0f} | {r[2]:.0f} | {r[3]:.0f} | {r[4]:.0f} | {r[5]:.1f} | {r[6]} |" for r in rows]
    lines += ["", "## Peak estimators (why log_parabolic is the default)", "", bias_table, "",
              "Figures: `fig3_2_pipe_radius.png`, `fig3_3_pipe_length.png`, "
              "`readings_vs_distance.png`, `fig3_7_spectra.png`; data: `readings.csv`.",
              "", f"Ran in {time.perf_counter() - t_start:.1f} s."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    log(f"wrote {out.resolve()}: summary.md, readings.csv and 4 figures")
    return out
