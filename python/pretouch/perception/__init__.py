"""Tabletop perception on PCL: PCD files, table and object segmentation, table shadows.

Thesis 4.2 and 5.3, with the deployed parameters of ``docs/reference.md`` section 3.

- :func:`read_pcd` / :func:`load_pcd` / :func:`save_pcd`: PCD files (ascii, binary,
  binary_compressed; x, y, z of any numeric type, rgb/rgba, the VIEWPOINT as the sensor
  pose). A malformed file raises :class:`pretouch.errors.PCDError` saying which field or
  line is at fault.
- :func:`segment_tabletop`: the table plane and the objects above it, nearest first.
- :func:`find_table_shadows`: where the table should have been seen and was not (the
  evidence for transparent objects), the shadow nearest each object.
- :mod:`pretouch.perception.figures`: a picture of the cloud coloured by table, objects and
  shadows.

Example
-------
>>> from pretouch.perception import KINECT_BOX_PCD, read_pcd, segment_tabletop
>>> cloud = read_pcd(KINECT_BOX_PCD)          # a real Kinect frame, camera frame
>>> seg = segment_tabletop(cloud, seed=0)
>>> seg.has_table, len(seg.objects) >= 1
(True, True)
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Union

import numpy as np

from .._core.perception import (
    ObjectCluster,
    PCDCloud,
    ShadowCluster,
    ShadowParams,
    TablePlane,
    TableShadows,
    TabletopParams,
    TabletopSegmentation,
)
from .._core import perception as _p
from ..errors import InputError

#: A real organized 640 x 480 Kinect-class cloud of a box on a table (camera frame,
#: binary_compressed, x y z rgba, NaN for no return), from PCL's test data (BSD-3-Clause;
#: see ``python/pretouch/data/perception/README.md``).
KINECT_BOX_PCD = str(Path(__file__).resolve().parent.parent / "data" / "perception" / "kinect_box_on_table.pcd")

CloudLike = Union[np.ndarray, PCDCloud, str, os.PathLike]


def _path(path) -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    return os.fspath(path)


def read_pcd(path: str | os.PathLike) -> PCDCloud:
    """Reads a PCD file.

    Parameters
    ----------
    path : str or path-like
        The file. x, y, z may be stored as F4, F8 or any integer type (converted to
        float64 metres as they are); rgb (F4/U4) or rgba (U4) is read when present.

    Returns
    -------
    PCDCloud
        ``points`` (N, 3) or organized (H, W, 3) [m], NaN for no return; ``colors``
        uint8 in the same layout or None; ``sensor_origin`` (3,) [m] and
        ``sensor_orientation`` (4,) (w, x, y, z) from the VIEWPOINT.

    Raises
    ------
    PCDError
        Missing, a directory, empty, truncated, too large, or malformed (the message
        names the line, the field and what was expected).
    """
    return _p.read_pcd(_path(path))


def parse_pcd(data: bytes, name: str = "<memory>") -> PCDCloud:
    """Parses the bytes of a PCD file held in memory (``name`` labels the messages).

    See :func:`read_pcd` for the result and the errors.
    """
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise InputError(f"data must be bytes, got {type(data).__name__}")
    return _p.parse_pcd(bytes(data), str(name))


def load_pcd(path: str | os.PathLike, colors: bool = False):
    """Reads the points of a PCD file: (N, 3) or organized (H, W, 3) float64 [m].

    With ``colors=True`` returns ``(points, colors)``, colors uint8 of the same layout
    (None when the file has none). See :func:`read_pcd`.
    """
    c = read_pcd(path)
    return (c.points, c.colors) if colors else c.points


def save_pcd(path: str | os.PathLike, points, binary: bool = True, *, colors=None, sensor_origin=None,
             sensor_orientation=None, compressed: bool = False) -> None:
    """Writes a PCD file through PCL's writer (pcl_viewer and PCL tools read it).

    Parameters
    ----------
    points : array_like, shape (N, 3) or (H, W, 3)
        [m]; NaN marks a missing return; an (H, W, 3) array keeps its layout.
    binary : bool
        Binary (default) or ASCII.
    colors : array_like of uint8, optional
        (r, g, b) per point, in the points' layout; written as PCL's packed ``rgb``.
    sensor_origin : array_like, shape (3,), optional
        The VIEWPOINT translation [m] (default 0).
    sensor_orientation : array_like, shape (4,), optional
        The VIEWPOINT rotation, quaternion (w, x, y, z) (default identity).
    compressed : bool
        binary_compressed (LZF), needs ``binary``.
    """
    _p.save_pcd(_path(path), points, binary, colors, sensor_origin, sensor_orientation, compressed)


def _seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
        raise InputError(f"seed must be an integer in [0, 2**64), got {seed!r}")
    return int(seed)


def _cloud(cloud: CloudLike):
    if isinstance(cloud, (str, os.PathLike)):
        return read_pcd(cloud)
    return cloud


def segment_tabletop(cloud: CloudLike, params: TabletopParams | None = None, *, sensor_origin=None,
                     seed: int = 0) -> TabletopSegmentation:
    """Finds the table plane and the objects standing on it (PCL).

    Voxel grid (``plane_voxel``), normals (``normal_k`` neighbours, turned toward the
    sensor), RANSAC plane with normals (``SACSegmentationFromNormals``), then the points
    between ``min_object_height`` and ``max_object_height`` above the table's hull,
    voxelized at ``cluster_voxel``, statistical outlier removal and Euclidean clusters.

    Parameters
    ----------
    cloud : ndarray (N, 3) or (H, W, 3), PCDCloud, or a PCD path
        Points [m] in any frame (a camera frame is fine); NaN = no return.
    params : TabletopParams, optional
        Defaults: the deployed values; ``TabletopParams.preset("deployed_base_frame")``
        adds the deployed base-frame passthrough limits.
    sensor_origin : array_like, shape (3,), optional
        Where the sensor was [m]; default the PCD VIEWPOINT, or 0 for an array (the camera
        frame). The table normal points toward it.
    seed : int
        Fixes RANSAC's samples: the same seed gives the same plane.

    Returns
    -------
    TabletopSegmentation
        ``has_table``, ``table`` (:class:`TablePlane`), ``objects`` (list of
        :class:`ObjectCluster`, nearest the sensor first; indices into the input's
        flattened points), and ``reason`` ("" when a table and objects were found).

    Raises
    ------
    InputError
        Empty, all NaN, wrongly shaped, infinite or out-of-range coordinates, or a cloud in
        millimetres (the message suggests metres).
    """
    return _p.segment_tabletop(_cloud(cloud), TabletopParams() if params is None else params,
                               sensor_origin, _seed(seed))


def find_table_shadows(cloud: CloudLike, segmentation: TabletopSegmentation,
                       params: ShadowParams | None = None) -> TableShadows:
    """Finds the table's shadows: where table points should have been seen and were not.

    A grid (``resolution``, 5 mm) over the table's extent in its plane; a node inside the
    table's hull is a shadow node when no table point was seen within
    ``observed_radius`` of it, or (organized clouds) when a no-return pixel's ray meets
    the table there. Nodes form Euclidean clusters (``cluster_tolerance``,
    ``min_cluster_points``).

    Parameters
    ----------
    cloud : ndarray (N, 3) or (H, W, 3), PCDCloud, or a PCD path
        The cloud that was segmented.
    segmentation : TabletopSegmentation
        From :func:`segment_tabletop` on ``cloud``; must have a table.
    params : ShadowParams, optional

    Returns
    -------
    TableShadows
        ``points`` (M, 3) shadow nodes on the table [m], ``from_no_return`` (M,) bool,
        ``clusters`` (largest first; each with ``nearest_object``), ``object_shadow``
        (per object, the index of its nearest cluster or -1), ``reason``.
    """
    return _p.find_table_shadows(_cloud(cloud), segmentation, ShadowParams() if params is None else params)


__all__ = ["KINECT_BOX_PCD", "ObjectCluster", "PCDCloud", "ShadowCluster", "ShadowParams", "TablePlane",
           "TableShadows", "TabletopParams", "TabletopSegmentation", "find_table_shadows", "load_pcd", "parse_pcd",
           "read_pcd", "save_pcd", "segment_tabletop"]
