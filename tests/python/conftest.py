"""Shared fixtures: the packaged stimulus recording and a seeded generator."""

from __future__ import annotations

import numpy as np
import pytest

from pretouch.data import stimulus_path


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


@pytest.fixture
def stimulus_wav():
    # No skip: the recording ships with the package, so a missing file is a broken
    # install and stimulus_path() raises FileNotFoundError, failing the test.
    return stimulus_path()
