"""Shared fixtures: paths to the shared data and a seeded generator."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
STIMULUS_WAV = SHARED / "data" / "stimulus" / "whitenoise_band_limited.wav"


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


@pytest.fixture
def stimulus_wav():
    if not STIMULUS_WAV.exists():
        pytest.skip(f"shared stimulus not found at {STIMULUS_WAV}")
    return STIMULUS_WAV

# The scipy reference pipeline lives with the benchmarks that also time it.
import sys  # noqa: E402

sys.path.insert(0, str(REPO / "benchmarks"))
