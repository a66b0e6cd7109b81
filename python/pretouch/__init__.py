"""pretouch: pretouch sensing and grasping under shape uncertainty.

The compiled core lives in :mod:`pretouch._core`; the public API is re-exported by the
subpackages:

- :mod:`pretouch.acoustics` -- closed-open pipe physics of the seashell sensor
- :mod:`pretouch.dsp` -- Welch PSD, spectral subtraction, peak refinement, the streaming
  seashell estimator and the sensor metrics (SNR, CNR, FOM)
- :mod:`pretouch.io` -- WAV files
- :mod:`pretouch.mapping` -- OctoMap occupancy maps
- :mod:`pretouch.perception` -- PCL point cloud files
- :mod:`pretouch.errors` -- the exceptions, all under :class:`PretouchError`
"""

from ._core import __version__
from . import acoustics, dsp, errors, io, mapping, perception
from .errors import PretouchError

__all__ = ["__version__", "PretouchError", "acoustics", "dsp", "errors", "io", "mapping",
           "perception"]
