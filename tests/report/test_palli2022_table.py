"""The Palli et al. (2022) reproduction's data file, its comparison rules and its reasons.

The reasons are tried on constructed cases whose numbers follow in closed form here: the
coupling bound sqrt((1 + kappa) / (1 - kappa)), the inverse-sum identity
-sum 1/lambda = tr(K^-1 C), the J/m a mode shape needs, the peak of a free response's
spectrum and the wavelengths that give a 180° rear lag.
"""

from __future__ import annotations

import copy
import dataclasses
import tomllib
from importlib import resources
from types import MappingProxyType, SimpleNamespace

import numpy as np
import pytest
import sympy as sp

from ridelab import ParameterError, RidelabError
from ridelab.report._palli2022 import (
    QUANTITIES,
    RULES,
    TABLE_SPEC,
    Evidence,
    _half_unit,
    free_spectrum_peak,
    half_wavelength_lag_reason,
    initial_state_reason,
    inverse_sum_reason,
    mode_ratio_reason,
    natural_frequency_reason,
    palli2022_table,
    printed_inverse_sum,
    printed_pairs,
)
from ridelab.report._paper_table import KINDS, parse_paper_table

SOURCE = "palli2022.toml"


def _document() -> dict:
    text = (resources.files("ridelab.report") / "data" / SOURCE).read_text(encoding="utf-8")
    return tomllib.loads(text)


def _error(document: dict) -> str:
    with pytest.raises(ParameterError) as info:
        parse_paper_table(document, TABLE_SPEC, SOURCE)
    message = str(info.value)
    assert "\n" not in message
    assert isinstance(info.value, RidelabError)
    assert message.startswith(f"{SOURCE}: ")
    return message


# --- the data file ------------------------------------------------------------------------


def test_the_data_file_ships_in_the_package_loads_and_validates():
    assert (resources.files("ridelab.report") / "data" / SOURCE).is_file()
    table = palli2022_table()
    assert table.paper == "palli2022"
    assert 0 < table.tolerance < 1
    ids = [row.id for row in table.rows]
    assert len(ids) == len(set(ids))
    for row in table.rows:
        assert row.kind in KINDS
        assert row.reason is None or row.reason_text == ""
        if row.kind in ("number", "reading", "vector_ratio"):
            assert row.unit == QUANTITIES[row.compare], row.id
    # the numbers as printed, transcribed here from the seed text (pp. 311-312)
    assert table.value("eq9.wd1") == 3.516
    assert table.value("eq10.sigma2") == -6.7998
    assert table.value("eq11.wn1") == 4.2099
    assert table.row("s32.ic1").vector == (1.0, -2.0963)
    assert table.eigenvalue("bounce") == complex(-1.4145, 3.516)
    names = [table.pair_name(p) for p in table.frequency_pairs]
    assert names == ["Sec. 3.1 (4.0299, 5.4298)", "Eqs. 11-12 (4.2099, 5.4298)"]


def test_the_loaded_table_is_frozen():
    table = palli2022_table()
    with pytest.raises(dataclasses.FrozenInstanceError):
        table.rows[0].value = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        table.tolerance = 0.5  # type: ignore[misc]
    assert isinstance(table.rows, tuple)
    with pytest.raises(TypeError):
        TABLE_SPEC.quantities["road.speed"] = "m/s"  # type: ignore[index]


def test_the_printed_matrices_are_in_sympys_own_form():
    # so that the row shows them as the file has them
    symbols = {name: sp.Symbol(name) for name in "m J k1 k2 c1 c2 l1 l2".split()}
    for row in palli2022_table().rows:
        if str(row.compare).startswith("matrix."):
            parsed = sp.Matrix(sp.parse_expr(row.printed, local_dict=symbols))
            assert str(parsed.tolist()) == row.printed, row.id


def test_a_missing_value_is_one_line_naming_the_field():
    document = _document()
    del document["rows"][0]["value"]
    message = _error(document)
    assert message == (
        f"{SOURCE}: rows[0].value: missing in row 't2.k1'; expected the printed number, "
        "in the row's unit"
    )


def test_an_unknown_key_suggests_the_closest():
    document = _document()
    document["rows"][3]["valeu"] = document["rows"][3].pop("value")
    message = _error(document)
    assert "rows[3].valeu: unknown key in row 't2.k2'" in message
    assert "did you mean 'value'?" in message


def test_a_bad_unit_names_the_expected_one():
    document = _document()
    document["rows"][0]["unit"] = "kN/m"
    assert _error(document) == (
        f"{SOURCE}: rows[0].unit: 'kN/m' is not the unit of front.spring_rate (row 't2.k1'); "
        "expected 'N/m'"
    )


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (lambda d: d["rows"][0].update(value="13498.7 N/m"), "rows[0].value: '13498.7 N/m'"),
        (lambda d: d["rows"][0].update(value=float("inf")), "rows[0].value: inf in row"),
        (lambda d: d["rows"][0].update(value=True), "rows[0].value: True in row"),
        (lambda d: d["rows"][0].update(kind="numbers"), "rows[0].kind: 'numbers' is not a kind"),
        (lambda d: d["rows"][0].pop("kind"), "rows[0].kind: missing in row 't2.k1'; expected one"),
        (lambda d: d["rows"][30].update(vector=[1.0]), "expected the printed vector [x, theta]"),
        (lambda d: d["rows"][0].update(compare="front.spring"), "did you mean 'front.spring_rate'"),
        (lambda d: d["rows"][16].update(reason="inverse_summ"), "did you mean 'inverse_sum'"),
        (lambda d: d["rows"][16].update(note_from="period"), "gives both note and note_from"),
        (lambda d: d["rows"][1].update(id="t2.k1"), "ids must be unique; repeated: ['t2.k1']"),
        (lambda d: d["frequency_pairs"][0].update(rows=["s31.wn1", "s31.wn3"]), "'s31.wn3'"),
        (lambda d: d.update(tolerance=1.5), "tolerance: 1.5"),
        (lambda d: d["eigenvalues"][0].update(mode="roll"), "eigenvalues[0].mode: 'roll'"),
    ],
)
def test_malformed_files_are_one_clear_line(change, expected):
    document = copy.deepcopy(_document())
    change(document)
    assert expected in _error(document)


# --- the rules ----------------------------------------------------------------------------


def _row(row_id: str, value: float, compare: str, mode: str | None = None, **extra) -> dict:
    row = {
        "id": row_id,
        "kind": "number",
        "quantity": row_id,
        "where": "here",
        "printed": f"{value} rad/s",
        "value": value,
        "unit": QUANTITIES[compare],
        "compare": compare,
    }
    if mode is not None:
        row["mode"] = mode
    return row | extra


def _table(rows: list[dict], **parts):
    document = {"paper": "test", "title": "t", "citation": "c", "tolerance": 0.01}
    return parse_paper_table(document | {"rows": rows} | parts, TABLE_SPEC, "test.toml")


def _evidence(table, K=None, C=None, **fields) -> Evidence:
    """Evidence of a constructed case: only what its rules and reasons read."""
    K = np.eye(2) if K is None else np.asarray(K, dtype=float)
    values = {
        "table": table,
        "data": None,
        "params": MappingProxyType({}),
        "K": K,
        "C": np.eye(2) if C is None else np.asarray(C, dtype=float),
        "damped": MappingProxyType({}),
        "undamped": MappingProxyType({}),
        "free_peaks": MappingProxyType({}),
        "ours": MappingProxyType({}),
        "pairs": MappingProxyType(printed_pairs(table, K)),
        "invariant": None,
        "equations": None,
        "searches": MappingProxyType({}),
    }
    return Evidence(**(values | fields))


def test_a_reading_agrees_within_half_a_unit_of_its_last_digit():
    compare = "free.bounce.psd_peak"
    table = _table(
        [
            _row("read", 4.2, compare, kind="reading", note="ok"),
            _row("number", 4.2, compare, reason_text="off"),
        ]
    )
    # 4.245 is 1.07 % off: beyond the table's 1 %, within 0.05 / 4.2 = 1.19 %
    ev = _evidence(table, ours=MappingProxyType({compare: 4.245}))
    read, number = (RULES[row.kind](row, ev) for row in table.rows)
    assert read.relative_difference == pytest.approx(0.045 / 4.2, rel=1e-12)
    assert (read.status, read.reason) == ("agrees", "ok")
    assert (number.status, number.reason) == ("differs", "off")
    ev = _evidence(table, ours=MappingProxyType({compare: 4.2 + 0.051}))
    assert RULES["reading"](table.rows[0], ev).status == "differs"


def test_half_a_unit_of_the_last_printed_digit():
    assert _half_unit("3.516 rad/sec") == 0.5e-3
    assert _half_unit("-1.4145 rad/sec") == 0.5e-4
    assert _half_unit("4.2 rad/s") == 0.05
    assert _half_unit("50 km/hr") == 0.5


def test_a_vector_ratio_is_compared_as_x_over_theta():
    compare = "undamped.bounce.node"
    row = _row("ic", 0.0, compare, mode="bounce", kind="vector_ratio", vector=[1.0, -4.0])
    del row["value"]
    table = _table([row])
    ev = _evidence(table, ours=MappingProxyType({compare: -0.25}))
    result = RULES["vector_ratio"](table.rows[0], ev)
    assert result.published == -0.25
    assert result.published_text == "0.0 rad/s (x/θ = -0.25)"
    assert result.status == "agrees"


# --- the reasons on constructed cases -----------------------------------------------------


def _eigenvalue_rows(bounce: complex, pitch: complex) -> tuple[list[dict], list[dict]]:
    rows, eigenvalues = [], []
    for n, (mode, lam) in enumerate((("bounce", bounce), ("pitch", pitch)), start=1):
        rows += [
            _row(f"sigma{n}", lam.real, f"damped.{mode}.real_part", mode),
            _row(f"wd{n}", lam.imag, f"damped.{mode}.damped_frequency", mode),
        ]
        eigenvalues.append({"mode": mode, "real": f"sigma{n}", "imaginary": f"wd{n}"})
    return rows, eigenvalues


def test_the_natural_frequency_reason_quotes_the_coupling_bound():
    K = np.array([[2.0, 1.0], [1.0, 2.0]])  # kappa = 1/2: w2/w1 >= sqrt(3) for any m, J
    bounce, pitch = complex(-0.3, 0.95), complex(-0.5, 1.2)
    rows, eigenvalues = _eigenvalue_rows(bounce, pitch)
    rows += [
        _row("wn1", 0.9, "damped.bounce.natural_frequency", "bounce"),
        _row("wn2", 1.5, "damped.pitch.natural_frequency", "pitch"),
    ]
    table = _table(
        rows, eigenvalues=eigenvalues, frequency_pairs=[{"name": "P", "rows": ["wn1", "wn2"]}]
    )
    undamped = {
        "bounce": SimpleNamespace(frequency_rad_s=0.8),
        "pitch": SimpleNamespace(frequency_rad_s=2.1),
    }
    ev = _evidence(table, K, undamped=MappingProxyType(undamped))
    first = natural_frequency_reason(table.row("wn1"), ev)
    assert f"|λ| = √(0.3² + 0.95²) = {np.hypot(0.3, 0.95):.4f} rad/s, not 0.9" in first
    assert "0.9 is below its own damped frequency ωd1 = 0.95 rad/s" in first
    assert f"ratio {1.5 / 0.9:.4f} is below the coupling bound" in first
    assert f"= {np.sqrt(3.0):.4f} (κ = 0.5000" in first
    assert first.endswith("ridelab's undamped frequency: 0.8000 rad/s.")
    second = natural_frequency_reason(table.row("wn2"), ev)
    assert f"√(0.5² + 1.2²) = {1.3:.4f} rad/s" in second
    assert "below its own damped frequency" not in second  # 1.5 > 1.2


def test_the_inverse_sum_reason_is_the_mass_free_identity():
    K, C = np.diag([4.0, 9.0]), np.diag([0.4, 0.6])
    rows, eigenvalues = _eigenvalue_rows(complex(-1.0, 2.0), complex(-0.3, 3.0))
    rows.append(
        {"id": "inv", "kind": "invariant", "quantity": "q", "where": "w", "reason": "inverse_sum"}
    )
    table = _table(rows, eigenvalues=eigenvalues)
    ev = _evidence(table, K, C, invariant=printed_inverse_sum(table, K, C))
    # a pair -s +- jw contributes 2 s / (s^2 + w^2) to -sum 1/lambda
    printed = 2 * 1.0 / 5.0 + 2 * 0.3 / 9.09
    trace = 0.4 / 4.0 + 0.6 / 9.0
    reason = inverse_sum_reason(table.row("inv"), ev)
    assert f"tr(K⁻¹C) = {trace:.5f} s" in reason
    assert f"give {printed:.5f} s" in reason
    row = RULES["invariant"](table.row("inv"), ev)
    assert row.status == "differs"
    assert row.published_text == f"{printed:.5f} s (from -1.0 ± 2.0j, -0.3 ± 3.0j)"
    assert row.ridelab_text == f"{trace:.5f} s"


def test_printed_eigenvalues_of_a_model_agree_with_its_inverse_sum():
    # M = I: s^2 + 0.4 s + 4 and s^2 + 0.6 s + 9, printed to 3 and 4 digits
    K, C = np.diag([4.0, 9.0]), np.diag([0.4, 0.6])
    rows, eigenvalues = _eigenvalue_rows(complex(-0.2, 1.990), complex(-0.3, 2.985))
    table = _table(rows, eigenvalues=eigenvalues)
    check = printed_inverse_sum(table, K, C)
    assert check.model == pytest.approx(0.4 / 4.0 + 0.6 / 9.0, rel=1e-12)
    assert check.consistent


def test_the_mode_ratio_reason_gives_the_inertia_ratio_each_shape_needs():
    K = np.array([[3.0, 1.0], [1.0, 2.0]])
    rows = [
        _row("s31.ratio1", -0.5, "undamped.bounce.node", "bounce", reason="mode_ratio"),
        _row("s31.ratio2", 1.0, "undamped.pitch.node", "pitch", reason="mode_ratio"),
    ]
    table = _table(rows)
    undamped = {"bounce": SimpleNamespace(node=-2.0), "pitch": SimpleNamespace(node=0.5)}
    params = {"body.mass": 2.0, "body.pitch_inertia": 3.0}
    ev = _evidence(table, K, params=MappingProxyType(params), undamped=MappingProxyType(undamped))

    def needs(r: float) -> float:  # J/m = r (k12 r + k22) / (k11 r + k12)
        return r * (1.0 * r + 2.0) / (3.0 * r + 1.0)

    reason = mode_ratio_reason(table.row("s31.ratio1"), ev)
    assert f"-0.5 needs {needs(-0.5):.4f} m², 1.0 needs {needs(1.0):.4f} m²" in reason
    assert needs(-0.5) == 1.5 and needs(1.0) == 0.75
    assert f"r1 r2 = -J/m needs {0.5:.4f} m²" in reason
    assert "the preset's J/m = 1.5000 m²" in reason


def test_the_initial_state_reason_says_when_no_vehicle_has_the_shape():
    K = np.array([[3.0, 1.0], [1.0, 2.0]])
    rows = [_row("s31.ratio1", -2.0, "undamped.bounce.node", "bounce")]
    for row_id, vector in (("neg", [1.0, -5.0]), ("pos", [1.0, 1.0])):
        row = _row(row_id, 0.0, "undamped.bounce.node", "bounce", kind="vector_ratio")
        del row["value"]
        rows.append(row | {"vector": vector, "reason": "initial_state"})
    table = _table(rows)
    undamped = {"bounce": SimpleNamespace(node=-2.5)}
    ev = _evidence(table, K, undamped=MappingProxyType(undamped))
    # x/theta = -0.2 needs J/m = -0.2 (-0.2 + 2) / (-0.6 + 1) = -0.9 < 0
    negative = initial_state_reason(table.row("neg"), ev)
    assert f"would need J/m = {-0.9:.4f} m² < 0, which no vehicle has" in negative
    assert "eigenvector (A, B) = (-2.0, 1)" in negative
    positive = initial_state_reason(table.row("pos"), ev)
    assert f"would need J/m = {0.75:.4f} m² (ridelab" in positive


@pytest.mark.parametrize("eigenvalue", [complex(-1.4145, 3.516), complex(-6.7998, 7.366)])
def test_the_free_spectrum_peak_is_the_closed_form(eigenvalue):
    # d/du of (u + a) / ((b - u)^2 + a u) = 0 with u = w^2, a = 4 sigma^2, b = wn^2 gives
    # u = sqrt(b (b + 2 a)) - a
    a, b = 4 * eigenvalue.real**2, abs(eigenvalue) ** 2
    closed = np.sqrt(np.sqrt(b * (b + 2 * a)) - a)
    spacing = 4 * abs(eigenvalue) / 400000
    assert free_spectrum_peak(eigenvalue) == pytest.approx(closed, abs=spacing)
    # sqrt(b^2 + 2 a b) < a + b: always below |lambda|, whatever the damping
    assert free_spectrum_peak(eigenvalue) < abs(eigenvalue)


def test_the_half_wavelength_reason_lists_the_wavelengths_of_a_180_degree_lag():
    rows = [
        _row("s32.lambda", 4.0, "road.wavelength"),
        _row("Y2", 3.14, "road.rear_lag", reason="half_wavelength_lag"),
    ]
    table = _table(rows)
    params = {"front.distance_to_cg": 1.0, "rear.distance_to_cg": 1.5}
    ours = {"road.rear_lag": 2 * np.pi * 2.5 / 4.0}
    ev = _evidence(table, params=MappingProxyType(params), ours=MappingProxyType(ours))
    reason = half_wavelength_lag_reason(table.row("Y2"), ev)
    # an odd number of half wavelengths in the wheelbase 2.5 m: 2 * 2.5 / (2 n + 1)
    assert f"= {5.0:.3g}, {5.0 / 3:.4g}, {1.0:.4g} m ..., not 4 m" in reason
    assert f"the exact lag is {2 * np.pi * 2.5 / 4.0:.4f} rad" in reason


def test_the_stiffness_reason_quotes_the_unstable_root_of_the_printed_k(reproduction):
    # det(M s^2 + C s + K) with Eq. 8's K as printed and Table 2's numbers, expanded here
    k1, k2, c, l1, l2 = 13498.7, 25793.7, 3000.0, 2.0, 2.75
    M = np.asarray(reproduction.report.model.M)
    m, J = M[0, 0], M[1, 1]
    K = np.array([[k1 + k2, k2 * l2 - k1 * l1], [k2 * l2 - k1 * l1, l1**2 * k1 - l2**2 * k2]])
    C = c * np.array([[2.0, l2 - l1], [l2 - l1, l1**2 + l2**2]])
    first = np.polymul([m, C[0, 0], K[0, 0]], [J, C[1, 1], K[1, 1]])
    coupling = np.polymul([C[0, 1], K[0, 1]], [C[0, 1], K[0, 1]])
    roots = np.roots(np.polysub(first, coupling))
    growth = max(r.real for r in roots if abs(r.imag) < 1e-9)
    assert growth > 0
    reason = reproduction.row("eq8.K").reason
    assert f"with the preset's m, J: {growth:.4g} 1/s" in reason
    assert f"det K = {np.linalg.det(K):.4g} < 0" in reason


def test_a_spectral_peak_is_placed_against_wd_and_wn_as_it_lies():
    # the paper's bounce pair -1.4145 +- 3.516j: |lambda| = 3.790, its free spectrum peaks
    # between wd and |lambda|; the pitch pair's (zeta = 0.68) below both
    from ridelab.report._palli2022 import _placed, free_spectrum_peak

    bounce = complex(-1.4145, 3.516)
    peak = free_spectrum_peak(bounce)
    assert bounce.imag < peak < abs(bounce)
    assert _placed(peak, bounce.imag, abs(bounce)).startswith("between")
    pitch = complex(-6.7998, 7.366)
    assert _placed(free_spectrum_peak(pitch), pitch.imag, abs(pitch)).startswith("below")
    assert _placed(20.0, 7.366, abs(pitch)).startswith("above")
