"""ISO 8608: class spectra, synthesised profiles and their statistics, track coherence."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
import scipy.special
import scipy.stats

from ridelab import IsoRoad, ParameterError, isotropic_coherence, psd
from ridelab.standards.iso_8608 import CLASSES, N_MAX, N_MIN, RoughnessSpectrum, class_spectrum


def test_class_values_are_the_geometric_means_of_table_c2():
    # ISO 8608:2016 Annex C: Gd(n0) of class A to H, geometric means, factor 4 apart.
    expected = [16, 64, 256, 1024, 4096, 16384, 65536, 262144]
    assert [CLASSES[c] * 1e6 for c in "ABCDEFGH"] == pytest.approx(expected)
    # in angular spatial frequency at Omega0 = 1 rad/m: Gd(Omega0) = 2 pi n0^2 Gd(n0)
    assert 2 * np.pi * 0.1**2 * CLASSES["A"] == pytest.approx(1.005e-6, rel=1e-3)


def test_variance_closed_form():
    s = class_spectrum("A")
    numeric = scipy.integrate.quad(lambda n: float(s.psd(n)), N_MIN, N_MAX, limit=200)[0]
    assert s.variance() == pytest.approx(numeric, rel=1e-9)
    # w = 2: Gd0 n0^2 (1/n_min - 1/n_max); class A ~ 3.8 mm RMS over the band
    assert s.rms() == pytest.approx(np.sqrt(16e-6 * 0.01 * (1 / N_MIN - 1 / N_MAX)), rel=1e-12)
    assert 3.7e-3 < s.rms() < 3.9e-3
    assert class_spectrum("B").rms() == pytest.approx(2 * s.rms())
    w1 = RoughnessSpectrum(1e-4, waviness=1.0)
    assert w1.variance() == pytest.approx(1e-4 * 0.1 * np.log(N_MAX / N_MIN))


def test_long_profile_psd_follows_the_target_within_the_confidence_band():
    spectrum = class_spectrum("C")
    profile = IsoRoad(spectrum, seed=7).realize(0.0, 20000.0)
    z, dx = profile.elevation_samples, 0.05
    segment = 2**14  # 819 m segments: resolution 1.2e-3 cycles/m, ~48 averages (50 % overlap)
    estimate = psd(z, 1 / dx, segment=segment)
    band = (estimate.frequency_hz >= N_MIN) & (estimate.frequency_hz <= N_MAX)
    ratio = estimate.density[band] / spectrum.psd(estimate.frequency_hz[band])
    # Welch with Hann and 50 % overlap: about 2 K 0.94 ... use the chi-square band of
    # nu ~ 1.9 K degrees of freedom (Welch 1967; Percival & Walden 1993, Sec. 6.17)
    K = (z.size - segment) // (segment // 2) + 1
    nu = 1.9 * K
    low, high = scipy.stats.chi2.ppf([0.0005, 0.9995], nu) / nu
    assert np.mean((ratio > low) & (ratio < high)) > 0.99
    assert np.mean(ratio) == pytest.approx(1.0, abs=0.02)
    # RMS against the closed-form band integral
    assert np.std(z) == pytest.approx(spectrum.rms(), rel=0.05)


def test_realisation_is_reproducible_and_seed_dependent():
    a = IsoRoad(class_spectrum("D"), seed=1).realize(0.0, 500.0)
    b = IsoRoad(class_spectrum("D"), seed=1).realize(0.0, 500.0)
    c = IsoRoad(class_spectrum("D"), seed=2).realize(0.0, 500.0)
    np.testing.assert_array_equal(a.elevation_samples, b.elevation_samples)
    assert not np.allclose(a.elevation_samples, c.elevation_samples)


def test_isotropic_coherence_closed_form_and_limits():
    n = np.array([1e-4, 0.05, 0.2, 1.0])
    x = 2 * np.pi * n * 1.5
    np.testing.assert_allclose(isotropic_coherence(n, 1.5), x * scipy.special.k1(x), rtol=1e-12)
    assert isotropic_coherence(0.0, 1.5) == 1.0
    assert isotropic_coherence(1e-5, 1.5) == pytest.approx(1.0, abs=1e-3)
    assert isotropic_coherence(5.0, 1.5) < 1e-10


def test_correlated_tracks_have_the_model_coherence():
    road = IsoRoad(class_spectrum("C"), seed=3, tracks="correlated")
    pair = road.realize(0.0, 40000.0, track_width=1.5)
    f, coherence = scipy.signal.coherence(
        pair.left.elevation_samples, pair.right.elevation_samples, fs=20.0, nperseg=2**12
    )
    band = (f > 0.02) & (f < 0.15)  # where the coherence is large enough to estimate well
    model = isotropic_coherence(f[band], 1.5) ** 2
    assert np.mean(np.abs(coherence[band] - model)) < 0.05
    assert np.std(pair.right.elevation_samples) == pytest.approx(road.spectrum.rms(), rel=0.05)


def test_bad_spectrum_parameters():
    with pytest.raises(ParameterError, match="gd0"):
        RoughnessSpectrum(-1e-6)
    with pytest.raises(ParameterError, match="n_min"):
        RoughnessSpectrum(1e-6, n_min=3.0, n_max=2.0)
    from ridelab.standards.iso_8608 import synthesize

    with pytest.raises(ParameterError, match="cannot resolve n_max"):
        synthesize(class_spectrum("A"), 100.0, 0.5, np.random.default_rng(0))


def test_a_seed_gives_one_road_whatever_the_run():
    # one periodic realisation along the distance: runs of any length that fit in its
    # period, starting anywhere (a rear tyre starts behind 0), see the same road
    road = IsoRoad(class_spectrum("C"), seed=4, tracks="correlated")
    short, long_ = road.realize(0.0, 100.0), road.realize(-7.3, 2500.0)
    x = np.linspace(-0.0, 100.0, 1001)
    np.testing.assert_array_equal(short.elevation(x), long_.elevation(x))
    a, b = road.realize(0.0, 80.0, track_width=1.5), road.realize(-3.0, 400.0, track_width=1.5)
    np.testing.assert_array_equal(a.right.elevation(x[:801]), b.right.elevation(x[:801]))
    np.testing.assert_array_equal(a.left.elevation(x[:801]), short.elevation(x[:801]))
    # the period is 2^17 samples: a run longer than that gets a longer one, still a road
    # of the class
    period = 2**17 * 0.05
    longer = road.realize(0.0, 1.5 * period)
    assert np.std(longer.elevation_samples) == pytest.approx(road.spectrum.rms(), rel=0.05)


def test_simulations_of_different_lengths_drive_the_same_road():
    from ridelab import build_model, load_vehicle, parse_road, time_grid, wheel_inputs

    model = build_model(load_vehicle("rao-car"))
    road = parse_road("iso8608:class=C,seed=1")
    short = wheel_inputs(model, road, 20.0, time_grid(5.0, 1e-3))
    long_ = wheel_inputs(model, road, 20.0, time_grid(10.0, 1e-3))
    np.testing.assert_array_equal(short.elevation, long_.elevation[:, : short.time.size])
    # and what `ridelab road` writes: the profile at the front tyre's distance
    profile = road.realize(0.0, 100.0)
    np.testing.assert_allclose(
        short.elevation[0], profile.elevation(20.0 * short.time), rtol=0, atol=1e-15
    )
