"""``ridelab report`` and ``ridelab reproduce``: the HTML report of a vehicle, and of a paper.

Thin layers over :mod:`ridelab.report`: they check every input first (the vehicle,
the road, the output folder), so that a user error prints one line and exits with
code 2 before any work or output; then they show the steps on stderr (a progress
bar on a terminal, one line per step otherwise) and print where the report is.
The report package (and rich's progress bar) is imported inside the command, for
start-up time.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from .._errors import ParameterError
from .._units import to_si
from ..models._files import load_model
from ..roads._spec import parse_road

__all__ = ["report_command", "reproduce_command"]

OutOption = Annotated[
    str,
    typer.Option("--out", help="The report folder (new, empty, or an earlier report's)."),
]


@contextmanager
def _steps(names: Sequence[str]) -> Iterator[Callable[[str], None]]:
    """Yield a callback that shows each named step on stderr as it starts."""
    console = Console(stderr=True, highlight=False)
    if not console.is_terminal:
        count = iter(range(1, len(names) + 1))

        def line(name: str) -> None:
            sys.stderr.write(f"ridelab: [{next(count, len(names))}/{len(names)}] {name}\n")
            sys.stderr.flush()

        yield line
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn("[bold]{task.description:<22}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    ) as progress:
        task = progress.add_task("starting", total=len(names))
        started = False

        def advance(name: str) -> None:
            nonlocal started
            progress.update(task, description=name, advance=1 if started else 0)
            started = True

        yield advance
        progress.update(task, completed=len(names))


def _quantity(text: str | None, kind: str, field: str) -> float | None:
    return None if text is None else to_si(text.strip(), kind, field)


def _duration(text: str, field: str) -> float:
    value = _quantity(text, "time", field)
    assert value is not None
    if not value >= 1.0:
        raise ParameterError(field, f"{value:g} s must be at least 1 s")
    return value


def report_command(
    vehicle: Annotated[
        str | None,
        typer.Argument(
            help="A vehicle or model file (.toml) or a preset name; the default preset if omitted.",
            show_default=False,
        ),
    ] = None,
    out: OutOption = "",
    road_spec: Annotated[
        str | None,
        typer.Option(
            "--road",
            help="Road, e.g. 'sine:amplitude=10mm,wavelength=5m' (the default, with 50 km/h).",
        ),
    ] = None,
    speed: Annotated[str | None, typer.Option("--speed", help="Speed, e.g. 50km/h.")] = None,
    rear_phase: Annotated[
        str | None,
        typer.Option(
            "--rear-phase", help="Sine roads: also with this rear phase lag, e.g. 180deg."
        ),
    ] = None,
    duration: Annotated[
        str, typer.Option("--duration", help="Length of each free response.")
    ] = "30 s",
    road_duration: Annotated[
        str, typer.Option("--road-duration", help="Length of the road response.")
    ] = "10 s",
    points: Annotated[
        int, typer.Option("--points", help="Frequencies of the transfer-function plots.")
    ] = 300,
) -> None:
    """Write a self-contained HTML report of a vehicle: modes, responses, spectra, comfort."""
    from ..report._data import REPORT_STEPS, report_data
    from ..report._render import RENDER_STEPS, check_report_folder, write_report

    if not out:
        raise ParameterError("out", "missing; give --out FOLDER")
    check_report_folder(out)
    load_model(vehicle)  # a bad file fails here, before any output
    if road_spec is not None:
        parse_road(road_spec)
    V = _quantity(speed, "speed", "speed")
    if (road_spec is None) != (V is None):
        raise ParameterError(
            "speed" if V is None else "road",
            "missing; a road needs --speed, e.g. 50km/h"
            if V is None
            else "missing; --speed needs a --road",
        )
    phase = _quantity(rear_phase, "angle", "rear_phase")
    free, along = _duration(duration, "duration"), _duration(road_duration, "road_duration")
    if points < 2:
        raise ParameterError("points", f"{points} must be at least 2")
    with _steps(REPORT_STEPS + RENDER_STEPS) as step:
        data = report_data(
            vehicle,
            road_spec,
            V,
            rear_phase=phase,
            free_duration=free,
            road_duration=along,
            points=points,
            progress=step,
        )
        files = write_report(data, out, progress=step)
    Console(highlight=False, soft_wrap=True).print(
        f"report of {data.title}: {files.html} ({len(files.figures) // 2} figures, "
        f"numbers in {files.json})"
    )


def reproduce_command(
    paper: Annotated[str, typer.Argument(help="The paper's id, e.g. palli2022.")],
    out: OutOption = "",
    duration: Annotated[
        str, typer.Option("--duration", help="Length of each free response (Figs. 4-5).")
    ] = "60 s",
) -> None:
    """Reproduce a paper: its every number beside ridelab's, each difference explained."""
    from ..report._data import REPORT_STEPS
    from ..report._palli2022 import REPRODUCE_STEPS
    from ..report._render import RENDER_STEPS, check_report_folder, write_report
    from ..report._reproduce import REPRODUCTIONS, reproduce

    if paper not in REPRODUCTIONS:
        reproduce(paper)  # raises the one-line error naming the known ids
    if not out:
        raise ParameterError("out", "missing; give --out FOLDER")
    check_report_folder(out)
    free = _duration(duration, "duration")
    with _steps(REPORT_STEPS + REPRODUCE_STEPS + RENDER_STEPS) as step:
        result = reproduce(paper, free_duration=free, progress=step)
        files = write_report(result.report, out, reproduction=result, progress=step)
    console = Console(highlight=False, soft_wrap=True)
    table = Table(title=result.title, title_justify="left")
    for column in ("id", "published", "ridelab", "status"):
        table.add_column(column, overflow="fold")
    for row in result.rows:
        if row.published is not None:  # the equations are in the report
            table.add_row(row.id, row.published_text, row.ridelab_text, row.status)
    console.print(table)
    console.print(
        f"{len(result.rows)} numbers and equations: {result.count('agrees')} agree, "
        f"{result.count('differs')} differ, each with a computed reason "
        f"(reproduction.csv)\nreport: {files.html}"
    )
