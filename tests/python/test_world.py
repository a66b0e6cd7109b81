"""The world simulator from Python: scene files, library, camera, PCD, grasps, render."""

from __future__ import annotations

import numpy as np
import pytest

from pretouch.perception import load_pcd
from pretouch.world import (LIBRARY, TABLE, KinectCamera, Scene, SceneError, grasp, grasp_pose, library_object,
                            load_scene, look_at, material, object_pose, parse_scene, random_scene)
from pretouch.world.render import main as render_main


def _scene(text: str, tmp_path) -> Scene:
    p = tmp_path / "s.toml"
    p.write_text(text)
    return load_scene(p)


def test_every_library_object_builds_with_positive_volume_and_sane_size():
    from pretouch._core.world import mesh_volume

    for kind in LIBRARY:
        spec = library_object(kind)
        lo, hi = spec.bounds()
        assert lo[2] == pytest.approx(0.0, abs=1e-12), kind  # stands on z = 0
        assert 0.015 < hi[2] < 0.3, kind
        assert all(mesh_volume(p.vertices, p.triangles) > 0 for p in spec.parts), kind
    coke = library_object("coke_bottle")
    assert {p.material.optical for p in coke.parts} == {"transparent", "diffuse"}
    assert library_object("cup", scale=2.0).mass == pytest.approx(library_object("cup").mass * 8)


def test_scene_file_errors_name_the_field(tmp_path):
    with pytest.raises(SceneError, match=r"objects\[0\]\.size"):
        _scene('[[objects]]\nkind = "box"\nposition = [0, 0]\nsize = [0.1, 0.2]\n', tmp_path)
    with pytest.raises(SceneError, match=r"objects\[0\]\.kind"):
        _scene('[[objects]]\nkind = "teapot"\nposition = [0, 0]\n', tmp_path)
    with pytest.raises(ValueError, match=r"materials\.m\.frictio"):
        _scene('[materials.m]\nfrictio = 0.3\n', tmp_path)
    with pytest.raises(ValueError, match=r"absorption"):
        _scene('[materials.m]\nabsorption = 3.0\n', tmp_path)
    with pytest.raises(SceneError, match=r"table\.height"):
        _scene('[table]\nheight = "high"\n', tmp_path)
    with pytest.raises(SceneError, match="not valid TOML"):
        _scene('[table\n', tmp_path)
    with pytest.raises(SceneError, match=r"objects\[1\]\.position"):
        _scene('[[objects]]\nkind = "cup"\nposition = [0, 0]\n[[objects]]\nkind = "cup"\n', tmp_path)


def test_example_scene_files_load_and_render(tmp_path):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "scenes"
    for f in sorted(root.glob("*.toml")):
        world = load_scene(f).build_world()
        assert world.object_count >= 1
    assert render_main([str(root / "coffee_press.toml"), "--output", str(tmp_path)]) == 0
    for name in ("scene.png", "depth.png", "cloud.png", "cloud.pcd"):
        assert (tmp_path / name).stat().st_size > 1000
    assert load_pcd(str(tmp_path / "cloud.pcd")).shape == (480, 640, 3)


def _footprint(world, i) -> np.ndarray:
    """Convex hull (k, 2), counter-clockwise, of object i's vertices projected on x-y."""
    from scipy.spatial import ConvexHull
    pts = np.concatenate([world.world_mesh(i, p)[0][:, :2] for p in range(world.part_count(i))])
    return pts[ConvexHull(pts).vertices]


def _separated(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two convex polygons are disjoint: some edge normal separates them."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for n in np.stack([edges[:, 1], -edges[:, 0]], axis=1):
            if (a @ n).max() < (b @ n).min() or (b @ n).max() < (a @ n).min():
                return True
    return False


def test_footprint_separation_detects_overlap():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert _separated(square, square + [1.5, 0]) and not _separated(square, square + [0.9, 0.9])


def test_random_scenes_are_deterministic_and_round_trip(tmp_path):
    a, b, c = random_scene(5, 6, target="juice_bottle"), random_scene(5, 6, target="juice_bottle"), random_scene(6, 6)
    assert a.to_toml() == b.to_toml() and a.to_toml() != c.to_toml()
    assert a.objects[0].kind == "juice_bottle"
    back = _scene(a.to_toml(), tmp_path)
    assert [(o.kind, o.x, o.y, o.yaw_deg) for o in back.objects] == [(o.kind, o.x, o.y, o.yaw_deg) for o in a.objects]
    # No two objects overlap: the footprints of the built meshes (convex hulls of every
    # part's vertices on the table plane) are disjoint, by a separating axis.
    world = a.build_world()
    hulls = [_footprint(world, i) for i in range(world.object_count)]
    assert len(hulls) == len(a.objects)
    for i in range(len(hulls)):
        for j in range(i):
            assert _separated(hulls[i], hulls[j]), (a.objects[i].kind, a.objects[j].kind)
    with pytest.raises(ValueError, match="n_objects"):
        random_scene(0, 200)


def test_transparent_press_leaves_a_shadow_and_pcd_keeps_it(tmp_path):
    scene = _scene('[[objects]]\nkind = "coffee_press"\nposition = [0.05, 0.0]\n', tmp_path)
    world = scene.build_world()
    cam = KinectCamera()
    frame = cam.capture(world, scene.camera_pose(), seed=3)
    glass = (frame.labels == 0) & (frame.status == 2)
    assert glass.sum() > 500
    assert np.isnan(frame.depth[glass]).all()
    # Without the press those same pixels see the table.
    empty = Scene(camera_eye=scene.camera_eye, camera_target=scene.camera_target).build_world()
    bare = cam.capture(empty, scene.camera_pose(), seed=3)
    assert (bare.labels[glass] == TABLE).all() and np.isfinite(bare.depth[glass]).all()
    # World points of the table lie on its top (noise and quantization are millimetres here).
    table = np.isfinite(frame.depth) & (frame.labels == TABLE)
    assert np.abs(frame.world_points()[table][:, 2] - 0.75).max() < 0.03
    frame.save_pcd(tmp_path / "f.pcd")
    back = load_pcd(str(tmp_path / "f.pcd"))
    assert back.shape == (480, 640, 3)
    np.testing.assert_array_equal(np.isnan(back[..., 2]), np.isnan(frame.depth))
    np.testing.assert_allclose(back[table], frame.points[table], atol=1e-6)
    again = cam.capture(world, scene.camera_pose(), seed=3)
    np.testing.assert_array_equal(again.points, frame.points)


def test_camera_and_pose_arguments_are_checked():
    world = Scene().build_world()
    cam = KinectCamera()
    with pytest.raises(ValueError, match="pose"):
        cam.capture(world, np.eye(3), seed=0)
    with pytest.raises(ValueError, match="pose"):
        cam.capture(world, np.diag([2.0, 1, 1, 1]), seed=0)
    with pytest.raises(ValueError, match="seed"):
        cam.capture(world, np.eye(4), seed=-1)
    with pytest.raises(ValueError, match="fx"):
        KinectCamera(fx=-5.0)
    with pytest.raises(ValueError, match="directions"):
        world.cast(np.zeros((2, 3)), np.zeros((1, 3)))


def test_ray_cast_hits_a_box_at_the_closed_form_distance():
    world = parse_scene({"objects": [{"kind": "box", "size": [0.1, 0.1, 0.2], "position": [0.2, 0.0]}]}).build_world()
    hit = world.cast(np.array([[-1.0, 0.0, 0.8]]), np.array([[1.0, 0.0, 0.0]]))
    assert hit.object[0] == 0
    assert hit.distance[0] == pytest.approx(1.15, abs=1e-6)
    np.testing.assert_allclose(hit.normals[0], [-1, 0, 0], atol=1e-9)


def test_grasps_from_python_success_and_collision():
    scene = parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.06, 0.2], "position": [0.0, 0.0]},
                                     {"kind": "cardboard_box", "position": [0.0, 0.3], "yaw": 90.0}]})
    world = scene.build_world()
    # Fingertip centre 1.5 cm inside the near face: the palm stays clear of the box.
    ok = grasp(world, grasp_pose([-0.015, 0.0, 0.85], [1, 0, 0], [0, 1, 0]), 0)
    assert ok.success, ok.reason
    assert ok.width == pytest.approx(0.06, abs=1e-5)
    # Turned 90 deg the cardboard box is 20 cm along x: closing along x, a finger hits it.
    hit = grasp(world, grasp_pose([0.0, 0.275, 0.85], [0, 1, 0], [1, 0, 0]), 1)
    assert hit.outcome == "collision" and hit.collision_object == 1, hit.reason
    # Held by its near end it turns out of the pads (centre of mass 8.5 cm out) ...
    end = grasp(world, grasp_pose([-0.085, 0.3, 0.85], [1, 0, 0], [0, 1, 0]), 1)
    assert end.outcome == "slip" and "turns" in end.reason, end.reason
    # ... from the top, across its 8 cm, it is held.
    fits = grasp(world, grasp_pose([0.0, 0.3, 0.885], [0, 0, -1], [0, 1, 0]), 1)
    assert fits.success, fits.reason
    assert fits.width == pytest.approx(0.08, abs=1e-5)
    with pytest.raises(ValueError, match="wrist"):
        grasp(world, np.eye(3), 0)


@pytest.mark.regression
def test_regression_paper_box_is_crushed_at_default_effort_and_held_gently():
    """A regression of a fitted value: the paper's 0.3 N crush force was chosen for Table 4.1."""
    world = parse_scene({"objects": [{"kind": "paper_box", "position": [0.0, 0.0]}]}).build_world()
    wrist = grasp_pose([-0.015, 0.0, 0.785], [1, 0, 0], [0, 1, 0])
    assert grasp(world, wrist, 0).outcome == "crushed"
    assert grasp(world, wrist, 0, effort=0.2).outcome == "success"  # below its 0.3 N crush force


def test_mesh_files_load_through_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.box(extents=[100.0, 60.0, 40.0]).export(tmp_path / "b.stl")  # millimetres
    scene = _scene('[[objects]]\nkind = "mesh"\nfile = "b.stl"\nunits_scale = 0.001\nmaterial = "plastic"\n'
                   'position = [0.0, 0.0]\n', tmp_path)
    hit = scene.build_world().cast(np.array([[-1.0, 0.0, 0.77]]), np.array([[1.0, 0.0, 0.0]]))
    assert hit.distance[0] == pytest.approx(0.95, abs=1e-6)
    with pytest.raises(SceneError, match="file"):
        _scene('[[objects]]\nkind = "mesh"\nfile = "nope.stl"\nposition = [0, 0]\n', tmp_path)


def test_object_pose_and_look_at():
    p = object_pose(0.1, 0.2, 0.75, 90.0)
    np.testing.assert_allclose(p[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    cam = np.asarray(look_at([0, 0, 2], [1, 0, 2]))
    np.testing.assert_allclose(cam[:3, 2], [1, 0, 0])
    assert material("foil").optical == "specular"


def test_missing_scene_file_is_a_scene_error(tmp_path):
    from pretouch.world import SceneError, load_scene

    with pytest.raises(SceneError, match="path: cannot read the scene file"):
        load_scene(tmp_path / "nope.toml")
