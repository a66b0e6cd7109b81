"""Shared fixtures: the packaged stimulus recording and a seeded generator."""

from __future__ import annotations

import os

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


def pytest_sessionfinish(session, exitstatus):
    # CI (.ci/run) sets PRETOUCH_NO_SKIPS=1: a skipped test there is a missing dependency or
    # file that a user's clone would miss too, so it fails the run instead of passing quietly.
    if os.environ.get("PRETOUCH_NO_SKIPS") != "1":
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    skipped = reporter.stats.get("skipped", []) if reporter else []
    if skipped and session.exitstatus == 0:
        reporter.write_line(f"PRETOUCH_NO_SKIPS=1: {len(skipped)} test(s) skipped, which fails this run",
                            red=True)
        session.exitstatus = 1
