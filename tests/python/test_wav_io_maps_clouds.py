"""WAV and OctoMap I/O through the package, checked against scipy and by round trips."""

import numpy as np
import pytest
from scipy.io import wavfile

from pretouch.io import read_wav, write_wav
from pretouch.mapping import OccupancyMap


def test_real_stimulus_wav_matches_scipy(stimulus_wav):
    rate, data = read_wav(stimulus_wav)
    ref_rate, ref = wavfile.read(stimulus_wav)
    assert rate == ref_rate == 44100
    assert data.shape == (441001, 1)
    np.testing.assert_array_equal(data[:, 0], ref.astype(np.float64) / 32768.0)


@pytest.mark.parametrize("dtype", [np.int16, np.int32, np.uint8, np.float32, np.float64])
def test_formats_match_scipy(tmp_path, dtype, rng):
    x = rng.uniform(-0.9, 0.9, (1000, 3))
    if dtype == np.uint8:
        raw = np.round(x * 127 + 128).astype(np.uint8)
    elif np.issubdtype(dtype, np.integer):
        raw = np.round(x * np.iinfo(dtype).max).astype(dtype)
    else:
        raw = x.astype(dtype)
    path = tmp_path / "x.wav"
    wavfile.write(path, 8000, raw)
    rate, data = read_wav(path, normalize=False)
    assert rate == 8000
    np.testing.assert_array_equal(data, raw.astype(np.float64))


def test_write_read_round_trip_and_errors(tmp_path, rng):
    x = rng.uniform(-1, 1, (500, 2))
    write_wav(tmp_path / "a.wav", 22050, x)
    rate, back = read_wav(tmp_path / "a.wav")
    assert rate == 22050
    np.testing.assert_allclose(back, x, atol=1 / 32768)
    assert wavfile.read(tmp_path / "a.wav")[1].shape == (500, 2)  # scipy reads ours
    (tmp_path / "bad.wav").write_bytes(b"not a wav file")
    with pytest.raises(ValueError, match="RIFF/WAVE"):
        read_wav(tmp_path / "bad.wav")
    with pytest.raises(ValueError, match="path must be a readable"):
        read_wav(tmp_path / "missing.wav")
    with pytest.raises(ValueError, match="data must be finite"):
        write_wav(tmp_path / "n.wav", 8000, [0.0, np.nan])
    with pytest.raises(ValueError, match="rate must be"):
        write_wav(tmp_path / "n.wav", 0, [0.0])


def test_occupancy_map_scan_and_file(tmp_path):
    m = OccupancyMap(resolution=0.005)
    m.set_sensor_model(hit_probability=0.7, miss_probability=0.4)
    m.insert_scan(np.array([[0.5, 0.0, 0.0]]), origin=(0.0, 0.0, 0.0))
    p = m.probability(np.array([[0.5, 0.0, 0.0], [0.25, 0.0, 0.0], [0.0, 0.3, 0.0]]), unknown=0.25)
    np.testing.assert_allclose(p, [0.7, 0.4, 0.25], atol=1e-6)
    m.write_binary(str(tmp_path / "m.bt"))
    back = OccupancyMap.read_binary(str(tmp_path / "m.bt"))
    assert back.leaf_count == m.leaf_count
    with pytest.raises(ValueError, match="points must be finite"):
        m.insert_scan(np.array([[np.nan, 0.0, 0.0]]), origin=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="resolution must be"):
        OccupancyMap(resolution=0.0)
    with pytest.raises(ValueError, match="hit_probability must be"):
        m.set_sensor_model(hit_probability=1.5, miss_probability=0.4)
