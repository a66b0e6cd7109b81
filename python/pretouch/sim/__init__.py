"""The seashell sensor simulated end to end (thesis 3.3.3, 3.4).

Ambient sound sources (:mod:`.sources`) -> cavity at distance h(t) with the object's
material -> electret microphone -> MAX9814-like amplifier with AGC -> 8-bit ADC, for the
sensing channel and a reference channel without the cavity (:mod:`.sensor`,
:func:`simulate`). The compute runs in the C++ core (``pretouch._core.sim``); every
calibrated constant is documented in docs/simulator.md.
"""

from .sensor import BARE_PIPE, MATERIALS, SENSOR_PIPE, Material, SensorModel
from .simulate import (Recording, average_psd_db, calibrate_stimulus, render_ambient, simulate,
                       stimulus_level)
from .sources import (NC30_OCTAVE_BANDS, BandLimitedNoise, MachineBursts, QuietRoom, Source,
                      SpeechBursts, WavSource, WhiteNoise, render_pair)

__all__ = ["BARE_PIPE", "MATERIALS", "NC30_OCTAVE_BANDS", "SENSOR_PIPE", "BandLimitedNoise",
           "MachineBursts", "Material", "QuietRoom", "Recording", "SensorModel", "Source",
           "SpeechBursts", "WavSource", "WhiteNoise", "average_psd_db", "calibrate_stimulus",
           "render_ambient", "render_pair", "simulate", "stimulus_level"]
