"""Probabilistic occupancy maps on a real OctoMap OcTree.

Points are world-frame (x, y, z) [m], arrays of shape (N, 3). Chapter 5's inverse sensor
models and priors build on :class:`OccupancyMap`.

Example
-------
>>> import numpy as np
>>> from pretouch.mapping import OccupancyMap
>>> m = OccupancyMap(resolution=0.005)
>>> m.set_sensor_model(hit_probability=0.7, miss_probability=0.4)
>>> m.insert_scan(np.array([[1.0, 0.0, 0.0]]), origin=(0.0, 0.0, 0.0))
>>> m.probability(np.array([[1.0, 0.0, 0.0]])).round(3)
array([0.7])
"""

from ._core.mapping import OccupancyMap

__all__ = ["OccupancyMap"]
