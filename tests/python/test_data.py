"""The package carries the thesis authors' stimulus recording (no folder beside the clone)."""

import hashlib
import pathlib

import numpy as np

import pretouch
from pretouch.data import STIMULUS_FILE, stimulus_path
from pretouch.io import read_wav


def test_stimulus_ships_inside_the_package():
    # Fails (never skips) when the file is missing: stimulus_path() raises.
    path = stimulus_path()
    package = pathlib.Path(pretouch.__file__).resolve().parent
    assert path.name == STIMULUS_FILE
    assert package in path.resolve().parents
    # The authors' file, byte for byte (see python/pretouch/data/README.md).
    assert hashlib.sha256(path.read_bytes()).hexdigest() == \
        "a8c8606c35a21506f7088ef756868d89c5956476c51177f4ad88cc3b0a6fabb2"


def test_stimulus_is_the_documented_recording():
    rate, data = read_wav(stimulus_path())
    assert rate == 44100 and data.shape == (441001, 1)
    # Band-limited: most of the power lies in 4-14 kHz.
    spectrum = np.abs(np.fft.rfft(data[:, 0])) ** 2
    f = np.fft.rfftfreq(data.shape[0], 1 / rate)
    assert spectrum[(f > 4000) & (f < 14000)].sum() > 0.99 * spectrum.sum()


def test_experiments_use_the_packaged_stimulus():
    from pretouch.experiments.common import stimulus_wav_path

    assert stimulus_wav_path() == stimulus_path()
