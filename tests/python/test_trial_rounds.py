"""The per-round speed-ups of Algorithm 1 (docs/decisions.md S3-S5) give the same trials.

``fixtures/framework_traces.json`` holds the traces of :func:`run_framework` (minus their
timings) recorded with the loop before those changes (the full-map probabilistic cloud
filtered in numpy, a new planner search and kd-tree every round); every trial must come
out identical, event for event and float for float. Regenerate only from a tree whose
answers are known good: ``python tests/python/test_trial_rounds.py --record``.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest

from pretouch.experiments.ch5 import trial_scene
from pretouch.framework import FrameworkParams, SimulatedRobot, run_framework

FIXTURE = os.path.join(os.path.dirname(__file__), "fixtures", "framework_traces.json")
# (object, preset, seed): both objects, both presets; the bottle runs its 10-probe budget.
CASES = [(kind, preset, seed) for preset, seeds in (("thesis", (0, 1, 2)), ("deployed", (0, 1)))
         for kind in ("coffee_press", "juice_bottle") for seed in seeds]


def _trace(kind: str, preset: str, seed: int) -> dict:
    robot = SimulatedRobot(trial_scene(kind, seed), seed=seed)
    d = run_framework(robot, FrameworkParams.preset(preset, "framework")).to_dict()
    d.pop("seconds")
    return json.loads(json.dumps(d, allow_nan=False))  # tuples -> lists, as in the fixture


def _key(kind: str, preset: str, seed: int) -> str:
    return f"{kind}/{preset}/{seed}"


@pytest.fixture(scope="module")
def recorded():
    with open(FIXTURE) as f:
        return json.load(f)["traces"]


@pytest.mark.parametrize("kind,preset,seed", CASES)
def test_trace_is_the_recorded_one(recorded, kind, preset, seed):
    want = recorded[_key(kind, preset, seed)]
    got = _trace(kind, preset, seed)
    assert got["termination"] == want["termination"] and got["probes"] == want["probes"]
    assert len(got["events"]) == len(want["events"])
    for i, (a, b) in enumerate(zip(got["events"], want["events"])):
        assert a == b, f"event {i} ({b['kind']}) differs"
    assert got == want


def test_fixture_covers_many_rounds(recorded):
    # The comparison is only worth something if trials replan: the bottle probes.
    assert max(t["rounds"] for t in recorded.values()) >= 5
    assert {t["termination"] for t in recorded.values()} >= {"probe_budget", "no_reachable_probe"}


if __name__ == "__main__" and sys.argv[1:] == ["--record"]:
    import subprocess

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    out = {"provenance": f"run_framework traces (seconds removed) recorded at commit {commit} by "
                         "python tests/python/test_trial_rounds.py --record",
           "traces": {_key(*c): _trace(*c) for c in CASES}}
    with open(FIXTURE, "w") as f:
        json.dump(out, f, indent=1, allow_nan=False)
        f.write("\n")
    print({k: (v["termination"], v["probes"], v["rounds"]) for k, v in out["traces"].items()})
