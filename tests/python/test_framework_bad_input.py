"""Hostile input to the chapter 5 API (the planner, stability, probe poses, the round
footprint, the simulated robot, Table 5.1's tasks): a ValueError that names the argument,
never a hang, another exception or a silent NaN. Each case below crashed, hung or returned
NaN before it was checked (a scratch fuzz of every public function with strings, None,
objects, NaN, inf, 1e300 and wrong shapes)."""

import math
import time
from types import SimpleNamespace

import numpy as np
import pytest

from pretouch import grasping
from pretouch.experiments import ch5
from pretouch.framework import SimulatedRobot, flipped_probe_wrist
from pretouch.framework.round_footprint import RoundFootprint, fit_round_footprint, round_side_grasps

CLOUD = np.random.default_rng(0).uniform(-0.04, 0.04, (300, 3)) + [0.5, 0.0, 0.8]
WRIST = np.eye(4)
WRIST[:3, 3] = [0.3, 0.0, 0.8]
CONTACT = SimpleNamespace(left=True, centroid=(0.5, 0.0, 0.8), direction=(1.0, 0.0, 0.0))
HOSTILE = ["abc", None, object(), [1, 2], float("nan"), np.full((4, 4), np.nan), np.zeros((2, 2))]


@pytest.mark.parametrize("cloud", [np.full((10, 3), 1e300), CLOUD + [2e4, 0, 0], CLOUD * [2000, 1, 1]])
def test_the_planner_refuses_clouds_it_could_not_sweep_instead_of_hanging(cloud):
    t = time.perf_counter()
    with pytest.raises(ValueError, match="^points must be"):
        grasping.plan_grasps(cloud, None)
    assert time.perf_counter() - t < 5.0  # at 1e300 the side sweep never ended before


@pytest.mark.parametrize("field", ["side_step", "palm_step", "depth_margin"])
def test_the_planner_refuses_steps_that_ask_for_billions_of_poses(field):
    bad = grasping.planner_params(**{field: 1e-9 if field != "depth_margin" else 1e9})
    with pytest.raises(ValueError, match="^points must be .*side_step"):
        grasping.plan_grasps(CLOUD, None, bad)


def test_stability_refuses_a_cloud_beyond_float32_instead_of_a_nan():
    with pytest.raises(ValueError, match="^points must be within"):
        grasping.ContactStability(np.full((10, 3), 1e300), np.ones(10))
    s = grasping.ContactStability(CLOUD, np.full(len(CLOUD), 0.8)).evaluate(WRIST)
    assert math.isfinite(s.left.stability) and math.isfinite(s.right.stability)


@pytest.mark.parametrize("value", HOSTILE)
def test_probe_poses_name_their_bad_arguments(value):
    with pytest.raises(ValueError, match="^wrist must"):
        grasping.straddle_probe(value, CONTACT, CONTACT)
    with pytest.raises(ValueError, match="^contact"):
        grasping.straddle_probe(WRIST, value, CONTACT)
    with pytest.raises(ValueError, match="^contact"):
        grasping.tip_probe(value)
    with pytest.raises(ValueError, match="^pipe_point must"):
        grasping.tip_pipe_wrist(value, (1.0, 0.0, 0.0), 0.08)
    with pytest.raises(ValueError, match="^approach must"):
        grasping.tip_pipe_wrist((0.5, 0.0, 0.8), value, 0.08)
    with pytest.raises(ValueError, match="^wrist must"):
        flipped_probe_wrist(value, (0.5, 0.0, 0.8))
    with pytest.raises(ValueError, match="^pad_centre must"):
        flipped_probe_wrist(WRIST, value)
    with pytest.raises(ValueError, match="^plan must"):
        grasping.features_array(value)


def test_a_zero_closing_axis_is_named_not_a_nan_pose():
    w = WRIST.copy()
    w[:3, 1] = 0.0
    with pytest.raises(ValueError, match="^wrist must have a non-zero"):
        flipped_probe_wrist(w, (0.5, 0.0, 0.8))
    with pytest.raises(ValueError, match="^wrist must have a non-zero"):
        grasping.straddle_probe(w, CONTACT, CONTACT)


@pytest.mark.parametrize("value", ["abc", None, object(), np.full((10, 3), np.nan), np.zeros((10, 4))])
def test_the_round_footprint_names_bad_points_seeds_and_heights(value):
    with pytest.raises(ValueError, match="^points must be"):
        fit_round_footprint(value)
    fp = RoundFootprint((0.5, 0.0), 0.04, 0.0, 1.0)
    with pytest.raises(ValueError, match="^table_height must be"):
        round_side_grasps(fp, value if not isinstance(value, np.ndarray) else float("nan"), 0.9,
                          grasping.PlannerParams())


@pytest.mark.parametrize("seed", ["abc", None, -1, 1.5, np.zeros(3)])
def test_the_round_footprint_seed_must_be_an_integer(seed):
    with pytest.raises(ValueError, match="^seed must be"):
        fit_round_footprint(CLOUD, seed=seed)


@pytest.mark.parametrize("value", ["abc", None, object(), [0], 0.5, True, 7])
def test_the_simulated_robot_names_a_bad_target(value):
    with pytest.raises(ValueError, match="^target must"):
        SimulatedRobot(ch5.trial_scene("juice_bottle", 0), target=value)


@pytest.mark.parametrize("value", ["scene.toml", None, object(), np.zeros(3)])
def test_the_simulated_robot_wants_a_scene_and_a_camera(value):
    with pytest.raises(ValueError, match="^scene must be"):
        SimulatedRobot(value)
    if value is not None:
        with pytest.raises(ValueError, match="^camera must be"):
            SimulatedRobot(ch5.trial_scene("juice_bottle", 0), camera=value)


@pytest.mark.parametrize("value", ["abc", None, object(), [3], 0, -2, 2.5, np.zeros(2)])
def test_table51_tasks_name_bad_trial_counts_and_seeds(value):
    with pytest.raises(ValueError, match="^trials must"):
        ch5.table51_tasks(value)
    if not (isinstance(value, int) and value == 0):  # seed 0 is the default
        with pytest.raises(ValueError, match="^seed must"):
            ch5.table51_tasks(2, seed=value)


@pytest.mark.parametrize("value", ["abc", None, object(), True])
def test_the_round_footprint_names_its_scalar_options(value):
    for name in ("tolerance", "min_inliers", "radius_range"):
        with pytest.raises(ValueError, match=f"^{name} must be"):
            fit_round_footprint(CLOUD, **{name: value})
    with pytest.raises(ValueError, match="^radius_range must be"):
        fit_round_footprint(CLOUD, radius_range=(value, 0.1))
    fp = RoundFootprint((0.5, 0.0), 0.04, 0.0, 1.0)
    for name in ("yaw_step_deg", "palm_margin"):
        with pytest.raises(ValueError, match=f"^{name} must be"):
            round_side_grasps(fp, 0.75, 0.9, grasping.PlannerParams(), **{name: value})


@pytest.mark.parametrize("value", ["ab", [np.nan, 0.0], (1.0, 2.0, 3.0), object()])
def test_a_bad_pick_is_named(value):
    from dataclasses import replace

    from pretouch.framework import FrameworkParams

    with pytest.raises(ValueError, match="^target_point must be None or a finite"):
        replace(FrameworkParams(), target_point=value).validate()
