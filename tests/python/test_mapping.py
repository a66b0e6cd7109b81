"""pretouch.mapping: parameters, the Kinect inverse model on a simulated frame, misuse."""

import threading

import numpy as np
import pytest

from pretouch.errors import ConcurrentUseError, InputError
from pretouch.mapping import MapParams, OccupancyMap
from pretouch.world import KinectCamera, load_scene

SCENES = __import__("pathlib").Path(__file__).resolve().parents[2] / "scenes"


@pytest.fixture(scope="module")
def press_frame():
    scene = load_scene(SCENES / "coffee_press.toml")
    pose = scene.camera_pose()
    frame = KinectCamera().capture(scene.build_world(), pose, seed=3)
    return frame.world_points(), pose[:3, 3]


def test_defaults_are_the_thesis_text_and_deployed_is_a_preset():
    p = MapParams()
    assert (p.resolution, p.kinect_hit, p.kinect_miss) == (0.005, 0.7, 0.4)
    assert (p.pretouch_hit, p.pretouch_miss, p.pretouch_range) == (0.95, 0.48, 0.004)
    assert (p.lambda_occ, p.lambda_trans, p.prior_formula) == (4.0, 4.0, "set")
    assert not p.threshold_inclusive
    d = MapParams.preset("deployed")
    assert (d.kinect_hit, d.kinect_miss, d.pretouch_hit, d.pretouch_miss) == (0.9, 0.2, 0.9, 0.4)
    assert (d.lambda_occ, d.lambda_trans, d.prior_formula) == (2.0, 4.0, "add_log_odds")
    assert (d.clamping_min, d.clamping_max, d.threshold_inclusive) == (0.12, 0.97, True)
    assert MapParams.preset_names() == ["thesis", "deployed"]
    with pytest.raises(InputError, match="name must be one of 'thesis', 'deployed', got 'pr2'"):
        MapParams.preset("pr2")


@pytest.mark.parametrize("field, value", [("resolution", 0.0), ("kinect_hit", 0.4), ("kinect_miss", 0.6),
                                          ("pretouch_hit", 1.0), ("pretouch_miss", 0.0), ("lambda_occ", -1.0),
                                          ("lambda_trans", float("nan")), ("clamping_min", 0.6),
                                          ("pretouch_miss_every", 0), ("early_stop", -1),
                                          ("threads", 0), ("threads", 65),
                                          ("prior_formula", "max"), ("insert_method", "gpu")])
def test_each_field_is_validated_by_name(field, value):
    with pytest.raises(ValueError, match=f"^{field} must be"):
        MapParams(**{field: value})


def test_map_takes_params_and_the_tree_uses_them():
    m = OccupancyMap(MapParams.preset("deployed"))
    m.insert_scan(np.array([[0.5, 0.0, 0.0]]), origin=(0.0, 0.0, 0.0))
    np.testing.assert_allclose(m.probability(np.array([[0.5, 0.0, 0.0], [0.25, 0.0, 0.0]])), [0.9, 0.2], atol=1e-6)


def test_fast_path_agrees_with_octomap_on_a_simulated_kinect_frame(press_frame):
    points, eye = press_frame
    assert np.isnan(points).any()  # the glass and the floor beyond the table return nothing
    reference = OccupancyMap(MapParams(insert_method="octomap"))
    ref_stats = reference.insert_scan(points, eye)
    fast = OccupancyMap(MapParams())
    stats = fast.insert_scan(points, eye)
    assert (ref_stats.method, stats.method) == ("octomap", "fast")
    assert stats.no_return == np.isnan(points[..., 0]).sum()
    c = OccupancyMap.compare(reference, fast)
    assert c.known_cells > 1_000_000
    assert c.agreement >= 0.995, c.counts
    # The occupied cells are the end cells in both maps.
    assert c.counts[2, 2] == stats.occupied_cells and c.counts[2, :2].sum() + c.counts[:2, 2].sum() == 0
    # The backward walks stay on OctoMap's ray lines (their fixed-point DDA can part from
    # OctoMap's float walk only on exact ties): hardly a cell is free that OctoMap left unknown.
    assert c.counts[0, 1] <= 1e-4 * c.known_cells, c.counts
    exact = OccupancyMap(MapParams(early_stop=0))
    exact.insert_scan(points, eye)
    assert OccupancyMap.compare(reference, exact).agreement == 1.0


def test_threads_default_to_one_and_one_or_two_give_the_same_exact_map(press_frame):
    points, eye = press_frame
    assert MapParams().threads == 1  # deterministic maps by default
    maps = []
    for threads in (1, 2):
        m = OccupancyMap(MapParams(early_stop=0, threads=threads))
        m.insert_scan(points, eye)
        maps.append(m)
    c = OccupancyMap.compare(*maps)
    assert c.agreement == 1.0 and c.known_cells > 1_000_000
    one = OccupancyMap(MapParams(threads=1))
    one.insert_scan(points, eye)
    two = OccupancyMap(MapParams(threads=2))
    two.insert_scan(points, eye)
    assert OccupancyMap.compare(one, two).agreement >= 0.999


def test_nan_rows_only_in_organized_clouds():
    m = OccupancyMap(MapParams())
    with pytest.raises(InputError, match="points must be finite .*NaN in row 1"):
        m.insert_scan(np.array([[0.5, 0.0, 0.0], [np.nan, 0.0, 0.0]]), origin=(0, 0, 0))
    organized = np.full((2, 2, 3), np.nan)
    organized[0, 0] = (0.5, 0.0, 0.0)
    s = m.insert_scan(organized, origin=(0, 0, 0))
    assert (s.points, s.no_return) == (1, 3)
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\) or \(H, W, 3\), got shape \(4,\)"):
        m.insert_scan(np.zeros(4), origin=(0, 0, 0))


def test_empty_and_all_nan_clouds_change_nothing():
    m = OccupancyMap(MapParams())
    s = m.insert_scan(np.zeros((0, 3)), origin=(0, 0, 0))
    assert (s.points, s.free_cells, m.leaf_count) == (0, 0, 0)
    s = m.insert_scan(np.full((4, 5, 3), np.nan), origin=(0, 0, 0))
    assert (s.points, s.no_return, m.leaf_count) == (0, 20, 0)
    with pytest.raises(ValueError, match="max_range must be None for an organized"):
        m.insert_scan(np.full((4, 5, 3), np.nan), origin=(0, 0, 0), max_range=2.0)
    with pytest.raises(ValueError, match="origin must have 3 coordinates"):
        m.insert_scan(np.zeros((1, 3)), origin=(0, 0))


def test_points_outside_the_key_range_are_an_input_error_naming_it():
    m = OccupancyMap(MapParams())
    with pytest.raises(InputError, match=r"points must be within OctoMap's key range \[-163.84, 163.84\) m"):
        m.insert_scan(np.array([[0.0, 0.0, 750.0]]), origin=(0, 0, 0))  # a table in millimetres
    assert m.leaf_count == 0
    with pytest.raises(InputError, match=r"unknown must be in \[0, 1\], got 5"):
        m.probability(np.zeros((1, 3)), unknown=5)


def test_insert_scan_from_four_threads_refuses_instead_of_corrupting(press_frame):
    points, eye = press_frame
    m = OccupancyMap(MapParams())
    outcomes, barrier = [], threading.Barrier(4)

    def worker():
        barrier.wait()
        for _ in range(2):
            try:
                m.insert_scan(points, eye)
                outcomes.append("ok")
            except ConcurrentUseError:
                outcomes.append("refused")

    threads = [threading.Thread(target=worker) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    n_ok = outcomes.count("ok")
    assert len(outcomes) == 8 and n_ok >= 1
    sequential = OccupancyMap(MapParams())
    for _ in range(n_ok):
        sequential.insert_scan(points, eye)
    assert OccupancyMap.compare(m, sequential).agreement == 1.0


def test_the_fast_path_stays_inside_its_key_box_on_the_real_frame():
    """Regression of a memory fault: a ray's float walk can step a cell past its endpoints'
    bounding box, and the fast path wrote outside its bitmaps (the heap broke a few frames
    later). Repeated insertions of the real frame now give the same map every time."""
    from pretouch.perception import KINECT_BOX_PCD, read_pcd

    cloud = read_pcd(KINECT_BOX_PCD)
    counts = set()
    for _ in range(4):
        m = OccupancyMap(MapParams())
        stats = m.insert_scan(cloud.points, cloud.sensor_origin)
        counts.add((stats.free_cells, stats.occupied_cells, m.leaf_count))
    assert len(counts) == 1


def test_fast_path_agrees_with_octomap_on_the_real_kinect_frame():
    """The real frame (272 k returns, scattered no-return holes): the default fast path keeps
    >= 99.5 % of the known cells in OctoMap's state, with the same occupied cells, and the
    real frame's NaN pixels are no-returns in both."""
    from pretouch.perception import KINECT_BOX_PCD, read_pcd

    cloud = read_pcd(KINECT_BOX_PCD)
    assert cloud.points.ndim == 3 and np.isnan(cloud.points[..., 0]).any()
    reference = OccupancyMap(MapParams(insert_method="octomap"))
    ref_stats = reference.insert_scan(cloud.points, cloud.sensor_origin)
    fast = OccupancyMap(MapParams())
    stats = fast.insert_scan(cloud.points, cloud.sensor_origin)
    assert (ref_stats.method, stats.method) == ("octomap", "fast")
    assert stats.no_return == ref_stats.no_return == np.isnan(cloud.points[..., 0]).sum()
    c = OccupancyMap.compare(reference, fast)
    assert c.known_cells > 1_000_000
    assert c.agreement >= 0.995, c.counts
    assert c.counts[2, 2] == stats.occupied_cells and c.counts[2, :2].sum() + c.counts[:2, 2].sum() == 0
    assert c.counts[0, 1] <= 1e-4 * c.known_cells, c.counts  # on OctoMap's ray lines


def test_table_frame_puts_the_table_at_z0_under_the_sensor():
    from pretouch.mapping.figures import table_frame

    # World table z = 0.75, sensor 0.70 m above it.
    t = table_frame([0.0, 0.0, 2.0, -1.5], [-0.75, 0.0, 1.45])
    np.testing.assert_allclose(t[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(t @ [-0.75, 0.0, 1.45, 1.0], [0.0, 0.0, 0.70, 1.0], atol=1e-12)
    # A camera frame (y down, z forward) looking 30 degrees down at a table 1 m away.
    rng = np.random.default_rng(0)
    a = np.radians(30.0)
    n = np.array([0.0, -np.cos(a), -np.sin(a)])  # table normal toward the camera at the origin
    d = 1.0  # n . p + d = 0 on the table, the camera 1 m above it
    t = table_frame(np.r_[-n, -d], [0.0, 0.0, 0.0])  # the opposite sign gives the same frame
    r = t[:3, :3]
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    u = rng.normal(size=(50, 3))
    on_table = u - (u @ n + d)[:, None] * n
    np.testing.assert_allclose((on_table @ r.T + t[:3, 3])[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(t @ [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(r[0], [1.0, 0.0, 0.0], atol=1e-12)  # the camera's x stays x
    with pytest.raises(InputError, match="sensor_origin must lie off the table plane"):
        table_frame([0.0, 0.0, 1.0, -0.75], [0.0, 0.0, 0.75])
    with pytest.raises(InputError, match="table must have a non-zero normal"):
        table_frame([0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="table must be 4 finite plane coefficients"):
        table_frame([0.0, 0.0, np.nan, 1.0], [0.0, 0.0, 0.0])


def test_fig5_2_draws_a_camera_frame_cloud_in_the_table_frame(tmp_path):
    from pretouch.mapping.figures import fig5_2, table_frame

    # A 6 x 6 cm patch of table 1 m below a camera looking straight down (camera z = down).
    g = np.linspace(-0.03, 0.03, 13)
    pts = np.array([[x, y, 1.0] for x in g for y in g])
    m = OccupancyMap(MapParams())
    m.insert_scan(pts, origin=(0.0, 0.0, 0.0))
    view = table_frame([0.0, 0.0, 1.0, -1.0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose((pts @ view[:3, :3].T + view[:3, 3])[:, 2], 0.0, atol=1e-12)
    out = fig5_2(tmp_path / "f.png", pts, m, [-0.05, -0.05, -0.02], [0.05, 0.05, 0.02], view=view)
    assert out.stat().st_size > 10_000
    with pytest.raises(ValueError, match=r"view must be a finite \(4, 4\) transform"):
        fig5_2(tmp_path / "g.png", pts, m, [-0.05, -0.05, -0.02], [0.05, 0.05, 0.02], view=np.eye(3))
