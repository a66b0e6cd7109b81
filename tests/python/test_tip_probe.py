"""The tip-mounted seashell pipe and its probe (docs/decisions.md F20).

The thesis's probes use a "tip-mounted pretouch sensor" (5.4.3, 6.2); the authors' probe
frame lies at wrist (0.18, 0.049, 0) and each reading moves the arm along the wrist's x.
``mount="tip"`` puts the opening on the finger's end face, looking along the approach;
:func:`pretouch.grasping.tip_probe` aims it along a contact's probing direction.
"""

import numpy as np
import pytest

from pretouch import grasping
from pretouch.framework import FrameworkParams, SimulatedRobot, run_framework
from pretouch.world import Gripper, parse_scene, seashell_geometry

FINGER_END = 0.185  # wrist x of the fingers' end face (GripperParams.finger_x_max)


def _slab_contacts():
    """Contact areas of a grasp across a 4 cm slab (as test_framework's straddle test)."""
    from pretouch.world.gripper import grasp_pose

    rng = np.random.default_rng(3)
    centre = np.array([0.1, 0.02, 0.85])
    w = grasp_pose(centre, [0.6, 0.8, 0.0], [-0.8, 0.6, 0.0])
    pts = centre + rng.uniform(-0.02, 0.02, (4000, 3)) * [1, 1, 2]
    return grasping.ContactStability(pts, np.full(len(pts), 0.6)).evaluate(w)


def test_tip_probe_aims_the_left_pipe_at_the_contact_from_the_backoff():
    """The pipe (left finger, end face, 4 mm outward of the pad) lies ``probe_backoff``
    before the contact centroid on the line of the horizontal probing direction, the hand's
    approach along that line, level; rolled, the same pipe line with z down."""
    world = parse_scene({"objects": []}).build_world()
    s = _slab_contacts()
    backoff_default = grasping.StabilityParams().probe_backoff
    for c in (s.left, s.right):
        d = np.asarray(c.direction, float)
        d = np.array([d[0], d[1], 0.0]) / np.hypot(d[0], d[1])
        for rolled in (False, True):
            wrist, opening, backoff = grasping.tip_probe(c, rolled=rolled)
            assert opening == Gripper().max_opening and backoff == backoff_default
            np.testing.assert_allclose(wrist[:3, 0], d, atol=1e-12)
            assert wrist[2, 2] == (-1.0 if rolled else 1.0)
            np.testing.assert_allclose(wrist[:3, :3] @ wrist[:3, :3].T, np.eye(3), atol=1e-12)
            g = seashell_geometry(world, wrist, opening, left=True, mount="tip")
            np.testing.assert_allclose(np.asarray(g.origin), np.asarray(c.centroid) - backoff * d, atol=1e-12)
            np.testing.assert_allclose(np.asarray(g.direction), d, atol=1e-12)
            # in the wrist frame: the end face, 4 mm outward of the left pad
            local = np.linalg.solve(wrist, np.append(np.asarray(g.origin), 1.0))[:3]
            np.testing.assert_allclose(local, [FINGER_END, 0.5 * opening + 0.004, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match="tip_inset"):
        grasping.tip_probe(s.left, tip_inset=0.05)


def test_a_vertical_contact_direction_has_no_tip_probe():
    """A grasp closing vertically gives a vertical probing direction: tip_probe names it,
    and the loop's pose chooser passes over that contact instead of ending the trial."""
    import types

    from pretouch.framework.loop import _probe_pose

    c = types.SimpleNamespace(direction=(0.0, 0.0, -1.0), centroid=(0.1, 0.0, 0.85), left=True)
    with pytest.raises(ValueError, match="contact.direction"):
        grasping.tip_probe(c)
    assert _probe_pose(np.eye(4), c, c, grasping.StabilityParams(), {}, "tip") is None


def test_a_tip_probe_reads_the_face_before_the_fingertip_touches_it():
    """Fingertips first toward a card box's face: the tip pipe detects it a few
    millimetres out (the thesis threshold, 9,500 Hz: 2.3-2.7 mm, docs/world.md) and the hand
    stops short of it; the pad-mounted pipe on the same path looks across the gap between
    the pads and the fingertip runs into the face."""
    scene = parse_scene({"objects": [{"kind": "cookie_box", "position": [0.0, 0.0]}]})
    face_x = -0.075  # the 15 cm box's face toward -x
    z = scene.table_height + 0.1
    wrist = np.eye(4)
    # the left pipe on the box's centre line (y = 0), its end face 3 cm before the face
    wrist[:3, 3] = [face_x - 0.03 - FINGER_END, -(0.045 + 0.004), z]
    results = {}
    for mount in ("tip", "pad"):
        robot = SimulatedRobot(scene, seed=4, seashell_mount=mount)
        results[mount] = robot.probe(wrist, [1.0, 0.0, 0.0], True, 0.09, max_distance=0.06)
    tip, pad = results["tip"], results["pad"]
    assert tip.stop_reason == "seashell" and tip.detected
    gap = face_x - (wrist[0, 3] + tip.travel + FINGER_END)
    assert 0.0005 < gap < 0.005
    d = tip.readings.distances[tip.readings.detected]
    assert 0.0 < d[-1] < 0.005
    np.testing.assert_allclose(tip.readings.axes[-1], [1.0, 0.0, 0.0], atol=1e-12)
    assert pad.stop_reason == "collision" and not pad.detected


def test_the_mount_and_the_probe_pose_must_agree_and_bad_values_are_named():
    scene = parse_scene({"objects": [{"kind": "juice_bottle", "position": [0.05, 0.0]}]})
    with pytest.raises(ValueError, match="seashell_mount"):
        SimulatedRobot(scene, seashell_mount="side")
    assert SimulatedRobot(scene).seashell_mount == "tip" and FrameworkParams().probe_pose == "tip"
    with pytest.raises(ValueError, match="seashell_mount"):
        run_framework(SimulatedRobot(scene, seashell_mount="pad"), FrameworkParams(probe_pose="tip"))
    for pose in ("straddle", "levelled"):
        with pytest.raises(ValueError, match="seashell_mount"):
            run_framework(SimulatedRobot(scene), FrameworkParams(probe_pose=pose))
    world = scene.build_world()
    with pytest.raises(ValueError, match="mount"):
        seashell_geometry(world, np.eye(4), 0.08, mount="side")
    with pytest.raises(ValueError, match="tip_inset"):
        seashell_geometry(world, np.eye(4), 0.08, mount="tip", tip_inset=0.001)


def test_the_loop_probes_with_the_tip_pose_on_a_tip_mounted_robot():
    """The framework's probes take the tip pose (upright or rolled) and report with the
    left finger's pipe whichever contact they probe; on the bottle some detect."""
    from pretouch.experiments.ch5 import trial_scene

    robot = SimulatedRobot(trial_scene("juice_bottle", 3), seed=3)  # the defaults: tip and tip
    trace = run_framework(robot, FrameworkParams(probe_budget=4))
    probes = [e for e in trace.events if e["kind"] == "probe"]
    assert probes and {e["pose"] for e in probes} <= {"tip", "tip_rolled"}
    assert any(e["detected"] for e in probes)


def test_tip_pipe_wrist_puts_the_pipe_on_the_point_and_names_bad_input():
    world = parse_scene({"objects": []}).build_world()
    point, x = np.array([0.1, -0.2, 0.9]), np.array([0.0, 1.0, 0.0])
    for rolled in (False, True):
        w = grasping.tip_pipe_wrist(point, x, 0.06, rolled=rolled)
        g = seashell_geometry(world, w, 0.06, left=True, mount="tip")
        np.testing.assert_allclose(np.asarray(g.origin), point, atol=1e-12)
        np.testing.assert_allclose(np.asarray(g.direction), x, atol=1e-12)
    for kw, name in (({"approach": [0.0, 0.0, 1.0]}, "approach"), ({"approach": [2.0, 0.0, 0.0]}, "approach"),
                     ({"approach": [1.0, 0.0]}, "approach"), ({"opening": float("nan")}, "opening"),
                     ({"opening": 0.5}, "opening"), ({"tip_inset": "4 mm"}, "tip_inset"),
                     ({"tip_inset": float("nan")}, "tip_inset")):
        args = {"pipe_point": point, "approach": x, "opening": 0.06, **kw}
        with pytest.raises(ValueError, match=name):
            grasping.tip_pipe_wrist(**args)
