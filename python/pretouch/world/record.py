"""Record a probing motion of any scene: a rerun recording (.rrd) and PNG sensor traces.

``python -m pretouch.world.record scenes/coffee_press.toml --output out/press.rrd`` picks
object ``--target`` (0), slides the open gripper sideways so that the left fingertip's
seashell opening closes on the object's +y side at 0.2 mm per reading until it detects
(thesis 4.2), then closes the fingers until the pressure pads feel contact (thesis 4.1).
It writes the recording (scene meshes, gripper boxes over time, every sensor's readings
on one "time" timeline) when rerun-sdk is installed, and ``probe_traces.png`` and
``close_traces.png`` beside it in any case.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys

import numpy as np

from .._core import world as _w
from . import sensors as S
from .gripper import grasp_pose
from .scene import load_scene

#: Where the probe starts: the left pad this far off the object's +y extent [m].
START_GAP = 0.015
#: The palm front stops this far short of the object's near (-x) face [m].
PALM_CLEARANCE = 0.005


def _bounds(world, index: int) -> tuple[np.ndarray, np.ndarray]:
    v = np.vstack([world.world_mesh(index, p)[0] for p in range(world.part_count(index))])
    return v.min(axis=0), v.max(axis=0)


def probe_pose(world, target: int) -> np.ndarray:
    """Start wrist pose for the sideways probe of object ``target``: approach +x, closing
    +y, the fingertip midpoint at the object's mid height (at least 30 mm over the table,
    for the palm's 26 mm half height), the palm PALM_CLEARANCE short of its -x face.

    Raises
    ------
    ValueError
        If the object is wider along y than the open gripper allows (the approach opening
        less START_GAP).
    """
    if not (0 <= target < world.object_count):
        raise ValueError(f"target must be an object index in [0, {world.object_count}), got {target}")
    lo, hi = _bounds(world, target)
    gripper, opening = _w.GripperParams(), _w.GraspParams().opening
    if hi[1] - lo[1] > opening - START_GAP:
        raise ValueError(f"target: object {target} is {hi[1] - lo[1]:.3f} m wide along y, more than the "
                         f"{opening - START_GAP:.3f} m the open gripper can straddle")
    x_tip = min(0.5 * (lo[0] + hi[0]),
                lo[0] + (gripper.fingertip_x - gripper.palm_x_max) - PALM_CLEARANCE)
    z = world.table_height + max(0.03, min(0.5 * (hi[2] - world.table_height), 0.08))
    return grasp_pose([x_tip, hi[1] + START_GAP - 0.045, z], [1, 0, 0], [0, 1, 0])


def run(scene_path, output="out/record.rrd", target: int = 0, seed: int = 0, figures=None, log=print) -> dict:
    """Probe and close on ``target``; write the recording and figures.

    Parameters
    ----------
    scene_path : path
        A scene file (TOML).
    output : path
        The .rrd file (its folder is created); skipped with a note without rerun-sdk.
    target : int
        Object index.
    seed : int
        Same seed, same recording.
    figures : path, optional
        Folder of the PNGs (the output's folder by default).

    Returns
    -------
    dict with the two :class:`~pretouch.world.sensors.Motion` (``probe``, ``close``),
    ``rrd`` (path or None) and ``figures`` (paths).
    """
    world = load_scene(scene_path).build_world()
    output = pathlib.Path(output)
    fig_dir = pathlib.Path(figures) if figures else output.parent
    fig_dir.mkdir(parents=True, exist_ok=True)
    wrist = probe_pose(world, target)
    start = S.move_to(world, wrist)
    if not start["ok"]:
        raise ValueError(f"target: the probe's start pose is blocked ({start['reason']}); "
                         "pick another target or space the scene")
    probe = S.approach(world, wrist, [0, -1, 0], max_distance=START_GAP + 0.005, seed=seed,
                       sensors=[S.SeashellSensor(), S.BeamSensor(), S.PressureSensor()])
    log(f"probe: stopped by {probe.stop_reason} after {probe.travel * 1e3:.2f} mm in {probe.stop_time:.2f} s")
    grip = S.close(world, probe.final_wrist, opening=probe.final_opening, seed=seed + 1,
                   sensors=[S.SeashellSensor(), S.BeamSensor(), S.PressureSensor()], stop_on=("pressure",))
    log(f"close: stopped by {grip.stop_reason} at opening {grip.final_opening * 1e3:.2f} mm"
        f"{' (crushed)' if grip.crushed else ''}")
    paths = [plot_traces(probe, fig_dir / "probe_traces.png", "sideways probe"),
             plot_traces(grip, fig_dir / "close_traces.png", "closing")]
    rrd = write_rerun(world, [probe, grip], output, recording_id=f"pretouch-record-{seed}")
    log(f"wrote {', '.join(str(p) for p in paths)}" + (f" and {rrd}" if rrd else
        " (no rerun-sdk: pip install rerun-sdk for the .rrd)"))
    return {"probe": probe, "close": grip, "rrd": rrd, "figures": paths}


def plot_traces(motion: S.Motion, path, title: str) -> pathlib.Path:
    """The motion's sensor traces: seashell frequency (and threshold) with the true gap,
    the four IR beams' bytes, and each pad's raw and high-passed force."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    logs = motion.logs
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax = axes[0]
    if "seashell" in logs and logs["seashell"]["time"].size:
        sh = logs["seashell"]
        ax.plot(sh["time"], sh["frequency"], ".-", label="reading")
        ax.axhline(S.THESIS_THRESHOLD, color="r", ls="--", label="threshold 9,500 Hz")
        ax.set_ylabel("seashell f0 [Hz]")
        gap = ax.twinx()
        gap.plot(sh["time"], sh["distance"] * 1e3, "g-", alpha=0.6)
        gap.set_ylabel("true gap [mm]", color="g")
        ax.legend(loc="lower left")
    ax = axes[1]
    if "beam" in logs:
        for ch in range(4):
            ax.plot(logs["beam"]["time"], logs["beam"]["byte"][:, ch] * 4, label=f"channel {ch + 1}")
        ax.axhline(800, color="r", ls="--", label="broken > 800")
        ax.set_ylabel("IR byte x 4")
        ax.legend(loc="upper left", fontsize=8)
    ax = axes[2]
    if "pressure" in logs:
        p = logs["pressure"]
        for side, name in enumerate(("left", "right")):
            ax.plot(p["time"], p["raw"][:, side], label=f"{name} raw")
            ax.plot(p["time"], p["highpass"][:, side], ls=":", label=f"{name} high-passed")
        ax.axhline(0.4, color="r", ls="--", lw=0.8)
        ax.axhline(0.05, color="m", ls="--", lw=0.8)
        ax.set_ylabel("pad force [N]")
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"{title}: stopped by {motion.stop_reason} at {motion.stop_time:.2f} s")
    fig.tight_layout()
    path = pathlib.Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_rerun(world, motions, output, recording_id: str = "pretouch-record") -> pathlib.Path | None:
    """A rerun recording of the motions, one after another on the "time" timeline [s].

    Returns the path, or None when rerun-sdk is not installed (it is optional).
    """
    try:
        import rerun as rr
    except ImportError:
        return None
    from scipy.spatial.transform import Rotation

    output = pathlib.Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("pretouch_world", recording_id=recording_id)
    rec.save(output)
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for i in range(world.object_count):
        for p in range(world.part_count(i)):
            v, t = world.world_mesh(i, p)
            rec.log(f"world/objects/{world.object_name(i)}_{i}/{p}",
                    rr.Mesh3D(vertex_positions=v, triangle_indices=t), static=True)
    v, t = world.world_mesh(_w.TABLE, 0)
    rec.log("world/table", rr.Mesh3D(vertex_positions=v, triangle_indices=t, albedo_factor=[150, 110, 80]),
            static=True)
    gripper = _w.Gripper()
    offset = 0.0
    for motion in motions:
        for t, wrist, opening in zip(motion.time, motion.wrist, motion.opening):
            rec.set_time("time", duration=offset + float(t))
            boxes = gripper.boxes(wrist, float(opening))
            rec.log("world/gripper", rr.Boxes3D(
                centers=[b[1][:3, 3] for b in boxes], half_sizes=[b[2] for b in boxes],
                quaternions=[rr.Quaternion(xyzw=Rotation.from_matrix(b[1][:3, :3]).as_quat()) for b in boxes],
                labels=[b[0] for b in boxes]))
        logs = motion.logs
        if "seashell" in logs:
            sh = logs["seashell"]
            for t, f, d, det in zip(sh["time"], sh["frequency"], sh["distance"], sh["detected"]):
                rec.set_time("time", duration=offset + float(t))
                rec.log("sensors/seashell/frequency", rr.Scalars(float(f)))
                rec.log("sensors/seashell/detected", rr.Scalars(float(det)))
                if math.isfinite(d):
                    rec.log("sensors/seashell/true_gap", rr.Scalars(float(d)))
        if "beam" in logs:
            b = logs["beam"]
            for k in range(0, b["time"].size, 10):  # 50 Hz of the 500 Hz is plenty to view
                rec.set_time("time", duration=offset + float(b["time"][k]))
                rec.log("sensors/beams/byte_x4", rr.Scalars(b["byte"][k].astype(float) * 4))
        if "pressure" in logs:
            p = logs["pressure"]
            for k in range(p["time"].size):
                rec.set_time("time", duration=offset + float(p["time"][k]))
                rec.log("sensors/pressure/raw", rr.Scalars(p["raw"][k]))
                rec.log("sensors/pressure/highpass", rr.Scalars(p["highpass"][k]))
        offset += motion.stop_time
    rec.flush()
    return output


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pretouch.world.record", description=__doc__.splitlines()[0])
    ap.add_argument("scene", help="scene file (TOML)")
    ap.add_argument("--output", default="out/record.rrd", help="the .rrd file")
    ap.add_argument("--target", type=int, default=0, help="object index to probe")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--figures", default=None, help="folder of the PNG traces (default: the output's)")
    a = ap.parse_args(argv)
    try:
        run(a.scene, a.output, a.target, a.seed, a.figures)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
