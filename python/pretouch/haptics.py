"""Haptic rendering of thesis chapter 6: a 3-DOF proxy held out of spherical forbidden
regions around every cloud point (Ryden & Chizeck's virtual fixtures, docs/reference.md
section 7), on a cloud that grows while the 1 kHz loop runs, and the device side.

The renderer is compiled (:class:`HapticRenderer`, a god-object / constraint-projection
proxy on the union of spheres; docs/haptics.md gives the method and why). This module
adds keyword construction of :class:`ProxyParams` (its defaults live in C++), the device
interface -- :class:`HapticDevice`, two methods, so binding a real arm is one class --
the workspace map, a simulated device, a CSV trajectory replay and the loop that ties
them together.

Units: metres, seconds, newtons. Positions are (3,) arrays, clouds (N, 3).

Example
-------
>>> import numpy as np
>>> from pretouch import haptics
>>> r = haptics.HapticRenderer(haptics.proxy_params(damping=0.0))
>>> r.insert(np.zeros((1, 3)))                      # one point at the origin
1
>>> _ = r.update([0.0, 0.0, 0.01], 1e-3)            # the proxy starts at the HIP
>>> s = r.update([0.0, 0.0, 0.001], 1e-3)           # HIP 2 mm inside the 3 mm sphere
>>> round(float(s.proxy[2]), 6), round(float(s.force[2]), 3)
(0.003, 1.6)
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np

from ._core import haptics as _h
from . import _params
from .errors import InputError

ProxyParams = _h.ProxyParams
HapticState = _h.HapticState
SphereCloud = _h.SphereCloud
HapticRenderer = _h.HapticRenderer

#: The haptic loop's rate [Hz] (docs/reference.md section 7).
LOOP_RATE = 1000.0

__all__ = ["ProxyParams", "HapticState", "SphereCloud", "HapticRenderer", "LOOP_RATE", "proxy_params",
           "HapticDevice", "Workspace", "SimulatedDevice", "CsvReplayDevice", "HapticLog", "run",
           "write_trajectory_csv"]


_params.picklable(ProxyParams)  # pickles by its fields (for worker processes)


def proxy_params(base: ProxyParams | None = None, **overrides: Any) -> ProxyParams:
    """:class:`ProxyParams` (the C++ defaults, or a copy of ``base``) with ``overrides``.

    Fields: radius [m], stiffness [N/m], damping [N s/m], force_limit [N], max_step [m],
    max_iterations.

    Raises
    ------
    InputError
        For an unknown name, a wrong type or a value out of range (the message names it).
    """
    return _params.with_overrides(ProxyParams, base, overrides, "proxy")


@runtime_checkable
class HapticDevice(Protocol):
    """What the loop needs of a device: binding a real arm (OpenHaptics, CHAI3D) is one class.

    Both methods use the device's own frame (metres, newtons). A simulated device may also
    have ``advance(dt)``, which the loop calls after each tick to move its clock.
    """

    def read_position(self) -> np.ndarray:
        """The stylus tip, shape (3,) [m]; NaN when the device has no reading."""
        ...

    def write_force(self, force: np.ndarray) -> None:
        """Command the force, shape (3,) [N]."""
        ...


def _vec3(value, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape != (3,):
        raise InputError(f"{name} must have shape (3,), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite, got {a.tolist()}")
    return a


@dataclass(frozen=True)
class Workspace:
    """Device frame -> world (HIP) frame: ``hip = offset + scale * x_device``.

    Parameters
    ----------
    scale : float
        World metres per device metre (> 0); 2 maps the Touch's ~0.16 m reach onto 0.32 m.
    offset : array_like, shape (3,)
        World position [m] of the device origin.
    force_scale : float
        Device force per world force (>= 0); 1 sends the rendered force unchanged.
    """

    scale: float = 1.0
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    force_scale: float = 1.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise InputError(f"scale must be finite and > 0, got {self.scale}")
        if not (np.isfinite(self.force_scale) and self.force_scale >= 0):
            raise InputError(f"force_scale must be finite and >= 0, got {self.force_scale}")
        object.__setattr__(self, "offset", _vec3(self.offset, "offset"))

    def to_world(self, x_device) -> np.ndarray:
        """HIP [m] of a device position (NaN stays NaN: the renderer turns it into zero force)."""
        return self.offset + self.scale * np.asarray(x_device, dtype=float)

    def to_device(self, x_world) -> np.ndarray:
        """The inverse of :meth:`to_world`."""
        return (np.asarray(x_world, dtype=float) - self.offset) / self.scale

    def force_to_device(self, force_world) -> np.ndarray:
        """Device force [N] of a rendered world force."""
        return self.force_scale * np.asarray(force_world, dtype=float)


class SimulatedDevice:
    """A stylus of mass ``mass`` held by a hand that pulls it toward ``hand(t)`` through a
    spring-damper; the rendered force pushes back. Semi-implicit Euler at the loop's dt.

    Parameters
    ----------
    hand : callable
        ``hand(t) -> (3,)`` the hand's aim [m, device frame] at time t [s].
    mass : float
        Moving mass [kg]; 0.045 is the Geomagic Touch's apparent tip mass.
    hand_stiffness, hand_damping : float
        The grip [N/m], [N s/m]: illustrative values, not measured ones.
    """

    def __init__(self, hand: Callable[[float], Any], mass: float = 0.045, hand_stiffness: float = 300.0,
                 hand_damping: float = 3.0) -> None:
        for name, v in (("mass", mass), ("hand_stiffness", hand_stiffness)):
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be finite and > 0, got {v}")
        if not (np.isfinite(hand_damping) and hand_damping >= 0):
            raise InputError(f"hand_damping must be finite and >= 0, got {hand_damping}")
        self.hand, self.mass, self.k, self.b = hand, float(mass), float(hand_stiffness), float(hand_damping)
        self.t = 0.0
        self.x = _vec3(hand(0.0), "hand(0)").copy()
        self.v = np.zeros(3)
        self.force = np.zeros(3)

    def read_position(self) -> np.ndarray:
        return self.x.copy()

    def write_force(self, force) -> None:
        self.force = np.asarray(force, dtype=float).copy()

    def advance(self, dt: float) -> None:
        """Moves the stylus by dt [s] under the hand's pull and the last force written."""
        aim = _vec3(self.hand(self.t), "hand(t)")
        a = (self.k * (aim - self.x) - self.b * self.v + self.force) / self.mass
        self.v = self.v + dt * a
        self.x = self.x + dt * self.v
        self.t += dt


class CsvReplayDevice:
    """Replays a recorded trajectory: a CSV with header ``t,x,y,z`` (s, m, device frame),
    linearly interpolated at the loop's clock; forces written are kept in :attr:`forces`.

    A NaN position in the file is replayed as NaN (a device dropout). Times must be finite
    and strictly increasing; past the end the last position is held.
    """

    def __init__(self, path: str | Path) -> None:
        path = Path(path)
        try:
            with path.open(newline="") as f:
                rows = list(csv.reader(f))
        except OSError as e:
            raise InputError(f"path cannot be read: {e}") from None
        if not rows or [c.strip() for c in rows[0]] != ["t", "x", "y", "z"]:
            raise InputError(f"{path}: the header must be t,x,y,z")
        try:
            data = np.array([[float(c) for c in row] for row in rows[1:] if row], dtype=float)
        except ValueError as e:
            raise InputError(f"{path}: every value must be a number ({e})") from None
        if data.ndim != 2 or data.shape[0] < 1 or data.shape[1] != 4:
            raise InputError(f"{path}: needs at least one row of 4 values")
        t = data[:, 0]
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InputError(f"{path}: t must be finite and strictly increasing")
        self.times, self.positions = t, data[:, 1:]
        self.t = float(t[0])
        self.forces: list[np.ndarray] = []

    @property
    def duration(self) -> float:
        """Recorded span [s]."""
        return float(self.times[-1] - self.times[0])

    def read_position(self) -> np.ndarray:
        i = int(np.searchsorted(self.times, self.t, side="right"))
        if i <= 0:
            return self.positions[0].copy()
        if i >= len(self.times):
            return self.positions[-1].copy()
        w = (self.t - self.times[i - 1]) / (self.times[i] - self.times[i - 1])
        return (1 - w) * self.positions[i - 1] + w * self.positions[i]

    def write_force(self, force) -> None:
        self.forces.append(np.asarray(force, dtype=float).copy())

    def advance(self, dt: float) -> None:
        self.t += dt


def write_trajectory_csv(path: str | Path, t, positions) -> None:
    """Writes a trajectory for :class:`CsvReplayDevice`: t shape (N,) [s], positions (N, 3) [m]."""
    t = np.asarray(t, dtype=float)
    positions = np.asarray(positions, dtype=float)
    if t.ndim != 1 or positions.shape != (len(t), 3):
        raise InputError(f"positions must have shape ({len(t)}, 3), got {positions.shape}")
    with Path(path).open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "x", "y", "z"])
        for ti, p in zip(t, positions):
            w.writerow([repr(float(ti))] + [repr(float(v)) for v in p])


@dataclass
class HapticLog:
    """Per-tick record of :func:`run`: t (N,) [s]; hip, proxy (N, 3) [m]; force (N, 3) [N,
    world frame]; valid (N,) bool; active (N,) touching spheres."""

    t: np.ndarray
    hip: np.ndarray
    proxy: np.ndarray
    force: np.ndarray
    valid: np.ndarray
    active: np.ndarray


def run(renderer: HapticRenderer, device: HapticDevice, duration: float, workspace: Workspace | None = None,
        rate: float = LOOP_RATE, realtime: bool = False,
        on_tick: Callable[[int, HapticState], None] | None = None) -> HapticLog:
    """The haptic loop: read the device, update the proxy, write the force, ``rate`` times a second.

    Parameters
    ----------
    duration : float
        Seconds to run (> 0).
    realtime : bool
        Pace ticks by the wall clock (a real device); otherwise run as fast as possible and
        call ``device.advance(dt)`` after each tick (simulated time).
    on_tick : callable, optional
        ``on_tick(i, state)`` after each tick (e.g. to stream points into ``renderer``).
    """
    if not (np.isfinite(duration) and duration > 0):
        raise InputError(f"duration must be finite and > 0, got {duration}")
    if not (np.isfinite(rate) and rate > 0):
        raise InputError(f"rate must be finite and > 0, got {rate}")
    if not isinstance(device, HapticDevice):
        raise InputError("device must have read_position() and write_force(force)")
    ws = workspace or Workspace()
    dt = 1.0 / rate
    n = int(round(duration * rate))
    log = HapticLog(np.arange(n) * dt, np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)),
                    np.empty(n, bool), np.empty(n, np.int32))
    advance = getattr(device, "advance", None)
    start = time.perf_counter()
    for i in range(n):
        if realtime:
            delay = start + i * dt - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
        s = renderer.update(ws.to_world(device.read_position()), dt)
        device.write_force(ws.force_to_device(s.force))
        log.hip[i], log.proxy[i], log.force[i] = s.hip, s.proxy, s.force
        log.valid[i], log.active[i] = s.valid, s.active_constraints
        if on_tick is not None:
            on_tick(i, s)
        if not realtime and advance is not None:
            advance(dt)
    return log
