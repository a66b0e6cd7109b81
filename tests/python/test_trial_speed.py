"""The framework trial's speed-ups give the same answers: the range-gated probe of
SimulatedRobot (docs/decisions.md S1) and the audio path's bit-for-bit shortcuts."""

import os
import tempfile
from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from pretouch.framework import SimulatedRobot
from pretouch.framework.robot import derive_seed, tabulated_cavity_distance
from pretouch.mapping import MapParams, OccupancyMap
from pretouch.mapping.probe import insert_probe, probe_readings
from pretouch.world import SeashellSensor, approach, grasp_pose, parse_scene
from pretouch.world.sensors import SENSING_RANGE

# A 6 cm plastic box; the left fingertip's pipe 25 mm from its +y face (y = 0.03 m),
# moving -y: the gate skips the first 15 mm (75 readings of 0.2 mm).
SCENE = parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.06, 0.1], "material": "plastic",
                                  "position": [0.0, 0.0]}]})
WRIST = grasp_pose([-0.012, 0.03 + 0.025 - 0.045, 0.80], [1, 0, 0], [0, 1, 0])
DIRECTION = np.array([0.0, -1.0, 0.0])
OPENING, LENGTH = 0.09, 0.03


def _probe(seed, sensing_range=SENSING_RANGE):
    # The pad-mounted pipe (the geometry above); the gate is the same for the tip's (F20).
    robot = SimulatedRobot(SCENE, seed=seed, sensing_range=sensing_range, seashell_mount="pad")
    return robot.probe(WRIST, DIRECTION, True, OPENING, max_distance=LENGTH)


def _map_bytes(readings):
    m = OccupancyMap(MapParams())
    insert_probe(m, readings)
    fd, path = tempfile.mkstemp(suffix=".ot")
    os.close(fd)
    try:
        m.write_full(path)
        with open(path, "rb") as f:
            return f.read()
    finally:
        os.remove(path)


def test_gate_off_reproduces_the_ungated_readings_exactly():
    got = _probe(2, sensing_range=None)
    # What SimulatedRobot.probe computed before the gate: the whole path's readings.
    world = SCENE.build_world()
    motion = approach(world, WRIST, DIRECTION, max_distance=LENGTH, opening=OPENING,
                      sensors=[SeashellSensor.preset("thesis", left=True)], stop_on=("seashell",),
                      seed=derive_seed(2, 1, 0))
    want = probe_readings(motion, world, opening=OPENING, left=True, distance_model=tabulated_cavity_distance())
    assert got.stop_reason == motion.stop_reason == "seashell" and got.travel == motion.travel
    for name in ("origins", "axes", "detected", "distances", "time", "frequency"):
        np.testing.assert_array_equal(getattr(got.readings, name), getattr(want, name), err_msg=name)
    assert not np.isnan(got.readings.frequency).any()


def test_gated_probe_gives_the_ungated_map_update():
    # The gate emits the readings it skips as misses at their kinematic poses (S1). Seed 4:
    # the structure of a gated probe's log against the ungated run's, then the map update of
    # the ungated readings with their first k in the gate's form (not detected, distance
    # inf, frequency NaN), which must be the ungated update cell for cell: a miss does not
    # depend on the reading's distance. (The two runs' later readings differ, their noise
    # coming from other draws, so whole logs agree only where their stops happen to fall
    # on the same reading.)
    on, off = _probe(4), _probe(4, sensing_range=None)
    skipped = np.isnan(on.readings.frequency)
    k = int(skipped.sum())
    assert k == 75 and skipped[:k].all() and not skipped[k:].any()
    # The skipped stretch: the ungated run read free space there (no false positive), at
    # the same poses and times on the same reading grid.
    assert not off.readings.detected[:k].any() and not on.readings.detected[:k].any()
    np.testing.assert_allclose(on.readings.origins[:k], off.readings.origins[:k], rtol=0, atol=1e-12)
    np.testing.assert_allclose(on.readings.axes[:k], off.readings.axes[:k], rtol=0, atol=1e-12)
    np.testing.assert_allclose(on.readings.time[:k], off.readings.time[:k], rtol=0, atol=1e-12)
    assert np.isinf(on.readings.distances[:k]).all()
    # The gap at the first skipped reading's end is beyond the gate; at the last, within
    # one reading of it.
    gap = on.readings.origins[:, 1] - 0.03
    assert gap[k - 1] > SENSING_RANGE and gap[k] < SENSING_RANGE + 0.5e-3
    assert on.stop_reason == off.stop_reason == "seashell"
    assert np.isfinite(off.readings.distances[:k]).any()  # the ungated stretch has readings to drop
    distances, frequency = off.readings.distances.copy(), off.readings.frequency.copy()
    distances[:k], frequency[:k] = np.inf, np.nan
    gated_form = replace(off.readings, distances=distances, frequency=frequency)
    assert _map_bytes(gated_form) == _map_bytes(off.readings)


def test_gated_probe_stops_where_the_ungated_one_does_over_seeds():
    # The gate changes the simulated readings' noise draws (their streams start at the
    # gate), so the stop is the same in distribution: 12 seeds each, two-sample tests on
    # the number of readings to the detection (the map's misses before it).
    n_on, n_off = [], []
    for seed in range(12):
        on, off = _probe(seed), _probe(seed, sensing_range=None)
        assert on.stop_reason == off.stop_reason == "seashell"
        n_on.append(len(on.readings.detected))
        n_off.append(len(off.readings.detected))
    assert stats.mannwhitneyu(n_on, n_off).pvalue > 0.01
    assert stats.ks_2samp(n_on, n_off).pvalue > 0.01
    # And the mean stops within three readings (0.6 mm) of each other.
    assert abs(np.mean(n_on) - np.mean(n_off)) < 3.0


def test_bad_gate_parameters_are_refused_by_name():
    with pytest.raises(ValueError, match="sensing_range"):
        SimulatedRobot(SCENE, sensing_range=0.0)
    world = SCENE.build_world()
    motion = approach(world, WRIST, DIRECTION, max_distance=0.005, opening=OPENING,
                      sensors=[SeashellSensor.preset("thesis")], seed=0)
    with pytest.raises(ValueError, match="reading_period"):
        probe_readings(motion, world, reading_period=0.0)


def test_shaped_noise_is_the_same_from_a_cached_filter_an_evicted_one_and_another_thread():
    import threading

    from pretouch._core import sim as core_sim

    # Knots no other test uses: the first call designs the filter, the second reuses it;
    # eight other filters evict it, so the third designs it again.
    f, p = [311.0, 937.0, 5003.0], [2e-9, 7e-10, 3e-11]
    first = core_sim.shaped_noise(f, p, 9000, 44100.0, 17)
    again = core_sim.shaped_noise(f, p, 9000, 44100.0, 17)
    for i in range(8):
        core_sim.shaped_noise([100.0 + i, 4000.0], [1e-9, 1e-10], 10, 44100.0, i)
    evicted = core_sim.shaped_noise(f, p, 9000, 44100.0, 17)
    box = {}
    t = threading.Thread(target=lambda: box.setdefault("x", core_sim.shaped_noise(f, p, 9000, 44100.0, 17)))
    t.start()
    t.join()
    for other in (again, evicted, box["x"]):
        np.testing.assert_array_equal(first, other)
    # A shorter render is the longer one's start (the filter's state does not leak
    # from one call into the next).
    np.testing.assert_array_equal(core_sim.shaped_noise(f, p, 1000, 44100.0, 17), first[:1000])
    # And it is the noise asked for: a different seed, different samples.
    assert not np.array_equal(core_sim.shaped_noise(f, p, 9000, 44100.0, 18), first)


def test_seashell_geometry_track_is_the_pose_by_pose_geometry():
    from pretouch._core import world as core_world

    world, gripper = SCENE.build_world(), core_world.Gripper()
    # A sweep from free space onto the face and past it, and a pose facing nothing.
    wrists = np.repeat(WRIST[None], 40, axis=0)
    wrists[:, 1, 3] -= np.linspace(0.0, 0.03, 40)
    wrists[-1, 1, 3] = 1.0
    track = core_world.seashell_geometry_track(world, gripper, wrists, OPENING, True, disk_rings=3)
    assert len(track) == 40
    for i, w in enumerate(wrists):
        g = core_world.seashell_geometry(world, gripper, w, OPENING, True, disk_rings=3)
        for name in ("distance_mean", "distance_min", "distance_center", "hit_fraction", "object", "part",
                     "obstacle_radius", "absorption", "porosity"):
            assert getattr(track, name)[i] == getattr(g, name) or (
                np.isinf(getattr(g, name)) and np.isinf(getattr(track, name)[i])), (name, i)
        np.testing.assert_array_equal(track.origin[i], g.origin)
        np.testing.assert_array_equal(track.direction[i], g.direction)
    assert np.isfinite(track.distance_mean[:-1]).any() and np.isinf(track.distance_mean[-1])
    bad = wrists.copy()
    bad[3, 0, 0] = 2.0
    with pytest.raises(ValueError, match=r"wrists\[3\]"):
        core_world.seashell_geometry_track(world, gripper, bad, OPENING, True)
    with pytest.raises(ValueError, match="wrists"):
        core_world.seashell_geometry_track(world, gripper, wrists[0], OPENING, True)


def test_chain_cavity_response_is_the_acoustics_transfer_function_bit_for_bit():
    # The chain evaluates H(f) from per-frequency tables (wall loss, wavenumber, (ka)^2)
    # built once per grid; on a rigid face it must be acoustics' transfer function, value
    # for value (the tables copy its arithmetic).
    from pretouch import sim
    from pretouch._core import acoustics as core_acoustics
    from pretouch._core import sim as core_sim

    config = sim.SensorModel()._native()
    assert config.material.absorption == 0.0
    freqs = np.concatenate([np.arange(513) * 44100.0 / 1024, [3.3, 9876.5, 21000.0]])
    for h in (5e-5, 1e-3, 3e-3, 0.01, 0.2, np.inf):
        got = core_sim.cavity_response(config, freqs, h)
        want = core_acoustics.transfer_function(config.pipe, freqs, h, config.obstacle_radius,
                                                config.extra_attenuation)
        np.testing.assert_array_equal(got, want, err_msg=f"h = {h}")
    with pytest.raises(ValueError, match="frequencies"):
        core_sim.cavity_response(config, [-1.0], 3e-3)


def test_camera_frames_do_not_depend_on_earlier_captures_or_the_thread():
    # The capture's scratch buffers are kept per thread between frames: a frame after a
    # smaller camera's, a different scene's and in another thread is the same frame.
    import threading

    from pretouch.world import KinectCamera

    world, pose = SCENE.build_world(), SCENE.camera_pose()
    big, small = KinectCamera(), KinectCamera(width=64, height=48, cx=32.0, cy=24.0)
    first = big.capture(world, pose, seed=5)
    small.capture(parse_scene({"objects": [{"kind": "paper_box", "position": [0.05, 0.02]}]}).build_world(),
                  pose, seed=6)
    again = big.capture(world, pose, seed=5)
    box = {}
    t = threading.Thread(target=lambda: box.setdefault("f", big.capture(world, pose, seed=5)))
    t.start()
    t.join()
    for other in (again, box["f"]):
        np.testing.assert_array_equal(other.points, first.points)
        np.testing.assert_array_equal(other.status, first.status)
        np.testing.assert_array_equal(other.labels, first.labels)
    assert np.isfinite(first.points).any() and (first.labels == 0).any()
