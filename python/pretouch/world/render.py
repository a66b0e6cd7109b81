"""Render a scene file: ``python -m pretouch.world.render SCENE.toml --output DIR``.

Writes ``scene.png`` (the meshes, coloured by optical kind, with the camera), ``depth.png``
(the depth image and the dropout reasons), ``cloud.png`` (the world-frame cloud) and
``cloud.pcd`` (organized, camera frame, NaN for no return).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from .camera import STATUS, KinectCamera
from .scene import SceneError, load_scene

_COLOURS = {"diffuse": "tan", "transparent": "lightskyblue", "specular": "silver", "porous": "olive"}


def render(scene_path: str | Path, output: str | Path, seed: int = 0) -> dict:
    """Renders ``scene_path`` into ``output``; returns the pixel counts per status."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    scene = load_scene(scene_path)
    world = scene.build_world()
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    frame = KinectCamera().capture(world, scene.camera_pose(), seed)
    frame.save_pcd(out / "cloud.pcd")

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    for o in range(world.object_count):
        for p in range(world.part_count(o)):
            v, t = world.world_mesh(o, p)
            kind = world.material(o, p).optical
            ax.add_collection3d(Poly3DCollection(v[t], facecolor=_COLOURS[kind], edgecolor="none",
                                                 alpha=0.35 if kind == "transparent" else 0.9))
    eye = np.array(scene.camera_eye)
    ax.scatter(*eye, color="k", marker="^")
    ax.plot(*np.stack([eye, scene.camera_target]).T, "k--", lw=0.8)
    cx, cy = scene.table_center
    ax.set(xlim=(cx - 0.35, cx + 0.35), ylim=(cy - 0.35, cy + 0.35),
           zlim=(scene.table_height, scene.table_height + 0.7), xlabel="x [m]", ylabel="y [m]", zlabel="z [m]",
           title=f"{Path(scene_path).name}: tan diffuse, blue transparent, grey specular")
    ax.set_box_aspect((1, 1, 1))
    fig.savefig(out / "scene.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    im = axes[0].imshow(frame.depth, cmap="viridis")
    fig.colorbar(im, ax=axes[0], label="depth z [m]")
    axes[0].set_title("depth (white: no return)")
    im = axes[1].imshow(frame.status, cmap="tab10", vmin=0, vmax=9, interpolation="nearest")
    cb = fig.colorbar(im, ax=axes[1], ticks=list(STATUS))
    cb.ax.set_yticklabels(list(STATUS.values()))
    axes[1].set_title("pixel status")
    fig.savefig(out / "depth.png", dpi=110)
    plt.close(fig)

    pts = frame.world_points().reshape(-1, 3)
    pts = pts[np.isfinite(pts[:, 2])][::7]
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=0.3, c=pts[:, 2], cmap="viridis")
    ax.set(xlim=(cx - 0.35, cx + 0.35), ylim=(cy - 0.35, cy + 0.35),
           zlim=(scene.table_height, scene.table_height + 0.7), xlabel="x [m]", ylabel="y [m]", zlabel="z [m]",
           title="simulated Kinect cloud (world frame)")
    ax.set_box_aspect((1, 1, 1))
    fig.savefig(out / "cloud.png", dpi=110)
    plt.close(fig)
    return {name: int((frame.status == code).sum()) for code, name in STATUS.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pretouch.world.render", description=__doc__.splitlines()[0])
    parser.add_argument("scene", help="scene file (TOML)")
    parser.add_argument("--output", "-o", required=True, help="output folder")
    parser.add_argument("--seed", type=int, default=0, help="camera noise seed")
    args = parser.parse_args(argv)
    try:
        counts = render(args.scene, args.output, args.seed)
    except (SceneError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote scene.png depth.png cloud.png cloud.pcd to {args.output}")
    print("pixels: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
