"""Vehicle files (TOML) and the presets shipped with ridelab.

The file format is a public contract, documented in the README. Values may be
plain numbers (SI) or strings with units (``"18 kN/m"``). Validation is done
by pydantic models generated from the template specs; every error becomes one
:class:`~ridelab.VehicleFileError` line naming the field.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError, create_model

from .._errors import ModelError, ParameterError, VehicleFileError, did_you_mean
from .._units import KINDS, SI_SYMBOL
from ._file_base import _quantity, _Strict
from ._linear import LinearModel
from ._structure import Structure, lower
from ._templates import template_structure
from ._vehicle import TEMPLATES, Body, Coil, Corner, Vehicle, check_template

__all__ = [
    "DEFAULT_PRESET",
    "PUBLISHED_QUANTITIES",
    "Published",
    "PublishedValue",
    "list_presets",
    "load",
    "load_model",
    "load_structure",
    "load_vehicle",
    "parse_published",
    "parse_vehicle",
    "published_values",
    "read_vehicle_file",
]

#: The vehicle used when none is named.
DEFAULT_PRESET = "palli2022-innova"

#: Quantity kind of every key a vehicle file may hold.
KEY_KINDS: dict[str, str] = {
    "mass": "mass",
    "pitch_inertia": "inertia",
    "roll_inertia": "inertia",
    "pitch_radius_of_gyration": "length",
    "roll_radius_of_gyration": "length",
    "distance_to_cg": "length",
    "spring_rate": "stiffness",
    "damping": "damping",
    "unsprung_mass": "mass",
    "tire_rate": "stiffness",
    "tire_damping": "damping",
    "track_width": "length",
    "anti_roll_rate": "rotational_stiffness",
    "wire_diameter": "length",
    "mean_diameter": "length",
    "active_coils": "count",
    "shear_modulus": "modulus",
}


class _CoilFile(_Strict):
    wire_diameter: _quantity("length")
    mean_diameter: _quantity("length")
    active_coils: _quantity("count")
    shear_modulus: _quantity("modulus")


def _field(key: str, required: bool) -> tuple[Any, Any]:
    kind = _quantity(KEY_KINDS[key])
    return (kind, ...) if required else (kind | None, None)


@cache
def _file_model(template: str) -> type[BaseModel]:
    spec = TEMPLATES[template]
    body_fields: dict[str, Any] = {"mass": _field("mass", True)}
    for axis in ("pitch", "roll"):
        if f"{axis}_inertia" in spec.body:
            body_fields[f"{axis}_inertia"] = _field(f"{axis}_inertia", False)
            body_fields[f"{axis}_radius_of_gyration"] = _field(f"{axis}_radius_of_gyration", False)
    body = create_model(f"Body_{template}", __base__=_Strict, **body_fields)
    corner_fields: dict[str, Any] = {
        key: _field(key, key != "spring_rate") for key in spec.required
    }
    corner_fields.update({key: _field(key, False) for key in spec.optional})
    corner_fields["coil"] = (_CoilFile | None, None)
    corner = create_model(f"Corner_{template}", __base__=_Strict, **corner_fields)
    top: dict[str, Any] = {
        "model": (str, ...),
        "name": (str, ""),
        "description": (str, ""),
        "source": (str, ""),
        "body": (body, ...),
    }
    top.update({name: (corner, ...) for name in spec.corners})
    return create_model(f"File_{template}", __base__=_Strict, **top)


def _allowed_keys(template: str, loc: tuple[Any, ...]) -> list[str]:
    model: Any = _file_model(template)
    for part in loc:
        annotation = model.model_fields[part].annotation
        candidates = [annotation, *getattr(annotation, "__args__", ())]
        model = next(c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel))
    return list(model.model_fields)


def _templates_taking(key: str, depth: int) -> list[str]:
    """Return the templates whose files accept ``key`` at this depth (1: top, 2: a table)."""
    takers = []
    for name in TEMPLATES:
        model: Any = _file_model(name)
        if depth == 1:
            fields = model.model_fields
        else:
            fields = {
                k
                for part in model.model_fields.values()
                if isinstance(part.annotation, type) and issubclass(part.annotation, BaseModel)
                for k in part.annotation.model_fields
            }
        if key in fields:
            takers.append(name)
    return takers


def _expected(key: str) -> str:
    unit, word = KINDS[KEY_KINDS[key]]
    return f"{word} in {SI_SYMBOL[unit]}" if unit else word


def _describe_error(template: str, error: dict[str, Any]) -> str:
    loc = tuple(error["loc"])
    where = ".".join(str(part) for part in loc)
    kind = error["type"]
    key = str(loc[-1]) if loc else ""
    if kind == "missing":
        expected = f"; expected {_expected(key)}" if key in KEY_KINDS else ""
        if key in TEMPLATES[template].corners or key == "body":
            return f"[{where}]: missing table (required for a {template})"
        return f"{where}: missing (required for a {template}){expected}"
    if kind == "extra_forbidden":
        allowed = _allowed_keys(template, loc[:-1])
        takers = _templates_taking(key, len(loc))
        if takers:
            return f"{where}: not a parameter of a {template} ({', '.join(takers)} only)"
        hint = did_you_mean(key, allowed)
        if hint:
            return f"{where}: unknown key{hint}"
        return f"{where}: unknown key; expected one of {', '.join(allowed)}"
    if kind == "value_error":
        cause = error.get("ctx", {}).get("error")
        problem = cause.problem if isinstance(cause, ParameterError) else str(cause)
        return f"{where}: {problem}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"{where}: expected a table, got {type(error.get('input')).__name__}"
    if kind == "string_type":
        return f"{where}: expected a string, got {error.get('input')!r}"
    return f"{where}: {error['msg']}"


def _inertia(body: Any, axis: str) -> float | None:
    inertia = getattr(body, f"{axis}_inertia", None)
    radius = getattr(body, f"{axis}_radius_of_gyration", None)
    if inertia is not None and radius is not None:
        raise VehicleFileError(
            f"body: give either {axis}_inertia or {axis}_radius_of_gyration, not both"
        )
    if radius is not None:
        if radius <= 0:
            raise VehicleFileError(f"body.{axis}_radius_of_gyration: {radius:g} m must be positive")
        return body.mass * radius**2
    return inertia


#: Quantities a ``[published]`` table may compare, ``<group>.<mode label>.<field>``, and the
#: unit each value must be given in (exactly this text: ``rad/s`` and ``Hz`` are both
#: ``1/s`` to pint, so the unit is checked as written, not converted). ``shape.<coordinate>``
#: is a component of the undamped shape scaled so that its largest component is +1.
PUBLISHED_QUANTITIES: dict[str, dict[str, str]] = {
    "damped": {
        "real_part": "1/s",
        "damped_frequency": "rad/s",
        "natural_frequency": "rad/s",
        "natural_frequency_hz": "Hz",
        "damping_ratio": "",
    },
    "undamped": {
        "frequency": "rad/s",
        "frequency_hz": "Hz",
        "node": "m",
        "shape": "",
    },
}

#: Relative difference [-] within which a ridelab value agrees with a published one, unless
#: the ``[published]`` table gives its own ``tolerance``.
PUBLISHED_TOLERANCE = 0.005


@dataclass(frozen=True)
class PublishedValue:
    """One number a source prints for a vehicle, to compare ridelab's against.

    Attributes
    ----------
    quantity
        ``damped.<label>.<field>`` or ``undamped.<label>.<field>`` (see
        :data:`PUBLISHED_QUANTITIES`), e.g. ``"undamped.bounce.frequency"``.
    value
        The printed value, in ``unit``.
    unit
        The unit of ``quantity``: ``rad/s``, ``Hz``, ``1/s``, ``m`` or ``""``.
    where
        Where the source prints it, e.g. ``"Eq. 9"``.
    note
        Free text, e.g. how the value was converted.
    """

    quantity: str
    value: float
    unit: str
    where: str = ""
    note: str = ""

    @property
    def parts(self) -> tuple[str, str, str]:
        """``(group, mode label, field)``; ``field`` may be ``shape.<coordinate>``."""
        group, rest = self.quantity.split(".", 1)
        if ".shape." in rest:
            label, coordinate = rest.split(".shape.", 1)
            return group, label, f"shape.{coordinate}"
        label, field = rest.rsplit(".", 1)
        return group, label, field


@dataclass(frozen=True)
class Published:
    """The published values of a vehicle (a file's ``[published]`` table).

    Attributes
    ----------
    source
        The citation of the values (empty when the file has none).
    tolerance
        Relative difference [-] within which ridelab agrees with a value.
    values
        The values, in the file's order (empty when the file has none).
    """

    source: str = ""
    tolerance: float = PUBLISHED_TOLERANCE
    values: tuple[PublishedValue, ...] = ()


def _published_value(entry: Any, where: str) -> PublishedValue:
    if not isinstance(entry, dict):
        raise VehicleFileError(f"{where}: expected a table, got {type(entry).__name__}")
    allowed = ("quantity", "value", "unit", "where", "note")
    for key in entry:
        if key not in allowed:
            hint = did_you_mean(key, list(allowed)) or f"; expected one of {', '.join(allowed)}"
            raise VehicleFileError(f"{where}.{key}: unknown key{hint}")
    for key in ("quantity", "value", "unit"):
        if key not in entry:
            raise VehicleFileError(f"{where}.{key}: missing")
    for key in ("quantity", "unit", "where", "note"):
        if key in entry and not isinstance(entry[key], str):
            raise VehicleFileError(f"{where}.{key}: expected a string, got {entry[key]!r}")
    value = entry["value"]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise VehicleFileError(f"{where}.value: expected a finite number, got {value!r}")
    quantity = entry["quantity"]
    group, _, rest = quantity.partition(".")
    if group not in PUBLISHED_QUANTITIES or "." not in rest:
        raise VehicleFileError(
            f"{where}.quantity: {quantity!r}: expected damped.<mode>.<field> or "
            "undamped.<mode>.<field>"
        )
    fields = PUBLISHED_QUANTITIES[group]
    if ".shape." in rest:
        label, _, coordinate = rest.partition(".shape.")
        field = "shape"
        if group != "undamped" or not label or not coordinate:
            raise VehicleFileError(
                f"{where}.quantity: {quantity!r}: expected undamped.<mode>.shape.<coordinate>"
            )
    else:
        label, _, field = rest.rpartition(".")
        if field not in fields or not label:
            raise VehicleFileError(
                f"{where}.quantity: {quantity!r}: unknown field {field!r}"
                f"{did_you_mean(field, list(fields))}; expected one of {', '.join(fields)}"
            )
    unit = entry["unit"]
    if unit != fields[field]:
        expected = repr(fields[field]) if fields[field] else '"" (a ratio)'
        raise VehicleFileError(f"{where}.unit: {unit!r} for {quantity!r}: expected {expected}")
    return PublishedValue(
        quantity, float(value), unit, entry.get("where", ""), entry.get("note", "")
    )


def parse_published(table: Any) -> Published:
    """Validate a ``[published]`` table: ``source``, optional ``tolerance``, ``[[values]]``.

    Parameters
    ----------
    table
        The parsed TOML table.

    Returns
    -------
    Published

    Raises
    ------
    VehicleFileError
        With one line naming the first offending key.

    Examples
    --------
    >>> p = parse_published({"source": "Rao (2011)", "values": [
    ...     {"quantity": "undamped.bounce.frequency", "value": 5.8593, "unit": "rad/s"}]})
    >>> p.values[0].parts, p.tolerance
    (('undamped', 'bounce', 'frequency'), 0.005)
    """
    if not isinstance(table, dict):
        raise VehicleFileError(f"published: expected a table, got {type(table).__name__}")
    allowed = ("source", "tolerance", "values")
    for key in table:
        if key not in allowed:
            hint = did_you_mean(key, list(allowed)) or f"; expected one of {', '.join(allowed)}"
            raise VehicleFileError(f"published.{key}: unknown key{hint}")
    source = table.get("source")
    if not isinstance(source, str) or not source.strip():
        raise VehicleFileError("published.source: missing; cite where the values are printed")
    tolerance = table.get("tolerance", PUBLISHED_TOLERANCE)
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | float):
        raise VehicleFileError(f"published.tolerance: expected a number, got {tolerance!r}")
    if not 0 < tolerance < 1:
        raise VehicleFileError(f"published.tolerance: {tolerance:g} must be between 0 and 1")
    values = table.get("values")
    if not isinstance(values, list) or not values:
        raise VehicleFileError(
            "published.values: missing; give one [[published.values]] table per value"
        )
    return Published(
        source,
        float(tolerance),
        tuple(_published_value(v, f"published.values[{i}]") for i, v in enumerate(values)),
    )


def _without_published(data: dict[str, Any]) -> dict[str, Any]:
    """Return the document without its ``[published]`` table, which is checked on the way."""
    if "published" not in data:
        return data
    parse_published(data["published"])
    return {key: value for key, value in data.items() if key != "published"}


def parse_vehicle(data: dict[str, Any]) -> Vehicle:
    """Validate the contents of a vehicle file and return the :class:`Vehicle`.

    Parameters
    ----------
    data
        The parsed TOML document.

    Returns
    -------
    Vehicle
        The validated vehicle, in SI.

    Raises
    ------
    VehicleFileError
        With one line naming the first offending field.
    """
    data = _without_published(data)
    template = _template_of(data)
    parsed = _validated(template, data)
    spec = TEMPLATES[template]
    body = _body_of(parsed, template, spec.body)
    corners = {name: _corner_of(name, getattr(parsed, name)) for name in spec.corners}
    try:
        return Vehicle(
            template=template,
            body=body,
            name=parsed.name,
            source=parsed.source,
            **corners,
        )
    except ParameterError as exc:
        raise VehicleFileError(str(exc)) from None


def _template_of(data: dict[str, Any]) -> str:
    """Return the file's ``model``, checked to be the name of a template."""
    if "model" not in data:
        raise VehicleFileError(f"model: missing; expected one of {', '.join(TEMPLATES)}")
    template = data["model"]
    if not isinstance(template, str):
        raise VehicleFileError(
            f"model: expected a string, one of {', '.join(TEMPLATES)}; "
            f"got {type(template).__name__}"
        )
    try:
        check_template(template)
    except ParameterError as exc:
        raise VehicleFileError(str(exc)) from None
    return template


def _validated(template: str, data: dict[str, Any]) -> Any:
    """Return the document validated by the template's file model; errors in one line."""
    try:
        return _file_model(template).model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        # an unknown key is most often a misspelt one that is also reported missing
        first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        raise VehicleFileError(_describe_error(template, first)) from None


def _body_of(parsed: Any, template: str, fields: tuple[str, ...]) -> Body:
    """Return the body of a validated file, with the inertias its template's ``fields`` need."""
    try:
        body = Body(
            mass=parsed.body.mass,
            pitch_inertia=_inertia(parsed.body, "pitch") if "pitch_inertia" in fields else None,
            roll_inertia=_inertia(parsed.body, "roll") if "roll_inertia" in fields else None,
        )
    except ParameterError as exc:
        raise VehicleFileError(str(exc.within("body"))) from None
    if "pitch_inertia" in fields and body.pitch_inertia is None:
        raise VehicleFileError(
            f"body.pitch_inertia: missing (required for a {template}; or give "
            "pitch_radius_of_gyration)"
        )
    if "roll_inertia" in fields and body.roll_inertia is None:
        raise VehicleFileError(
            f"body.roll_inertia: missing (required for a {template}; or give "
            "roll_radius_of_gyration)"
        )
    return body


def _corner_of(name: str, table: Any) -> Corner:
    """Return the corner ``name`` of a validated file: a spring rate or a coil, not both."""
    values = table.model_dump(exclude={"coil"}, exclude_none=True)
    try:
        if table.coil is not None and table.spring_rate is not None:
            raise VehicleFileError(
                f"{name}: give either spring_rate or a [{name}.coil] table, not both"
            )
        if table.coil is not None:
            try:
                coil = Coil(**table.coil.model_dump())
            except ParameterError as exc:
                raise exc.within("coil") from None
            return Corner.from_coil(coil, **values)
        if table.spring_rate is None:
            raise VehicleFileError(
                f"{name}.spring_rate: missing (or give a [{name}.coil] table); "
                f"expected {_expected('spring_rate')}"
            )
        return Corner(**values)
    except ParameterError as exc:
        raise VehicleFileError(str(exc.within(name))) from None


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise VehicleFileError(f"{path}: not a UTF-8 text file") from None
    except OSError as exc:
        raise VehicleFileError(f"{path}: cannot read the file ({exc.strerror})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise VehicleFileError(f"{path}: malformed TOML: {exc}") from None


def _is_model_file(data: dict[str, Any]) -> bool:
    """Tell a user-defined model (``[bodies]``) from a vehicle file (``model = ...``)."""
    return "bodies" in data and "model" not in data


def read_vehicle_file(path: str | Path) -> Vehicle:
    """Read and validate a TOML vehicle file.

    Parameters
    ----------
    path
        Path of the ``.toml`` file.

    Returns
    -------
    Vehicle
        The validated vehicle, in SI.

    Raises
    ------
    VehicleFileError
        If the file cannot be read, is not valid TOML, or fails validation;
        the message starts with the file name.
    """
    path = Path(path)
    return _vehicle_only(_parse_file(path, _read_toml(path)), path)


def _parse_file(path: Path, data: dict[str, Any]) -> Vehicle | Structure:
    """Return a file's vehicle, or its user-defined model's parts; errors name the file."""
    # start-up time: building its pydantic models adds ~8 ms to every `import ridelab`
    from ._model_files import parse_structure

    try:
        if _is_model_file(data):
            return parse_structure(_without_published(data))
        return parse_vehicle(data)
    except VehicleFileError as exc:
        raise VehicleFileError(f"{path}: {exc}") from None


def _vehicle_only(loaded: Vehicle | Structure, path: Path | None) -> Vehicle:
    if isinstance(loaded, Structure):
        raise VehicleFileError(
            f"{path}: a user-defined model ([bodies]), not a vehicle of a template; "
            "this needs a vehicle file or a preset"
        )
    return loaded


def _load(
    name_or_path: str | Path | None,
) -> tuple[Vehicle | Structure, dict[str, Any], Path | None]:
    """Read a preset or a file once: its vehicle or model, its document and path (None: preset).

    Raises
    ------
    VehicleFileError
        For an unknown preset (the closest names are suggested) or a bad file.
    """
    text = DEFAULT_PRESET if name_or_path is None else str(name_or_path)
    presets = _preset_files()
    if text in presets:
        data = tomllib.loads(presets[text].read_text(encoding="utf-8"))
        return parse_vehicle(data), data, None
    path = _model_path(text)
    if path is None:
        hint = did_you_mean(text, list(presets), n=2, cutoff=0.4)
        raise VehicleFileError(
            f"vehicle {text!r}: no such file or preset{hint}; presets: {', '.join(sorted(presets))}"
        )
    data = _read_toml(path)
    return _parse_file(path, data), data, path


def load_structure(name_or_path: str | Path | None = None) -> Structure:
    """Load the parts of a model: a preset, a vehicle file or a user-defined model file.

    Parameters
    ----------
    name_or_path
        A preset name, a vehicle file or a model file (with ``[bodies]``, see
        ``docs/models.md``); the default preset if None.

    Returns
    -------
    Structure
        Bodies, points, road inputs and connections with their parameters.

    Raises
    ------
    VehicleFileError
        For an unknown preset or a bad file, in one line.

    Examples
    --------
    >>> [b.name for b in load_structure("ctms-bus").bodies]
    ['body', 'wheel']
    """
    loaded = _load(name_or_path)[0]
    return loaded if isinstance(loaded, Structure) else template_structure(loaded)


def load(name_or_path: str | Path | None = None) -> Vehicle | Structure:
    """Load a preset or vehicle file as its :class:`Vehicle`, a model file as its parts.

    The one loader: :func:`load_vehicle` and :func:`load_structure` are it with the type
    they return, and :func:`load_model` lowers what it loads. Either result takes
    ``with_parameters`` and builds with ``build_model``.

    Parameters
    ----------
    name_or_path
        A preset name, a vehicle file or a model file (with ``[bodies]``, see
        ``docs/models.md``); the default preset if None.

    Returns
    -------
    Vehicle or Structure

    Raises
    ------
    VehicleFileError
        For an unknown preset or a bad file, in one line.

    Examples
    --------
    >>> type(load("ctms-bus")).__name__, type(load("examples/seat-driver-half-car.toml")).__name__
    ('Vehicle', 'Structure')
    """
    return _load(name_or_path)[0]


#: The former name of :func:`load`.
load_vehicle_or_structure = load


def load_model(name_or_path: str | Path | None = None) -> LinearModel:
    """Load a preset, a vehicle file or a user-defined model file as its linear model.

    Parameters
    ----------
    name_or_path
        As for :func:`load_structure`.

    Returns
    -------
    LinearModel
        ``M q'' + C q' + K q = Kr r + Cr r'`` with its channels.

    Raises
    ------
    VehicleFileError
        For a bad file or model (a rigid-body mode among them), in one line.

    Examples
    --------
    >>> load_model("ctms-bus").coordinates
    ('body.bounce', 'wheel.hop')
    """
    return lowered(load_structure(name_or_path), name_or_path)


def lowered(structure: Structure, name_or_path: str | Path | None) -> LinearModel:
    """Return the linear model of a structure loaded from ``name_or_path``.

    Raises
    ------
    VehicleFileError
        For a model that cannot be lowered (a rigid-body mode), naming the file.
    """
    try:
        return lower(structure)
    except ModelError as exc:
        where = "" if _model_path(name_or_path) is None else f"{name_or_path}: "
        raise VehicleFileError(f"{where}{exc}") from None


def _model_path(name_or_path: str | Path | None) -> Path | None:
    """Return the file to read, or None for a preset (or the default)."""
    if name_or_path is None or str(name_or_path) in _preset_files():
        return None
    text = str(name_or_path)
    path = Path(text)
    if path.exists() or path.suffix == ".toml" or "/" in text:
        return path
    return None


def _preset_files() -> dict[str, Any]:
    folder = resources.files("ridelab") / "presets"
    return {
        entry.name.removesuffix(".toml"): entry
        for entry in folder.iterdir()
        if entry.name.endswith(".toml")
    }


def list_presets() -> dict[str, Vehicle]:
    """Return the presets shipped with ridelab, by name, sorted.

    Returns
    -------
    dict
        ``{name: Vehicle}``; each vehicle's ``source`` cites where its numbers come from.

    Examples
    --------
    >>> "rao-car" in list_presets()
    True
    """
    presets = {}
    for name, entry in sorted(_preset_files().items()):
        data = tomllib.loads(entry.read_text(encoding="utf-8"))
        presets[name] = parse_vehicle(data)
    return presets


def load_vehicle(name_or_path: str | Path | None = None) -> Vehicle:
    """Load a vehicle by preset name or file path (the default preset if None).

    Parameters
    ----------
    name_or_path
        A preset name such as ``"palli2022-innova"`` or the path of a TOML
        vehicle file.

    Returns
    -------
    Vehicle
        The validated vehicle, in SI.

    Raises
    ------
    VehicleFileError
        For an unknown preset (the closest names are suggested) or a bad file.

    Examples
    --------
    >>> load_vehicle().template
    'bounce-pitch'
    """
    loaded, _, path = _load(name_or_path)
    return _vehicle_only(loaded, path)


def published_values(name_or_path: str | Path | None = None) -> Published:
    """Return the published values a preset or file carries (its ``[published]`` table).

    Parameters
    ----------
    name_or_path
        A preset name, a vehicle file or a model file; the default preset if None.

    Returns
    -------
    Published
        Empty (no source, no values) when the file has no ``[published]`` table.

    Raises
    ------
    VehicleFileError
        For an unknown preset or a bad file or table, in one line.

    Examples
    --------
    >>> p = published_values("rao-car")
    >>> [(v.quantity, v.value) for v in p.values][:2]
    [('undamped.bounce.frequency', 5.8593), ('undamped.pitch.frequency', 9.4341)]
    """
    _, data, path = _load(name_or_path)  # the file itself must be valid
    where = "" if path is None else f"{path}: "
    if "published" not in data:
        return Published()
    try:
        return parse_published(data["published"])
    except VehicleFileError as exc:
        raise VehicleFileError(f"{where}{exc}") from None
