"""The Fig. 4.4 experiment (pretouch.experiments.ch4): rows a pure function of the seed, the
same table on a rerun and on resuming, the summary's counts, Wilson intervals and paired
offsets against hand-made rows, the report, the command line and the figure."""

import math

import numpy as np
import pytest

from pretouch.assisted import ProbeParams, run_trial, run_trial_weights, trial_scene
from pretouch.assisted.figures import example_seed, fig44, gripper_outline
from pretouch.assisted.trial import true_center
from pretouch.experiments import ch4
from pretouch.experiments.runner import read_table, wilson_interval
from pretouch.world.gripper import FINGERTIP_X, grasp_pose


def test_probing_once_for_several_w_gives_each_w_its_own_trial():
    recs = run_trial_weights("snapple_bottle", "pretouch", (1, 10), seed=1)
    one = run_trial("snapple_bottle", "pretouch", 10, seed=1)
    rec = recs[1]
    assert (one.success, one.outcome, one.n_points) == (rec.success, rec.outcome, rec.n_points)
    np.testing.assert_array_equal(one.grasp_wrist, rec.grasp_wrist)
    assert one.closing_offset == rec.closing_offset and one.box_offset == rec.box_offset
    # The same points, another W, another plan (seed 1: W = 1 leaves the camera's grasp).
    np.testing.assert_array_equal(recs[0].probe_points, rec.probe_points)
    assert recs[0].closing_offset != rec.closing_offset
    # The offsets: the closing component never exceeds the x-y distance.
    assert all(r.closing_offset <= r.grasp_offset + 1e-12 for r in recs)


def test_the_true_centre_is_the_bottle_axis():
    scene = trial_scene("coke_bottle", 4)
    e = scene.objects[0]
    c = true_center(scene.build_world(), 0)
    assert c[:2] == pytest.approx([e.x, e.y], abs=1e-6)


def test_rerun_and_resume_give_the_same_table(tmp_path):
    kw = dict(trials=1, serial=True, objects=("milk_box",), progress=lambda s: None)
    a = ch4.run_ch4(tmp_path / "a.csv", **kw)
    b = ch4.run_ch4(tmp_path / "b.csv", **kw)
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    assert len(a) == 2 and all(r["error"] == "" for r in a)
    # Resuming from a table with one row gone redoes that row only, to the same bytes.
    text = (tmp_path / "a.csv").read_text().splitlines()
    (tmp_path / "c.csv").write_text("\n".join(text[:-1]) + "\n")
    seen = []
    ch4.run_ch4(tmp_path / "c.csv", **{**kw, "progress": seen.append})
    assert "1 to run" in seen[0]
    assert (tmp_path / "c.csv").read_bytes() == (tmp_path / "a.csv").read_bytes()
    pre = [r for r in b if r["condition"] == "pretouch"]
    assert all(r[f"success_w{w}"] in ("true", "false") for r in pre for w in ch4.WEIGHTS)
    assert all(int(r["probes"]) == sum(int(r[f"probes_{k}"]) for k in ch4.PROBE_OUTCOMES) for r in pre)
    assert [r["task_id"] for r in read_table(tmp_path / "b.csv")] == [r["task_id"] for r in b]


def _row(obj, cond, seed, ok, closing, box, w=(10,)):
    r = {"object": obj, "condition": cond, "seed": str(seed), "error": "", "success": "true" if ok else "false",
         "outcome": "success" if ok else "collision", "family": "side", "closing_offset_mm": str(closing),
         "box_offset_mm": str(box)}
    if cond == "pretouch":
        r["weights"] = " ".join(map(str, w))
        for x in w:
            r.update({f"success_w{x}": r["success"], f"outcome_w{x}": r["outcome"], f"family_w{x}": "side",
                      f"closing_offset_mm_w{x}": str(closing), f"box_offset_mm_w{x}": str(box)})
        r.update({"probes": "10", "points": "4", "robot_s_per_probe": "3.0",
                  **{f"probes_{k}": "2" for k in ch4.PROBE_OUTCOMES}})
    return r


def test_summary_counts_intervals_and_paired_offsets_on_hand_made_rows():
    rows = [_row("coke_bottle", "camera", s, s < 1, 20.0, 12.0) for s in range(4)]
    rows += [_row("coke_bottle", "pretouch", s, s < 3, 2.0 + s, 4.0) for s in range(4)]
    summ = {(e["condition"], e["weight"]): e for e in ch4.summarize(rows)}
    cam, pre = summ[("camera", None)], summ[("pretouch", 10)]
    assert (cam["trials"], cam["successes"], pre["successes"]) == (4, 1, 3)
    assert (pre["wilson_low"], pre["wilson_high"]) == wilson_interval(3, 4)
    assert cam["outcomes"] == {"collision": 3, "success": 1}
    assert pre["closing_offset_mm"]["median"] == pytest.approx(3.5)
    assert (cam["centred"], pre["centred"]) == (0, 4)
    assert pre["probe_outcomes"]["seashell"] == 8 and pre["trials_with_points"] == 4
    (p,) = ch4.paired(rows)
    assert (p["pairs"], p["only_pretouch"], p["only_camera"], p["closer"], p["farther"]) == (4, 2, 0, 4, 0)
    assert p["closing_change_mm"]["median"] == pytest.approx(-16.5)
    assert p["box_change_mm"]["mean"] == pytest.approx(-8.0)
    text = ch4.report(ch4.summarize(rows), [p])
    assert "75 % [30, 95]" in text and ch4.THESIS_CLAIMS["coke_bottle"] in text
    assert math.isclose(wilson_interval(3, 4)[0], 0.3006418, abs_tol=1e-6)


def test_the_command_line_runs_ch4_with_its_options(monkeypatch, capsys):
    from pretouch.experiments import cli

    seen = {}

    def fake(output, trials, scheduler, workers, seed, mount):
        seen.update(output=output, trials=trials, scheduler=scheduler, workers=workers, seed=seed, mount=mount)
        return "report"

    monkeypatch.setattr(ch4, "write_ch4", fake)
    assert cli.main(["ch4", "--trials", "7", "--scheduler", "tcp://h:8786", "--output", "o", "--seed", "2"]) == 0
    assert seen == {"output": "o", "trials": 7, "scheduler": "tcp://h:8786", "workers": 2, "seed": 2, "mount": "pad"}
    assert "report" in capsys.readouterr().out
    assert cli.main(["ch4", "--mount", "tip"]) == 0 and seen["mount"] == "tip"
    with pytest.raises(SystemExit):
        cli.main(["ch4", "--mount", "wrist"])


def test_the_tip_mount_runs_the_pretouch_trials_with_the_tip_pipe_and_keeps_the_pads_task_ids():
    pad, tip = ch4.ch4_tasks(2), ch4.ch4_tasks(2, mount="tip")
    assert all("mount" not in c for c, _ in pad)  # the pad's tasks (and their ids) as before
    assert [(c, s) for c, s in tip if c["condition"] == "camera"] == [(c, s) for c, s in pad if c["condition"] == "camera"]
    assert all(c["mount"] == "tip" for c, _ in tip if c["condition"] == "pretouch")
    config = {"object": "snapple_bottle", "condition": "pretouch", "weights": "10", "mount": "tip"}
    row = ch4.ch4_trial(config, 0)
    (rec,) = run_trial_weights("snapple_bottle", "pretouch", (10,), 0, probe_params=ProbeParams(mount="tip"))
    assert (row["success"], row["outcome"], row["points"], row["probes"]) == \
        (rec.success, rec.outcome, rec.n_points, rec.n_probes)
    padrow = ch4.ch4_trial({**config, "mount": "pad"}, 0)
    assert padrow == ch4.ch4_trial({k: v for k, v in config.items() if k != "mount"}, 0)
    assert (row["probes"], row["points"]) != (padrow["probes"], padrow["points"])  # another pipe, other probes


def test_bad_experiment_arguments_are_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="trials"):
        ch4.write_ch4(tmp_path, trials=0)
    with pytest.raises(ValueError, match="objects"):
        ch4.write_ch4(tmp_path, trials=1, objects=("teapot",))
    with pytest.raises(ValueError, match="mount"):
        ch4.write_ch4(tmp_path, trials=1, mount="wrist")
    with pytest.raises(ValueError, match="mount"):
        ch4.ch4_tasks(1, mount="wrist")
    with pytest.raises(ValueError, match="obj"):
        fig44("teapot", 0)
    with pytest.raises(ValueError, match="weight"):
        run_trial_weights("milk_box", "pretouch", (0,), seed=0)


def test_the_gripper_outline_puts_the_fingertips_at_the_grasp_point():
    w = grasp_pose([0.1, 0.2, 0.8], [0, 0, -1], [1, 0, 0])
    palm, left, right = gripper_outline(w, opening=0.06)
    tip = w[:3, 3] + FINGERTIP_X * w[:3, 0]
    # Fingers end beyond the pads' centre, 3 cm either side of it along the closing axis.
    for line, s in ((left, 1), (right, -1)):
        d = line[-1] - tip
        assert d @ w[:3, 1] == pytest.approx(s * 0.03)
        assert d @ w[:3, 0] > 0
    assert palm.shape == (5, 3) and np.allclose(palm[0], palm[-1])


def test_the_figure_is_written_and_the_example_seed_prefers_a_pretouch_only_success(tmp_path):
    rows = [_row("milk_box", "camera", s, s != 2, 5.0, 5.0) for s in range(3)]
    rows += [_row("milk_box", "pretouch", s, True, 5.0, 5.0) for s in range(3)]
    assert example_seed(rows, "milk_box") == 2
    fig44("milk_box", 0, tmp_path / "f.png")
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
