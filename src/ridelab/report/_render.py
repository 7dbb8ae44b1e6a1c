"""Rendering a report: one self-contained HTML page, its figures and ``report.json``.

The page comes from a Jinja2 template (autoescaped) with every figure embedded as a
base64 PNG, no external script, style sheet or font, so it opens offline from
anywhere. A small inline script marks, after ``load``, whether every figure
decoded (``<body data-figures-loaded="true">``) for headless checks.

:func:`write_report` writes into a temporary folder beside the target and renames
it into place only when everything is written: an error leaves nothing behind, and
an earlier report in the target is replaced only by a complete new one.
"""

from __future__ import annotations

import base64
import io
import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import ParameterError
from .._io import umask
from .._units import SI_SYMBOL
from .._version import __version__
from ._data import ReportData
from ._figures import report_figures

__all__ = [
    "RENDER_STEPS",
    "ReportFiles",
    "captions",
    "check_report_folder",
    "json_ready",
    "render_html",
    "write_report",
]

#: The steps :func:`write_report` reports to its ``progress`` callback, in order.
RENDER_STEPS = ("figures", "page", "files")
#: The file every report folder holds; a folder with it may be replaced by a new report.
MARKER = "report.json"
#: Resolution of the embedded and written PNG figures [dots per inch].
PNG_DPI = 110


@dataclass(frozen=True)
class ReportFiles:
    """Where a report was written.

    Attributes
    ----------
    folder
        The report folder.
    html
        ``report.html``.
    json
        ``report.json``.
    figures
        Each figure's PNG and SVG files.
    extra
        Other files (``reproduction.csv``).
    """

    folder: Path
    html: Path
    json: Path
    figures: tuple[Path, ...]
    extra: tuple[Path, ...] = ()

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame` of the files: ``kind`` and ``path``."""
        import pandas as pd  # heavy: only when a table is asked for

        rows = [("html", self.html), ("json", self.json)]
        rows += [("figure", path) for path in self.figures] + [("extra", p) for p in self.extra]
        return pd.DataFrame(rows, columns=["kind", "path"])


def json_ready(value: Any) -> Any:
    """Return ``value`` as strict JSON data: NumPy scalars as Python, non-finite floats as None.

    Examples
    --------
    >>> json_ready({"a": np.float64(1.5), "b": [float("inf"), complex(1, 2)]})
    {'a': 1.5, 'b': [None, [1.0, 2.0]]}
    """
    if isinstance(value, Mapping):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [json_ready(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, complex | np.complexfloating):
        return [json_ready(float(value.real)), json_ready(float(value.imag))]
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def _num(value: Any, digits: int = 5) -> str:
    if value is None:
        return "—"
    if isinstance(value, complex):
        return _complex(value, digits)
    value = float(value)
    if not math.isfinite(value):
        return "∞" if value > 0 else ("−∞" if value < 0 else "—")
    return f"{value:.{digits}g}".replace("-", "−")


def _complex(value: complex, digits: int = 5) -> str:
    return f"{_num(value.real, digits)} ± {abs(value.imag):.{digits}g}j"


def _percent(value: float | None) -> str:
    if value is None:
        return "—"
    return f"{100 * value:+.2g} %".replace("-", "−")


def _unit(unit: str) -> str:
    return SI_SYMBOL.get(unit, unit)


def _poly(coefficients: Any) -> str:
    return "[" + ", ".join(f"{c:.6g}" for c in coefficients) + "]"


def captions(data: ReportData) -> dict[str, str]:
    """Return the caption of each figure of a report, by file stem."""
    out = {
        "mode_shapes": (
            "Undamped mode shapes in side view: equilibrium dashed, the mode in blue (largest "
            "motion scaled), tyres and springs as thin lines, road inputs as triangles; × marks "
            "a node."
        ),
        "road_response": (
            f"Response to {data.road.spec} at {data.road.speed * 3.6:.4g} km/h from rest"
            + (", with the steady-state amplitudes dotted." if data.road.steady else ".")
        ),
        "ride": "ISO 2631-1 Wk-weighted RMS acceleration at the centre of mass against speed, "
        "on ISO 8608 classes; dotted: the Annex C comfort thresholds.",
    }
    for free in data.free:
        out[f"free_response_{free.mode}"] = (
            f"Free response from undamped mode {free.mode} ({free.label}), released at rest."
        )
        peaks = free.peaks_hz[free.dominant]
        marked = ", ".join(f"{p:.4g} Hz ({2 * np.pi * p:.4g} rad/s)" for p in peaks[:3]) or "none"
        out[f"psd_{free.mode}"] = f"PSD of {free.dominant} from mode {free.mode}; peaks {marked}."
    for output in data.frequency.output_labels:
        out[f"bode_{output.replace('.', '_')}"] = f"Bode plot of {output} for each road input" + (
            " and for the road with the wheelbase delay."
            if "road" in data.frequency.input_labels
            else "."
        )
    return out


def _environment() -> Any:
    import jinja2  # only when rendering a page

    environment = jinja2.Environment(
        loader=jinja2.PackageLoader("ridelab.report", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    environment.filters.update(num=_num, cnum=_complex, percent=_percent, unit=_unit, poly=_poly)
    environment.globals["pi"] = math.pi
    return environment


def render_html(
    data: ReportData,
    figures: Mapping[str, str],
    *,
    reproduction: Any = None,
    extra_captions: Mapping[str, str] | None = None,
) -> str:
    """Return the report page.

    Parameters
    ----------
    data
        The report's numbers.
    figures
        Base64 PNG of each figure, by file stem (see :func:`report_figures`).
    reproduction
        A paper reproduction (e.g. from :func:`ridelab.report.reproduce`), shown first.
    extra_captions
        Captions of the reproduction's figures.

    Returns
    -------
    str
        The HTML, self-contained.
    """
    template = _environment().get_template("report.html.j2")
    return template.render(
        data=data,
        title=reproduction.title if reproduction is not None else data.title,
        figures=figures,
        captions={**captions(data), **(extra_captions or {})},
        reproduction=reproduction,
        version=__version__,
    )


def _png(figure: Any) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=PNG_DPI)
    return buffer.getvalue()


def check_report_folder(out: str | Path) -> None:
    """Check that a report can be written to ``out`` (nothing is written).

    Raises
    ------
    ParameterError
        If ``out`` is a file, a folder with other contents than a report, or in a
        folder that does not exist.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError("out", f"{str(out)!r} is a file, not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).is_file():
        raise ParameterError(
            "out",
            f"{str(out)!r} is a folder that holds no ridelab report; choose a new or empty one",
        )
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise ParameterError("out", f"{str(out)!r}: the folder {str(parent)!r} does not exist")


def write_report(
    data: ReportData,
    out: str | Path,
    *,
    reproduction: Any = None,
    progress: Callable[[str], None] | None = None,
) -> ReportFiles:
    """Write ``report.html``, ``report.json`` and ``figures/*.png|svg`` into a folder.

    Parameters
    ----------
    data
        The report's numbers (:func:`ridelab.report.report_data`).
    out
        The folder: new, empty, or holding an earlier report (replaced).
    reproduction
        A paper reproduction: its table leads the page, its numbers join
        ``report.json`` and it writes ``reproduction.csv``.
    progress
        Called with each step's name (:data:`RENDER_STEPS`) as it starts.

    Returns
    -------
    ReportFiles

    Raises
    ------
    ParameterError
        If ``out`` is a file, a folder with other contents, or in a folder that does not
        exist. Nothing is written then, nor on any other error.
    """
    step = progress or (lambda name: None)
    out = Path(out)
    check_report_folder(out)
    parent = out.parent if str(out.parent) else Path(".")
    work = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
    try:
        work.chmod(0o777 & ~umask())  # mkdtemp makes it private; a report folder is not
        step("figures")
        figures = report_figures(data)
        extra_captions: dict[str, str] = {}
        if reproduction is not None:
            extra = reproduction.figures_dict()
            figures = {**extra, **figures}
            extra_captions = dict(reproduction.captions)
        (work / "figures").mkdir()
        embedded, written = {}, []
        for name, figure in figures.items():
            png = _png(figure)
            figure.set_layout_engine("none")  # the SVG keeps the PNG's layout, not a new one
            embedded[name] = base64.b64encode(png).decode("ascii")
            (work / "figures" / f"{name}.png").write_bytes(png)
            figure.savefig(work / "figures" / f"{name}.svg", format="svg")
            written += [Path("figures") / f"{name}.png", Path("figures") / f"{name}.svg"]
        step("page")
        html = render_html(data, embedded, reproduction=reproduction, extra_captions=extra_captions)
        (work / "report.html").write_text(html, encoding="utf-8")
        step("files")
        document = data.to_dict()
        if reproduction is not None:
            document = {"reproduction": reproduction.to_dict(), **document}
        (work / MARKER).write_text(
            json.dumps(json_ready(document), indent=2, allow_nan=False) + "\n", encoding="utf-8"
        )
        extra_files = []
        if reproduction is not None:
            reproduction.to_dataframe().to_csv(work / "reproduction.csv", index=False)
            extra_files.append(Path("reproduction.csv"))
        _swap(work, out)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    return ReportFiles(
        out,
        out / "report.html",
        out / MARKER,
        tuple(out / p for p in written),
        tuple(out / p for p in extra_files),
    )


def _swap(work: Path, out: Path) -> None:
    """Move the finished folder into place, replacing an earlier report only at the end."""
    if not out.exists():
        os.replace(work, out)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=work.parent))
    os.replace(out, old / out.name)
    try:
        os.replace(work, out)
    except BaseException:
        os.replace(old / out.name, out)
        raise
    finally:
        shutil.rmtree(old, ignore_errors=True)
