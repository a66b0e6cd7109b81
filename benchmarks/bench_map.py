"""Map speed: one 640 x 480 Kinect frame into a 5 mm OctoMap, on 1 and 2 threads.

Reference in the same run: OctoMap's own ``OcTree::insertPointCloud`` on the same frame
(``MapParams(insert_method="octomap")``, one thread). Printed per frame: wall time of each
(median), its ratio to OctoMap, and the fast path's agreement with OctoMap (share of the
cells known to either map that are in the same state, occupied / free / unknown) for
``threads=1`` and ``threads=2``; then the priors' cost for one object beside the frame's. Frames: a simulated Kinect frame of the coffee-press scene, and a real Kinect cloud
(``data/clouds/kinect_box_on_table.pcd`` in the repository, or ``--pcd PATH``; camera frame,
origin at the PCD viewpoint) when present.
Run: ``python benchmarks/bench_map.py [--pcd PATH] [--repeat N]``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pretouch.mapping import MapParams, OccupancyMap  # noqa: E402
from pretouch.mapping.pipeline import simulated_inputs  # noqa: E402
from pretouch.world import KinectCamera, load_scene  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def wall_time(fn, repeat: int) -> float:
    """Median wall time of fn() [s] (CPU time would add the threads' times up)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def frame_figures(name: str, points: np.ndarray, origin: np.ndarray, repeat: int) -> dict:
    ref = OccupancyMap(MapParams(insert_method="octomap"))
    t0 = time.perf_counter()
    ref.insert_scan(points, origin)
    t_ref = time.perf_counter() - t0
    valid = int(np.isfinite(points[..., 0]).sum())
    print(f"{name}: {valid} valid points of {points.shape[0] * points.shape[1]}")
    print(f"  OctoMap insertPointCloud          {t_ref * 1e3:9.1f} ms/frame")
    out = {"octomap": t_ref}
    for threads in (1, 2):
        fast = OccupancyMap(MapParams(threads=threads))
        fast.insert_scan(points, origin)
        agreement = OccupancyMap.compare(ref, fast).agreement
        t_exact = wall_time(lambda: OccupancyMap(MapParams(early_stop=0, threads=threads)).insert_scan(points, origin),
                            max(1, repeat // 2))
        t_fast = wall_time(lambda: OccupancyMap(MapParams(threads=threads)).insert_scan(points, origin), repeat)
        print(f"  fast, {threads} thread(s), every ray in full {t_exact * 1e3:7.1f} ms/frame   x{t_ref / t_exact:5.1f}"
              "   agreement 100 % by construction")
        print(f"  fast, {threads} thread(s), default        {t_fast * 1e3:7.1f} ms/frame   x{t_ref / t_fast:5.1f}"
              f"   agreement {agreement * 100:.3f} %")
        out[threads] = {"fast": t_fast, "exact": t_exact, "agreement": agreement}
    print(f"  2 threads / 1 thread (default): {out[2]['fast'] / out[1]['fast']:.2f}")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    from pretouch.perception import KINECT_BOX_PCD, read_pcd

    ap.add_argument("--pcd", default=KINECT_BOX_PCD, help="a PCD cloud (default: the packaged real frame)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    scene = load_scene(ROOT / "scenes" / "coffee_press.toml")
    frame = KinectCamera().capture(scene.build_world(), scene.camera_pose(), seed=1)
    inputs = simulated_inputs(scene, frame, target=0)
    sim = frame_figures("simulated Kinect, coffee press", inputs.points, inputs.origin, args.repeat)

    def priors():
        m = OccupancyMap(MapParams())
        m.insert_scan(inputs.points, inputs.origin)
        t0 = time.perf_counter()
        m.apply_occlusion_prior(inputs.origin, inputs.table, inputs.object_points)
        m.apply_transparency_prior(inputs.origin, inputs.table, inputs.object_points, inputs.shadow_points)
        return time.perf_counter() - t0

    t_priors = float(np.median([priors() for _ in range(args.repeat)]))
    print(f"  priors for the press ({len(inputs.object_points)} object, {len(inputs.shadow_points)} shadow points)"
          f" {t_priors * 1e3:7.1f} ms = {t_priors / sim[2]['fast']:.2f} of the 2-thread frame")

    pcd = Path(args.pcd)
    cloud = read_pcd(pcd)
    points = cloud.points
    if points.ndim == 2:
        print(f"{pcd}: unorganized cloud; the fast path walks every ray in full")
        points = points[None]
    frame_figures(f"real Kinect cloud {pcd.name}", points, cloud.sensor_origin, args.repeat)
    print(f"Wall times (median); the machine's load moves them (os.getloadavg: {os.getloadavg()[0]:.1f}, "
          f"{os.cpu_count()} CPUs). The 50 ms goal is for the default fast path.")


if __name__ == "__main__":
    main()
