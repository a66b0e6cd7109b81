"""F19: the PR2's contact-reactive grasp execution (Hsiao et al. 2010), in the world and in the loop.

The scene: a 6 x 6 x 20 cm box on the table (top at 0.95 m), its near face at x = -0.03. The
hand approaches along +x and closes along y; its palm face is 23.5 mm behind the pad
centres, its fingertips' front 23.5 mm ahead, the fingers at |y| 45-78 mm (0.09 opening).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pretouch.framework import FrameworkParams, GraspOutcome, SimulatedRobot, run_framework
from pretouch.framework.round_footprint import RoundFootprint, round_side_grasps
from pretouch.grasping import PlannerParams
from pretouch.world import ReactiveParams, grasp, grasp_pose, parse_scene, reactive_grasp
from pretouch.world.gripper import GraspParams

from test_framework import SCENE, ScriptedRobot

STEP = GraspParams().approach_step  # 5 mm: the sweep's step


def _box_world(y: float = 0.0, height: float = 0.2):
    return parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.06, height], "position": [0.0, y]}]}).build_world()


def test_without_a_contact_it_is_the_planned_grasp():
    world = _box_world()
    wrist = grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0])  # the palm stays 8.5 mm off the face
    plain, r = grasp(world, wrist, 0), reactive_grasp(world, wrist, 0)
    assert plain.success and r.outcome == "success" and r.steps == [] and r.contacts == []
    assert r.result.width == pytest.approx(plain.width) and r.reason == plain.reason
    np.testing.assert_array_equal(r.closed_at, wrist)


def test_a_palm_contact_closes_where_the_hand_stopped():
    world = _box_world()
    # Pads 1.5 cm past the near face: the palm face would end 2.15 cm inside the box.
    wrist = grasp_pose([0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0])
    plain = grasp(world, wrist, 0)
    assert plain.outcome == "collision" and plain.collision_box == "palm", plain.reason
    # The sweep's poses stand 0, 5, 10, ... mm back: the palm face is at -0.0085 - back, and
    # overlaps the face (x > -0.03) from 20 mm back on, so the hand stops 25 mm back.
    assert plain.collision_distance == pytest.approx(0.020)
    r = reactive_grasp(world, wrist, 0)
    assert r.steps == ["palm contact"] and r.contacts == [("palm", 0)]
    expected = wrist.copy()
    expected[0, 3] -= 0.025
    np.testing.assert_allclose(r.closed_at, expected, atol=1e-12)
    assert r.outcome == "success" and r.result.width == pytest.approx(0.06, abs=1e-5), r.reason


def test_a_contact_within_the_goal_threshold_closes_there():
    world = _box_world()
    wrist = grasp_pose([-0.002, 0.0, 0.85], [1, 0, 0], [0, 1, 0])  # the palm face 4.5 mm into the box
    r = reactive_grasp(world, wrist, 0)
    assert r.steps == ["palm contact within 0.01 m of the grasp pose"], r.steps
    assert r.outcome == "success"
    assert wrist[0, 3] - r.closed_at[0, 3] == pytest.approx(STEP)


def test_a_fingertip_contact_side_steps_toward_that_finger_until_the_box_is_between_the_fingers():
    # The box at y = 0.04 spans y 0.01-0.07: the left finger (y 0.045-0.078) meets its face.
    world = _box_world(y=0.04)
    wrist = grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0])
    plain = grasp(world, wrist, 0)
    assert plain.outcome == "collision" and plain.collision_box == "left_finger", plain.reason
    r = reactive_grasp(world, wrist, 0)
    # One 15 mm step leaves the finger at y 0.060-0.093, still on the face; a second clears it.
    assert r.contacts == [("left_finger", 0), ("left_finger", 0)]
    assert r.steps[:2] == ["left_finger contact: back 0.03 m, 0.0150 m to the left"] * 2
    assert r.steps[-1] == "reached the grasp pose"
    np.testing.assert_allclose(r.closed_at[:3, 3], wrist[:3, 3] + [0.0, 0.03, 0.0], atol=1e-12)
    assert r.outcome == "success" and r.result.width == pytest.approx(0.06, abs=1e-5), r.reason
    # Without side steps the contact ends the execution: a collision, the object left in place.
    stop = reactive_grasp(world, wrist, 0, params=ReactiveParams(num_tries=0))
    assert stop.outcome == "collision" and stop.closed_at is None
    assert stop.steps == ["left_finger contact; out of tries after 0 side steps"]


def test_both_fingertips_touching_close_there():
    # 9.4 cm wide in a 9 cm opening: both fingertips meet its face at once.
    world = parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.094, 0.2], "position": [0.0, 0.0]}]}).build_world()
    wrist = grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0])
    r = reactive_grasp(world, wrist, 0)
    assert r.steps == ["both fingertips touching"] and r.contacts == [("left_finger", 0)], r.steps


def test_the_side_step_halves_after_contacts_on_both_fingers():
    # Box a (y 0.01-0.07) stops the left finger twice; after the second step left (the hand
    # at y 0.03, the right finger at y -0.048 to -0.015) a thin post b (y -0.025 to -0.018)
    # stops the right one: contacts on both sides, so the next step is half as long.
    world = parse_scene({"objects": [
        {"kind": "box", "name": "a", "size": [0.06, 0.06, 0.2], "position": [0.0, 0.04]},
        {"kind": "box", "name": "b", "size": [0.03, 0.007, 0.2], "position": [0.0, -0.0215]}]}).build_world()
    wrist = grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0])
    r = reactive_grasp(world, wrist, 0, params=ReactiveParams(num_tries=4))
    assert r.contacts[:3] == [("left_finger", 0), ("left_finger", 0), ("right_finger", 1)], r.steps
    assert r.steps[2] == "right_finger contact: back 0.03 m, 0.0075 m to the right", r.steps


def test_a_hand_touching_at_the_pregrasp_pose_is_refused():
    world = _box_world()
    # The pregrasp pose 10 cm back still has the palm in the box: nowhere to start from.
    wrist = grasp_pose([0.12, 0.0, 0.85], [1, 0, 0], [0, 1, 0])
    r = reactive_grasp(world, wrist, 0)
    assert r.outcome == "collision" and r.closed_at is None
    assert r.steps == ["palm touching at the pregrasp pose"], r.steps


@pytest.mark.parametrize("kwargs,name", [({"side_step": -0.01}, "side_step"), ({"back_step": np.nan}, "back_step"),
                                         ({"goal_threshold": 1.0}, "goal_threshold"), ({"num_tries": True}, "num_tries"),
                                         ({"num_tries": -1}, "num_tries"), ({"num_tries": 2.5}, "num_tries")])
def test_bad_reactive_parameters_are_named(kwargs, name):
    with pytest.raises(ValueError, match=name):
        reactive_grasp(_box_world(), np.eye(4), 0, params=ReactiveParams(**kwargs))


def test_bad_wrist_and_approach_length_are_named():
    world = _box_world()
    with pytest.raises(ValueError, match="wrist"):
        reactive_grasp(world, np.full((4, 4), np.nan), 0)
    with pytest.raises(ValueError, match="params"):
        reactive_grasp(world, grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0]), 0, params={"num_tries": 0})
    with pytest.raises(ValueError, match="pregrasp_distance"):
        reactive_grasp(world, grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0]), 0, pregrasp_distance=-0.1)


def test_a_palm_on_the_glass_press_handle_closes_on_the_beaker():
    # The press at (0.05, 0), yaw 180 deg: its handle points at -x, toward a hand approaching
    # along +x. The round side grasp from there puts the palm face 45 mm from the axis, inside
    # the handle (which reaches 57.5 mm): the planned approach meets it with the palm.
    scene = parse_scene({"objects": [{"kind": "glass_press", "name": "p", "position": [0.05, 0.0], "yaw": 180.0}]})
    world = scene.build_world()
    grasps = round_side_grasps(RoundFootprint((0.05, 0.0), 0.040, 0.0, 1.0), 0.75, 0.75 + 0.11, PlannerParams(),
                               yaw_step_deg=90.0)
    g = next(g for g in grasps if abs(g.wrist[0, 0] - 1) < 1e-9 and abs(g.wrist[2, 3] - 0.81) < 1e-9)
    plain = grasp(world, g.wrist, 0, opening=0.09)
    assert plain.outcome == "collision" and plain.collision_box == "palm", plain.reason
    # The palm face stands 45 mm + back before the axis: it first overlaps the handle 10 mm
    # back, so the hand stops 15 mm back, the palm face 60 mm out and the pads' front edge
    # 13 mm before the axis, on the beaker.
    r = reactive_grasp(world, g.wrist, 0, opening=0.09)
    assert r.steps == ["palm contact"] and r.contacts == [("palm", 0)]
    assert g.wrist[0, 3] - r.closed_at[0, 3] == pytest.approx(0.015)
    assert (r.result.part_left, r.result.part_right) == ("beaker", "beaker"), r.reason
    # Whether that holds is the friction cone's call: the 40-sided beaker's facets there
    # meet the pads 22.5 deg off the closing line, against glass's 21.8 deg.
    assert r.outcome == "slip" and "22.5 deg" in r.reason, r.reason
    # The simulated robot executes the same when asked to react.
    robot = SimulatedRobot(scene)
    plain = robot.execute(g)
    assert plain.outcome == "collision" and plain.steps == ()
    out = robot.execute(g, reactive=ReactiveParams(num_tries=0))
    assert out.outcome == "slip" and out.reason.startswith("palm contact"), out.reason
    assert out.steps == ("palm contact",)


class _Reactive(ScriptedRobot):
    """Records the reactive values it is asked to execute with."""

    def execute(self, grasp, reactive=None):
        self.executed.append(reactive)
        return GraspOutcome("success", "")


def test_the_loop_asks_for_the_reactive_execution_and_framework_plus_uses_it():
    p = FrameworkParams.preset("thesis", "framework_plus")
    assert p.reactive == ReactiveParams(num_tries=0)
    for condition in ("baseline", "map_no_probe", "framework"):
        assert FrameworkParams.preset("thesis", condition).reactive is None
    # framework_reactive is Algorithm 1 as the thesis runs it, on the PR2 code's reactive values.
    for name in ("thesis", "deployed"):
        r, f = FrameworkParams.preset(name, "framework_reactive"), FrameworkParams.preset(name, "framework")
        assert r.reactive == ReactiveParams() and f.reactive is None
        for name_ in ("probe", "cloud", "max_attempts", "round_side_grasps", "check_hand", "probe_all_unstable",
                      "probe_budget"):
            assert getattr(r, name_) == getattr(f, name_), name_
        assert repr(r.map) == repr(f.map) and r.stability.threshold == f.stability.threshold
    assert ReactiveParams() == ReactiveParams(side_step=0.015, back_step=0.03, num_tries=10, goal_threshold=0.01)
    robot = _Reactive(SCENE)
    trace = run_framework(robot, replace(FrameworkParams(), reactive=ReactiveParams(side_step=0.01)))
    assert trace.outcome == "success" and robot.executed == [ReactiveParams(side_step=0.01)]
    # The trace records the steps (none here: the scripted outcome has none to give).
    assert trace.events[-1]["kind"] == "execute" and trace.events[-1]["reactive_steps"] == []
    assert "reactive_steps" not in run_framework(ScriptedRobot(SCENE), FrameworkParams()).events[-1]
    # A robot whose execute takes only the grasp still runs the thesis's conditions.
    assert run_framework(ScriptedRobot(SCENE), FrameworkParams()).termination != "error"
    with pytest.raises(ValueError, match="reactive"):
        replace(FrameworkParams(), reactive="yes").validate()
    with pytest.raises(ValueError, match="num_tries"):
        replace(FrameworkParams(), reactive=ReactiveParams(num_tries=-2)).validate()
