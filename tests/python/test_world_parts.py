"""What a grasp holds (the part under each pad) and loose parts, through pretouch.world.grasp."""

from __future__ import annotations

import numpy as np
import pytest

from pretouch.world import GraspResult, ObjectSpec, World, grasp, grasp_pose, make_box, material, parse_scene


def _column(cap_fixed: bool) -> ObjectSpec:
    """A 6 x 6 x 20 cm column: a fixed "body" (z 0-0.1 m) under a "cap" (z 0.1-0.2 m)."""
    return (ObjectSpec("column", mass=0.2)
            .add("body", make_box(0.06, 0.06, 0.1), material("plastic"))
            .add("cap", make_box(0.06, 0.06, 0.1), material("plastic"), (0, 0, 0.1), fixed=cap_fixed))


def _world(spec: ObjectSpec) -> World:
    world = World()  # the default table, top at 0.75 m
    pose = np.eye(4)
    pose[2, 3] = 0.75  # standing on the table
    world.add_object(spec.kind, pose, [(p.name, p.vertices, p.triangles, p.material, p.fixed) for p in spec.parts],
                     spec.mass)
    return world


def _side(z: float) -> np.ndarray:
    """A side grasp along +x, closing along y, the fingertips 1.5 cm inside the near face."""
    return grasp_pose([-0.015, 0.0, 0.75 + z], [1, 0, 0], [0, 1, 0])


def test_a_loose_cap_comes_away_and_the_fixed_body_holds():
    world = _world(_column(cap_fixed=False))
    assert [world.part_fixed(0, i) for i in range(2)] == [True, False]
    cap = grasp(world, _side(0.15), 0)
    assert isinstance(cap, GraspResult)
    assert cap.outcome == "loose_part" and not cap.success, cap.reason
    assert cap.reason == "both pads hold 'cap', which is not fixed to the body: it comes away"
    assert (cap.part_left, cap.part_right, cap.part_index_left, cap.part_index_right) == ("cap", "cap", 1, 1)
    assert cap.width == pytest.approx(0.06, abs=1e-5)
    body = grasp(world, _side(0.05), 0)
    assert body.success and (body.part_left, body.part_right) == ("body", "body"), body.reason
    # The same column with its cap fixed holds there, with the same contacts.
    rigid = grasp(_world(_column(cap_fixed=True)), _side(0.15), 0)
    assert rigid.success and rigid.part_left == "cap", rigid.reason
    np.testing.assert_allclose(rigid.contact_left, cap.contact_left)


def test_fixed_survives_scaling():
    spec = _column(cap_fixed=False).scaled(2.0)
    assert [p.fixed for p in spec.parts] == [True, False]
    assert spec.parts[1].vertices[:, 2].max() == pytest.approx(0.4)


def test_fixed_must_be_a_bool():
    with pytest.raises(ValueError, match="fixed must be a bool"):
        ObjectSpec("x").add("body", make_box(0.1, 0.1, 0.1), material("plastic"), fixed="no")
    world = World()
    v, t = make_box(0.1, 0.1, 0.1)
    with pytest.raises(ValueError, match=r"x\.parts\[0\]\.fixed must be a bool"):
        world.add_object("x", np.eye(4), [("body", v, t, material("plastic"), 1)], 0.2)
    with pytest.raises(ValueError, match=r"fixed\]"):
        world.add_object("x", np.eye(4), [("body", v, t)], 0.2)
    world.add_object("x", np.eye(4), [("body", v, t, material("plastic"))], 0.2)  # fixed by default
    assert world.part_fixed(0, 0) and world.part_name(0, 0) == "body"
    with pytest.raises(ValueError, match="part"):
        world.part_fixed(0, 1)


def test_part_names_are_empty_without_contact_and_name_another_object():
    world = parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.06, 0.2], "position": [0.0, 0.0]},
                                     {"kind": "box", "name": "other", "size": [0.06, 0.06, 0.2],
                                      "position": [0.0, 0.3]}]}).build_world()
    empty = grasp(world, grasp_pose([-0.015, 0.15, 0.85], [1, 0, 0], [0, 1, 0]), 0)
    assert empty.outcome == "miss" and (empty.part_left, empty.part_right) == ("", ""), empty.reason
    assert (empty.part_index_left, empty.part_index_right) == (-1, -1)
    other = grasp(world, grasp_pose([-0.015, 0.3, 0.85], [1, 0, 0], [0, 1, 0]), 0)
    assert other.outcome == "miss" and other.object == 1 and other.part_left == "body", other.reason
    # Stopped before closing (the palm in the box): no contact either.
    hit = grasp(world, grasp_pose([0.02, 0.0, 0.85], [1, 0, 0], [0, 1, 0]), 0)
    assert hit.outcome == "collision" and hit.part_left == "" and hit.part_index_right == -1, hit.reason
