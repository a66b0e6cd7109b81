"""Algorithm 1 of thesis chapter 5: iterative grasp replanning and pretouch exploration.

- :mod:`.robot` -- the :class:`Robot` interface (capture, probe, execute) and
  :class:`SimulatedRobot` on :mod:`pretouch.world`
- :mod:`.loop` -- :func:`run_framework`, :class:`FrameworkParams` (thesis text by default,
  ``FrameworkParams.preset("deployed")``), the named terminations
- :mod:`.trace` -- :class:`Trace`, the full record of a run, as JSON
- :mod:`.round_footprint` -- side grasps around a round footprint (the ``framework_plus``
  condition, beyond the thesis)

Example (about a second)::

    from pretouch.world import load_scene
    from pretouch.framework import SimulatedRobot, run_framework
    trace = run_framework(SimulatedRobot(load_scene("scenes/coffee_press.toml"), seed=1))
    trace.termination, trace.outcome, trace.probes   # a named termination, the grasp's outcome
    trace.write_json("trace.json")
"""

from .loop import BLOCKED_RADIUS, CONDITIONS, TERMINATIONS, FrameworkParams, flipped_probe_wrist, object_cloud, run_framework
from .robot import DepthCapture, GraspOutcome, ProbeResult, Robot, SimulatedRobot, derive_seed
from .trace import Trace

__all__ = ["BLOCKED_RADIUS", "flipped_probe_wrist", "CONDITIONS", "TERMINATIONS", "FrameworkParams", "object_cloud", "run_framework", "DepthCapture",
           "GraspOutcome", "ProbeResult", "Robot", "SimulatedRobot", "derive_seed", "Trace"]
