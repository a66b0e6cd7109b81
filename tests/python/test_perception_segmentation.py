"""Tabletop segmentation and table shadows through pretouch.perception: a real Kinect
frame (camera frame, not z-up, noisy, table height unknown), the simulated Kinect's glass
shadow, synthetic clouds with known answers, and bad input."""

import numpy as np
import pytest

from pretouch.errors import InputError, PCDError
from pretouch.perception import (KINECT_BOX_PCD, ShadowParams, TabletopParams, find_table_shadows, read_pcd,
                                 segment_tabletop)
from pretouch.perception.figures import labels, plot_segmentation


@pytest.fixture(scope="module")
def real():
    cloud = read_pcd(KINECT_BOX_PCD)
    # The laptop and the box stand less than 3 cm apart, so the deployed 3 cm tolerance
    # joins them into one cluster; 1.5 cm keeps them apart.
    return cloud, segment_tabletop(cloud, TabletopParams(cluster_tolerance=0.015), seed=0)


@pytest.fixture(scope="module")
def glass_scene():
    from pretouch.world import KinectCamera
    from pretouch.world.scene import parse_scene

    scene = parse_scene({"objects": [
        {"kind": "cylinder", "name": "glass", "radius": 0.04, "height": 0.12, "material": "glass",
         "position": [0.05, 0.1]},
        {"kind": "milk_box", "position": [0.1, -0.2]}]})
    frame = KinectCamera().capture(scene.build_world(), scene.camera_pose(), seed=0)
    return frame, segment_tabletop(frame.points, seed=0)


def test_defaults_are_the_deployed_values():
    # docs/reference.md section 3, "Deployed tabletop segmentation".
    p = TabletopParams()
    assert (p.plane_voxel, p.cluster_voxel, p.normal_k) == (0.01, 0.003, 10)
    assert (p.plane_distance, p.normal_weight, p.max_iterations, p.min_plane_inliers) == (0.05, 0.1, 10000, 300)
    assert (p.sor_mean_k, p.sor_std, p.cluster_tolerance, p.min_cluster_points) == (50, 2.0, 0.03, 130)
    assert not p.passthrough
    base = TabletopParams.preset("deployed_base_frame")
    assert base.passthrough
    np.testing.assert_array_equal(base.passthrough_limits, [0.3, 1.0, -1.2, 1.2, 0.35, 1.0])
    s = ShadowParams()
    assert (s.resolution, s.observed_radius, s.cluster_tolerance, s.min_cluster_points) == (0.005, 0.01, 0.01, 100)
    with pytest.raises(InputError, match="preset must be"):
        TabletopParams.preset("thesis")
    with pytest.raises(InputError, match="normal_k must be an integer >= 3"):
        TabletopParams(normal_k=1)
    with pytest.raises(InputError, match="max_iterations must be at most 1,000,000"):
        TabletopParams(max_iterations=2**31 - 1)  # unbounded work on a cloud with no plane


def test_real_cloud_table_is_below_the_camera_facing_it(real):
    cloud, seg = real
    assert seg.has_table and seg.reason == ""
    a, b, c, d = seg.table.coefficients
    assert np.isclose(np.linalg.norm([a, b, c]), 1.0)
    # The camera (the origin) is d above the plane, on the normal's side: d > 0. Regression:
    # measured 0.714 m, a tripod-height camera; its optical y (down) and z (forward) both
    # point into the table, so the upward normal has b, c < 0.
    assert d == pytest.approx(0.714, abs=0.02)
    assert b < -0.5 and c < -0.5
    flat = cloud.points.reshape(-1, 3)
    h = seg.table.height(flat[seg.table.inliers])
    assert np.abs(h).max() < 0.01 and h.std() < 0.004  # Kinect noise at ~1 m: a few mm


def test_real_cloud_box_stands_on_the_table(real):
    cloud, seg = real
    # The box: right of the laptop in the image (camera x > 0.1 m) and within 1 m (the
    # cardboard box in the back right corner is 1.3 m away).
    box = [o for o in seg.objects if o.centroid[0] > 0.1 and o.distance < 1.0]
    assert len(box) == 1
    box = box[0]
    h = seg.table.height(box.points)
    assert h.min() >= 0.01  # every point above the table band
    # Its top is flat and parallel to the table, as a box lying on it must be.
    top = box.points[h > 0.07]
    _, _, vt = np.linalg.svd(top - top.mean(axis=0))
    assert abs(vt[2] @ seg.table.normal) > np.cos(np.radians(5))
    assert np.std(h[h > 0.07]) < 0.005
    # Regression (measured here): 8.8 cm tall, a 26 x 18 cm footprint of visible faces.
    assert np.percentile(h, 99) == pytest.approx(0.088, abs=0.01)
    t = seg.table
    uv = (box.points - t.origin) @ np.stack([t.axis_u, t.axis_v]).T
    uv -= uv.mean(axis=0)
    _, vecs = np.linalg.eigh(np.cov(uv.T))
    r = uv @ vecs
    np.testing.assert_allclose(np.sort(r.max(axis=0) - r.min(axis=0)), [0.176, 0.261], atol=0.015)
    # Nearest first: the laptop (centroid 0.83 m away) comes before the box (0.92 m).
    d = [o.distance for o in seg.objects]
    assert d == sorted(d)


def test_same_seed_same_plane(real):
    cloud, seg = real
    again = segment_tabletop(cloud, TabletopParams(cluster_tolerance=0.015), seed=0)
    np.testing.assert_array_equal(again.table.coefficients, seg.table.coefficients)
    np.testing.assert_array_equal(again.table.inliers, seg.table.inliers)
    assert [len(o) for o in again.objects] == [len(o) for o in seg.objects]


def test_threads_give_the_sequential_result(real):
    # The functions are pure and release the GIL; concurrent calls must not interfere.
    from concurrent.futures import ThreadPoolExecutor

    cloud, seg = real
    params = TabletopParams(cluster_tolerance=0.015)
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda s: segment_tabletop(cloud, params, seed=s), [0, 0]))
    for r in results:
        np.testing.assert_array_equal(r.table.coefficients, seg.table.coefficients)
        assert [len(o) for o in r.objects] == [len(o) for o in seg.objects]


def test_path_and_array_inputs_agree(real, tmp_path):
    cloud, seg = real
    by_path = segment_tabletop(KINECT_BOX_PCD, TabletopParams(cluster_tolerance=0.015), seed=0)
    by_array = segment_tabletop(cloud.points, TabletopParams(cluster_tolerance=0.015), seed=0)
    for other in (by_path, by_array):
        np.testing.assert_array_equal(other.table.coefficients, seg.table.coefficients)
        assert len(other.objects) == len(seg.objects)


def test_real_cloud_shadow_behind_the_objects(real):
    cloud, seg = real
    sh = find_table_shadows(cloud, seg)
    assert sh.used_no_return_pixels
    assert len(sh.object_shadow) == len(seg.objects)
    laptop = sh.clusters[sh.object_shadow[0]]
    # The laptop's occlusion shadow touches it and is the largest hole in the table.
    assert laptop.object_distance < 0.02
    assert len(laptop) == max(len(c) for c in sh.clusters)
    # Every shadow node lies on the table plane.
    np.testing.assert_allclose(seg.table.height(sh.points), 0.0, atol=1e-9)


def test_glass_shadow_found_where_the_glass_stands(glass_scene):
    frame, seg = glass_scene
    r, t = frame.pose[:3, :3], frame.pose[:3, 3]
    assert seg.has_table
    assert (r @ seg.table.normal)[2] > 0.999  # the table's normal is the world's up
    # The glass returns nothing: the only object found is the milk box at (0.1, -0.2).
    assert len(seg.objects) == 1
    # (Its centroid is that of the faces the camera sees, up to half its 7 cm nearer.)
    np.testing.assert_allclose((r @ seg.objects[0].centroid + t)[:2], [0.1, -0.2], atol=0.035)
    footprint_nodes = np.pi * 0.04 ** 2 / 0.005 ** 2  # grid nodes under the glass (about 201)
    for params in (ShadowParams(), ShadowParams(use_no_return_pixels=False)):
        sh = find_table_shadows(frame.points, seg, params)
        best = None
        for c in sh.clusters:
            w = c.points @ r.T + t
            under = np.hypot(w[:, 0] - 0.05, w[:, 1] - 0.1) < 0.04
            if best is None or under.sum() > best[0]:
                best = (under.sum(), c, w)
        covered, c, w = best
        if params.use_no_return_pixels:
            # No-return rays meet the table under the glass and behind it (its shadow).
            assert covered >= 0.9 * footprint_nodes
            assert c.no_return_nodes >= 0.9 * len(c)
        else:
            # Absent points alone: nodes farther than 1 cm from any seen table point, so
            # the disc shrinks to 3 cm: pi 0.03^2 / 0.005^2 = 113 nodes at least.
            assert covered >= 0.8 * np.pi * 0.03 ** 2 / 0.005 ** 2
        # The shadow extends away from the camera (at x = -0.75): it starts at the glass.
        assert w[:, 0].min() > 0.05 - 0.04 - 0.01
        assert abs(w[:, 1].mean() - 0.1) < 0.02


def test_no_table_and_no_object_results_say_so():
    rng = np.random.default_rng(0)
    cube = rng.uniform(-0.3, 0.3, (2000, 3)) + [0, 0, 1.0]
    seg = segment_tabletop(cube, TabletopParams(max_iterations=500))
    assert not seg.has_table and seg.reason.startswith("no table")
    with pytest.raises(InputError, match="segmentation must be a result with a table"):
        find_table_shadows(cube, seg)
    line = np.stack([np.linspace(0, 1, 2000), np.zeros(2000), np.ones(2000)], axis=1)
    seg = segment_tabletop(line, TabletopParams(min_plane_inliers=3))
    # Decided from the voxels' covariance, the same on PCL 1.13 and 1.15 (whose normals differ).
    assert seg.reason.startswith("no table: the ") and seg.reason.endswith(" plane voxels are collinear (degenerate cloud)")
    seg = segment_tabletop(line[:5] + [[0, 0.1 * k, 0] for k in range(5)], TabletopParams(min_plane_inliers=3))
    assert seg.reason == "no table: 5 plane voxels, too few for normals from normal_k 10 neighbours"
    xs, ys = np.meshgrid(np.arange(-0.3, 0.3, 0.005), np.arange(-0.3, 0.3, 0.005))
    table = np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.7)], axis=1)
    bare = segment_tabletop(table, sensor_origin=[0, 0, 1.5])
    assert bare.has_table and bare.objects == [] and bare.reason.startswith("no object above the table")
    np.testing.assert_allclose(bare.table.coefficients, [0, 0, 1, -0.7], atol=1e-6)
    sh = find_table_shadows(table, bare)
    assert sh.clusters == [] and sh.reason.startswith("no shadow")
    with pytest.raises(InputError, match="observed_radius must be large enough"):
        find_table_shadows(table, bare, ShadowParams(observed_radius=1e-7))
    with pytest.raises(InputError, match="resolution must be a resolution giving at most max_grid_nodes"):
        find_table_shadows(table, bare, ShadowParams(resolution=1e-5))


def test_bad_clouds_are_refused_by_name(tmp_path):
    with pytest.raises(InputError, match="at least one point"):
        segment_tabletop(np.zeros((0, 3)))
    with pytest.raises(InputError, match="all 12 points NaN"):
        segment_tabletop(np.full((3, 4, 3), np.nan))
    with pytest.raises(InputError, match=r"must have shape \(N, 3\) or \(H, W, 3\), got shape \(5, 2\)"):
        segment_tabletop(np.zeros((5, 2)))
    with pytest.raises(InputError, match="real numeric dtype"):
        segment_tabletop(np.array([["a", "b", "c"]]))
    with pytest.raises(InputError, match="point 1 has inf"):
        segment_tabletop(np.array([[0, 0, 1], [0, np.inf, 1.0]]))
    xs, ys = np.meshgrid(np.arange(-300, 300, 5.0), np.arange(-300, 300, 5.0))
    mm = np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, 750.0)], axis=1)  # a table 750 m away
    with pytest.raises(InputError, match="millimetres\\? Pass metres"):
        segment_tabletop(mm)
    with pytest.raises(InputError, match="seed must be an integer in \\[0, 2\\*\\*64\\)"):
        segment_tabletop(mm / 1000, seed=-1)
    with pytest.raises(InputError, match="seed must be"):
        segment_tabletop(mm / 1000, seed=2**64 + 5)
    with pytest.raises(InputError, match=r"sensor_origin must have shape \(3,\)"):
        segment_tabletop(mm / 1000, sensor_origin=[0, 0])
    (tmp_path / "x.pcd").mkdir()
    with pytest.raises(PCDError, match="is a directory"):
        segment_tabletop(tmp_path / "x.pcd")


def test_figure_and_labels(real, tmp_path):
    cloud, seg = real
    sh = find_table_shadows(cloud, seg)
    lab = labels(seg, cloud.width * cloud.height)
    assert (lab == -1).sum() == len(seg.table.inliers)
    assert (lab == 1).sum() == len(seg.objects[1])
    out = plot_segmentation(cloud, seg, sh, tmp_path / "seg.png", title="Kinect box on table")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


def test_world_frame_cloud_gives_the_same_answer(glass_scene):
    # The same frame in the world frame (z up), seen from the camera's eye: the table's
    # normal is +z, its plane z = 0.75, and the glass shadow is found from the no-return
    # pixels (the pinhole fit does not need the camera frame).
    frame, seg = glass_scene
    world = frame.world_points()
    wseg = segment_tabletop(world, sensor_origin=frame.pose[:3, 3], seed=0)
    np.testing.assert_allclose(wseg.table.coefficients, [0, 0, 1, -0.75], atol=2e-3)
    assert len(wseg.objects) == len(seg.objects)
    sh = find_table_shadows(world, wseg)
    assert sh.used_no_return_pixels, sh.reason
    under = [np.sum(np.hypot(c.points[:, 0] - 0.05, c.points[:, 1] - 0.1) < 0.04) for c in sh.clusters]
    assert max(under) >= 0.9 * np.pi * 0.04 ** 2 / 0.005 ** 2


def test_params_are_editable_and_checked_when_used():
    p = TabletopParams.preset("deployed_base_frame")
    p.cluster_tolerance = 0.015
    p.passthrough_limits = [0, 1, -1, 1, 0, 1]
    assert p.cluster_tolerance == 0.015 and p.passthrough_limits[4] == 0
    p.sor_std = -1.0
    with pytest.raises(InputError, match="sor_std must be finite and > 0, got -1"):
        segment_tabletop(np.zeros((3, 3)) + 1, p)


def test_command_line(tmp_path, capsys):
    import json

    from pretouch.perception.__main__ import main

    assert main(["kinect", "--output", str(tmp_path / "out"), "--cluster-tolerance", "0.015"]) == 0
    data = json.loads((tmp_path / "out" / "segmentation.json").read_text())
    assert data["has_table"] and len(data["objects"]) >= 2
    assert (tmp_path / "out" / "segmentation.png").stat().st_size > 10_000
    assert main([str(tmp_path / "missing.pcd"), "--output", str(tmp_path / "o2")]) == 2
    assert "error: PCD file" in capsys.readouterr().err and not (tmp_path / "o2").exists()


def test_coffee_press_scene_parts_and_shadow():
    # Thesis chapter 5's press (scenes/coffee_press.toml, at (0.05, 0)): its glass beaker
    # returns nothing, so the opaque parts (base with handle, lid, knob) come out as
    # separate clusters around the press's axis, and the press's footprint is a shadow.
    from pretouch.world import KinectCamera, library_object
    from pretouch.world.scene import load_scene
    from pathlib import Path

    scene = load_scene(Path(__file__).resolve().parents[2] / "scenes" / "coffee_press.toml")
    frame = KinectCamera().capture(scene.build_world(), scene.camera_pose(), seed=0)
    r, t = frame.pose[:3, :3], frame.pose[:3, 3]
    seg = segment_tabletop(frame.points, seed=0)
    assert len(seg.objects) >= 2
    for o in seg.objects:
        c = r @ o.centroid + t
        assert np.hypot(c[0] - 0.05, c[1]) < 0.07
    sh = find_table_shadows(frame.points, seg)
    w = [c.points @ r.T + t for c in sh.clusters]
    # The table under the base is hidden, so no table point lies within observed_radius of
    # a node nearer the axis than the base's radius less observed_radius: that whole disk
    # is shadow, in one cluster. A 5 mm lattice puts within 10 % of the disk's area / res^2
    # nodes in it (a 6-node radius), whatever its offset.
    base = [p for p in library_object("coffee_press").parts if p.name == "base"][0]
    r_in = np.hypot(base.vertices[:, 0], base.vertices[:, 1]).max() - ShadowParams().observed_radius
    under = [np.sum(np.hypot(p[:, 0] - 0.05, p[:, 1]) < r_in) for p in w]
    assert max(under) >= 0.9 * np.pi * r_in ** 2 / ShadowParams().resolution ** 2
    assert sh.clusters[int(np.argmax(under))].object_distance < 0.01
