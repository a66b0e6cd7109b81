"""Depth-camera speed: frames per second of a 10-object scene, one core.

Reference in the same run: a vectorized numpy Moller-Trumbore ray caster (every ray
against every triangle, the brute force a pure-Python project would write) on a sample of
the same camera rays; its first-hit distances are checked against Embree's, and the
speed-up is the ratio of rays per second. Run: ``python benchmarks/bench_camera.py``.
"""

from __future__ import annotations

import os
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pretouch.world import KinectCamera, random_scene  # noqa: E402


def numpy_first_hits(origin, dirs, tris):
    """First-hit distance per ray (inf when none): (R, 3) directions, (T, 3, 3) triangles."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    e1, e2 = b - a, c - a
    out = np.full(len(dirs), np.inf)
    for s in range(0, len(dirs), 256):
        d = dirs[s:s + 256, None, :]
        p = np.cross(d, e2[None])
        det = np.einsum("rtk,tk->rt", p, e1)
        inv = np.where(np.abs(det) > 1e-12, 1.0 / np.where(det == 0, 1, det), 0.0)
        tv = origin - a
        u = np.einsum("rtk,tk->rt", p, tv) * inv
        q = np.cross(tv, e1)
        v = np.einsum("rk,tk->rt", d[:, 0], q) * inv
        t = np.einsum("tk,tk->t", e2, q)[None] * inv
        ok = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        out[s:s + 256] = np.where(ok, t, np.inf).min(axis=1)
    return out


def main() -> None:
    scene = random_scene(seed=11, n_objects=10, target="coffee_press")
    world = scene.build_world()
    cam = KinectCamera()
    pose = scene.camera_pose()
    cam.capture(world, pose, 0)  # builds the BVH
    n = 30
    t0 = time.perf_counter()
    for k in range(n):
        frame = cam.capture(world, pose, k)
    dt = (time.perf_counter() - t0) / n
    rays = 640 * 480
    tris = []
    for o in range(-1, world.object_count):
        for p in range(1 if o < 0 else world.part_count(o)):
            v, t = world.world_mesh(o, p)
            tris.append(v[t])
    tris = np.concatenate(tris)
    # The same camera rays (world frame), a strided sample across the image.
    intr = cam.intrinsics
    idx = np.arange(0, rays, 97)
    u, v = idx % 640, idx // 640
    d_cam = np.stack([(u - intr["cx"]) / intr["fx"], (v - intr["cy"]) / intr["fy"], np.ones(len(idx))], 1)
    d = d_cam @ pose[:3, :3].T
    t0 = time.perf_counter()
    ref = numpy_first_hits(pose[:3, 3], d, tris)
    ref_dt = time.perf_counter() - t0
    hit = world.cast(np.repeat(pose[:3, 3][None], len(d), 0), d).distance / np.linalg.norm(d, axis=1)
    both = np.isfinite(ref) & np.isfinite(hit)
    assert (np.isfinite(ref) == np.isfinite(hit)).mean() > 0.999
    assert np.allclose(ref[both], hit[both], atol=1e-4)
    ours = rays / dt
    theirs = len(d) / ref_dt
    print(f"scene: {world.object_count} objects, {len(tris)} triangles; {frame.status.size} px, "
          f"{int((frame.status == 0).sum())} with depth")
    print(f"pretouch (Embree) camera: {1 / dt:.1f} frames/s = {ours / 1e6:.2f} Mrays/s (full model: noise, "
          f"quantization, dropouts, projector shadow rays)")
    print(f"numpy brute-force reference: {theirs / 1e3:.1f} krays/s = {theirs / rays:.3f} frames/s "
          f"(on {len(d)} sampled rays; first hits agree)")
    print(f"ratio: {ours / theirs:.0f}x")


if __name__ == "__main__":
    main()
