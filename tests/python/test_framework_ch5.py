"""Table 5.1's trial function, task list and summary."""

import numpy as np
import pytest

from pretouch.experiments import ch5
from pretouch.experiments.runner import wilson_interval


def test_tasks_share_seeds_across_conditions():
    tasks = ch5.table51_tasks(3)
    assert len(tasks) == 2 * len(ch5.CONDITIONS) * 3
    seeds = {}
    for config, seed in tasks:
        seeds.setdefault((config["object"], config["condition"]), []).append(seed)
    assert len({tuple(v) for v in seeds.values()}) == 1  # every condition sees the same scenes


def test_trial_scene_is_seeded_and_on_the_region():
    a, b = ch5.trial_scene("coffee_press", 4), ch5.trial_scene("coffee_press", 4)
    assert (a.objects[0].x, a.objects[0].yaw_deg) == (b.objects[0].x, b.objects[0].yaw_deg)
    assert ch5.trial_scene("coffee_press", 5).objects[0].x != a.objects[0].x
    e = a.objects[0]
    assert ch5.REGION[0] <= e.x <= ch5.REGION[1] and ch5.REGION[2] <= e.y <= ch5.REGION[3]
    a.validate()


def test_summary_counts_rates_and_intervals():
    rows = [{"object": "bottle", "condition": "framework", "success": "true" if i < 9 else "false",
             "probes": str(i % 3), "outcome": "success" if i < 9 else "slip", "termination": "stable_grasp"}
            for i in range(10)]
    (s,) = ch5.summarize(rows)
    assert (s["trials"], s["successes"], s["rate"]) == (10, 9, 0.9)
    assert (s["wilson_low"], s["wilson_high"]) == wilson_interval(9, 10)
    assert s["mean_probes"] == pytest.approx(0.9) and s["probe_histogram"] == {0: 4, 1: 3, 2: 3}
    assert s["outcomes"] == {"success": 9, "slip": 1} and s["within_5_probes"] == 10
    assert "| bottle | framework |  | 10 | 9 | 90 % [60, 98] | 0.90 | 0:4 1:3 2:3 | 10 |" in ch5.report([s])
    assert s["held_by_successes"] == {"unknown": 9}  # rows written before the held column


def test_summary_counts_the_parts_the_successes_held():
    rows = [{"object": "coffee_press", "condition": "framework", "success": s, "held": h, "probes": "0",
             "outcome": "success" if s == "true" else "loose_part", "termination": "no_reachable_probe"}
            for s, h in (("true", "beaker/beaker"), ("true", "beaker/handle"), ("true", "beaker/beaker"),
                         ("false", "lid/lid"))]
    (s,) = ch5.summarize(rows)
    assert s["held_by_successes"] == {"beaker": 2, "beaker/handle": 1}
    assert "| beaker 2, beaker/handle 1 |" in ch5.report([s])


def test_threshold_rows_are_their_own_groups_and_the_figure_is_written(tmp_path):
    rows = [{"object": "juice_bottle", "condition": "framework", "threshold": t, "success": "true" if i < k else "false",
             "probes": str(i % 2), "outcome": "success" if i < k else "slip", "termination": "stable_grasp"}
            for t, k in (("0.5", 3), ("0.9", 1), ("", 2)) for i in range(4)]
    summary = ch5.summarize(rows)
    by = {s.get("threshold"): s for s in summary}
    assert set(by) == {0.5, 0.9, None} and by[0.5]["successes"] == 3 and by[0.9]["successes"] == 1
    assert "| juice_bottle | framework | 0.9 | 4 | 1 |" in ch5.report(summary)
    ch5.plot_table51(rows, tmp_path / "t.png")
    assert (tmp_path / "t.png").stat().st_size > 1000


def test_threshold_sweep_tasks_keep_the_scenes_and_reject_bad_values(tmp_path):
    plain = ch5.table51_tasks(3, conditions=("framework",))
    swept = ch5.table51_tasks(3, conditions=("framework",), threshold=0.8)
    assert [s for _, s in plain] == [s for _, s in swept]  # the same scenes
    assert all(c["threshold"] == 0.8 for c, _ in swept) and all("threshold" not in c for c, _ in plain)
    with pytest.raises(ValueError, match="threshold"):
        ch5.write_threshold_sweep(tmp_path, 1, thresholds=(1.5,))


def test_candidate_outcomes_replay_the_trial_and_include_the_executed_grasp():
    """ch5_diagnose.candidate_outcomes: the replayed trial is the Table 5.1 one, and the
    executed grasp's true outcome (and the part under its left pad) is among the outcomes
    of the reachable candidates it was chosen from."""
    from pretouch.experiments.ch5_diagnose import candidate_outcomes

    row = ch5.table51_trial({"object": "coffee_press", "condition": "framework", "preset": "thesis"}, 0)
    r = candidate_outcomes("coffee_press", 0)
    assert (r["termination"], r["outcome"], r["probes"]) == (row["termination"], row["outcome"], row["probes"])
    assert r["rounds"] and all(sum(t.values()) > 0 for t in r["rounds"])
    left = row["held"].split("/")[0]
    assert any((row["outcome"], left) in t for t in r["rounds"])


def _pointing(angle_deg: float, x: float = 0.05, y: float = 0.02) -> float:
    """The yaw [deg] at which the glass press at (x, y) points its handle ``angle_deg``
    (counter-clockwise) off the direction to the scene's default shoulder."""
    import math

    from pretouch.world import Scene

    sh = Scene().shoulder
    return math.degrees(math.atan2(sh[1] - y, sh[0] - x)) + angle_deg


def test_handle_direction_and_angle_follow_the_parts_and_the_yaw():
    assert ch5.handle_direction("glass_press") == pytest.approx([1.0, 0.0])  # the handle at object +x
    assert ch5.handle_direction("juice_bottle") is None
    with pytest.raises(ValueError, match="^kind must be"):
        ch5.handle_direction("teapot")
    row = {"object": "glass_press", "x": 0.0, "y": 0.0}
    for yaw, expected in ((180.0, 0.0), (0.0, 180.0), (90.0, 90.0), (-90.0, 90.0), (135.0, 45.0)):
        assert ch5.handle_angle({**row, "yaw_deg": yaw}, shoulder=(-1.0, 0.0, 1.0)) == pytest.approx(expected)
    assert ch5.handle_angle({"object": "juice_bottle", "x": 0, "y": 0, "yaw_deg": 0}) is None
    assert ch5.handle_angle({**row, "x": 0.05, "y": 0.02, "yaw_deg": _pointing(-30.0)}) == pytest.approx(30.0)
    with pytest.raises(ValueError, match="^shoulder must"):
        ch5.handle_angle({**row, "yaw_deg": 0.0}, shoulder=(np.nan, 0.0, 1.0))
    with pytest.raises(ValueError, match="^row x, y must differ from the shoulder"):
        ch5.handle_angle({**row, "yaw_deg": 0.0}, shoulder=(0.0, 0.0, 1.0))


def test_handle_breakdown_bins_counts_and_reports(tmp_path):
    def r(angle, success, **kw):
        return {"object": "glass_press", "condition": "framework", "x": "0.05", "y": "0.02",
                "yaw_deg": str(_pointing(angle)), "success": "true" if success else "false", **kw}

    rows = [r(10, True), r(20, False), r(40, True), r(170, True), r(100, False),
            r(10, True, threshold="0.9"),  # the s_t sweep's rows are left out
            {"object": "glass_press", "condition": "framework", "error": "RuntimeError: boom"},  # no placement
            r(10, True, yaw_deg=""),
            {"object": "juice_bottle", "condition": "framework", "x": "0", "y": "0", "yaw_deg": "0", "success": "true"}]
    b = ch5.handle_breakdown(rows)
    cells = {x["bin"]: (x["successes"], x["trials"]) for x in b}
    assert cells == {(0.0, 45.0): (2, 3), (90.0, 135.0): (0, 1), (135.0, 180.0): (1, 1)}
    first = b[0]
    assert (first["wilson_low"], first["wilson_high"]) == wilson_interval(2, 3)
    text = ch5.handle_report(b)
    assert "| glass_press | framework | 2/3 67 % [21, 94] | 0/1 0 % [0, 79] | 1/1 100 % [21, 100] |" in text
    assert ch5.handle_report([]) == ""
    assert ch5.plot_handle_breakdown(b, tmp_path / "h.png") and (tmp_path / "h.png").stat().st_size > 1000
    assert not ch5.plot_handle_breakdown([], tmp_path / "none.png") and not (tmp_path / "none.png").exists()
    with pytest.raises(ValueError, match="^bins must be"):
        ch5.handle_breakdown(rows, bins=(0, 90, 45))


def test_the_table51_report_has_the_handle_section_and_figure(tmp_path, monkeypatch):
    rows = [{"object": "glass_press", "condition": "framework_plus", "x": "0.05", "y": "0.02",
             "yaw_deg": str(_pointing(a)), "success": "true", "probes": "1", "outcome": "success",
             "termination": "probe_budget", "held": "beaker/beaker", "executions": "1"} for a in (10, 100)]
    monkeypatch.setattr(ch5, "run_table51", lambda *a, **k: rows)
    text = ch5.write_table51(tmp_path, trials=1)
    assert "Success by where the handle pointed" in text and "| glass_press | framework_plus | 1/1 100 %" in text
    assert (tmp_path / "table51_thesis.md").read_text() == text
    assert (tmp_path / "table51_thesis_handle.png").stat().st_size > 1000
