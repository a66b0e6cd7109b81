"""F17 (side grasps around a round footprint) and F18 (guarded attempts)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from pretouch.framework import FrameworkParams, GraspOutcome, run_framework
from pretouch.framework.round_footprint import RoundFootprint, fit_round_footprint, round_side_grasps
from pretouch.grasping import PlannerParams
from pretouch.world import Gripper, grasp, parse_scene

from test_framework import SCENE, ScriptedRobot


def _arc(centre, radius, degrees, n=300, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    t = np.radians(np.linspace(degrees[0], degrees[1], n))
    xy = np.column_stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)])
    xy += rng.normal(0.0, noise, xy.shape)
    return np.column_stack([xy, np.full(n, 0.76)])


def test_a_seen_arc_gives_the_whole_circle():
    # The front third of an 80 mm ring, with 1 mm of noise: the camera's view of a foot ring.
    fp = fit_round_footprint(_arc((0.10, -0.05), 0.040, (120, 240), noise=0.001))
    assert fp is not None
    assert math.hypot(fp.centre[0] - 0.10, fp.centre[1] + 0.05) < 0.002
    assert fp.radius == pytest.approx(0.040, abs=0.0015)
    assert fp.rms < 0.0015 and fp.inliers > 0.9
    # Exact points: the least-squares refinement recovers the circle to rounding.
    exact = fit_round_footprint(_arc((0.0, 0.2), 0.03, (0, 90)))
    assert exact.centre == pytest.approx((0.0, 0.2), abs=1e-9) and exact.radius == pytest.approx(0.03, abs=1e-9)


def test_outlines_that_are_not_round_are_refused():
    # Two faces of a box seen from a corner: 8 cm and 5 cm at right angles.
    a = np.column_stack([np.linspace(0, 0.08, 150), np.zeros(150), np.full(150, 0.76)])
    b = np.column_stack([np.zeros(150), np.linspace(0, 0.05, 150), np.full(150, 0.76)])
    assert fit_round_footprint(np.vstack([a, b])) is None
    # A scatter, and too few points.
    assert fit_round_footprint(np.random.default_rng(1).uniform(0, 0.1, (300, 3))) is None
    assert fit_round_footprint(_arc((0, 0), 0.04, (0, 90), n=9)) is None
    # A circle too large for a tabletop footprint (a table edge's curve).
    assert fit_round_footprint(_arc((0, 0), 0.5, (0, 20))) is None


@pytest.mark.parametrize("kwargs, name", [({"tolerance": 0.0}, "tolerance"), ({"min_inliers": 0.0}, "min_inliers"),
                                          ({"radius_range": (0.1, 0.05)}, "radius_range"),
                                          ({"iterations": 0}, "iterations")])
def test_bad_fit_parameters_are_named(kwargs, name):
    with pytest.raises(ValueError, match=name):
        fit_round_footprint(_arc((0, 0), 0.04, (0, 90)), **kwargs)
    with pytest.raises(ValueError, match="points"):
        fit_round_footprint(np.full((20, 3), np.nan))


def test_round_side_grasps_straddle_the_centre_with_the_palm_off_the_rim():
    fp = RoundFootprint((0.05, 0.0), 0.04, 0.001, 1.0)
    planner = PlannerParams()
    grasps = round_side_grasps(fp, 0.75, 0.75 + 0.12, planner, yaw_step_deg=30.0, palm_margin=0.005)
    # Heights: 0.04, 0.06, 0.08, 0.10 (the pads' top edge, 11.5 mm above, below 0.12).
    heights = sorted({round(g.wrist[2, 3] - 0.75, 6) for g in grasps})
    assert heights == pytest.approx([0.04, 0.06, 0.08, 0.10])
    assert len(grasps) == 4 * 12
    palm = dict((n, (np.asarray(b), np.asarray(h))) for n, b, h in Gripper().boxes(np.eye(4), 0.09))["palm"]
    palm_face = palm[0][0, 3] + palm[1][0]
    for g in grasps:
        w = g.wrist
        a, y = w[:3, 0], w[:3, 1]
        assert abs(a[2]) < 1e-12 and abs(y[2]) < 1e-12 and np.allclose(w[:3, :3].T @ w[:3, :3], np.eye(3))
        to_centre = np.array([0.05, 0.0, w[2, 3]]) - w[:3, 3]
        assert abs(to_centre @ y) < 1e-12                       # the pads' line passes the centre
        assert to_centre @ a - palm_face == pytest.approx(0.045)  # the palm 5 mm off the 40 mm rim
        assert np.allclose(g.pregrasp[:3, 3], w[:3, 3] - planner.pregrasp_distance * a)
        assert g.opening == planner.returned_opening and g.family == "round_side"


def test_round_side_grasps_refuse_a_bad_footprint_or_height():
    with pytest.raises(ValueError, match="footprint"):
        round_side_grasps(RoundFootprint((0.0, float("nan")), 0.04, 0.0, 1.0), 0.75, 0.87, PlannerParams())
    with pytest.raises(ValueError, match="top"):
        round_side_grasps(RoundFootprint((0.0, 0.0), 0.04, 0.0, 1.0), 0.75, float("inf"), PlannerParams())


def test_a_round_side_grasp_holds_the_glass_press_away_from_its_handle():
    # The press at (0.05, 0) with yaw 90 deg: its handle points at +y. A grasp from -x
    # closes along y... into the handle; one from -y (the handle behind) holds the beaker.
    world = parse_scene({"objects": [{"kind": "glass_press", "name": "p", "position": [0.05, 0.0],
                                      "yaw": 90.0}]}).build_world()
    fp = RoundFootprint((0.05, 0.0), 0.040, 0.0, 1.0)
    grasps = round_side_grasps(fp, 0.75, 0.75 + 0.11, PlannerParams(), yaw_step_deg=90.0)
    by_yaw = {round(math.degrees(math.atan2(g.wrist[1, 0], g.wrist[0, 0]))) % 360: g for g in grasps
              if abs(g.wrist[2, 3] - 0.75 - 0.06) < 1e-9}
    held = grasp(world, by_yaw[90].wrist, 0, opening=0.09)  # approaching along +y, from -y
    assert held.success and (held.part_left, held.part_right) == ("beaker", "beaker"), held.reason
    clipped = grasp(world, by_yaw[0].wrist, 0, opening=0.09)  # from -x: a finger meets the handle at +y
    assert clipped.outcome == "collision", clipped.reason


class _FirstCollides(ScriptedRobot):
    """Its first execution meets the object on the approach; later ones succeed."""

    def execute(self, grasp):
        self.executed.append(np.asarray(grasp.wrist))
        if len(self.executed) == 1:
            return GraspOutcome("collision", "left_finger hits object 0 'box' 0.02 m before the grasp pose")
        return GraspOutcome("success", "")


def test_guarded_attempts_try_the_next_grasp_after_a_collision():
    robot = _FirstCollides(SCENE)
    trace = run_framework(robot, replace(FrameworkParams(), max_attempts=3))
    assert trace.outcome == "success" and len(robot.executed) == 2
    kinds = [e["kind"] for e in trace.events]
    assert kinds[-2:] == ["attempt", "execute"]
    assert trace.events[-2]["outcome"] == "collision" and trace.events[-1]["attempts"] == 2
    assert not np.allclose(robot.executed[0], robot.executed[1])  # another grasp, not the same again
    # Algorithm 1's one execution: the collision is the outcome, and the event has no count.
    robot = _FirstCollides(SCENE)
    trace = run_framework(robot, FrameworkParams())
    assert trace.outcome == "collision" and len(robot.executed) == 1
    assert "attempts" not in trace.events[-1]


def test_framework_plus_and_its_parameters():
    p = FrameworkParams.preset("thesis", "framework_plus")
    assert p.round_side_grasps and p.max_attempts == 5 and p.probe
    assert not FrameworkParams().round_side_grasps and FrameworkParams().max_attempts == 1
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="max_attempts"):
            replace(FrameworkParams(), max_attempts=bad).validate()
    with pytest.raises(ValueError, match="round_side_grasps"):
        replace(FrameworkParams(), round_side_grasps="yes").validate()
