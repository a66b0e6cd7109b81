"""The deployed presets reproduce the authors' nodes' arithmetic, reading for reading.

The reference below is a transcription in numpy of the deployed formulas as
docs/reference.md section 1 states them (and docs/decisions.md, "Deployed presets"), written
without our C++: matplotlib-style Welch segments (a float overlap truncated in slicing,
numpy.hanning, mean detrend), 10 log10 of each PSD then subtraction, a flat moving
average, the band as a Python slice of bins, the Jacobsen form with the centre bin's
missing /10, and f = (k + tau) x bin width, that width by Python 2 integer division on
the PR2 node.
"""

import math

import numpy as np
import pytest

from pretouch.acoustics import Pipe
from pretouch.dsp import SeashellConfig, SeashellEstimator, process

P_HANN = 1.36


def deployed_psd(x, nfft, overlap):
    """mlab.psd's averaged periodogram up to a constant factor (it cancels in the dB
    subtraction). `overlap` may be a float: old numpy truncated float slice bounds."""
    starts = np.arange(0, len(x) - nfft + 1, nfft - overlap)
    window = np.hanning(nfft)
    acc = np.zeros(nfft // 2 + 1)
    for s in starts:
        seg = x[int(s):int(s) + nfft]
        seg = seg - seg.mean()
        acc += np.abs(np.fft.rfft(seg * window)) ** 2
    return acc / len(starts), len(starts)


def flat_smooth(x, width):
    """Centred flat moving average (valid away from the ends, where the band lies)."""
    return np.convolve(x, np.ones(width) / width, mode="same")


def deployed_reading(sensing, reference, *, rate, nfft, overlap, width, integer_width,
                     low=6000, high=12000, centre_bug=True, truncated=True, symmetric=True):
    """One reading [Hz] of a deployed node, from two blocks of samples."""
    if symmetric:
        p_s, n_seg = deployed_psd(sensing, nfft, overlap)
        p_r, _ = deployed_psd(reference, nfft, overlap)
    else:  # the periodic (scipy) Hann, for the flag-by-flag checks
        from scipy.signal import welch
        _, p_s = welch(sensing, rate, nperseg=nfft, noverlap=int(overlap))
        _, p_r = welch(reference, rate, nperseg=nfft, noverlap=int(overlap))
    pxx = flat_smooth(10 * np.log10(p_s) - 10 * np.log10(p_r), width)
    binwidth = rate // nfft if integer_width else rate / nfft
    if truncated:
        min_k, max_k = int(low / binwidth), int(high / binwidth)
    else:
        k_all = np.arange(nfft // 2 + 1)
        inside = np.nonzero((k_all * binwidth >= low) & (k_all * binwidth <= high))[0]
        min_k, max_k = inside[0], inside[-1] + 1
    k = int(pxx[min_k:max_k].argmax()) + min_k
    x_next = math.sqrt(10 ** (pxx[k + 1] / 10))
    x_prev = math.sqrt(10 ** (pxx[k - 1] / 10))
    x = math.sqrt(10 ** pxx[k]) if centre_bug else math.sqrt(10 ** (pxx[k] / 10))
    tau = P_HANN * (x_next - x_prev) / (x_prev + x + x_next)
    return (k + tau) * binwidth, tau


USB = dict(rate=44100, nfft=1024, overlap=1024 * 0.7, width=51, integer_width=False)
PR2 = dict(rate=35738, nfft=1024, overlap=int(1024 * 0.7), width=61, integer_width=True)


def cavity_channels(rng, distance, n, fs):
    """Reference: white noise. Sensing: the same noise through the pipe's H(f, h)."""
    ambient = rng.standard_normal(n)
    f = np.fft.rfftfreq(n, 1 / fs)
    sensing = np.fft.irfft(np.fft.rfft(ambient) * Pipe().transfer_function(f, distance), n)
    return sensing + 0.01 * rng.standard_normal(n), ambient


def test_preset_values_are_the_nodes():
    usb, pr2 = SeashellConfig.preset("deployed_usb"), SeashellConfig.preset("deployed_pr2")
    assert (usb.sample_rate, usb.samples_per_reading, usb.noverlap, usb.smoothing_width) == (
        44100.0, 2200, 717, 51)
    assert (pr2.sample_rate, pr2.samples_per_reading, pr2.smoothing_width) == (35738.0, 6 * 254, 61)
    assert pr2.noverlap is None and pr2._native().noverlap == 716
    for c in (usb, pr2):
        assert c.band == (6000.0, 12000.0) and c.symmetric_window and c.detrend == "constant"
        assert c.subtraction == "decibel" and c.estimator == "jacobsen"
        assert c.jacobsen_centre_bug and c.truncated_band_bins
    assert pr2.integer_bin_width and not usb.integer_bin_width
    assert pr2.reading_bin_width == 34.0
    assert usb.reading_bin_width == pytest.approx(44100 / 1024, rel=1e-15)
    # The nodes' slices: Pxx[int(6000 / 34):int(12000 / 34)], Pxx[139:278].
    assert pr2.band_bins == (176, 351) and usb.band_bins == (139, 277)
    thesis = SeashellConfig()
    assert not (thesis.symmetric_window or thesis.integer_bin_width or thesis.truncated_band_bins
                or thesis.jacobsen_centre_bug)


def test_usb_float_overlap_gives_the_segments_of_717():
    # The node's 716.8 truncated in slicing and our integer 717 start the same segments.
    starts = np.arange(0, 2200 - 1024 + 1, 1024 - 1024 * 0.7).astype(int)
    assert list(starts) == [0, 307, 614, 921] == list(range(0, 2200 - 1024 + 1, 1024 - 717))


@pytest.mark.parametrize("name, node", [("deployed_usb", USB), ("deployed_pr2", PR2)])
def test_preset_reproduces_the_node_reading_for_reading(rng, name, node):
    cfg = SeashellConfig.preset(name)
    n = cfg.samples_per_reading
    for distance in (1e-3, 3e-3, 8e-3):
        s, r = cavity_channels(rng, distance, 12 * n, float(node["rate"]))
        out = process(s, r, cfg)
        assert len(out) == 12
        for i in range(len(out)):
            block = slice(i * n, (i + 1) * n)
            f_ref, tau = deployed_reading(s[block], r[block], **node)
            assert abs(out.frequency[i] - f_ref) < 1e-6
            # The slip: the centre magnitude dwarfs the sides, so no refinement to speak of.
            assert abs(tau) < 1e-6
            assert abs(out.peak_bin[i] - round(out.peak_bin[i])) < 1e-6


def test_pr2_preset_streams_ethercat_messages_as_the_node(rng):
    # The node appends 254-frame interleaved messages and reads every six of them.
    cfg = SeashellConfig.preset("deployed_pr2")
    s, r = cavity_channels(rng, 2e-3, 254 * 6 * 5, 35738.0)
    frames = np.stack([r, s], axis=1)
    est = SeashellEstimator(cfg)
    got = np.concatenate([est.push_interleaved(frames[m * 254:(m + 1) * 254], 2, 1, 0).frequency
                          for m in range(30)])
    want = [deployed_reading(s[i * 1524:(i + 1) * 1524], r[i * 1524:(i + 1) * 1524], **PR2)[0]
            for i in range(5)]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


def test_pr2_readings_are_2_58_percent_low(rng):
    s, r = cavity_channels(rng, 2e-3, 1524 * 8, 35738.0)
    pr2 = SeashellConfig.preset("deployed_pr2")
    df = 35738 / 1024
    # The same bins 176..351 searched, read with the true bin width.
    true_width = pr2.replace(integer_bin_width=False, truncated_band_bins=False,
                             band=(176 * df, 351 * df))
    assert true_width.band_bins == pr2.band_bins
    ratio = process(s, r, pr2).frequency / process(s, r, true_width).frequency
    np.testing.assert_allclose(ratio, 34 / df, rtol=1e-12)
    assert 1 - 34 / df == pytest.approx(0.0258, abs=1e-4)


# Each flag alone, on top of the thesis-style config, against the reference with only that
# quirk: the flag does what its name says and nothing else.
@pytest.mark.parametrize("flag", ["symmetric_window", "integer_bin_width", "truncated_band_bins",
                                  "jacobsen_centre_bug"])
def test_each_quirk_alone_matches_its_transcription(rng, flag):
    base = SeashellConfig(sample_rate=35738.0, samples_per_reading=1524, smoothing_width=61,
                          estimator="jacobsen")
    cfg = base.replace(**{flag: True})
    ref = dict(rate=35738, nfft=1024, overlap=716, width=61, integer_width=False,
               centre_bug=False, truncated=False, symmetric=False)
    ref.update({"symmetric_window": dict(symmetric=True),
                "integer_bin_width": dict(integer_width=True),
                "truncated_band_bins": dict(truncated=True),
                "jacobsen_centre_bug": dict(centre_bug=True)}[flag])
    s, r = cavity_channels(rng, 4e-3, 1524 * 10, 35738.0)
    out = process(s, r, cfg)
    want = [deployed_reading(s[i * 1524:(i + 1) * 1524], r[i * 1524:(i + 1) * 1524], **ref)[0]
            for i in range(len(out))]
    np.testing.assert_allclose(out.frequency, want, rtol=0, atol=1e-6)
    # And the flag has an effect larger than the tolerance, so the check could fail.
    if flag == "truncated_band_bins":  # it moves the band's edges: 171..342, not 172..343
        assert cfg.band_bins == (171, 342) and base.band_bins == (172, 343)
    else:
        assert np.max(np.abs(process(s, r, base).frequency - out.frequency)) > 1e-5


def test_symmetric_window_is_numpy_hanning():
    from pretouch._core import dsp
    np.testing.assert_allclose(dsp.get_window("hann", 1024, False), np.hanning(1024), rtol=0, atol=1e-15)


@pytest.mark.parametrize("changes, message", [
    (dict(jacobsen_centre_bug=True), "jacobsen_centre_bug must be used with estimator 'jacobsen'"),
    (dict(jacobsen_centre_bug=True, estimator="jacobsen", subtraction="linear"),
     "jacobsen_centre_bug must be used with decibel subtraction"),
    (dict(integer_bin_width=True, sample_rate=1000.0, band=(100.0, 400.0)),
     "integer_bin_width must be used with sample_rate >= nfft"),
    (dict(truncated_band_bins=True, band=(6000.0, 6020.0)), "band_low must be a band wide enough"),
    (dict(symmetric_window="yes"), "symmetric_window must be True or False"),
])
def test_quirk_misuse_is_refused(changes, message):
    with pytest.raises(ValueError, match=message):
        SeashellConfig(**changes)


def test_unknown_preset_is_refused():
    with pytest.raises(ValueError, match="name must be one of"):
        SeashellConfig.preset("deployed")
    assert SeashellConfig.preset_names() == ("thesis", "deployed_usb", "deployed_pr2")
