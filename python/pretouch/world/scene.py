"""Scene files (TOML), the world they build, and randomized scenes for Monte Carlo trials.

A scene file (all lengths in metres, masses in kilograms, angles in degrees)::

    [table]                    # optional; these are the defaults
    height = 0.75              # top surface, world z
    size = [1.2, 0.8]          # x, y
    center = [0.0, 0.0]
    material = "wood"

    [camera]                   # optional: the head-mounted Kinect
    eye = [-0.75, 0.0, 1.45]
    target = [0.0, 0.0, 0.75]

    [robot]                    # optional: the right shoulder for the reach model
    shoulder = [-0.6, -0.188, 0.95]

    [materials.tinted_glass]   # optional custom materials, on top of the presets
    base = "glass"
    friction = 0.45

    [[objects]]
    kind = "coffee_press"      # a library kind, or box | cylinder | frustum | gable_box | brick | mesh
    name = "press"             # optional, defaults to the kind
    position = [0.05, 0.0]     # x, y on the table (a third value lifts it above the top)
    yaw = 30.0                 # about world z
    scale = 1.0                # library kinds
    mass = 0.6                 # optional override
    # primitives: size = [sx, sy, sz] (box), radius + height (cylinder),
    #   r_bottom + r_top + height (frustum), size + gable_height (gable_box),
    #   size + studs = [nx, ny] (brick); material = "<preset or custom>"
    # mesh: file = "part.stl" (STL, OBJ, PLY through trimesh; relative to the scene file),
    #   units_scale = 0.001 for millimetre files

Every mistake raises :class:`SceneError` (a ``ValueError``) naming the field, e.g.
``objects[2].size: must be 3 numbers > 0, got [0.1, 0.2]``. Refused as well: unknown keys
(with the nearest known one, ``objects[0].materail: unknown key (did you mean
'material'?)``), sections that are not tables, coordinates beyond
:data:`MAX_COORDINATE`, object sizes above :data:`MAX_OBJECT_SIZE`, objects that hang off
the table or sink below its top, objects whose footprints overlap, and duplicate names.
A camera looking straight down is fine (the image's up is then world +x).
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .. import _checks
from .._core import world as _w
from ..errors import SceneError
from .materials import PRESETS, Material, material, material_from_table
from .objects import LIBRARY, ObjectSpec, library_object

PRIMITIVES = ("box", "cylinder", "frustum", "gable_box", "brick", "mesh")

#: Largest |coordinate| [m] anywhere in a scene: the world's own limit (C++
#: ``pretouch::world::kMaxCoordinate``), so a scene that parses also builds.
MAX_COORDINATE: float = _w.MAX_COORDINATE
#: Largest object dimension [m] (a 1e300 m box would otherwise render an empty scene).
MAX_OBJECT_SIZE = 10.0

# The keys each part of a scene file may hold.
_TABLE_KEYS = ("height", "size", "center", "material")
_CAMERA_KEYS = ("eye", "target")
_ROBOT_KEYS = ("shoulder",)
_OBJECT_KEYS = ("kind", "name", "position", "yaw", "mass")
_KIND_KEYS = {
    "box": ("size", "material"),
    "cylinder": ("radius", "height", "material"),
    "frustum": ("r_bottom", "r_top", "height", "material"),
    "gable_box": ("size", "gable_height", "material"),
    "brick": ("size", "studs", "material"),
    "mesh": ("file", "units_scale", "material"),
}
_LIBRARY_KEYS = ("scale",)
# Footprints may touch; a deeper overlap than this is two solids in one place [m].
_OVERLAP_TOLERANCE = 1e-6


@dataclass
class ObjectEntry:
    """One object of a scene: what it is (``kind`` and ``params``) and where."""

    kind: str
    name: str
    x: float
    y: float
    yaw_deg: float = 0.0
    lift: float = 0.0
    params: dict[str, Any] = field(default_factory=dict)


@dataclass
class Scene:
    """A tabletop scene description (what a scene file holds)."""

    table_height: float = 0.75
    table_size: tuple[float, float] = (1.2, 0.8)
    table_center: tuple[float, float] = (0.0, 0.0)
    table_material: str = "wood"
    camera_eye: tuple[float, float, float] = (-0.75, 0.0, 1.45)
    camera_target: tuple[float, float, float] = (0.0, 0.0, 0.75)
    shoulder: tuple[float, float, float] = tuple(_w.Reachability().shoulder)  # the C++ default
    materials: dict[str, dict[str, Any]] = field(default_factory=dict)
    objects: list[ObjectEntry] = field(default_factory=list)
    base_dir: Path = field(default_factory=Path.cwd)

    def camera_pose(self) -> np.ndarray:
        """The camera's optical frame -> world, (4, 4)."""
        return np.asarray(_w.look_at(self.camera_eye, self.camera_target))

    def material(self, name: str, where: str) -> Material:
        if not isinstance(name, str):
            raise SceneError(f"{where}: must be a material name, got {name!r}")
        if name in self.materials:
            return material_from_table(name, self.materials[name], f"materials.{name}")
        if name in PRESETS:
            return material(name)
        raise SceneError(f"{where}: material must be a preset {sorted(PRESETS)} or a [materials] entry, got {name!r}")

    def object_spec(self, i: int) -> ObjectSpec:
        """The parts and mass of object ``i`` in its own frame."""
        return _build_spec(self, self.objects[i], f"objects[{i}]")

    def validate(self) -> None:
        """Refuses a layout that cannot be (a :class:`SceneError` naming the objects).

        Every object must rest on or above the table top (lift >= 0) with its whole
        footprint on the table, no two objects may share a name, and no two footprints
        (the convex hulls of the posed parts, projected on the table) may overlap where
        their heights overlap too. Checked on the real geometry, not on centres.
        """
        names: dict[str, int] = {}
        solids = []
        x0 = self.table_center[0] - self.table_size[0] / 2
        x1 = self.table_center[0] + self.table_size[0] / 2
        y0 = self.table_center[1] - self.table_size[1] / 2
        y1 = self.table_center[1] + self.table_size[1] / 2
        tol = _OVERLAP_TOLERANCE
        for i, e in enumerate(self.objects):
            where = f"objects[{i}]"
            if e.name in names:
                raise SceneError(f"{where}.name: {e.name!r} is already the name of objects[{names[e.name]}]; "
                                 "names must be unique")
            names[e.name] = i
            if e.lift < 0:
                raise SceneError(f"{where}.position: lift must be >= 0 (on or above the table top), got {e.lift!r}")
            spec = self.object_spec(i)
            pose = object_pose(e.x, e.y, self.table_height + e.lift, e.yaw_deg)
            v = np.vstack([p.vertices for p in spec.parts]) @ pose[:3, :3].T + pose[:3, 3]
            if not np.all(np.abs(v) <= MAX_COORDINATE):
                raise SceneError(f"{where}: must lie within |coordinate| <= {MAX_COORDINATE:g} m")
            lo, hi = v.min(axis=0), v.max(axis=0)
            if lo[2] < self.table_height - tol:
                raise SceneError(f"{where}: reaches {self.table_height - lo[2]:.4g} m below the table top "
                                 f"(z = {self.table_height:g} m)")
            if lo[0] < x0 - tol or hi[0] > x1 + tol or lo[1] < y0 - tol or hi[1] > y1 + tol:
                raise SceneError(f"{where}.position: the footprint x [{lo[0]:.4g}, {hi[0]:.4g}], y [{lo[1]:.4g}, "
                                 f"{hi[1]:.4g}] m must lie on the table (x [{x0:.4g}, {x1:.4g}], "
                                 f"y [{y0:.4g}, {y1:.4g}] m)")
            hull = _convex_hull(v[:, :2])
            for j, (other_hull, olo, ohi) in enumerate(solids):
                if lo[2] < ohi - tol and olo < hi[2] - tol and _polygons_overlap(hull, other_hull, tol):
                    raise SceneError(f"{where}: overlaps objects[{j}] ({self.objects[j].name!r}): their "
                                     "footprints intersect; move one of them")
            solids.append((hull, lo[2], hi[2]))

    def build_world(self) -> "_w.World":
        """The :class:`pretouch._core.world.World` of this scene (object i = entry i)."""
        world = _w.World(table_height=self.table_height, table_center=list(self.table_center),
                         table_size=list(self.table_size),
                         table_material=self.material(self.table_material, "table.material"))
        for i, entry in enumerate(self.objects):
            spec = self.object_spec(i)
            pose = object_pose(entry.x, entry.y, self.table_height + entry.lift, entry.yaw_deg)
            try:
                world.add_object(entry.name, pose,
                                 [(p.name, p.vertices, p.triangles, p.material, bool(p.fixed))
                                  for p in spec.parts], spec.mass)
            except ValueError as e:
                raise SceneError(f"objects[{i}]: {e}") from None
        return world

    def to_toml(self) -> str:
        """The scene as a scene file (round-trips through :func:`load_scene`)."""
        out = ["[table]", f"height = {self.table_height!r}", f"size = {_list(self.table_size)}",
               f"center = {_list(self.table_center)}", f'material = "{self.table_material}"', "",
               "[camera]", f"eye = {_list(self.camera_eye)}", f"target = {_list(self.camera_target)}", "",
               "[robot]", f"shoulder = {_list(self.shoulder)}", ""]
        for name, table in self.materials.items():
            out.append(f"[materials.{name}]")
            out += [f"{k} = {_value(v)}" for k, v in table.items()]
            out.append("")
        for e in self.objects:
            out += ["[[objects]]", f'kind = "{e.kind}"', f'name = "{e.name}"',
                    f"position = {_list((e.x, e.y, e.lift))}", f"yaw = {e.yaw_deg!r}"]
            out += [f"{k} = {_value(v)}" for k, v in e.params.items()]
            out.append("")
        return "\n".join(out)


def _value(v: Any) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, (list, tuple)):
        return _list(v)
    return repr(float(v)) if isinstance(v, float) else repr(v)


def _list(v: Sequence[Any]) -> str:
    return "[" + ", ".join(_value(float(x) if isinstance(x, (float, np.floating)) else x) for x in v) + "]"


def object_pose(x: float, y: float, z: float, yaw_deg: float) -> np.ndarray:
    """(4, 4) pose: rotation ``yaw_deg`` about world z, then translation (x, y, z) [m]."""
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, z], [0, 0, 0, 1.0]])


def _is_number(v: Any, positive: bool, limit: float) -> bool:
    return (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            and abs(v) <= limit and (not positive or v > 0))


def _numbers(value: Any, n: int | None, where: str, positive: bool = False,
             limit: float = MAX_COORDINATE) -> list[float]:
    ok = isinstance(value, (list, tuple)) and (n is None or len(value) == n) and all(
        _is_number(v, positive, limit) for v in value)
    if not ok:
        rule = f"{n} numbers" if n else "a list of numbers"
        raise SceneError(f"{where}: must be {rule}{' > 0' if positive else ''} with |value| <= {limit:g} m, "
                         f"got {value!r}")
    return [float(v) for v in value]


def _number(table: dict, key: str, where: str, default: float | None = None, positive: bool = False,
            limit: float = MAX_COORDINATE) -> float:
    if key not in table:
        if default is None:
            raise SceneError(f"{where}.{key}: missing")
        return default
    v = table[key]
    if not _is_number(v, positive, limit):
        raise SceneError(f"{where}.{key}: must be a finite number{' > 0' if positive else ''} with "
                         f"|value| <= {limit:g}, got {v!r}")
    return float(v)


def _section(data: dict, key: str, allowed: Sequence[str]) -> dict:
    """``data[key]`` (a table, empty when absent), its keys checked against ``allowed``."""
    table = data.get(key, {})
    if not isinstance(table, dict):
        raise SceneError(f"{key}: must be a table ([{key}] with keys {list(allowed)}), got {table!r}")
    _known_keys(table, allowed, key)
    return table


def _known_keys(table: dict, allowed: Sequence[str], where: str) -> None:
    for key in table:
        if key not in allowed:
            near = difflib.get_close_matches(str(key), list(allowed), n=1)
            hint = f"did you mean {near[0]!r}?" if near else f"expected one of {sorted(allowed)}"
            raise SceneError(f"{where}.{key}: unknown key ({hint})")


def _build_spec(scene: Scene, e: ObjectEntry, where: str) -> ObjectSpec:
    p = e.params
    try:
        if e.kind in LIBRARY:
            spec = library_object(e.kind, _number(p, "scale", where, 1.0, positive=True))
        else:
            if not isinstance(p.get("material", "diffuse"), str):
                raise SceneError(f"{where}.material: must be a material name, got {p['material']!r}")
            mat = scene.material(p.get("material", "diffuse"), f"{where}.material")
            spec = ObjectSpec(e.kind, mass=0.2)
            big = MAX_OBJECT_SIZE
            if e.kind == "box":
                spec.add("body", _w.make_box(*_numbers(p.get("size"), 3, f"{where}.size", True, big)), mat)
            elif e.kind == "cylinder":
                spec.add("body", _w.make_cylinder(_number(p, "radius", where, positive=True, limit=big),
                                                  _number(p, "height", where, positive=True, limit=big), 40), mat)
            elif e.kind == "frustum":
                spec.add("body", _w.make_frustum(_number(p, "r_bottom", where, positive=True, limit=big),
                                                 _number(p, "r_top", where, 0.0, limit=big),
                                                 _number(p, "height", where, positive=True, limit=big), 40), mat)
            elif e.kind == "gable_box":
                sx, sy, sz = _numbers(p.get("size"), 3, f"{where}.size", True, big)
                spec.add("body", _w.make_gable_box(sx, sy, sz, _number(p, "gable_height", where, positive=True,
                                                                       limit=big)), mat)
            elif e.kind == "brick":
                sx, sy, sz = _numbers(p.get("size"), 3, f"{where}.size", True, big)
                nx, ny = (int(v) for v in _numbers(p.get("studs", [2, 2]), 2, f"{where}.studs", True))
                spec.add("body", _w.make_studded_brick(sx, sy, sz, nx, ny), mat)
            elif e.kind == "mesh":
                if not isinstance(p.get("file"), str):
                    raise SceneError(f"{where}.file: must be a path string for kind 'mesh', got {p.get('file')!r}")
                v, t = load_mesh(scene.base_dir / p["file"], _number(p, "units_scale", where, 1.0, positive=True))
                spec.add("body", (v, t), mat)
            else:
                raise SceneError(f"{where}.kind: must be a library kind {sorted(LIBRARY)} or one of "
                                 f"{list(PRIMITIVES)}, got {e.kind!r}")
        if "mass" in p:
            spec.mass = _number(p, "mass", where, positive=True)
        lo, hi = spec.bounds()
        if not np.all(hi - lo <= MAX_OBJECT_SIZE):
            raise SceneError(f"{where}: must be at most {MAX_OBJECT_SIZE:g} m in every dimension, "
                             f"got {np.round(hi - lo, 6).tolist()} m")
    except SceneError:
        raise
    except ValueError as err:
        raise SceneError(f"{where}: {err}") from None
    return spec


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (k, 2) of 2-D points, counter-clockwise (Andrew's monotone chain)."""
    pts = np.unique(np.round(points, 12), axis=0)
    if len(pts) <= 2:
        return pts

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-1] - out[-2], p - out[-2]) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _polygons_overlap(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """Whether two convex polygons overlap by more than ``tol`` (separating axis test)."""
    for poly in (a, b):
        if len(poly) < 3:
            continue
        edges = np.roll(poly, -1, axis=0) - poly
        for ex, ey in edges:
            n = np.array([-ey, ex])
            length = math.hypot(ex, ey)
            if length == 0:
                continue
            n = n / length
            pa, pb = a @ n, b @ n
            if pa.max() <= pb.min() + tol or pb.max() <= pa.min() + tol:
                return False  # a separating axis: at most touching
    return True


def load_mesh(path: str | Path, units_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) [m] and triangles (T, 3) of an STL, OBJ or PLY file, via trimesh.

    The mesh is moved so that its base is on z = 0 and its x-y bounding-box centre on the
    z axis, like the procedural primitives. ``units_scale`` converts file units to metres.
    """
    try:
        import trimesh
    except ImportError as e:  # pragma: no cover - trimesh is in the test environment
        raise ImportError("loading mesh files needs trimesh (pip install trimesh)") from e
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"file: no such mesh file {str(path)!r}")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # trimesh raises many types for bad files
        raise SceneError(f"file: cannot read {str(path)!r} as a mesh: {e}") from None
    v = np.asarray(mesh.vertices, float) * units_scale
    t = np.asarray(mesh.faces, np.int64)
    if len(t) == 0:
        raise SceneError(f"file: {str(path)!r} holds no triangles")
    lo, hi = v.min(axis=0), v.max(axis=0)
    v = v - np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
    return v, t


_TOP = {"table", "camera", "robot", "materials", "objects"}


def parse_scene(data: dict[str, Any], base_dir: str | Path = ".") -> Scene:
    """A :class:`Scene` from parsed TOML data (see the module docstring).

    Raises
    ------
    SceneError
        Naming the field: unknown keys (with a did-you-mean), wrong types, values out of
        range, and a layout that cannot be (see :meth:`Scene.validate`).
    """
    if not isinstance(data, dict):
        raise SceneError(f"scene: must be a table of sections, got {type(data).__name__}")
    _known_keys(data, sorted(_TOP), "scene")
    s = Scene(base_dir=Path(base_dir))
    t = _section(data, "table", _TABLE_KEYS)
    s.table_height = _number(t, "height", "table", s.table_height)
    if "size" in t:
        s.table_size = tuple(_numbers(t["size"], 2, "table.size", True))
    if "center" in t:
        s.table_center = tuple(_numbers(t["center"], 2, "table.center"))
    if "material" in t and not isinstance(t["material"], str):
        raise SceneError(f"table.material: must be a material name, got {t['material']!r}")
    s.table_material = t.get("material", s.table_material)
    cam = _section(data, "camera", _CAMERA_KEYS)
    if "eye" in cam:
        s.camera_eye = tuple(_numbers(cam["eye"], 3, "camera.eye"))
    if "target" in cam:
        s.camera_target = tuple(_numbers(cam["target"], 3, "camera.target"))
    if math.dist(s.camera_eye, s.camera_target) <= 1e-9:
        raise SceneError(f"camera.target: must differ from camera.eye, got {list(s.camera_target)} for both")
    robot = _section(data, "robot", _ROBOT_KEYS)
    if "shoulder" in robot:
        s.shoulder = tuple(_numbers(robot["shoulder"], 3, "robot.shoulder"))
    mats = data.get("materials", {})
    if not isinstance(mats, dict):
        raise SceneError(f"materials: must be a table of [materials.NAME] tables, got {mats!r}")
    for name, table in mats.items():
        if not isinstance(table, dict):
            raise SceneError(f"materials.{name}: must be a table")
        try:
            material_from_table(name, table, f"materials.{name}")  # validate now, with the field
        except SceneError:
            raise
        except (ValueError, TypeError) as e:
            raise SceneError(str(e)) from None
    s.materials = {k: dict(v) for k, v in mats.items()}
    s.material(s.table_material, "table.material")
    objs = data.get("objects", [])
    if not isinstance(objs, list):
        raise SceneError("objects: must be an array of tables ([[objects]])")
    for i, o in enumerate(objs):
        where = f"objects[{i}]"
        if not isinstance(o, dict):
            raise SceneError(f"{where}: must be a table ([[objects]] with kind, position, ...), got {o!r}")
        if "kind" not in o:
            raise SceneError(f"{where}.kind: missing")
        if not isinstance(o["kind"], str):
            raise SceneError(f"{where}.kind: must be a string, got {o['kind']!r}")
        kind = o["kind"]
        extra = _LIBRARY_KEYS if kind in LIBRARY else _KIND_KEYS.get(kind, ())
        if kind in LIBRARY or kind in _KIND_KEYS:
            _known_keys(o, _OBJECT_KEYS + extra, where)
        if "name" in o and not (isinstance(o["name"], str) and o["name"]):
            raise SceneError(f"{where}.name: must be a non-empty string, got {o['name']!r}")
        pos = _numbers(o.get("position"), None, f"{where}.position")
        if len(pos) not in (2, 3):
            raise SceneError(f"{where}.position: must be [x, y] or [x, y, lift], got {o.get('position')!r}")
        params = {k: v for k, v in o.items() if k not in ("kind", "name", "position", "yaw")}
        entry = ObjectEntry(kind=kind, name=o.get("name", kind), x=pos[0], y=pos[1],
                            lift=pos[2] if len(pos) == 3 else 0.0, yaw_deg=_number(o, "yaw", where, 0.0),
                            params=params)
        s.objects.append(entry)
        _build_spec(s, entry, where)  # fail early, naming the field
    s.validate()
    return s


def load_scene(path: str | Path) -> Scene:
    """Reads a scene file.

    Parameters
    ----------
    path : str or Path
        A TOML scene file (module docstring).

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        A missing or unreadable file, a TOML syntax error (with its line) or an invalid
        field (named).
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as e:
        raise SceneError(f"path: cannot read the scene file {str(path)!r}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"{path}: not valid TOML: {e}") from None
    return parse_scene(data, path.parent)


def random_scene(seed: int, n_objects: int = 5, kinds: Sequence[str] | None = None,
                 target: str | None = None, size_jitter: float = 0.1, region: tuple[float, float, float, float] =
                 (-0.3, 0.3, -0.32, 0.32), min_gap: float = 0.01, max_tries: int = 2000, **scene_kwargs: Any) -> Scene:
    """A randomized tabletop scene, deterministic for ``seed``.

    Object 0 is ``target`` (when given), placed near the region's centre; the others are
    drawn from ``kinds`` and placed at uniform positions and yaws without their bounding
    circles (plus ``min_gap``) overlapping, neighbours and clutter alike, each circle
    wholly on the table (positions that would hang off are drawn again).

    Parameters
    ----------
    seed : int
        Seed of numpy's PCG64 generator.
    n_objects : int
        Number of objects (>= 1), the target included.
    kinds : sequence of str, optional
        Library kinds to draw from (default: the whole library).
    target : str, optional
        Library kind of object 0.
    size_jitter : float
        Scale drawn uniformly in [1 - size_jitter, 1 + size_jitter].
    region : (x_min, x_max, y_min, y_max)
        Where object centres go [m], world frame.
    min_gap : float
        Clearance between bounding circles [m].

    Raises
    ------
    ValueError
        If a parameter is out of range or the objects do not fit in ``max_tries`` draws.
    """
    if n_objects < 1:
        raise ValueError(f"n_objects must be >= 1, got {n_objects}")
    if not 0 <= size_jitter < 1:
        raise ValueError(f"size_jitter must be in [0, 1), got {size_jitter}")
    kinds = list(kinds) if kinds is not None else sorted(LIBRARY)
    for k in kinds + ([target] if target else []):
        if k not in LIBRARY:
            raise ValueError(f"kinds must be library kinds {sorted(LIBRARY)}, got {k!r}")
    x0, x1, y0, y1 = region
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"region must be (x_min, x_max, y_min, y_max) with max > min, got {region}")
    rng = np.random.default_rng(_checks.seed("seed", seed))
    scene = Scene(**scene_kwargs)
    # The whole bounding circle on the table, not only the centre (Scene.validate).
    tx0 = scene.table_center[0] - scene.table_size[0] / 2
    tx1 = scene.table_center[0] + scene.table_size[0] / 2
    ty0 = scene.table_center[1] - scene.table_size[1] / 2
    ty1 = scene.table_center[1] + scene.table_size[1] / 2
    placed: list[tuple[float, float, float]] = []
    for i in range(n_objects):
        kind = target if (i == 0 and target) else kinds[int(rng.integers(len(kinds)))]
        scale = float(rng.uniform(1 - size_jitter, 1 + size_jitter))
        lo, hi = library_object(kind, scale).bounds()
        radius = float(np.hypot(max(-lo[0], hi[0]), max(-lo[1], hi[1])))
        for _ in range(max_tries):
            if i == 0 and target:
                x = float(rng.uniform(x0 + 0.4 * (x1 - x0), x1 - 0.4 * (x1 - x0)))
                y = float(rng.uniform(y0 + 0.4 * (y1 - y0), y1 - 0.4 * (y1 - y0)))
            else:
                x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
            on_table = (tx0 + radius <= x <= tx1 - radius) and (ty0 + radius <= y <= ty1 - radius)
            if on_table and all(math.hypot(x - px, y - py) >= radius + pr + min_gap for px, py, pr in placed):
                break
        else:
            raise ValueError(f"n_objects: could not place {n_objects} objects in region {region} "
                             f"after {max_tries} draws; use fewer or a larger region")
        placed.append((x, y, radius))
        scene.objects.append(ObjectEntry(kind=kind, name=f"{kind}_{i}", x=x, y=y,
                                         yaw_deg=float(rng.uniform(-180, 180)), params={"scale": scale}))
    return scene
