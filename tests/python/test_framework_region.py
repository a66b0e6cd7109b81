"""F13: the object's map cells leave out the cells nearer another cluster."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from pretouch import grasping
from pretouch.framework import FrameworkParams, object_cloud, run_framework
from pretouch.framework import loop as loop_module

from test_framework import ScriptedRobot, box_points, table_points


def test_cells_nearer_another_cluster_are_not_the_objects():
    x = np.arange(0.0, 0.3, 0.005) + 0.0025
    centers = np.column_stack([x, np.zeros_like(x), np.full_like(x, 0.8)])
    cloud = SimpleNamespace(centers=centers, probability=np.full(len(x), 0.7))
    own = np.array([[0.05, 0.0, 0.8]])
    other = np.array([[0.25, 0.0, 0.8]])
    footprint = np.array([[0.0, 0.0, 0.8], [0.3, 0.0, 0.8]])  # a shadow spanning both
    all_c, _ = object_cloud(cloud, 0.75, footprint, 0.005, 0.0)
    assert len(all_c) == len(x)
    mine, p = object_cloud(cloud, 0.75, footprint, 0.005, 0.0, own, other)
    assert np.all(np.abs(mine[:, 0] - 0.05) <= np.abs(mine[:, 0] - 0.25))
    assert np.all(np.abs(np.setdiff1d(x, mine[:, 0]) - 0.25) < np.abs(np.setdiff1d(x, mine[:, 0]) - 0.05))
    assert mine[:, 0].max() == pytest.approx(0.1475) and len(p) == len(mine)
    np.testing.assert_array_equal(object_cloud(cloud, 0.75, footprint, 0.005, 0.0, own, None)[0], all_c)


def two_boxes():
    """Two boxes 10 cm apart (not merged: > 8 cm) whose table shadows form one strip, as
    neighbours' shadows join in clutter."""
    table = table_points()
    a = box_points()  # 6 x 6 x 15 cm at (0.05, 0)
    b = box_points() + np.array([0.0, 0.10, 0.0])
    strip = (np.abs(table[:, 0] - 0.05) < 0.03) & (table[:, 1] > -0.03) & (table[:, 1] < 0.13)
    return np.vstack([table[~strip], a, b])


def test_the_loop_plans_on_the_target_alone_in_clutter(monkeypatch):
    seen = []
    real = grasping.plan_grasps

    def spy(points, weights, p):
        seen.append(np.asarray(points))
        return real(points, weights, p)

    monkeypatch.setattr(loop_module.grasping, "plan_grasps", spy)
    params = FrameworkParams(stability=grasping.stability_params(threshold=0.5), target_point=(0.05, 0.0))
    run_framework(ScriptedRobot(two_boxes()), params)
    run_framework(ScriptedRobot(two_boxes()), replace(params, exclude_other_objects=False))
    with_f13, without = seen
    # the shared shadow puts the other box's cells (y >= 0.065) in the target's region;
    # with F13 the cells nearer the other box's points than the target's are left out
    assert without[:, 1].max() > 0.065 and with_f13[:, 1].max() <= 0.05
    with pytest.raises(ValueError, match="exclude_other_objects"):
        FrameworkParams(exclude_other_objects=1).validate()
