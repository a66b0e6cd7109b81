"""The loop's observer hook and Figs. 5.3 / 5.6 drawn from a recorded run."""

import numpy as np
import pytest

from pretouch import grasping
from pretouch.experiments.ch5 import trial_scene
from pretouch.framework import FrameworkParams, SimulatedRobot, run_framework
from pretouch.framework.figures import Recorder, fig5_3, fig5_6, gripper_outline, trial_figures
from pretouch.framework.observer import OBSERVER_STAGES, box_corners
from pretouch.world.gripper import GripperParams

# Seed 1 of the press probes (two probes ran, several starts were refused) and executes.
SEED = 1


def _robot():
    return SimulatedRobot(trial_scene("coffee_press", SEED), target=0, seed=SEED)


def _without_times(trace):
    d = trace.to_dict()
    d.pop("seconds")
    return d


@pytest.fixture(scope="module")
def recorded():
    rec = Recorder()
    trace = run_framework(_robot(), FrameworkParams(), observer=rec)
    return rec, trace


def test_trace_is_the_same_with_and_without_an_observer(recorded):
    rec, traced = recorded
    plain = run_framework(_robot(), FrameworkParams())
    assert _without_times(plain) == _without_times(traced)


def test_observer_sees_each_stage(recorded):
    rec, trace = recorded
    names = rec.names()
    assert set(names) <= set(OBSERVER_STAGES)
    assert trace.probes >= 1, "the fixture's trial must probe (choose another seed)"
    for stage in ("segmentation", "cloud", "plan", "stability", "probe", "map_update", "execute"):
        assert stage in names, stage
    assert names[0] == "segmentation" and names[-1] == "execute"
    # one cloud and one plan per round, one map update per probe that ran, as the trace counts them
    assert len(rec.all("plan")) == trace.rounds + 1 == len([e for e in trace.events if e["kind"] == "plan"])
    assert len(rec.all("map_update")) == trace.probes
    assert len(rec.all("stability")) == len([e for e in trace.events if e["kind"] == "stability"])
    assert rec.last("execute")["outcome"] == trace.outcome
    executed = [e for e in trace.events if e["kind"] == "execute"][-1]
    assert list(rec.last("execute")["held"]) == executed["held"] and len(executed["held"]) == 2


def test_stability_stage_gives_the_k_nearest_cloud_points(recorded):
    rec, _ = recorded
    cloud = rec.first("cloud", round=0)
    st = rec.first("stability", round=0)
    pts = cloud["points"]
    k = FrameworkParams().stability.k
    for side in ("left", "right"):
        near = st[f"{side}_points"]
        assert near.shape == (k, 3)
        d_all = np.sort(np.linalg.norm(pts - st[f"{side}_pad"], axis=1))
        d_near = np.sort(np.linalg.norm(near - st[f"{side}_pad"], axis=1))
        np.testing.assert_allclose(d_near, d_all[:k], atol=1e-12)  # exactly the k nearest
    ev = next(e for e in _events(rec, recorded[1], "stability"))
    assert st["s_l"] == pytest.approx(ev["s_l"]) and st["s_r"] == pytest.approx(ev["s_r"])


def _events(rec, trace, kind):
    return (e for e in trace.events if e["kind"] == kind)


def test_plan_stage_boxes_are_the_planners(recorded):
    rec, _ = recorded
    seg, cloud, plan = rec.first("segmentation"), rec.first("cloud", round=0), rec.first("plan", round=0)
    np.testing.assert_allclose(plan["pca_box"], box_corners(grasping.find_object_box(seg["object_points"])))
    wbox = grasping.find_object_box(cloud["points"], cloud["probabilities"])
    np.testing.assert_allclose(plan["weighted_box"], box_corners(wbox), atol=1e-9)


def test_box_corners_of_an_axis_aligned_box():
    rng = np.random.default_rng(0)
    pts = rng.uniform([0.0, 0.0, 0.75], [0.04, 0.10, 0.9], (4000, 3))
    box = grasping.find_object_box(pts, trim_outliers=False)
    c = box_corners(box)
    assert c.shape == (8, 3)
    # the corners span the box's dims, whatever the yaw the PCA chose
    edges = [np.linalg.norm(c[1] - c[0]), np.linalg.norm(c[3] - c[0]), np.linalg.norm(c[4] - c[0])]
    np.testing.assert_allclose(sorted(edges), sorted(np.asarray(box.dims, float)), rtol=1e-9)
    np.testing.assert_allclose(c[:4, 2], c[0, 2])
    np.testing.assert_allclose(c[4:, 2], c[4, 2])
    # every point inside the box (no trim): the box bounds the cloud
    t = np.asarray(box.object_to_cloud, float)
    local = (pts - t[:3, 3]) @ t[:3, :3]
    assert np.all(local >= np.asarray(box.min) - 1e-9) and np.all(local <= np.asarray(box.max) + 1e-9)


def test_gripper_outline_fingers_are_opening_apart():
    w = np.eye(4)
    w[:3, 3] = [0.1, 0.2, 0.9]
    palm, left, right = gripper_outline(w, 0.06)
    g = GripperParams()
    assert left[:, 1].min() - right[:, 1].max() == pytest.approx(0.06)  # inner faces, wrist y = world y
    assert left[:, 0].min() == pytest.approx(0.1 + g.finger_x_min)
    assert palm[:, 1].max() - palm[:, 1].min() == pytest.approx(2 * g.palm_half_y)
    _, l2, r2 = gripper_outline(w, 1.0)  # clipped to the gripper's maximum
    assert l2[:, 1].min() - r2[:, 1].max() == pytest.approx(g.max_opening)


def _is_png(path):
    data = open(path, "rb").read()
    return data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000


def test_figures_write_png_from_a_recorded_run(recorded, tmp_path):
    rec, trace = recorded
    assert _is_png(fig5_3(tmp_path / "a.png", rec, "press"))
    assert _is_png(fig5_6(tmp_path / "b.png", rec))


def test_figures_name_the_missing_stage(tmp_path):
    rec = Recorder()
    rec("segmentation", object_points=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="'cloud'"):
        fig5_3(tmp_path / "x.png", rec)
    with pytest.raises(ValueError, match="'cloud'"):
        fig5_6(tmp_path / "x.png", rec)
    assert not (tmp_path / "x.png").exists() or (tmp_path / "x.png").stat().st_size == 0


def test_observer_errors_propagate_and_bad_observer_is_refused():
    class Boom(RuntimeError):
        pass

    def observer(stage, **arrays):
        if stage == "plan":
            raise Boom("observer bug")

    with pytest.raises(Boom, match="observer bug"):
        run_framework(_robot(), FrameworkParams(probe=False), observer=observer)
    with pytest.raises(ValueError, match="observer"):
        run_framework(_robot(), FrameworkParams(), observer=3)


def test_target_point_is_validated():
    with pytest.raises(ValueError, match="target_point"):
        FrameworkParams(target_point=(0.1,)).validate()
    with pytest.raises(ValueError, match="target_point"):
        FrameworkParams(target_point=(0.1, float("nan"))).validate()
    FrameworkParams(target_point=(0.1, -0.2)).validate()


def test_trial_figures_writes_both_figures_per_object(tmp_path):
    rows = trial_figures(tmp_path, seed=SEED, objects=("juice_bottle",), condition="map_no_probe")
    assert [r["object"] for r in rows] == ["juice_bottle"]
    # no stability check without probing: Fig. 5.3 is left out with a note, Fig. 5.6 drawn
    assert rows[0]["figures"] == [str(tmp_path / "fig5_6_juice_bottle.png")]
    assert "stability" in rows[0]["note"]
    assert _is_png(tmp_path / "fig5_6_juice_bottle.png")
    assert not (tmp_path / "fig5_3_juice_bottle.png").exists()
