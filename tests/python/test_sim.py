"""The simulated sensor: determinism, physics invariants, recovery by the DSP, stimulus
level, argument checks. Fixed seeds; small reading counts (the full runs are the
experiments' and the benchmark's)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pretouch.dsp import SeashellConfig, cnr, welch
from pretouch.sim import (MATERIALS, BandLimitedNoise, MachineBursts, QuietRoom, SensorModel,
                          SpeechBursts, WavSource, WhiteNoise, average_psd_db, calibrate_stimulus,
                          simulate, stimulus_level)

FS = 44100.0
SENSOR = SensorModel()


def test_same_seed_same_samples_other_seed_differs():
    src = [QuietRoom(), BandLimitedNoise(psd=1e-10)]
    a = simulate(src, 3e-3, n=5000, seed=4)
    b = simulate(src, 3e-3, n=5000, seed=4)
    c = simulate(src, 3e-3, n=5000, seed=5)
    assert np.array_equal(a.sensing, b.sensing) and np.array_equal(a.reference, b.reference)
    assert not np.array_equal(a.sensing, c.sensing)


def test_normal_draws_are_standard_normal():
    # The ziggurat (docs/decisions.md S5) against scipy's normal: 2e6 draws, KS, the first
    # four moments (5 sigma of each estimate), and the tails beyond the base layer's edge
    # r = 3.654 (where the wedge and tail branches return) and beyond 4.5, within 5 sigma
    # of their binomial counts; two seeds are independent streams.
    from scipy import stats

    from pretouch._core import sim as core_sim

    n = 2_000_000
    x = core_sim.normal(n, 11)
    assert stats.kstest(x, "norm").pvalue > 1e-3
    assert abs(x.mean()) < 5 / math.sqrt(n)
    assert abs(x.var() - 1) < 5 * math.sqrt(2 / n)
    assert abs(stats.skew(x)) < 5 * math.sqrt(6 / n)
    assert abs(stats.kurtosis(x)) < 5 * math.sqrt(24 / n)
    for edge in (3.6541528853610088, 4.5):
        p = 2 * stats.norm.sf(edge)
        assert abs(np.sum(np.abs(x) > edge) - n * p) < 5 * math.sqrt(n * p * (1 - p)), edge
    assert abs(np.corrcoef(x[:100_000], core_sim.normal(100_000, 12))[0, 1]) < 5 / math.sqrt(100_000)


def test_codes_are_8_bit_integers():
    rec = simulate([QuietRoom(nc=60)], 2e-3, n=20000, seed=1)
    for x in (rec.sensing, rec.reference):
        assert x.min() >= 0 and x.max() <= 255 and np.all(x == np.floor(x))


def test_model_f0_rises_monotonically_and_saturates():
    h = np.arange(1, 11) * 1e-3
    f = np.array([SENSOR.resonance_frequency(x) for x in h])
    assert np.all(np.diff(f) > 0)
    slope = np.diff(f)
    # Saturation: the slope beyond 6 mm is under a fifth of the slope at 1-2 mm.
    assert slope[5:].max() < 0.2 * slope[0]
    assert 6000 < f[0] and f[-1] < 12000  # thesis 3.3.1: 6-12 kHz for 0-10 mm


def test_readings_rise_with_distance_and_saturate():
    # 200 readings per distance with the 1.5 dB/Hz band-limited stimulus: a reading's sd is
    # ~1 kHz there, so a median of 40 moved by ~200 Hz from seed to seed, as much as the
    # margin asserted; of 200, by ~90 Hz (the 6 -> 10 mm step is 100-200 Hz, half the
    # 1 -> 2 mm one 375-500 Hz, over five seed sets).
    stim = BandLimitedNoise(psd=1.5e-11)
    med = []
    for i, h in enumerate((1e-3, 2e-3, 3e-3, 6e-3, 10e-3)):
        r = simulate([QuietRoom(), stim], h, n=2048 * 200, seed=10 + i).readings()
        med.append(np.median(r.frequency))
    assert np.all(np.diff(med) > 0)
    assert med[4] - med[3] < 0.5 * (med[1] - med[0])  # 6 -> 10 mm moves less than 1 -> 2 mm


def test_dsp_recovers_the_simulated_resonance():
    # Tolerance: within 1.5 % of the cavity's f0 (the smoothed, subtracted dB spectrum's
    # peak sits slightly off the |H| maximum); the median of 200 readings (of 30, whose
    # standard error is 0.6 % of f0, the tolerance held by the seed: up to 2 % off on
    # others; of 200, within 0.9 % on five seed sets). The stimulus stands well above the
    # calibrated sensor's ADC floor (docs/simulator.md).
    stim = BandLimitedNoise(psd=3e-10)
    for i, h in enumerate((2e-3, 5e-3, 9e-3)):
        r = simulate([QuietRoom(), stim], h, n=2048 * 200, seed=20 + i).readings()
        f0 = SENSOR.resonance_frequency(h)
        assert abs(np.median(r.frequency) - f0) < 0.015 * f0, (h, np.median(r.frequency), f0)


def test_time_varying_distance_tracks_a_probing_motion():
    n = int(2.0 * FS)
    h = np.linspace(10e-3, 1e-3, n)  # 4.5 mm/s approach
    rec = simulate([QuietRoom(), BandLimitedNoise(psd=3e-11)], h, n=n, seed=3)
    r = rec.readings()
    first, last = np.median(r.frequency[:8]), np.median(r.frequency[-8:])
    assert first - last > 1200  # falls from ~10.6 kHz toward ~8.6 kHz


def test_band_limited_raises_snr_more_than_white_at_equal_level():
    base = [QuietRoom()]
    white = calibrate_stimulus(base, WhiteNoise(psd=1e-9), 1.0, duration=1.0, seed=2)
    band = calibrate_stimulus(base, BandLimitedNoise(psd=1e-9), 1.0, duration=1.0, seed=2)
    snr = {}
    for name, stim in (("white", white), ("band", band)):
        r = simulate(base + [stim], 5e-3, n=2048 * 40, seed=8).readings()
        snr[name] = r.snr.mean()
    none = simulate(base, 5e-3, n=2048 * 40, seed=8).readings().snr.mean()
    assert snr["band"] > snr["white"] + 0.5 > none + 0.5


def test_calibrated_stimulus_hits_its_level():
    base = [QuietRoom()]
    stim = calibrate_stimulus(base, BandLimitedNoise(psd=1e-9), 0.5, duration=1.0, seed=1)
    assert stimulus_level(base, stim, duration=1.0, seed=1) == pytest.approx(0.5, abs=0.01)
    # Another seed measures the same level within the estimate's spread.
    assert stimulus_level(base, stim, duration=1.0, seed=9) == pytest.approx(0.5, abs=0.1)


def test_porous_material_is_noisier():
    stim = BandLimitedNoise(psd=1.5e-11)
    spread = {}
    for name in ("glass", "foam"):
        s = SENSOR.with_material(name)
        r = simulate([QuietRoom(), stim], 2e-3, n=2048 * 60, sensor=s, seed=31).readings()
        spread[name] = np.subtract(*np.percentile(r.frequency, [75, 25]))
    assert spread["foam"] > 1.5 * spread["glass"]


def test_shaped_sources_have_their_spectra():
    n = int(2 * FS)
    x = QuietRoom().render(n, FS, 1)
    f, p = welch(x, FS, nperseg=4096)
    assert p[(f > 50) & (f < 80)].mean() > 100 * p[(f > 7000) & (f < 9000)].mean()  # LF dominated
    w = WhiteNoise(psd=2e-9).render(n, FS, 2)
    assert w.var() == pytest.approx(2e-9 * FS / 2, rel=0.01)
    b = BandLimitedNoise(psd=1e-9).render(n, FS, 3)
    f, p = welch(b, FS, nperseg=1024)
    assert p[(f > 7000) & (f < 11000)].mean() == pytest.approx(1e-9, rel=0.1)
    assert p[(f < 4000) | (f > 14000)].max() < 1e-12
    s = SpeechBursts(level_db=65).render(n, FS, 4)
    m = MachineBursts(level_db=70, mean_on=10, mean_off=0.1).render(n, FS, 5)
    assert np.isfinite(s).all() and np.isfinite(m).all() and np.abs(m).max() > 0


def test_wav_source_loops_and_resamples(stimulus_wav):
    src = WavSource.from_file(stimulus_wav)
    x = src.render(500000, FS, 1)  # longer than the 441,001-sample file
    assert x.shape == (500000,)
    y = src.render(1000, 22050.0, 1)
    assert y.shape == (1000,)
    f, p = welch(x, FS, nperseg=1024)
    assert p[(f > 7000) & (f < 11000)].mean() > 1e3 * p[(f > 16000)].mean()


def test_average_psd_db_of_white_noise():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(200000)
    # Density 2 / fs; the mean of dB of a chi-square-averaged estimate is slightly low.
    assert average_psd_db(x, FS) == pytest.approx(10 * math.log10(2 / FS), abs=0.1)


def test_bad_input_raises_value_error_naming_the_parameter():
    with pytest.raises(ValueError, match="distance"):
        simulate([QuietRoom()], -1e-3, n=100)
    with pytest.raises(ValueError, match="distance"):
        simulate([QuietRoom()], np.ones(5) * 1e-3, n=100)
    with pytest.raises(ValueError, match="duration or n"):
        simulate([QuietRoom()], 1e-3)
    with pytest.raises(ValueError, match="sources"):
        simulate(["noise"], 1e-3, n=100)
    with pytest.raises(ValueError, match="adc_bits"):
        SensorModel(adc_bits=0)
    with pytest.raises(ValueError, match="sample_rate"):
        SensorModel(sample_rate=-1.0)
    with pytest.raises(ValueError, match="material"):
        SENSOR.with_material("cheese")
    with pytest.raises(ValueError, match="level_db"):
        calibrate_stimulus([QuietRoom()], WhiteNoise(), -1.0)
    with pytest.raises(ValueError, match="psd"):
        WhiteNoise(psd=-1.0).render(10, FS, 0)


def test_pr2_rate_runs_through_the_dsp():
    s = SENSOR.replace(sample_rate=35738.0)
    rec = simulate([QuietRoom(), BandLimitedNoise(psd=3e-11)], 4e-3, n=1524 * 20, sensor=s, seed=2)
    r = rec.readings(SeashellConfig.preset("deployed_pr2"))
    # Bins 176..351 of 34 Hz (the node's slice of 6-12 kHz), refined by under a bin.
    assert len(r) == 20 and np.all((r.frequency >= 176 * 34 - 34) & (r.frequency < 352 * 34))


def test_cnr_of_a_short_run_improves_with_stimulus():
    d, f_none, f_band = [], [], []
    for i, h in enumerate((1e-3, 5e-3, 10e-3)):
        a = simulate([QuietRoom()], h, n=2048 * 25, seed=50 + i).readings()
        b = simulate([QuietRoom(), BandLimitedNoise(psd=3e-11)], h, n=2048 * 25, seed=50 + i).readings()
        d.append(np.full(len(a), h))
        f_none.append(a.frequency)
        f_band.append(b.frequency)
    d = np.concatenate(d)
    assert cnr(d, np.concatenate(f_band)) > cnr(d, np.concatenate(f_none))


def test_source_gain_is_checked_at_construction():
    from pretouch import sim

    with pytest.raises(ValueError, match="gain must be a real number"):
        sim.WavSource("/a/path/given/as/the/gain.wav")
    with pytest.raises(ValueError, match="gain must be finite and >= 0"):
        sim.WhiteNoise(gain=-1.0)


@pytest.mark.regression
def test_regression_fitted_recess_reads_10_7_khz_at_10_mm():
    """A regression of the one fitted cavity constant: the 1.0 mm diaphragm recess (acoustic
    length 6 mm) was chosen so that the sensor reads about 10.7 kHz at 10 mm (thesis
    Fig. 3.11). Pinned to what it gives (docs/simulator.md: 10,691 Hz)."""
    assert SensorModel().pipe.length == 6.0e-3
    assert SensorModel().resonance_frequency(10e-3) == pytest.approx(10691.0, abs=1.0)
