"""``ridelab identify``: vehicle parameters from measured modal data.

A thin layer over :func:`ridelab.design._identify.identify`: it reads the vehicle,
the ``--unknown`` specs (bounds with units) and the data file, and prints the
estimates with their standard errors, the fit quality and the residuals. A fit
that leaves the data unexplained prints "no fit" and exits with code 1; input
errors are :class:`~ridelab.RidelabError` (one line, exit code 2, from ``main``).
The design package (SciPy's optimisers) is imported inside the command, for start-up
time.
"""

from __future__ import annotations

import json
import sys
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.table import Table

from .._errors import ParameterError
from .._units import SI_SYMBOL, to_si_in
from ..models._files import load_vehicle
from ..models._vehicle import FIELD_UNITS, Vehicle, field_of, unit_of

if TYPE_CHECKING:
    from ..design._identify import Identification

__all__ = ["identify_command", "parse_unknown"]


def parse_unknown(
    text: str, vehicle: Vehicle | None = None
) -> tuple[str, tuple[float, ...] | None]:
    """Read ``NAME``, ``NAME:LOW:HIGH`` or ``NAME:LOW:HIGH:INITIAL``.

    Values are plain numbers (SI) or quantities with units, e.g.
    ``"body.mass:1 t:4 t"`` or ``"front.spring_rate:10kN/m:40kN/m"``.

    Parameters
    ----------
    text
        The spec.
    parameters
        The vehicle's parameter names, to check ``NAME`` against (closest suggested).

    Returns
    -------
    tuple
        The name and its bounds in SI (None without bounds: the default range).

    Raises
    ------
    ParameterError
        For a malformed spec, a name that is not a vehicle parameter field or a value
        of the wrong unit.

    Examples
    --------
    >>> parse_unknown("front.spring_rate:10 kN/m:40 kN/m")
    ('front.spring_rate', (10000.0, 40000.0))
    """
    parts = [part.strip() for part in text.split(":")]
    name = parts[0]
    if len(parts) not in (1, 3, 4) or not name:
        raise ParameterError(
            "unknown", f"{text!r}: expected NAME, NAME:LOW:HIGH or NAME:LOW:HIGH:INITIAL"
        )
    if len(parts) == 1:
        return name, None
    if vehicle is not None:
        try:
            unit = vehicle.parameter_unit(name)
        except ParameterError as exc:
            raise ParameterError("unknown", f"{name!r}: {exc.problem}") from None
    elif field_of(name) in FIELD_UNITS:
        unit = unit_of(name)
    else:
        raise ParameterError("unknown", f"{name!r} is not a vehicle parameter")
    what = ("lower bound", "upper bound", "initial value")
    values = tuple(
        to_si_in(part, unit, f"{name} {label}")
        for part, label in zip(parts[1:], what, strict=False)
    )
    return name, values


def _g(value: float | None, digits: int = 5) -> str:
    return "—" if value is None else f"{value:.{digits}g}"


def identify_command(
    vehicle: Annotated[
        str | None,
        typer.Argument(
            help="A vehicle file (.toml) or a preset name; the default preset if omitted.",
            show_default=False,
        ),
    ] = None,
    unknown: Annotated[
        list[str] | None,
        typer.Option(
            "--unknown",
            help="A parameter to identify, NAME[:LOW:HIGH[:INITIAL]], e.g. "
            "'body.mass:1000kg:4000kg' (repeatable; no bounds: a factor 10 either side).",
            show_default=False,
        ),
    ] = None,
    data: Annotated[
        str,
        typer.Option("--data", help="Measured data, TOML or CSV (see docs/identify.md)."),
    ] = "",
    tolerance: Annotated[
        float,
        typer.Option("--tolerance", help="RMS relative residual above which it is 'no fit'."),
    ] = 0.05,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """Identify vehicle parameters from measured eigenvalues, modes or FRF points."""
    from ..design._identify import identify
    from ..design._measured import read_modal_data

    if not unknown:
        raise ParameterError("unknown", "missing; give --unknown NAME[:LOW:HIGH], e.g. body.mass")
    if not data:
        raise ParameterError("data", "missing; give --data FILE (.toml or .csv)")
    car = load_vehicle(vehicle)
    unknowns = dict(parse_unknown(text, car) for text in unknown)
    if len({car.resolve(name)[0] for name in unknowns}) < len(unknown):
        raise ParameterError("unknown", "a parameter is named twice")
    result = identify(car, unknowns, read_modal_data(data), tolerance=tolerance)
    if as_json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2) + "\n")
        if not result.success:
            raise typer.Exit(1)
        return

    _print_identification(car, result)
    if not result.success:
        raise typer.Exit(1)


def _print_identification(car: Vehicle, result: Identification) -> None:
    """Print the estimates, the correlation, the residuals and the fit quality."""
    console = Console(highlight=False, soft_wrap=True)
    title = car.name or car.template
    console.print(f"{title} ({car.template}): {result.message}")
    console.print(_estimates_table(result))
    if len(result.names) > 1:
        corr = Table(title="Correlation", title_justify="left")
        corr.add_column("")
        for name in result.names:
            corr.add_column(name)
        for name, row in zip(result.names, result.correlation, strict=True):
            corr.add_row(name, *(f"{v:+.3f}" if v == v else "—" for v in row))
        console.print(corr)
    residuals = Table(title="Residuals", title_justify="left")
    for column in ("datum", "quantity", "measured", "model", "unit", "relative"):
        residuals.add_column(column, overflow="fold")
    for r in result.residuals:
        residuals.add_row(
            r.datum + (f" ({r.label})" if r.label else ""),
            r.quantity,
            _g(r.measured, 6),
            _g(r.model, 6),
            r.unit,
            f"{r.relative:+.3%}",
        )
    console.print(residuals)
    chi = (
        f", reduced chi-square {result.reduced_chi_square:.3g}"
        if result.reduced_chi_square is not None
        else ""
    )
    console.print(
        f"RMS relative residual {result.rms_relative:.3%} (tolerance {result.tolerance:.3%}), "
        f"residual norm {result.residual_norm:.4g}, {result.n_residuals} residuals, "
        f"{len(result.names)} unknowns, {result.dof} degrees of freedom{chi}"
    )


def _estimates_table(result: Identification) -> Table:
    """Return the table of estimates with their standard errors and bounds."""
    table = Table(title="Estimates", title_justify="left")
    for column in ("parameter", "estimate", "± std. error", "unit", "rel. error", "bounds"):
        table.add_column(column, overflow="fold")
    for name in result.names:
        value, error = result.estimates[name], result.standard_errors[name]
        unit = SI_SYMBOL.get(unit_of(name), unit_of(name))
        low, high = result.bounds[name]
        relative = f"{error / value:.2%}" if error == error and error != float("inf") else "—"
        table.add_row(
            name + (" (at bound)" if name in result.at_bounds else ""),
            _g(value, 6),
            _g(error, 3) if error == error else "—",
            unit,
            relative,
            f"{_g(low)} to {_g(high)}",
        )
    return table
