"""Measured modal data: eigenvalues, natural frequencies and damping ratios, FRF points.

Three kinds of datum, each a frozen, validated dataclass in SI (frequencies in Hz,
named ``frequency_hz``; eigenvalues in rad/s):

* :class:`Eigenvalue`: a complex eigenvalue ``lambda = -zeta wn + j wd`` [rad/s] of
  the damped system, one of each conjugate pair (the sign of the imaginary part is
  ignored), or a real (overdamped) one;
* :class:`Mode`: a natural frequency ``wn / 2 pi = |lambda| / 2 pi`` [Hz] with, optionally,
  its damping ratio ``zeta = -Re(lambda) / |lambda|``; or, with ``undamped=True``, a
  natural frequency of the undamped system ``K phi = w^2 M phi``;
* :class:`FrfPoint`: one value of a frequency response, output channel per unit road
  input (e.g. ``body.bounce`` per metre of ``front.road``), complex or magnitude only.

Each datum may carry a measurement standard deviation. :func:`read_modal_data` reads
them from a TOML or CSV file (the format is documented there and in
``docs/identify.md``).
"""

from __future__ import annotations

import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._errors import ParameterError, did_you_mean
from .._units import format_si, to_si

__all__ = ["Datum", "Eigenvalue", "FrfPoint", "Mode", "parse_modal_data", "read_modal_data"]


def _finite(value: Any, field: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(field, f"expected a number in {unit or 'SI'}, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(field, f"{format_si(value, unit)} must be finite")
    return value


def _positive(value: Any, field: str, unit: str) -> float:
    value = _finite(value, field, unit)
    if value <= 0:
        raise ParameterError(field, f"{format_si(value, unit)} must be positive")
    return value


def _optional_std(value: Any, field: str, unit: str) -> float | None:
    return None if value is None else _positive(value, field, unit)


@dataclass(frozen=True)
class Eigenvalue:
    """A measured eigenvalue of the damped system.

    Parameters
    ----------
    value
        ``lambda`` [rad/s], nonzero and finite. For a complex pair give either member:
        the data are compared with the model's eigenvalue of non-negative imaginary
        part. A complex eigenvalue gives two residuals (real and imaginary parts), a
        real one gives one.
    std
        Standard deviation of each of the real and imaginary parts [rad/s], > 0;
        optional.
    label
        A name for reports, e.g. ``"bounce"``.

    Examples
    --------
    >>> Eigenvalue(-1.4145 - 3.516j).value
    (-1.4145+3.516j)
    """

    value: complex
    std: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        if isinstance(self.value, bool) or not isinstance(self.value, int | float | complex):
            raise ParameterError("value", f"expected a complex number in rad/s, got {self.value!r}")
        value = complex(self.value)
        real = _finite(value.real, "real", "rad/s")
        imag = _finite(value.imag, "imag", "rad/s")
        if real == 0 and imag == 0:
            raise ParameterError("value", "0 rad/s must be nonzero (it sets the residual's scale)")
        # one member of each conjugate pair: the upper half-plane one, as in ModalAnalysis
        object.__setattr__(self, "value", complex(real, abs(imag)))
        object.__setattr__(self, "std", _optional_std(self.std, "std", "rad/s"))

    @property
    def is_complex(self) -> bool:
        """True for an oscillatory mode (nonzero imaginary part)."""
        return self.value.imag != 0


@dataclass(frozen=True)
class Mode:
    """A measured natural frequency and, optionally, damping ratio.

    Parameters
    ----------
    frequency_hz
        Natural frequency [Hz], > 0: ``|lambda| / 2 pi`` of a damped mode, or, with
        ``undamped=True``, an undamped natural frequency (``K phi = w^2 M phi``).
    damping_ratio
        ``zeta = -Re(lambda) / |lambda|`` [-], 0 <= zeta <= 1; optional, not with
        ``undamped``.
    undamped
        Compare with the undamped natural frequencies instead of the damped modes.
    frequency_std_hz
        Standard deviation of the frequency [Hz], > 0; optional.
    damping_ratio_std
        Standard deviation of the damping ratio [-], > 0; optional.
    label
        A name for reports.

    Examples
    --------
    >>> Mode(1.2, damping_ratio=0.25).damping_ratio
    0.25
    """

    frequency_hz: float
    damping_ratio: float | None = None
    undamped: bool = False
    frequency_std_hz: float | None = None
    damping_ratio_std: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "frequency_hz", _positive(self.frequency_hz, "frequency_hz", "Hz"))
        if not isinstance(self.undamped, bool):
            raise ParameterError("undamped", f"expected true or false, got {self.undamped!r}")
        if self.damping_ratio is not None:
            if self.undamped:
                raise ParameterError(
                    "damping_ratio", "an undamped natural frequency has no damping ratio"
                )
            zeta = _finite(self.damping_ratio, "damping_ratio", "")
            if not 0 <= zeta <= 1:
                raise ParameterError(
                    "damping_ratio", f"{zeta:g} must be between 0 and 1 (an underdamped mode)"
                )
            object.__setattr__(self, "damping_ratio", zeta)
        elif self.damping_ratio_std is not None:
            raise ParameterError("damping_ratio_std", "given without a damping_ratio")
        object.__setattr__(
            self,
            "frequency_std_hz",
            _optional_std(self.frequency_std_hz, "frequency_std_hz", "Hz"),
        )
        object.__setattr__(
            self,
            "damping_ratio_std",
            _optional_std(self.damping_ratio_std, "damping_ratio_std", ""),
        )


@dataclass(frozen=True)
class FrfPoint:
    """One measured frequency-response value: an output channel per unit road input.

    Parameters
    ----------
    output
        A channel of the model, e.g. ``"body.bounce"`` or ``"body.bounce_acceleration"``.
    input
        A road input of the model, e.g. ``"front.road"`` (``"front"`` is read as
        ``"front.road"``).
    frequency_hz
        Frequency [Hz], > 0.
    value
        The complex response [output unit per m of road]; or give ``magnitude``.
    magnitude
        ``|H|`` [output unit per m], > 0, when the phase was not measured.
    std
        Standard deviation of ``|H|``, or of each part of the complex value; optional.
    label
        A name for reports.

    Examples
    --------
    >>> FrfPoint("body.bounce", "front", 1.0, magnitude=1.5).input
    'front.road'
    """

    output: str
    input: str
    frequency_hz: float
    value: complex | None = None
    magnitude: float | None = None
    std: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        for name in ("output", "input"):
            text = getattr(self, name)
            if not isinstance(text, str) or not text.strip():
                raise ParameterError(name, f"expected a label, got {text!r}")
        if "." not in self.input:
            object.__setattr__(self, "input", f"{self.input.strip()}.road")
        object.__setattr__(self, "frequency_hz", _positive(self.frequency_hz, "frequency_hz", "Hz"))
        if (self.value is None) == (self.magnitude is None):
            raise ParameterError("value", "give either a complex value or a magnitude")
        if self.value is not None:
            if isinstance(self.value, bool) or not isinstance(self.value, int | float | complex):
                raise ParameterError("value", f"expected a complex number, got {self.value!r}")
            value = complex(
                _finite(complex(self.value).real, "real", ""),
                _finite(complex(self.value).imag, "imag", ""),
            )
            if value == 0:
                raise ParameterError("value", "0 must be nonzero (it sets the residual's scale)")
            object.__setattr__(self, "value", value)
        else:
            object.__setattr__(self, "magnitude", _positive(self.magnitude, "magnitude", ""))
        object.__setattr__(self, "std", _optional_std(self.std, "std", ""))


Datum = Eigenvalue | Mode | FrfPoint

#: Keys of each table kind of a data file: (key, required).
_TABLE_KEYS: dict[str, dict[str, bool]] = {
    "eigenvalue": {"real": True, "imag": True, "std": False, "label": False},
    "mode": {
        "frequency": True,
        "damping_ratio": False,
        "undamped": False,
        "frequency_std": False,
        "damping_ratio_std": False,
        "label": False,
    },
    "frf": {
        "output": True,
        "input": True,
        "frequency": True,
        "real": False,
        "imag": False,
        "magnitude": False,
        "std": False,
        "label": False,
    },
}


def _number(value: Any, field: str, what: str) -> float:
    """Read a plain number; eigenvalue parts and FRF values take no unit strings."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            raise ParameterError(
                field, f"expected a plain number {what}, got the string {value!r}"
            ) from None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(field, f"expected a plain number {what}, got {value!r}")
    return float(value)


def _flag(value: Any, field: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.strip().lower() in ("true", "false", "1", "0", ""):
        return value.strip().lower() in ("true", "1")
    raise ParameterError(field, f"expected true or false, got {value!r}")


def _datum(kind: str, entry: dict[str, Any], where: str) -> Datum:
    keys = _TABLE_KEYS[kind]
    for key in entry:
        if key not in keys:
            hint = did_you_mean(key, list(keys)) or f"; expected one of {', '.join(keys)}"
            raise ParameterError(f"{where}.{key}", f"unknown key{hint}")
    for key, required in keys.items():
        if required and entry.get(key) is None:
            raise ParameterError(f"{where}.{key}", f"missing (required in a [[{kind}]] entry)")
    label = str(entry.get("label") or "")
    try:
        if kind == "eigenvalue":
            real = _number(entry["real"], "real", "in rad/s")
            imag = _number(entry["imag"], "imag", "in rad/s")
            std = entry.get("std")
            return Eigenvalue(
                complex(real, imag),
                std=None if std is None else _number(std, "std", "in rad/s"),
                label=label,
            )
        if kind == "mode":
            zeta = entry.get("damping_ratio")
            zeta_std = entry.get("damping_ratio_std")
            f_std = entry.get("frequency_std")
            return Mode(
                to_si(entry["frequency"], "frequency", "frequency"),
                damping_ratio=None if zeta is None else _number(zeta, "damping_ratio", "[-]"),
                undamped=_flag(entry.get("undamped", False), "undamped"),
                frequency_std_hz=None
                if f_std is None
                else to_si(f_std, "frequency", "frequency_std"),
                damping_ratio_std=None
                if zeta_std is None
                else _number(zeta_std, "damping_ratio_std", "[-]"),
                label=label,
            )
        parts = [entry.get("real"), entry.get("imag")]
        magnitude = entry.get("magnitude")
        if magnitude is not None and any(p is not None for p in parts):
            raise ParameterError("magnitude", "give either real and imag or a magnitude, not both")
        if magnitude is None and any(p is None for p in parts):
            raise ParameterError("real", "give real and imag (a complex value) or a magnitude")
        std = entry.get("std")
        value = (
            None
            if magnitude is not None
            else complex(_number(parts[0], "real", ""), _number(parts[1], "imag", ""))
        )
        return FrfPoint(
            str(entry["output"]).strip(),
            str(entry["input"]).strip(),
            to_si(entry["frequency"], "frequency", "frequency"),
            value=value,
            magnitude=None if magnitude is None else _number(magnitude, "magnitude", ""),
            std=None if std is None else _number(std, "std", ""),
            label=label,
        )
    except ParameterError as exc:
        raise exc.within(where) from None


def parse_modal_data(document: dict[str, Any]) -> tuple[Datum, ...]:
    """Validate the contents of a TOML data file and return its data.

    Parameters
    ----------
    document
        The parsed TOML: arrays of tables ``[[eigenvalue]]``, ``[[mode]]`` and
        ``[[frf]]`` (see :func:`read_modal_data`).

    Returns
    -------
    tuple
        :class:`Eigenvalue`, :class:`Mode` and :class:`FrfPoint` objects, in the
        order eigenvalues, modes, FRF points (each in file order).

    Raises
    ------
    ParameterError
        Naming the first offending entry, numbered from 1 within its kind, e.g.
        ``eigenvalue[2].imag``.

    Examples
    --------
    >>> parse_modal_data({"mode": [{"frequency": "1.2 Hz", "damping_ratio": 0.3}]})
    (Mode(frequency_hz=1.2, damping_ratio=0.3, undamped=False, frequency_std_hz=None, \
damping_ratio_std=None, label=''),)
    """
    for key in document:
        if key not in _TABLE_KEYS:
            hint = did_you_mean(key, list(_TABLE_KEYS)) or (
                f"; expected [[{']], [['.join(_TABLE_KEYS)}]]"
            )
            raise ParameterError(key, f"unknown table{hint}")
    data: list[Datum] = []
    for kind in _TABLE_KEYS:
        entries = document.get(kind, [])
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise ParameterError(kind, f"expected an array of tables, [[{kind}]]")
        data += [_datum(kind, entry, f"{kind}[{i}]") for i, entry in enumerate(entries, start=1)]
    if not data:
        raise ParameterError("data", "empty; expected [[eigenvalue]], [[mode]] or [[frf]] entries")
    return tuple(data)


def _read_csv(text: str) -> dict[str, Any]:
    rows = list(csv.DictReader(text.splitlines()))
    columns = set(rows[0]) if rows else set(next(csv.reader(text.splitlines()), []))
    columns = {c.strip() for c in columns if c is not None}
    if "output" in columns:
        kind = "frf"
    elif "frequency" in columns:
        kind = "mode"
    elif {"real", "imag"} <= columns:
        kind = "eigenvalue"
    else:
        raise ParameterError(
            "columns",
            f"{', '.join(sorted(columns)) or 'none'}: expected real,imag (eigenvalues), "
            "frequency[,damping_ratio] (modes) or output,input,frequency,... (FRF points)",
        )
    entries = []
    for row in rows:
        if None in row:
            raise ParameterError("row", "has more cells than the header has columns")
        entry = {k.strip(): v.strip() for k, v in row.items() if v is not None and v.strip()}
        entries.append(entry)
    return {kind: entries}


def read_modal_data(path: str | Path) -> tuple[Datum, ...]:
    """Read measured modal data from a TOML or CSV file.

    TOML: arrays of tables, in any mix::

        [[eigenvalue]]        # one of each conjugate pair, plain numbers in rad/s
        real = -1.4145
        imag = 3.516
        std = 0.02            # optional, of each part [rad/s]

        [[mode]]
        frequency = "0.62 Hz" # |lambda| / 2 pi; a plain number is Hz
        damping_ratio = 0.27  # optional
        # undamped = true     # an undamped natural frequency instead (no damping ratio)
        # frequency_std = "0.01 Hz", damping_ratio_std = 0.02

        [[frf]]
        output = "body.bounce"
        input = "front.road"
        frequency = "1.5 Hz"
        real = 0.61           # the complex value, output unit per m; or magnitude = ...
        imag = -1.02

    Every entry may have a ``label``. CSV: one kind per file, told by the header:
    ``real,imag[,std]`` (eigenvalues), ``frequency[,damping_ratio,undamped,...]``
    (modes), ``output,input,frequency,real,imag|magnitude[,std]`` (FRF points); an
    empty cell is an omitted value.

    Eigenvalue parts and FRF values are plain numbers, never unit strings: for an
    eigenvalue ``"3 Hz"`` could mean 3 or 6 pi rad/s.

    Parameters
    ----------
    path
        A ``.toml`` or ``.csv`` file.

    Returns
    -------
    tuple
        The data, as :func:`parse_modal_data` returns them.

    Raises
    ------
    ParameterError
        If the file cannot be read or an entry is invalid; the message starts with
        the file name.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or "not a UTF-8 text file"
        raise ParameterError(str(path), f"cannot read the data file ({reason})") from None
    try:
        if path.suffix.lower() == ".csv":
            document = _read_csv(text)
        elif path.suffix.lower() == ".toml":
            try:
                document = tomllib.loads(text)
            except tomllib.TOMLDecodeError as exc:
                raise ParameterError("", f"malformed TOML: {exc}") from None
        else:
            raise ParameterError("", f"expected a .toml or .csv file, got {path.suffix!r}")
        return parse_modal_data(document)
    except ParameterError as exc:
        raise ParameterError(str(path), str(exc)) from None
