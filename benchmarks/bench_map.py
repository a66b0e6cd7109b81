"""Map speed: one 640 x 480 Kinect frame into a 5 mm OctoMap, one core.

Reference in the same run: OctoMap's own ``OcTree::insertPointCloud`` on the same frame
(``MapParams(insert_method="octomap")``). Printed per frame: time of both, their ratio, and
the fast path's agreement with OctoMap (share of the cells known to either map that are in
the same state, occupied / free / unknown); then the priors' cost for one object beside the
frame's. Frames: a simulated Kinect frame of the coffee-press scene, and a real Kinect cloud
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


def cpu_time(fn, repeat: int) -> float:
    """Median process CPU time of fn() [s] (one thread: CPU time is one core's time)."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return float(np.median(times))


def frame_figures(name: str, points: np.ndarray, origin: np.ndarray, repeat: int) -> dict:
    ref = OccupancyMap(MapParams(insert_method="octomap"))
    t0 = time.process_time()
    ref.insert_scan(points, origin)
    t_ref = time.process_time() - t0
    fast = OccupancyMap(MapParams())
    fast.insert_scan(points, origin)
    agreement = OccupancyMap.compare(ref, fast).agreement
    t_fast = cpu_time(lambda: OccupancyMap(MapParams()).insert_scan(points, origin), repeat)
    t_exact = cpu_time(lambda: OccupancyMap(MapParams(early_stop=0)).insert_scan(points, origin), max(1, repeat // 2))
    valid = int(np.isfinite(points[..., 0]).sum())
    print(f"{name}: {valid} valid points of {points.shape[0] * points.shape[1]}")
    print(f"  OctoMap insertPointCloud  {t_ref * 1e3:9.1f} ms/frame")
    print(f"  fast (every ray in full)  {t_exact * 1e3:9.1f} ms/frame   x{t_ref / t_exact:5.1f}   agreement 100 % by construction")
    print(f"  fast (default)            {t_fast * 1e3:9.1f} ms/frame   x{t_ref / t_fast:5.1f}   "
          f"agreement {agreement * 100:.3f} %")
    return {"octomap": t_ref, "fast": t_fast, "exact": t_exact, "agreement": agreement}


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
        t0 = time.process_time()
        m.apply_occlusion_prior(inputs.origin, inputs.table, inputs.object_points)
        m.apply_transparency_prior(inputs.origin, inputs.table, inputs.object_points, inputs.shadow_points)
        return time.process_time() - t0

    t_priors = float(np.median([priors() for _ in range(args.repeat)]))
    print(f"  priors for the press ({len(inputs.object_points)} object, {len(inputs.shadow_points)} shadow points)"
          f" {t_priors * 1e3:7.1f} ms = {t_priors / sim['fast']:.2f} of the frame")

    pcd = Path(args.pcd)
    cloud = read_pcd(pcd)
    points = cloud.points
    if points.ndim == 2:
        print(f"{pcd}: unorganized cloud; the fast path walks every ray in full")
        points = points[None]
    frame_figures(f"real Kinect cloud {pcd.name}", points, cloud.sensor_origin, args.repeat)
    print("Times are one core's CPU time (median); the 50 ms goal is for the default fast path.")


if __name__ == "__main__":
    main()
