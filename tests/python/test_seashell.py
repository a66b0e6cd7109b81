"""The seashell reading pipeline: against the scipy reference, streaming, bad input."""

import numpy as np
import pytest
import scipy_reference

from pretouch.acoustics import Pipe
from pretouch.dsp import (Readings, SeashellConfig, SeashellEstimator, process, process_wav, refine_peak,
                          snr)
from pretouch.io import write_wav


def cavity_channels(rng, distance, seconds=0.5, fs=44100.0):
    """Reference: white noise. Sensing: the same noise through the pipe's H(f, h)."""
    n = int(seconds * fs)
    ambient = rng.standard_normal(n)
    f = np.fft.rfftfreq(n, 1 / fs)
    sensing = np.fft.irfft(np.fft.rfft(ambient) * Pipe().transfer_function(f, distance), n)
    return sensing + 0.01 * rng.standard_normal(n), ambient


@pytest.mark.parametrize("estimator", ["log_parabolic", "jacobsen", "none"])
def test_matches_scipy_reference_pipeline(rng, estimator):
    s, r = cavity_channels(rng, 3e-3, seconds=0.3)
    cfg = SeashellConfig(estimator=estimator, band=(6000.0, 14000.0))
    out = process(s, r, cfg)
    assert len(out) == len(s) // 2048
    for i in range(len(out)):
        block = slice(i * 2048, (i + 1) * 2048)
        f_ref, snr_ref = scipy_reference.reading(s[block], r[block], band=cfg.band, estimator=estimator)
        assert out.frequency[i] == pytest.approx(f_ref, rel=1e-9)
        assert out.snr[i] == pytest.approx(snr_ref, rel=1e-9)


def test_recovers_the_cavity_resonance(rng):
    pipe = Pipe()
    for h in (1e-3, 2e-3, 4e-3):
        s, r = cavity_channels(rng, h, seconds=1.0)
        out = process(s, r, SeashellConfig(band=(6000.0, 14000.0)))
        f = np.linspace(6000, 14000, 80001)
        true_peak = f[np.argmax(np.abs(pipe.transfer_function(f, h)))]
        # Welch noise (4 segments per reading) plus 51-bin smoothing of an asymmetric
        # peak: the median reading lands within 1.5 % of |H|'s maximum.
        assert np.median(out.frequency) == pytest.approx(true_peak, rel=0.015)
        assert np.all(out.snr > 3.0)


def test_spectra_are_figure_3_7_stages(rng):
    s, r = cavity_channels(rng, 2e-3, seconds=0.1)
    out = process(s, r, return_spectra=True)
    sp = out.spectra
    assert sp["sensing_psd"].shape == (len(out), 513)
    np.testing.assert_allclose(sp["subtracted"], 10 * np.log10(sp["sensing_psd"] / sp["reference_psd"]),
                               rtol=1e-12, atol=1e-12)
    assert out.snr[0] == pytest.approx(snr(sp["smoothed"][0]), rel=1e-12)
    assert sp["frequencies"][1] == pytest.approx(44100 / 1024)


def test_streaming_any_chunks_equals_batch_and_interleaved(rng):
    s, r = cavity_channels(rng, 2e-3, seconds=0.3)
    batch = process(s, r)
    est = SeashellEstimator()
    parts, i = [], 0
    for size in rng.integers(1, 3000, 100):
        parts.append(est.push(s[i:i + size], r[i:i + size]))
        i += size
        if i >= len(s):
            break
    streamed = Readings.concatenate(parts)
    np.testing.assert_array_equal(streamed.frequency, batch.frequency)
    np.testing.assert_allclose(streamed.time, batch.time, rtol=1e-15)
    frames = np.stack([r, s], axis=1)  # the reference first, as a WAV might hold it
    inter = SeashellEstimator().push_interleaved(frames.ravel(), 2, sensing_channel=1, reference_channel=0)
    np.testing.assert_array_equal(inter.frequency, batch.frequency)
    assert batch.time[0] == pytest.approx(2048 / 44100)


def test_bad_input_raises_and_keeps_state(rng):
    est = SeashellEstimator()
    est.push(np.zeros(1000), np.zeros(1000))
    bad = np.zeros(500)
    bad[3] = np.inf
    with pytest.raises(ValueError, match="sensing must be finite"):
        est.push(bad, np.zeros(500))
    with pytest.raises(ValueError, match="reference must be the same length"):
        est.push(np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError, match="sensing must be 1-D"):
        est.push(np.zeros((5, 2)), np.zeros(10))
    with pytest.raises(ValueError, match="real numeric dtype"):
        est.push(np.array(["x"] * 4), np.zeros(4))
    assert est.pending == 1000 and est.samples_seen == 1000
    with pytest.raises(ValueError, match="sensing must be at least samples_per_reading"):
        process(np.zeros(100), np.zeros(100))
    with pytest.raises(ValueError, match="sensing must be at least"):
        process([], [])
    with pytest.raises(ValueError, match="left must be finite"):
        refine_peak(np.nan, 1.0, 0.5)


@pytest.mark.parametrize("changes, message", [
    (dict(sample_rate=-1.0), "sample_rate must be"),
    (dict(nperseg=4096), "samples_per_reading must be >= nperseg"),
    (dict(nfft=512), "nfft must be >= nperseg"),
    (dict(band=(6000.0, 30000.0)), "band_high must be <= the Nyquist"),
    (dict(band=(9000.0, 8000.0)), "band_high must be > band_low"),
    (dict(band=5), "band must be a pair"),
    (dict(smoothing_width=10), "smoothing_width must be an odd"),
    (dict(estimator="quinn"), "estimator must be one of"),
    (dict(window="kaiser"), "window must be one of"),
    (dict(subtraction="spectral"), "subtraction must be"),
    (dict(samples_per_reading=0), "samples_per_reading must be >= 1"),
])
def test_config_errors_name_the_field(changes, message):
    with pytest.raises(ValueError, match=message):
        SeashellConfig(**changes)


def test_presets():
    assert SeashellConfig.preset("thesis") == SeashellConfig()
    pr2 = SeashellConfig.preset("deployed_pr2")
    assert pr2.sample_rate == 35738.0 and pr2.reading_rate == pytest.approx(35738 / 1524)
    assert SeashellConfig().reading_rate == pytest.approx(21.53, abs=0.01)  # thesis: ~20 Hz
    with pytest.raises(ValueError, match="name must be one of"):
        SeashellConfig.preset("ros")


def test_linear_subtraction_option(rng):
    s, r = cavity_channels(rng, 2e-3, seconds=0.2)
    lin = process(s, r, SeashellConfig(subtraction="linear"))
    db = process(s, r)
    assert np.all(np.isfinite(lin.snr))
    np.testing.assert_allclose(lin.frequency, db.frequency, rtol=0.05)


def test_process_wav_two_channels(tmp_path, rng):
    s, r = cavity_channels(rng, 2e-3, seconds=0.2)
    scale = 1.1 * max(np.abs(s).max(), np.abs(r).max())
    path = tmp_path / "two.wav"
    write_wav(path, 44100, np.stack([s, r], axis=1) / scale, sample_format="float32")
    out = process_wav(path)
    ref = process(s / scale, r / scale)
    np.testing.assert_allclose(out.frequency, ref.frequency, rtol=1e-4)
    with pytest.raises(ValueError, match="reference_channel must be in"):
        process_wav(path, reference_channel=2)
    mono = tmp_path / "mono.wav"
    write_wav(mono, 44100, s / scale)
    with pytest.raises(ValueError, match="at least 2 channels"):
        process_wav(mono)


def test_estimators_in_threads_match_sequential(rng):
    # The documented thread-safety contract: one estimator per thread, run concurrently
    # (the GIL is released while they compute), gives the same readings as one at a time.
    from concurrent.futures import ThreadPoolExecutor

    pairs = [cavity_channels(rng, h, seconds=0.5) for h in (1e-3, 2e-3, 3e-3, 4e-3)]
    sequential = [process(s, r).frequency for s, r in pairs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda sr: process(*sr).frequency, pairs))
    for a, b in zip(sequential, threaded):
        np.testing.assert_array_equal(a, b)


def test_readings_are_a_bound_result_class(rng):
    s, r = cavity_channels(rng, 2e-3, seconds=0.2)
    est = SeashellEstimator()
    a, b = est.push(s[:5000], r[:5000]), est.push(s[5000:], r[5000:])
    assert type(a) is Readings and len(a) == 2 and a.spectra == {}
    whole = Readings.concatenate([a, b])
    np.testing.assert_array_equal(whole.frequency, process(s, r).frequency)
    assert len(Readings.concatenate([])) == 0
    sp = est.last_spectra()
    np.testing.assert_allclose(sp.subtracted, 10 * np.log10(sp.sensing_psd / sp.reference_psd),
                               rtol=1e-12, atol=1e-12)
    assert sp.smoothed.shape == est.frequencies.shape == (513,)
