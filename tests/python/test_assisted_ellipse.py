"""The elliptic-cylinder fit of pretouch.assisted against closed forms."""

import math

import numpy as np
import pytest

from pretouch.assisted import Ellipse, fit_ellipse
from pretouch.errors import InputError


def _ellipse(cx=0.31, cy=-0.12, a=0.05, b=0.021, angle=0.7):
    return Ellipse(np.array([cx, cy]), np.array([a, b]), angle)


@pytest.mark.parametrize("angle", [0.0, 0.7, -1.2, math.pi / 2])
def test_exact_points_give_the_ellipse_back(angle):
    e = _ellipse(angle=angle)
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    f = fit_ellipse(e.point(th))
    np.testing.assert_allclose(f.center, e.center, atol=1e-10)
    np.testing.assert_allclose(f.semi_axes, e.semi_axes, atol=1e-10)
    # The major axis direction, modulo pi.
    assert abs(math.sin(f.angle - angle)) < 1e-8


def test_an_arc_alone_suffices_and_a_height_column_is_ignored():
    e = _ellipse()
    th = np.linspace(-0.5, 1.6, 30)  # a third of the periphery: what a camera sees
    pts = np.column_stack([e.point(th), np.linspace(0.75, 0.9, 30)])
    f = fit_ellipse(pts)
    np.testing.assert_allclose(f.center, e.center, atol=1e-9)
    np.testing.assert_allclose(f.semi_axes, e.semi_axes, atol=1e-9)


def test_conic_matches_the_closed_form_of_a_circle():
    # (x - 1)^2 + (y + 2)^2 = 0.25, normalised so 4AC - B^2 = 1: A = C = 1/2.
    f = fit_ellipse(np.column_stack([1 + 0.5 * np.cos(np.arange(12)), -2 + 0.5 * np.sin(np.arange(12))]))
    np.testing.assert_allclose(f.conic(), [0.5, 0, 0.5, -1.0, 2.0, 0.5 * (1 + 4 - 0.25)], atol=1e-9)
    np.testing.assert_allclose(f.semi_axes, [0.5, 0.5], atol=1e-9)


def test_noise_of_sigma_moves_the_fit_by_about_sigma_over_sqrt_n():
    e = _ellipse()
    rng = np.random.default_rng(3)
    n, sigma = 400, 1e-3
    th = rng.uniform(0, 2 * np.pi, n)
    f = fit_ellipse(e.point(th) + rng.normal(0, sigma, (n, 2)))
    # Centre and axes within 5 sigma / sqrt(n) x a small factor; the residual RMS is sigma.
    assert np.linalg.norm(f.center - e.center) < 5 * sigma / math.sqrt(n) * 2
    np.testing.assert_allclose(f.semi_axes, e.semi_axes, atol=5 * sigma / math.sqrt(n) * 2)
    rms = math.sqrt(np.mean(f.radial_residual(e.point(th) + rng.normal(0, sigma, (n, 2))) ** 2))
    assert 0.5 * sigma < rms < 2 * sigma


def test_normals_are_outward_unit_and_perpendicular_to_the_tangent():
    e = _ellipse()
    th = np.linspace(0, 2 * np.pi, 17)
    n = e.normal(th)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    tangent = e.point(th + 1e-6) - e.point(th - 1e-6)
    np.testing.assert_allclose(np.sum(n * tangent, axis=1), 0.0, atol=1e-12)
    assert np.all(np.sum(n * (e.point(th) - e.center), axis=1) > 0)
    # A circle's normal is radial.
    c = Ellipse(np.zeros(2), np.array([1.0, 1.0]), 0.0)
    np.testing.assert_allclose(c.normal(0.3), [math.cos(0.3), math.sin(0.3)], atol=1e-12)


def test_parameter_inverts_point():
    e = _ellipse()
    th = np.linspace(-3, 3, 13)
    np.testing.assert_allclose(e.parameter(e.point(th)), th, atol=1e-12)
    np.testing.assert_allclose(e.radial_residual(e.point(th)), 0.0, atol=1e-12)


@pytest.mark.parametrize("pts, word", [
    (np.zeros((4, 2)), "at least 5"),
    (np.column_stack([np.arange(10.0), 2 * np.arange(10.0)]), "collinear"),
    (np.full((6, 2), np.nan), "finite"),
    (np.zeros((6, 4)), "shape"),
    (np.ones((6, 2)), "coincide"),
])
def test_bad_points_are_refused_by_name(pts, word):
    with pytest.raises(InputError, match=word):
        fit_ellipse(pts)
