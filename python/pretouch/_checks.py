"""Small argument checks shared by the Python layer.

Each raises :class:`ValueError` whose message names the parameter and says what was
expected and what came, as the C++ core does.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def positive_float(name: str, value) -> float:
    """Return ``value`` as a finite float > 0, or raise ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return value


def non_negative_float(name: str, value) -> float:
    """Return ``value`` as a finite float >= 0, or raise ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return value


def positive_int(name: str, value, minimum: int = 1) -> int:
    """Return ``value`` as an int >= ``minimum``, or raise ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


#: Largest seed: seeds are unsigned 64-bit integers in the core (xoshiro256**, splitmix64).
MAX_SEED = 2**64 - 1


#: Largest seed of the command line: the firmware co-simulation's generator takes 32 bits
#: and the chapter 3 runs derive ``seed * 1000 + i``, so every ``--seed`` is 32-bit.
SEED_MAX_32 = 2**32 - 1


def seed(name: str, value, maximum: int = MAX_SEED) -> int:
    """Return ``value`` as an int seed in [0, maximum], or raise ValueError naming ``name``.

    Integers only (Python or numpy): a float such as 1e23 or 5.5 is refused rather than
    rounded, and a value outside the range is refused rather than wrapped (2**64 + 5 would
    otherwise give seed 5's recording).
    """
    bound = "2**64 - 1" if maximum == MAX_SEED else str(maximum)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer in [0, {bound}], got {value!r}")
    value = int(value)
    if not 0 <= value <= maximum:
        raise ValueError(f"{name} must be an integer in [0, {bound}], got {value}")
    return value


def pose(name: str, value) -> np.ndarray:
    """Return ``value`` as a finite (4, 4) float64 pose, or raise ValueError naming ``name``."""
    try:
        array = real_array(name, value)
    except ValueError:
        raise ValueError(f"{name} must be a finite (4, 4) pose, got {value!r}") from None
    if array.shape != (4, 4):
        raise ValueError(f"{name} must be a finite (4, 4) pose, got shape {array.shape}")
    return array


def point(name: str, value, n: int = 3) -> np.ndarray:
    """Return ``value`` as a finite (n,) float64 vector, or raise ValueError naming ``name``."""
    # The probes' poses check a point per candidate contact: a float64 vector of the right
    # shape needs only the finiteness test (real_array would return it unchanged too).
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (n,) and value.flags.c_contiguous:
        if all(math.isfinite(v) for v in value.tolist()):
            return value
        raise ValueError(f"{name} must be a finite ({n},) vector, got {value!r}")
    try:
        array = real_array(name, value)
    except ValueError:
        raise ValueError(f"{name} must be a finite ({n},) vector, got {value!r}") from None
    if array.shape != (n,):
        raise ValueError(f"{name} must be a finite ({n},) vector, got shape {array.shape}")
    return array


def real_array(name: str, value, ndim: int | None = None, allow_empty: bool = False,
               finite: bool = True) -> np.ndarray:
    """Return ``value`` as a C-contiguous float64 array after checking dtype and shape."""
    array = np.asarray(value)
    if array.dtype.kind not in "fiub":
        raise ValueError(f"{name} must have a real numeric dtype, got dtype {array.dtype}")
    array = np.ascontiguousarray(array, dtype=np.float64)
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-D, got shape {array.shape}")
    if not allow_empty and array.size == 0:
        raise ValueError(f"{name} must not be empty")
    if finite and not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return array
