"""Sensors carried by the gripper, and the motions that read them.

Three sensors, each sampled at its own rate along a motion:

- :class:`SeashellSensor` -- the seashell pretouch sensor at the left fingertip. The C++ core
  casts rays over the pipe opening's 2.5 mm disk (:func:`seashell_geometry`); the distance
  track then drives a pluggable *reading model* that turns distance [m] into readings at
  the DSP's rate (21.5 Hz): :class:`PipeAudioModel` (seeded white noise through
  the simulator's cavity response and the project's DSP) or
  :class:`SimChainModel` (the full signal chain of :mod:`pretouch.sim`, the default).
  ``detected = frequency < threshold`` (thesis 9,500 Hz; ``preset("deployed")`` 8,650 Hz).
- :class:`BeamSensor` -- the IR beam sensor's four beams across the finger gap at 500 Hz.
- :class:`PressureSensor` -- the PR2 fingertip pressure pads (15 pad elements each), raw
  and high-passed, at 24.4 Hz; contact = raw > 0.4 N or high-passed > 0.05 N (thesis 4.1).

Motions (:func:`approach`, :func:`close`, :func:`move_to`) return a :class:`Motion`: the
trajectory and every sensor's time-stamped log as numpy arrays, and why it stopped. The
world is static and each motion is planned in advance (constant speed), so the sensors are
simulated along the whole planned path and the motion is cut at the first sample that
meets a stop condition; samples after it are dropped, so the result is what a causal
controller would have seen. Same seed, same motion. SI units throughout; every constant is
in docs/world.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .. import _checks
from .. import sim as _sim
from .._core import world as _w
from ..dsp import SeashellConfig, SeashellEstimator
from ..materials import Material
from .gripper import reachability

#: The thesis's detection threshold (lower quartile of the readings at 3 mm) [Hz].
THESIS_THRESHOLD = 9500.0
#: The deployed code's threshold [Hz] (docs/reference.md section 3).
DEPLOYED_THRESHOLD = 8650.0
#: Deployed probing: 0.2 mm per reading [m] and give up after 19 s (docs/reference.md section 3).
DEPLOYED_STEP_PER_READING = 0.2e-3
DEPLOYED_GIVE_UP = 19.0
#: Wrist-frame x of the IR beams, channels 1-4 [m] (assumed, sensors.hpp), from the C++ model.
BEAM_X = tuple(_w.BeamParams().x)
_PRESSURE = _w.PressureParams()
_GRASP_OPENING = _w.GraspParams().opening
_GRASP_EFFORT = _w.GraspParams().effort

#: Early stop of :func:`approach`: the sensors are first simulated until the pipe is this
#: close to a surface (true geometry) plus :data:`SEGMENT_MARGIN` readings [m], and past it
#: only when the seashell sensor has not detected by then (docs/decisions.md A9).
SEGMENT_GAP = 1e-3
SEGMENT_MARGIN = 2
#: The seashell sensor's range for :func:`approach`'s ``sensing_range`` [m]: at 10 mm the
#: cavity's f0 is 10,244 Hz, 744 Hz above the thesis threshold, over 4 times the spread of
#: the default model's readings there (docs/decisions.md A9).
SENSING_RANGE = 10e-3
#: Where the seashell pipe can sit on a fingertip (:func:`seashell_geometry`'s ``mount``,
#: docs/decisions.md F20): on the pad face, or on the finger's end face.
SEASHELL_MOUNTS = ("pad", "tip")

STOP_REASONS = ("seashell", "beam", "pressure", "force_limit", "position_limit", "collision", "distance", "time")


def _rng(seed: int, *stream: int) -> np.random.Generator:
    """Independent, reproducible streams per (seed, sensor, ...)."""
    return np.random.default_rng([_checks.seed("seed", seed), *stream])


def _unit(name: str, v) -> np.ndarray:
    a = _checks.real_array(name, v, ndim=1)
    if a.size != 3 or not np.linalg.norm(a) > 0:
        raise ValueError(f"{name} must be a non-zero 3-vector, got {v!r}")
    return a / np.linalg.norm(a)


def _pose(name: str, v) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite (4, 4) pose, got shape {a.shape}")
    return a


# ----------------------------------------------------------------------------- geometry

def seashell_geometry(world, wrist, opening: float, left: bool = True, gripper=None,
                      **params) -> "_w.SeashellGeometry":
    """What the pipe opening on a fingertip sees.

    Parameters
    ----------
    world : World
    wrist : ndarray, shape (4, 4)
        Wrist frame -> world.
    opening : float
        Pad separation [m], in [0, 0.09].
    left : bool
        The left (+y) fingertip, looking along -y of the wrist; else the right one.
    **params
        Fields of ``SeashellParams`` (its C++ defaults otherwise): ``pipe_radius`` [m]
        (2.5e-3), ``disk_rings`` (2), ``rays_per_ring`` (8), ``extent_rings`` (5),
        ``extent_max_radius`` [m] (0.025), ``extent_tolerance`` [m] (3e-3), ``max_range``
        [m] (0.05), ``back_offset`` [m] (0.01), ``mount`` ("pad": on the pad face,
        looking along the closing direction; "tip": on the finger's end face
        ``tip_inset`` [m] (4e-3) outward of the pad face, looking along the wrist's x;
        docs/decisions.md F20).

    Returns
    -------
    SeashellGeometry
        A bound result: ``distance_mean``, ``distance_min``, ``distance_center`` [m] (signed, inf when
        nothing within max_range), ``hit_fraction``, ``object``, ``part``,
        ``obstacle_radius`` [m] (inf: larger than 25 mm), ``absorption``, ``porosity``,
        ``origin``, ``direction``.

    Examples
    --------
    >>> from pretouch.world import parse_scene
    >>> from pretouch.world.gripper import grasp_pose
    >>> world = parse_scene({"objects": [{"kind": "paper_box", "position": [0.0, 0.0]}]}).build_world()
    >>> wrist = grasp_pose([0.0, 0.0, 0.78], [1, 0, 0], [0, 1, 0])  # pads at y = +-0.034: 4 mm off
    >>> round(seashell_geometry(world, wrist, 0.068).distance_mean, 6)
    0.004
    """
    return _w.seashell_geometry(world, gripper or _w.Gripper(), _pose("wrist", wrist), opening, left, **params)


# ----------------------------------------------------------------------------- reading models

@dataclass
class PipeAudioModel:
    """Seashell readings from the simulator's cavity model and the project's DSP.

    Each reading block of ``samples_per_reading`` samples: seeded white noise (the
    thesis's stimulus is band-limited white noise) filtered by the cavity response of
    :class:`pretouch.sim.SensorModel` (the same cavity, obstacle correction and material
    loss as :class:`SimChainModel`: one model, so a reading means the same distance in
    both) at the block's mean distance h (quasi-static: the distance moves 0.2 mm per
    block at the deployed probing speed), plus microphone self-noise on both channels,
    read by :class:`pretouch.dsp.SeashellEstimator`. What it leaves out is the electronics
    (no amplifier noise, AGC or ADC), which :class:`SimChainModel` has.

    Parameters
    ----------
    sensor : pretouch.sim.SensorModel, optional
        The cavity (``SensorModel()``: the fingertip's 6 mm cavity, 10.9 kHz in free space;
        its obstacle radius and material are replaced by the facing surface's).
    config : SeashellConfig, optional
        The DSP (the thesis's values).
    noise_rms : float
        Microphone self-noise relative to the stimulus RMS (0.02: 34 dB below, as the demo).
    warmup : int
        Samples filtered before each block and dropped [samples], so that the cavity's
        ringing (Q ~ 30, a few ms) is settled: 1024 (23 ms at 44.1 kHz).
    min_gap : float
        Gaps below this read as this [m] (the pipe model needs h > 0; a pressed surface
        closes the pipe): 5e-5.
    """

    sensor: _sim.SensorModel = field(default_factory=_sim.SensorModel)
    config: SeashellConfig = field(default_factory=SeashellConfig)
    noise_rms: float = 0.02
    warmup: int = 1024
    min_gap: float = 5e-5

    name = "pipe"

    def __post_init__(self) -> None:
        _checks.non_negative_float("noise_rms", self.noise_rms)
        _checks.positive_int("warmup", self.warmup, minimum=0)
        _checks.positive_float("min_gap", self.min_gap)
        if not isinstance(self.config, SeashellConfig):
            raise ValueError(f"config must be a SeashellConfig, got {type(self.config).__name__}")
        if not isinstance(self.sensor, _sim.SensorModel):
            raise ValueError(f"sensor must be a pretouch.sim.SensorModel, got {type(self.sensor).__name__}")

    @property
    def sample_rate(self) -> float:
        """Audio samples per second [Hz]."""
        return self.config.sample_rate

    @property
    def samples_per_reading(self) -> int:
        """Samples per reading (2048: 21.5 readings/s)."""
        return self.config.samples_per_reading

    def facing(self, obstacle_radius: float = math.inf, absorption: float = 0.0) -> "_sim.SensorModel":
        """The cavity facing a surface of radius ``obstacle_radius`` [m] (inf: a large plane)
        and energy absorption ``absorption``."""
        radius = float(obstacle_radius) if obstacle_radius > 0 else math.inf
        return self.sensor.replace(obstacle_radius=radius,
                                   material=Material(name="facing", absorption=min(float(absorption), 0.999)))

    def resonance_frequency(self, distance: float, obstacle_radius: float = math.inf,
                            absorption: float = 0.0) -> float:
        """The cavity's f0 [Hz] at ``distance`` [m] (the same for :class:`SimChainModel`)."""
        return self.facing(obstacle_radius, absorption).resonance_frequency(distance)

    def distance(self, frequency: float, obstacle_radius: float = math.inf,
                 absorption: float = 0.0) -> float:
        """The gap [m] at which the cavity's f0 is ``frequency`` [Hz]: what a reading means.

        f0 rises strictly with the gap; solved by bisection on log h to 1e-12.

        Raises
        ------
        ValueError
            ``frequency`` outside (f0(1 nm), f0(free space)).
        """
        sensor = self.facing(obstacle_radius, absorption)
        f = _checks.positive_float("frequency", frequency)
        lo, hi = math.log(1e-9), math.log(1.0)
        if not sensor.resonance_frequency(math.exp(lo)) < f < sensor.resonance_frequency(math.inf):
            raise ValueError(f"frequency must be in ({sensor.resonance_frequency(math.exp(lo)):.1f}, "
                             f"{sensor.resonance_frequency(math.inf):.1f}) Hz, got {frequency}")
        while hi - lo > 1e-12:
            mid = 0.5 * (lo + hi)
            if sensor.resonance_frequency(math.exp(mid)) < f:
                lo = mid
            else:
                hi = mid
        return math.exp(0.5 * (lo + hi))

    def __call__(self, distance: np.ndarray, facing: dict, seed: int) -> dict:
        """Readings over a distance track.

        Parameters
        ----------
        distance : ndarray, shape (n,)
            Gap [m] at each audio sample (inf: nothing in front).
        facing : dict of ndarray, shape (n,)
            ``obstacle_radius`` [m], ``absorption``, ``porosity``, ``hit_fraction``.
        seed : int

        Returns
        -------
        dict with ``time`` [s] (block ends), ``frequency`` [Hz], ``snr`` [dB], ``distance``
        [m] (the block's gap used).
        """
        n_block = self.samples_per_reading
        fs = self.sample_rate
        count = distance.size // n_block
        m = 2 ** math.ceil(math.log2(2 * (n_block + self.warmup)))
        freqs = np.fft.rfftfreq(m, 1.0 / fs)
        est = SeashellEstimator(self.config)
        out = {k: np.empty(count) for k in ("time", "frequency", "snr", "distance")}
        for k in range(count):
            sl = slice(k * n_block, (k + 1) * n_block)
            d = distance[sl]
            finite = np.isfinite(d)
            h = float(np.mean(d[finite])) if finite.mean() >= 0.5 else math.inf
            if math.isfinite(h):
                h = max(h, self.min_gap)
                centre = sl.start + n_block // 2
                h_tf = self.facing(float(facing["obstacle_radius"][centre]),
                                   float(facing["absorption"][centre])).cavity_response(freqs, h)
            else:
                h_tf = self.sensor.cavity_response(freqs)
            rng = _rng(seed, 1, k)
            stimulus = rng.standard_normal(n_block + self.warmup)
            sensing = np.fft.irfft(np.fft.rfft(stimulus, m) * h_tf, m)[self.warmup:self.warmup + n_block]
            reference = stimulus[self.warmup:]
            sensing = sensing + self.noise_rms * rng.standard_normal(n_block)
            reference = reference + self.noise_rms * rng.standard_normal(n_block)
            r = est.push(sensing, reference)
            out["time"][k] = (k + 1) * n_block / fs
            out["frequency"][k] = r.frequency[0]
            out["snr"][k] = r.snr[0]
            out["distance"][k] = h
        return out


class SimChainModel:
    """Seashell readings from :mod:`pretouch.sim`'s full signal chain.

    The distance track drives ``pretouch.sim.simulate`` sample by sample (time-varying h),
    with the facing part's absorption as the sim's material, a quiet room plus the
    band-limited stimulus as the ambient sound; its ADC channels go through the DSP.
    """

    name = "sim"

    def __init__(self, config: SeashellConfig | None = None, stimulus_psd: float = 1e-9) -> None:
        self.config = SeashellConfig() if config is None else config
        if not isinstance(self.config, SeashellConfig):
            raise ValueError(f"config must be a SeashellConfig, got {type(self.config).__name__}")
        self.stimulus_psd = _checks.positive_float("stimulus_psd", stimulus_psd)
        # The ADC samples at the DSP's rate (35,738 Hz for the deployed PR2 preset).
        self.sensor = _sim.SensorModel(sample_rate=self.config.sample_rate)

    @property
    def sample_rate(self) -> float:
        return float(self.sensor.sample_rate)

    @property
    def samples_per_reading(self) -> int:
        return self.config.samples_per_reading

    def __call__(self, distance: np.ndarray, facing: dict, seed: int) -> dict:
        sim = _sim
        absorption = facing["absorption"][np.isfinite(distance)]
        material = Material(name="facing", absorption=float(np.median(absorption)) if absorption.size else 0.0)
        d = np.where(np.isfinite(distance), np.maximum(distance, 5e-5), np.inf)
        rec = sim.simulate([sim.QuietRoom(), sim.BandLimitedNoise(psd=self.stimulus_psd)], d, n=d.size,
                           sensor=self.sensor.with_material(material), seed=_checks.seed("seed", seed))
        r = rec.readings(self.config)
        n_block = self.samples_per_reading
        block = np.array([np.mean(d[k * n_block:(k + 1) * n_block]) for k in range(len(r))])
        return {"time": np.asarray(r.time, float), "frequency": np.asarray(r.frequency, float),
                "snr": np.asarray(r.snr, float), "distance": block}


def default_model():
    """The seashell sensor's default reading model: :class:`SimChainModel`."""
    return SimChainModel()


# ----------------------------------------------------------------------------- sensors

@dataclass
class SeashellSensor:
    """The seashell pretouch sensor on a fingertip.

    Parameters
    ----------
    model : callable, optional
        ``model(distance (n,) [m], facing: dict of (n,), seed) -> dict(time [s],
        frequency [Hz], snr [dB])`` with attributes ``sample_rate`` [Hz] and
        ``samples_per_reading``; :func:`default_model` when omitted.
    threshold : float
        Detected when the frequency is below this [Hz] (thesis 9,500).
    left : bool
        On the left fingertip, else the right (looking along -y, +y of the wrist on the
        pad, along its x on the tip: ``geometry["mount"]``).
    geometry_per_reading : int
        Ray casts of the opening per reading block (8: every 0.025 mm at the deployed
        probing speed); the distance is interpolated linearly between them.
    geometry : dict
        Keyword arguments of :func:`seashell_geometry`.
    """

    model: Callable | None = None
    threshold: float = THESIS_THRESHOLD
    left: bool = True
    geometry_per_reading: int = 8
    geometry: dict = field(default_factory=dict)

    name = "seashell"

    def __post_init__(self) -> None:
        if self.model is None:
            self.model = default_model()
        if not callable(self.model):
            raise ValueError(f"model must be callable, got {type(self.model).__name__}")
        for attr in ("sample_rate", "samples_per_reading"):
            if not hasattr(self.model, attr):
                raise ValueError(f"model must have a {attr} attribute")
        _checks.positive_float("threshold", self.threshold)
        _checks.positive_int("geometry_per_reading", self.geometry_per_reading)

    @classmethod
    def preset(cls, name: str, **kwargs) -> "SeashellSensor":
        """``"thesis"`` (9,500 Hz, the thesis's DSP) or ``"deployed"`` (8,650 Hz).

        The deployed threshold is on the PR2 node's scale (bins of 34 Hz instead of 34.90 Hz:
        2.58 % low), so ``"deployed"`` reads through the ``deployed_pr2`` DSP preset at
        35,738 Hz unless a ``model`` is given.
        """
        thresholds = {"thesis": THESIS_THRESHOLD, "deployed": DEPLOYED_THRESHOLD}
        if name not in thresholds:
            raise ValueError(f"name must be one of {sorted(thresholds)}, got {name!r}")
        if name == "deployed" and kwargs.get("model") is None:
            kwargs["model"] = SimChainModel(SeashellConfig.preset("deployed_pr2"))
        return cls(threshold=thresholds[name], **kwargs)

    @property
    def rate(self) -> float:
        """Readings per second [Hz] (21.5 for the thesis's DSP)."""
        return self.model.sample_rate / self.model.samples_per_reading

    def simulate(self, world, gripper, path, duration: float, seed: int) -> dict:
        n_block = int(self.model.samples_per_reading)
        fs = float(self.model.sample_rate)
        n_readings = int(math.floor(duration * self.rate + 1e-9))
        if n_readings == 0:
            return {k: np.empty(0) for k in ("time", "frequency", "snr", "detected", "distance",
                                              "distance_min", "hit_fraction", "obstacle_radius")}
        n = n_readings * n_block
        tg = np.arange(n_readings * self.geometry_per_reading + 1) * (n_block / fs / self.geometry_per_reading)
        keys = ("distance_mean", "distance_min", "hit_fraction", "obstacle_radius", "absorption", "porosity")
        geo = {k: np.empty(tg.size) for k in keys}
        # A path with a batch form (approach's straight line) gives every pose at once.
        batch = getattr(path, "batch", None)
        if batch is not None:
            # One core call for the whole sweep: the same geometry, pose by pose.
            wrists, opening = batch(tg)
            track = _w.seashell_geometry_track(world, gripper, wrists, opening, self.left, **self.geometry)
            for k in keys:
                geo[k][:] = getattr(track, k)
        else:
            for j, t in enumerate(tg):
                wrist, opening = path(t)
                g = _w.seashell_geometry(world, gripper, wrist, opening, self.left, **self.geometry)
                for k in keys:
                    geo[k][j] = getattr(g, k)
        ta = np.arange(n) / fs
        d = geo["distance_mean"]
        finite = np.isfinite(d)
        nearest = np.clip(np.rint(ta / tg[1]).astype(int), 0, tg.size - 1)
        if finite.sum() >= 2:
            track = np.interp(ta, tg[finite], d[finite])
            track[~finite[nearest]] = np.inf
        else:
            track = np.where(finite[nearest], d[nearest], np.inf)
        facing = {k: geo[k][nearest] for k in ("obstacle_radius", "absorption", "porosity", "hit_fraction")}
        r = self.model(track, facing, seed)
        # Geometry at each reading's block end, for the log.
        ends = np.arange(1, n_readings + 1) * self.geometry_per_reading
        return {"time": np.asarray(r["time"], float), "frequency": np.asarray(r["frequency"], float),
                "snr": np.asarray(r["snr"], float),
                "detected": np.asarray(r["frequency"]) < self.threshold,
                "distance": geo["distance_mean"][ends], "distance_min": geo["distance_min"][ends],
                "hit_fraction": geo["hit_fraction"][ends], "obstacle_radius": geo["obstacle_radius"][ends]}


@dataclass
class BeamSensor:
    """The IR beam sensor: four beams from the right pad to the left (thesis 3.5).

    Parameters
    ----------
    rate : float
        Readings per beam per second [Hz]: 500, the PicoBlaze's 2 kHz channel cycle over
        four channels (the firmware co-simulation, docs/firmware).
    beam_x : sequence of 4 floats
        Wrist-frame x of channels 1-4 [m] (:data:`BEAM_X`, assumed).
    transparent_transmission : float
        IR power fraction passing each transparent surface (0.9, the C++ ``BeamParams``).
    """

    rate: float = 500.0
    beam_x: Sequence[float] = BEAM_X
    transparent_transmission: float = _w.BeamParams().transparent_transmission

    name = "beam"

    def __post_init__(self) -> None:
        _checks.positive_float("rate", self.rate)
        if len(self.beam_x) != 4:
            raise ValueError(f"beam_x must have 4 elements, got {len(self.beam_x)}")

    def read(self, world, gripper, wrist, opening: float) -> "_w.BeamReadings":
        """The four beams now: ``broken`` (4,), ``byte`` (4,), ``transmission`` (4,)."""
        return _w.ir_beams(world, gripper, wrist, opening, beam_x=list(self.beam_x),
                           transparent_transmission=self.transparent_transmission)

    def simulate(self, world, gripper, path, duration: float, seed: int) -> dict:
        t = np.arange(1, int(math.floor(duration * self.rate + 1e-9)) + 1) / self.rate
        broken = np.zeros((t.size, 4), bool)
        byte = np.zeros((t.size, 4), np.int32)
        for i, ti in enumerate(t):
            r = self.read(world, gripper, *path(ti))
            broken[i], byte[i] = r.broken, r.byte
        return {"time": t, "broken": broken, "byte": byte, "detected": broken.any(axis=1)}


@dataclass
class PressureSensor:
    """The PR2 fingertip pressure pads, raw and high-passed (thesis 4.1).

    Parameters
    ----------
    rate : float
        Samples per second [Hz]: 24.4, the PR2 pressure arrays' rate.
    highpass_cutoff : float
        First-order high-pass cutoff [Hz]: 5, as the PR2 gripper sensor controller
        (tau = 1 / (2 pi 5 Hz) = 31.8 ms).
    raw_threshold : float
        Contact when either pad's raw force exceeds this [N]: 0.4, the thesis's lowered
        value (the controller's default is 1.2).
    highpass_threshold : float
        ... or its high-passed force exceeds this [N]: 0.05 (default 0.1).
    noise : float
        Gaussian noise on each pad's total [N], seeded: 0.005, a tenth of the high-pass
        threshold, which the thesis set as low as it could without false positives.
    """

    rate: float = 24.4
    highpass_cutoff: float = 5.0
    raw_threshold: float = 0.4
    highpass_threshold: float = 0.05
    noise: float = 0.005

    name = "pressure"

    def __post_init__(self) -> None:
        for n in ("rate", "highpass_cutoff", "raw_threshold", "highpass_threshold"):
            _checks.positive_float(n, getattr(self, n))
        _checks.non_negative_float("noise", self.noise)

    @classmethod
    def preset(cls, name: str, **kwargs) -> "PressureSensor":
        """``"thesis"`` (lowered thresholds 0.4 N / 0.05 N) or ``"pr2_default"`` (1.2 N / 0.1 N)."""
        presets = {"thesis": {}, "pr2_default": dict(raw_threshold=1.2, highpass_threshold=0.1)}
        if name not in presets:
            raise ValueError(f"name must be one of {sorted(presets)}, got {name!r}")
        return cls(**{**presets[name], **kwargs})

    @property
    def tau(self) -> float:
        """High-pass time constant [s]."""
        return 1.0 / (2.0 * math.pi * self.highpass_cutoff)

    def simulate(self, world, gripper, path, duration: float, seed: int) -> dict:
        t = np.arange(1, int(math.floor(duration * self.rate + 1e-9)) + 1) / self.rate
        raw = np.zeros((t.size, 2))
        crushed = np.zeros((t.size, 2), bool)
        penetration = np.zeros((t.size, 2))
        elements = np.zeros((t.size, 2, _PRESSURE.elements_x, _PRESSURE.elements_z))
        for i, ti in enumerate(t):
            wrist, opening = path(ti)
            for side, left in enumerate((True, False)):
                p = _w.pad_pressure(world, gripper, wrist, opening, left)
                raw[i, side], crushed[i, side] = p.total, p.crushed
                penetration[i, side], elements[i, side] = p.penetration, p.elements
        true_force = raw.copy()
        raw = raw + self.noise * _rng(seed, 3).standard_normal(raw.shape)
        hp = np.column_stack([_w.high_pass(raw[:, s], self.tau, 1.0 / self.rate) for s in range(2)]) \
            if t.size else np.zeros((0, 2))
        detected = (raw > self.raw_threshold).any(axis=1) | (hp > self.highpass_threshold).any(axis=1)
        return {"time": t, "force": true_force, "raw": raw, "highpass": hp, "elements": elements,
                "penetration": penetration, "crushed": crushed, "detected": detected}


# ----------------------------------------------------------------------------- motions

@dataclass
class Motion:
    """A motion's result.

    Attributes
    ----------
    time : ndarray, shape (k,)
        Trajectory sample times [s] (every 1 / trajectory_rate, and the stop).
    wrist : ndarray, shape (k, 4, 4)
        Wrist poses (wrist -> world).
    opening : ndarray, shape (k,)
        Pad separation [m].
    stop_reason : str
        One of :data:`STOP_REASONS`.
    stop_time : float
        [s]
    logs : dict of dict of ndarray
        Per sensor name, its samples up to the stop, each with a ``time`` [s] column.
    crushed : bool
        Whether a pad crushed the object before the stop.
    simulated : float
        How far along the motion the sensors were simulated [s] (at least ``stop_time``;
        the whole planned duration without an early stop).
    """

    time: np.ndarray
    wrist: np.ndarray
    opening: np.ndarray
    stop_reason: str
    stop_time: float
    logs: dict
    crushed: bool = False
    simulated: float = math.nan

    @property
    def final_wrist(self) -> np.ndarray:
        return self.wrist[-1]

    @property
    def final_opening(self) -> float:
        return float(self.opening[-1])

    @property
    def travel(self) -> float:
        """Distance the wrist moved [m]."""
        return float(np.linalg.norm(self.wrist[-1, :3, 3] - self.wrist[0, :3, 3]))


def _sensors(sensors, default) -> list:
    sensors = list(default() if sensors is None else sensors)
    names = [getattr(s, "name", None) for s in sensors]
    for i, s in enumerate(sensors):
        if not hasattr(s, "simulate") or names[i] not in ("seashell", "beam", "pressure"):
            raise ValueError(f"sensors[{i}] must be a SeashellSensor, BeamSensor or PressureSensor")
    if len(set(names)) != len(names):
        raise ValueError(f"sensors must hold one sensor of each kind, got {names}")
    return sensors


def _run(world, gripper, path, duration, sensors, stop_on, seed, trajectory_rate, extra_stops,
         segment_ends: Sequence[float] | None = None, starts: dict | None = None,
         partial: bool = False) -> Motion | None:
    """Simulates the sensors along ``path`` and cuts the motion at the first stop.

    ``segment_ends`` (increasing times [s], the last one at or past every stop): the
    sensors are simulated up to the first end only, and again up to the next end only
    when no ``stop_on`` sensor detected in that stretch. That is exact for sensors whose
    log up to a time depends on the path up to that time alone (causal, seeded streams):
    a detection found in a stretch is the first one of the whole path, and every log cut
    at the stop is the same as the whole path's log cut there. None: simulate the whole
    ``duration`` at once.

    ``starts`` (sensor name -> time [s]): that sensor is simulated from that time on only
    (its log starts there; its seeded streams start there too, so its samples are other
    draws than the whole path's).

    ``partial``: the last segment end is not past every stop; without a detection up to
    it, None.
    """
    starts = starts or {}
    stop_on = tuple(stop_on)
    for s in stop_on:
        if s not in ("seashell", "beam", "pressure"):
            raise ValueError(f"stop_on must name sensors among ('seashell', 'beam', 'pressure'), got {s!r}")
    names = [s.name for s in sensors]
    for s in stop_on:
        if s not in names:
            raise ValueError(f"stop_on names {s!r} but sensors has no {s} sensor")
    ends = [duration] if not segment_ends else [min(float(e), duration) for e in segment_ends]
    for end in ends:
        logs = {s.name: _simulate_from(s, world, gripper, path, starts.get(s.name, 0.0), end, seed)
                for s in sensors}
        # Candidate stops: (time, priority, reason). Ties break by the order listed.
        candidates = [(duration, 9, extra_stops[0])]
        detected = False
        for name in stop_on:
            hit = np.flatnonzero(logs[name]["detected"])
            if hit.size:
                candidates.append((float(logs[name]["time"][hit[0]]), 0, name))
                detected = True
        for t, reason in extra_stops[1:]:
            if t is not None:
                candidates.append((t, 1, reason))
        stop_time, _, reason = min(candidates)
        if detected or stop_time <= end + 1e-12:
            break
    else:
        if partial:
            return None
    simulated = end
    for log in logs.values():
        keep = log["time"] <= stop_time + 1e-12
        for k in list(log):
            log[k] = log[k][keep]
    crushed = bool("pressure" in logs and logs["pressure"]["crushed"].any())
    tt = np.arange(0.0, stop_time, 1.0 / trajectory_rate)
    tt = np.append(tt, stop_time)
    if getattr(path, "batch", None) is not None:  # one opening for the whole straight line
        wrists, opening = path.batch(tt)
        openings = np.full(tt.size, float(opening))
    else:
        poses = [path(t) for t in tt]
        wrists, openings = np.array([p[0] for p in poses]), np.array([p[1] for p in poses])
    return Motion(tt, wrists, openings, reason, stop_time, logs, crushed, simulated)


def _simulate_from(sensor, world, gripper, path, start: float, end: float, seed: int) -> dict:
    """``sensor``'s log along ``path`` over [start, end] [s], its times on the path's clock."""
    if start <= 0.0:
        return sensor.simulate(world, gripper, path, end, seed)
    def shifted(t):
        return path(t + start)

    if getattr(path, "batch", None) is not None:
        shifted.batch = lambda times: path.batch(times + start)
    log = sensor.simulate(world, gripper, shifted, max(end - start, 0.0), seed)
    log["time"] = np.asarray(log["time"], float) + start
    return log


def _first_collision(world, gripper, path, duration, step_time, after: float | None = None) -> float | None:
    """The first time on the grid 0, step_time, ... up to ``duration`` [s] (only those past
    ``after`` when given; ``after`` 0.0 keeps them all) at which the gripper collides.

    A ``path`` with a ``batch`` attribute (the wrists at many times at once, one opening)
    is checked in one call to the core; otherwise pose by pose. Both give the same time.
    """
    grid = np.arange(0.0, duration + 1e-12, step_time)
    if after is not None and after > 0.0:
        grid = grid[grid > after]
    batch = getattr(path, "batch", None)
    if batch is not None:
        wrists, opening = batch(grid)
        hit = gripper.first_collision(world, wrists, opening)
        return None if hit is None else float(grid[hit[0]])
    for t in grid:
        wrist, opening = path(t)
        if gripper.collision(world, wrist, opening) is not None:
            return float(t)
    return None


def move_to(world, wrist, opening: float = _GRASP_OPENING, gripper=None, shoulder=None,
            max_reach: float | None = None, min_reach: float | None = None) -> dict:
    """Checks a target pose: reachable (the same arm model as :func:`pretouch.world.grasp`:
    reach, height and back-angle limits) and collision-free; the free-floating gripper is
    then simply there.

    Parameters
    ----------
    wrist : ndarray, shape (4, 4)
    opening : float
        Pad separation [m].
    shoulder, max_reach, min_reach : optional
        The reach model [m]; the C++ ``Reachability`` defaults when omitted.

    Returns
    -------
    dict with ``ok`` (bool), ``reason`` ("" when ok), ``wrist``, ``opening``.
    """
    gripper = gripper or _w.Gripper()
    wrist = _pose("wrist", wrist)
    why = reachability(shoulder, max_reach, min_reach).check(wrist)
    if why:
        return {"ok": False, "reason": f"unreachable: {why}", "wrist": wrist, "opening": opening}
    c = gripper.collision(world, wrist, opening)
    if c is not None:
        return {"ok": False, "reason": f"collision: {c[0]} with object {c[1]}", "wrist": wrist, "opening": opening}
    return {"ok": True, "reason": "", "wrist": wrist, "opening": opening}


def approach(world, wrist, direction, *, speed: float | None = None, max_distance: float | None = None,
             max_time: float = DEPLOYED_GIVE_UP, opening: float = _GRASP_OPENING, sensors=None,
             stop_on: Sequence[str] = ("seashell",), seed: int = 0, gripper=None,
             trajectory_rate: float = 100.0, check_collision: bool = True, early_stop: bool = True,
             segment_gap: float = SEGMENT_GAP, sensing_range: float | None = None) -> Motion:
    """Moves the wrist along ``direction`` at constant speed while the sensors report.

    Parameters
    ----------
    wrist : ndarray, shape (4, 4)
        Start pose (wrist -> world).
    direction : array_like, shape (3,)
        World direction of travel (normalized here).
    speed : float, optional
        [m/s]; the deployed 0.2 mm per seashell reading (4.3 mm/s at 21.5 Hz) by default.
    max_distance : float, optional
        Travel limit [m] (stop reason "distance").
    max_time : float
        Give up after this [s] (19 s deployed; stop reason "time").
    opening : float
        Pad separation during the approach [m].
    sensors : list, optional
        Sensor objects; a :class:`SeashellSensor`, :class:`BeamSensor` and
        :class:`PressureSensor` by default.
    stop_on : sequence of str
        Sensors whose detection stops the motion.
    seed : int
        Same seed, same motion.
    trajectory_rate : float
        Trajectory samples per second [Hz] in the result (and collision checks).
    check_collision : bool
        Stop ("collision") where the gripper's boxes first meet a part or the table.
    early_stop : bool
        Simulate the sensors only as far as needed (the same motion and logs): up to the
        collision (known from the geometry first) and, when the seashell sensor stops the
        motion, first up to where the pipe is ``segment_gap`` from a surface (plus
        :data:`SEGMENT_MARGIN` readings), the rest only without a detection there. False:
        along the whole planned path, then cut.
    segment_gap : float
        [m], :data:`SEGMENT_GAP` (1 mm).
    sensing_range : float, optional
        [m]. Given, the seashell sensor is simulated only from the reading before the pipe
        first comes within this distance of a surface (true geometry), and its log starts
        there: farther away its reading is the free-space one, and a detection there would
        be a false positive (:data:`SENSING_RANGE`, 10 mm, docs/decisions.md A9). Its
        noise then differs from the whole path's (other draws, the same seed). None: from
        the start.

    Returns
    -------
    Motion

    Raises
    ------
    ValueError
        A bad parameter (named).
    """
    gripper = gripper or _w.Gripper()
    wrist = _pose("wrist", wrist)
    segment_gap = _checks.positive_float("segment_gap", segment_gap)
    if sensing_range is not None:
        sensing_range = _checks.positive_float("sensing_range", sensing_range)
    direction = _unit("direction", direction)
    sensors = _sensors(sensors, lambda: [SeashellSensor(), BeamSensor(), PressureSensor()])
    shell = next((s for s in sensors if s.name == "seashell"), None)
    if speed is None:
        speed = DEPLOYED_STEP_PER_READING * (shell.rate if shell else SeashellSensor(model=PipeAudioModel()).rate)
    speed = _checks.positive_float("speed", speed)
    max_time = _checks.positive_float("max_time", max_time)
    _checks.positive_float("trajectory_rate", trajectory_rate)
    if not (0.0 <= opening <= gripper.max_opening):
        raise ValueError(f"opening must be in [0, {gripper.max_opening}], got {opening}")
    duration = max_time
    reason = "time"
    if max_distance is not None:
        max_distance = _checks.positive_float("max_distance", max_distance)
        if max_distance / speed < duration:
            duration, reason = max_distance / speed, "distance"

    start, velocity = wrist[:3, 3].copy(), direction * speed  # hoisted: path is called per reading

    def path(t):
        w = wrist.copy()
        w[:3, 3] = start + velocity * min(t, duration)
        return w, opening

    def batch(times):
        # path() at every time at once: the same products and sums, element by element.
        w = np.repeat(wrist[None], len(times), axis=0)
        w[:, :3, 3] = start + velocity * np.minimum(times, duration)[:, None]
        return w, opening

    path.batch = batch

    step = 1.0 / trajectory_rate
    if not early_stop and sensing_range is None:
        hit = _first_collision(world, gripper, path, duration, step) if check_collision else None
        return _run(world, gripper, path, duration, sensors, stop_on, seed, trajectory_rate,
                    [reason, (hit, "collision")])
    starts, first = {}, None
    if shell is not None:
        first_in_range, near = _first_within(world, gripper, path, duration, shell,
                                             (sensing_range or 0.0, segment_gap if early_stop else 0.0))
        if sensing_range is not None:
            # From the reading before the first one in range (its whole block counts), on
            # the whole path's reading grid; never in range: no reading at all.
            starts["seashell"] = duration if first_in_range is None else max(first_in_range - 1.0 / shell.rate, 0.0)
        if early_stop and "seashell" in tuple(stop_on) and near is not None:
            first = near + SEGMENT_MARGIN / shell.rate
    hit = None
    if first is not None and first < duration:
        # The first stretch: collisions and sensors only up to it. A seashell detection
        # there ends the motion, and the rest of the path is never looked at.
        hit = _first_collision(world, gripper, path, first, step, 0.0) if check_collision else None
        if hit is None:
            m = _run(world, gripper, path, duration, sensors, stop_on, seed, trajectory_rate,
                     [reason, (None, "collision")], [first], starts, partial=True)
            if m is not None:
                return m
            if check_collision:
                hit = _first_collision(world, gripper, path, duration, step, first)
    elif check_collision:
        hit = _first_collision(world, gripper, path, duration, step)
    cap = duration if hit is None else min(duration, hit)
    return _run(world, gripper, path, duration, sensors, stop_on, seed, trajectory_rate,
                [reason, (hit, "collision")], [cap] if early_stop else None, starts)


def _first_within(world, gripper, path, until: float, shell, gaps) -> list:
    """For each gap in ``gaps`` [m]: the first seashell reading time [s] (up to ``until``)
    at which the pipe's mean distance to a surface is at most that gap; None if it never is."""
    found = [None] * len(gaps)
    times = np.arange(1, int(math.floor(until * shell.rate + 1e-9)) + 1) / shell.rate
    batch = getattr(path, "batch", None)
    # In chunks of readings (one core call each with a batch path), stopping at the chunk
    # where every gap is found: the same times as reading by reading.
    chunk = 64 if batch is not None else 1
    for lo in range(0, times.size, chunk):
        ts = times[lo:lo + chunk]
        if batch is not None:
            wrists, opening = batch(ts)
            d = _w.seashell_geometry_track(world, gripper, wrists, opening, shell.left, **shell.geometry).distance_mean
        else:
            wrist, opening = path(ts[0])
            d = [_w.seashell_geometry(world, gripper, wrist, opening, shell.left, **shell.geometry).distance_mean]
        for i, g in enumerate(gaps):
            if found[i] is None:
                hit = np.flatnonzero(np.asarray(d) <= g)
                if hit.size:
                    found[i] = float(ts[hit[0]])
        if all(f is not None for f in found):
            break
    return found


def close(world, wrist, *, opening: float = _GRASP_OPENING, speed: float = 0.01, min_opening: float = 0.0,
          force_limit: float = _GRASP_EFFORT, sensors=None, stop_on: Sequence[str] = ("pressure",), seed: int = 0,
          gripper=None, trajectory_rate: float = 100.0) -> Motion:
    """Closes the fingers at constant speed until a sensor detects, the force limit or the
    position limit (thesis 4.1: with ``stop_on=("seashell",)`` the pretouch sensor stops the
    gripper before the pads squeeze; with ``("pressure",)`` the pads must feel it).

    Parameters
    ----------
    wrist : ndarray, shape (4, 4)
        Fixed wrist pose.
    opening : float
        Starting pad separation [m].
    speed : float
        Rate the opening shrinks [m/s] (each pad moves at half of it): 0.01.
    min_opening : float
        Position limit [m] (stop reason "position_limit").
    force_limit : float
        Stop when either pad's true force reaches this [N] ("force_limit"): 25 N, the grasp
        effort of :func:`pretouch.world.grasp`.
    sensors, stop_on, seed, trajectory_rate
        As :func:`approach`; the default sensors are a :class:`SeashellSensor` and a
        :class:`PressureSensor`.

    Returns
    -------
    Motion
    """
    gripper = gripper or _w.Gripper()
    wrist = _pose("wrist", wrist)
    speed = _checks.positive_float("speed", speed)
    force_limit = _checks.positive_float("force_limit", force_limit)
    if not (0.0 <= opening <= gripper.max_opening):
        raise ValueError(f"opening must be in [0, {gripper.max_opening}], got {opening}")
    if not (0.0 <= min_opening < opening):
        raise ValueError(f"min_opening must be in [0, opening), got {min_opening}")
    sensors = _sensors(sensors, lambda: [SeashellSensor(), PressureSensor()])
    duration = (opening - min_opening) / speed

    def path(t):
        return wrist, max(opening - speed * t, min_opening)

    # The force limit is the controller's own effort sensing (motor current), checked
    # against the true pad force along the path at the trajectory rate.
    t_force = None
    for t in np.arange(0.0, duration + 1e-12, 1.0 / trajectory_rate):
        w, o = path(t)
        if max(_w.pad_pressure(world, gripper, w, o, True).total,
               _w.pad_pressure(world, gripper, w, o, False).total) >= force_limit:
            t_force = float(t)
            break
    return _run(world, gripper, path, duration, sensors, stop_on, seed, trajectory_rate,
                ["position_limit", (t_force, "force_limit")])
