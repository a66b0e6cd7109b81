"""pretouch.grasping: the weighted-PCA box against numpy, the planner on boxes with known
best grasps, grasp stability on constructed clouds, parameters and bad input."""

import numpy as np
import pytest

from pretouch import grasping
from pretouch.errors import InputError


def box_cloud(sx, sy, sz, yaw=0.0, base=(0.6, 0.0, 0.75), step=0.005):
    """The five visible faces of a box on a regular grid (edges included), (N, 3) [m]."""
    def grid(a, b):
        u, v = np.meshgrid(np.linspace(0, a, round(a / step) + 1), np.linspace(0, b, round(b / step) + 1))
        return u.ravel(), v.ravel()
    faces = []
    u, v = grid(sx, sy)
    faces.append(np.c_[u - sx / 2, v - sy / 2, np.full_like(u, sz)])
    for s in (-1, 1):
        u, v = grid(sx, sz)
        faces.append(np.c_[u - sx / 2, np.full_like(u, s * sy / 2), v])
        u, v = grid(sy, sz)
        faces.append(np.c_[np.full_like(u, s * sx / 2), u - sy / 2, v])
    p = np.vstack(faces)
    c, s = np.cos(yaw), np.sin(yaw)
    return p @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T + np.asarray(base)


def yaw_error(a, b):
    d = abs(a - b) % np.pi
    return min(d, np.pi - d)


@pytest.mark.parametrize("seed", range(5))
def test_weighted_moments_match_numpy(seed):
    rng = np.random.default_rng(seed)
    p = rng.normal([0.5, -0.1, 0.8], [0.05, 0.02, 0.03], (500, 3))
    w = rng.uniform(0.5, 1.0, 500)
    m = grasping.weighted_xy_moments(p, w)
    np.testing.assert_allclose(m.mean, np.average(p[:, :2], axis=0, weights=w), rtol=0, atol=1e-15)
    np.testing.assert_allclose(m.covariance, np.cov(p[:, :2].T, aweights=w, bias=True), rtol=1e-12, atol=1e-18)


@pytest.mark.parametrize("seed", range(5))
def test_weighted_box_yaw_is_numpys_principal_axis(seed):
    rng = np.random.default_rng(100 + seed)
    yaw = rng.uniform(-np.pi, np.pi)
    p = box_cloud(0.16, 0.07, 0.1, yaw)
    w = rng.uniform(0.5, 1.0, len(p))
    b = grasping.find_object_box(p, w, trim_outliers=False)
    evals, evecs = np.linalg.eigh(np.cov(p[:, :2].T, aweights=w, bias=True))
    major = evecs[:, 1]
    assert yaw_error(b.yaw, np.arctan2(major[1], major[0])) < 1e-9
    np.testing.assert_allclose(b.eigenvalues, evals[::-1], rtol=1e-10)
    # The box of the object-frame points is the rotated cloud's extent.
    r = b.object_to_cloud[:3, :3]
    local = (p - b.object_to_cloud[:3, 3]) @ r
    np.testing.assert_allclose(b.dims, local.max(axis=0) - local.min(axis=0), atol=1e-12)
    np.testing.assert_allclose(b.min[:2], -b.max[:2], atol=1e-12)


def test_equal_weights_are_the_plain_pca():
    p = box_cloud(0.12, 0.05, 0.09, 0.8)
    a = grasping.find_object_box(p)
    b = grasping.find_object_box(p, np.full(len(p), 0.6))
    np.testing.assert_allclose(a.object_to_cloud, b.object_to_cloud, atol=1e-12)
    np.testing.assert_allclose(a.dims, b.dims, atol=1e-12)


def test_known_box_dimensions_and_yaw():
    b = grasping.find_object_box(box_cloud(0.2, 0.08, 0.1, 0.5, base=(0.6, 0.1, 0.75)))
    np.testing.assert_allclose(b.dims, [0.2, 0.08, 0.1], atol=1e-9)
    assert yaw_error(b.yaw, 0.5) < 1e-9
    assert b.table_height == pytest.approx(0.75)
    np.testing.assert_allclose(b.object_to_cloud[:3, 3], [0.6, 0.1, 0.75], atol=1e-9)


def reference_trim(local, f=0.02, empty=0.02, edge=0.005):
    """numpy transcription of the trim (docs/reference.md section 4) on object-frame points."""
    keep = local
    for dim in range(3):
        keep = keep[np.argsort(keep[:, dim], kind="stable")]
        v = keep[:, dim]
        n = len(v)
        ind = min(int(np.floor(n * (1 - f))), n - 1)
        if v[-1] - v[ind] > empty:
            cut = np.searchsorted(v, v[ind] + edge)
            if 0 < cut < n:
                keep = keep[:cut]
        if dim == 2:
            break
        v = keep[:, dim]
        n = len(v)
        ind = min(int(np.floor(n * f)), n - 1)
        if v[ind] - v[0] > empty:
            cut = np.searchsorted(v, v[ind] - edge)
            if 0 < cut < n:
                keep = keep[cut:]
    return keep


@pytest.mark.parametrize("seed", range(3))
def test_trim_matches_numpy_transcription(seed):
    rng = np.random.default_rng(seed)
    p = np.vstack([box_cloud(0.1, 0.06, 0.1), rng.uniform([0.45, -0.15, 0.75], [0.75, 0.15, 0.95], (8, 3))])
    b = grasping.find_object_box(p)
    off = grasping.find_object_box(p, trim_outliers=False)
    # Untrimmed object frame before the re-centring: same rotation, origin at the mean.
    r = off.object_to_cloud[:3, :3]
    origin = np.r_[np.mean(p[:, :2], axis=0), p[:, 2].min()]
    local = (p - origin) @ r
    ref = reference_trim(local)
    assert len(ref) == len(b.points)
    ref_lo, ref_hi = ref.min(axis=0), ref.max(axis=0)
    np.testing.assert_allclose(b.dims, ref_hi - ref_lo, atol=1e-12)


def test_trim_removes_a_stray_point():
    p = box_cloud(0.1, 0.06, 0.1)
    b = grasping.find_object_box(np.vstack([p, [0.6, 0.0, 0.95]]))
    np.testing.assert_allclose(b.dims, [0.1, 0.06, 0.1], atol=1e-9)
    assert len(b.points) == len(p)
    assert grasping.find_object_box(np.vstack([p, [0.6, 0.0, 0.95]]), trim_outliers=False).dims[2] == pytest.approx(0.2)


def test_tall_narrow_box_side_grasp_across_the_minor_axis():
    plan = grasping.plan_grasps(box_cloud(0.1, 0.05, 0.2, yaw=-0.3))
    best = plan.grasps[0]
    assert best.family == "side"
    minor = plan.box.object_to_cloud[:3, 1]
    assert abs(best.wrist[:3, 1] @ minor) == pytest.approx(1.0)
    assert best.wrist[2, 0] == pytest.approx(0.0, abs=1e-12)
    assert best.opening == pytest.approx(0.1)
    feats = grasping.features_array(plan)
    assert feats.shape == (len(plan.grasps), 9)
    assert (feats[:, grasping.FEATURE_NAMES.index("point_count")] > 15).all()


def test_flat_box_overhead_grasp():
    plan = grasping.plan_grasps(box_cloud(0.14, 0.06, 0.03, yaw=1.0))
    best = plan.grasps[0]
    assert best.family == "swept_overhead" and best.features.side_dist == 0  # centred, fingertips first
    np.testing.assert_allclose(best.wrist[:3, 0], [0, 0, -1], atol=1e-12)
    assert grasping.plan_grasps(box_cloud(0.14, 0.06, 0.03, yaw=1.0),
                                check_table_collisions=False).grasps[0].family == "centred_overhead"
    assert {g.family for g in plan.grasps} <= {"centred_overhead", "swept_overhead", "high_point"}


def test_empty_cloud_and_bad_parameters():
    with pytest.raises(InputError, match="points"):
        grasping.plan_grasps(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="points"):
        grasping.plan_grasps(np.zeros((5, 2)))
    with pytest.raises(InputError, match="palm_step"):
        grasping.plan_grasps(box_cloud(0.1, 0.05, 0.1), palm_step=-0.01)
    with pytest.raises(InputError, match="not_a_parameter"):
        grasping.planner_params(not_a_parameter=1)
    with pytest.raises(ValueError, match="weights"):
        grasping.plan_grasps(box_cloud(0.1, 0.05, 0.1), np.ones(3))
    with pytest.raises(ValueError, match="weights"):
        grasping.plan_grasps(box_cloud(0.1, 0.05, 0.1), np.ones(0))
    with pytest.raises(ValueError, match="weights"):
        grasping.find_object_box(box_cloud(0.1, 0.05, 0.1), np.full(len(box_cloud(0.1, 0.05, 0.1)), np.nan))
    assert len(grasping.plan_grasps(box_cloud(0.3, 0.2, 0.03)).grasps) == 0


def test_defaults_come_from_the_struct():
    p = grasping.planner_params()
    assert (p.backoff_depth_steps, p.min_good_grasp_points, p.palm_step, p.gripper_opening) == (8, 15, 0.005, 0.083)
    np.testing.assert_allclose(p.space_min, [0.138, -0.0405, -0.005])
    s = grasping.stability_params()
    assert (s.k, s.threshold) == (40, 0.7)
    d = grasping.stability_params(**grasping.DEPLOYED_STABILITY)
    assert (d.k, d.threshold) == (10, 0.9)
    base = grasping.planner_params(seed=4)
    derived = grasping.planner_params(base, side_step=0.01)
    assert (base.side_step, derived.side_step, derived.seed) == (0.02, 0.01, 4)


def test_determinism_and_seed():
    cloud = box_cloud(0.07, 0.05, 0.12, 0.3)
    a, b = grasping.plan_grasps(cloud, seed=1), grasping.plan_grasps(cloud, seed=1)
    assert len(a.grasps) == len(b.grasps)
    for x, y in zip(a.grasps, b.grasps):
        np.testing.assert_array_equal(x.wrist, y.wrist)
        assert x.quality == y.quality


def test_stability_closed_form_means():
    wrist = np.eye(4)
    wrist[:3, 3] = [0.45, 0.0, 0.8]
    pad_l = wrist[:3, 3] + [0.1615, 0.04, 0]
    pad_r = wrist[:3, 3] + [0.1615, -0.04, 0]
    rng = np.random.default_rng(3)
    def shell(c, n, r0, r1):
        d = rng.normal(size=(n, 3))
        return c + d / np.linalg.norm(d, axis=1)[:, None] * rng.uniform(r0, r1, n)[:, None]
    pts = np.vstack([shell(pad_l, 40, 0.0, 0.004), shell(pad_l, 30, 0.02, 0.03),
                     shell(pad_r, 40, 0.0, 0.004), shell(pad_r, 30, 0.02, 0.03)])
    pl = rng.uniform(0, 1, 40)
    pr = rng.uniform(0, 1, 40)
    probs = np.r_[pl, np.zeros(30), pr, np.ones(30)]
    s = grasping.grasp_stability(pts, probs, wrist)
    assert s.left.stability == pytest.approx(pl.mean(), abs=1e-12)
    assert s.right.stability == pytest.approx(pr.mean(), abs=1e-12)
    np.testing.assert_allclose(s.left.centroid, pts[:40].mean(axis=0), atol=1e-12)
    assert s.stable == (pl.mean() >= 0.7 and pr.mean() >= 0.7)
    np.testing.assert_allclose(s.left.probe_pose[:3, 3], s.left.centroid, atol=1e-12)
    np.testing.assert_allclose(s.left.direction, [0, -1, 0], atol=1e-12)
    # k = 10 (deployed): the 10 nearest.
    d = grasping.grasp_stability(pts, probs, wrist, **grasping.DEPLOYED_STABILITY)
    near = np.argsort(np.linalg.norm(pts - pad_l, axis=1))[:10]
    assert d.left.stability == pytest.approx(probs[near].mean(), abs=1e-12)
    assert sorted(d.left.neighbours) == sorted(near.tolist())


def test_probe_reach_uses_the_world_arm_model():
    # A grasp in front of the default right shoulder (-0.6, -0.188, 0.95), approaching along +x.
    wrist = np.eye(4)
    wrist[:3, 3] = [0.0, -0.2, 0.85]
    pts = box_cloud(0.05, 0.05, 0.1, base=(0.18, -0.2, 0.8))
    cs = grasping.ContactStability(pts, np.full(len(pts), 0.5))
    s = cs.evaluate(wrist)
    assert s.left.needs_probe and s.right.needs_probe
    ok, why = grasping.probe_reachable(s.left)
    assert ok, why
    far = s.left.probe_wrist.copy()
    far[0, 3] += 1.0
    assert "reach" in grasping.reach_check(far)
    ok, why = grasping.probe_reachable(s.left, max_reach=0.3)
    assert not ok and why


def test_stability_bad_input():
    with pytest.raises(InputError, match="probabilities"):
        grasping.ContactStability(np.zeros((3, 3)), np.array([0.1, 2.0, 0.3]))
    with pytest.raises(InputError, match="k"):
        grasping.stability_params(k=0)
    cs = grasping.ContactStability(np.zeros((3, 3)), np.full(3, 0.5))
    with pytest.raises(InputError, match="wrist"):
        cs.evaluate(np.ones((4, 4)))


def test_high_point_orthogonality_is_the_closed_form():
    # Straight-down grasps with wrist y toward the box axis: the angle to the nearest
    # object axis is the yaw of wrist y modulo pi/2; orthogonality = max(0, 1 - angle / (pi/6)).
    a, z = np.meshgrid(np.linspace(0, 2 * np.pi, 72, endpoint=False), np.linspace(0, 0.12, 25))
    side = np.c_[0.025 * np.cos(a.ravel()), 0.025 * np.sin(a.ravel()), z.ravel()]
    r, t = np.meshgrid(np.linspace(0.0025, 0.025, 10), np.linspace(0, 2 * np.pi, 36, endpoint=False))
    top = np.c_[r.ravel() * np.cos(t.ravel()), r.ravel() * np.sin(t.ravel()), np.full(r.size, 0.12)]
    plan = grasping.plan_grasps(np.vstack([side, top]) + [0.6, 0.0, 0.75], seed=5)
    inv = np.linalg.inv(plan.box.object_to_cloud)
    high = [g for g in plan.grasps if g.family == "high_point"]
    assert high
    seen = set()
    for g in high:
        y = (inv @ g.wrist)[:3, 1]
        a = np.arctan2(y[1], y[0]) % (np.pi / 2)
        a = min(a, np.pi / 2 - a)
        assert g.features.orthogonality == pytest.approx(max(0.0, 1 - a / (np.pi / 6)), abs=1e-9)
        seen.add(round(g.features.orthogonality, 3))
    assert len(seen) > 1  # not all trivially aligned


def test_module_example():
    import doctest
    assert doctest.testmod(grasping).failed == 0


def test_parameters_pickle_for_worker_processes():
    import copy
    import pickle
    p = grasping.planner_params(seed=9, side_step=0.01, box=grasping.box_params(edge_width=0.004))
    q = pickle.loads(pickle.dumps(p))
    assert (q.seed, q.side_step, q.box.edge_width) == (9, 0.01, 0.004)
    np.testing.assert_array_equal(q.space_max, p.space_max)
    cloud = box_cloud(0.07, 0.05, 0.12, 0.3)
    a, b = grasping.plan_grasps(cloud, params=p), grasping.plan_grasps(cloud, params=copy.deepcopy(p))
    assert [g.quality for g in a.grasps] == [g.quality for g in b.grasps]
    s = pickle.loads(pickle.dumps(grasping.stability_params(**grasping.DEPLOYED_STABILITY)))
    assert (s.k, s.threshold) == (10, 0.9)
