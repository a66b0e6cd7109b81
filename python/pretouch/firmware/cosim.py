"""Run the firmware co-simulation and read what the host receives.

``python -m pretouch.firmware.cosim --board seashell --seconds 1`` prints the
timing report (the C++ executable does the simulation; 12.5 M PicoBlaze
instructions per simulated second are too many for Python).
"""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import numpy as np

_BOARDS = ("seashell", "optical")


def _executable() -> str:
    exe = os.environ.get("PRETOUCH_FW_COSIM") or shutil.which("pretouch_fw_cosim")
    if exe:
        return exe
    root = pathlib.Path(__file__).resolve().parents[3]
    for cand in (root / "build" / "dev" / "firmware" / "pretouch_fw_cosim",
                 root / "build" / "fw" / "pretouch_fw_cosim"):
        if cand.exists():
            return str(cand)
    raise FileNotFoundError("pretouch_fw_cosim not found: build firmware/ or set PRETOUCH_FW_COSIM")


def run_cosim(board: str = "seashell", seconds: float = 1.0, avr: str = "host",
              variant: str = "listing", seed: int = 1, out_dir: str | None = None) -> str:
    """Run the co-simulation and return its report.

    Parameters
    ----------
    board : {"seashell", "optical"}
    seconds : float
        Simulated time, s (0 < seconds <= 100).
    avr : {"host", "simavr"}
        AVR model: firmware compiled for the PC, or the chip's ELF under simavr.
    variant : {"listing", "corrected"}
        The thesis listing, or the labelled corrected seashell variant.
    seed : int
        Seed of the synthetic microphone noise (>= 0).
    out_dir : str, optional
        Where ``buffers.bin`` and ``channels.wav`` are written.

    Raises
    ------
    ValueError
        A parameter is out of range (the message names it).
    """
    if board not in _BOARDS:
        raise ValueError(f"board: expected one of {_BOARDS}, got {board!r}")
    if not (0 < float(seconds) <= 100):
        raise ValueError(f"seconds: expected 0 < seconds <= 100, got {seconds!r}")
    if avr not in ("host", "simavr"):
        raise ValueError(f"avr: expected 'host' or 'simavr', got {avr!r}")
    if variant not in ("listing", "corrected"):
        raise ValueError(f"variant: expected 'listing' or 'corrected', got {variant!r}")
    if int(seed) < 0:
        raise ValueError(f"seed: expected >= 0, got {seed!r}")
    cmd = [_executable(), "--board", board, "--seconds", str(seconds), "--avr", avr,
           "--variant", variant, "--seed", str(int(seed))]
    if out_dir is not None:
        cmd += ["--out", str(out_dir)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"pretouch_fw_cosim failed: {r.stderr.strip()}")
    return r.stdout


def read_buffers(path: str | os.PathLike, board: str = "seashell"):
    """Split ``buffers.bin`` into timestamps (us) and channels.

    Returns ``(timestamps_us, channels)``: channels has shape (n_samples, 2) for the
    seashell (reference, sensing) and (n_buffers, 4) for the optical board.
    """
    if board not in _BOARDS:
        raise ValueError(f"board: expected one of {_BOARDS}, got {board!r}")
    raw = np.fromfile(path, dtype=np.uint8)
    if raw.size % 512:
        raise ValueError(f"path: {raw.size} bytes is not a whole number of 512-byte buffers")
    bufs = raw.reshape(-1, 512)
    ts = bufs[:, :4].astype(np.uint32) @ np.array([1, 1 << 8, 1 << 16, 1 << 24], dtype=np.uint32)
    if board == "seashell":
        ch = bufs[:, 4:].reshape(-1, 2)
    else:
        ch = bufs[:, 4:8]
    return ts.astype(np.float64), ch.astype(np.float64)


def seashell_readings(path: str | os.PathLike, config=None):
    """Feed the seashell buffers the host received to the project's DSP.

    The per-channel sample rate is measured from the buffers' 1-us timestamps (254
    samples per buffer), so the listing's real rate is used, not the thesis's.

    Parameters
    ----------
    path : path of ``buffers.bin`` written by :func:`run_cosim` (seashell board).
    config : pretouch.dsp.SeashellConfig, optional
        Its sample_rate is replaced by the measured one; its band must fit under the
        measured Nyquist frequency (ValueError otherwise).

    Returns
    -------
    (sample_rate [Hz], pretouch.dsp.Readings)
    """
    from ..dsp import SeashellConfig, process

    ts, ch = read_buffers(path, "seashell")
    if ts.size < 2:
        raise ValueError(f"path: need at least 2 buffers to measure the rate, got {ts.size}")
    rate = 254.0 / (float(np.mean(np.diff(ts))) * 1e-6)
    config = (SeashellConfig() if config is None else config).replace(sample_rate=rate)
    return rate, process(ch[:, 1], ch[:, 0], config)


def main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m pretouch.firmware.cosim")
    ap.add_argument("--board", default="seashell", choices=_BOARDS)
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--avr", default="host", choices=("host", "simavr"))
    ap.add_argument("--variant", default="listing", choices=("listing", "corrected"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    out = a.out or tempfile.mkdtemp(prefix="pretouch_cosim_")
    sys.stdout.write(run_cosim(a.board, a.seconds, a.avr, a.variant, a.seed, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
