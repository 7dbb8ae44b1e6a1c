"""Shared test helpers: hypothesis strategies for random valid vehicles."""

from __future__ import annotations

import contextlib
import io
import re
import textwrap
from pathlib import Path

from hypothesis import settings
from hypothesis import strategies as st

from ridelab import Body, Corner, Vehicle

settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("ci")


def positive(low: float, high: float) -> st.SearchStrategy[float]:
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


@st.composite
def axles(draw, *, wheel: bool, full: bool = False) -> Corner:
    values = {
        "distance_to_cg": draw(positive(0.8, 2.0)),
        "spring_rate": draw(positive(1.0e4, 8.0e4)),
        "damping": draw(positive(200.0, 6.0e3)),
    }
    if wheel:
        values |= {
            "unsprung_mass": draw(positive(20.0, 120.0)),
            "tire_rate": draw(positive(1.0e5, 6.0e5)),
            "tire_damping": draw(positive(0.0, 200.0)),
        }
    if full:
        values |= {
            "track_width": draw(positive(1.2, 1.8)),
            "anti_roll_rate": draw(positive(0.0, 3.0e4)),
        }
    return Corner(**values)


@st.composite
def vehicles(draw, template: str) -> Vehicle:
    mass = draw(positive(300.0, 3000.0))
    if template == "quarter-car":
        wheel = Corner(
            spring_rate=draw(positive(1.0e4, 8.0e4)),
            damping=draw(positive(200.0, 6.0e3)),
            unsprung_mass=draw(positive(20.0, 120.0)),
            tire_rate=draw(positive(1.0e5, 6.0e5)),
            tire_damping=draw(positive(0.0, 200.0)),
        )
        return Vehicle(template, Body(mass=mass), wheel=wheel)
    pitch = mass * draw(positive(0.8, 1.6)) ** 2
    roll = mass * draw(positive(0.4, 0.8)) ** 2 if template == "full-car" else None
    wheel = template != "bounce-pitch"
    full = template == "full-car"
    return Vehicle(
        template,
        Body(mass=mass, pitch_inertia=pitch, roll_inertia=roll),
        front=draw(axles(wheel=wheel, full=full)),
        rear=draw(axles(wheel=wheel, full=full)),
    )


TEMPLATE_NAMES = ("quarter-car", "bounce-pitch", "half-car", "full-car")


def run_cli(capsys, *args):
    """Run the ridelab command line in-process; return (exit code, stdout, stderr)."""
    from ridelab.cli import main

    try:
        main(list(args))
        code = 0
    except SystemExit as exc:
        code = exc.code or 0
    out, err = capsys.readouterr()
    return code, out, err


def markdown_blocks(path: Path, language: str) -> list[str]:
    """Return the fenced code blocks of one language in a Markdown file."""
    found = re.findall(rf"```{language}\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)
    return [textwrap.dedent(block) for block in found]


def check_python_blocks(path: Path, minimum: int = 1) -> None:
    """Run a Markdown file's Python blocks in one namespace; each must print its ``# `` lines."""
    blocks = markdown_blocks(path, "python")
    assert len(blocks) >= minimum
    namespace: dict = {}
    for block in blocks:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(block, str(path), "exec"), namespace)
        promised = [line.split("# ", 1)[1] for line in block.splitlines() if line.startswith("# ")]
        printed = out.getvalue().splitlines()
        for line in promised:
            assert line in printed, (line, printed)
