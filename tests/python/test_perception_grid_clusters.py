"""The grid Euclidean clustering that segment_tabletop uses gives exactly the segmentation
that PCL's EuclideanClusterExtraction gives (kept reachable as the reference path), on the
Algorithm 1 trial frames (juice bottle, coffee press), a random cluttered scene and the
real Kinect frame: the same plane, table points, objects, their points and order."""

from __future__ import annotations

import numpy as np
import pytest

from pretouch._core import perception as _p
from pretouch.experiments.ch5 import trial_scene
from pretouch.framework import SimulatedRobot
from pretouch.perception import KINECT_BOX_PCD, TabletopParams, read_pcd, segment_tabletop
from pretouch.world import random_scene


def _assert_same(a, b):
    assert (a.has_table, a.reason, a.valid_points) == (b.has_table, b.reason, b.valid_points)
    np.testing.assert_array_equal(a.table.coefficients, b.table.coefficients)
    assert a.table.ransac_inliers == b.table.ransac_inliers
    np.testing.assert_array_equal(a.table.hull, b.table.hull)
    np.testing.assert_array_equal(a.table.inliers, b.table.inliers)
    assert len(a.objects) == len(b.objects)
    for x, y in zip(a.objects, b.objects):
        np.testing.assert_array_equal(x.indices, y.indices)
        np.testing.assert_array_equal(x.points, y.points)


@pytest.mark.parametrize("kind", ["juice_bottle", "coffee_press"])
def test_trial_frames_segment_as_with_pcl_clustering(kind):
    frame = SimulatedRobot(trial_scene(kind, 0), seed=0).capture()
    grid = segment_tabletop(frame.points, sensor_origin=frame.origin, seed=0)
    ref = _p._segment_tabletop_pcl_clustering(frame.points, TabletopParams(), sensor_origin=frame.origin, seed=0)
    assert grid.has_table and grid.objects
    _assert_same(grid, ref)


def test_cluttered_scene_segments_as_with_pcl_clustering():
    frame = SimulatedRobot(random_scene(seed=3, n_objects=6), seed=3).capture()
    params = TabletopParams(cluster_tolerance=0.015)  # the objects apart, many clusters
    grid = segment_tabletop(frame.points, params, sensor_origin=frame.origin, seed=1)
    ref = _p._segment_tabletop_pcl_clustering(frame.points, params, sensor_origin=frame.origin, seed=1)
    assert len(grid.objects) >= 4
    _assert_same(grid, ref)


def test_real_kinect_frame_segments_as_with_pcl_clustering():
    cloud = read_pcd(KINECT_BOX_PCD)
    grid = segment_tabletop(cloud.points, seed=0)
    ref = _p._segment_tabletop_pcl_clustering(cloud.points, TabletopParams(), seed=0)
    assert grid.has_table and len(grid.objects) >= 2
    _assert_same(grid, ref)
