"""Data files shipped inside the package (see ``README.md`` in this folder).

The thesis authors' band-limited stimulus recording travels with the package, so that a
clone or a wheel reproduces the experiments without any folder beside it.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib.resources
import pathlib

#: File name of the thesis authors' band-limited white-noise stimulus (44.1 kHz, mono).
STIMULUS_FILE = "whitenoise_band_limited.wav"

# Keeps any file that importlib.resources had to extract (a zipped install) until exit.
_extracted = contextlib.ExitStack()
atexit.register(_extracted.close)


def stimulus_path() -> pathlib.Path:
    """Path of the thesis authors' band-limited stimulus WAV shipped with the package.

    Returns
    -------
    pathlib.Path
        A readable file: 44,100 Hz, mono, 16-bit PCM, 10.0 s (provenance in this
        package's ``data/README.md``).

    Raises
    ------
    FileNotFoundError
        The file is not in the installed package (a broken install). Nothing falls back
        to generated noise, because that would silently change every result.
    """
    resource = importlib.resources.files(__name__).joinpath(STIMULUS_FILE)
    if not resource.is_file():
        raise FileNotFoundError(
            f"the stimulus {STIMULUS_FILE} is missing from the installed package "
            f"(expected in {importlib.resources.files(__name__)}); reinstall pretouch")
    return pathlib.Path(_extracted.enter_context(importlib.resources.as_file(resource)))
