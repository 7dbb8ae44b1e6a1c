"""The figures of a vehicle report, from a :class:`~ridelab.report.ReportData`.

Each function returns a :class:`matplotlib.figure.Figure` built without pyplot
(no global state, no display: the Agg canvas renders it), as
:mod:`ridelab.plotting` does, whose Bode and PSD figures are reused here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..models._structure import Connection
from ..plotting import bode_figure, psd_figure
from ._data import FreeResponse, FrequencySection, ReportData, RideSection, RoadSection

__all__ = [
    "bode_figures",
    "figure_names",
    "free_psd_figure",
    "free_response_figure",
    "mode_shapes_figure",
    "report_figures",
    "ride_figure",
    "road_response_figure",
]

#: ISO 2631-1 Annex C.2.3 comfort thresholds [m/s²] drawn on the ride figure.
COMFORT_LINES = (
    (0.315, "not uncomfortable"),
    (0.63, "a little uncomfortable"),
    (1.0, "fairly uncomfortable"),
    (1.6, "uncomfortable"),
    (2.5, "very uncomfortable"),
)


def _figure(width: float, height: float) -> Any:
    from matplotlib.figure import Figure  # heavy: only when drawing

    return Figure(figsize=(width, height), layout="constrained")


@dataclass(frozen=True)
class _Body:
    """A body as drawn: where its centre of mass is and which coordinates move it."""

    name: str
    x0: float  # centre of mass from the vehicle's [m]
    level: float  # drawing height of its equilibrium [-]
    points: tuple[float, ...]  # local x of its points and centre of mass [m]
    vertical: int | None  # index of its vertical coordinate
    pitch: int | None  # index of its pitch coordinate


@dataclass(frozen=True)
class _Layout:
    bodies: dict[str, _Body]
    roads: dict[str, float]  # road input name -> x [m]
    links: tuple[tuple[tuple[str, float], tuple[str, float]], ...]  # (body or road, local x)


def _layout(data: ReportData) -> _Layout:
    """Place each body along x and at a level (its distance from the road, in links)."""
    model = data.model
    index = {c: i for i, c in enumerate(model.coordinates)}
    structure = data.structure
    if structure is None:
        return _layout_from_model(data)
    roads = {r.name: (r.x.used if r.x is not None else 0.0) for r in structure.inputs}
    local = {
        b.name: {p.name: (p.x.used if p.x is not None else 0.0) for p in b.points}
        for b in structure.bodies
    }

    def end(reference: str) -> tuple[str, float]:
        if reference in roads:
            return reference, 0.0
        body, point = structure.point(reference)
        if reference == body.name:  # the centre of mass
            return body.name, 0.0
        return body.name, local[body.name].get(point.name, 0.0)

    links = tuple(
        (end(c.upper), end(c.lower)) for c in structure.connections if isinstance(c, Connection)
    )
    x0: dict[str, float] = {}
    for _ in range(len(structure.bodies) + 1):  # propagate along the links until settled
        for (a, xa), (b, xb) in links:
            if b in roads and a not in x0:
                x0[a] = roads[b] - xa
            elif a in x0 and b not in x0 and b not in roads:
                x0[b] = x0[a] + xa - xb
            elif b in x0 and a not in x0:
                x0[a] = x0[b] + xb - xa
    level: dict[str, int] = {}
    frontier = {a for (a, _), (b, _) in links if b in roads}
    depth = 1
    while frontier:
        for name in frontier:
            level[name] = depth
        depth += 1
        frontier = {
            other
            for (a, _), (b, _) in links
            for name, other in ((a, b), (b, a))
            if name in frontier and other not in roads and other not in level
        }
    bodies = {}
    for body in structure.bodies:
        vertical = body.vertical and f"{body.name}.{body.vertical}"
        bodies[body.name] = _Body(
            body.name,
            x0.get(body.name, 0.0),
            float(level.get(body.name, depth)),
            tuple(sorted({0.0, *local[body.name].values()})),
            index.get(vertical) if vertical else None,
            index.get(f"{body.name}.pitch"),
        )
    return _Layout(bodies, roads, links)


def _layout_from_model(data: ReportData) -> _Layout:
    model = data.model
    roads = {name: x for name, (x, _) in zip(model.inputs, model.input_positions, strict=False)}
    names: list[str] = []
    for coordinate in model.coordinates:
        owner = coordinate.rsplit(".", 1)[0]
        if owner not in names:
            names.append(owner)
    bodies = {}
    for level, name in enumerate(names, start=1):
        coords = {
            c.rsplit(".", 1)[1]: i
            for i, c in enumerate(model.coordinates)
            if c.startswith(f"{name}.")
        }
        vertical = next((i for c, i in coords.items() if c not in ("pitch", "roll")), None)
        extent = tuple(sorted({0.0, *roads.values()})) if "pitch" in coords else (0.0,)
        bodies[name] = _Body(name, 0.0, float(level), extent, vertical, coords.get("pitch"))
    return _Layout(bodies, roads, ())


def _point_motion(body: _Body, shape: np.ndarray, x: float) -> float:
    """Vertical motion of a body point at local ``x`` [m] in a mode (``z - x theta``)."""
    z = shape[body.vertical] if body.vertical is not None else 0.0
    theta = shape[body.pitch] if body.pitch is not None else 0.0
    return float(z - x * theta)


@dataclass(frozen=True)
class _Look:
    """How the links and bodies are drawn: at rest (grey, dashed) or in the mode."""

    moved: bool
    colour: str
    style: str
    width: float


#: The equilibrium, then the mode over it.
_LOOKS = (_Look(False, "0.75", "--", 1.5), _Look(True, "tab:blue", "-", 3.0))


@dataclass(frozen=True, eq=False)
class _Pose:
    """Where the bodies and roads of a layout are drawn in one mode."""

    layout: _Layout
    shape: np.ndarray  # the mode shape, normalised
    scale: float  # drawing height per metre of point motion, the largest 0.35 [1/m]

    def height(self, name: str, x: float, moved: bool) -> float:
        """Drawing height of a road, or of the point at local ``x`` [m] of a body."""
        if name in self.layout.roads:
            return 0.0
        body = self.layout.bodies[name]
        return body.level + (self.scale * _point_motion(body, self.shape, x) if moved else 0.0)

    def where(self, name: str, x: float) -> float:
        """Position along x [m] of a road, or of the point at local ``x`` [m] of a body."""
        if name in self.layout.roads:
            return self.layout.roads[name]
        return self.layout.bodies[name].x0 + x


def _pose(layout: _Layout, shape: np.ndarray) -> _Pose:
    """Scale a mode so that its largest point motion is drawn 0.35 high."""
    motions = [_point_motion(b, shape, x) for b in layout.bodies.values() for x in b.points]
    return _Pose(layout, shape, 0.35 / max(max(abs(m) for m in motions), 1e-12))


def mode_shapes_figure(data: ReportData) -> Any:
    """Return a side view of the bodies and wheels in each undamped mode.

    The equilibrium is drawn in grey, the mode in colour (its largest point motion
    scaled to a fixed height); bodies that pitch are bars, the others blocks; springs
    and tyres are thin lines; a bounce-pitch body marks its node.

    Returns
    -------
    matplotlib.figure.Figure
    """
    layout = _layout(data)
    modes = data.modes.undamped
    n = len(modes)
    columns = 1 if n <= 3 else 2
    rows = int(np.ceil(n / columns))
    figure = _figure(7.0 * columns if columns == 2 else 8.0, 2.3 * rows + 0.4)
    axes = np.atleast_1d(figure.subplots(rows, columns, squeeze=False).ravel())
    xs = [b.x0 + x for b in layout.bodies.values() for x in b.points] + list(layout.roads.values())
    low, high = min([*xs, -0.5]), max([*xs, 0.5])
    span = high - low
    top = max(b.level for b in layout.bodies.values())
    for i, (ax, mode) in enumerate(zip(axes, modes, strict=False)):
        nodes = _draw_mode(ax, _pose(layout, mode.normalized_shape()), low, high)
        ax.set_title(
            f"mode {i + 1}: {mode.label}, {mode.frequency_rad_s:.4g} rad/s "
            f"({mode.frequency_hz:.3g} Hz)",
            fontsize=10,
        )
        ax.set_xlim(min([low, *nodes]) - 0.1 * span, max([high, *nodes]) + 0.1 * span)
        ax.set_ylim(-0.3, top + 0.6)
        ax.set_yticks([])
        ax.set_xlabel("x from the centre of mass [m], front to the right")
        for side in ("top", "right", "left"):
            ax.spines[side].set_visible(False)
    for ax in axes[n:]:
        ax.set_visible(False)
    if any(c.endswith(".roll") for c in data.model.coordinates):
        figure.suptitle("side view (roll not drawn)", fontsize=9)
    return figure


def _draw_mode(ax: Any, pose: _Pose, low: float, high: float) -> list[float]:
    """Draw the road, then the equilibrium and the mode; return the nodes drawn [m].

    ``low`` and ``high`` [m] are the extent of the drawing without the nodes.
    """
    ax.axhline(0.0, color="0.4", linewidth=1.0)
    for x in pose.layout.roads.values():
        ax.plot([x], [0.0], marker="^", color="0.4", markersize=7)
    nodes = []
    for look in _LOOKS:
        for (a, xa), (b, xb) in pose.layout.links:
            ax.plot(
                [pose.where(a, xa), pose.where(b, xb)],
                [pose.height(a, xa, look.moved), pose.height(b, xb, look.moved)],
                color="0.6" if look.moved else "0.85",
                linewidth=0.8,
                zorder=1,
            )
        for body in pose.layout.bodies.values():
            _draw_body(ax, pose, body, look)
            if not look.moved:  # name each body once, beside its equilibrium
                ax.annotate(
                    body.name,
                    (body.x0 + body.points[-1], body.level),
                    xytext=(8, -3),
                    textcoords="offset points",
                    fontsize=8,
                    color="0.35",
                )
            node = _draw_node(ax, pose, body, low, high) if look.moved else None
            if node is not None:
                nodes.append(node)
    return nodes


def _draw_body(ax: Any, pose: _Pose, body: _Body, look: _Look) -> None:
    """Draw a body that pitches as a bar between its end points, any other as a block."""
    if body.pitch is not None and len(body.points) > 1:
        x = np.array([body.points[0], body.points[-1]])
        y = [pose.height(body.name, v, look.moved) for v in x]
        ax.plot(
            body.x0 + x, y, color=look.colour, linestyle=look.style, linewidth=look.width, zorder=3
        )
        return
    ax.plot(
        [body.x0],
        [pose.height(body.name, 0.0, look.moved)],
        marker="s",
        markersize=10,
        color=look.colour,
        linestyle="none",
        alpha=0.9 if look.moved else 0.6,
        zorder=3,
    )


def _draw_node(ax: Any, pose: _Pose, body: _Body, low: float, high: float) -> float | None:
    """Mark the node of a body that bounces and pitches; return it [m] if it is drawn.

    A node beyond the body is joined to it by a dotted line; one too far to draw
    (more than 1.5 times the drawing's extent ``low`` to ``high`` from its middle) is
    written in a corner instead.
    """
    if body.vertical is None or body.pitch is None:  # it has no node
        return None
    z, theta = pose.shape[body.vertical], pose.shape[body.pitch]
    node = body.x0 + z / theta if theta != 0 else np.inf
    if abs(node - (low + high) / 2) <= 1.5 * (high - low):  # near enough to draw
        ax.plot([node], [body.level], "x", color="tab:red", ms=9, zorder=4)
        ends = (body.points[0], body.points[-1])
        nearest = min(ends, key=lambda x: abs(body.x0 + x - node))
        if not ends[0] <= node - body.x0 <= ends[1]:  # extend the body to it
            ax.plot(
                [body.x0 + nearest, node],
                [pose.height(body.name, nearest, True), body.level],
                color="tab:red",
                linestyle=":",
                linewidth=1.0,
            )
        ax.annotate(
            f"node {node - body.x0:+.3g} m",
            (node, body.level),
            xytext=(4, -14),
            textcoords="offset points",
            color="tab:red",
            fontsize=8,
        )
        return node
    if np.isfinite(node):
        ax.text(
            0.99,
            0.04,
            f"{body.name} node at {node - body.x0:+.3g} m (off the drawing)",
            transform=ax.transAxes,
            ha="right",
            fontsize=8,
            color="tab:red",
        )
    return None


#: Most samples of a signal drawn: more add nothing at a figure's resolution but time.
MAX_DRAWN = 4000


def _thin(time: np.ndarray, *signals: np.ndarray | None) -> tuple[Any, ...]:
    """Return every k-th sample so that at most :data:`MAX_DRAWN` are drawn."""
    k = max(1, int(np.ceil(time.size / MAX_DRAWN)))
    return (time[::k], *(None if y is None else y[..., ::k] for y in signals))


def _unit_label(unit: str) -> str:
    return {"m": "m", "rad": "rad"}.get(unit, unit)


def free_response_figure(
    free: FreeResponse, coordinates: tuple[str, ...], units: tuple[str, ...]
) -> Any:
    """Return the free response from one undamped mode: each coordinate against time.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(coordinates)
    figure = _figure(7.5, 1.2 + 1.3 * n)
    axes = np.atleast_1d(figure.subplots(n, 1, sharex=True))
    time, outputs = _thin(free.time, free.outputs)
    for ax, label, unit, y in zip(axes, coordinates, units, outputs, strict=True):
        ax.plot(time, y, linewidth=1.0, color="tab:blue")
        ax.set_ylabel(f"{label}\n[{_unit_label(unit)}]", fontsize=8)
        ax.grid(True, alpha=0.3)
    # show the motion, not the long rest after it: up to where it has decayed to 1 %
    size = np.abs(free.outputs) / np.maximum(
        np.abs(free.outputs).max(axis=1, keepdims=True), 1e-300
    )
    moving = np.flatnonzero(np.any(size > 0.01, axis=0))
    if moving.size:
        axes[-1].set_xlim(0.0, min(float(free.time[-1]), 1.5 * float(free.time[moving[-1]]) + 0.5))
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(
        f"free response from undamped mode {free.mode} ({free.label}), released at rest",
        fontsize=10,
    )
    return figure


def free_psd_figure(free: FreeResponse, unit: str) -> Any:
    """Return the PSD of the mode's dominant coordinate with its peaks marked.

    Built on :func:`ridelab.plotting.psd_figure` (the paper's Figs. 4-5).

    Returns
    -------
    matplotlib.figure.Figure
    """
    i = list(free.peaks_hz).index(free.dominant)
    figure = psd_figure(
        free.spectrum_hz,
        free.spectrum[i],
        peaks=free.peaks_hz[free.dominant][:3],
        label=f"{free.dominant}, from mode {free.mode} ({free.label})",
        unit=unit,
    )
    figure.set_layout_engine("constrained")
    ax = figure.axes[0]
    ax.set_xlim(0.0, float(free.spectrum_hz[-1]))
    positive = free.spectrum[i][free.spectrum_hz > 0]
    if positive.size and positive.max() > 0:
        ax.set_ylim(max(positive.min(), positive.max() * 1e-4), positive.max() * 5)
    secondary = ax.secondary_xaxis(
        "top", functions=(lambda f: 2 * np.pi * f, lambda w: w / (2 * np.pi))
    )
    secondary.set_xlabel("[rad/s]")
    return figure


def road_response_figure(road: RoadSection) -> Any:
    """Return the response to the road against time, with the steady-state amplitudes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(road.coordinates)
    figure = _figure(7.5, 1.2 + 1.3 * n)
    axes = np.atleast_1d(figure.subplots(n, 1, sharex=True))
    time, outputs, rear = _thin(road.time, road.outputs, road.outputs_rear_phase)
    for i, (ax, label, unit) in enumerate(zip(axes, road.coordinates, road.units, strict=True)):
        ax.plot(
            time,
            outputs[i],
            linewidth=1.0,
            color="tab:blue",
            label="exact wheelbase delay",
        )
        if rear is not None:
            ax.plot(
                time,
                rear[i],
                linewidth=1.0,
                color="tab:orange",
                label=f"rear phase {np.degrees(road.rear_phase or 0.0):.0f}°",
            )
        for steady, colour in ((road.steady, "tab:blue"), (road.steady_rear_phase, "tab:orange")):
            if steady is not None:
                amplitude = steady[label][0]
                for sign in (1, -1):
                    ax.axhline(sign * amplitude, color=colour, linestyle=":", linewidth=1.0)
        ax.set_ylabel(f"{label}\n[{_unit_label(unit)}]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    title = f"road {road.spec} at {road.speed * 3.6:.4g} km/h"
    if road.steady is not None:
        title += " (dotted: steady-state amplitude)"
    axes[0].set_title(title, fontsize=10)
    return figure


def bode_figures(frequency: FrequencySection) -> dict[str, Any]:
    """Return one Bode plot per body coordinate, a curve per road input.

    Built on :func:`ridelab.plotting.bode_figure`.

    Returns
    -------
    dict
        ``{output label: Figure}``.
    """
    figures = {}
    for i, (output, unit) in enumerate(
        zip(frequency.output_labels, frequency.output_units, strict=True)
    ):
        labels = [
            f"road at {frequency.speed * 3.6:.4g} km/h" if inp == "road" else inp
            for inp in frequency.input_labels
        ]
        figure = bode_figure(
            frequency.frequency_hz,
            frequency.fresp[i].T,  # bode_figure takes (frequency, curve)
            label=",".join(labels),
            unit=f"{unit}/m",
        )
        figure.set_layout_engine("constrained")
        figure.axes[0].set_title(f"{output} per metre of road input", fontsize=10)
        figures[output] = figure
    return figures


def ride_figure(ride: RideSection) -> Any:
    """Return the ISO 2631-1 weighted acceleration against speed on each ISO 8608 class.

    Returns
    -------
    matplotlib.figure.Figure
    """
    figure = _figure(7.5, 4.2)
    ax = figure.subplots()
    speeds = np.array(ride.speeds) * 3.6
    for road_class, values in ride.table("weighted_acceleration_rms").items():
        ax.semilogy(speeds, values, marker="o", label=f"class {road_class}")
    for value, text in COMFORT_LINES:
        ax.axhline(value, color="0.6", linestyle=":", linewidth=0.8)
        ax.text(speeds[0], value * 1.03, text, fontsize=7, color="0.4")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("weighted RMS acceleration a_w (Wk) [m/s²]")
    ax.set_title("ride comfort on ISO 8608 roads (ISO 2631-1, centre of mass)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return figure


def figure_names(data: ReportData) -> tuple[str, ...]:
    """Return the file stems of a report's figures, in the report's order.

    ``mode_shapes``, ``free_response_<mode>`` and ``psd_<mode>`` per undamped mode,
    ``road_response``, ``bode_<output>`` per body coordinate (dots as underscores) and,
    with ride metrics, ``ride``.
    """
    names = ["mode_shapes"]
    for free in data.free:
        names += [f"free_response_{free.mode}", f"psd_{free.mode}"]
    names.append("road_response")
    names += [f"bode_{output.replace('.', '_')}" for output in data.frequency.output_labels]
    if data.ride.rows:
        names.append("ride")
    return tuple(names)


def report_figures(data: ReportData) -> dict[str, Any]:
    """Return every figure of a report by file stem, in the order of :func:`figure_names`.

    Returns
    -------
    dict
        ``{stem: matplotlib.figure.Figure}``.
    """
    coordinates, units = data.model.coordinates, data.model.coordinate_units
    figures: dict[str, Any] = {"mode_shapes": mode_shapes_figure(data)}
    for free in data.free:
        figures[f"free_response_{free.mode}"] = free_response_figure(free, coordinates, units)
        figures[f"psd_{free.mode}"] = free_psd_figure(free, units[coordinates.index(free.dominant)])
    figures["road_response"] = road_response_figure(data.road)
    for output, figure in bode_figures(data.frequency).items():
        figures[f"bode_{output.replace('.', '_')}"] = figure
    if data.ride.rows:
        figures["ride"] = ride_figure(data.ride)
    assert tuple(figures) == figure_names(data)
    return figures
