"""A paper's printed numbers as a data file: what is printed, where, and what it is compared with.

A paper reproduction (``ridelab reproduce``) reads its paper's numbers from a TOML file
shipped in ``ridelab/report/data``: one ``[[rows]]`` table per printed number or
equation, with its value and unit, where the paper prints it, the ridelab quantity it is
compared with, the rule (``kind``) that compares them and the function that computes
the reason when they differ. The file is validated here (pydantic, as at every file
boundary of ridelab) into a frozen :class:`PaperTable`; any error is one
:class:`~ridelab.ParameterError` line naming the file, the field and what was expected.

What the names in a file may be (the quantities and their units, the expression checks,
the reason and note functions) is the reproduction's: it passes them as a
:class:`TableSpec`.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from types import MappingProxyType
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .._errors import ParameterError, did_you_mean

__all__ = [
    "KINDS",
    "PaperTable",
    "PrintedEigenvalue",
    "PrintedPair",
    "PrintedRow",
    "TableSpec",
    "load_paper_table",
    "parse_paper_table",
]

#: The comparison rules a row may name, and what each compares.
KINDS: dict[str, str] = {
    "number": "a printed value against a ridelab quantity, within a relative tolerance",
    "reading": "a value read off a figure: the tolerance is half a unit of its last digit",
    "vector_ratio": "the ratio x/theta of a printed vector (x, theta)",
    "expression": "a printed equation against Lagrange's method, symbolically",
    "invariant": "-sum 1/lambda of the printed eigenvalues against tr(K^-1 C)",
}

Mode = Literal["bounce", "pitch"]
#: A plain finite number: a string with a unit, a boolean or nan is refused, not converted.
Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]

#: What a missing or malformed field should hold, for messages.
EXPECTED: dict[str, str] = {
    "value": "the printed number, in the row's unit",
    "vector": "the printed vector [x, theta]",
    "tolerance": "a relative tolerance between 0 and 1",
    "unit": "the unit of the compared quantity",
    "compare": "the ridelab quantity or expression check compared with",
    "printed": "the text as printed",
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _Row(_Strict):
    id: str
    quantity: str
    where: str
    reason: str | None = None
    reason_text: str = ""
    note: str = ""
    note_from: str | None = None


class _Compared(_Row):
    printed: str
    unit: str
    compare: str
    digits: int = Field(5, ge=1, le=17)
    mode: Mode | None = None


class _NumberRow(_Compared):
    kind: Literal["number"]
    value: Number
    tolerance: Annotated[float, Field(strict=True, gt=0, lt=1)] | None = None


class _ReadingRow(_Compared):
    kind: Literal["reading"]
    value: Number


class _VectorRatioRow(_Compared):
    kind: Literal["vector_ratio"]
    vector: tuple[Number, Number]


class _ExpressionRow(_Row):
    kind: Literal["expression"]
    printed: str
    compare: str
    expression: str | None = None
    ridelab_text: str | None = None


class _InvariantRow(_Row):
    kind: Literal["invariant"]


class _Eigenvalue(_Strict):
    mode: Mode
    real: str
    imaginary: str


class _Pair(_Strict):
    name: str
    rows: tuple[str, str]


_ANY_ROW = Annotated[
    _NumberRow | _ReadingRow | _VectorRatioRow | _ExpressionRow | _InvariantRow,
    Field(discriminator="kind"),
]
_ROW_MODELS: dict[str, type[BaseModel]] = {
    "number": _NumberRow,
    "reading": _ReadingRow,
    "vector_ratio": _VectorRatioRow,
    "expression": _ExpressionRow,
    "invariant": _InvariantRow,
}


class _TableFile(_Strict):
    paper: str
    title: str
    citation: str
    tolerance: Annotated[float, Field(strict=True, gt=0, lt=1)]
    eigenvalues: tuple[_Eigenvalue, ...] = ()
    frequency_pairs: tuple[_Pair, ...] = ()
    rows: tuple[_ANY_ROW, ...]


@dataclass(frozen=True)
class PrintedRow:
    """One printed number or equation and how it is compared.

    Attributes
    ----------
    id
        Stable identifier, e.g. ``"eq9.wd1"``.
    kind
        The comparison rule, a key of :data:`KINDS`.
    quantity, where
        What it is and where the paper prints it.
    printed
        As printed (ASCII minus signs); empty for an ``"invariant"`` row.
    unit
        Unit of ``value`` and of the ridelab quantity [SI, or km/h as printed].
    value
        The printed number (``"number"``, ``"reading"``), else None.
    vector
        The printed vector ``(x, theta)`` (``"vector_ratio"``), else None.
    compare
        The ridelab quantity, or the expression check, it is compared with.
    expression
        The paper's equation in sympy syntax (``"expression"``), else None.
    ridelab_text
        ridelab's form of an equation as shown, or None when computed.
    tolerance
        Relative tolerance [-] of this row, or None for the table's.
    digits
        Significant digits of ridelab's value as shown.
    mode
        ``"bounce"`` or ``"pitch"`` for a row about one mode, else None.
    reason, reason_text
        The function that computes why the row differs, or a fixed text.
    note, note_from
        Shown when it agrees: a fixed text, or the function that computes it.
    """

    id: str
    kind: str
    quantity: str
    where: str
    printed: str = ""
    unit: str = ""
    value: float | None = None
    vector: tuple[Number, Number] | None = None
    compare: str | None = None
    expression: str | None = None
    ridelab_text: str | None = None
    tolerance: float | None = None
    digits: int = 5
    mode: str | None = None
    reason: str | None = None
    reason_text: str = ""
    note: str = ""
    note_from: str | None = None

    def number(self) -> float:
        """Return the printed value; a row without one (an equation, a vector) raises."""
        if self.value is None:
            raise ValueError(f"row {self.id!r} ({self.kind}) has no printed value")
        return self.value

    def components(self) -> tuple[float, float]:
        """Return the printed vector ``(x, theta)``; a row without one raises."""
        if self.vector is None:
            raise ValueError(f"row {self.id!r} ({self.kind}) has no printed vector")
        return self.vector

    def about(self) -> str:
        """Return the mode the row is about; a row about none raises."""
        if self.mode is None:
            raise ValueError(f"row {self.id!r} is about no mode")
        return self.mode


@dataclass(frozen=True)
class PrintedEigenvalue:
    """A printed complex eigenvalue of one mode: the rows of its real and imaginary parts."""

    mode: str
    real: str
    imaginary: str


@dataclass(frozen=True)
class PrintedPair:
    """A printed pair of natural frequencies [rad/s]: a name and the rows of its two values."""

    name: str
    rows: tuple[str, str]


@dataclass(frozen=True)
class PaperTable:
    """A paper's printed numbers, validated and frozen (module notes).

    Attributes
    ----------
    paper, title, citation
        The paper's id (e.g. ``"palli2022"``), the reproduction's title, the citation.
    tolerance
        Relative difference [-] within which a number agrees, unless its row says.
    eigenvalues
        The printed eigenvalues, one per mode.
    frequency_pairs
        The printed pairs of natural frequencies.
    rows
        Every printed number and equation, in the reproduction's order.
    """

    paper: str
    title: str
    citation: str
    tolerance: float
    eigenvalues: tuple[PrintedEigenvalue, ...]
    frequency_pairs: tuple[PrintedPair, ...]
    rows: tuple[PrintedRow, ...]

    def row(self, row_id: str) -> PrintedRow:
        """Return the row called ``row_id``."""
        for row in self.rows:
            if row.id == row_id:
                return row
        raise KeyError(row_id)

    def value(self, row_id: str) -> float:
        """Return the printed number of the row called ``row_id``."""
        return self.row(row_id).number()

    def eigenvalue(self, mode: str) -> complex:
        """Return the printed eigenvalue [1/s] of ``mode``, positive imaginary part."""
        found = next(e for e in self.eigenvalues if e.mode == mode)
        return complex(self.value(found.real), self.value(found.imaginary))

    def pair_name(self, pair: PrintedPair) -> str:
        """Return a pair's label with its values, e.g. ``"Sec. 3.1 (4.0299, 5.4298)"``."""
        first, second = (self.value(r) for r in pair.rows)
        return f"{pair.name} ({first}, {second})"


@dataclass(frozen=True)
class TableSpec:
    """The names a paper's table may use, which its reproduction defines.

    Attributes
    ----------
    quantities
        ``{ridelab quantity: its unit}`` that numeric rows compare with.
    checks
        The expression checks of ``"expression"`` rows.
    reasons, notes
        The functions that compute a row's reason or note.
    """

    quantities: Mapping[str, str]
    checks: frozenset[str]
    reasons: frozenset[str]
    notes: frozenset[str]

    def __post_init__(self) -> None:
        object.__setattr__(self, "quantities", MappingProxyType(dict(self.quantities)))


def load_paper_table(name: str, spec: TableSpec) -> PaperTable:
    """Read and validate the table ``ridelab/report/data/<name>.toml``.

    Parameters
    ----------
    name
        The paper's id, e.g. ``"palli2022"``.
    spec
        The names the table may use.

    Returns
    -------
    PaperTable

    Raises
    ------
    ParameterError
        One line naming the file, the field and what was expected.
    """
    source = f"{name}.toml"
    text = (resources.files("ridelab.report") / "data" / source).read_text(encoding="utf-8")
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(source, f"not valid TOML: {exc}") from None
    return parse_paper_table(document, spec, source)


def parse_paper_table(document: dict[str, Any], spec: TableSpec, source: str) -> PaperTable:
    """Validate a parsed table (module notes) and return it frozen.

    Parameters
    ----------
    document
        The parsed TOML document.
    spec
        The names the table may use.
    source
        The file's name, for messages.

    Returns
    -------
    PaperTable

    Raises
    ------
    ParameterError
        One line naming the file, the field and what was expected.

    Examples
    --------
    >>> spec = TableSpec({"road.speed": "km/h"}, frozenset(), frozenset(), frozenset())
    >>> row = {"id": "V", "kind": "number", "quantity": "speed", "where": "Sec. 3.2",
    ...        "printed": "50 km/hr", "value": 50, "unit": "km/hr", "compare": "road.speed"}
    >>> document = {"paper": "p", "title": "t", "citation": "c", "tolerance": 0.01,
    ...             "rows": [row]}
    >>> try:
    ...     parse_paper_table(document, spec, "p.toml")
    ... except ParameterError as exc:
    ...     print(exc)
    p.toml: rows[0].unit: 'km/hr' is not the unit of road.speed (row 'V'); expected 'km/h'
    """
    try:
        parsed = _TableFile.model_validate(document)
    except ValidationError as exc:
        errors = exc.errors()
        # an unknown key is most often a misspelt one that is also reported missing
        first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        raise _describe(first, document, source) from None
    rows = tuple(PrintedRow(**row.model_dump()) for row in parsed.rows)
    for index, row in enumerate(rows):
        _check_row(index, row, spec, source)
    table = PaperTable(
        paper=parsed.paper,
        title=parsed.title,
        citation=parsed.citation,
        tolerance=parsed.tolerance,
        eigenvalues=tuple(PrintedEigenvalue(**e.model_dump()) for e in parsed.eigenvalues),
        frequency_pairs=tuple(PrintedPair(**p.model_dump()) for p in parsed.frequency_pairs),
        rows=rows,
    )
    _check_references(table, source)
    return table


def _known(field: str, value: str | None, names: Any, what: str, row_id: str) -> None:
    if value is not None and value not in names:
        hint = did_you_mean(value, sorted(names))
        raise ParameterError(field, f"{value!r} in row {row_id!r} is not {what}{hint}")


def _check_row(index: int, row: PrintedRow, spec: TableSpec, source: str) -> None:
    field = f"{source}: rows[{index}]"
    if row.kind == "expression":
        _known(f"{field}.compare", row.compare, spec.checks, "an expression check", row.id)
    elif row.compare is not None:
        _known(f"{field}.compare", row.compare, spec.quantities, "a ridelab quantity", row.id)
        expected = spec.quantities[row.compare]
        if row.unit != expected:
            raise ParameterError(
                f"{field}.unit",
                f"{row.unit!r} is not the unit of {row.compare} (row {row.id!r}); "
                f"expected {expected!r}",
            )
    _known(f"{field}.reason", row.reason, spec.reasons, "a reason function", row.id)
    _known(f"{field}.note_from", row.note_from, spec.notes, "a note function", row.id)
    if row.reason is not None and row.reason_text:
        raise ParameterError(
            f"{field}.reason_text", f"row {row.id!r} gives both reason and reason_text"
        )
    if row.note_from is not None and row.note:
        raise ParameterError(f"{field}.note", f"row {row.id!r} gives both note and note_from")


def _check_references(table: PaperTable, source: str) -> None:
    ids = [row.id for row in table.rows]
    repeated = sorted({i for i in ids if ids.count(i) > 1})
    if repeated:
        raise ParameterError(f"{source}: rows", f"ids must be unique; repeated: {repeated}")
    valued = [row.id for row in table.rows if row.value is not None]
    references = [
        (f"eigenvalues[{i}].{part}", getattr(e, part))
        for i, e in enumerate(table.eigenvalues)
        for part in ("real", "imaginary")
    ]
    references += [
        (f"frequency_pairs[{i}].rows", row_id)
        for i, p in enumerate(table.frequency_pairs)
        for row_id in p.rows
    ]
    for field, row_id in references:
        if row_id not in valued:
            raise ParameterError(
                f"{source}: {field}",
                f"{row_id!r} is not the id of a row with a value{did_you_mean(row_id, valued)}",
            )


def _describe(error: Any, document: dict[str, Any], source: str) -> ParameterError:
    """Return one line for a pydantic error: the field, the value and what was expected."""
    loc = list(error["loc"])
    row_id = None
    if len(loc) >= 2 and loc[0] == "rows" and isinstance(loc[1], int):
        row = document["rows"][loc[1]]
        row_id = row.get("id") if isinstance(row, dict) else None
        if len(loc) >= 3 and loc[2] in _ROW_MODELS:
            del loc[2]  # the discriminator's tag: the row's kind
    where = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in loc).lstrip(".")
    field = f"{source}: {where}" if where else source
    in_row = f" in row {row_id!r}" if row_id is not None else ""
    kind = error["type"]
    key = next((str(p) for p in reversed(loc) if isinstance(p, str)), "")
    expected = f"; expected {EXPECTED[key]}" if key in EXPECTED else ""
    if kind == "missing":
        return ParameterError(field, f"missing{in_row}{expected}")
    if kind == "extra_forbidden":
        allowed = _allowed(loc, document)
        return ParameterError(field, f"unknown key{in_row}{did_you_mean(str(loc[-1]), allowed)}")
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        tag = error.get("ctx", {}).get("tag")
        problem = f"{tag!r} is not a kind{in_row}" if tag is not None else f"missing{in_row}"
        return ParameterError(f"{field}.kind", f"{problem}; expected one of {', '.join(KINDS)}")
    if key in EXPECTED:
        return ParameterError(field, f"{error['input']!r}{in_row}{expected}")
    return ParameterError(field, f"{error['input']!r}{in_row}: {error['msg']}")


def _allowed(loc: list[Any], document: dict[str, Any]) -> list[str]:
    if loc[0] == "rows" and len(loc) >= 3:
        kind = document["rows"][loc[1]].get("kind")
        model = _ROW_MODELS.get(kind, _NumberRow)
    elif loc[0] in ("eigenvalues", "frequency_pairs") and len(loc) >= 3:
        model = _Eigenvalue if loc[0] == "eigenvalues" else _Pair
    else:
        model = _TableFile
    return list(model.model_fields)
