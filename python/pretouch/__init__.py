"""pretouch: pretouch sensing and grasping under shape uncertainty.

The compiled core lives in :mod:`pretouch._core`; the public API is re-exported by the
subpackages. Imported with the package:

- :mod:`pretouch.acoustics` -- closed-open pipe physics of the seashell sensor
- :mod:`pretouch.dsp` -- Welch PSD, spectral subtraction, peak refinement, the streaming
  seashell estimator and the sensor metrics (SNR, CNR, FOM)
- :mod:`pretouch.sim` -- the sensor's signal chain: ambient sources, cavity, microphone,
  amplifier with AGC, ADC
- :mod:`pretouch.world` -- tabletop scenes, Embree ray casting, the Kinect-like camera, the
  PR2-like gripper and its fingertip sensors
- :mod:`pretouch.perception` -- PCD files, tabletop segmentation and table shadows on PCL
- :mod:`pretouch.mapping` -- the chapter-5 probabilistic map on OctoMap: Kinect and pretouch
  inverse models, occlusion and transparency priors, the probabilistic cloud
- :mod:`pretouch.grasping` -- the weighted-PCA cluster grasp planner and grasp stability
- :mod:`pretouch.framework` -- Algorithm 1: grasp replanning and pretouch exploration on a robot
- :mod:`pretouch.assisted` -- pretouch-assisted grasp planning (thesis 4.2): ellipse fit,
  probe planner, point cloud server, one trial
- :mod:`pretouch.haptics` -- the 1 kHz proxy with forbidden-region fixtures, devices
- :mod:`pretouch.io` -- WAV files
- :mod:`pretouch.data` -- data shipped with the package (the thesis authors' stimulus)
- :mod:`pretouch.errors` -- the exceptions, all under :class:`PretouchError`

Imported on use (they pull in matplotlib or run programs):

- :mod:`pretouch.shape_inference` -- one depth frame to a map with priors (``pretouch map``)
- :mod:`pretouch.experiments` -- thesis chapter 3 reproduced (``pretouch reproduce``), the
  trial runner on Dask, chapter 5's Table 5.1 trials
- :mod:`pretouch.analysis` -- the peak-estimator study (``pretouch peak-bias``)
- :mod:`pretouch.firmware` -- the firmware co-simulation driver (``pretouch cosim``)
- :mod:`pretouch.demo`, :mod:`pretouch.cli` -- ``pretouch demo`` and the command line
"""

from ._core import __version__
from . import (acoustics, assisted, data, dsp, errors, framework, grasping, haptics, io, mapping, perception,
               sim, world)
from .errors import PretouchError

__all__ = ["__version__", "PretouchError", "acoustics", "assisted", "data", "dsp", "errors", "framework",
           "grasping", "haptics", "io", "mapping", "perception", "sim", "world"]
