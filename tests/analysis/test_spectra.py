"""PSD scaling (Parseval), sine amplitudes and peak picking."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab import ParameterError, psd, psd_peaks


def test_parseval_white_noise_and_sine():
    rng = np.random.default_rng(0)
    fs = 200.0
    noise = rng.normal(scale=0.3, size=200_000)
    spectrum = psd(noise, fs, segment=4096)
    assert spectrum.power() == pytest.approx(np.var(noise), rel=0.01)
    # one-sided density of white noise: 2 sigma^2 / fs
    assert np.median(spectrum.density[1:-1]) == pytest.approx(2 * 0.09 / fs, rel=0.05)
    t = np.arange(0, 100, 1 / fs)
    sine = 0.02 * np.sin(2 * np.pi * 3.0 * t)
    spectrum = psd(sine, fs, segment=8192)
    assert spectrum.power() == pytest.approx(0.02**2 / 2, rel=0.01)  # A^2 / 2
    assert psd_peaks(spectrum)[0] == pytest.approx(3.0, abs=spectrum.resolution / 2)


def test_two_sines_are_both_picked_in_order():
    fs = 100.0
    t = np.arange(0, 200, 1 / fs)
    x = np.sin(2 * np.pi * 1.2 * t) + 0.4 * np.sin(2 * np.pi * 7.3 * t)
    peaks = psd_peaks(psd(x, fs, segment=4096))
    assert peaks[:2] == pytest.approx([1.2, 7.3], abs=0.01)


def test_psd_errors():
    with pytest.raises(ParameterError, match="NaN"):
        psd(np.array([0.0] * 10 + [np.nan]), 10.0)
    with pytest.raises(ParameterError, match="at least 8 samples"):
        psd(np.zeros(3), 10.0)
    with pytest.raises(ParameterError, match="segment"):
        psd(np.zeros(100), 10.0, segment=1000)


def test_a_spectrum_falling_from_zero_hz_peaks_at_zero_hz():
    # x = exp(-t / tau): |X(f)|^2 = tau^2 / (1 + (2 pi f tau)^2), largest at 0 Hz. The
    # one-sided density doubles every bin but 0 Hz, so compared as stored the first bin
    # is the lower and a naive search finds a peak one bin up.
    fs, tau = 100.0, 0.5
    t = np.arange(0, 60, 1 / fs)
    spectrum = psd(np.exp(-t / tau), fs, window="boxcar", detrend=False)
    assert spectrum.density[0] < spectrum.density[1]
    assert psd_peaks(spectrum)[0] == 0.0
    # a resonance above a falling background is still found, and is the highest
    x = np.exp(-t / tau) + 0.3 * np.sin(2 * np.pi * 5.0 * t)
    assert psd_peaks(psd(x, fs, window="boxcar", detrend=False))[0] == pytest.approx(5.0, abs=0.01)


def test_peaks_of_a_one_bin_spectrum():
    from ridelab import Spectrum

    assert psd_peaks(Spectrum(np.array([0.0]), np.array([1.0]), 1.0)).tolist() == [0.0]
