"""Haptic update time on a 300,000-point cloud with pretouch points streaming in, one core.

The cloud: a Kinect-like tabletop (a 1.0 m x 1.0 m table sampled every 2 mm) and a
0.3 m x 0.2 m x 0.25 m box on it (faces every 1.5 mm), 1 mm noise, 300,000 points in all.
The HIP: 5 s at 1 kHz exploring the box's front face as in thesis Fig. 6.3 -- along the
top edge, then back down the diagonal -- 2 mm inside the forbidden radius (the proxy in
contact all along) after an approach through free space. The loop runs in C++ paced by
a 1 kHz clock with the GIL released, while a Python thread inserts 4 pretouch points on
the face every 50 ms (the sensor's ~20 Hz). Reported: the update's p50 / p99 / max.

Reference in the same run: a brute-force nearest-point search over the same cloud (the
least a proxy without a spatial index must do each tick), timed at the trajectory's
points; the ratio is brute-force p50 / update p50. Goal: update p99 <= 100 us.
Run: ``python benchmarks/bench_haptics.py``.
"""

from __future__ import annotations

import os
import threading
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pretouch import haptics  # noqa: E402

TABLE_Z = 0.75
BOX_MIN = np.array([0.45, -0.15, TABLE_Z])
BOX_MAX = np.array([0.65, 0.15, TABLE_Z + 0.25])


def scene(n=300_000, seed=0):
    rng = np.random.default_rng(seed)
    g = np.arange(-0.5, 0.5, 0.002) + 0.5
    tx, ty = np.meshgrid(g, g - 0.5, indexing="ij")
    table = np.c_[tx.ravel(), ty.ravel(), np.full(tx.size, TABLE_Z)]
    on_box = (table[:, 0] > BOX_MIN[0]) & (table[:, 0] < BOX_MAX[0]) & (np.abs(table[:, 1]) < BOX_MAX[1])
    table = table[~on_box]
    faces = []
    s = 0.0015
    ys, zs = np.arange(BOX_MIN[1], BOX_MAX[1], s), np.arange(BOX_MIN[2], BOX_MAX[2], s)
    yy, zz = np.meshgrid(ys, zs, indexing="ij")
    faces.append(np.c_[np.full(yy.size, BOX_MIN[0]), yy.ravel(), zz.ravel()])          # front (x min)
    xs = np.arange(BOX_MIN[0], BOX_MAX[0], s)
    xx, zz = np.meshgrid(xs, zs, indexing="ij")
    faces.append(np.c_[xx.ravel(), np.full(xx.size, BOX_MIN[1]), zz.ravel()])          # side
    xx, yy = np.meshgrid(xs, ys, indexing="ij")
    faces.append(np.c_[xx.ravel(), yy.ravel(), np.full(xx.size, BOX_MAX[2])])          # top
    pts = np.vstack([table] + faces)
    pts = pts[rng.permutation(len(pts))[:n]] if len(pts) > n else pts
    pts = np.vstack([pts, rng.uniform([0, -0.5, TABLE_Z - 0.3], [1, 0.5, TABLE_Z], (n - len(pts), 3))])
    return pts + rng.normal(0, 0.001, pts.shape)


def trajectory(radius, seconds=5.0, rate=1000.0):
    """Approach, then the Fig. 6.3 path on the front face (x = BOX_MIN x), 2 mm deep."""
    n = int(seconds * rate)
    depth_x = BOX_MIN[0] - radius + 0.002
    top = BOX_MAX[2] - 0.02
    knots = np.array([[BOX_MIN[0] - 0.08, 0.10, top], [depth_x, 0.10, top], [depth_x, -0.10, top],
                      [depth_x, 0.10, TABLE_Z + 0.02]])
    seg = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(knots, axis=0), axis=1))]
    s = np.linspace(0, seg[-1], n)
    return np.column_stack([np.interp(s, seg, knots[:, k]) for k in range(3)])


def main():
    params = haptics.proxy_params()
    r = haptics.HapticRenderer(params)
    cloud = scene()
    t0 = time.perf_counter()
    r.insert(cloud)
    load_s = time.perf_counter() - t0
    hips = trajectory(params.radius)
    rng = np.random.default_rng(1)
    stop = threading.Event()
    inserted = [0]

    def pretouch_stream():
        while not stop.wait(0.05):
            y, z = rng.uniform(-0.1, 0.1), rng.uniform(TABLE_Z + 0.02, BOX_MAX[2] - 0.02)
            pts = np.c_[np.full(4, BOX_MIN[0]), y + rng.normal(0, 0.003, 4), z + rng.normal(0, 0.003, 4)]
            inserted[0] += r.insert(pts)

    r.update(hips[0], 1e-3)
    th = threading.Thread(target=pretouch_stream)
    th.start()
    ns = r.time_updates(hips, 1e-3, 1e-3)
    stop.set()
    th.join()
    us = ns / 1e3
    final = r.update(hips[-1], 1e-3)

    # Reference: brute-force nearest point at 200 of the trajectory's points.
    probe = hips[:: len(hips) // 200][:200]
    brute = []
    for q in probe:
        t = time.perf_counter_ns()
        r.cloud.nearest_brute_force(q)
        brute.append((time.perf_counter_ns() - t) / 1e3)
    hashed = []
    for q in probe:
        t = time.perf_counter_ns()
        r.cloud.nearest(q)
        hashed.append((time.perf_counter_ns() - t) / 1e3)
    p50, p99, mx = np.percentile(us, 50), np.percentile(us, 99), us.max()
    b50 = float(np.median(brute))
    print(f"haptics: cloud {len(cloud)} points (hash load {load_s:.2f} s), {len(us)} updates at 1 kHz, "
          f"{inserted[0]} pretouch points inserted meanwhile; final contact: {final.active_constraints} spheres, "
          f"separation {final.separation * 1e3:.2f} mm")
    print(f"haptics: update p50 {p50:.1f} us, p99 {p99:.1f} us, max {mx:.1f} us "
          f"(goal p99 <= 100 us: {'met' if p99 <= 100 else 'NOT met'})")
    print(f"haptics: brute-force nearest p50 {b50:.0f} us, hash nearest p50 {np.median(hashed):.1f} us; "
          f"brute-force / update p50 = {b50 / p50:.0f}x")


if __name__ == "__main__":
    main()
