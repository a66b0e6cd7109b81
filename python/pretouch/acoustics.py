"""Acoustics of the seashell sensor's closed-open pipe (thesis section 3.2).

The resonance of a pipe closed at the microphone and open at the fingertip is
``f0 = c / (4 L_eff)`` with ``L_eff = L + dL + dL_obj(h)``: the radiation end correction
``dL`` of the opening and the obstacle correction ``dL_obj`` of Dalmont, Nederveen and
Joly (2001, thesis eq. 3.6), which grows as an object at distance ``h`` approaches.
Lengths are in metres, frequencies in hertz.

Example
-------
>>> from pretouch.acoustics import Pipe
>>> pipe = Pipe(length=5e-3, radius=2.5e-3)
>>> round(float(pipe.resonance_frequency(float("inf"))))
13125
>>> pipe.distance(pipe.resonance_frequency(2e-3)).round(6)
array(0.002)
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from . import _checks
from ._core import acoustics as _acoustics

SPEED_OF_SOUND_20C: float = _acoustics.SPEED_OF_SOUND_20C
PLANE_WAVE_LIMIT_KA: float = _acoustics.PLANE_WAVE_LIMIT_KA
LUMPED_ELEMENT_KL: float = _acoustics.LUMPED_ELEMENT_KL

_TERMINATIONS = {
    "unflanged": _acoustics.Termination.UNFLANGED,
    "infinite_flange": _acoustics.Termination.INFINITE_FLANGE,
    "baffled_piston": _acoustics.Termination.BAFFLED_PISTON,
    "finite_flange": _acoustics.Termination.FINITE_FLANGE,
}

_TERMINATION_NAMES = {v: k for k, v in _TERMINATIONS.items()}
#: The C++ default-built geometry: the one home of Pipe's defaults.
_DEFAULT = _acoustics.PipeGeometry()

#: End correction / radius of each termination without an obstacle.
END_CORRECTION_FACTORS = {
    "unflanged": _acoustics.UNFLANGED_END_CORRECTION,
    "infinite_flange": _acoustics.INFINITE_FLANGE_END_CORRECTION,
    "baffled_piston": _acoustics.BAFFLED_PISTON_END_CORRECTION,
}


class AcousticsWarning(UserWarning):
    """The pipe is outside the regime where the quarter-wave model predicts well."""


@dataclass(frozen=True)
class Pipe:
    """A closed-open cylindrical pipe.

    Parameters
    ----------
    length : float
        Physical length ``L`` [m]. The thesis's sensor: 5e-3.
    radius : float
        Inner radius ``a`` [m]. The thesis's sensor: 2.5e-3.
    wall_thickness : float
        Wall thickness ``w`` of eq. (3.6) [m]. The thesis does not state it; the default
        1.5e-3 reproduces its Fig. 3.2 figures within 4 % (docs/acoustics.md).
    termination : str
        ``"unflanged"`` (0.6133 a, the default: a thin tube), ``"infinite_flange"``
        (0.8216 a), ``"baffled_piston"`` (8a / 3 pi = 0.8488 a, the value the thesis
        quotes) or ``"finite_flange"`` (needs ``flange_radius``).
    flange_radius : float, optional
        Outer radius ``b`` >= ``radius`` of a finite flange [m].
    speed_of_sound : float
        ``c`` [m/s], 343.2 at 20 C.

    Raises
    ------
    ValueError
        A parameter is not finite and positive, or the termination is unknown.
    """

    length: float = _DEFAULT.length
    radius: float = _DEFAULT.radius
    wall_thickness: float = _DEFAULT.wall_thickness
    termination: str = _TERMINATION_NAMES[_DEFAULT.termination]
    flange_radius: float | None = None
    speed_of_sound: float = _DEFAULT.speed_of_sound

    def __post_init__(self) -> None:
        if self.termination not in _TERMINATIONS:
            raise ValueError(
                f"termination must be one of {sorted(_TERMINATIONS)}, got {self.termination!r}")
        if self.termination == "finite_flange" and self.flange_radius is None:
            raise ValueError("flange_radius must be given for termination='finite_flange'")
        self._geometry().validate()

    @classmethod
    def _from_geometry(cls, g: "_acoustics.PipeGeometry") -> "Pipe":
        """The Pipe of a C++ PipeGeometry."""
        term = _TERMINATION_NAMES[g.termination]
        return cls(length=g.length, radius=g.radius, wall_thickness=g.wall_thickness,
                   termination=term,
                   flange_radius=g.flange_radius if term == "finite_flange" else None,
                   speed_of_sound=g.speed_of_sound)

    def _geometry(self) -> _acoustics.PipeGeometry:
        g = _acoustics.PipeGeometry()
        g.length = _checks.positive_float("length", self.length)
        g.radius = _checks.positive_float("radius", self.radius)
        g.wall_thickness = _checks.non_negative_float("wall_thickness", self.wall_thickness)
        g.termination = _TERMINATIONS[self.termination]
        g.flange_radius = 0.0 if self.flange_radius is None else float(self.flange_radius)
        g.speed_of_sound = _checks.positive_float("speed_of_sound", self.speed_of_sound)
        return g

    def end_correction(self) -> float:
        """Radiation end correction ``dL`` of the open end, no obstacle [m]."""
        return _acoustics.radiation_end_correction(self._geometry())

    def obstacle_end_correction(self, distance, obstacle_radius: float = math.inf) -> np.ndarray:
        """Obstacle end correction ``dL_obj`` of eq. (3.6) [m].

        Parameters
        ----------
        distance : array_like
            Gap ``h`` between the opening and the object [m], > 0; ``inf`` gives 0.
        obstacle_radius : float
            Radius ``d`` of the object facing the opening [m] (``inf``: a large flat
            surface). The thesis calls it the object's "width"; Dalmont's formula uses
            the radius.
        """
        return _acoustics.obstacle_end_correction(distance, self.radius, self.wall_thickness,
                                                  obstacle_radius)

    def effective_length(self, distance, obstacle_radius: float = math.inf) -> np.ndarray:
        """``L_eff = L + dL + dL_obj(h)`` [m] (eq. 3.7) for each distance [m]."""
        return _acoustics.effective_length(self._geometry(), distance, obstacle_radius)

    def resonance_frequency(self, distance, obstacle_radius: float = math.inf) -> np.ndarray:
        """Fundamental ``f0 = c / (4 L_eff)`` [Hz] (eq. 3.9) at each distance [m].

        Examples
        --------
        >>> Pipe().resonance_frequency([1e-3, 5e-3]).round()
        array([10045., 12373.])
        """
        return _acoustics.resonance_frequency(self._geometry(), distance, obstacle_radius)

    def distance(self, frequency, obstacle_radius: float = math.inf) -> np.ndarray:
        """Object distance [m] that gives each resonance ``frequency`` [Hz].

        f0 rises strictly with h, so the inverse exists for 0 < f0 < f0(inf).

        Raises
        ------
        ValueError
            A frequency outside (0, f0(inf)).
        """
        return _acoustics.distance_from_frequency(self._geometry(), frequency, obstacle_radius)

    def transfer_function(self, frequency, distance: float = math.inf,
                          obstacle_radius: float = math.inf,
                          extra_attenuation: float = 0.0) -> np.ndarray:
        """Pressure gain from the opening to the microphone, ``H = 1 / cos(k L_eff)``.

        ``k = 2 pi f / c - j alpha`` with the tube's viscothermal wall loss, the opening's
        radiation loss and ``extra_attenuation`` (absorbing or porous objects) [Np/m].

        Parameters
        ----------
        frequency : array_like
            Frequencies [Hz], >= 0.
        distance : float
            Object gap h [m] (``inf``: free space).
        obstacle_radius : float
            Object radius d [m].
        extra_attenuation : float
            Additional loss [Np/m], >= 0.

        Returns
        -------
        ndarray of complex128, the shape of ``frequency``.
        """
        return _acoustics.transfer_function(self._geometry(), frequency, float(distance),
                                            float(obstacle_radius),
                                            _checks.non_negative_float("extra_attenuation",
                                                                       extra_attenuation))

    def check(self, distance: float = math.inf, obstacle_radius: float = math.inf,
              strict: bool = False) -> "_acoustics.DesignCheck":
        """Plane-wave (ka < 1.8412) and lumped-element (kL < 1) checks at ``distance``.

        Returns the bound ``DesignCheck``: ``frequency`` [Hz], ``ka``, ``kl``,
        ``plane_wave``, ``lumped_element`` and ``warnings``. Each failed check is also issued
        as an :class:`AcousticsWarning`, or raised as ValueError when ``strict``.
        """
        c = _acoustics.check_design(self._geometry(), float(distance), obstacle_radius)
        result = c
        for message in c.warnings:
            if strict:
                raise ValueError(f"pipe (length={self.length}, radius={self.radius}): {message}")
            warnings.warn(message, AcousticsWarning, stacklevel=2)
        return result
