"""``ridelab sweep``, ``optimize``, ``contour`` and ``carpet``: design sweeps and trade-offs.

Thin layers over :func:`ridelab.design._sweep.run_sweep`,
:func:`ridelab.design._optimize.optimize` and the figures of
:mod:`ridelab.design._pareto`. Input errors (a bad spec, a results folder
that exists, an unreachable scheduler) are :class:`~ridelab.RidelabError`: one line,
exit code 2, from ``main``, and nothing written. An interrupted sweep (Ctrl-C) keeps the
chunks it wrote, says how to resume, and exits with code 130. The design package
(Dask, SciPy's optimisers) and matplotlib are imported inside the command that needs
them, for start-up time.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from .._errors import ParameterError
from .._io import write_table
from .._units import SI_SYMBOL
from ..models._vehicle import unit_of

__all__ = ["carpet_command", "contour_command", "optimize_command", "sweep_command"]

SpecArgument = Annotated[
    str, typer.Argument(help="The sweep spec (.toml; see docs/sweeps.md).", show_default=False)
]


def sweep_command(
    spec: SpecArgument,
    out: Annotated[
        str,
        typer.Option(
            "--out",
            help="Results folder, a Parquet dataset (e.g. results.parquet).",
            show_default=False,
        ),
    ] = "",
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="A running Dask scheduler, tcp://HOST:PORT (default: a local cluster); "
            "'synchronous' evaluates in this process.",
            show_default=False,
        ),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            help="Worker processes of the local cluster (default: one per CPU).",
            show_default=False,
        ),
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue the sweep in --out, skipping its chunks.")
    ] = False,
    front: Annotated[
        str | None,
        typer.Option(
            "--front",
            help="Also write the Pareto front of the spec's objectives (.csv or .parquet).",
            show_default=False,
        ),
    ] = None,
    progress: Annotated[
        bool, typer.Option("--progress/--no-progress", help="Show a progress bar on stderr.")
    ] = True,
) -> None:
    """Evaluate every design of a sweep spec on Dask, writing Parquet chunk by chunk."""
    from ..design._spec import load_spec
    from ..design._sweep import SweepInterruptedError, read_results, run_sweep

    if not out:
        raise ParameterError("out", "missing; give --out results.parquet")
    sweep = load_spec(spec)
    if front is not None:
        if not sweep.objectives:
            raise ParameterError("front", "the spec names no objectives")
        if Path(front).suffix.lower() not in (".csv", ".parquet"):
            raise ParameterError("front", f"{front!r}: expected a .csv or .parquet file")
    try:
        summary = run_sweep(
            sweep, out, scheduler=scheduler, workers=workers, resume=resume, progress=progress
        )
    except SweepInterruptedError as exc:
        sys.stderr.write(f"ridelab: {exc}\n")
        raise typer.Exit(130) from None
    console = Console(highlight=False, soft_wrap=True)
    results = read_results(summary.out)
    text = (
        f"{summary.n_designs} designs in {summary.n_chunks} chunks in {summary.out}"
        f" ({summary.evaluated} evaluated now, {summary.skipped} already there);"
        f" {int(results['feasible'].sum())} feasible"
    )
    if sweep.objectives:
        from ..design._pareto import pareto_front

        table = pareto_front(results, sweep.objectives, sweep.constraints)
        text += f"; Pareto front of {len(table)} designs"
        if front is not None:
            write_table(table, front)
            text += f" written to {front}"
    console.print(text)


def optimize_command(
    spec: SpecArgument,
    method: Annotated[
        str | None,
        typer.Option(
            "--method",
            help="SLSQP, trust-constr or COBYLA (default: the spec's).",
            show_default=False,
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """Minimise the objective of a sweep spec's optimize table within its constraints (SciPy)."""
    from ..design._optimize import optimize
    from ..design._spec import load_spec

    sweep = load_spec(spec)
    result = optimize(sweep, method=method)
    if as_json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2) + "\n")
        if not (result.success and result.feasible):
            raise typer.Exit(1)
        return
    console = Console(highlight=False, soft_wrap=True)
    state = "converged" if result.success else f"did not converge ({result.message})"
    console.print(
        f"{result.method} {state} after {result.iterations} iterations, "
        f"{result.evaluations} batch evaluations"
    )
    for name, value in result.parameters.items():
        unit = unit_of(name)
        console.print(f"  {name} = {value:.6g} {SI_SYMBOL.get(unit, unit)}".rstrip())
    console.print(f"{result.objective_name} = {result.objective:.6g}")
    for name, value in result.constraints.items():
        console.print(f"  {name}: {value:.6g}")
    console.print("feasible" if result.feasible else "infeasible: a constraint is not met")
    if not (result.success and result.feasible):
        raise typer.Exit(1)


ResultsArgument = Annotated[
    str,
    typer.Argument(help="A sweep's results folder (results.parquet).", show_default=False),
]
FigureOption = Annotated[
    str,
    typer.Option("--out", help="The figure (.png, .svg or .pdf).", show_default=False),
]


def _plot(out: str, draw: Callable[[Any], Any], results: str) -> None:
    """Check ``out``, read the results, draw and save the figure, say where it is."""
    from ..design._sweep import read_results
    from ..plotting import check_figure_path, save_figure

    if not out:
        raise ParameterError("out", "missing; give --out figure.png")
    check_figure_path(out)
    figure = draw(read_results(results))
    save_figure(figure, out)
    Console(highlight=False, soft_wrap=True).print(f"figure: {out}")


def contour_command(
    results: ResultsArgument,
    x: Annotated[str, typer.Argument(help="Parameter on the x axis.", show_default=False)],
    y: Annotated[str, typer.Argument(help="Parameter on the y axis.", show_default=False)],
    metric: Annotated[
        str,
        typer.Argument(
            help="Metric column, or a pattern (the worst of its columns).", show_default=False
        ),
    ],
    out: FigureOption = "",
    levels: Annotated[int, typer.Option("--levels", help="Filled contour levels.")] = 12,
) -> None:
    """Contours of a metric over two parameters of a grid sweep."""
    from ..design._pareto import contour_figure

    if levels < 2:
        raise ParameterError("levels", f"{levels}: expected at least 2 contour levels")
    _plot(out, lambda table: contour_figure(table, x, y, metric, levels=levels), results)


def carpet_command(
    results: ResultsArgument,
    first: Annotated[str, typer.Argument(help="First parameter.", show_default=False)],
    second: Annotated[str, typer.Argument(help="Second parameter.", show_default=False)],
    x_metric: Annotated[str, typer.Argument(help="Metric on the x axis.", show_default=False)],
    y_metric: Annotated[str, typer.Argument(help="Metric on the y axis.", show_default=False)],
    out: FigureOption = "",
) -> None:
    """Carpet plot: two metrics against each other over a grid of two parameters."""
    from ..design._pareto import carpet_figure

    _plot(out, lambda table: carpet_figure(table, first, second, x_metric, y_metric), results)
