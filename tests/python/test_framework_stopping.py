"""Why eq. 5.3's stopping rule cannot fire with the thesis text's values: the closed form
of pretouch.framework.stopping against the real map (OctoMap) and ContactStability."""

import math

import numpy as np
import pytest

from pretouch import grasping
from pretouch.framework.stopping import hit_probability, hits_needed, stored_probability, uniform_hits_needed
from pretouch.mapping import MapParams, OccupancyMap

RES = 0.005
ORIGIN = np.array([0.0, 0.0, 0.8025])
WALL_X = 0.3026  # inside the cells [0.300, 0.305): the wall is one layer of cells


def wall_points(spacing=0.0025):
    g = np.arange(-0.05, 0.05 + 1e-9, spacing) + 0.0013
    y, z = np.meshgrid(g, g + 0.8)
    return np.column_stack([np.full(y.size, WALL_X), y.ravel(), z.ravel()])


def left_pad_at(point, params):
    """A wrist whose left pad centre lies at ``point`` (the pad's offset from an identity wrist)."""
    probe = grasping.ContactStability(np.zeros((1, 3)), np.ones(1), params)
    pad = np.asarray(probe.evaluate(np.eye(4)).left.pad_centre, float)
    w = np.eye(4)
    w[:3, 3] = np.asarray(point, float) - pad
    return w


def left_contact(m, params, pad_point):
    cloud = m.probabilistic_cloud()
    c, p = np.asarray(cloud.centers, float), np.asarray(cloud.probability, float)
    s = grasping.ContactStability(c, p, params).evaluate(left_pad_at(pad_point, params)).left
    return s, c[np.asarray(s.neighbours, int)], p[np.asarray(s.neighbours, int)]


def detect_at(m, cell_centre):
    """One detecting reading whose end (3 mm along +x) lies in the cell at ``cell_centre``."""
    o = np.asarray(cell_centre, float) - np.array([0.003, 0.0, 0.0])
    return m.insert_pretouch(o[None], np.array([[1.0, 0.0, 0.0]]), np.array([1.0]), np.array([0.003]))


def test_float_log_odds_leave_a_sensed_cell_below_the_text_threshold_and_above_the_deployed():
    m = OccupancyMap(MapParams())
    m.insert_scan(wall_points(), ORIGIN)
    p = m.probability(wall_points())
    assert np.all(p == stored_probability(0.7))
    assert stored_probability(0.7) < 0.7 < stored_probability(0.7) + 1e-8
    d = OccupancyMap(MapParams.preset("deployed"))
    d.insert_scan(wall_points(), ORIGIN)
    assert np.all(d.probability(wall_points()) == stored_probability(0.9)) and stored_probability(0.9) >= 0.9


def test_an_all_sensed_area_needs_one_probed_cell_with_the_text_values():
    params = grasping.StabilityParams()  # k = 40, s_t = 0.7
    m = OccupancyMap(MapParams())
    m.insert_scan(wall_points(), ORIGIN)
    pad = np.array([WALL_X - 0.006, 0.0, 0.8])
    s, cells, probs = left_contact(m, params, pad)
    ps = stored_probability(0.7)
    assert len(probs) == 40 and np.all(probs == ps)
    assert s.stability == pytest.approx(ps, abs=1e-12) and s.needs_probe  # 40 sensed cells: not stable
    assert hits_needed(probs, params.threshold) == 1
    # A probe: misses on its way in (their 4 mm ends short of the wall cell), one
    # detection 4 mm before the wall cell's far half (the loop stops there).
    x = np.append(np.linspace(WALL_X - 0.03, 0.2955, 39), 0.2975)
    origins = np.column_stack([x, np.full(40, cells[0][1]), np.full(40, cells[0][2])])
    detected = np.zeros(40)
    detected[-1] = 1.0
    stats = m.insert_pretouch(origins, np.tile([1.0, 0.0, 0.0], (40, 1)), detected, np.full(40, 0.004))
    assert stats.hit_updates == 1
    s2, _, probs2 = left_contact(m, params, pad)
    assert np.sum(probs2 > ps) == 1  # one probe, one hit cell
    assert s2.stability == pytest.approx((39 * ps + hit_probability(ps)) / 40, abs=1e-12)
    assert not s2.needs_probe


def test_deployed_values_count_an_all_sensed_area_stable():
    params = grasping.stability_params(**grasping.DEPLOYED_STABILITY)
    m = OccupancyMap(MapParams.preset("deployed"))
    m.insert_scan(wall_points(), ORIGIN)
    s, _, probs = left_contact(m, params, np.array([WALL_X - 0.006, 0.0, 0.8]))
    assert len(probs) == 10 and not s.needs_probe and hits_needed(probs, 0.9, MapParams.preset("deployed")) == 0


@pytest.mark.parametrize("q", [0.55, 0.62, 0.68])
def test_a_prior_area_needs_the_closed_form_count_of_probed_cells(q):
    """A far-side contact area: 40 prior cells at q. m = ceil(40 (0.7 - q) / (h(q) - q))
    detections in distinct cells of the area make it stable; m - 1 do not."""
    params = grasping.StabilityParams()
    m = OccupancyMap(MapParams())
    for pt in wall_points(RES):
        m.add_log_odds(pt, math.log(q / (1 - q)))
    pad = np.array([WALL_X - 0.006, 0.0, 0.8])
    s, cells, probs = left_contact(m, params, pad)
    qs = stored_probability(q)
    assert np.all(probs == pytest.approx(qs, abs=1e-12)) and s.needs_probe
    need = uniform_hits_needed(40, qs, 0.7)
    assert need == math.ceil(40 * (0.7 - qs) / (hit_probability(qs) - qs))
    assert need == hits_needed(probs, 0.7)
    assert need == {0.55: 15, 0.62: 10, 0.68: 3}[q]
    for i, c in enumerate(cells[:need]):
        assert left_contact(m, params, pad)[0].needs_probe, f"stable after {i} of {need} hits"
        detect_at(m, c)
    s2, _, probs2 = left_contact(m, params, pad)
    assert not s2.needs_probe
    assert s2.stability == pytest.approx(((40 - need) * qs + need * hit_probability(qs)) / 40, abs=1e-9)


def test_hit_probability_follows_octomaps_clamped_log_odds():
    m = OccupancyMap(MapParams())
    pt = np.array([0.1025, 0.0025, 0.8025])
    detect_at(m, pt)
    assert m.probability(pt[None])[0] == pytest.approx(hit_probability(None), abs=1e-12)
    detect_at(m, pt)
    assert m.probability(pt[None])[0] == pytest.approx(hit_probability(hit_probability(None)), abs=1e-12)
    assert hit_probability(0.9) == pytest.approx(0.971, abs=1e-6)  # clamped


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="probabilities"):
        hits_needed([])
    with pytest.raises(ValueError, match="threshold"):
        hits_needed([0.6], threshold=1.5)
    with pytest.raises(ValueError, match="q must"):
        uniform_hits_needed(40, 1.0, 0.7)
    with pytest.raises(ValueError, match="k must"):
        uniform_hits_needed(0, 0.6, 0.7)
    with pytest.raises(ValueError, match="p must"):
        stored_probability(0.0)
    # NaN and out-of-range inputs are named, never a NaN result or a math error.
    for bad in (float("nan"), 2.0, "x"):
        with pytest.raises(ValueError, match="p_before"):
            hit_probability(bad)
    with pytest.raises(ValueError, match="threshold"):
        uniform_hits_needed(40, 0.6, float("nan"))
    with pytest.raises(ValueError, match="q must"):
        uniform_hits_needed(40, float("nan"), 0.7)
    assert uniform_hits_needed(40, 0.3, 0.99) is None


def test_diagnosed_needs_agree_with_the_loops_stability_verdicts():
    """ch5_diagnose.stopping_needs on a real trial: a finger needs 0 hit cells exactly when
    the loop's s_m reached s_t, and its count is the closed form's on the cells the loop
    judged (s_m plus the count's gains reaches s_t, one fewer does not)."""
    from pretouch.experiments.ch5_diagnose import stopping_needs

    r = stopping_needs("juice_bottle", 0)
    assert len(r["needs"]) > 5
    for _, _, nl, nr, sl, sr in r["needs"]:
        assert (nl == 0) == (sl >= 0.7) and (nr == 0) == (sr >= 0.7)
        assert nl is None or nl >= (0 if sl >= 0.7 else 1)
        # each hit cell gains at most 0.971 - 0.5 over a cloud cell (p > 0.5): a lower bound
        assert nl is None or nl >= math.ceil(40 * (0.7 - sl) / (0.971 - 0.5) - 1e-9)
        assert nr is None or nr >= math.ceil(40 * (0.7 - sr) / (0.971 - 0.5) - 1e-9)
