"""The thesis's objects (chapters 4-5) built from procedural primitives.

Every object is in its own frame: z up, base on z = 0, centred on the z axis, so that a
pose with the translation's z at the table height stands it on the table. Dimensions
[m] and masses [kg] are those of common retail items of each kind (the thesis gives
none); ``scale`` multiplies every length (mass goes with scale**3).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .._core import world as _w
from .materials import Material, material


@dataclass
class PartSpec:
    """One part: name, vertices (V, 3) [m] and triangles (T, 3) in the object frame, material.

    ``fixed`` is True for a part rigidly attached to the object's body; False for one that
    comes away when lifted by itself (a press's plunger knob, a lid resting on its beaker):
    a grasp that holds it ends ``"loose_part"`` (:func:`pretouch.world.grasp`).
    """

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    material: Material
    fixed: bool = True


@dataclass
class ObjectSpec:
    """An object ready for :meth:`World.add_object`: parts in the object frame and a mass [kg]."""

    kind: str
    parts: list[PartSpec] = field(default_factory=list)
    mass: float = 0.2

    def add(self, name: str, mesh: tuple[np.ndarray, np.ndarray], mat: Material,
            offset=(0.0, 0.0, 0.0), fixed: bool = True) -> "ObjectSpec":
        """Appends a part: ``mesh`` (vertices (V, 3) [m], triangles (T, 3)) moved by
        ``offset`` (3,) [m], of material ``mat``; ``fixed`` as in :class:`PartSpec`.

        Raises
        ------
        ValueError
            If ``fixed`` is not a bool.
        """
        if not isinstance(fixed, (bool, np.bool_)):
            raise ValueError(f"fixed must be a bool, got {fixed!r}")
        v, t = mesh
        self.parts.append(PartSpec(name, np.asarray(v, float) + np.asarray(offset, float), np.asarray(t), mat,
                                   bool(fixed)))
        return self

    def scaled(self, s: float) -> "ObjectSpec":
        """A copy with every length times ``s`` (> 0) and the mass times ``s**3``."""
        if not (np.isfinite(s) and s > 0):
            raise ValueError(f"scale must be finite and > 0, got {s}")
        return ObjectSpec(self.kind, [PartSpec(p.name, p.vertices * s, p.triangles, p.material, p.fixed)
                                      for p in self.parts], self.mass * s ** 3)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds (min, max) [m] of all parts in the object frame."""
        v = np.vstack([p.vertices for p in self.parts])
        return v.min(axis=0), v.max(axis=0)


def _bottle(kind, r, body_h, shoulder_h, neck_r, neck_h, cap_h, label_z, label_h, body_mat, label_mat,
            cap_mat, mass) -> ObjectSpec:
    o = ObjectSpec(kind, mass=mass)
    o.add("body", _w.make_cylinder(r, body_h, 40), material(body_mat))
    o.add("shoulder", _w.make_frustum(r, neck_r, shoulder_h, 40), material(body_mat), (0, 0, body_h))
    o.add("neck", _w.make_cylinder(neck_r, neck_h, 24), material(body_mat), (0, 0, body_h + shoulder_h))
    o.add("cap", _w.make_cylinder(neck_r * 1.1, cap_h, 24), material(cap_mat),
          (0, 0, body_h + shoulder_h + neck_h))
    if label_h > 0:
        # The label is a sleeve 0.5 mm proud of the body, so the camera meets it first.
        o.add("label", _w.make_cylinder(r + 5e-4, label_h, 40), material(label_mat), (0, 0, label_z))
    return o


def coffee_press() -> ObjectSpec:
    """A 350 ml (3-cup) French press, 0.55 kg, 0.18 m tall.

    Parts (object frame, z up from the table, every cylinder on the z axis):

    - ``base``: plastic cylinder, radius 0.040 m, 0.015 m high, at z 0;
    - ``beaker``: glass (transparent) cylinder, radius 0.0375 m, 0.120 m high, at z 0.015:
      75 mm across, so a body grasp has 15 mm of clearance in the gripper's 90 mm
      opening; about 350 ml to a fill line below the lid;
    - ``lid``: steel (specular) cylinder, radius 0.040 m, 0.015 m high, at z 0.135;
      **loose** (``fixed=False``): it rests on the beaker;
    - ``knob``: steel cylinder (a chrome knob, as on the common Bodum Chambord), radius
      0.008 m, 0.030 m high, at z 0.150; **loose**: it tops the plunger rod, which slides
      through the lid;
    - ``handle``: plastic box 0.015 x 0.020 x 0.090 m (x, y, z), centred at x 0.050 (radial
      0.0425-0.0575 m, 5 mm off the glass), from z 0.030 to 0.120.

    Lifting by the lid or the knob lifts that part alone, not the press, so a grasp there
    ends ``"loose_part"`` (docs/world.md); only the base, beaker and handle hold the press.
    """
    return _french_press("coffee_press", 0.015, 0.120, top="steel", handle="plastic")


def _french_press(kind: str, foot: float, beaker: float, top: str, handle: str) -> ObjectSpec:
    """The 350 ml press: a plastic foot ring ``foot`` high [m] under a glass beaker
    ``beaker`` high (their sum 0.135 m), a loose lid and knob of material ``top``, a handle
    of material ``handle``."""
    o = ObjectSpec(kind, mass=0.55)
    o.add("base", _w.make_cylinder(0.040, foot, 40), material("plastic"))
    o.add("beaker", _w.make_cylinder(0.0375, beaker, 40), material("glass"), (0, 0, foot))
    o.add("lid", _w.make_cylinder(0.040, 0.015, 40), material(top), (0, 0, 0.135), fixed=False)
    o.add("knob", _w.make_cylinder(0.008, 0.030, 16), material(top), (0, 0, 0.150), fixed=False)
    o.add("handle", _w.make_box(0.015, 0.020, 0.090), material(handle), (0.050, 0, 0.030))
    return o


def glass_press() -> ObjectSpec:
    """The thesis's coffee press as its text describes it (5.5: "almost completely
    transparent except right at the bottom", the Kinect's cloud "only at the bottom"):
    the :func:`coffee_press`'s 350 ml French press, transparent above an opaque foot ring.
    0.55 kg, 0.18 m tall (docs/decisions.md entry 31).

    Parts (object frame, z up from the table, every cylinder on the z axis):

    - ``base``: plastic foot ring, radius 0.040 m, 0.025 m high, at z 0: the only opaque
      part. It rises 15 mm above the segmentation's 10 mm table band
      (``TabletopParams.min_object_height``), so the camera's points of it make a cluster,
      as the thesis's did;
    - ``beaker``: glass cylinder, radius 0.0375 m, 0.110 m high, at z 0.025;
    - ``lid``: clear plastic cylinder, radius 0.040 m, 0.015 m high, at z 0.135; **loose**;
    - ``knob``: clear plastic cylinder, radius 0.008 m, 0.030 m high, at z 0.150; **loose**;
    - ``handle``: clear plastic box 0.015 x 0.020 x 0.090 m, centred at x 0.050, from
      z 0.030 to 0.120.

    Which of the real press's upper parts were clear and which specular the thesis does
    not say; both return no depth (docs/world.md), and a transparent part still leaves a
    shadow on the table. As on :func:`coffee_press`, only the base, beaker and handle hold
    the press.
    """
    return _french_press("glass_press", 0.025, 0.110, top="pet", handle="pet")


def juice_bottle() -> ObjectSpec:
    """A partially transparent 1 l PET juice bottle with a wide opaque label."""
    return _bottle("juice_bottle", 0.04, 0.17, 0.04, 0.016, 0.015, 0.018, 0.04, 0.09,
                   "pet", "label", "plastic", 1.05)


def coke_bottle() -> ObjectSpec:
    """A 500 ml Coke bottle: transparent PET, red opaque label, opaque cap."""
    return _bottle("coke_bottle", 0.0325, 0.13, 0.06, 0.0125, 0.012, 0.015, 0.065, 0.05,
                   "pet", "label", "plastic", 0.55)


def snapple_bottle() -> ObjectSpec:
    """A 473 ml Snapple glass bottle with a label and a steel cap."""
    return _bottle("snapple_bottle", 0.034, 0.14, 0.045, 0.02, 0.01, 0.012, 0.035, 0.075,
                   "glass", "label", "steel", 0.8)


def milk_box() -> ObjectSpec:
    """A quart gable-top milk carton, 7 x 7 cm, 19.5 cm to the fin."""
    return ObjectSpec("milk_box", mass=1.0).add(
        "carton", _w.make_gable_box(0.07, 0.07, 0.15, 0.03, 0.015, 0.004), material("carton"))


def lego_brick(nx: int = 4, ny: int = 2) -> ObjectSpec:
    """A Duplo-size brick (pitch 15.9 mm, height 19.2 mm) with nx x ny studs."""
    pitch = 0.0159
    return ObjectSpec("lego_brick", mass=0.006 * nx * ny).add(
        "brick", _w.make_studded_brick(pitch * nx, pitch * ny, 0.0192, nx, ny, 0.0047, 0.0045, 20),
        material("abs"))


def cookie_box() -> ObjectSpec:
    """A thin-card cookie box, 15 x 5.5 x 20 cm."""
    return ObjectSpec("cookie_box", mass=0.3).add("box", _w.make_box(0.15, 0.055, 0.2), material("cookie_box"))


def cup() -> ObjectSpec:
    """A 12 oz disposable paper cup (modelled as a closed frustum)."""
    return ObjectSpec("cup", mass=0.012).add("cup", _w.make_frustum(0.028, 0.045, 0.11, 40), material("paper_cup"))


def paper_box() -> ObjectSpec:
    """A folded paper box, 6 cm cube: crushes under about 0.3 N."""
    return ObjectSpec("paper_box", mass=0.005).add("box", _w.make_box(0.06, 0.06, 0.06), material("paper"))


def foil_box() -> ObjectSpec:
    """A folded aluminium-foil box, 6 x 6 x 5 cm: specular and crushes under about 0.25 N."""
    return ObjectSpec("foil_box", mass=0.004).add("box", _w.make_box(0.06, 0.06, 0.05), material("foil"))


def cardboard_box() -> ObjectSpec:
    """A corrugated cardboard box, 8 x 20 x 15 cm (graspable across its 8 cm)."""
    return ObjectSpec("cardboard_box", mass=0.35).add("box", _w.make_box(0.08, 0.2, 0.15), material("cardboard"))


#: Library kind -> builder.
LIBRARY: dict[str, Callable[[], ObjectSpec]] = {
    "coffee_press": coffee_press,
    "glass_press": glass_press,
    "juice_bottle": juice_bottle,
    "coke_bottle": coke_bottle,
    "snapple_bottle": snapple_bottle,
    "milk_box": milk_box,
    "lego_brick": lego_brick,
    "cookie_box": cookie_box,
    "cup": cup,
    "paper_box": paper_box,
    "foil_box": foil_box,
    "cardboard_box": cardboard_box,
}


def library_object(kind: str, scale: float = 1.0) -> ObjectSpec:
    """A library object by kind, scaled.

    Parameters
    ----------
    kind : str
        A key of :data:`LIBRARY`.
    scale : float
        Multiplies every length (> 0).

    Raises
    ------
    ValueError
        If ``kind`` is not in the library or ``scale`` is not positive.

    Examples
    --------
    >>> lo, hi = library_object("coke_bottle").bounds()
    >>> round(float(hi[2]), 3)
    0.217
    """
    if kind not in LIBRARY:
        raise ValueError(f"kind must be one of {sorted(LIBRARY)}, got {kind!r}")
    return LIBRARY[kind]().scaled(scale)
