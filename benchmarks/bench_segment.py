"""Tabletop segmentation speed: the grid Euclidean clustering against PCL's, one core.

Reference in the same run: the same ``segment_tabletop`` with PCL's
EuclideanClusterExtraction (a FLANN kd-tree radius search per point) for both of its
clusterings, the table's patch and the objects. Frames: the simulated Kinect frame of
an Algorithm 1 trial scene (juice bottle, coffee press; ``trial_scene(kind, 0)``), a
random 6-object scene, and the real Kinect cloud ``KINECT_BOX_PCD``. Each frame is
segmented ``--repeats`` times by each path, interleaved; the figures are CPU ms medians
(``time.thread_time``; the call releases the GIL but runs on this thread). The results
are compared field by field and must be identical.
Run: ``python benchmarks/bench_segment.py [--repeats 15]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pretouch._core import perception as _p  # noqa: E402
from pretouch.experiments.ch5 import trial_scene  # noqa: E402
from pretouch.framework import SimulatedRobot  # noqa: E402
from pretouch.perception import KINECT_BOX_PCD, TabletopParams, read_pcd, segment_tabletop  # noqa: E402
from pretouch.world import random_scene  # noqa: E402


def frames():
    """(name, points (N, 3) [m], sensor origin [m]) of each benchmark frame."""
    out = []
    for kind in ("juice_bottle", "coffee_press"):
        f = SimulatedRobot(trial_scene(kind, 0), seed=0).capture()
        out.append((f"{kind} (simulated Kinect)", np.asarray(f.points), np.asarray(f.origin)))
    f = SimulatedRobot(random_scene(seed=3, n_objects=6), seed=3).capture()
    out.append(("random 6 objects (simulated Kinect)", np.asarray(f.points), np.asarray(f.origin)))
    cloud = read_pcd(KINECT_BOX_PCD)
    out.append(("KINECT_BOX_PCD (real Kinect)", np.asarray(cloud.points), None))
    return out


def same(a, b) -> bool:
    """Whether two segmentations agree exactly (plane, table points, objects, their order)."""
    if (a.has_table, a.reason, a.valid_points) != (b.has_table, b.reason, b.valid_points):
        return False
    ta, tb = a.table, b.table
    if ta.ransac_inliers != tb.ransac_inliers or not np.array_equal(ta.coefficients, tb.coefficients):
        return False
    if not (np.array_equal(ta.hull, tb.hull) and np.array_equal(ta.inliers, tb.inliers)):
        return False
    return len(a.objects) == len(b.objects) and all(
        np.array_equal(x.indices, y.indices) and np.array_equal(x.points, y.points)
        for x, y in zip(a.objects, b.objects))


def cpu_ms(fn) -> tuple[float, object]:
    t0 = time.thread_time()
    r = fn()
    return 1e3 * (time.thread_time() - t0), r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    params = TabletopParams()
    all_same = True
    print(f"{'frame':40s} {'points':>7s} {'objects':>7s} {'grid ms':>8s} {'PCL ms':>8s} {'ratio':>6s}  identical")
    for name, pts, origin in frames():
        kw = {} if origin is None else {"sensor_origin": origin}
        grid = lambda: segment_tabletop(pts, params, seed=0, **kw)  # noqa: E731
        ref = lambda: _p._segment_tabletop_pcl_clustering(pts, params, seed=0, **kw)  # noqa: E731
        ours, theirs = [], []
        grid(), ref()  # warm caches and allocators
        identical = True
        for _ in range(args.repeats):
            t, r_grid = cpu_ms(grid)
            ours.append(t)
            t, r_pcl = cpu_ms(ref)
            theirs.append(t)
            identical &= same(r_grid, r_pcl)
        all_same &= identical
        g, p = statistics.median(ours), statistics.median(theirs)
        print(f"{name:40s} {r_grid.valid_points:7d} {len(r_grid.objects):7d} {g:8.1f} {p:8.1f} {p / g:5.2f}x  "
              f"{'yes' if identical else 'NO'}")
    print("results identical to PCL's clustering on every frame and repeat" if all_same
          else "RESULTS DIFFER from PCL's clustering")
    if not all_same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
