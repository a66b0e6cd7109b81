"""One pretouch-assisted grasping trial: a pure function of (object, condition, W, seed)."""

import dataclasses

import numpy as np
import pytest

from pretouch.assisted import OBJECTS, run_trial, trial_scene
from pretouch.assisted.trial import NOMINAL_XY, POSITION_JITTER
from pretouch.errors import InputError


def _same(a, b):
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "time_per_probe":
            continue  # computing time, not an outcome
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            np.testing.assert_array_equal(x, y)
        elif isinstance(x, float) and np.isnan(x):
            assert np.isnan(y)
        else:
            assert x == y, f.name


@pytest.mark.parametrize("obj, condition", [("milk_box", "pretouch"), ("lego_brick", "camera")])
def test_same_seed_same_record(obj, condition):
    a = run_trial(obj, condition, weight=5, seed=3)
    b = run_trial(obj, condition, weight=5, seed=3)
    _same(a, b)
    assert a.outcome in ("success", "unreachable", "collision", "miss", "slip", "crushed", "no_cluster", "no_grasp")
    assert a.success == (a.outcome == "success")
    if condition == "pretouch":
        assert a.n_probes == sum(a.probe_outcomes.values()) > 0
        assert a.probe_points.shape == (a.n_points, 3)


def test_the_seed_moves_the_object_within_the_jitter():
    xs = []
    for seed in range(6):
        e = trial_scene("coke_bottle", seed).objects[0]
        assert abs(e.x - NOMINAL_XY[0]) <= POSITION_JITTER and abs(e.y - NOMINAL_XY[1]) <= POSITION_JITTER
        xs.append((e.x, e.y, e.yaw_deg))
    assert len(set(xs)) == 6
    assert trial_scene("coke_bottle", 4).objects[0].x == xs[4][0]


def test_the_lego_brick_has_a_blocker_in_front():
    s = trial_scene("lego_brick", 0)
    assert len(s.objects) == 2 and s.objects[1].x < s.objects[0].x  # nearer the camera (-x)


def test_bad_arguments_are_refused_by_name():
    with pytest.raises(InputError, match="object"):
        run_trial("teapot", "camera")
    with pytest.raises(InputError, match="condition"):
        run_trial(OBJECTS[0], "both")
    with pytest.raises(InputError, match="weight"):
        run_trial("milk_box", "camera", weight=0)
