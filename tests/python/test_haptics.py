"""pretouch.haptics from Python: defaults from C++, keyword params, closed forms through the
binding, NaN safety, inserts from a Python thread during the loop (the GIL is released),
the workspace map, the simulated device, the CSV replay, and a property test of the
proxy's invariants on random clouds and walks."""

import math
import threading

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from pretouch import haptics as H
from pretouch._core import haptics as _h
from pretouch.errors import InputError


def test_proxy_params_defaults_are_the_structs():
    want = _h.ProxyParams()
    got = H.proxy_params()
    for name in ("radius", "stiffness", "damping", "force_limit", "max_step", "max_iterations"):
        assert getattr(got, name) == getattr(want, name)
    assert H.HapticRenderer().params.radius == want.radius


@pytest.mark.parametrize("name, value", [("radius", 0.0), ("force_limit", 0.0), ("stiffness", math.nan),
                                         ("damping", -1.0), ("max_step", 0.0), ("max_iterations", 0)])
def test_bad_params_are_named(name, value):
    with pytest.raises(InputError, match=rf"^{name} must be"):
        H.proxy_params(**{name: value})


def test_proxy_params_pickle_by_fields():
    import pickle
    p = H.proxy_params(radius=0.004, damping=0.5)
    q = pickle.loads(pickle.dumps(p))
    assert (q.radius, q.damping, q.stiffness) == (0.004, 0.5, p.stiffness)


def test_unknown_param_is_named():
    with pytest.raises(InputError, match="stifness is not a proxy parameter"):
        H.proxy_params(stifness=1.0)


def test_one_sphere_closed_form_through_the_binding():
    p = H.proxy_params(damping=0.0, force_limit=100.0)
    r = H.HapticRenderer(p)
    assert r.insert(np.zeros((1, 3))) == 1
    r.update([0.004, 0.0, 0.004], 1e-3)
    hip = np.array([0.0004, -0.0002, 0.0012])
    for _ in range(200):
        s = r.update(hip, 1e-3)
    expected = p.radius * hip / np.linalg.norm(hip)
    np.testing.assert_allclose(s.proxy, expected, atol=1e-8)
    np.testing.assert_allclose(s.force, p.stiffness * (expected - hip), atol=1e-5)
    assert s.valid and s.active_constraints == 1


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_hip_gives_zero_force(bad):
    r = H.HapticRenderer()
    r.insert([[0.0, 0.0, 0.0]])
    r.update([0.0, 0.0, 0.01], 1e-3)
    held = np.array(r.update([0.0, 0.0, 0.001], 1e-3).proxy)
    s = r.update([bad, 0.0, 0.0], 1e-3)
    assert not s.valid
    assert np.all(np.asarray(s.force) == 0.0)
    np.testing.assert_array_equal(s.proxy, held)


def test_bad_cloud_points_are_refused_by_name_and_duplicates_merged():
    r = H.HapticRenderer()
    with pytest.raises(InputError, match="points must be finite.*column 1"):
        r.insert([[0.0, 0.0, 0.0], [math.nan, 0.0, 0.0]])
    assert len(r.cloud) == 0
    assert r.insert([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.01, 0.0, 0.0]]) == 2
    with pytest.raises(ValueError, match="points must have shape"):
        r.insert(np.zeros((4, 2)))
    with pytest.raises(InputError, match="dt must be"):
        r.update([0.0, 0.0, 0.0], 0.0)


def test_hash_nearest_matches_brute_force_and_numpy():
    rng = np.random.default_rng(5)
    pts = rng.normal(0, 0.05, (3000, 3))
    c = H.SphereCloud(0.003)
    c.insert(pts)
    for q in rng.normal(0, 0.1, (100, 3)):
        i, d = c.nearest(q)
        j, e = c.nearest_brute_force(q)
        k = int(np.argmin(np.linalg.norm(pts - q, axis=1)))
        assert i == j == k and d == pytest.approx(np.linalg.norm(pts[k] - q), abs=1e-15) and d == e


def test_inserts_from_a_python_thread_while_the_loop_runs():
    p = H.proxy_params(damping=0.0, force_limit=100.0)
    r = H.HapticRenderer(p)
    started = threading.Event()
    wall = np.array([[0.02, y, z] for y in np.arange(-0.01, 0.0105, 0.001) for z in np.arange(-0.01, 0.0105, 0.001)])

    def inserter():
        started.wait()
        for row in wall:                      # one point per call, as pretouch points arrive
            r.insert(row[None, :])

    t = threading.Thread(target=inserter)
    t.start()
    hips = np.column_stack([np.linspace(0.0, 0.01, 3000), np.zeros(3000), np.zeros(3000)])
    r.update(hips[0], 1e-3)
    started.set()
    durations = r.time_updates(hips, 1e-3, 0.0)   # GIL released: the thread runs meanwhile
    t.join()
    assert durations.shape == (3000,) and np.all(durations > 0)
    assert len(r.cloud) == len(wall)
    for x in np.linspace(0.01, 0.03, 100):
        s = r.update([x, 0.0, 0.0], 1e-3)
    assert s.proxy[0] == pytest.approx(0.02 - p.radius, abs=1e-6)


def test_workspace_maps_and_validates():
    ws = H.Workspace(scale=2.0, offset=[0.5, 0.0, 0.8], force_scale=0.5)
    np.testing.assert_allclose(ws.to_world([0.1, -0.05, 0.0]), [0.7, -0.1, 0.8])
    np.testing.assert_allclose(ws.to_device(ws.to_world([0.01, 0.02, 0.03])), [0.01, 0.02, 0.03])
    np.testing.assert_allclose(ws.force_to_device([2.0, 0.0, -1.0]), [1.0, 0.0, -0.5])
    with pytest.raises(InputError, match="scale must be"):
        H.Workspace(scale=0.0)
    with pytest.raises(InputError, match="offset must be finite"):
        H.Workspace(offset=[0.0, math.nan, 0.0])


def test_simulated_hand_pressing_on_a_plane_balances_spring_against_spring():
    # The hand aims 2 mm below a plane of spheres: at rest the hand spring and the coupling
    # spring are in series, so the stylus sits where k_h (aim - x) + k (proxy - x) = 0.
    p = H.proxy_params(damping=0.0, force_limit=100.0)
    r = H.HapticRenderer(p)
    g = np.arange(-0.02, 0.0201, 0.001)
    r.insert(np.array([[x, y, 0.0] for x in g for y in g]))
    dev = H.SimulatedDevice(lambda t: np.array([0.0, 0.0, 0.01 - min(t, 0.2) / 0.2 * 0.011]),
                            hand_stiffness=300.0, hand_damping=3.0)
    log = H.run(r, dev, 1.0)
    assert log.hip.shape == (1000, 3) and log.valid.all()
    z_proxy = log.proxy[-1, 2]
    assert p.radius - 1e-4 < z_proxy <= p.radius + 1e-9       # on the union (at a grid point: r)
    aim = -0.001
    x_rest = (300.0 * aim + p.stiffness * z_proxy) / (300.0 + p.stiffness)
    assert log.hip[-1, 2] == pytest.approx(x_rest, abs=2e-5)
    assert log.force[-1, 2] == pytest.approx(p.stiffness * (z_proxy - x_rest), rel=0.02)
    assert np.all(np.isfinite(log.force))


def test_csv_replay_round_trip_and_dropout(tmp_path):
    t = np.linspace(0.0, 0.1, 11)
    pos = np.column_stack([np.linspace(0, 0.01, 11), np.zeros(11), np.full(11, 0.01)])
    pos[5] = np.nan                                            # a dropout in the recording
    path = tmp_path / "traj.csv"
    H.write_trajectory_csv(path, t, pos)
    dev = H.CsvReplayDevice(path)
    assert dev.duration == pytest.approx(0.1)
    r = H.HapticRenderer()
    log = H.run(r, dev, 0.1)
    assert len(dev.forces) == 100
    assert not log.valid.all() and log.valid[:40].all()
    assert np.all(np.isfinite(log.force))
    np.testing.assert_allclose(log.hip[20], [0.002, 0.0, 0.01], atol=1e-12)


def test_csv_replay_bad_files(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,x,y,z\n0,0,0,0\n")
    with pytest.raises(InputError, match="header must be t,x,y,z"):
        H.CsvReplayDevice(bad)
    bad.write_text("t,x,y,z\n0,0,0,0\n0,1,1,1\n")
    with pytest.raises(InputError, match="strictly increasing"):
        H.CsvReplayDevice(bad)
    with pytest.raises(InputError, match="path cannot be read"):
        H.CsvReplayDevice(tmp_path / "missing.csv")


def test_run_refuses_a_non_device():
    with pytest.raises(InputError, match="device must have"):
        H.run(H.HapticRenderer(), object(), 0.01)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 400), spread=st.floats(0.002, 0.03),
       jump=st.floats(1e-4, 0.02))
def test_proxy_never_enters_a_sphere_and_forces_stay_bounded(seed, n, spread, jump):
    # Random clouds and random HIP walks (steps up to 2 cm, NaN dropouts): the proxy keeps
    # out of every sphere, forces are finite and within the limit.
    rng = np.random.default_rng(seed)
    p = H.proxy_params(max_step=0.05)
    r = H.HapticRenderer(p)
    cloud = rng.uniform(-spread, spread, (n, 3))
    r.insert(cloud)
    hip = np.array([0.0, 0.0, spread + 0.01])
    r.update(hip, 1e-3)
    for i in range(150):
        hip = np.clip(hip + rng.normal(0, jump, 3), -2 * spread - 0.01, 2 * spread + 0.01)
        s = r.update([math.nan, 0, 0] if i % 37 == 36 else hip, 1e-3)
        f = np.asarray(s.force)
        assert np.all(np.isfinite(f)) and np.linalg.norm(f) <= p.force_limit * (1 + 1e-12)
        clearance = np.min(np.linalg.norm(r.cloud.points - np.asarray(s.proxy), axis=1))
        assert clearance >= p.radius * (1 - 1e-9) or not r.has_proxy
