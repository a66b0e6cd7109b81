"""The adaptive stimulus of thesis 3.4.3: a controller that sets the band-limited
stimulus's level to hold a target SNR while the ambient sound changes (quiet, then loud,
then quiet), with as little stimulus power as it can.

The loud phase is a running machine's hum (a motor's first harmonics, 120-960 Hz, at
90 dB SPL). It adds nothing in the 6-12 kHz band acoustically; it drives the MAX9814's
AGC, whose gain reduction pushes the cavity's peak toward the 8-bit ADC's quantization
floor, so the SNR falls unless the stimulus rises.

Controller: every reading, the stimulus gain in dB moves by ``k_i`` times the error
between the target and an exponentially smoothed SNR (an integral controller on a log
scale, so the loop gain is the same at every level), clamped to [off, max]. Because the
integral settles where SNR = target, it never holds more stimulus than needed; when the
ambient alone gives the target, the gain walks down to "off".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _checks
from .._core import sim as _sim
from ..dsp import SeashellEstimator
from ..sim import MachineBursts, SensorModel, render_ambient
from ..sim import calibrate_stimulus
from .common import band_limited_stimulus, ensure_dir, Progress, pyplot, room, savefig, write_csv, write_json


@dataclass
class AdaptiveStimulus:
    """Integral SNR controller for the stimulus gain.

    Parameters
    ----------
    target_snr_db : float
        SNR to hold [dB].
    k_i : float
        Gain change per reading per dB of SNR error [dB/dB].
    smoothing : float
        Weight of the newest SNR in the exponential average, in (0, 1].
    min_gain_db, max_gain_db : float
        Stimulus gain range [dB re the unit stimulus]; at min_gain_db the stimulus is off.
    """

    target_snr_db: float = 10.0
    k_i: float = 0.6
    smoothing: float = 0.3
    min_gain_db: float = -30.0
    max_gain_db: float = 20.0
    gain_db: float = -30.0
    _snr: float = math.nan

    def __post_init__(self):
        _checks.positive_float("k_i", self.k_i)
        if not 0 < self.smoothing <= 1:
            raise ValueError(f"smoothing must be in (0, 1], got {self.smoothing}")
        if not self.min_gain_db < self.max_gain_db:
            raise ValueError(f"max_gain_db must exceed min_gain_db, got {self.max_gain_db}")

    @property
    def gain(self) -> float:
        """Linear pressure gain now (0 when off)."""
        return 0.0 if self.gain_db <= self.min_gain_db else 10 ** (self.gain_db / 20)

    def update(self, snr_db: float) -> float:
        """Feeds one reading's SNR [dB]; returns the gain for the next block."""
        self._snr = snr_db if math.isnan(self._snr) else (
            self.smoothing * snr_db + (1 - self.smoothing) * self._snr)
        self.gain_db = float(np.clip(self.gain_db + self.k_i * (self.target_snr_db - self._snr),
                                     self.min_gain_db, self.max_gain_db))
        return self.gain


def run(output, phase_seconds: float = 10.0, target_snr_db: float = 10.0, distance: float = 5e-3,
        seed: int = 19, sensor: SensorModel | None = None, progress=None) -> dict:
    """Simulates quiet / loud / quiet with the controller in the loop and with two fixed
    stimuli for comparison; writes adaptive_stimulus.png, adaptive_stimulus.csv and
    adaptive.json."""
    progress = progress or Progress()
    out = ensure_dir(output)
    sensor = sensor or SensorModel()
    fs = sensor.sample_rate
    n_phase = int(phase_seconds * fs)
    n = 3 * n_phase
    loud = np.zeros(n)
    loud[n_phase:2 * n_phase] = 1.0
    ramp = int(0.5 * fs)  # the machine starts and stops over half a second
    loud[n_phase - ramp:n_phase] = np.linspace(0, 1, ramp)
    loud[2 * n_phase:2 * n_phase + ramp] = np.linspace(1, 0, ramp)
    machine = MachineBursts(level_db=90.0, harmonics=8, broadband=0.0, mean_on=1e6, mean_off=1e-6)
    base_s, base_r = render_ambient(room(), n, fs, seed)
    mach_s, mach_r = render_ambient([machine], n, fs, seed + 1)
    amb_s, amb_r = base_s + loud * mach_s, base_r + loud * mach_r
    stim, origin = band_limited_stimulus()
    # Unit stimulus = the one that gives 1 dB/Hz in the quiet room (3.4.3's measure).
    unit = calibrate_stimulus(room(), stim, 1.0, sensor, duration=5.0, seed=seed)
    st_s, st_r = render_ambient([unit], n, fs, seed + 2)
    N = 2048

    def episode(policy):
        chain = _sim.SignalChain(sensor._native(), _sim.derive_seed(seed, 5))
        est = SeashellEstimator()
        g, times, snrs, gains, freqs = policy(None), [], [], [], []
        for i in range(0, n - N + 1, N):
            sl = slice(i, i + N)
            s, r = chain.process(amb_s[sl] + g * st_s[sl], amb_r[sl] + g * st_r[sl], distance)
            rd = est.push(s, r)
            times.append((i + N) / fs)
            gains.append(g)
            snrs.append(float(rd.snr[0]))
            freqs.append(float(rd.frequency[0]))
            g = policy(snrs[-1])
        return np.array(times), np.array(snrs), np.array(gains), np.array(freqs)

    ctrl = AdaptiveStimulus(target_snr_db=target_snr_db)
    progress(f"Adaptive stimulus: {3 * phase_seconds:.0f} s quiet/loud/quiet, target SNR {target_snr_db} dB")
    t, snr_a, gain_a, f_a = episode(lambda snr: ctrl.gain if snr is None else ctrl.update(snr))
    # The fixed design to compare with: the stimulus that holds the target in the worst
    # phase, played all the time (the highest gain the controller settled at).
    loud_mask = (t > phase_seconds + 2) & (t < 2 * phase_seconds)
    quiet_mask = ((t > 3) & (t < phase_seconds)) | (t > 2 * phase_seconds + 3)
    g_loud = float(np.median(gain_a[loud_mask]))
    g_fixed = max(g_loud, float(np.median(gain_a[quiet_mask])))
    _, snr_f, gain_f, _ = episode(lambda snr: g_fixed)
    _, snr_0, _, _ = episode(lambda snr: 0.0)
    power = lambda g: float(np.mean(np.asarray(g) ** 2))
    result = {
        "target_snr_db": target_snr_db, "distance_mm": distance * 1e3, "stimulus": origin,
        "snr_quiet_no_stimulus_db": float(np.mean(snr_0[quiet_mask])),
        "snr_loud_no_stimulus_db": float(np.mean(snr_0[loud_mask])),
        "snr_adaptive_quiet_db": float(np.mean(snr_a[quiet_mask])),
        "snr_adaptive_loud_db": float(np.mean(snr_a[loud_mask])),
        "snr_fixed_quiet_db": float(np.mean(snr_f[quiet_mask])),
        "snr_fixed_loud_db": float(np.mean(snr_f[loud_mask])),
        "gain_adaptive_quiet": float(np.median(gain_a[quiet_mask])),
        "gain_adaptive_loud": g_loud,
        "gain_fixed": g_fixed,
        "stimulus_power_adaptive_vs_fixed": power(gain_a) / power(gain_f) if power(gain_f) > 0 else math.nan,
        "tracking_rms_error_db": float(np.sqrt(np.mean((snr_a[quiet_mask | loud_mask] - target_snr_db) ** 2))),
    }
    write_json(out / "adaptive.json", result)
    write_csv(out / "adaptive_stimulus.csv", ["time_s", "snr_adaptive_db", "gain_adaptive", "snr_fixed_db",
                                              "snr_no_stimulus_db", "reading_hz"],
              np.column_stack([t, snr_a, gain_a, snr_f, snr_0, f_a]).tolist())
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    a1.plot(t, snr_0, color="0.6", lw=0.7, label="no stimulus")
    a1.plot(t, snr_f, color="tab:orange", lw=0.7, label="fixed stimulus (worst-phase level)")
    a1.plot(t, snr_a, color="tab:blue", lw=0.9, label="adaptive")
    a1.axhline(target_snr_db, color="k", ls="--", lw=0.8, label="target")
    a1.set_ylabel("SNR [dB]")
    a1.legend(fontsize=7, loc="lower left")
    a2.plot(t, 20 * np.log10(np.maximum(gain_a, 1e-3)), label="adaptive stimulus gain")
    a2.plot(t, 20 * np.log10(np.maximum(gain_f, 1e-3)), color="tab:orange", label="fixed")
    a2.fill_between(t, -60, -60 + 20 * np.interp(t, np.arange(n) / fs, loud), color="0.85",
                    label="machine running")
    a2.set_ylim(-62, 25)
    a2.set_ylabel("gain [dB re 1 dB/Hz stimulus]")
    a2.set_xlabel("time [s]")
    a2.legend(fontsize=7, loc="upper left")
    fig.suptitle("Adaptive band-limited stimulus (thesis 3.4.3), quiet / loud / quiet", fontsize=10)
    fig.tight_layout()
    savefig(fig, out / "adaptive_stimulus.png", dpi=120)
    plt.close(fig)
    progress(f"Adaptive: SNR quiet {result['snr_adaptive_quiet_db']:.1f}, loud {result['snr_adaptive_loud_db']:.1f} dB; "
             f"power {result['stimulus_power_adaptive_vs_fixed']:.2f} of the fixed stimulus")
    return result
