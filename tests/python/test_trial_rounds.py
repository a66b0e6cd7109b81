"""The per-round speed-ups of Algorithm 1 (docs/decisions.md S3, S4) give the same trials.

``fixtures/framework_traces*.json`` hold the traces of :func:`run_framework` (minus their
timings) recorded with the code before those changes (the whole map's probabilistic cloud
filtered in numpy, a planner search over every point at every pose); every trial must come
out identical, event for event and float for float.

Float for float is a property of one machine: the same code on another CPU can differ in
the last bit (runtime-dispatched SIMD kernels: Embree's, numpy's, glibc's libm), and a
probe's path then diverges. On this project's second machine 13 of the 18 trials differed
from the first machine's recording, for the code before the speed-ups as for the code
after them. So each file is one machine's recording of the code before the speed-ups; the
machine running the test must reproduce one of them in every trial (a quick case picks
which). On a machine that matches none the test fails and says so: record it there from
the code before the speed-ups (``git worktree add /tmp/rec e89a634``, copy this tree's
``cpp/src/sim`` and ``cpp/include/pretouch/sim`` in (the audio's draws of
docs/decisions.md S5 came after e89a634 and change every probe), build its
``pretouch._core`` there, put this file of commit 8aa2b76 in its ``tests/python`` and run
it with ``--record``, the worktree's package first on the path), then check that this
tree's traces equal that recording, and add it as a new ``framework_traces_N.json``. The
one recording now held is the second machine's, made that way after S5; the first
machine's (with the earlier Box-Muller draws) could no longer be reproduced by any code
and was removed.

The press of the recording is the library's earlier one-litre model (:func:`recorded_press`,
every part fixed); the test builds the scenes with it, so the comparison stays one of the
same code paths on the same input.
"""

from __future__ import annotations

import glob
import json
import os

import numpy as np
import pytest

from pretouch.experiments.ch5 import trial_scene
from pretouch.framework import FrameworkParams, SimulatedRobot, object_cloud, run_framework
from pretouch.mapping import MapParams, OccupancyMap
from pretouch.world import objects as world_objects

# One machine's recording each (module docstring).
FIXTURES = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "fixtures", "framework_traces*.json")))
# (object, preset, condition, seed): both objects, both presets, the framework (the bottle
# runs its 10-probe budget) and the two no-probe conditions of Table 5.1.
CASES = ([(kind, preset, "framework", seed) for preset, seeds in (("thesis", (0, 1, 2)), ("deployed", (0, 1)))
          for kind in ("coffee_press", "juice_bottle") for seed in seeds]
         + [(kind, "thesis", cond, seed) for cond in ("baseline", "map_no_probe")
            for kind in ("coffee_press", "juice_bottle") for seed in (0, 1)])


def recorded_press() -> world_objects.ObjectSpec:
    """The coffee press the fixture was recorded on: a 90 mm x 150 mm glass beaker on an
    opaque base, a steel lid, a plastic knob and handle, every part fixed."""
    from pretouch.world.objects import _w, material

    o = world_objects.ObjectSpec("coffee_press", mass=0.55)
    o.add("base", _w.make_cylinder(0.05, 0.015, 40), material("plastic"))
    o.add("beaker", _w.make_cylinder(0.045, 0.15, 40), material("glass"), (0, 0, 0.015))
    o.add("lid", _w.make_cylinder(0.048, 0.02, 40), material("steel"), (0, 0, 0.165))
    o.add("knob", _w.make_cylinder(0.008, 0.04, 16), material("plastic"), (0, 0, 0.185))
    o.add("handle", _w.make_box(0.015, 0.02, 0.11), material("plastic"), (0.0575, 0, 0.04))
    return o


@pytest.fixture(autouse=True)
def _the_recorded_press(monkeypatch):
    monkeypatch.setitem(world_objects.LIBRARY, "coffee_press", recorded_press)


def _trace(kind: str, preset: str, condition: str, seed: int) -> dict:
    robot = SimulatedRobot(trial_scene(kind, seed), seed=seed, seashell_mount="pad")
    params = FrameworkParams.preset(preset, condition)
    params.probe_pose = "straddle"  # F20's tip-mounted probes came after the recording
    # F15 (half a cell of planner margin on the map) and F16 (the pregrasp pose's reach)
    # came after the recording and change plans by design; off, the loop is the recorded
    # one, so the speed-ups stay checked against the code before them.
    params.cell_margin = False
    params.reach_pregrasp = False
    d = run_framework(robot, params).to_dict()
    d.pop("seconds")
    for e in d["events"]:  # what the pads touched came after the recording
        if e["kind"] == "execute":
            e.pop("held", None)
    return json.loads(json.dumps(d, allow_nan=False))  # tuples -> lists, as in the fixture


def _key(kind: str, preset: str, condition: str, seed: int) -> str:
    return f"{kind}/{preset}/{condition}/{seed}"


def _recordings() -> dict[str, dict]:
    out = {}
    for path in FIXTURES:
        with open(path) as f:
            out[os.path.basename(path)] = json.load(f)["traces"]
    return out


@pytest.fixture(scope="module")
def recorded():
    """The recording this machine reproduces: the one whose trace of a quick no-probe case
    equals this machine's (every other case must then equal it too)."""
    recordings = _recordings()
    probe_case = CASES[-7]  # coffee_press / thesis / baseline / 1: the two machines' differ
    with pytest.MonkeyPatch.context() as mp:  # module scope: set up before the autouse press
        mp.setitem(world_objects.LIBRARY, "coffee_press", recorded_press)
        got = _trace(*probe_case)
    for name, traces in recordings.items():
        if traces[_key(*probe_case)] == got:
            return traces
    pytest.fail(f"this machine's trace of {_key(*probe_case)} equals none of the recordings "
                f"{sorted(recordings)}: its floating point differs from theirs; record it from the code before "
                "the speed-ups (module docstring) to check the speed-ups here")


@pytest.mark.parametrize("kind,preset,condition,seed", CASES)
def test_trace_is_the_recorded_one(recorded, kind, preset, condition, seed):
    want = recorded[_key(kind, preset, condition, seed)]
    got = _trace(kind, preset, condition, seed)
    assert got["termination"] == want["termination"] and got["probes"] == want["probes"]
    assert len(got["events"]) == len(want["events"])
    for i, (a, b) in enumerate(zip(got["events"], want["events"])):
        assert a == b, f"event {i} ({b['kind']}) differs"
    assert got == want


def test_fixture_covers_many_rounds():
    # The comparison is only worth something if trials replan: the bottle probes.
    recordings = _recordings()
    assert len(recordings) >= 1
    for traces in recordings.values():
        assert {_key(*c) for c in CASES} == set(traces)
        assert max(t["rounds"] for t in traces.values()) >= 5
        assert {t["termination"] for t in traces.values()} >= {"probe_budget", "no_reachable_probe"}



# --- OccupancyMap.probabilistic_cloud_in_box: the whole cloud filtered, in its order -----

RES = 0.005


def _random_map(seed: int = 3):
    """Cells of random log-odds in a 6 cm cube, and one 2x2x2 block of equal cells that
    OctoMap prunes into one 1 cm leaf (the query must expand it like the whole cloud)."""
    rng = np.random.default_rng(seed)
    m = OccupancyMap(MapParams())
    for q in rng.uniform(-0.03, 0.03, size=(400, 3)):
        m.add_log_odds(q, float(rng.uniform(-2.0, 3.0)))
    for d in np.ndindex(2, 2, 2):
        m.add_log_odds(np.array([0.1, 0.1, 0.1]) + RES * (np.array(d) + 0.5), 2.0)
    return m


def _filtered(m, lo, hi, **kw):
    c = m.probabilistic_cloud(**kw)
    centers, p = np.asarray(c.centers).reshape(-1, 3), np.asarray(c.probability)
    keep = np.all((centers >= lo) & (centers <= hi), axis=1)
    return centers[keep], p[keep]


def test_box_query_is_the_filtered_whole_cloud():
    m = _random_map()
    whole = m.probabilistic_cloud()
    assert m.leaf_count < 400 + 8  # the 2x2x2 block is one leaf
    rng = np.random.default_rng(8)
    boxes = [(np.full(3, -np.inf), np.full(3, np.inf)), (np.array([0.095, 0.095, 0.095]), np.full(3, 0.2))]
    for _ in range(30):
        a, b = rng.uniform(-0.04, 0.04, size=(2, 3))
        boxes.append((np.minimum(a, b), np.maximum(a, b)))
    for lo, hi in boxes:
        for kw in ({}, {"threshold": 0.3, "inclusive": True}):
            got = m.probabilistic_cloud_in_box(lo, hi, **kw)
            want_c, want_p = _filtered(m, lo, hi, **kw)
            np.testing.assert_array_equal(np.asarray(got.centers).reshape(-1, 3), want_c)
            np.testing.assert_array_equal(got.probability, want_p)
    # The unbounded box is the whole cloud, cell for cell, in order.
    got = m.probabilistic_cloud_in_box([-np.inf] * 3, [np.inf] * 3)
    np.testing.assert_array_equal(got.centers, whole.centers)
    assert len(m.probabilistic_cloud_in_box([0.095] * 3, [0.2] * 3)) == 8  # the pruned leaf, expanded


def test_box_edges_are_closed_and_an_empty_box_is_empty():
    m = OccupancyMap(MapParams())
    m.add_log_odds([0.0025, 0.0125, -0.0075], 2.0)
    centre = np.asarray(m.probabilistic_cloud().centers)[0]  # as the map computes it (float leaf centres)
    assert len(m.probabilistic_cloud_in_box(centre, centre)) == 1  # lo = hi = the centre
    assert len(m.probabilistic_cloud_in_box(centre - 0.01, centre)) == 1  # on the hi face
    up = np.nextafter(centre, np.inf)
    assert len(m.probabilistic_cloud_in_box(up, centre + 0.01)) == 0  # just past the lo face
    assert len(m.probabilistic_cloud_in_box(centre + 0.001, centre + 0.002)) == 0  # no centre inside
    assert len(OccupancyMap(MapParams()).probabilistic_cloud_in_box([-1] * 3, [1] * 3)) == 0  # an empty map


@pytest.mark.parametrize("lo,hi", [([0, 0, 0.1], [1, 1, 0]), ([np.nan, 0, 0], [1, 1, 1]), ([0, 0, 0], [1, np.nan, 1])])
def test_bad_box_is_a_named_value_error(lo, hi):
    with pytest.raises(ValueError, match="box"):
        _random_map().probabilistic_cloud_in_box(lo, hi)


def test_bad_corner_shape_and_threshold_are_named():
    m = _random_map()
    with pytest.raises(ValueError, match="lo"):
        m.probabilistic_cloud_in_box([0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="threshold"):
        m.probabilistic_cloud_in_box([0, 0, 0], [1, 1, 1], threshold=1.0)


def test_object_cloud_of_a_map_is_object_cloud_of_its_whole_cloud():
    m = _random_map()
    footprint = np.array([[-0.02, -0.01, 0.0], [0.01, 0.02, 0.0]])
    z = np.asarray(m.probabilistic_cloud().centers)[:, 2]
    # The last: the z bound within an ulp of a layer of centres (strict > in both paths).
    for table_height in (-0.04, 0.0, float(np.median(z)) - 1.5 * RES):
        a = object_cloud(m, table_height, footprint, RES, 0.005)
        b = object_cloud(m.probabilistic_cloud(), table_height, footprint, RES, 0.005)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
        assert len(a[0])

