"""The probabilistic map of thesis chapter 5 on a real OctoMap OcTree.

Points are world-frame (x, y, z) [m]. :class:`MapParams` holds every parameter; its
defaults are the thesis text's (docs/reference.md section 3) and
``MapParams.preset("deployed")`` the values of the code that ran on the PR2.

- :class:`OccupancyMap` -- the Kinect inverse sensor model (``insert_scan``: an (N, 3)
  cloud, or an organized (H, W, 3) one with NaN for no return), the occlusion and
  transparency priors (eqs. 5.1-5.2), the pretouch inverse sensor model
  (``insert_pretouch``), the probabilistic cloud, ``.bt`` / ``.ot`` files
- :mod:`.probe` -- a pretouch probe's readings from :func:`pretouch.world.approach`
- :mod:`.pipeline` -- :func:`build_map`: cloud + table + object + shadows -> map with priors
- :mod:`.coverage` -- recall / precision of occupied cells against a scene object's mesh
- :mod:`.figures` -- Fig. 5.2 and Fig. 5.5 style pictures

Example
-------
>>> import numpy as np
>>> from pretouch.mapping import MapParams, OccupancyMap
>>> m = OccupancyMap(MapParams())
>>> stats = m.insert_scan(np.array([[1.0, 0.0, 0.0]]), origin=(0.0, 0.0, 0.0))
>>> m.probability(np.array([[1.0, 0.0, 0.0]])).round(3)
array([0.7])
"""

from .._core.mapping import (MapComparison, MapParams, OccupancyMap, PriorStats, ProbabilisticCloud,
                             ProbeStats, ScanStats)

__all__ = ["MapComparison", "MapParams", "OccupancyMap", "PriorStats", "ProbabilisticCloud", "ProbeStats",
           "ScanStats"]
