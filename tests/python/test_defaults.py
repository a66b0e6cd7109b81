"""One home for each default: the Python layer's defaults equal the C++ structs', field by field.

Each check iterates over the bound fields of a default-built C++ struct, so a field added
and bound in C++ is covered without touching this file.
"""

import inspect
import math

import pytest

from pretouch._core import acoustics as _acoustics
from pretouch._core import dsp as _dsp
from pretouch._core import sim as _sim
from pretouch._core import world as _w
from pretouch.acoustics import Pipe
from pretouch.dsp import SeashellConfig
from pretouch.sim import SENSOR_PIPE, SensorModel
from pretouch.world import gripper as G
from pretouch.world import sensors as S


def bound_fields(obj) -> list:
    """The data fields pybind11 exposes on a bound struct (def_readwrite / def_property)."""
    return sorted(n for n, v in vars(type(obj)).items()
                  if isinstance(v, property) and not n.startswith("_"))


def same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isinf(a) and math.isinf(b):
        return a == b
    if hasattr(a, "__iter__") and not isinstance(a, str):
        return list(a) == list(b)
    return a == b


def assert_struct_equal(got, want, where):
    fields = bound_fields(want)
    assert fields, f"{where}: no bound fields found"
    for name in fields:
        a, b = getattr(got, name), getattr(want, name)
        if bound_fields(b):  # a nested bound struct
            assert_struct_equal(a, b, f"{where}.{name}")
        else:
            assert same(a, b), f"{where}.{name}: Python default {a!r} != C++ {b!r}"


def test_seashell_config_defaults_are_the_cpp_ones():
    native = _dsp.SeashellConfig()
    assert_struct_equal(SeashellConfig()._native(), native, "SeashellConfig")
    # And every preset round-trips through Python unchanged.
    for name in _dsp.seashell_preset_names():
        assert_struct_equal(SeashellConfig.preset(name)._native(), _dsp.seashell_preset(name), name)


def test_pipe_and_sensor_model_defaults_are_the_cpp_ones():
    assert_struct_equal(Pipe()._geometry(), _acoustics.PipeGeometry(), "Pipe")
    assert_struct_equal(SENSOR_PIPE._geometry(), _sim.ChainConfig.default_pipe(), "SENSOR_PIPE")
    assert_struct_equal(SensorModel()._native(), _sim.ChainConfig(), "SensorModel")


def test_grasp_defaults_are_the_cpp_ones():
    params = inspect.signature(G.grasp).parameters
    grasp, reach = _w.GraspParams(), _w.Reachability()
    checked = 0
    for struct in (grasp, reach):
        for name in bound_fields(struct):
            if name in params:
                assert same(params[name].default, getattr(struct, name)), name
                checked += 1
    assert checked == 7  # opening, pregrasp_distance, effort, torsion_radius, shoulder, reach x2
    gripper = _w.GripperParams()
    assert G.PALM_FRONT == gripper.palm_x_max and G.FINGERTIP_X == gripper.fingertip_x
    assert _w.Gripper().max_opening == gripper.max_opening
    assert_struct_equal(_w.Gripper().params, gripper, "Gripper.params")
    # The wrist sits fingertip_x behind the pose's point.
    pose = G.grasp_pose([0.1, 0.2, 0.3], [1, 0, 0], [0, 1, 0])
    assert pose[0, 3] == pytest.approx(0.1 - gripper.fingertip_x, abs=1e-15)


def test_motion_and_sensor_defaults_are_the_cpp_ones():
    grasp = _w.GraspParams()
    for f in (S.move_to, S.approach, S.close):
        assert inspect.signature(f).parameters["opening"].default == grasp.opening, f.__name__
    assert inspect.signature(S.close).parameters["force_limit"].default == grasp.effort
    assert S.BEAM_X == tuple(_w.BeamParams().x)
    assert S.BeamSensor().beam_x == S.BEAM_X
    assert S.BeamSensor().transparent_transmission == _w.BeamParams().transparent_transmission


def test_binding_keyword_defaults_are_the_structs(table_world_and_box):
    world, wrist = table_world_and_box
    gripper = _w.Gripper()
    sp = _w.SeashellParams()
    explicit = {n: getattr(sp, n) for n in bound_fields(sp)}
    a = _w.seashell_geometry(world, gripper, wrist, 0.068, True)
    b = _w.seashell_geometry(world, gripper, wrist, 0.068, True, **explicit)
    assert a.distance_mean == b.distance_mean and a.obstacle_radius == b.obstacle_radius
    pp = _w.PressureParams()
    p = _w.pad_pressure(world, gripper, wrist, 0.05, True)
    assert p.elements.shape == (pp.elements_x, pp.elements_z)


@pytest.fixture
def table_world_and_box():
    from pretouch.world import parse_scene
    world = parse_scene({"objects": [{"kind": "box", "size": [0.06, 0.06, 0.1], "material": "plastic",
                                      "position": [0.0, 0.0]}]}).build_world()
    return world, G.grasp_pose([-0.012, 0.0, 0.78], [1, 0, 0], [0, 1, 0])


def test_move_to_uses_the_grasp_reach_model():
    # A wrist within the reach sphere but below min_height: grasp's Reachability refuses it,
    # and move_to must too (it used to check the distance only).
    from pretouch.world import parse_scene
    world = parse_scene({"objects": []}).build_world()
    reach = _w.Reachability()
    wrist = G.grasp_pose([reach.shoulder[0] + 0.4, reach.shoulder[1], reach.min_height - 0.05],
                         [1, 0, 0], [0, 1, 0])
    why = reach.check(wrist)
    assert "height" in why
    out = S.move_to(world, wrist)
    assert not out["ok"] and out["reason"] == f"unreachable: {why}"
    # Pointing back at the robot: refused by both as well.
    back = G.grasp_pose([reach.shoulder[0] + 0.5, reach.shoulder[1], 0.95], [-1, 0, 0], [0, 1, 0])
    assert reach.check(back) and not S.move_to(world, back)["ok"]
    ok = G.grasp_pose([reach.shoulder[0] + 0.6, reach.shoulder[1], 0.95], [1, 0, 0], [0, 1, 0])
    assert reach.check(ok) == "" and S.move_to(world, ok)["ok"]
