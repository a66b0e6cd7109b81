"""The world simulator: tabletop scenes, a Kinect-like depth camera, a PR2-like gripper.

- :mod:`.scene` -- scene files (TOML), :class:`Scene`, :func:`random_scene`
- :mod:`.objects` -- the thesis's objects (:data:`LIBRARY`)
- :mod:`.materials` -- material presets
- :mod:`.camera` -- :class:`KinectCamera`, :class:`DepthFrame`
- :mod:`.gripper` -- :func:`grasp`, :func:`grasp_pose`
- :mod:`.reactive` -- :func:`reactive_grasp`, the PR2's contact-reactive grasp execution
- :mod:`.sensors` -- fingertip sensors and motions
- ``python -m pretouch.world.render SCENE --output DIR`` -- figures and a PCD of any scene
- ``python -m pretouch.world.record SCENE --output X.rrd`` -- a probing motion: rerun recording
  (rerun-sdk, optional) and PNG sensor traces
"""

from .._core.world import World, look_at, make_box, make_cylinder, make_frustum, make_gable_box, make_studded_brick
from .camera import NOTHING, STATUS, TABLE, DepthFrame, KinectCamera
from .gripper import Gripper, GraspResult, grasp, grasp_pose
from .materials import PRESETS, Material, material
from .objects import LIBRARY, ObjectSpec, library_object
from .reactive import ReactiveParams, ReactiveResult, reactive_grasp
from .sensors import (BeamSensor, Motion, PipeAudioModel, PressureSensor, SeashellSensor, SimChainModel, approach,
                      close, move_to, seashell_geometry)
from .scene import Scene, SceneError, load_mesh, load_scene, object_pose, parse_scene, random_scene

__all__ = [
    "World", "look_at", "make_box", "make_cylinder", "make_frustum", "make_gable_box", "make_studded_brick",
    "NOTHING", "STATUS", "TABLE", "DepthFrame", "KinectCamera", "Gripper", "GraspResult", "grasp", "grasp_pose",
    "PRESETS", "Material", "material", "LIBRARY", "ObjectSpec", "library_object", "Scene", "SceneError",
    "load_mesh", "load_scene", "object_pose", "parse_scene", "random_scene", "BeamSensor", "Motion",
    "PipeAudioModel", "PressureSensor", "SeashellSensor", "SimChainModel", "approach", "close", "move_to",
    "seashell_geometry", "ReactiveParams", "ReactiveResult", "reactive_grasp",
]
