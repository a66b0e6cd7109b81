"""The pretouch motion planner on pretouch.world: probe points on the true surface, probes
that follow the fitted ellipse's normal, collision-bound probes that stop, determinism."""

import math

import numpy as np
import pytest

from pretouch.assisted import ProbeParams, plan_and_probe
from pretouch.errors import InputError
from pretouch.perception import segment_tabletop
from pretouch.world import Gripper, KinectCamera, parse_scene

R = 0.02  # a plastic cylinder narrower than the fingertip's 23.5 mm reach ahead of the palm
CENTRE = np.array([0.05, 0.0])


def _setup(obj, seed=1):
    scene = parse_scene({"objects": [obj]})
    world = scene.build_world()
    pts = KinectCamera().capture(world, scene.camera_pose(), seed=seed).world_points().reshape(-1, 3)
    seg = segment_tabletop(pts, sensor_origin=scene.camera_eye, seed=0)
    cluster = np.vstack([pts[np.asarray(o.indices)] for o in seg.objects])
    return scene, world, cluster


@pytest.fixture(scope="module")
def cylinder():
    scene, world, cluster = _setup({"kind": "cylinder", "radius": R, "height": 0.12, "material": "plastic",
                                    "position": CENTRE.tolist()})
    seq = plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, seed=5)
    return scene, world, cluster, seq


def test_probe_points_lie_on_the_true_surface_within_the_sensor_error(cylinder):
    scene, world, _, seq = cylinder
    pts = seq.points
    assert len(pts) >= 5
    # The mesh: its vertices' radius bounds the polygon (apothem <= surface <= vertex radius).
    v = world.world_mesh(0, 0)[0]
    r_vertex = float(np.max(np.linalg.norm(v[:, :2] - CENTRE, axis=1)))
    n_sides = len(np.unique(np.round(np.arctan2(*(v[:, :2] - CENTRE).T[::-1]), 6)))
    r_flat = r_vertex * math.cos(math.pi / n_sides)
    r = np.linalg.norm(pts[:, :2] - CENTRE, axis=1)
    # The sensor's error: the stopping reading scatters with the signal chain's noise, the
    # gap is read as before a large face, and one reading block moves 0.2 mm. The
    # calibrated sensor (docs/simulator.md, "Calibration") spreads about 200 Hz per
    # reading, and a noisy reading crosses the threshold early, so the points lie up to
    # 1.7 mm outside the mesh, 0.6 mm on average (seed 0; 1 mm and unbiased with the
    # clean preset): 2 mm either side of the mesh, biased outward by under 1 mm.
    assert np.all(r > r_flat - 2e-3) and np.all(r < r_vertex + 2e-3), r
    assert abs(np.mean(r) - 0.5 * (r_flat + r_vertex)) < 1.0e-3
    assert np.all((pts[:, 2] > scene.table_height) & (pts[:, 2] < scene.table_height + 0.12))


def test_points_are_on_the_unseen_side(cylinder):
    scene, _, _, seq = cylinder
    cam = np.asarray(scene.camera_eye)[:2]
    # Farther from the camera than the centre: the side the camera cannot see.
    assert np.all(np.linalg.norm(seq.points[:, :2] - cam, axis=1) > np.linalg.norm(CENTRE - cam))


def test_each_probe_travels_along_the_ellipse_normal_at_its_point(cylinder):
    _, _, _, seq = cylinder
    moved = [p for p in seq.probes if p.outcome == "seashell"]
    thetas = {round(p.theta, 6) for p in moved}
    assert len(thetas) >= 2  # more than one column: the axis turns with the periphery
    for p in moved:
        assert p.tilt == 0.0  # the palm clears a 2 cm cylinder without tilting
        np.testing.assert_allclose(p.axis[:2], -seq.ellipse.normal(p.theta), atol=1e-12)
        assert p.axis[2] == 0.0
    axes = np.array([p.axis for p in moved])
    assert np.ptp(np.arctan2(axes[:, 1], axes[:, 0])) > 0.3


def test_the_sequence_ends_meeting_the_camera_cloud(cylinder):
    _, _, cluster, seq = cylinder
    assert seq.end_reason == "met_camera_cloud"
    last_column = [p.point for p in seq.probes if p.theta == seq.probes[-1].theta and p.point is not None]
    near = [np.min(np.linalg.norm(cluster - q, axis=1)) for q in last_column]
    assert min(near) <= ProbeParams().meet_distance
    # ... and no earlier column after the first did (it would have ended there).
    first = seq.probes[0].theta
    for p in seq.probes:
        if p.theta not in (first, seq.probes[-1].theta) and p.point is not None:
            assert np.min(np.linalg.norm(cluster - p.point, axis=1)) > ProbeParams().meet_distance


def test_same_seed_same_sequence(cylinder):
    scene, world, cluster, seq = cylinder
    again = plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, seed=5)
    np.testing.assert_array_equal(again.points, seq.points)
    assert [p.outcome for p in again.probes] == [p.outcome for p in seq.probes]


def test_a_collision_bound_probe_stops_at_the_collision_and_adds_no_point():
    # A Coke bottle (3.3 cm radius): the tilt that clears the palm brings the finger's front
    # into the label before the seashell reads below 9,500 Hz.
    scene, world, cluster = _setup({"kind": "coke_bottle", "position": CENTRE.tolist(), "yaw": 20})
    seq = plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, seed=2,
                         params=ProbeParams(max_probes=6))
    assert len(seq.probes) == 6 and seq.end_reason == "max_probes"
    hits = [p for p in seq.probes if p.outcome == "collision"]
    assert hits
    g = Gripper()
    full = ProbeParams().start_gap + ProbeParams().overshoot
    for p in hits:
        assert p.point is None and math.isnan(p.frequency)
        assert p.travel < full + p.backoffs * ProbeParams().backoff_step - 1e-4
        end = p.start_wrist.copy()
        end[:3, 3] += p.axis * p.travel
        assert g.collision(world, end, 0.09) is not None
        end[:3, 3] -= p.axis * 2e-4  # two trajectory steps back: still free
        assert g.collision(world, end, 0.09) is None


@pytest.mark.parametrize("kw, word", [({"z_step": 0}, "z_step"), ({"opening": 0.2}, "opening"),
                                      ({"max_probes": 0}, "max_probes"), ({"speed": -1.0}, "speed")])
def test_bad_parameters_are_refused_by_name(kw, word):
    with pytest.raises(ValueError, match=word):
        ProbeParams(**kw).validate()


def test_bad_camera_position_is_refused(cylinder):
    _, world, cluster, _ = cylinder
    with pytest.raises(InputError, match="camera_position"):
        plan_and_probe(world, cluster, [0.0, 0.0], 0.75)


def test_a_deep_box_probe_starts_inward_and_its_points_lie_on_the_box_face():
    """The milk box (7 x 7 cm, its completed ellipse 9.4 cm deep): the far pad starts inside
    its near side, so the start moves in (negative backoffs), and the detections lie on a
    side face, 35 mm from the centre in the box's frame."""
    from pretouch.assisted.trial import NOMINAL_XY, target_cluster, trial_scene

    scene = trial_scene("milk_box", 0)
    world = scene.build_world()
    pts = KinectCamera().capture(world, scene.camera_pose(), seed=0).world_points().reshape(-1, 3)
    cluster = target_cluster(pts, segment_tabletop(pts, sensor_origin=scene.camera_eye, seed=0), NOMINAL_XY)
    seq = plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, seed=0,
                         reach={"shoulder": list(scene.shoulder)})
    inward = [p for p in seq.probes if p.backoffs < 0 and p.point is not None]
    assert len(inward) >= 3
    e = scene.objects[0]
    yaw = math.radians(e.yaw_deg)
    rot = np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]])
    for p in inward:
        u = rot @ (p.point[:2] - [e.x, e.y])
        assert np.max(np.abs(u)) == pytest.approx(0.035, abs=1.5e-3)


def test_the_tip_mounted_pipe_probes_along_the_normal_fingertips_first(cylinder):
    """``mount="tip"`` (docs/decisions.md A12): the approach is the ellipse's inward normal,
    untilted, the left finger's end-face pipe on it; its points lie on the true surface as
    the pad pipe's do; a sensor of the other mount is refused by name."""
    from pretouch.world import SeashellSensor, seashell_geometry

    scene, world, cluster, _ = cylinder
    params = ProbeParams(mount="tip")
    seq = plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, seed=5, params=params)
    moved = [p for p in seq.probes if p.outcome == "seashell"]
    assert len(moved) >= 3
    for p in moved:
        assert p.tilt == 0.0
        np.testing.assert_allclose(p.axis[:2], -seq.ellipse.normal(p.theta), atol=1e-12)
        np.testing.assert_allclose(p.start_wrist[:3, 0], p.axis, atol=1e-12)  # fingertips first
        g = seashell_geometry(world, p.start_wrist, params.opening, left=True, mount="tip")
        np.testing.assert_allclose(np.asarray(g.direction), p.axis, atol=1e-12)
        assert abs(g.origin[2] - p.height) < 1e-12
    r = np.linalg.norm(seq.points[:, :2] - CENTRE, axis=1)
    assert np.all(np.abs(r - R) < 2.5e-3), r
    with pytest.raises(InputError, match="mount"):
        plan_and_probe(world, cluster, scene.camera_eye, scene.table_height, params=params,
                       sensor=SeashellSensor())
    with pytest.raises(ValueError, match="mount"):
        ProbeParams(mount="side").validate()
