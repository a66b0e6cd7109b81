"""The fuzz targets of tests/fuzz at the small, derandomized budget of ``make test``
(about 20 s in all); ``make fuzz`` runs them longer."""

import pathlib
import sys

import pytest

# Hypothesis is a test dependency (Makefile PIP_PACKAGES); without it these are skipped, loudly.
pytest.importorskip("hypothesis", reason="the fuzz targets need hypothesis (pip install hypothesis)")
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "fuzz"))

from fuzz_targets import test_fuzz_cli_arguments, test_fuzz_scene_parser, test_fuzz_wav_reader  # noqa: E402,F401
