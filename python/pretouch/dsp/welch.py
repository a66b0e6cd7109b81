"""Welch power spectral density, a drop-in for :func:`scipy.signal.welch`."""

from __future__ import annotations

import numbers

import numpy as np

from .. import _checks
from .._core import dsp as _dsp


def _window_array(window, nperseg: int | None) -> tuple[np.ndarray, int]:
    if isinstance(window, str):
        n = 256 if nperseg is None else nperseg
        return _dsp.get_window(window, n, True), n
    if isinstance(window, tuple):
        raise ValueError(f"window must be a name or an array, got tuple {window!r} "
                         "(parametrized windows are not supported)")
    w = _checks.real_array("window", window, ndim=1)
    if nperseg is not None and nperseg != w.size:
        raise ValueError(f"nperseg must equal the window length {w.size}, got {nperseg}")
    return w, w.size


def welch(x, fs: float = 1.0, window="hann", nperseg: int | None = None,
          noverlap: int | None = None, nfft: int | None = None, detrend="constant",
          return_onesided: bool = True, scaling: str = "density", axis: int = -1,
          average: str = "mean") -> tuple[np.ndarray, np.ndarray]:
    """Welch PSD with :func:`scipy.signal.welch`'s signature and results.

    Matches scipy to about 1e-12 relative for real input (tested to 1e-9): periodic
    windows, any segment length and overlap, constant or linear detrend per segment,
    density or spectrum scaling, one- or two-sided, mean or median average, any axis.
    The FFTs run in C++ with FFTW.

    Parameters
    ----------
    x : array_like
        Real samples; any shape, transformed along ``axis``.
    fs : float
        Sample rate [Hz], > 0.
    window : str or array_like
        ``"hann"``, ``"hamming"``, ``"blackman"``, ``"boxcar"`` (periodic, as scipy's
        ``get_window``) or an explicit taper of ``nperseg`` samples.
    nperseg : int, optional
        Segment length [samples]; 256 when omitted (capped at the signal length, as
        scipy does). Unlike scipy, an explicit ``nperseg`` longer than the signal is an
        error, not a warning.
    noverlap : int, optional
        Samples shared by consecutive segments; ``nperseg // 2`` when omitted.
    nfft : int, optional
        FFT length >= ``nperseg`` (zero padding); ``nperseg`` when omitted.
    detrend : {"constant", "linear", False}
        Per-segment detrending.
    return_onesided : bool
        One-sided spectrum (``nfft // 2 + 1`` bins) or two-sided in :func:`numpy.fft.fftfreq`
        order.
    scaling : {"density", "spectrum"}
        ``|X|^2 / (fs sum w^2)`` [unit^2/Hz] or ``|X|^2 / (sum w)^2`` [unit^2].
    axis : int
        Axis of ``x`` along which the PSD is computed.
    average : {"mean", "median"}
        Average over segments (median is bias-corrected as in scipy).

    Returns
    -------
    f : ndarray, shape (n_freq,)
        Bin frequencies [Hz].
    Pxx : ndarray
        PSD with ``axis`` replaced by the frequency axis.

    Raises
    ------
    ValueError
        Non-finite or non-real samples, empty input, fs <= 0, noverlap >= nperseg,
        nfft < nperseg, nperseg longer than the signal, unknown option names.

    Examples
    --------
    >>> import numpy as np
    >>> from pretouch.dsp import welch
    >>> x = np.random.default_rng(0).standard_normal(4096)
    >>> f, p = welch(x, fs=44100.0, nperseg=1024, noverlap=716)
    >>> f.shape, p.shape
    ((513,), (513,))
    """
    fs = _checks.positive_float("fs", fs)
    arr = np.asarray(x)
    if arr.dtype.kind not in "fiub":
        raise ValueError(f"x must have a real numeric dtype, got dtype {arr.dtype}")
    if arr.ndim == 0 or arr.size == 0:
        raise ValueError(f"x must be a non-empty array, got shape {arr.shape}")
    if not isinstance(axis, numbers.Integral) or not -arr.ndim <= axis < arr.ndim:
        raise ValueError(f"axis must be an integer in [{-arr.ndim}, {arr.ndim}), got {axis!r}")
    n = arr.shape[axis]
    if nperseg is not None:
        nperseg = _checks.positive_int("nperseg", nperseg)
        if nperseg > n:
            raise ValueError(f"nperseg must be <= the {n} samples along axis {axis}, got {nperseg}")
    elif isinstance(window, str):
        nperseg = min(256, n)
    win, nperseg = _window_array(window, nperseg)
    if nperseg > n:
        raise ValueError(f"window must not be longer than the {n} samples along axis {axis}")
    if noverlap is None:
        noverlap = nperseg // 2
    noverlap = _checks.positive_int("noverlap", noverlap, minimum=0)
    nfft = nperseg if nfft is None else _checks.positive_int("nfft", nfft)
    if detrend is False or detrend is None:
        detrend_name = "none"
    elif detrend in ("constant", "linear"):
        detrend_name = detrend
    else:
        raise ValueError(f"detrend must be 'constant', 'linear' or False, got {detrend!r}")

    moved = np.moveaxis(arr, axis, -1)
    rows = np.ascontiguousarray(moved.reshape(-1, n), dtype=np.float64)
    f, psd = _dsp.welch_rows(rows, fs, win, noverlap, nfft, detrend_name, bool(return_onesided),
                             scaling, average)
    psd = psd.reshape(moved.shape[:-1] + (psd.shape[-1],))
    return f, np.moveaxis(psd, -1, axis)
