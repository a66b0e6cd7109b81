"""F24: the guarded approach's touches, the robot's second standpoint and the loop that moves there.

The reactive scenes are test_reactive_grasp's: a 6 x 6 x 20 cm box, its near face at x = -0.03,
the hand approaching along +x from 10 cm back in 5 mm steps; the palm's front face is 23.5 mm
behind the pad centres, the fingertips' front 23.5 mm ahead of them, the fingers' centres at
y = +-61.5 mm (0.09 opening).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pretouch.experiments import ch5
from pretouch.framework import FrameworkParams, GraspOutcome, SimulatedRobot, run_framework
from pretouch.framework.loop import _NearSide
from pretouch.world import ReactiveParams, Scene, grasp_pose, reactive_grasp
from pretouch.world.reactive import Touch
from pretouch.world.scene import ObjectEntry

from test_framework import SCENE, ScriptedRobot
from test_reactive_grasp import _box_world


def test_a_fingertip_touch_is_where_the_leading_face_met_the_box():
    world = _box_world(y=0.04)  # y 0.01-0.07: the left finger's face meets it
    r = reactive_grasp(world, grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0]), 0,
                       params=ReactiveParams(num_tries=0))
    assert r.outcome == "collision" and len(r.touches) == len(r.contacts) == 1
    t = r.touches[0]
    # The pads' midpoint comes in from -0.115 in 5 mm steps; the finger's front (23.5 mm ahead)
    # first passes the face at x = -0.03 with the midpoint at -0.05, and the hand stops one
    # step before, 40 mm short of the goal.
    assert t.link == "left_finger" and t.part == "body"
    np.testing.assert_allclose(t.point, (-0.05 + 0.0235, 0.0615, 0.85), atol=1e-12)
    assert t.short == pytest.approx(0.04)


def test_a_palm_contact_short_of_the_goal_backs_away_without_closing():
    world = _box_world()
    wrist = grasp_pose([0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0])
    closes = reactive_grasp(world, wrist, 0)  # the PR2 code's rule: close where it stopped
    assert closes.steps == ["palm contact"] and closes.outcome == "success"
    r = reactive_grasp(world, wrist, 0, params=ReactiveParams(close_on_palm=False))
    assert r.outcome == "collision" and r.closed_at is None
    assert r.steps == ["palm contact; not closing short of the grasp pose"]
    # The palm's face overlaps the box from 20 mm back; the hand stops 25 mm back.
    (t,) = r.touches
    assert t.link == "palm" and t.short == pytest.approx(0.025)
    np.testing.assert_allclose(t.point, (0.015 - 0.020 - 0.0235, 0.0, 0.85), atol=1e-12)
    # Within the goal threshold a palm contact still closes: the hand is where it planned.
    near = reactive_grasp(world, grasp_pose([-0.002, 0.0, 0.85], [1, 0, 0], [0, 1, 0]), 0,
                          params=ReactiveParams(close_on_palm=False))
    assert near.outcome == "success" and near.steps == ["palm contact within 0.01 m of the grasp pose"]
    # With the goal threshold at 0 as well (framework_mobile before its last standpoint), no
    # contact short of the grasp pose closes: this one backs away 5 mm short.
    backs = reactive_grasp(world, grasp_pose([-0.002, 0.0, 0.85], [1, 0, 0], [0, 1, 0]), 0,
                           params=ReactiveParams(close_on_palm=False, goal_threshold=0.0))
    assert backs.outcome == "collision" and backs.closed_at is None and backs.touches[0].short == pytest.approx(0.005)
    with pytest.raises(ValueError, match="close_on_palm"):
        ReactiveParams(close_on_palm="no").validate()


def _two_objects() -> Scene:
    s = Scene()
    s.objects += [ObjectEntry(kind="juice_bottle", name="a", x=0.1, y=0.05, yaw_deg=30.0),
                  ObjectEntry(kind="box", name="b", x=-0.1, y=-0.1, yaw_deg=-10.0,
                              params={"size": [0.05, 0.05, 0.1]})]
    return s


def _turned(scene: Scene) -> Scene:
    """The scene as the robot at the far edge sees it: 180 deg about the table's centre (0, 0)."""
    s = Scene()
    s.objects += [replace(e, x=-e.x, y=-e.y, yaw_deg=e.yaw_deg + 180.0) for e in scene.objects]
    return s


def test_the_far_standpoint_sees_the_scene_turned_about_the_table_centre():
    scene = _two_objects()
    robot, turned = SimulatedRobot(scene, target=1, seed=4), SimulatedRobot(_turned(scene), target=1, seed=4)
    assert robot.standpoints == 2 and robot.standpoint == 0
    before = [robot.world.object_pose(i) for i in range(2)]
    np.testing.assert_array_equal(robot.move_base(1), np.diag([-1.0, -1.0, 1.0, 1.0]))  # the table centre: 0, 0
    assert robot.standpoint == 1
    for i in range(2):
        np.testing.assert_allclose(robot.world.object_pose(i), turned.world.object_pose(i), atol=1e-12)
    assert robot.target_point == pytest.approx(turned.target_point)
    assert robot.target_point == pytest.approx((0.1, 0.1))
    # The camera renders the moved world, not a cached one: the same frame as the turned scene's.
    np.testing.assert_array_equal(robot.capture().points, turned.capture().points)
    np.testing.assert_array_equal(robot.move_base(0), np.diag([-1.0, -1.0, 1.0, 1.0]))
    for i in range(2):
        np.testing.assert_array_equal(robot.world.object_pose(i), before[i])
    for bad in (2, -1, 1.0, True, "1"):
        with pytest.raises(ValueError, match="index"):
            robot.move_base(bad)
    with pytest.raises(ValueError, match="index"):
        SimulatedRobot(scene, standpoints=1).move_base(1)
    for bad in (0, 3, True, 2.0):
        with pytest.raises(ValueError, match="standpoints"):
            SimulatedRobot(scene, standpoints=bad)


def test_the_near_side_is_the_shoulders_side_of_the_centre():
    side = _NearSide(np.array([0.1, 0.0]), np.array([-0.6, -0.2]))

    def at(x, y):
        return Touch("palm", (x, y, 0.8), 0.02)
    assert side.first([at(0.12, 0.0), at(0.08, 0.01)]) == at(0.08, 0.01)  # the first one before the centre
    assert side.first([at(0.15, 0.0), at(0.1, 0.1)]) is None  # beyond it, or square to the line (-0.086)
    assert _NearSide(np.zeros(2), np.zeros(2)).first([at(0.0, -1.0)]) is None  # no line: no side


class _Mobile(ScriptedRobot):
    """A scripted robot with two standpoints: from the first every approach meets something at
    ``touch`` (x-y), from the second the grasp holds."""

    def __init__(self, points, touch):
        super().__init__(points)
        self.standpoints, self.standpoint, self.touch = 2, 0, touch
        self.moves, self.reactive = [], []

    def move_base(self, index):
        self.moves.append(index)
        self.standpoint = index
        return np.diag([-1.0, -1.0, 1.0, 1.0])  # turned about the origin

    def execute(self, grasp, reactive=None):
        self.executed.append(self.standpoint)
        self.reactive.append(reactive)
        if self.standpoint == 0:
            return GraspOutcome("collision", "a fingertip met something", touches=(
                Touch("left_finger", (*self.touch, 0.8), 0.03, ""),))
        return GraspOutcome("success", "")


def _mobile_params(**kw) -> FrameworkParams:
    # The loop's logic alone: no probe budget, so the first round executes (stable or stuck).
    return replace(FrameworkParams(), probe_budget=0, reactive=ReactiveParams(num_tries=0), max_attempts=3,
                   move_base=True, **kw)


def test_a_touch_on_the_robots_side_moves_the_base_and_the_loop_starts_again():
    robot = _Mobile(SCENE, touch=(-0.2, 0.0))  # between the box at x = 0.05 and the shoulder
    trace = run_framework(robot, _mobile_params())
    assert trace.termination in ("probe_budget", "stable_grasp") and trace.outcome == "success", trace.detail
    assert robot.moves == [1] and robot.executed == [0, 1]
    # Before the move no contact short of the grasp pose closes the hand; after it, the
    # PR2 code's rules are back.
    assert [(r.close_on_palm, r.goal_threshold) for r in robot.reactive] == [(False, 0.0), (True, 0.01)]
    kinds = [e["kind"] for e in trace.events]
    assert kinds.count("segmentation") == 2 and kinds.count("move_base") == 1
    move = next(e for e in trace.events if e["kind"] == "move_base")
    assert move["standpoint"] == 1 and move["touch"]["point"][:2] == [-0.2, 0.0]
    assert ch5.executions(trace) == 2 and ch5.base_moves(trace) == 1
    # An operator's pick follows the robot: the second pass looks for it in the new frame.
    picked = run_framework(_Mobile(SCENE, touch=(-0.2, 0.0)), _mobile_params(target_point=(0.05, 0.01)))
    assert [e["pick"] for e in picked.events if e["kind"] == "segmentation"] == [[0.05, 0.01], [-0.05, -0.01]]
    # A robot whose move_base does not say where it went ends the trial with a named error.
    lost = _Mobile(SCENE, touch=(-0.2, 0.0))
    lost.move_base = lambda index: None
    trace = run_framework(lost, _mobile_params())
    assert trace.termination == "error" and "move_base must return the (4, 4) transform" in trace.detail
    # A touch beyond the object is no reason to go round: the next grasp, as framework_plus.
    far = _Mobile(SCENE, touch=(0.3, 0.0))
    trace = run_framework(far, _mobile_params())
    assert far.moves == [] and far.executed == [0, 0, 0] and trace.outcome == "collision"
    assert ch5.executions(trace) == 3 and ch5.base_moves(trace) == 0
    # Without move_base, or on a robot without a second standpoint, it never moves.
    for robot, params in ((_Mobile(SCENE, (-0.2, 0.0)), replace(_mobile_params(), move_base=False)),
                          (ScriptedRobot(SCENE, outcome="collision"), _mobile_params())):
        trace = run_framework(robot, params)
        assert "move_base" not in [e["kind"] for e in trace.events]


def test_move_base_is_checked_before_anything_runs():
    with pytest.raises(ValueError, match="move_base needs reactive"):
        replace(FrameworkParams(), move_base=True).validate()
    with pytest.raises(ValueError, match="move_base must be a bool"):
        replace(FrameworkParams(), move_base="yes").validate()
    robot = _Mobile(SCENE, (0.0, 0.0))
    robot.standpoints = 0
    with pytest.raises(ValueError, match="robot.standpoints"):
        run_framework(robot, _mobile_params())
    p = FrameworkParams.preset("thesis", "framework_mobile")
    plus = FrameworkParams.preset("thesis", "framework_plus")
    assert p.move_base and not plus.move_base
    assert p.pad_cone == pytest.approx(16.699, abs=1e-3) and plus.pad_cone is None  # atan(0.3)
    for name in ("round_side_grasps", "max_attempts", "reactive", "probe_budget", "check_hand", "cloud"):
        assert getattr(p, name) == getattr(plus, name), name


def test_framework_mobile_on_one_standpoint_is_framework_plus():
    """Regression on one design trial (seed 1010; the handle 19 deg from the robot): the
    simulated robot's approach meets the handle in front of the press and drives round."""
    seed = 1010
    plus = run_framework(SimulatedRobot(ch5.trial_scene("glass_press", seed), seed=seed),
                         FrameworkParams.preset("thesis", "framework_plus"))
    # Without a second standpoint and the pad cone it is framework_plus, event for event.
    one = run_framework(SimulatedRobot(ch5.trial_scene("glass_press", seed), seed=seed, standpoints=1),
                        replace(FrameworkParams.preset("thesis", "framework_mobile"), pad_cone=None))
    assert one.events == plus.events
    robot = SimulatedRobot(ch5.trial_scene("glass_press", seed), seed=seed)
    mobile = run_framework(robot, FrameworkParams.preset("thesis", "framework_mobile"))
    move = next(e for e in mobile.events if e["kind"] == "move_base")
    assert robot.standpoint == 1 and move["touch"]["part"] == "handle"
    # The touch lay between the estimated centre and the shoulder.
    u = np.asarray(robot.reach["shoulder"][:2]) - move["centre"]
    assert float(np.dot(np.asarray(move["touch"]["point"][:2]) - move["centre"], u)) > 0
    assert mobile.termination in ("probe_budget", "stable_grasp", "no_reachable_probe")


def test_the_pads_meet_a_round_footprint_off_its_widest_line_by_asin_e_over_r():
    from pretouch.framework.round_footprint import RoundFootprint, pad_contact_angle
    from pretouch.world.gripper import FINGERTIP_X, GripperParams
    fp = RoundFootprint((0.1, 0.0), 0.04, 0.0, 1.0)
    gp = GripperParams()
    half = 0.5 * (gp.finger_x_max - gp.finger_x_min)  # the pads' half length along the approach (23.5 mm)

    def wrist(pads_x):  # a side grasp along +x, closing along y, the pads' centre at pads_x
        return grasp_pose([pads_x, 0.0, 0.85], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    assert pad_contact_angle(fp, wrist(0.1)) == 0.0  # the widest line under the pads' centre
    assert pad_contact_angle(fp, wrist(0.1 - half + 1e-6)) == 0.0  # still on the pads
    for e in (0.005, 0.01, 0.03):
        # The pads' front edge e short of the widest line, or their back edge e beyond it.
        assert pad_contact_angle(fp, wrist(0.1 - half - e)) == pytest.approx(np.arcsin(e / 0.04))
        assert pad_contact_angle(fp, wrist(0.1 + half + e)) == pytest.approx(np.arcsin(e / 0.04))
    assert pad_contact_angle(fp, wrist(0.1 - half - 0.05)) == pytest.approx(np.pi / 2)  # short of the cylinder
    overhead = grasp_pose([0.0, 0.0, 0.95], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0])
    assert pad_contact_angle(fp, overhead) == 0.0  # not judged
    w = wrist(0.1 - half - 0.01)
    assert w[0, 3] == pytest.approx(0.1 - half - 0.01 - FINGERTIP_X)
    with pytest.raises(ValueError, match="footprint"):
        pad_contact_angle((0.1, 0.0, 0.04), w)
    for bad in (np.eye(3), np.zeros((4, 4)), np.full((4, 4), np.nan)):
        with pytest.raises(ValueError, match="wrist"):
            pad_contact_angle(fp, bad)
    for bad, name in ((RoundFootprint((0.1, 0.0), 0.0, 0.0, 1.0), "footprint.radius"),
                      (RoundFootprint((0.1, 0.0), -0.04, 0.0, 1.0), "footprint.radius"),
                      (RoundFootprint((np.nan, 0.0), 0.04, 0.0, 1.0), "footprint.centre")):
        with pytest.raises(ValueError, match=name):
            pad_contact_angle(bad, w)
    with pytest.raises(ValueError, match="gripper"):
        pad_contact_angle(fp, w, gripper="pr2")


def test_the_fallback_order_puts_grasps_off_the_pad_cone_after_the_clear_ones_and_before_the_blocked():
    from types import SimpleNamespace

    from pretouch.framework import loop as loop_module
    gs = [SimpleNamespace(wrist=i) for i in range(5)]
    judge = SimpleNamespace(evaluate=lambda w: SimpleNamespace(left=SimpleNamespace(stability=1.0 - 0.1 * w),
                                                               right=SimpleNamespace(stability=1.0)))
    order = loop_module._fallback_order(gs, judge, FrameworkParams(), hand_ok=lambda g: g.wrist != 1,
                                        pads_ok=lambda g: g.wrist not in (0, 3))
    assert [g.wrist for g in order] == [2, 4, 0, 3, 1]
    # Without the cone test the order is F12's: the clear ones, then the blocked.
    assert [g.wrist for g in loop_module._fallback_order(gs, judge, FrameworkParams(),
                                                         hand_ok=lambda g: g.wrist != 1)] == [0, 2, 3, 4, 1]
    for bad in (0, -5, 91, True, "16.7"):
        with pytest.raises(ValueError, match="pad_cone"):
            replace(FrameworkParams(), pad_cone=bad).validate()


def test_table51_target_reads_the_thesis_counts_against_ours():
    """F24's reading of the target: Fisher's one-sided p that the thesis's rate is higher,
    against the hypergeometric closed form."""
    from math import comb
    summary = [{"object": "glass_press", "condition": "framework_mobile", "successes": 195, "trials": 200},
               {"object": "glass_press", "condition": "framework", "successes": 67, "trials": 200},
               {"object": "juice_bottle", "condition": "framework_mobile", "successes": 200, "trials": 200},
               {"object": "glass_press", "condition": "framework", "threshold": 0.9, "successes": 1, "trials": 20},
               {"object": "coffee_press", "condition": "framework", "successes": 0, "trials": 10}]
    rows = ch5.thesis_comparison(summary)
    assert [(r["object"], r["condition"]) for r in rows] == [("glass_press", "framework_mobile"),
                                                              ("glass_press", "framework"),
                                                              ("juice_bottle", "framework_mobile")]
    # 12/12 against 195/200: the chance that all 12 of the thesis's trials are among the
    # 207 successes of the 212, given the margins.
    assert rows[0]["p"] == pytest.approx(comb(207, 12) / comb(212, 12), rel=1e-9)
    assert rows[0]["p"] == pytest.approx(0.745, abs=1e-3)
    # 12/12 against 67/200: strong evidence that the thesis did better.
    assert rows[1]["p"] == pytest.approx(comb(79, 12) / comb(212, 12), rel=1e-9) and rows[1]["p"] < 1e-5
    # 9/10 against 200/200: none at all.
    assert rows[2]["p"] == pytest.approx(1.0)
    text = ch5.thesis_comparison_report(rows)
    assert "| glass_press | framework_mobile | 195/200 | 12/12 | 0.745 |" in text
