"""F12: the executed hand's path against the map (pretouch.framework.clearance) and the
loop passing over a blocked grasp."""

from types import SimpleNamespace

import numpy as np
import pytest

from pretouch import grasping
from pretouch.framework import FrameworkParams, run_framework
from pretouch.framework import loop as loop_module
from pretouch.framework.clearance import hand_cells, hand_clearance
from pretouch.mapping import MapParams, OccupancyMap
from pretouch.world import Gripper

from test_framework import SCENE, ScriptedRobot

RES = 0.005


def top_grasp(x=0.0525, y=0.0025, z=1.0):
    """A wrist pointing down (approach -z), closing along world y."""
    w = np.eye(4)
    w[:3, 0], w[:3, 1], w[:3, 2] = (0, 0, -1), (0, 1, 0), (1, 0, 0)
    w[:3, 3] = (x, y, z)
    return w


def box_cell_count(wrist, opening):
    """Cells whose centre is inside one of the hand's boxes at one pose, brute force over a
    fine list of the boxes' cells."""
    n = 0
    for _, box, half in Gripper().boxes(wrist, opening):
        box, half = np.asarray(box), np.asarray(half)
        reach = np.abs(box[:3, :3]) @ half
        lo = np.floor((box[:3, 3] - reach) / RES).astype(int)
        hi = np.floor((box[:3, 3] + reach) / RES).astype(int)
        for i in range(lo[0], hi[0] + 1):
            for j in range(lo[1], hi[1] + 1):
                for k in range(lo[2], hi[2] + 1):
                    c = (np.array([i, j, k]) + 0.5) * RES
                    n += bool(np.all(np.abs((c - box[:3, 3]) @ box[:3, :3]) <= half))
    return n


def test_hand_cells_are_the_cells_whose_centres_lie_in_the_boxes():
    w = top_grasp()
    cells = hand_cells(w, 0.09, RES, pregrasp_distance=0.0)
    assert len(cells) == box_cell_count(w, 0.09)  # the boxes do not overlap
    u = cells / RES - 0.5
    assert np.allclose(u, np.round(u), atol=1e-9)  # OctoMap's cell centres
    swept = hand_cells(w, 0.09, RES, pregrasp_distance=0.10)
    assert len(swept) > len(cells)
    # the swept cells contain the grasp pose's and the pregrasp pose's
    pre = w.copy()
    pre[:3, 3] -= 0.10 * w[:3, 0]
    keys = {tuple(np.round(c / RES - 0.5).astype(int)) for c in swept}
    for c in np.vstack([cells, hand_cells(pre, 0.09, RES, pregrasp_distance=0.0)]):
        assert tuple(np.round(c / RES - 0.5).astype(int)) in keys


def test_an_occupied_cell_on_the_approach_blocks_and_one_beside_it_does_not():
    m = OccupancyMap(MapParams())
    w = top_grasp()
    palm_centre_at_pregrasp = np.asarray(Gripper().boxes(w, 0.09)[0][1])[:3, 3] + np.array([0, 0, 0.10])
    m.add_log_odds(palm_centre_at_pregrasp, 2.0)  # an occupied cell the palm passes 10 cm up
    table = 0.5
    assert hand_clearance(m, w, 0.09, table, pregrasp_distance=0.10).occupied == 1
    assert hand_clearance(m, w, 0.09, table, pregrasp_distance=0.0).clear  # the grasp pose alone misses it
    m2 = OccupancyMap(MapParams())
    m2.add_log_odds(palm_centre_at_pregrasp + np.array([0.2, 0, 0]), 2.0)
    assert hand_clearance(m2, w, 0.09, table).clear
    # a cell of the table's layer does not block; below an occupied p it does not either
    m3 = OccupancyMap(MapParams())
    m3.add_log_odds(palm_centre_at_pregrasp, -0.5)  # p = 0.38: known, free
    assert hand_clearance(m3, w, 0.09, table).clear
    assert hand_clearance(m, w, 0.09, float(palm_centre_at_pregrasp[2])).clear  # as if it were the table's layer


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="wrist"):
        hand_cells(np.eye(3), 0.09, RES)
    with pytest.raises(ValueError, match="resolution"):
        hand_cells(np.eye(4), 0.09, 0.0)
    with pytest.raises(ValueError, match="pregrasp_distance"):
        hand_cells(np.eye(4), 0.09, RES, pregrasp_distance=-1.0)
    # A resolution or approach that would ask for more cell tests than can be held is
    # refused before anything is allocated (1 um cells: ~1e20 tests).
    with pytest.raises(ValueError, match="resolution .* pregrasp_distance .* cell tests"):
        hand_cells(np.eye(4), 0.09, 1e-6)
    # Not numbers: named, as the rest (a TypeError or numpy's conversion message before).
    with pytest.raises(ValueError, match="opening"):
        hand_cells(np.eye(4), "x", RES)
    with pytest.raises(ValueError, match="resolution"):
        hand_cells(np.eye(4), 0.09, "0.005")
    with pytest.raises(ValueError, match="pregrasp_distance must be at most 1e4 m"):
        hand_cells(np.eye(4), 0.09, RES, pregrasp_distance=1e6)
    with pytest.raises(ValueError, match="cell tests"):
        hand_cells(np.eye(4), 0.09, RES, pregrasp_distance=1e3)
    far = np.eye(4)
    far[0, 3] = 1e300  # finite, but no cell index holds it
    with pytest.raises(ValueError, match="wrist must be within 1e4 m"):
        hand_cells(far, 0.09, RES)
    # The core refuses the same on its own (the binding is public).
    with pytest.raises(ValueError, match="cell tests"):
        Gripper().hand_cells(np.eye(4), 0.09, 1e-6, 0.1)
    with pytest.raises(ValueError, match="table_height"):
        hand_clearance(OccupancyMap(MapParams()), np.eye(4), 0.09, float("nan"))
    with pytest.raises(ValueError, match="check_hand"):
        FrameworkParams(check_hand="yes").validate()


def test_the_loop_passes_over_a_blocked_stable_grasp(monkeypatch):
    """A stable grasp whose hand the map blocks is not executed: the next clear one is."""
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.5))
    free = ScriptedRobot(SCENE)
    run_framework(free, FrameworkParams(stability=params.stability, check_hand=False))
    first = np.asarray(free.executed[0])

    def fake(occ, wrist, opening, table_height, gripper=None, pregrasp_distance=0.1):
        blocked = np.allclose(np.asarray(wrist), first)
        return SimpleNamespace(clear=not blocked, occupied=int(blocked), cells=100)

    monkeypatch.setattr(loop_module, "hand_clearance", fake)
    robot = ScriptedRobot(SCENE)
    trace = run_framework(robot, params)
    assert trace.termination == "stable_grasp" and len(robot.executed) == 1
    assert not np.allclose(robot.executed[0], first)
    blocked = [e for e in trace.events if e["kind"] == "hand_blocked"]
    assert len(blocked) == 1 and blocked[0]["occupied"] == 1


def test_when_stuck_the_most_stable_clear_grasp_is_executed():
    """F11 with F12: in min(s_l, s_r) order, the first grasp whose hand is clear; when none
    is, the most stable."""
    gs = [SimpleNamespace(wrist=i) for i in range(4)]
    scores = {0: 0.2, 1: 0.6, 2: 0.4, 3: 0.6}
    judge = SimpleNamespace(evaluate=lambda w: SimpleNamespace(left=SimpleNamespace(stability=scores[w]),
                                                               right=SimpleNamespace(stability=1.0)))
    p = FrameworkParams()
    assert loop_module._fallback(gs, judge, p).wrist == 1  # the first of equals
    assert loop_module._fallback(gs, judge, p, lambda g: g.wrist != 1).wrist == 3
    assert loop_module._fallback(gs, judge, p, lambda g: g.wrist in (0, 2)).wrist == 2
    assert loop_module._fallback(gs, judge, p, lambda g: False).wrist == 1
    p.stuck_grasp = "first"
    assert loop_module._fallback(gs, judge, p, lambda g: g.wrist != 0).wrist == 1


def test_only_the_framework_condition_checks_the_hand():
    assert FrameworkParams.preset("thesis").check_hand and FrameworkParams.preset("deployed").check_hand
    for c in ("baseline", "map_no_probe"):
        assert not FrameworkParams.preset("thesis", c).check_hand


def _numpy_sweep(wrist, opening, resolution, pregrasp_distance):
    """The sweep as numpy wrote it before the core did (each step's boxes, their cells'
    centres, np.unique of the keys): the reference for the core's cells and their order."""
    w = np.asarray(wrist, float)
    keys = []
    steps = max(1, int(np.ceil(pregrasp_distance / resolution)))
    for back in np.linspace(pregrasp_distance, 0.0, steps + 1):
        pose = w.copy()
        pose[:3, 3] -= back * w[:3, 0]
        for _, box, half in Gripper().boxes(pose, opening):
            box, half = np.asarray(box, float), np.asarray(half, float)
            r, t = box[:3, :3], box[:3, 3]
            reach = np.abs(r) @ half
            lo = np.floor((t - reach) / resolution).astype(np.int64)
            hi = np.floor((t + reach) / resolution).astype(np.int64)
            n = np.stack(np.meshgrid(*[np.arange(lo[d], hi[d] + 1) for d in range(3)], indexing="ij"), -1)
            n = n.reshape(-1, 3)
            keys.append(n[np.all(np.abs(((n + 0.5) * resolution - t) @ r) <= half, axis=1)])
    return (np.unique(np.vstack(keys), axis=0) + 0.5) * resolution


def test_the_core_sweep_is_numpys_cell_for_cell_and_in_its_order():
    # Random wrist poses, openings, resolutions and approach lengths: the same cells, in
    # np.unique's lexicographic order (hand_clearance's lookup reads them in this order).
    from pretouch.world import grasp_pose

    rng = np.random.default_rng(5)
    for _ in range(25):
        yaw = rng.uniform(0, 2 * np.pi)
        a = np.array([np.cos(yaw), np.sin(yaw), -rng.uniform(-0.3, 1.0)])
        a /= np.linalg.norm(a)
        c = np.cross(a, rng.normal(size=3))
        w = grasp_pose(rng.uniform(-0.3, 0.3, 3) + [0, 0, 0.8], a, c / np.linalg.norm(c))
        opening, res = rng.uniform(0, 0.09), float(rng.choice([0.005, 0.01, 0.0037]))
        pre = float(rng.choice([0.0, 0.033, 0.10]))
        got = hand_cells(w, opening, res, pregrasp_distance=pre)
        np.testing.assert_array_equal(got, _numpy_sweep(w, opening, res, pre))
    assert hand_cells(top_grasp(), 0.09, RES).shape[1] == 3
