"""Timestamped progress lines for long commands (``reproduce``, ``demo``, ...)."""

from __future__ import annotations

import sys
import time


class Progress:
    """Prints timestamped progress lines to stderr (or calls ``sink``).

    Parameters
    ----------
    sink : callable, optional
        Receives each line instead of stderr.
    quiet : bool
        Drop every line.
    """

    def __init__(self, sink=None, quiet: bool = False):
        self.t0 = time.perf_counter()
        self.sink = sink
        self.quiet = quiet

    def __call__(self, message: str) -> None:
        if self.quiet:
            return
        line = f"[{time.perf_counter() - self.t0:7.1f} s] {message}"
        if self.sink:
            self.sink(line)
        else:
            print(line, file=sys.stderr, flush=True)
