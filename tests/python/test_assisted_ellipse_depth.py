"""Depth completion of a front-arc fit (docs/decisions.md A2): closed forms."""

import numpy as np

from pretouch.assisted import Ellipse, fit_ellipse
from pretouch.assisted.ellipse import complete_depth


def test_a_shallow_fit_is_stretched_about_its_front_edge_to_its_width():
    # Camera on -x: the view is +x. A 2 cm deep, 6 cm wide ellipse becomes a 6 cm circle
    # whose front (min x) stays where it was.
    e = Ellipse(np.array([0.0, 0.0]), np.array([0.03, 0.01]), np.pi / 2)
    c = complete_depth(e, [-1.0, 0.0])
    np.testing.assert_allclose(c.semi_axes, [0.03, 0.03], atol=1e-9)
    np.testing.assert_allclose(c.center, [0.02, 0.0], atol=1e-9)  # front at x = -0.01 kept


def test_a_fit_as_deep_as_wide_is_unchanged():
    e = Ellipse(np.array([0.1, 0.2]), np.array([0.04, 0.03]), 0.0)  # deeper (x) than wide (y)
    assert complete_depth(e, [-1.0, 0.2]) is e


def test_the_visible_width_widens_a_narrow_fit():
    e = Ellipse(np.array([0.0, 0.0]), np.array([0.02, 0.02]), 0.0)
    pts = np.array([[0.0, -0.03], [0.0, 0.03], [-0.01, 0.0]])  # the points span 6 cm across
    c = complete_depth(e, [-1.0, 0.0], pts)
    np.testing.assert_allclose(c.semi_axes, [0.03, 0.03], atol=1e-9)
    np.testing.assert_allclose(c.center[0] - c.semi_axes[0], -0.02, atol=1e-9)  # front kept


def test_completion_recovers_a_circle_from_its_noisy_front_arc():
    rng = np.random.default_rng(1)
    th = rng.uniform(np.pi / 2, 3 * np.pi / 2, 300)  # the half facing a camera on -x
    pts = np.column_stack([0.05 + 0.033 * np.cos(th), 0.033 * np.sin(th)]) + rng.normal(0, 1e-3, (300, 2))
    c = complete_depth(fit_ellipse(pts), [-0.75, 0.0], pts)
    assert abs(c.center[0] - 0.05) < 0.004 and np.all(np.abs(c.semi_axes - 0.033) < 0.004)
