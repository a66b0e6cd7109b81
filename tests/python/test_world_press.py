"""The coffee press as a French press: its geometry, its loose parts, and what a grasp holds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pretouch._core.world import mesh_volume
from pretouch.world import GraspResult, ObjectSpec, grasp, grasp_pose, library_object, parse_scene
from pretouch.world.gripper import GripperParams

# The press alone on a 0.75 m table at (0.05, 0), yaw 90 deg: its handle then points at +y.
TABLE = 0.75
AT = (0.05, 0.0)


def _press_world():
    return parse_scene({"objects": [{"kind": "coffee_press", "name": "press", "position": list(AT),
                                     "yaw": 90.0}]}).build_world()


def _part(spec: ObjectSpec, name: str):
    (p,) = [p for p in spec.parts if p.name == name]
    return p


def _cylinder(p) -> tuple[float, float, float]:
    """(radius, z bottom, z top) [m] of a part that is a cylinder on the z axis."""
    v = np.asarray(p.vertices)
    return float(np.hypot(v[:, 0], v[:, 1]).max()), float(v[:, 2].min()), float(v[:, 2].max())


def test_press_parts_are_the_350_ml_press_and_its_lid_and_knob_are_loose():
    spec = library_object("coffee_press")
    assert [p.name for p in spec.parts] == ["base", "beaker", "lid", "knob", "handle"]
    assert spec.mass == 0.55
    expect = {"base": (0.040, 0.0, 0.015), "beaker": (0.0375, 0.015, 0.135), "lid": (0.040, 0.135, 0.150),
              "knob": (0.008, 0.150, 0.180)}
    for name, (r, z0, z1) in expect.items():
        np.testing.assert_allclose(_cylinder(_part(spec, name)), (r, z0, z1), atol=1e-12, err_msg=name)
    lo, hi = np.asarray(_part(spec, "handle").vertices).min(0), np.asarray(_part(spec, "handle").vertices).max(0)
    np.testing.assert_allclose(lo, [0.0425, -0.010, 0.030], atol=1e-12)
    np.testing.assert_allclose(hi, [0.0575, 0.010, 0.120], atol=1e-12)
    assert {p.name: p.fixed for p in spec.parts} == {"base": True, "beaker": True, "lid": False, "knob": False,
                                                     "handle": True}
    assert {p.name: p.material.name for p in spec.parts} == {"base": "plastic", "beaker": "glass", "lid": "steel",
                                                             "knob": "steel", "handle": "plastic"}
    # The beaker fits the open gripper with 15 mm to spare (the old 90 mm one did not).
    assert GripperParams().max_opening - 2 * 0.0375 == pytest.approx(0.015)
    # Its mesh is the 40-gon prism: volume (n / 2) r^2 sin(2 pi / n) h.
    beaker = _part(spec, "beaker")
    n = 40
    assert mesh_volume(beaker.vertices, beaker.triangles) == pytest.approx(
        n / 2 * 0.0375 ** 2 * math.sin(2 * math.pi / n) * 0.120, rel=1e-9)
    # 350 ml inside 2 mm of glass stands 88 mm deep: below the lid with 32 mm to spare.
    fill = 350e-6 / (math.pi * (0.0375 - 0.002) ** 2)
    assert 0.08 < fill < 0.120 - 0.02


def test_loose_flag_survives_scaling_and_reaches_the_world():
    scaled = library_object("coffee_press", scale=1.1)
    assert [p.fixed for p in scaled.parts] == [True, True, False, False, True]
    world = _press_world()
    assert [(world.part_name(0, i), world.part_fixed(0, i)) for i in range(world.part_count(0))] == [
        ("base", True), ("beaker", True), ("lid", False), ("knob", False), ("handle", True)]
    with pytest.raises(ValueError, match="part"):
        world.part_fixed(0, 5)


def _overhead(z: float) -> np.ndarray:
    """A top grasp of the press, the fingertips' centre at height z [m] above the table."""
    return grasp_pose([AT[0], AT[1], TABLE + z], [0, 0, -1], [0, 1, 0])


def test_knob_and_lid_grasps_come_away_and_a_body_grasp_holds():
    world = _press_world()
    # The 16 mm knob, pads from 2.5 mm above the lid up: what every old press success was.
    knob = grasp(world, _overhead(0.176), 0)
    assert isinstance(knob, GraspResult)
    assert knob.outcome == "loose_part" and not knob.success, knob.reason
    assert (knob.part_left, knob.part_right) == ("knob", "knob")
    assert (knob.part_index_left, knob.part_index_right) == (3, 3)
    assert knob.reason == "both pads hold 'knob', which is not fixed to the body: it comes away"
    assert knob.width == pytest.approx(0.016, abs=5e-4)
    # Lower, the pads meet the 80 mm lid first.
    lid = grasp(world, _overhead(0.160), 0)
    assert lid.outcome == "loose_part" and (lid.part_left, lid.part_right) == ("lid", "lid"), lid.reason
    # Across the beaker from -y (the handle at +y is behind it), the palm 2.5 mm off the glass.
    side = grasp(world, grasp_pose([AT[0], -0.0375 - 0.0025 + (0.1615 - 0.138), TABLE + 0.075],
                                   [0, 1, 0], [1, 0, 0]), 0)
    assert side.success, side.reason
    assert (side.part_left, side.part_right) == ("beaker", "beaker")
    # The pads meet the 40-gon at its vertex on world +-x, on the two edges next to it (the
    # nearest ray is within r sin(9 deg) of the vertex): between 2 r cos(9 deg) and 2 r.
    assert 2 * 0.0375 * math.cos(2 * math.pi / 40) < side.width <= 2 * 0.0375 + 1e-6


def test_glass_press_is_the_thesis_press_seen_only_at_its_bottom():
    """Decision 31: every part above the 25 mm foot ring returns no depth, so the camera's
    object points are the ring's, the segmentation still finds the press from them, and
    the map's transparency prior extends it up the beaker (thesis 5.5)."""
    from pretouch.experiments.ch5 import OBJECTS, THESIS_TABLE51, trial_scene
    from pretouch.framework import FrameworkParams, SimulatedRobot, run_framework

    spec = library_object("glass_press")
    press = library_object("coffee_press")
    assert [p.name for p in spec.parts] == [p.name for p in press.parts]
    assert [p.fixed for p in spec.parts] == [p.fixed for p in press.parts]
    assert {p.name: p.material.optical for p in spec.parts} == {
        "base": "diffuse", "beaker": "transparent", "lid": "transparent", "knob": "transparent",
        "handle": "transparent"}
    assert _cylinder(_part(spec, "base")) == pytest.approx((0.040, 0.0, 0.025), abs=1e-12)
    assert _cylinder(_part(spec, "beaker")) == pytest.approx((0.0375, 0.025, 0.135), abs=1e-12)
    np.testing.assert_allclose(spec.bounds()[1][2], press.bounds()[1][2], atol=1e-12)  # the same 0.18 m
    assert OBJECTS["coffee press"] == "glass_press" and "glass_press" in THESIS_TABLE51

    seen = {}

    def observer(stage, **a):
        if stage == "segmentation":
            seen["object"] = np.asarray(a["object_points"], float)
        elif stage == "cloud" and a["round"] == 0:
            seen["cloud"] = np.asarray(a["points"], float)

    trace = run_framework(SimulatedRobot(trial_scene("glass_press", 0), seed=0),
                          FrameworkParams.preset("thesis", "map_no_probe"), observer=observer)
    assert trace.termination != "no_object", trace.detail
    heights = seen["object"][:, 2] - TABLE
    # Kinect noise (a few mm at 1.2 m) aside, no point comes from above the ring.
    assert heights.max() < 0.025 + 0.01, heights.max()
    # The priors put cells of the object's cloud well up the unseen beaker.
    assert (seen["cloud"][:, 2] - TABLE).max() > 0.08


def test_a_15_mm_foot_ring_alone_is_not_found(monkeypatch):
    """Why the glass press's ring is 25 mm (decision 31): with the coffee press's 15 mm ring
    and everything above it transparent, only 5 mm of points rise above the segmentation's
    10 mm table band, no cluster forms, and the trial ends ``no_object``."""
    from pretouch.experiments.ch5 import trial_scene
    from pretouch.framework import FrameworkParams, SimulatedRobot, run_framework
    from pretouch.world import objects

    monkeypatch.setitem(objects.LIBRARY, "low_ring_press",
                        lambda: objects._french_press("low_ring_press", 0.015, 0.120, top="pet", handle="pet"))
    trace = run_framework(SimulatedRobot(trial_scene("low_ring_press", 0), seed=0),
                          FrameworkParams.preset("thesis", "map_no_probe"))
    assert trace.termination == "no_object", (trace.termination, trace.detail)
