"""Units at the boundary."""

from __future__ import annotations

import pytest

from ridelab import ParameterError
from ridelab._units import format_si, to_si


@pytest.mark.parametrize(
    ("value", "kind", "expected"),
    [
        ("13.5 kN/m", "stiffness", 13500.0),
        ("810 kg*m^2", "inertia", 810.0),
        ("3 kN*s/m", "damping", 3000.0),
        ("50 km/h", "speed", 50 / 3.6),
        ("10 mm", "length", 0.01),
        ("79.3 GPa", "modulus", 79.3e9),
        ("1500", "mass", 1500.0),
        (1500, "mass", 1500.0),
        (6.5, "count", 6.5),
        ("1 lbf/in", "stiffness", 4.4482216152605 / 0.0254),
        # ISO 8608 writes spatial frequency in cycles/m: a cycle is a count, not 2 pi rad
        ("0.011 cycles/m", "spatial_frequency", 0.011),
        ("2.83 cycle / m", "spatial_frequency", 2.83),
        ("0.1cycles/m", "spatial_frequency", 0.1),
        ("0.5 1/m", "spatial_frequency", 0.5),
        ("3 cycles/s", "frequency", 3.0),
    ],
)
def test_conversions(value, kind, expected):
    assert to_si(value, kind, "x") == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("18 kg", "x.k: '18 kg' has the wrong unit: expected a stiffness in N/m"),
        (True, "x.k: expected a stiffness in N/m, got the boolean true"),
        (None, "x.k: expected a stiffness in N/m, got a NoneType"),
        ({"a": 1}, "x.k: expected a stiffness in N/m, got a table"),
        ("inf N/m", "x.k: inf N/m must be finite"),
        ("10 mm +", "x.k: cannot read '10 mm +' as a stiffness in N/m"),
    ],
)
def test_errors_name_the_field_and_expectation(value, message):
    with pytest.raises(ParameterError) as info:
        to_si(value, "stiffness", "x.k")
    assert str(info.value).startswith(message)


def test_format_si():
    assert format_si(-2000.0, "N/m") == "-2000 N/m"
    assert format_si(810.0, "kg*m^2") == "810 kg·m²"


def test_a_cycle_without_a_length_is_not_a_spatial_frequency():
    with pytest.raises(ParameterError) as info:
        to_si("3 cycles", "spatial_frequency", "n_min")
    assert str(info.value) == (
        "n_min: '3 cycles' has the wrong unit: expected a spatial frequency in cycles/m"
    )
