"""The record of one run of Algorithm 1: every plan, stability, probe, map update and timing.

A :class:`Trace` is a list of events (plain JSON values: numbers, strings, lists) with the
termination, the executed grasp's outcome and the time of each stage; :meth:`Trace.to_json`
/ :meth:`Trace.write_json` give it as a file, written atomically (:mod:`pretouch.runs`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from ..runs import atomic_write_json

__all__ = ["Trace"]


@dataclass
class Trace:
    """One trial of the loop.

    Attributes
    ----------
    termination : str
        Why the loop stopped (:data:`pretouch.framework.loop.TERMINATIONS`, or "error").
    detail : str
        Words about it ("" when nothing to add).
    outcome : str
        The executed grasp's outcome ("success", "slip", ...) or "not_executed".
    probes : int
        Pretouch probes executed.
    rounds : int
        Replanning rounds after the first plan.
    events : list of dict
        In order; each has ``kind`` ("segmentation", "map", "plan", "stability", "skip",
        "probe", "execute") and its fields.
    seconds : dict
        Wall time per stage [s] summed over rounds ("capture", "segment", "shadows", "map",
        "cloud", "plan", "stability", "probe", "map_update", "execute", "total").
    """

    termination: str = ""
    detail: str = ""
    outcome: str = "not_executed"
    probes: int = 0
    rounds: int = 0
    events: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.outcome == "success"

    def event(self, kind: str, **fields) -> None:
        self.events.append({"kind": kind, **fields})

    def probe(self, **fields) -> None:
        self.probes += 1
        self.event("probe", **fields)

    def add_time(self, stage: str, seconds: float) -> None:
        self.seconds[stage] = self.seconds.get(stage, 0.0) + float(seconds)

    def finish(self, termination: str, detail: str = "", outcome: str = "not_executed") -> None:
        self.termination, self.detail, self.outcome = termination, detail, outcome

    def to_dict(self) -> dict:
        return {"termination": self.termination, "detail": self.detail, "outcome": self.outcome,
                "probes": self.probes, "rounds": self.rounds, "seconds": dict(self.seconds),
                "events": list(self.events)}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=False)

    def write_json(self, path) -> None:
        """Writes the trace to ``path`` (temporary file, then rename)."""
        atomic_write_json(path, self.to_dict())
