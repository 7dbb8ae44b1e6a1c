"""The Palli et al. (2022) reproduction: every printed number has a row, every difference a
computed reason."""

from __future__ import annotations

import re

import numpy as np
import pytest

from ridelab import ParameterError, build_model, load_vehicle, modal_analysis
from ridelab.report import published_values, reproduce

# Every number printed in Secs. 3.1-3.2 of the seed text (Palli et al. 2022, pp. 311-312),
# as (value, what), transcribed here independently of ridelab.report._palli2022.
SECTION_3_NUMBERS = [
    (3.516, "omega_d1, Eq. 9"),
    (7.366, "omega_d2, Eq. 9"),
    (-1.4145, "-zeta1 omega_n1, Eq. 10"),
    (-6.7998, "-zeta2 omega_n2, Eq. 10"),
    (4.0299, "omega_n1 after Eq. 10"),
    (5.4298, "omega_n2 after Eq. 10 and Eq. 12"),
    (0.270, "zeta1"),
    (0.3263, "zeta2"),
    (-2.0963, "A1/B1"),
    (0.5963, "A2/B2"),
    (4.2099, "omega_n1, Eq. 11"),
    (4.2, "Fig. 4 peak [rad/s]"),
    (5.4, "Fig. 5 peak [rad/s]"),
    (0.010, "road amplitude 10 mm"),
    (5.0, "wavelength 5 m"),
    (50.0, "speed 50 km/h"),
    (0.36, "period T"),
    (17.453, "omega"),
    (3.14, "rear phase in Y2"),
    (0.004, "bounce amplitude, nearly 4 mm"),
    (1.6e-3, "pitch amplitude"),
]
# printed vectors and expressions: (text in the row, what)
SECTION_3_TEXTS = [
    ("[1, -2.0963]", "initial state, integrator 3"),
    ("[1, 1]", "initial state, integrator 1"),
    ("(l1/l2)·2·3.14 = 17.453", "the phase formula"),
    ("Y2 = 0.01 sin(17.453t - 3.14)", "the rear input"),
]
EQUATIONS = ["eq2.U", "eq3.Q", "eq6", "eq7.K22", "eq8.M", "eq8.C", "eq8.K", "eq8.Kr", "eq8.Cr"]


def test_every_number_of_sections_3_1_and_3_2_has_a_row(reproduction):
    for value, what in SECTION_3_NUMBERS:
        rows = [r for r in reproduction.rows if r.published is not None]
        assert any(np.isclose(r.published, value, rtol=1e-9) for r in rows), what
    for text, what in SECTION_3_TEXTS:
        assert any(text in r.published_text for r in reproduction.rows), what
    ids = {r.id for r in reproduction.rows}
    assert set(EQUATIONS) <= ids
    assert len(ids) == len(reproduction.rows)  # ids are unique


def test_every_differing_row_has_a_computed_reason(reproduction):
    differs = [r for r in reproduction.rows if r.status == "differs"]
    assert len(differs) >= 15
    for row in differs:
        assert row.reason.strip(), row.id
        # a computed reason quotes numbers or expressions derived for it
        assert re.search(r"\d", row.reason), row.id
    for row in reproduction.rows:
        assert row.status in ("agrees", "differs")
        if row.status == "agrees" and row.relative_difference is not None:
            assert abs(row.relative_difference) <= 0.1, row.id  # the widest tolerance


def test_statuses_follow_from_the_numbers(reproduction):
    row = reproduction.row
    # the inputs agree; Eq. 6 and 7 agree with Lagrange, Eq. 8's K and C do not
    for name in ("t2.k1", "t2.k2", "t2.c1", "t2.l2", "s32.A", "s32.omega", "eq6", "eq7.K22"):
        assert row(name).status == "agrees", name
    for name in (
        "eq8.K",
        "eq8.C",
        "eq2.U",
        "eq3.Q",
        "s31.wn1",
        "s31.wn2",
        "s31.zeta1",
        "s31.ratio1",
        "eq9-10.invariant",
        "s32.phi",
        "s32.Y2",
    ):
        assert row(name).status == "differs", name
    for name in ("eq8.M", "eq8.Kr", "eq8.Cr"):
        assert row(name).status == "agrees"


def test_reasons_quote_independently_computed_numbers(reproduction):
    row = reproduction.row
    k1, k2, l1, l2, c = 13498.7, 25793.7, 2.0, 2.75, 3000.0
    k11, k12, k22 = k1 + k2, k2 * l2 - k1 * l1, k1 * l1**2 + k2 * l2**2
    kappa = k12 / np.sqrt(k11 * k22)
    bound = np.sqrt((1 + kappa) / (1 - kappa))
    assert f"{bound:.4f}" in row("s31.wn1").reason
    assert f"{5.4298 / 4.0299:.4f}" in row("s31.wn1").reason
    assert "7.366" in row("s31.wn2").reason  # wd2 > wn2
    assert f"{abs(complex(-1.4145, 3.516)):.4f}" in row("s31.wn1").reason
    assert f"{1.4145 / abs(complex(-1.4145, 3.516)):.4f}" in row("s31.zeta1").reason
    assert f"{l1**2 * k1 - l2**2 * k2:.6g}" in row("eq8.K").reason
    # tr(K^-1 C) for any mass matrix
    K = np.array([[k11, k12], [k12, k22]])
    C = c * np.array([[2, l2 - l1], [l2 - l1, l1**2 + l2**2]])
    assert f"{np.trace(np.linalg.solve(K, C)):.5f}" in row("eq9-10.invariant").reason
    # the exact rear lag: 2 pi (l1 + l2) / lambda
    assert f"{2 * np.pi * (l1 + l2) / 5.0:.4f}" in row("s32.phi").reason


def test_ridelab_values_are_the_analyses(reproduction):
    modes = modal_analysis(build_model(load_vehicle("palli2022-innova")))
    bounce, pitch = modes.modes
    row = reproduction.row
    assert row("eq9.wd1").ridelab == pytest.approx(bounce.damped_frequency_rad_s, rel=1e-12)
    assert row("eq10.sigma2").ridelab == pytest.approx(pitch.eigenvalue.real, rel=1e-12)
    assert row("s31.zeta2").ridelab == pytest.approx(pitch.damping_ratio, rel=1e-12)
    assert row("s31.ratio1").ridelab == pytest.approx(modes.undamped[0].node, rel=1e-12)
    assert row("s32.omega").ridelab == pytest.approx(2 * np.pi * (50 / 3.6) / 5, rel=1e-12)


def test_the_presets_published_values_are_the_reproductions(reproduction):
    published = published_values("palli2022-innova")
    assert published.source.startswith("Palli et al. (2022)")
    printed = [r.published for r in reproduction.rows if r.published is not None]
    for value in published.values:
        assert any(np.isclose(value.value, p, rtol=1e-12) for p in printed), value.quantity


def test_identification_is_shown(reproduction):
    fit = reproduction.identification
    assert fit.success
    assert fit.estimates["body.mass"] == pytest.approx(
        load_vehicle("palli2022-innova").body.mass, rel=1e-4
    )


def test_unknown_paper_is_one_clear_error():
    with pytest.raises(ParameterError, match="known: palli2022"):
        reproduce("palli2021")
