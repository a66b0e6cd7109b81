"""Sensor model calibration, a user feature: (distance, frequency) readings -> a model
that maps a reading to a distance and a detection threshold, saved as a JSON file.

Works on simulated readings or a user's own CSV (:func:`load_readings_csv`). The thesis
(3.4.1) fits a line below 5 mm and picks the threshold as the lower quartile of the
readings at 3 mm, checked to lie below the minimum at 4 mm; the monotone non-linear model
(isotonic regression of the per-distance medians, interpolated piecewise-linearly) covers
the saturating range too.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import _checks, runs

FORMAT = "pretouch.sensor_model/1"


def _isotonic(y: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Pool-adjacent-violators: the non-decreasing fit of y with weights w."""
    blocks = []  # [value, weight, count]
    for yi, wi in zip(y, w):
        blocks.append([yi, wi, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            v2, w2, c2 = blocks.pop()
            v1, w1, c1 = blocks.pop()
            blocks.append([(v1 * w1 + v2 * w2) / (w1 + w2), w1 + w2, c1 + c2])
    return np.concatenate([np.full(c, v) for v, _, c in blocks])


@dataclass
class SensorCalibration:
    """A fitted sensor model.

    Attributes
    ----------
    kind : str
        "linear" (f = intercept + slope h, for h <= max_distance) or "monotone".
    intercept : float or None
        [Hz] (linear model only).
    slope : float or None
        [Hz/m] (linear model only).
    knots_distance, knots_frequency : list of float
        Monotone model's knots [m], [Hz], frequency strictly increasing.
    max_distance : float
        Upper end of the range the model is valid for [m].
    threshold : float
        Detection threshold [Hz]: a reading below it means "object within
        threshold_distance".
    threshold_distance, check_distance : float
        The thesis's rule: threshold = lower quartile at threshold_distance (3 mm), checked
        against the minimum at check_distance (4 mm) [m].
    threshold_below_check_minimum : bool
        Whether that check held.
    residual_std : float
        RMS of the readings' distance errors within the range [m].
    """

    kind: str
    max_distance: float
    threshold: float
    threshold_distance: float
    check_distance: float
    threshold_below_check_minimum: bool
    intercept: float | None = None
    slope: float | None = None
    knots_distance: list = field(default_factory=list)
    knots_frequency: list = field(default_factory=list)
    residual_std: float = math.nan

    def frequency(self, distance) -> np.ndarray:
        """Model reading [Hz] at ``distance`` [m]."""
        h = np.asarray(distance, float)
        if self.kind == "linear":
            return self.intercept + self.slope * h
        return np.interp(h, self.knots_distance, self.knots_frequency)

    def distance(self, frequency) -> np.ndarray:
        """Distance [m] for readings [Hz], clipped to the model's range."""
        f = np.asarray(frequency, float)
        if self.kind == "linear":
            h = (f - self.intercept) / self.slope
            lo = 0.0
        else:
            h = np.interp(f, self.knots_frequency, self.knots_distance)
            lo = self.knots_distance[0]
        return np.clip(h, lo, self.max_distance)

    def detected(self, frequency) -> np.ndarray:
        """True where a reading [Hz] says an object is within threshold_distance."""
        return np.asarray(frequency, float) < self.threshold

    def to_dict(self) -> dict:
        return {"format": FORMAT, **asdict(self)}

    def save(self, path) -> None:
        """Writes the model as JSON."""
        runs.atomic_write_json(path, self.to_dict())

    @classmethod
    def load(cls, path) -> "SensorCalibration":
        """Reads a model written by :meth:`save`.

        Raises
        ------
        ValueError
            Not a pretouch sensor model file.
        """
        try:
            with open(path) as f:
                d = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            raise ValueError(f"path must be a readable sensor model JSON file, got {path!s}: {e}") from None
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ValueError(f"path must hold a {FORMAT} model, got {path!s}")
        d.pop("format")
        return cls(**d)


def fit_sensor_model(distances, frequencies, kind: str = "linear", max_distance: float = 5e-3,
                     threshold_distance: float = 3e-3, check_distance: float = 4e-3) -> SensorCalibration:
    """Fit a sensor model to readings.

    Parameters
    ----------
    distances : array_like, shape (n,)
        Object distance of each reading [m] (readings grouped by exact value).
    frequencies : array_like, shape (n,)
        Readings [Hz].
    kind : {"linear", "monotone"}
    max_distance : float
        Fit readings at distances <= this [m] (thesis: 5 mm for the linear model). The
        monotone model uses every distance up to it; pass ``inf`` for all.
    threshold_distance, check_distance : float
        [m] see :class:`SensorCalibration`.

    Raises
    ------
    ValueError
        Shapes differ, fewer than two distances in range, or the threshold/check
        distances have no readings.
    """
    d = _checks.real_array("distances", distances, ndim=1)
    f = _checks.real_array("frequencies", frequencies, ndim=1)
    if d.size != f.size:
        raise ValueError(f"frequencies must have the length of distances ({d.size}), got {f.size}")
    if kind not in ("linear", "monotone"):
        raise ValueError(f"kind must be 'linear' or 'monotone', got {kind!r}")
    max_distance = float(max_distance)
    levels = np.unique(d)
    in_range = levels[levels <= max_distance + 1e-12]
    if in_range.size < 2:
        raise ValueError(f"distances must include at least two values <= max_distance "
                         f"({max_distance} m), got {in_range.size}")
    for name, h in (("threshold_distance", threshold_distance), ("check_distance", check_distance)):
        if not np.any(np.isclose(d, h, rtol=0, atol=1e-9)):
            raise ValueError(f"{name} must be a distance with readings, got {h} m")
    at = lambda h: f[np.isclose(d, h, rtol=0, atol=1e-9)]
    threshold = float(np.percentile(at(threshold_distance), 25))
    separates = bool(threshold < at(check_distance).min())
    mask = d <= max_distance + 1e-12
    top = float(in_range.max())
    if kind == "linear":
        slope, intercept = np.polyfit(d[mask], f[mask], 1)
        model = SensorCalibration("linear", top, threshold, float(threshold_distance),
                                  float(check_distance), separates, float(intercept), float(slope))
    else:
        med = np.array([np.median(f[d == h]) for h in in_range])
        w = np.array([np.sum(d == h) for h in in_range], float)
        iso = _isotonic(med, w)
        # Strictly increasing so the inverse exists: nudge ties by 1 mHz.
        iso = iso + 1e-3 * np.arange(iso.size)
        model = SensorCalibration("monotone", top, threshold, float(threshold_distance),
                                  float(check_distance), separates,
                                  knots_distance=[float(x) for x in in_range],
                                  knots_frequency=[float(x) for x in iso])
    err = model.distance(f[mask]) - d[mask]
    model.residual_std = float(np.sqrt(np.mean(err ** 2)))
    return model


def load_readings_csv(path, distance_unit: str = "m"):
    """Read (distance, frequency) readings from a CSV file with a header.

    The distance column is named ``distance``, ``distance_m`` or ``distance_mm`` (the
    last in millimetres); the frequency column ``frequency``, ``frequency_hz`` or ``f0``.

    Parameters
    ----------
    distance_unit : {"m", "mm"}
        Unit of a column plainly named ``distance``.

    Returns
    -------
    distances [m], frequencies [Hz] : ndarray
    """
    if distance_unit not in ("m", "mm"):
        raise ValueError(f"distance_unit must be 'm' or 'mm', got {distance_unit!r}")
    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as e:
        raise ValueError(f"path must be a readable CSV file, got {path!s}: {e.strerror}") from None
    if not rows:
        raise ValueError(f"path must hold a header and readings, got {path!s}")
    cols = {c.strip().lower(): c for c in rows[0]}
    dcol = next((cols[c] for c in ("distance_mm", "distance_m", "distance") if c in cols), None)
    fcol = next((cols[c] for c in ("frequency_hz", "frequency", "f0") if c in cols), None)
    if dcol is None or fcol is None:
        raise ValueError(f"path must have distance and frequency columns, got {list(rows[0])}")
    scale = 1e-3 if dcol.strip().lower() == "distance_mm" or (
        dcol.strip().lower() == "distance" and distance_unit == "mm") else 1.0
    try:
        d = np.array([float(r[dcol]) for r in rows]) * scale
        f = np.array([float(r[fcol]) for r in rows])
    except ValueError as e:
        raise ValueError(f"path must hold numbers in {dcol!r} and {fcol!r}: {e}") from None
    return d, f


def save_readings_csv(path, distances, frequencies) -> None:
    """Writes readings as ``distance_m,frequency_hz`` (the format :func:`load_readings_csv` reads)."""
    with runs.atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["distance_m", "frequency_hz"])
        for h, fr in zip(np.asarray(distances, float), np.asarray(frequencies, float)):
            w.writerow([f"{h:.6g}", f"{fr:.3f}"])
