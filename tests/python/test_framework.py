"""Algorithm 1's loop: every way it ends, against a scripted robot and the simulated one."""

import json
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from pretouch import grasping
from pretouch.framework import (TERMINATIONS, DepthCapture, FrameworkParams, GraspOutcome, ProbeResult, Robot,
                                SimulatedRobot, flipped_probe_wrist, run_framework)
from pretouch.framework import loop as loop_module
from pretouch.mapping.probe import ProbeReadings

ORIGIN = np.array([-0.75, 0.0, 1.45])


def table_points(spacing=0.004):
    g = np.arange(-0.3, 0.3 + 1e-9, spacing)
    x, y = np.meshgrid(g, g)
    return np.column_stack([x.ravel(), y.ravel(), np.full(x.size, 0.75)])


def box_points(spacing=0.003):
    """The faces of a 6 x 6 x 15 cm box at (0.05, 0) that the camera at ORIGIN sees."""
    ys = np.arange(-0.03, 0.03 + 1e-9, spacing)
    zs = np.arange(0.75 + spacing, 0.90 + 1e-9, spacing)
    y, z = np.meshgrid(ys, zs)
    front = np.column_stack([np.full(y.size, 0.02), y.ravel(), z.ravel()])
    xs = np.arange(0.02, 0.08 + 1e-9, spacing)
    x, y = np.meshgrid(xs, ys)
    top = np.column_stack([x.ravel(), y.ravel(), np.full(x.size, 0.90)])
    return np.vstack([front, top])


def without_box_footprint(table):
    inside = (np.abs(table[:, 0] - 0.05) < 0.03) & (np.abs(table[:, 1]) < 0.03)
    return table[~inside]


class ScriptedRobot:
    """A robot whose frame, probes and grasps are scripted: the loop's logic alone."""

    def __init__(self, points, detect=False, outcome="success"):
        self.points = points
        self.detect = detect
        self.outcome = outcome
        self.reach = {"shoulder": (-0.6, -0.188, 0.95)}
        self.probes, self.executed = [], []

    def capture(self):
        return DepthCapture(self.points, ORIGIN.copy())

    def probe(self, wrist, direction, left, opening, max_distance=None):
        self.probes.append((bool(left), opening))
        n = 20
        start = np.asarray(wrist)[:3, 3]
        axis = np.asarray(direction, float)
        origins = start + np.outer(np.linspace(0, 0.05, n), axis)
        detected = np.zeros(n, bool)
        dist = np.full(n, np.inf)
        if self.detect:
            detected[-1], dist[-1] = True, 0.002
        r = ProbeReadings(origins, np.tile(axis, (n, 1)), detected, dist, np.arange(n) / 21.5, np.full(n, 9000.0))
        return ProbeResult(r, "seashell" if self.detect else "distance", 0.05)

    def execute(self, grasp):
        self.executed.append(np.asarray(grasp.wrist))
        return GraspOutcome(self.outcome, "")


SCENE = np.vstack([without_box_footprint(table_points()), box_points()])


def test_scripted_and_simulated_robots_offer_the_three_calls():
    assert isinstance(ScriptedRobot(SCENE), Robot)
    from pretouch.world import load_scene

    robot = SimulatedRobot(load_scene("scenes/coffee_press.toml"), seed=3)
    assert isinstance(robot, Robot)
    a = robot.capture()
    b = SimulatedRobot(load_scene("scenes/coffee_press.toml"), seed=3).capture()
    assert a.points.shape == (480, 640, 3) and np.allclose(a.origin, (-0.75, 0, 1.45))
    np.testing.assert_array_equal(a.points, b.points)  # same seed, same frame


def test_low_threshold_executes_the_first_plan_without_probing():
    robot = ScriptedRobot(SCENE)
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.5))
    trace = run_framework(robot, params)
    assert (trace.termination, trace.outcome, trace.probes) == ("stable_grasp", "success", 0)
    assert len(robot.executed) == 1 and robot.probes == []
    kinds = [e["kind"] for e in trace.events]
    assert kinds[:3] == ["segmentation", "map", "plan"] and kinds[-1] == "execute"
    s = next(e for e in trace.events if e["kind"] == "stability")
    assert s["s_l"] >= 0.5 and s["s_r"] >= 0.5


def test_a_probe_that_never_detects_ends_at_the_budget():
    robot = ScriptedRobot(SCENE, detect=False)
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.99), probe_budget=3)
    trace = run_framework(robot, params)
    assert trace.termination == "probe_budget" and trace.probes == 3 == len(robot.probes)
    probes = [e for e in trace.events if e["kind"] == "probe"]
    assert all(not p["detected"] and p["stop_reason"] == "distance" and p["miss_updates"] > 0 for p in probes)
    assert trace.outcome == "success" and len(robot.executed) == 1  # execute_when_stuck
    params.execute_when_stuck = False
    trace = run_framework(ScriptedRobot(SCENE), params)
    assert trace.termination == "probe_budget" and trace.outcome == "not_executed"


def test_thesis_probes_both_unstable_fingers_deployed_one():
    # The pad pipe's straddle probes (F9), both reachable in this scene; the tip probe of
    # the far contact points the hand away from the robot (test_tip_probe.py).
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.99), probe_budget=2,
                             probe_pose="straddle")
    robot = ScriptedRobot(SCENE)
    run_framework(robot, params)
    assert sorted(left for left, _ in robot.probes) == [False, True]  # one round, both fingers
    params.probe_all_unstable = False
    robot = ScriptedRobot(SCENE)
    trace = run_framework(robot, params)
    assert len(robot.probes) == 2 and trace.rounds == 2  # one probe per round


def test_detections_raise_the_contact_stability():
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.99), probe_budget=1,
                             probe_all_unstable=False)
    before = run_framework(ScriptedRobot(SCENE, detect=True), params)
    hits = [e for e in before.events if e["kind"] == "probe"][0]
    assert hits["detected"] and hits["hit_updates"] > 0


def test_nothing_on_the_table_and_no_table():
    trace = run_framework(ScriptedRobot(table_points()))
    assert trace.termination == "no_object" and trace.outcome == "not_executed"
    rng = np.random.default_rng(0)
    blob = rng.normal((0.0, 0.0, 1.0), 0.02, (2000, 3))
    trace = run_framework(ScriptedRobot(blob))
    assert trace.termination in ("no_table", "no_object")


def test_out_of_reach_no_candidate_and_no_reachable_probe(monkeypatch):
    robot = ScriptedRobot(SCENE)
    robot.reach = {"shoulder": (-3.0, 0.0, 0.95)}
    assert run_framework(robot).termination == "no_reachable_grasp"

    monkeypatch.setattr(loop_module, "_probe_pose", lambda *a: None)
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.99))
    trace = run_framework(ScriptedRobot(SCENE), params)
    assert trace.termination == "no_reachable_probe" and trace.probes == 0
    assert any(e["kind"] == "skip" for e in trace.events)
    monkeypatch.undo()

    monkeypatch.setattr(loop_module.grasping, "plan_grasps", lambda *a, **k: SimpleNamespace(grasps=[]))
    assert run_framework(ScriptedRobot(SCENE)).termination == "no_candidate"


def test_an_exception_in_the_pipeline_is_a_named_outcome():
    class Broken(ScriptedRobot):
        def capture(self):
            raise RuntimeError("camera unplugged")

    trace = run_framework(Broken(SCENE))
    assert trace.termination == "error" and "camera unplugged" in trace.detail


def test_bad_parameters_raise_by_name():
    with pytest.raises(ValueError, match="probe_budget"):
        run_framework(ScriptedRobot(SCENE), FrameworkParams(probe_budget=-1))
    with pytest.raises(ValueError, match="cloud"):
        FrameworkParams(cloud="lidar").validate()
    with pytest.raises(ValueError, match="condition"):
        FrameworkParams.preset("thesis", "teleop")
    with pytest.raises(ValueError, match="name"):
        FrameworkParams.preset("draft")


@pytest.mark.parametrize("field", ["map", "planner", "stability", "segmentation", "shadows", "object_margin",
                                   "merge_radius"])
@pytest.mark.parametrize("value", ["x", None, [1, 2], float("nan"), -1, True])
def test_a_wrong_type_or_value_in_a_field_is_a_value_error_naming_it(field, value):
    """Hostile values (a string, None, a list, NaN, a negative number, a bool) in the
    nested parameter sets and the two lengths: before, an AttributeError, a TypeError or
    numpy's "truth value of an array is ambiguous", or, for the segmentation and shadow
    parameters, a TypeError inside the trial."""
    with pytest.raises(ValueError, match=f"^{field} must be"):
        replace(FrameworkParams(), **{field: value}).validate()
    with pytest.raises(ValueError, match=f"^{field} must be"):
        run_framework(ScriptedRobot(SCENE), replace(FrameworkParams(), **{field: value}))


def test_presets_hold_the_text_and_deployed_values():
    t, d = FrameworkParams.preset("thesis"), FrameworkParams.preset("deployed")
    assert (t.stability.k, t.stability.threshold, t.probe_all_unstable) == (40, 0.7, True)
    assert (d.stability.k, d.stability.threshold, d.probe_all_unstable) == (10, 0.9, False)
    b = FrameworkParams.preset("thesis", "baseline")
    assert (b.cloud, b.probe) == ("kinect", False)


def test_baseline_plans_on_the_kinect_points(tmp_path):
    robot = ScriptedRobot(SCENE)
    trace = run_framework(robot, FrameworkParams.preset("thesis", "baseline"))
    assert trace.termination == "unchecked_grasp" and not any(e["kind"] == "map" for e in trace.events)
    trace.write_json(tmp_path / "t.json")
    d = json.loads((tmp_path / "t.json").read_text())
    assert d["termination"] == "unchecked_grasp" and d["seconds"]["total"] > 0
    assert set(TERMINATIONS) >= {"stable_grasp", "probe_budget", "no_reachable_probe", "no_object"}


def test_simulated_trial_is_deterministic_and_named():
    from pretouch.experiments.ch5 import table51_trial

    a = table51_trial({"object": "juice_bottle", "condition": "framework"}, 7)
    b = table51_trial({"object": "juice_bottle", "condition": "framework"}, 7)
    assert a == b
    assert a["termination"] in TERMINATIONS and a["outcome"] in (
        "success", "unreachable", "collision", "miss", "slip", "crushed", "not_executed")


def test_blocked_probes_do_not_count_and_are_not_retried():
    class Blocked(ScriptedRobot):
        def probe(self, wrist, direction, left, opening, max_distance=None):
            self.probes.append((bool(left), opening))
            empty = ProbeReadings(np.empty((0, 3)), np.empty((0, 3)), np.empty(0, bool), np.empty(0), np.empty(0),
                                  np.empty(0))
            return ProbeResult(empty, "blocked: collision: palm with object 0", 0.0)

    robot = Blocked(SCENE)
    trace = run_framework(robot, FrameworkParams(stability=grasping.stability_params(threshold=0.99)))
    assert trace.termination == "no_reachable_probe" and trace.probes == 0 and len(robot.probes) > 0
    centroids = np.array([e["contact"]["centroid"] for e in trace.events if e["kind"] == "probe_blocked"])
    gaps = np.linalg.norm(centroids[:, None] - centroids[None], axis=2) + np.eye(len(centroids))
    assert gaps.min() >= loop_module.BLOCKED_RADIUS  # no area tried twice


def test_explored_areas_are_not_probed_again():
    trace = run_framework(ScriptedRobot(SCENE), FrameworkParams(stability=grasping.stability_params(threshold=0.99),
                                                                probe_budget=6))
    c = np.array([e["contact"]["centroid"] for e in trace.events if e["kind"] == "probe"])
    assert len(c) >= 2
    gaps = np.linalg.norm(c[:, None] - c[None], axis=2) + np.eye(len(c))
    assert gaps.min() >= loop_module.BLOCKED_RADIUS


def test_rolled_probe_keeps_the_pad_and_its_direction():
    from pretouch.world import Gripper
    from pretouch.world.gripper import grasp_pose

    w = grasp_pose([0.1, 0.05, 0.85], [0.6, 0.8, 0.0], [-0.8, 0.6, 0.0])
    g = Gripper()
    for left in (True, False):
        pad = np.asarray(g.fingertip(w, 0.08, left))
        f = flipped_probe_wrist(w, pad[:3, 3])
        pad_f = np.asarray(g.fingertip(f, 0.08, left))
        np.testing.assert_allclose(pad_f[:3, 3], pad[:3, 3], atol=1e-12)
        np.testing.assert_allclose(f[:3, 1], w[:3, 1], atol=1e-12)       # the probing direction stays
        np.testing.assert_allclose(f[:3, [0, 2]], -w[:3, [0, 2]], atol=1e-12)  # approach and up reversed
        assert np.isclose(np.linalg.det(f[:3, :3]), 1.0)


def test_straddle_probe_keeps_the_grasp_and_puts_the_pad_before_the_contact():
    """F9: the grasp's orientation, the widest opening, the probing pad on the line through
    the contact centroid along its closing direction, backoff before it; the other pad
    starts beyond the other contact area; too wide an object gives None."""
    from pretouch.world import Gripper
    from pretouch.world.gripper import grasp_pose

    rng = np.random.default_rng(3)
    centre = np.array([0.1, 0.02, 0.85])
    closing = np.array([-0.8, 0.6, 0.0])
    w = grasp_pose(centre, [0.6, 0.8, 0.0], closing)
    y = w[:3, 1]
    # a 4 cm wide slab across the closing axis: the contact areas 2 cm either side
    pts = centre + rng.uniform(-0.02, 0.02, (4000, 3)) * [1, 1, 2]
    judge = grasping.ContactStability(pts, np.full(len(pts), 0.6))
    s = judge.evaluate(w)
    g = Gripper()
    for c, other in ((s.left, s.right), (s.right, s.left)):
        wrist, opening, backoff = grasping.straddle_probe(w, c, other)
        assert opening == g.max_opening
        np.testing.assert_allclose(wrist[:3, :3], w[:3, :3], atol=1e-12)
        direction = -y if c.left else y
        pad = np.asarray(g.fingertip(wrist, opening, c.left))[:3, 3]
        far = np.asarray(g.fingertip(wrist, opening, not c.left))[:3, 3]
        np.testing.assert_allclose(pad, np.asarray(c.centroid) - backoff * direction, atol=1e-12)
        width = float(np.dot(np.asarray(other.centroid) - np.asarray(c.centroid), direction))
        assert 0.005 <= backoff <= 0.05 + 1e-12
        assert np.dot(far - np.asarray(other.centroid), direction) >= 0.01 - 1e-12
        assert width > 0.02
    wide = pts * [1, 1, 1]
    wide[:, :2] = centre[:2] + (pts[:, :2] - centre[:2]) * 3.0  # 12 cm: no room for the other finger
    s = grasping.ContactStability(wide, np.full(len(wide), 0.6)).evaluate(w)
    assert grasping.straddle_probe(w, s.left, s.right) is None
    with pytest.raises(ValueError, match="clearance"):
        grasping.straddle_probe(w, s.left, s.right, clearance=-1.0)


def test_loop_probes_from_the_straddle_pose_and_falls_back_to_the_levelled_one():
    trace = run_framework(ScriptedRobot(SCENE), FrameworkParams(stability=grasping.stability_params(threshold=0.99),
                                                                probe_budget=3, probe_pose="straddle"))
    kinds = {e["pose"] for e in trace.events if e["kind"] == "probe"}
    assert kinds and kinds <= {"straddle", "levelled", "rolled"}
    t2 = run_framework(ScriptedRobot(SCENE), FrameworkParams(stability=grasping.stability_params(threshold=0.99),
                                                             probe_budget=3, probe_pose="levelled"))
    assert {e["pose"] for e in t2.events if e["kind"] == "probe"} <= {"levelled", "rolled"}
    with pytest.raises(ValueError, match="probe_pose"):
        FrameworkParams(probe_pose="sideways").validate()
    with pytest.raises(ValueError, match="probe_overshoot"):
        FrameworkParams(probe_overshoot=-0.1).validate()


def test_tabulated_cavity_distance_matches_the_bisection():
    from pretouch.framework.robot import tabulated_cavity_distance
    from pretouch.mapping.probe import cavity_distance
    from pretouch.world.sensors import PipeAudioModel

    s = PipeAudioModel().facing()
    fc, ff = s.resonance_frequency(1e-9), s.resonance_frequency(np.inf)
    f = np.concatenate([np.random.default_rng(0).uniform(fc - 50, ff + 50, 60), [np.nan, fc, ff]])
    a, b = tabulated_cavity_distance()(f), cavity_distance()(f)
    inside = np.isfinite(b) & (b > 0)
    np.testing.assert_allclose(a[inside], b[inside], rtol=1e-5)
    np.testing.assert_array_equal(a[~inside], b[~inside])


def test_when_stuck_the_most_stable_reachable_grasp_is_executed():
    """F11: the executed grasp maximises min(s_l, s_r) over the reachable candidates of the
    last plan; "first" executes the planner's first. F11 alone: F12's hand check, which
    passes over blocked grasps in that order, is off (tests/python/test_framework_clearance.py)."""
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.99), probe_budget=0, check_hand=False)
    robot = ScriptedRobot(SCENE)
    trace = run_framework(robot, params)
    assert trace.termination in ("probe_budget", "no_reachable_probe") and len(robot.executed) == 1
    plan = [e for e in trace.events if e["kind"] == "plan"][-1]
    first = ScriptedRobot(SCENE)
    run_framework(first, FrameworkParams(stability=params.stability, probe_budget=0, stuck_grasp="first",
                                         check_hand=False))
    # rebuild the last plan's cloud and candidates as the loop saw them
    seen = {}

    def spy(points, weights, p):
        r = real_plan(points, weights, p)
        seen["points"], seen["probs"], seen["plan"] = np.asarray(points), np.asarray(weights), r
        return r

    real_plan = grasping.plan_grasps
    loop_module.grasping.plan_grasps = spy
    try:
        run_framework(ScriptedRobot(SCENE), params)
    finally:
        loop_module.grasping.plan_grasps = real_plan
    judge = grasping.ContactStability(seen["points"], seen["probs"], params.stability)
    reach = robot.reach
    reachable = [g for g in seen["plan"].grasps if grasping.reach_check(g.wrist, **reach) == ""]
    scores = [min(judge.evaluate(g.wrist).left.stability, judge.evaluate(g.wrist).right.stability) for g in reachable]
    np.testing.assert_allclose(robot.executed[0], reachable[int(np.argmax(scores))].wrist)
    np.testing.assert_allclose(first.executed[0], reachable[0].wrist)
    assert plan["candidates"] == len(seen["plan"].grasps)
    with pytest.raises(ValueError, match="stuck_grasp"):
        FrameworkParams(stuck_grasp="random").validate()


def test_no_grasp_on_the_map_cloud_plans_on_the_kinect_points(monkeypatch):
    # F14: the planner finds nothing on the (weighted) map cloud; the round replans on the
    # object's segmented points (unweighted) and the loop goes on; off, it stops.
    real = loop_module.grasping.plan_grasps
    calls = []

    def plan(points, weights, params):
        calls.append(weights is None)
        return SimpleNamespace(grasps=[]) if weights is not None else real(points, weights, params)

    monkeypatch.setattr(loop_module.grasping, "plan_grasps", plan)
    trace = run_framework(ScriptedRobot(SCENE), FrameworkParams(probe_budget=0))
    assert calls[:2] == [False, True]
    sources = [e.get("source") for e in trace.events if e["kind"] == "plan"]
    assert sources[:2] == [None, "kinect_points"]
    assert trace.termination != "no_candidate" and trace.outcome == "success"
    calls.clear()
    off = run_framework(ScriptedRobot(SCENE), FrameworkParams(plan_on_points_when_empty=False))
    assert off.termination == "no_candidate" and calls == [False]
    with pytest.raises(ValueError, match="plan_on_points_when_empty"):
        FrameworkParams(plan_on_points_when_empty="yes").validate()


def test_the_map_cloud_is_planned_as_cells_the_kinect_points_as_points(monkeypatch):
    # F15: on the map's cloud (cell centres) the planner's hand grows by half a cell; the
    # baseline's Kinect points keep the planner's own margin; off, the map keeps it too.
    real = loop_module.grasping.plan_grasps
    margins = []

    def plan(points, weights, params):
        margins.append(params.collision_margin)
        return real(points, weights, params)

    monkeypatch.setattr(loop_module.grasping, "plan_grasps", plan)
    base = FrameworkParams().planner.collision_margin
    res = FrameworkParams().map.resolution
    run_framework(ScriptedRobot(SCENE), FrameworkParams(probe_budget=0))
    assert margins and all(m == pytest.approx(base + 0.5 * res) for m in margins)
    margins.clear()
    run_framework(ScriptedRobot(SCENE), FrameworkParams(probe_budget=0, cell_margin=False))
    assert margins and all(m == base for m in margins)
    margins.clear()
    run_framework(ScriptedRobot(SCENE), FrameworkParams.preset("thesis", "baseline"))
    assert margins == [base]
    with pytest.raises(ValueError, match="cell_margin"):
        FrameworkParams(cell_margin=1).validate()


def test_a_grasp_whose_pregrasp_pose_is_out_of_reach_is_passed_over():
    # F16: the execution starts at the pregrasp pose (0.1 m back along the approach), so a
    # candidate is reachable only when that pose is too. min_reach 0.545 m puts the first
    # plan's side grasp (wrist 0.568 m from the shoulder) in reach and its pregrasp pose
    # (0.522 m) out of it.
    def pregrasp(wrist):
        w = np.array(wrist, float)
        w[:3, 3] -= FrameworkParams().planner.pregrasp_distance * w[:3, 0]
        return w

    params = FrameworkParams(stability=grasping.stability_params(threshold=0.5), check_hand=False)
    robots = {}
    for on in (False, True):
        robots[on] = ScriptedRobot(SCENE)
        robots[on].reach = {"shoulder": (-0.6, -0.188, 0.95), "min_reach": 0.545}
        trace = run_framework(robots[on], replace(params, reach_pregrasp=on))
        assert trace.termination == "stable_grasp" and len(robots[on].executed) == 1
    wrist_off, wrist_on = robots[False].executed[0], robots[True].executed[0]
    assert grasping.reach_check(wrist_off, **robots[False].reach) == ""
    assert "min_reach" in grasping.reach_check(pregrasp(wrist_off), **robots[False].reach)
    assert grasping.reach_check(wrist_on, **robots[True].reach) == ""
    assert grasping.reach_check(pregrasp(wrist_on), **robots[True].reach) == ""
    with pytest.raises(ValueError, match="reach_pregrasp"):
        FrameworkParams(reach_pregrasp=None).validate()


def test_a_replan_out_of_reach_executes_one_of_the_previous_rounds_grasps(monkeypatch):
    """F21: after a probe, a replan whose candidates are all out of reach does not end the
    trial unexecuted: the previous round's reachable grasps are executed as when stuck
    (F11's most stable on the current map); without execute_when_stuck it ends unexecuted."""
    from pretouch.framework import loop

    real = loop._reachable
    for stuck in (True, False):
        robot = ScriptedRobot(SCENE)
        # every candidate out of reach once the robot has probed
        monkeypatch.setattr(loop, "_reachable", lambda g, reach, pre, r=robot: real(g, reach, pre) and not r.probes)
        params = FrameworkParams(stability=grasping.stability_params(threshold=0.99), probe_budget=3,
                                 probe_pose="straddle", execute_when_stuck=stuck)
        trace = run_framework(robot, params)
        assert robot.probes and trace.termination == "no_reachable_grasp"
        if stuck:
            assert len(robot.executed) == 1 and trace.outcome == "success"
            assert any(e["kind"] == "skip" and "previous round" in e["reason"] for e in trace.events)
        else:
            assert robot.executed == [] and trace.outcome == "not_executed"


def small_box_points(y0=0.15, spacing=0.003):
    """The faces of a 4 x 4 x 10 cm box at (0.05, y0) that the camera at ORIGIN sees."""
    ys = np.arange(y0 - 0.02, y0 + 0.02 + 1e-9, spacing)
    zs = np.arange(0.75 + spacing, 0.85 + 1e-9, spacing)
    y, z = np.meshgrid(ys, zs)
    front = np.column_stack([np.full(y.size, 0.03), y.ravel(), z.ravel()])
    xs = np.arange(0.03, 0.07 + 1e-9, spacing)
    x, y = np.meshgrid(xs, ys)
    return np.vstack([front, np.column_stack([x.ravel(), y.ravel(), np.full(x.size, 0.85)])])


def test_the_robots_target_point_picks_the_object_and_params_override_it():
    table = without_box_footprint(table_points())
    table = table[~((np.abs(table[:, 0] - 0.05) < 0.02) & (np.abs(table[:, 1] - 0.15) < 0.02))]
    points = np.vstack([table, box_points(), small_box_points()])
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.5))

    def executed_y(robot, p=params):
        trace = run_framework(robot, p)
        assert trace.termination == "stable_grasp", trace.detail
        w = robot.executed[-1]
        return float((w[:3, 3] + 0.18 * w[:3, 0])[1])  # the fingertips' y

    robot = ScriptedRobot(points)
    assert abs(executed_y(robot)) < 0.05  # no pick: the largest cluster, the big box
    robot.target_point = (0.05, 0.15)  # an operator's pick: the small box
    assert abs(executed_y(robot) - 0.15) < 0.05
    assert abs(executed_y(robot, replace(params, target_point=(0.05, 0.0)))) < 0.05  # params win
    robot.target_point = (0.1,)
    with pytest.raises(ValueError, match="target_point"):
        run_framework(robot, params)


def test_the_simulated_robot_points_at_its_target_only_among_several_objects():
    from pretouch.experiments.ch5 import trial_scene
    from pretouch.world import load_scene

    assert SimulatedRobot(trial_scene("juice_bottle", 0)).target_point is None  # Table 5.1: the largest cluster
    scene = load_scene("scenes/pretouch_grasping.toml")
    for i in (0, 4):
        e = scene.objects[i]
        assert SimulatedRobot(scene, target=i).target_point == (e.x, e.y)
