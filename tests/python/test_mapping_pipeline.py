"""pretouch.mapping: pretouch probes from the world's approach motion, the pipeline with
priors, coverage against the true volume, files and figures."""

from pathlib import Path

import numpy as np
import pytest

from pretouch.mapping import MapParams, OccupancyMap
from pretouch.mapping.coverage import coverage, object_cells
from pretouch.mapping.figures import fig5_2, fig5_5
from pretouch.mapping.pipeline import build_map, simulated_inputs
from pretouch.mapping.probe import cavity_distance, insert_probe, pipe_distance, probe_readings
from pretouch.world import KinectCamera, PipeAudioModel, SeashellSensor, approach, grasp_pose, load_scene, parse_scene

SCENES = Path(__file__).resolve().parents[2] / "scenes"
Z = 0.80  # 5 cm above the 0.75 m table


def _logodds(p):
    return np.log(p / (1 - p))


@pytest.fixture(scope="module")
def probe():
    """The left fingertip's pipe slides in -y toward a 6 cm box's +y face (y = 0.03 m) from 20 mm."""
    world = parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.06, 0.1], "material": "plastic",
                                      "position": [0.0, 0.0]}]}).build_world()
    wrist = grasp_pose([-0.012, 0.03 + 0.02 - 0.045, Z], [1, 0, 0], [0, 1, 0])
    motion = approach(world, wrist, [0, -1, 0], sensors=[SeashellSensor(model=PipeAudioModel())],
                      max_distance=0.03, seed=1)
    return world, motion, probe_readings(motion, world)


def test_probe_readings_follow_the_pipe_opening(probe):
    world, motion, r = probe
    assert motion.stop_reason == "seashell" and r.detected[-1] and not r.detected[:-1].any()
    np.testing.assert_allclose(r.axes, np.tile([0, -1, 0], (len(r.axes), 1)), atol=1e-9)
    gap = r.origins[:, 1] - 0.03  # the opening's distance to the face
    # It stops where the fingertip cavity's f0 falls below the 9,500 Hz threshold (about
    # 2.3-2.7 mm before a plastic face, docs/decisions.md 21), within a reading's travel.
    assert gap[0] > 0.015 and 1.5e-3 < gap[-1] < 3.0e-3
    # The detection's distance through the generic calibration (the same cavity facing a
    # large rigid face: a robot does not know the material) is within 1 mm of the true gap:
    # the plastic face's absorption lowers f0 by about 0.5 mm's worth, a tenth of a cell.
    assert abs(r.distances[-1] - gap[-1]) < 1.0e-3
    assert np.isinf(cavity_distance()(np.array([20000.0]))[0])
    assert np.isinf(pipe_distance()(np.array([20000.0]))[0])
    assert cavity_distance()(np.array([0.5]))[0] == 0.0 and np.isnan(cavity_distance()(np.array([np.nan]))[0])


def test_a_probe_raises_the_cells_at_the_face_and_lowers_the_cells_before(probe):
    world, motion, r = probe
    m = OccupancyMap(MapParams())
    stats = insert_probe(m, r)
    assert stats.detections == 1 and stats.hit_updates == 1
    x, z = r.origins[-1, 0], r.origins[-1, 2]
    hit = r.origins[-1] + r.axes[-1] * r.distances[-1]
    assert m.probability(hit[None])[0] > 0.5
    before = np.array([[x, y, z] for y in np.arange(0.037, 0.048, 0.005)])
    assert np.all(m.probability(before) < 0.5)
    # Closed form for one cell far from the face: one miss per reading whose 4 mm segment
    # [y - 4 mm, y] (walked in -y) reaches into the cell [40, 45) mm.
    k = np.floor(0.0425 / 0.005)
    n = int(np.sum((np.floor((r.origins[:, 1] - 0.004) / 0.005) <= k) & (np.floor(r.origins[:, 1] / 0.005) >= k)
                   & ~r.detected))
    assert n > 10
    expected = 1 / (1 + np.exp(-max(n * _logodds(0.48), _logodds(0.1192))))
    np.testing.assert_allclose(m.probability(np.array([[x, 0.0425, z]]))[0], expected, atol=1e-4)


@pytest.fixture(scope="module")
def press():
    scene = load_scene(SCENES / "coffee_press.toml")
    world = scene.build_world()
    frame = KinectCamera().capture(world, scene.camera_pose(), seed=1)
    inputs = simulated_inputs(scene, frame, target=0)
    result = build_map(inputs.points, inputs.origin, inputs.table, inputs.object_points, inputs.shadow_points,
                       keep_before=True)
    return scene, world, inputs, result


def test_pipeline_priors_extend_the_press_into_its_glass(press):
    scene, world, inputs, result = press
    assert result.scan.method == "fast" and result.occlusion.cells > 0 and result.transparency.cells > 0
    assert set(result.seconds) == {"scan", "occlusion", "transparency", "total"}
    truth = object_cells(world, 0, 0.005)
    before = coverage(result.before, truth, scene.table_height)
    after = coverage(result.map, truth, scene.table_height)
    # The Kinect sees only the opaque base and handle; the priors add cells inside the glass.
    assert after.recall > 3 * before.recall
    assert after.hits > before.hits
    # Above the base (z > 0.765 m) inside the beaker, the map now holds occupied cells.
    c = result.map.probabilistic_cloud().centers
    inner = (np.hypot(c[:, 0] - 0.05, c[:, 1]) < 0.04) & (c[:, 2] > 0.77) & (c[:, 2] < 0.9)
    assert inner.sum() > 50


def test_object_cells_of_a_box_are_its_closed_form_count():
    world = parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.04, 0.05], "position": [0.0, 0.0]}]}
                        ).build_world()
    cells = object_cells(world, 0, 0.005)
    assert len(cells) == 12 * 8 * 10  # cell-aligned faces: every centre inside, none outside
    m = OccupancyMap(MapParams())
    for c in cells[::2]:
        m.add_log_odds(c, _logodds(0.7))
    cov = coverage(m, cells, table_height=0.75)
    # The table's layer (centres at z = 0.7525 m) is left out of both: 12 x 8 x 9 true cells.
    set_above = int(np.sum(cells[::2, 2] > 0.755))
    assert cov.true_cells == 864 and cov.hits == set_above == cov.occupied_cells
    assert cov.recall == set_above / 864 and cov.precision == 1.0
    with pytest.raises(ValueError, match="index must be in"):
        object_cells(world, 3, 0.005)


def test_files_keep_what_they_promise(tmp_path, press):
    m = press[3].map
    m.write_full(str(tmp_path / "m.ot"))
    m.write_binary(str(tmp_path / "m.bt"))
    full, binary = OccupancyMap.read_full(str(tmp_path / "m.ot")), OccupancyMap.read_binary(str(tmp_path / "m.bt"))
    cloud = m.probabilistic_cloud()
    sample = cloud.centers[:: max(1, len(cloud) // 200)]
    np.testing.assert_allclose(full.probability(sample), m.probability(sample), atol=1e-6)
    assert len(np.unique(binary.probability(sample).round(4))) == 1  # occupied, probabilities lost
    assert len(m.probabilistic_cloud(0.5, True)) >= len(cloud)
    assert np.all(cloud.probability > 0.5)
    with pytest.raises(ValueError, match="threshold must be in"):
        m.probabilistic_cloud(1.5)
    with pytest.raises(ValueError, match="path must be an OctoMap full"):
        OccupancyMap.read_full(str(tmp_path / "m.bt"))


def test_figures_are_written(tmp_path, press, probe):
    scene, world, inputs, result = press
    lo, hi = np.array([-0.05, -0.1, 0.74]), np.array([0.15, 0.1, 0.97])
    assert fig5_2(tmp_path / "fig5_2.png", inputs.points, result.map, lo, hi).stat().st_size > 10_000
    w, motion, r = probe
    before = OccupancyMap(MapParams())
    before.insert_scan(np.array([[0.0, 0.03, Z]]), origin=(0.0, 0.5, Z))  # the face seen by a beam
    after = OccupancyMap(MapParams())
    after.insert_scan(np.array([[0.0, 0.03, Z]]), origin=(0.0, 0.5, Z))
    insert_probe(after, r)
    out = fig5_5(tmp_path / "fig5_5.png", before, after, r, r.origins.min(0) - 0.01, r.origins.max(0) + 0.01)
    assert out.stat().st_size > 10_000


def _s_m_after_one_probe(probe, params, k, p0=0.6):
    """s_m (eq. 5.3: the mean occupancy of the k cloud points nearest the pad centre) before
    and after the probe's readings, on a constructed map: the box's +y face layer of cells
    (y in [25, 30) mm, 6 cm x 10 cm) at p0, a stand-in for the priors' uncertain cells. The
    pad centre is the detection point."""
    _, _, r = probe
    m = OccupancyMap(params)
    for x in np.arange(-0.0275, 0.03, 0.005):
        for z in np.arange(0.7525, 0.85, 0.005):
            m.add_log_odds((x, 0.0275, z), _logodds(p0))
    hit = r.origins[-1] + r.axes[-1] * r.distances[-1]

    def s_m():
        c = m.probabilistic_cloud()
        near = np.argsort(np.linalg.norm(c.centers - hit, axis=1), kind="stable")[:k]
        return float(c.probability[near].mean())

    before = s_m()
    insert_probe(m, r)
    return before, s_m()


def test_the_deployed_spread_moves_s_m_more_than_the_single_cell_model(probe):
    """What one detection does to s_m with k = 40 and 10 (docs/mapping.md, pretouch spread):
    the text's single-cell model moves it by about (p_hit' - p0) / k; the deployed spread
    raises the cells around the detection as well."""
    thesis = MapParams()
    deployed = MapParams.preset("deployed")
    single = MapParams.preset("deployed")
    single.pretouch_spread = "none"
    gains = {}
    for name, params in (("thesis", thesis), ("deployed, no spread", single), ("deployed", deployed)):
        for k in (40, 10):
            before, after = _s_m_after_one_probe(probe, params, k)
            gains[name, k] = after - before
            print(f"{name:22s} k={k:2d}: s_m {before:.3f} -> {after:.3f} ({after - before:+.3f})")
    # Single cell: the detection's cell goes from 0.6 to at most the clamp, one of k.
    for k in (40, 10):
        assert gains["thesis", k] < (0.971 - 0.6) / k + 1e-9
        assert gains["deployed, no spread", k] < (0.97 - 0.6) / k + 1e-9
        assert gains["deployed", k] > 3 * gains["deployed, no spread", k]
    assert gains["deployed", 10] > gains["deployed", 40]


def test_pretouch_spread_is_a_validated_named_field():
    assert MapParams().pretouch_spread == "none"
    d = MapParams.preset("deployed")
    assert (d.pretouch_spread, d.pretouch_spread_length) == ("deployed_rays", 0.015)
    assert (d.pretouch_spread_lambda_hit, d.pretouch_spread_lambda_miss) == (20.0, 40.0)
    with pytest.raises(ValueError, match="^pretouch_spread must be"):
        MapParams(pretouch_spread="cone")
    with pytest.raises(ValueError, match="^pretouch_spread_length must be"):
        MapParams(pretouch_spread_length=0.0)
