"""Known answers of the closed-open pipe model (thesis 3.2, Figs. 3.2-3.3)."""

import math
import warnings

import numpy as np
import pytest

from pretouch.acoustics import END_CORRECTION_FACTORS, AcousticsWarning, Pipe

C = 343.2


def test_quarter_wave_closed_form():
    pipe = Pipe(length=5e-3, radius=2.5e-3)
    assert pipe.resonance_frequency(math.inf) == pytest.approx(C / (4 * (5e-3 + 0.6133 * 2.5e-3)), rel=1e-12)
    assert END_CORRECTION_FACTORS["baffled_piston"] == pytest.approx(8 / (3 * math.pi), rel=1e-12)
    flanged = Pipe(termination="infinite_flange")
    assert flanged.end_correction() == pytest.approx(0.8216 * 2.5e-3, rel=1e-12)
    finite = Pipe(termination="finite_flange", flange_radius=5e-3)
    r = 0.5
    assert finite.end_correction() / 2.5e-3 == pytest.approx(
        0.8216 + r * (0.6133 - 0.8216) + 0.057 * r * (1 - r ** 5), rel=1e-12)


def test_obstacle_correction_is_equation_3_6():
    pipe = Pipe(length=5e-3, radius=2.5e-3, wall_thickness=1e-3)
    h, a, w, d = 2e-3, 2.5e-3, 1e-3, 8e-3
    expected = a / (3.5 * (h / a) ** 0.8 * (h / a + 3 * w / a) ** -0.4 + 30 * (h / d) ** 2.6)
    assert pipe.obstacle_end_correction(h, obstacle_radius=d) == pytest.approx(expected, rel=1e-12)


# Thesis 3.3.1 on Fig. 3.2 (L = 5 mm): "from 8500 Hz to 5000 Hz ... and from 14,500 Hz to
# 13,500 Hz for the pipes with a = 5 mm and a = 1 mm" as the object goes from 5 mm to
# almost 0. Assumed: the unflanged correction of the thesis's design equations, wall
# w = 1.5 mm, a large flat object (d = inf), "almost 0" = 0.5 mm.
@pytest.mark.regression
@pytest.mark.parametrize("radius, at_5mm, at_contact", [(5e-3, 8500.0, 5000.0), (1e-3, 14500.0, 13500.0)])
def test_regression_thesis_figure_3_2_numbers(radius, at_5mm, at_contact):
    """A regression of a fitted value: the unstated wall w = 1.5 mm was chosen so that these
    figures hold (docs/decisions.md, Acoustics 14)."""
    pipe = Pipe(length=5e-3, radius=radius, wall_thickness=1.5e-3)
    f5, f0 = pipe.resonance_frequency([5e-3, 0.5e-3])
    assert f5 == pytest.approx(at_5mm, rel=0.04)
    assert f0 == pytest.approx(at_contact, rel=0.04)


def test_larger_radius_and_shorter_pipe_shift_more():
    # Thesis 3.3.1 points 2 and 3 (Figs. 3.2, 3.3).
    def shift(**kw):
        f = Pipe(**kw).resonance_frequency([10e-3, 1e-3])
        return f[0] - f[1]
    assert shift(radius=5e-3) > shift(radius=2.5e-3) > shift(radius=1e-3)
    assert shift(length=2.5e-3) > shift(length=5e-3) > shift(length=10e-3)


def test_frequency_monotone_and_inverse_round_trips():
    pipe = Pipe()
    h = np.geomspace(0.05e-3, 50e-3, 200)
    f = pipe.resonance_frequency(h)
    assert np.all(np.diff(f) > 0)
    np.testing.assert_allclose(pipe.distance(f), h, rtol=1e-9)
    with pytest.raises(ValueError, match="frequency must be in"):
        pipe.distance(pipe.resonance_frequency(math.inf) + 10.0)


def test_transfer_function_peaks_near_f0_and_is_unity_at_dc():
    pipe = Pipe()
    f = np.linspace(0, 20000, 20001)
    gain = np.abs(pipe.transfer_function(f, distance=3e-3))
    assert gain[0] == pytest.approx(1.0, abs=1e-12)
    f0 = pipe.resonance_frequency(3e-3)
    assert f[np.argmax(gain)] == pytest.approx(f0, rel=0.01)
    # Extra attenuation (an absorbing object) lowers and widens the peak.
    damped = np.abs(pipe.transfer_function(f, distance=3e-3, extra_attenuation=20.0))
    assert damped.max() < gain.max()


def test_design_checks_warn_and_strict_raises():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Pipe().check()  # the thesis's sensor passes both checks
    short = Pipe(length=2.5e-3)  # thesis: the 2.5 mm pipe is near the lumped regime
    with pytest.warns(AcousticsWarning, match="lumped-element"):
        result = short.check()
    assert result.lumped_element and result.kl < 1.0 and not Pipe().check().lumped_element
    fat = Pipe(length=1e-3, radius=20e-3)
    with pytest.raises(ValueError, match="plane-wave"):
        fat.check(strict=True)


@pytest.mark.parametrize("kwargs, message", [
    (dict(radius=-1e-3), "radius must be"),
    (dict(length=float("nan")), "length must be"),
    (dict(termination="horn"), "termination must be one of"),
    (dict(termination="finite_flange"), "flange_radius must be given"),
    (dict(termination="finite_flange", flange_radius=1e-3), "flange_radius must be"),
])
def test_bad_geometry_names_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Pipe(**kwargs)


def test_bad_distance():
    with pytest.raises(ValueError, match="distance must"):
        Pipe().resonance_frequency([1e-3, -1e-3])
    with pytest.raises(ValueError, match="distance must not be NaN"):
        Pipe().resonance_frequency(float("nan"))
