"""Run the firmware co-simulation and read what the host receives.

``pretouch cosim --board seashell --seconds 1`` (or ``python -m
pretouch.firmware.cosim``) prints the timing report. The C++ executable
``pretouch_fw_cosim`` does the simulation (12.5 M PicoBlaze instructions per
simulated second are too many for Python); it is built with the firmware by
``make build`` in a clone, and a wheel does not carry it.
"""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np

from .. import _checks

#: Boards, AVR models and PicoBlaze program variants the co-simulator knows.
BOARDS = ("seashell", "optical")
AVR_MODELS = ("host", "simavr")
VARIANTS = ("listing", "corrected")


def _executable() -> str:
    exe = os.environ.get("PRETOUCH_FW_COSIM") or shutil.which("pretouch_fw_cosim")
    if exe:
        return exe
    root = pathlib.Path(__file__).resolve().parents[3]
    for cand in (root / "build" / "dev" / "firmware" / "pretouch_fw_cosim",
                 root / "build" / "fw" / "pretouch_fw_cosim"):
        if cand.exists():
            return str(cand)
    raise FileNotFoundError(
        "the firmware co-simulator pretouch_fw_cosim is not installed (a wheel carries no "
        "firmware build): run 'make build' in a clone of the pretouch repository, or set "
        "PRETOUCH_FW_COSIM to the executable's path")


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
        The thesis listing, or the labelled corrected seashell variant (seashell only).
    seed : int
        Seed of the synthetic microphone noise, in [0, 2**32 - 1].
    out_dir : str, optional
        Existing folder where ``buffers.bin`` and ``channels.wav`` are written; nothing
        is written when omitted.

    Raises
    ------
    ValueError
        A parameter is out of range or the combination does not exist (the message
        names it).
    FileNotFoundError
        The co-simulator is not built (see the module's docstring).
    """
    check_arguments(board, seconds, avr, variant, seed)
    cmd = [_executable(), "--board", board, "--seconds", str(seconds), "--avr", avr,
           "--variant", variant, "--seed", str(int(seed))]
    if out_dir is not None:
        cmd += ["--out", str(out_dir)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"pretouch_fw_cosim failed: {r.stderr.strip()}")
    return r.stdout


def check_arguments(board: str, seconds: float, avr: str, variant: str, seed: int) -> None:
    """Raises ValueError naming the first parameter of :func:`run_cosim` that is invalid."""
    if board not in BOARDS:
        raise ValueError(f"board: expected one of {BOARDS}, got {board!r}")
    if not (0 < float(seconds) <= 100):
        raise ValueError(f"seconds: expected 0 < seconds <= 100, got {seconds!r}")
    if avr not in AVR_MODELS:
        raise ValueError(f"avr: expected 'host' or 'simavr', got {avr!r}")
    if variant not in VARIANTS:
        raise ValueError(f"variant: expected 'listing' or 'corrected', got {variant!r}")
    if variant == "corrected" and board != "seashell":
        raise ValueError(f"variant: 'corrected' is not available for board {board!r}: only the "
                         "seashell board has a corrected program")
    _checks.seed("seed", seed, maximum=_checks.SEED_MAX_32)


def read_buffers(path: str | os.PathLike, board: str = "seashell"):
    """Split ``buffers.bin`` into timestamps (us) and channels.

    Returns ``(timestamps_us, channels)``: channels has shape (n_samples, 2) for the
    seashell (reference, sensing) and (n_buffers, 4) for the optical board.
    """
    if board not in BOARDS:
        raise ValueError(f"board: expected one of {BOARDS}, got {board!r}")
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
    """``python -m pretouch.firmware.cosim ARGS`` is ``pretouch cosim ARGS``."""
    from ..cli import main as cli_main

    return cli_main(["cosim", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
