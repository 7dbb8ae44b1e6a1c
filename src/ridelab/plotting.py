"""Figures: Bode plots and PSDs, built with matplotlib without a display.

Plotting is kept apart from computing: each function takes a result, returns
a :class:`matplotlib.figure.Figure` (no pyplot state, so it works headless)
and saves it when given a path (the format follows the suffix: ``.png``,
``.svg``, ``.pdf``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._errors import ParameterError
from ._io import atomic_write

__all__ = ["bode_figure", "check_figure_path", "psd_figure", "save_figure"]


#: Figure formats, by file suffix.
FIGURE_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


def check_figure_path(path: str | Path) -> Path:
    """Return ``path`` if its suffix is a figure format (``.png``, ``.svg``, ``.pdf``), else raise.

    Raises
    ------
    ParameterError
        For another suffix.
    """
    path = Path(path)
    if path.suffix.lower() not in FIGURE_FORMATS:
        raise ParameterError("out", f"{str(path)!r}: expected a .png, .svg or .pdf file")
    return path


def save_figure(figure: Any, path: str | Path) -> Path:
    """Save a figure in the format of the file's suffix, atomically.

    Raises
    ------
    ParameterError
        As :func:`check_figure_path` and :func:`ridelab._io.atomic_write`; nothing is
        written then.
    """
    path = check_figure_path(path)
    kind = FIGURE_FORMATS[path.suffix.lower()]
    return atomic_write(
        path, lambda temporary: figure.savefig(temporary, format=kind, dpi=120, bbox_inches="tight")
    )


def _save(figure: Any, path: str | Path | None) -> Any:
    if path is not None:
        save_figure(figure, path)
    return figure


def bode_figure(
    frequency_hz: ArrayLike,
    response: ArrayLike,
    *,
    label: str = "",
    unit: str = "",
    path: str | Path | None = None,
) -> Any:
    """Return a Bode plot (magnitude and phase against frequency) of a complex response.

    Parameters
    ----------
    frequency_hz
        Frequencies [Hz], ``(K,)``.
    response
        Complex response ``(K,)``, or ``(K, c)`` for several curves.
    label
        Curve label(s), comma-separated for several curves.
    unit
        Unit of the magnitude, e.g. ``"m/m"``.
    path
        Where to save the figure, if given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure  # heavy: only when drawing

    f = np.asarray(frequency_hz, dtype=float)
    H = np.asarray(response, dtype=complex).reshape(f.size, -1)
    labels = label.split(",") if label else [""] * H.shape[1]
    figure = Figure(figsize=(7, 6))
    magnitude, phase = figure.subplots(2, 1, sharex=True)
    for column, name in zip(H.T, labels, strict=False):
        magnitude.loglog(f, np.abs(column), label=name or None)
        phase.semilogx(f, np.degrees(np.unwrap(np.angle(column))))
    magnitude.set_ylabel(f"magnitude [{unit}]" if unit else "magnitude")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    for axes in (magnitude, phase):
        axes.grid(True, which="both", alpha=0.3)
    if any(labels):
        magnitude.legend()
    return _save(figure, path)


def psd_figure(
    frequency_hz: ArrayLike,
    density: ArrayLike,
    *,
    peaks: Sequence[float] = (),
    label: str = "",
    unit: str = "",
    path: str | Path | None = None,
) -> Any:
    """Return a PSD plot, with spectral peaks marked.

    Parameters
    ----------
    frequency_hz
        Frequencies [Hz], ``(K,)``.
    density
        One-sided PSD ``(K,)`` [unit^2/Hz].
    peaks
        Peak frequencies [Hz] to mark.
    label
        Curve label.
    unit
        Unit of the signal, e.g. ``"m"``.
    path
        Where to save the figure, if given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure  # heavy: only when drawing

    f = np.asarray(frequency_hz, dtype=float)
    P = np.asarray(density, dtype=float)
    figure = Figure(figsize=(7, 4))
    axes = figure.subplots()
    positive = f > 0
    axes.semilogy(f[positive], P[positive], label=label or None)
    for peak in peaks:
        axes.axvline(peak, color="tab:red", linestyle="--", alpha=0.7)
        axes.annotate(f"{peak:.3g} Hz", (peak, float(P[positive].max())), color="tab:red")
    axes.set_xlabel("frequency [Hz]")
    axes.set_ylabel(f"PSD [{unit}²/Hz]" if unit else "PSD")
    axes.grid(True, which="both", alpha=0.3)
    if label:
        axes.legend()
    return _save(figure, path)
