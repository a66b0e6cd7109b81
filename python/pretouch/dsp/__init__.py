"""Seashell signal processing: Welch PSD, spectral subtraction, peaks, readings, metrics."""

from .metrics import cnr, fom, snr
from .seashell import (ESTIMATORS, Readings, SeashellConfig, SeashellEstimator, find_peak,
                       moving_average, process, process_wav, refine_peak, subtract_spectra)
from .welch import welch

__all__ = ["ESTIMATORS", "Readings", "SeashellConfig", "SeashellEstimator", "cnr", "find_peak",
           "fom", "moving_average", "process", "process_wav", "refine_peak", "snr",
           "subtract_spectra", "welch"]
