"""The point cloud server: concatenation and weight W."""

import numpy as np
import pytest

from pretouch.assisted import PointCloudServer
from pretouch.errors import InputError
from pretouch.grasping import weighted_xy_moments


def test_cloud_is_camera_then_each_pretouch_point_w_times():
    cam = np.arange(12.0).reshape(4, 3)
    s = PointCloudServer(cam, weight=3)
    s.add([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    s.add([7.0, 8.0, 9.0])
    c = s.cloud()
    assert c.shape == (4 + 3 * 3, 3)
    np.testing.assert_array_equal(c[:4], cam)
    np.testing.assert_array_equal(c[4:7], [[1, 2, 3]] * 3)
    np.testing.assert_array_equal(s.pretouch, [[1, 2, 3], [4, 5, 6], [7, 8, 9]])


def test_w_copies_and_a_weight_of_w_give_the_same_moments():
    rng = np.random.default_rng(0)
    s = PointCloudServer(rng.normal(size=(50, 3)), weight=7)
    s.add(rng.normal(size=(5, 3)) + 2.0)
    copies = weighted_xy_moments(s.cloud())
    pts, w = s.weighted()
    weighted = weighted_xy_moments(pts, w)
    np.testing.assert_allclose(np.asarray(copies.mean), np.asarray(weighted.mean), atol=1e-12)
    np.testing.assert_allclose(np.asarray(copies.covariance), np.asarray(weighted.covariance), atol=1e-12)


def test_without_pretouch_points_the_cloud_is_the_camera_cluster():
    cam = np.ones((3, 3))
    np.testing.assert_array_equal(PointCloudServer(cam).cloud(), cam)


@pytest.mark.parametrize("weight", [0, -1, 2.5, True])
def test_bad_weight_is_refused(weight):
    with pytest.raises(InputError, match="weight"):
        PointCloudServer(np.zeros((2, 3)), weight=weight)


def test_bad_points_are_refused():
    with pytest.raises(InputError, match="camera"):
        PointCloudServer(np.zeros((2, 2)))
    s = PointCloudServer(np.zeros((2, 3)))
    with pytest.raises(InputError, match="points"):
        s.add([[np.nan, 0, 0]])
