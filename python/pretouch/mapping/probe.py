"""A pretouch probe's readings, from :func:`pretouch.world.approach`, for the map.

Each seashell reading becomes a pipe-opening position and axis in the world (the wrist at
the reading's time, through :func:`pretouch.world.seashell_geometry`), whether it detected
(frequency below the sensor's threshold) and a distance from a Hz -> m sensor model: by
default the fingertip cavity that the world's readings come from (:func:`cavity_distance`,
so a reading maps back to the gap it was made at; docs/decisions.md 21), or the bare
closed-open pipe of thesis 3.2 (:func:`pipe_distance`), or any callable, e.g. a fitted
:class:`pretouch.experiments.calibration.SensorCalibration`'s ``distance``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .._core import world as _w
from ..acoustics import Pipe
from ..world.sensors import PipeAudioModel, seashell_geometry

__all__ = ["ProbeReadings", "cavity_distance", "insert_probe", "pipe_distance", "probe_readings"]


@dataclass
class ProbeReadings:
    """Per reading k: ``origins`` (K, 3) [m], ``axes`` (K, 3) unit, ``detected`` (K,) bool,
    ``distances`` (K,) [m] (inf where the model gives none), ``time`` (K,) [s],
    ``frequency`` (K,) [Hz] (NaN for a free-space reading that was not simulated, see
    :func:`probe_readings`' ``reading_period``)."""

    origins: np.ndarray
    axes: np.ndarray
    detected: np.ndarray
    distances: np.ndarray
    time: np.ndarray
    frequency: np.ndarray


def pipe_distance(pipe: Pipe | None = None) -> Callable[[np.ndarray], np.ndarray]:
    """Hz -> m through the pipe's h(f0); inf at or above the open pipe's f0, NaN stays NaN."""
    pipe = pipe or Pipe()
    f_open = float(pipe.resonance_frequency(1.0))  # h = 1 m: the open pipe

    def model(frequency: np.ndarray) -> np.ndarray:
        f = np.asarray(frequency, float)
        out = np.full(f.shape, np.inf)
        ok = np.isfinite(f) & (f > 0) & (f < f_open * (1 - 1e-9))
        if ok.any():
            out[ok] = pipe.distance(f[ok])
        out[~np.isfinite(f)] = np.nan
        return out

    return model


def cavity_distance(model: PipeAudioModel | None = None, obstacle_radius: float = math.inf,
                    absorption: float = 0.0) -> Callable[[np.ndarray], np.ndarray]:
    """Hz -> m through the fingertip cavity of :class:`pretouch.world.PipeAudioModel` (the
    model the world's seashell readings come from) facing a surface of radius
    ``obstacle_radius`` [m] and ``absorption``: inf at or above the free cavity's f0, 0 at
    or below its f0 at contact, NaN stays NaN."""
    model = model or PipeAudioModel()
    sensor = model.facing(obstacle_radius, absorption)
    f_contact, f_free = sensor.resonance_frequency(1e-9), sensor.resonance_frequency(math.inf)

    def distance(frequency: np.ndarray) -> np.ndarray:
        f = np.asarray(frequency, float)
        out = np.full(f.shape, np.inf)
        out[~np.isfinite(f)] = np.nan
        out[np.isfinite(f) & (f <= f_contact)] = 0.0
        inside = np.isfinite(f) & (f > f_contact) & (f < f_free)
        out[inside] = [model.distance(x, obstacle_radius, absorption) for x in f[inside]]
        return out

    return distance


def probe_readings(motion, world, opening: float | None = None, left: bool = True, gripper=None,
                   distance_model: Callable | None = None, reading_period: float | None = None,
                   geometry: dict | None = None) -> ProbeReadings:
    """Pipe poses, detections and distances of a motion's seashell readings.

    Parameters
    ----------
    motion : Motion
        From :func:`pretouch.world.approach` with a seashell sensor.
    world : World
    opening : float, optional
        Pad separation [m]; the motion's own by default.
    left : bool
        The fingertip that carries the sensor (the sensor's ``left``).
    gripper : Gripper, optional
    distance_model : callable, optional
        Frequency [Hz] -> distance [m]; :func:`cavity_distance` by default.
    reading_period : float, optional
        The sensor's reading period [s] (1 / its rate), for a motion whose seashell log
        starts late (:func:`pretouch.world.approach`'s ``sensing_range``): the readings the
        log skipped, at ``reading_period``, 2 ``reading_period``, ... before its first
        reading and up to the motion's stop, come first, as the free-space readings they
        stand for (docs/decisions.md S1): not detected, distance inf, frequency NaN (not
        simulated), at their poses on the path. None: the log's readings only.
    geometry : dict, optional
        The sensor's :func:`pretouch.world.seashell_geometry` keywords (its ``geometry``):
        ``mount="tip"`` puts the pipe poses on the finger's end face.

    Returns
    -------
    ProbeReadings
    """
    geometry = dict(geometry or {})
    if "seashell" not in motion.logs:
        raise ValueError("motion must have a 'seashell' log (approach with a SeashellSensor)")
    log = motion.logs["seashell"]
    t_log = np.asarray(log["time"], float)
    freq = np.asarray(log["frequency"], float)
    detected = np.asarray(log["detected"], bool)
    dist = np.asarray((distance_model or cavity_distance())(freq), float)
    if reading_period is not None:
        period = float(reading_period)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"reading_period must be > 0 s, got {reading_period!r}")
        # The whole path's grid k * period (k >= 1) before the log's first reading (a
        # reading of that grid, within rounding) and not past the stop.
        last = (round(t_log[0] / period) - 1) if t_log.size else \
            int(math.floor(float(motion.stop_time) / period + 1e-9))
        t_fill = np.arange(1, max(last, 0) + 1) * period
        t_fill = t_fill[t_fill <= float(motion.stop_time) + 1e-12]
        if t_fill.size:
            t_log = np.concatenate([t_fill, t_log])
            freq = np.concatenate([np.full(t_fill.size, np.nan), freq])
            detected = np.concatenate([np.zeros(t_fill.size, bool), detected])
            dist = np.concatenate([np.full(t_fill.size, np.inf), dist])
    wrists = np.asarray(motion.wrist, float)
    # A straight motion: translation interpolated, orientation fixed.
    position = np.column_stack([np.interp(t_log, motion.time, wrists[:, d, 3]) for d in range(3)]) \
        if t_log.size else np.empty((0, 3))
    ops = np.interp(t_log, motion.time, motion.opening) if opening is None else np.full(t_log.size, float(opening))
    poses = np.repeat(wrists[:1], len(t_log), axis=0)
    poses[:, :3, 3] = position
    if opening is not None:
        # One opening: every pose in one core call (the same geometry, pose by pose).
        track = _w.seashell_geometry_track(world, gripper or _w.Gripper(), poses, float(opening), bool(left),
                                           **geometry)
        origins, axes = np.asarray(track.origin), np.asarray(track.direction)
    else:
        origins, axes = np.empty((len(t_log), 3)), np.empty((len(t_log), 3))
        for k in range(len(t_log)):
            g = seashell_geometry(world, poses[k], float(ops[k]), left=left, gripper=gripper, **geometry)
            origins[k], axes[k] = g.origin, g.direction
    return ProbeReadings(origins, axes, detected, dist, t_log, freq)


def insert_probe(occupancy_map, readings: ProbeReadings):
    """Applies the pretouch inverse sensor model for every reading; returns ProbeStats."""
    d = np.where(np.isfinite(readings.distances), readings.distances, 0.0)
    return occupancy_map.insert_pretouch(readings.origins, readings.axes, readings.detected.astype(float), d)
