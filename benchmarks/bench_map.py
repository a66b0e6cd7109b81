"""Map speed: one 640 x 480 Kinect frame into a 5 mm OctoMap, per insertion method.

Reference in the same run: OctoMap's own ``OcTree::insertPointCloud`` on the same frame
(``MapParams(insert_method="octomap")``). Printed per frame and method: the median CPU time
of the process (``time.process_time``: all its threads, so a second thread's work counts)
and the median wall time of ``insert_scan`` into a new map (building and freeing the maps
are outside the clock, for every method), each as ms per frame and as a ratio to
OctoMap's, and the method's agreement with OctoMap (share of the cells known to either map
that are in the same state, occupied / free / unknown); then the priors' cost for one
object against the frame's. The development machine is shared, so wall time moves with its load (printed);
CPU time moves less. Frames: a simulated Kinect frame of the coffee-press scene and the
packaged real Kinect cloud (``pretouch.perception.KINECT_BOX_PCD``, or ``--pcd PATH``;
camera frame, origin at the PCD viewpoint).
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
GOAL_MS = 50.0  # one frame on one core (chapter 5 speed goal)

METHODS = (
    ("fast, every ray in full (early_stop=0)", dict(early_stop=0)),
    ("fast, default, 1 thread", dict(threads=1)),
    ("fast, default, 2 threads", dict(threads=2)),
)


def timed(make, insert, repeat: int) -> tuple[float, float]:
    """Median (CPU, wall) seconds of insert(m) over `repeat` new maps m = make().

    The clock covers the insertion only: the maps are built before and freed after all the
    runs, as for OctoMap's reference. Freeing a frame's tree (~0.4 M nodes: 7 / 13 ms on
    the two frames) between runs would also leave its chunks in the allocator's free lists,
    which the next run's first large allocation consolidates; a map that takes frame after
    frame sees neither."""
    maps = [make() for _ in range(repeat)]
    cpu, wall = [], []
    for m in maps:
        c0, t0 = time.process_time(), time.perf_counter()
        insert(m)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - t0)
    del maps
    return float(np.median(cpu)), float(np.median(wall))


def frame_figures(name: str, points: np.ndarray, origin: np.ndarray, repeat: int) -> dict:
    ref = OccupancyMap(MapParams(insert_method="octomap"))
    c0, t0 = time.process_time(), time.perf_counter()
    ref.insert_scan(points, origin)
    ref_cpu, ref_wall = time.process_time() - c0, time.perf_counter() - t0
    valid = int(np.isfinite(points[..., 0]).sum())
    print(f"{name}: {valid} valid points of {points.shape[0] * points.shape[1]}")
    print(f"  {'method':42s} {'CPU ms':>8s} {'x OctoMap':>9s} {'wall ms':>8s} {'x OctoMap':>9s}  agreement")
    print(f"  {'OctoMap insertPointCloud (1 run)':42s} {ref_cpu * 1e3:8.1f} {'':9s} {ref_wall * 1e3:8.1f}")
    out = {"octomap": (ref_cpu, ref_wall)}
    for label, kw in METHODS:
        m = OccupancyMap(MapParams(**kw))
        m.insert_scan(points, origin)
        agreement = OccupancyMap.compare(ref, m).agreement
        cpu, wall = timed(lambda kw=kw: OccupancyMap(MapParams(**kw)), lambda m: m.insert_scan(points, origin), repeat)
        print(f"  {label:42s} {cpu * 1e3:8.1f} {ref_cpu / cpu:9.1f} {wall * 1e3:8.1f} {ref_wall / wall:9.1f}"
              f"  {agreement * 100:.3f} %")
        out[label] = (cpu, wall, agreement)
    cpu1 = out["fast, default, 1 thread"][0]
    print(f"  default, 1 thread: {cpu1 * 1e3:.1f} ms CPU per frame against the {GOAL_MS:.0f} ms goal: "
          f"{'met' if cpu1 * 1e3 <= GOAL_MS else 'not met'}")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    from pretouch.perception import KINECT_BOX_PCD, read_pcd

    ap.add_argument("--pcd", default=KINECT_BOX_PCD, help="a PCD cloud (default: the packaged real frame)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat must be >= 1, got {args.repeat}")

    scene = load_scene(ROOT / "scenes" / "coffee_press.toml")
    frame = KinectCamera().capture(scene.build_world(), scene.camera_pose(), seed=1)
    inputs = simulated_inputs(scene, frame, target=0)
    sim = frame_figures("simulated Kinect, coffee press", inputs.points, inputs.origin, args.repeat)

    def priors():
        m = OccupancyMap(MapParams())
        m.insert_scan(inputs.points, inputs.origin)
        c0, t0 = time.process_time(), time.perf_counter()
        m.apply_occlusion_prior(inputs.origin, inputs.table, inputs.object_points)
        m.apply_transparency_prior(inputs.origin, inputs.table, inputs.object_points, inputs.shadow_points)
        return time.process_time() - c0, time.perf_counter() - t0

    runs = [priors() for _ in range(args.repeat)]
    p_cpu, p_wall = (float(np.median([r[i] for r in runs])) for i in (0, 1))
    f_cpu, f_wall = sim["fast, default, 1 thread"][:2]
    print(f"  priors for the press ({len(inputs.object_points)} object, {len(inputs.shadow_points)} shadow points):"
          f" {p_cpu * 1e3:.1f} ms CPU = {p_cpu / f_cpu:.2f} of the frame's, {p_wall * 1e3:.1f} ms wall ="
          f" {p_wall / f_wall:.2f}")

    pcd = Path(args.pcd)
    cloud = read_pcd(pcd)
    points = cloud.points
    if points.ndim == 2:
        print(f"{pcd}: unorganized cloud; the fast path walks every ray in full")
        points = points[None]
    frame_figures(f"real Kinect cloud {pcd.name}", points, cloud.sensor_origin, args.repeat)
    print(f"Medians of {args.repeat} runs (OctoMap: 1). Load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} CPUs: wall time includes waiting for a core.")


if __name__ == "__main__":
    main()
