"""Named material presets: the one Material type, for scene parts and the seashell simulator.

``Material`` is the bound C++ ``pretouch::world::Material``; the signal chain
(``pretouch.sim.SensorModel``) reads its acoustic ``absorption``, the camera its optical kind,
the gripper its mechanics. Optical kinds follow the Kinect's failure modes (``diffuse``, ``transparent``,
``specular``, ``porous``). Mechanical numbers are order-of-magnitude estimates for the
thesis's objects, not measurements: ``stiffness`` [N/m] is the pad's contact stiffness,
``crush_force`` [N] the pad force at which the part buckles, ``friction`` the Coulomb
coefficient against the PR2's rubber pads (0.5 unless the surface is notably smooth or
grippy). Acoustic ``absorption`` (0-1, normal incidence, 4-8 kHz) and ``porosity`` (0-1)
feed the seashell simulator: typical table values (e.g. Everest, Master Handbook of
Acoustics; thin porous layers on a rigid backing), not measurements of the thesis's samples.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from ._core import world as _w

Material = _w.Material

_DEG = math.pi / 180.0

#: Preset name -> keyword arguments of :class:`Material`.
PRESETS: dict[str, dict[str, Any]] = {
    "diffuse": dict(optical="diffuse"),
    "wood": dict(optical="diffuse", absorption=0.08, stiffness=1e6, crush_force=1e5, friction=0.5),
    "glass": dict(optical="transparent", absorption=0.02, stiffness=1e6, crush_force=1e4, friction=0.4),
    "pet": dict(optical="transparent", absorption=0.03, stiffness=2e4, crush_force=60.0, friction=0.4),
    "label": dict(optical="diffuse", absorption=0.05, stiffness=2e4, crush_force=60.0, friction=0.5),
    "plastic": dict(optical="diffuse", absorption=0.03, stiffness=5e4, crush_force=200.0, friction=0.5),
    "abs": dict(optical="diffuse", absorption=0.02, stiffness=1e6, crush_force=1e4, friction=0.45),
    "steel": dict(optical="specular", absorption=0.01, stiffness=1e7, crush_force=1e5, friction=0.35),
    "cardboard": dict(optical="diffuse", absorption=0.1, stiffness=5e3, crush_force=80.0, friction=0.6),
    "carton": dict(optical="diffuse", absorption=0.06, stiffness=3e3, crush_force=40.0, friction=0.55),
    "cookie_box": dict(optical="diffuse", absorption=0.1, stiffness=2e3, crush_force=40.0, friction=0.55),
    "paper_cup": dict(optical="diffuse", absorption=0.1, stiffness=500.0, crush_force=8.0, friction=0.5),
    # Folded paper and foil boxes buckle below the 0.4 N the thesis's pressure sensor could
    # detect (Table 4.1: it crushed both), hence crush forces of 0.3 and 0.25 N.
    "paper": dict(optical="diffuse", absorption=0.15, porosity=0.3, stiffness=50.0, crush_force=0.3,
                  friction=0.5),
    "foil": dict(optical="specular", absorption=0.02, stiffness=30.0, crush_force=0.25, friction=0.4,
                 mirror_angle=10 * _DEG, specular_grazing_angle=50 * _DEG),
    "foam": dict(optical="porous", absorption=0.85, porosity=0.9, stiffness=300.0, crush_force=1e3,
                 friction=0.8),
    "cloth": dict(optical="porous", absorption=0.45, porosity=0.6, stiffness=200.0, crush_force=1e3,
                  friction=0.7),
}

_FIELDS = ("optical", "mirror_angle", "specular_grazing_angle", "absorption", "porosity",
           "stiffness", "crush_force", "friction")


def material(name: str, **overrides: Any) -> Material:
    """A preset material, optionally with fields overridden.

    Parameters
    ----------
    name : str
        A key of :data:`PRESETS`.
    **overrides
        Any :class:`Material` field; angles in radians, stiffness [N/m], crush_force [N].

    Returns
    -------
    Material

    Raises
    ------
    ValueError
        If ``name`` is unknown or a field is out of range (the message names it).

    Examples
    --------
    >>> material("glass").optical
    'transparent'
    """
    if name not in PRESETS:
        raise ValueError(f"material must be one of {sorted(PRESETS)}, got {name!r}")
    kwargs = {**PRESETS[name], **overrides}
    unknown = set(kwargs) - set(_FIELDS)
    if unknown:
        raise ValueError(f"material field must be one of {list(_FIELDS)}, got {sorted(unknown)}")
    return Material(name=name, **kwargs)


def material_from_table(name: str, table: Mapping[str, Any], where: str) -> Material:
    """A material from a scene file's ``[materials.NAME]`` table.

    ``base = "preset"`` starts from a preset; angles are in degrees in files
    (``mirror_angle_deg``, ``specular_grazing_angle_deg``).
    """
    table = dict(table)
    base = table.pop("base", None)
    kwargs: dict[str, Any] = dict(PRESETS[base]) if base in PRESETS else {}
    if base is not None and base not in PRESETS:
        raise ValueError(f"{where}.base must be one of {sorted(PRESETS)}, got {base!r}")
    for key in ("mirror_angle", "specular_grazing_angle"):
        if key + "_deg" in table:
            kwargs[key] = float(table.pop(key + "_deg")) * _DEG
    for key, value in table.items():
        if key not in _FIELDS:
            raise ValueError(f"{where}.{key} is not a material field (one of {list(_FIELDS)} or *_deg angles)")
        kwargs[key] = value
    try:
        return Material(name=name, **kwargs)
    except (ValueError, TypeError) as e:
        raise ValueError(f"{where}: {e}") from None
