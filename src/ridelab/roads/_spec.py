"""Road specifications as text: ``KIND:key=value,...`` (the command line's ``--road``).

Values take units (``sine:amplitude=10mm,wavelength=5m``); plain numbers are SI.

========  =====================================================================
kind      keys (optional ones in brackets)
========  =====================================================================
sine      amplitude, wavelength, [phase]
bump      height, length, position, [shape = cosine | half-sine]
pothole   depth, length, position, [shape]
step      height, position
ramp      height, length, position
iso8608   class (A-H) or gd0 [m^3] with [waviness = 2]; [seed = 0],
          [tracks = identical | independent | correlated], [n_min], [n_max], [dx]
csv       path (columns distance, elevation [m]; or elevation_left, elevation_right)
========  =====================================================================
"""

from __future__ import annotations

from typing import Any

from .._errors import ParameterError, did_you_mean
from .._units import KINDS, to_si
from ..standards.iso_8608 import N_MAX, N_MIN, RoughnessSpectrum, class_spectrum
from ._profiles import Bump, Pothole, Ramp, Sine, Step, read_profile_csv
from ._random import DEFAULT_DX, IsoRoad

__all__ = ["ROAD_KINDS", "parse_road"]

#: Keys of each kind: name -> (quantity kind, required). Kind "text" and "int" are not quantities.
ROAD_KINDS: dict[str, dict[str, tuple[str, bool]]] = {
    "sine": {
        "amplitude": ("length", True),
        "wavelength": ("length", True),
        "phase": ("angle", False),
    },
    "bump": {
        "height": ("length", True),
        "length": ("length", True),
        "position": ("length", True),
        "shape": ("text", False),
    },
    "pothole": {
        "depth": ("length", True),
        "length": ("length", True),
        "position": ("length", True),
        "shape": ("text", False),
    },
    "step": {"height": ("length", True), "position": ("length", True)},
    "ramp": {"height": ("length", True), "length": ("length", True), "position": ("length", True)},
    "iso8608": {
        "class": ("text", False),
        "gd0": ("road_psd", False),
        "waviness": ("count", False),
        "seed": ("int", False),
        "tracks": ("text", False),
        "n_min": ("spatial_frequency", False),
        "n_max": ("spatial_frequency", False),
        "dx": ("length", False),
    },
    "csv": {"path": ("text", True)},
}


def _suggest(word: str, choices: list[str]) -> str:
    return did_you_mean(word, choices, cutoff=0.5)


def parse_road(text: str) -> Any:
    """Return the road a ``KIND:key=value,...`` specification describes.

    Parameters
    ----------
    text
        E.g. ``"sine:amplitude=10mm,wavelength=5m"`` or ``"iso8608:class=C,seed=1"``.

    Returns
    -------
    Sine, Bump, Pothole, Step, Ramp, IsoRoad or Profile

    Raises
    ------
    ParameterError
        For an unknown kind or key (with the closest name suggested), a missing
        key, or a bad value; the field is named ``<kind>.<key>``.

    Examples
    --------
    >>> parse_road("sine:amplitude=10mm,wavelength=5m")
    Sine(amplitude=0.01, wavelength=5.0, phase=0.0)
    """
    kind, _, rest = str(text).strip().partition(":")
    kind = kind.strip().lower()
    if kind not in ROAD_KINDS:
        raise ParameterError(
            "road",
            f"{kind!r} is not a road kind{_suggest(kind, list(ROAD_KINDS))}; "
            f"expected one of {', '.join(ROAD_KINDS)}",
        )
    keys = ROAD_KINDS[kind]
    raw: dict[str, str] = {}
    for item in filter(None, (part.strip() for part in rest.split(","))):
        key, equals, value = item.partition("=")
        key = key.strip().lower()
        if not equals or not value.strip():
            raise ParameterError(f"{kind}.{key}", "expected key=value")
        if key not in keys:
            raise ParameterError(
                f"{kind}.{key}",
                f"unknown key{_suggest(key, list(keys))}; expected one of {', '.join(keys)}",
            )
        if key in raw:
            raise ParameterError(f"{kind}.{key}", "given twice")
        raw[key] = value.strip()
    for key, (_, required) in keys.items():
        if required and key not in raw:
            quantity = keys[key][0]
            expected = f"; expected {KINDS[quantity][1]}" if quantity in KINDS else ""
            raise ParameterError(f"{kind}.{key}", f"missing{expected}")
    values: dict[str, Any] = {}
    for key, value in raw.items():
        quantity = keys[key][0]
        if quantity == "text":
            values[key] = value
        elif quantity == "int":
            try:
                values[key] = int(value)
            except ValueError:
                raise ParameterError(
                    f"{kind}.{key}", f"{value!r}: expected a whole number"
                ) from None
        else:
            values[key] = to_si(value, quantity, f"{kind}.{key}")
    try:
        return _build(kind, values)
    except ParameterError as exc:
        if exc.field == kind or exc.field.startswith(f"{kind}."):
            raise
        raise exc.within(kind) from None


def _build(kind: str, v: dict[str, Any]) -> Any:
    if kind == "sine":
        return Sine(v["amplitude"], v["wavelength"], v.get("phase", 0.0))
    if kind == "bump":
        return Bump(v["height"], v["length"], v["position"], v.get("shape", "cosine"))
    if kind == "pothole":
        return Pothole(v["depth"], v["length"], v["position"], v.get("shape", "cosine"))
    if kind == "step":
        return Step(v["height"], v["position"])
    if kind == "ramp":
        return Ramp(v["height"], v["length"], v["position"])
    if kind == "csv":
        return read_profile_csv(v["path"])
    if ("class" in v) == ("gd0" in v):
        raise ParameterError("iso8608", "give either class=A..H or gd0=..., not both or neither")
    if "class" in v:
        if "waviness" in v:
            raise ParameterError("iso8608.waviness", "the classes fix w = 2; give gd0 to change it")
        base = class_spectrum(v["class"])
    else:
        base = RoughnessSpectrum(gd0=v["gd0"], waviness=v.get("waviness", 2.0))
    spectrum = RoughnessSpectrum(
        gd0=base.gd0,
        waviness=base.waviness,
        n_min=v.get("n_min", N_MIN),
        n_max=v.get("n_max", N_MAX),
    )
    return IsoRoad(
        spectrum,
        seed=v.get("seed", 0),
        tracks=v.get("tracks", "identical"),
        dx=v.get("dx", DEFAULT_DX),
    )
