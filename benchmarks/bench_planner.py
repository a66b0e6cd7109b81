"""Cluster grasp planner speed on a 5,000-point cluster, one core.

Reference in the same run: a numpy transcription of the box (PCA, trim, re-centring) and
of the depth searches of every deterministic candidate family (centred overhead, side,
swept overhead), vectorized over the points at each gripper pose, as a Python planner
would be written. Its candidate count and poses are checked against the core's (run with
the high-point grasps off, the seeded family the transcription leaves out); the speed-up
is the ratio of times. The full planner (with high-point grasps) is timed too.

Then one Algorithm 1 round on a bottle trial's final map (thesis preset, seed 0): the
object's cells by the box query (docs/decisions.md S3) against the whole map's cloud
filtered in numpy (the loop before it, checked cell for cell), the weighted plan and the
kd-tree of ContactStability, in CPU time.
Run: ``python benchmarks/bench_planner.py [--no-round]``.
"""

from __future__ import annotations

import os
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pretouch import grasping  # noqa: E402


def cluster(n=5000, seed=0):
    """A bottle-like cluster: points on the side and top of an elliptic cylinder (0.08 m by
    0.06 m, 0.2 m tall) at (0.6, -0.1) on a table at 0.75 m, the side seen over 216
    degrees (as from one camera), 1 mm noise."""
    rng = np.random.default_rng(seed)
    r, h = 0.03, 0.2
    top = n // 6
    a = rng.uniform(-0.6 * np.pi, 0.6 * np.pi, n - top)
    side = np.c_[4 / 3 * r * np.cos(a), r * np.sin(a), rng.uniform(0, h, n - top)]
    rr, aa = r * np.sqrt(rng.uniform(0, 1, top)), rng.uniform(0, 2 * np.pi, top)
    cap = np.c_[4 / 3 * rr * np.cos(aa), rr * np.sin(aa), np.full(top, h)]
    return np.vstack([side, cap]) + [0.6, -0.1, 0.75] + rng.normal(0, 0.001, (n, 3))


class NumpyPlanner:
    """The box and the depth searches, transcribed with numpy (default parameters)."""

    def __init__(self, p: grasping.PlannerParams):
        self.p = p
        inner, outer = p.model_opening / 2, p.model_opening / 2 + 0.033
        self.boxes = [np.array([[0.04, -0.0755, -0.026], [0.138, 0.0755, 0.026]]),
                      np.array([[0.138, inner, -0.0115], [0.185, outer, 0.0115]]),
                      np.array([[0.138, -outer, -0.0115], [0.185, -inner, 0.0115]])]
        self.space = np.array([p.space_min, p.space_max])
        self.corners = np.array([[b[i, 0], b[j, 1], b[k, 2]] for b in self.boxes
                                 for i in (0, 1) for j in (0, 1) for k in (0, 1)])

    def box(self, pts):
        zmin = pts[:, 2].min()
        mean = pts[:, :2].mean(axis=0)
        evals, evecs = np.linalg.eigh(np.cov(pts[:, :2].T, bias=True))
        major = evecs[:, 1] * (1 if evecs[0, 1] > 0 or (evecs[0, 1] == 0 and evecs[1, 1] >= 0) else -1)
        rot = np.array([[major[0], -major[1], 0], [major[1], major[0], 0], [0, 0, 1]])
        local = (pts - np.r_[mean, zmin]) @ rot
        for dim in range(3):
            local = local[np.argsort(local[:, dim], kind="stable")]
            v, n = local[:, dim], len(local)
            ind = min(int(n * 0.98), n - 1)
            if v[-1] - v[ind] > 0.02:
                cut = np.searchsorted(v, v[ind] + 0.005)
                if 0 < cut < n:
                    local = local[:cut]
            if dim < 2:
                v, n = local[:, dim], len(local)
                ind = min(int(n * 0.02), n - 1)
                if v[ind] - v[0] > 0.02:
                    cut = np.searchsorted(v, v[ind] - 0.005)
                    if 0 < cut < n:
                        local = local[cut:]
        lo, hi = local.min(axis=0), local.max(axis=0)
        shift = np.r_[(lo[:2] + hi[:2]) / 2, 0]
        return local - shift, lo - shift, hi - shift

    def check(self, pts, r, t):
        if (self.corners @ r.T + t)[:, 2].min() < -self.p.table_tolerance:
            return -1, 0  # through the table
        q = (pts - t) @ r
        coll = sum(int(np.all((q > b[0]) & (q < b[1]), axis=1).sum()) for b in self.boxes)
        space = int(np.all((q > self.space[0]) & (q < self.space[1]), axis=1).sum())
        return space, coll

    def along_palm(self, pts, r, t, max_depth):
        good, moved, t = [], 0.0, t.copy()
        while True:
            space, coll = self.check(pts, r, t)
            if space < 0 or coll > 0:
                break
            if space > self.p.min_good_grasp_points:
                good.append(t.copy())
            t += r[:, 0] * self.p.palm_step
            moved += self.p.palm_step
            if moved > max_depth:
                break
        return good[-self.p.backoff_depth_steps:]

    def along(self, pts, r, t, axis, lo, hi, max_depth, max_side=None, omit_center=False):
        out, dist, pos_done, neg_done = [], 0.0, False, False
        while not (pos_done and neg_done):
            if not pos_done and not (dist == 0 and omit_center):
                tt = t.copy()
                tt[axis] += dist
                out += self.along_palm(pts, r, tt, max_depth)
            if dist != 0 and not neg_done:
                tt = t.copy()
                tt[axis] -= dist
                out += self.along_palm(pts, r, tt, max_depth)
            dist += self.p.side_step
            if max_side is not None and dist > max_side:
                break
            neg_done = neg_done or t[axis] - dist < lo[axis] + self.p.min_edge_distance
            pos_done = pos_done or t[axis] + dist > hi[axis] - self.p.min_edge_distance
        return out

    def plan(self, cloud):
        return self.search(*self.box(cloud))

    def search(self, pts, lo, hi):
        p = self.p
        dims = hi - lo
        max_depth = dims.max() / 2 + p.depth_margin
        fits = (p.gripper_opening - dims) > 0
        top_y = np.array([[0, 0, -1], [0, -1, 0], [-1, 0, 0]], float)
        top_x = np.array([[0, -1, 0], [0, 0, 1], [-1, 0, 0]], float)
        found, yc, xc = [], False, False
        z = hi[2] + p.wrist_to_palm
        if fits[1]:
            g = self.along(pts, top_y, np.r_[0, 0, z], 0, lo, hi, max_depth, max_side=0.0)
            found += g
            yc = bool(g)
        if fits[0]:
            g = self.along(pts, top_x, np.r_[0, 0, z], 1, lo, hi, max_depth, max_side=0.0)
            found += g
            xc = bool(g)
        if dims[2] > p.height_good_for_side_grasps:
            sz = max(hi[2] / 2, p.side_grasp_start_height)
            sx, sy = hi[0] + p.wrist_to_palm, hi[1] + p.wrist_to_palm
            if fits[1]:
                found += self.along(pts, np.array([[-1, 0, 0], [0, -1, 0], [0, 0, 1]], float), np.r_[sx, 0, sz], 2, lo, hi, max_depth)
                found += self.along(pts, np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], float), np.r_[-sx, 0, sz], 2, lo, hi, max_depth)
            if fits[0]:
                found += self.along(pts, np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float), np.r_[0, -sy, sz], 2, lo, hi, max_depth)
                found += self.along(pts, np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]], float), np.r_[0, sy, sz], 2, lo, hi, max_depth)
        z = hi[2] + p.wrist_to_fingertip_center
        found += self.along(pts, top_y, np.r_[0, 0, z], 0, lo, hi, max_depth, omit_center=yc)
        found += self.along(pts, top_x, np.r_[0, 0, z], 1, lo, hi, max_depth, omit_center=xc)
        return found, dims


def best_of(f, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    """Prints the times and the ratio; raises AssertionError if the two planners disagree."""
    cloud = cluster()
    params = grasping.planner_params(include_high_point_grasps=False)
    full = grasping.planner_params()
    ref = NumpyPlanner(params)
    t_np, (found, dims) = best_of(lambda: ref.plan(cloud), 5)
    t_core, plan = best_of(lambda: grasping.plan_grasps(cloud, params=params), 20)
    t_full, plan_full = best_of(lambda: grasping.plan_grasps(cloud, params=full), 20)
    weights = np.random.default_rng(1).uniform(0.5, 1.0, len(cloud))
    t_weighted, _ = best_of(lambda: grasping.plan_grasps(cloud, weights, params=full), 20)
    # The check: the same box, and on the core's box points (which differ from numpy's by
    # rounding, and a point on a palm face at 1e-17 decides a collision) the same poses.
    np.testing.assert_allclose(dims, plan.box.dims, atol=1e-12)
    same, _ = ref.search(plan.box.points, plan.box.min, plan.box.max)
    inv = np.linalg.inv(plan.box.object_to_cloud)
    core = sorted(tuple(np.round((inv @ g.wrist)[:3, 3], 9)) for g in plan.grasps)
    assert core == sorted(tuple(np.round(t, 9)) for t in same), (len(core), len(same))
    print(f"cluster: {len(cloud)} points, box {np.round(plan.box.dims, 4).tolist()} m, "
          f"{len(plan.grasps)} candidates from {plan.poses_checked} gripper poses (numpy: the same poses)")
    print(f"numpy transcription (box + depth searches): {1e3 * t_np:8.2f} ms")
    print(f"core, same families:                        {1e3 * t_core:8.2f} ms   speed-up x{t_np / t_core:.1f}")
    print(f"core, full planner (+ high points, {len(plan_full.grasps)} candidates): {1e3 * t_full:8.2f} ms")
    print(f"core, full planner, probabilistic cloud:    {1e3 * t_weighted:8.2f} ms")


def cpu_best_of(f, n):
    best, out = float("inf"), None
    for _ in range(n):
        t0 = time.process_time()
        out = f()
        best = min(best, time.process_time() - t0)
    return best, out


def per_round() -> None:
    """One round's cloud, plan and stability build on a bottle trial's final map."""
    from pretouch.experiments.ch5 import trial_scene
    from pretouch.framework import FrameworkParams, SimulatedRobot, loop, run_framework

    calls = []
    original = loop.object_cloud

    def spy(cloud, *args):  # keeps the loop's map and arguments (the map is updated in place)
        calls.append((cloud, args))
        return original(cloud, *args)

    loop.object_cloud = spy
    try:
        params = FrameworkParams.preset("thesis")
        trace = run_framework(SimulatedRobot(trial_scene("juice_bottle", 0), seed=0), params)
    finally:
        loop.object_cloud = original
    occ, args = calls[-1]
    t_old, (c_old, p_old) = cpu_best_of(lambda: original(occ.probabilistic_cloud(), *args), 20)
    t_new, (c_new, p_new) = cpu_best_of(lambda: original(occ, *args), 20)
    np.testing.assert_array_equal(c_old, c_new)
    np.testing.assert_array_equal(p_old, p_new)
    t_plan, plan = cpu_best_of(lambda: grasping.plan_grasps(c_new, p_new, params.planner), 20)
    t_stab, _ = cpu_best_of(lambda: grasping.ContactStability(c_new, p_new, params.stability), 20)
    print(f"bottle trial (seed 0, {len(calls)} rounds, {trace.probes} probes): final map "
          f"{len(occ.probabilistic_cloud())} cells above the threshold, the object's {len(c_new)}")
    print(f"object cells, whole cloud + numpy filter:   {1e3 * t_old:8.2f} ms")
    print(f"object cells, box query (the same cells):   {1e3 * t_new:8.2f} ms   speed-up x{t_old / t_new:.1f}")
    print(f"weighted plan ({len(plan.grasps)} candidates, {plan.poses_checked} poses):  {1e3 * t_plan:8.2f} ms")
    print(f"ContactStability (kd-tree):                 {1e3 * t_stab:8.2f} ms")


if __name__ == "__main__":
    import sys

    main()
    if "--no-round" not in sys.argv[1:]:
        per_round()
