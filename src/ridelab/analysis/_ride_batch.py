"""Ride metrics of many parameter variants of one model, vectorised across the variants.

The frequency-domain ride metrics of :func:`ridelab.ride_metrics` for a batch of
designs, the same numbers design by design (to rounding): the same channels, the same
quadrature grid rule (:func:`ridelab.analysis._ride.quadrature_grid`, one grid per design
placed by its own poles), the same ISO 2631-1 weighting and the same road spectra. What
changes is that nothing is done one design at a time:

* **Assembly.** ``M, C, K, Kr, Cr``, the channels' rows and the gravity loads are affine
  in masses, inertias, spring rates and damping coefficients (Lagrange's sums
  ``sum_e k_e a_e a_e^T`` of the linear form). A :class:`VariantFamily` builds the base
  model once and once per swept parameter, takes the exact differences, and assembles
  any number of variants as one product ``X0 + (p - p0) dX``. Geometry (distances,
  track widths, a user model's point coordinates) enters quadratically, so a family
  that sweeps it builds each variant with ``with_parameters`` and ``build_model``.
* **Responses.** One batched eigendecomposition of the stacked state matrices of the
  displacement-input realisation gives every variant's pole-residue form
  ``H(jw) = (Cy V) diag(1 / (jw - lambda)) (V^-1 B) + Dy + jw Ey``; the delayed sums of
  :mod:`ridelab.analysis._ride` are then batched products over ``(variant, frequency)``.
* **Grids.** The quadrature grid rule is evaluated for all variants at once
  (:func:`quadrature_grids`) and padded to a common length with zero weights. The first
  variant's grid is checked against ``quadrature_grid`` itself; should the two ever
  disagree (the rule changed), every variant gets ``quadrature_grid``'s own grid.

Variants whose eigenvectors are ill-conditioned (the pole-residue form is not trusted,
as in :func:`ridelab.analysis._frequency.pole_residue_form`) are evaluated by
:func:`ridelab.ride_metrics` itself. A variant with an undamped mode in the road band,
for which :func:`ridelab.ride_metrics` raises, has an infinite variance: the batch
reports ``inf`` for it, so that one design does not stop a sweep.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ModelError, ParameterError
from ..models._linear import LinearModel
from ..models._structure import Structure
from ..models._vehicle import Vehicle
from ..roads._wheel_inputs import input_lags
from ..standards.iso_8608 import N0, RoughnessSpectrum
from ._discrete import blas_one_thread, stacked_realisation
from ._frequency import EIGENVECTOR_CONDITION_LIMIT
from ._ride import (
    _GAUSS_NODES,
    _GAUSS_WEIGHTS,
    _GRADED_STEPS,
    _LEVELS,
    _LOG_GRADING,
    MAX_PANEL_LOG,
    MAX_PANEL_PHASE,
    UNDAMPED_RATIO,
    quadrature_grid,
    ride_outputs,
)

__all__ = ["RideMetricsBatch", "VariantFamily", "quadrature_grids", "ride_metrics_batch"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Vehicle parameter fields that enter the linear form linearly (affine families).
LINEAR_FIELDS = frozenset(
    {
        "mass",
        "pitch_inertia",
        "roll_inertia",
        "spring_rate",
        "damping",
        "unsprung_mass",
        "tire_rate",
        "tire_damping",
        "anti_roll_rate",
    }
)
#: Units of a user model's quantities that enter the linear form linearly.
LINEAR_UNITS = frozenset({"kg", "kg*m^2", "N/m", "N*s/m", "N*m/rad", "N*m*s/rad"})
#: The stacked arrays that are affine in the linear parameters.
_ARRAYS = ("M", "C", "K", "Kr", "Cr", "Dq", "Dv", "Da", "Er", "Erd", "gravity", "tire_k", "tire_a")


def _select(model: LinearModel, with_seat: LinearModel, outputs: Sequence[str]) -> dict:
    """Return the arrays of one built model that the ride metrics need (module notes)."""
    from ._nonlinear import gravity_loads

    chosen = [with_seat.channel(o) for o in outputs]
    gravity = gravity_loads(model)
    elements = {e.label: e for e in model.elements}
    corners = [label.removesuffix(".road") for label in model.inputs]
    tires = []
    for c in corners:
        element = with_seat.channel(f"{c}.tire_force").element
        if element not in elements:
            raise ModelError(f"{c}.tire_force is not the force of one of the model's elements")
        tires.append(elements[element])
    return {
        "M": model.M,
        "C": model.C,
        "K": model.K,
        "Kr": model.Kr,
        "Cr": model.Cr,
        "Dq": np.array([ch.displacement for ch in chosen]),
        "Dv": np.array([ch.velocity for ch in chosen]),
        "Da": np.array([ch.acceleration for ch in chosen]),
        "Er": np.array([ch.road for ch in chosen]),
        "Erd": np.array([ch.road_rate for ch in chosen]),
        "gravity": gravity,
        "tire_k": np.array([e.stiffness for e in tires]),
        "tire_a": np.array([e.coordinate_map for e in tires]),
        "lags": input_lags(model),
        "y": np.array([position[1] for position in model.input_positions]),
    }


@dataclass(frozen=True, eq=False)
class VariantFamily:
    """Variants of one vehicle or user model that differ in some parameters.

    Build one with :meth:`build`; :meth:`stack` assembles the matrices of any number of
    variants at once (module notes).

    Attributes
    ----------
    base
        The base :class:`~ridelab.Vehicle` or :class:`~ridelab.Structure`.
    names
        The varied parameters (dotted names, as ``base.parameters()``).
    base_values
        Their values in ``base`` [SI], ``(P,)``.
    affine
        True when every varied parameter enters the linear form linearly.
    seat
        ``(x, y)`` of the seat from the centre of mass [m], or None (the centre of mass).
    outputs
        The ride channels, in the order of :func:`ridelab.analysis._ride._ride_channels`.
    corners
        The corners (road inputs without ``.road``).
    coordinates
        The generalised coordinates.
    template
        The base model's template (``""`` for a user model).
    """

    base: Vehicle | Structure
    names: tuple[str, ...]
    base_values: FloatArray
    affine: bool
    seat: tuple[float, float] | None
    outputs: tuple[str, ...]
    corners: tuple[str, ...]
    coordinates: tuple[str, ...]
    template: str
    _origin: dict[str, FloatArray]
    _slopes: dict[str, FloatArray]

    @classmethod
    def build(
        cls,
        base: Vehicle | Structure,
        names: Sequence[str],
        *,
        seat: tuple[float, float] | None = None,
    ) -> VariantFamily:
        """Return the family of ``base`` varying the parameters ``names``.

        Parameters
        ----------
        base
            A vehicle or a user-defined model.
        names
            Parameter names, e.g. ``["front.damping", "rear.spring_rate"]``.
        seat
            Seat position ``(x, y)`` from the centre of mass [m]; the centre of mass if None.

        Returns
        -------
        VariantFamily

        Raises
        ------
        ParameterError
            For a name that is not a parameter of ``base`` (the closest are suggested).
        """
        from .._errors import did_you_mean

        names = tuple(names)
        known = base.parameters()
        for name in names:
            if name not in known:
                hint = did_you_mean(name, list(known), n=3, cutoff=0.5)
                raise ParameterError(name, f"is not a parameter of this model{hint}")
        if len(set(names)) != len(names):
            raise ParameterError("parameters", "a parameter is named twice")
        base_values = np.array([known[name] for name in names], dtype=float)
        affine = all(_is_linear(base, name) for name in names)
        model, with_seat, outputs = _built(base, {}, seat)
        origin = _select(model, with_seat, outputs)
        slopes: dict[str, FloatArray] = {}
        if affine and names:
            columns = []
            for name, value in zip(names, base_values, strict=True):
                # the family is affine, so any step is exact up to rounding: the value's own
                # size, but never a tiny one (a denormal step turns rounding into the slope)
                step = max(abs(value), 1.0)
                shifted = _select(*_built(base, {name: value + step}, seat)[:2], outputs)
                columns.append({k: (shifted[k] - origin[k]) / step for k in _ARRAYS})
            slopes = {k: np.stack([c[k] for c in columns]) for k in _ARRAYS}
        corners = tuple(label.removesuffix(".road") for label in model.inputs)
        return cls(
            base=base,
            names=names,
            base_values=base_values,
            affine=affine,
            seat=seat,
            outputs=tuple(outputs),
            corners=corners,
            coordinates=model.coordinates,
            template=model.template,
            _origin=origin,
            _slopes=slopes,
        )

    def model(self, values: ArrayLike) -> LinearModel:
        """Return the full :class:`~ridelab.LinearModel` of one variant (``values``: ``(P,)``)."""
        changes = dict(zip(self.names, np.asarray(values, dtype=float).tolist(), strict=True))
        return _built(self.base, changes, None)[0]

    def stack(self, values: ArrayLike) -> dict[str, FloatArray]:
        """Return the stacked matrices of the variants ``values`` ``(V, P)`` [SI].

        Returns
        -------
        dict
            ``M, C, K, Kr, Cr`` ``(V, n, n | m)``; the ride channels' rows ``Dq, Dv, Da``
            ``(V, p, n)`` and ``Er, Erd`` ``(V, p, m)``; ``gravity`` ``(V, n)``: the
            gravity loads [N]; ``tire_k`` ``(V, c)`` and ``tire_a`` ``(V, c, n)``: each
            corner's tyre (or ground) element's rate and deflection map; ``lags``
            ``(V, m)`` [m] and ``y`` ``(V, m)`` [m]: where the road inputs act.
        """
        values = np.atleast_2d(np.asarray(values, dtype=float))
        V = values.shape[0]
        if values.shape[1] != len(self.names):
            raise ParameterError("values", f"{values.shape[1]} columns for {len(self.names)}")
        if self.affine:
            delta = values - self.base_values
            stacked = {
                k: self._origin[k][None] + np.tensordot(delta, self._slopes[k], axes=1)
                if self.names
                else np.repeat(self._origin[k][None], V, axis=0)
                for k in _ARRAYS
            }
            for k in ("lags", "y"):
                stacked[k] = np.repeat(self._origin[k][None], V, axis=0)
            return stacked
        rows = []
        for row in values.tolist():
            changes = dict(zip(self.names, row, strict=True))
            model, with_seat, _ = _built(self.base, changes, self.seat)
            rows.append(_select(model, with_seat, self.outputs))
        return {k: np.stack([r[k] for r in rows]) for k in rows[0]}


def _is_linear(base: Vehicle | Structure, name: str) -> bool:
    if isinstance(base, Vehicle):
        return name.split(".", 1)[-1] in LINEAR_FIELDS
    units = {q.name: q.unit for q in base.quantities()}
    return units[name] in LINEAR_UNITS


def _built(
    base: Vehicle | Structure, changes: dict[str, float], seat: tuple[float, float] | None
) -> tuple[LinearModel, LinearModel, list[str]]:
    """Return the model of ``base`` with ``changes``, the model with its seat, and the outputs."""
    from ..models._templates import build_model

    varied = base.with_parameters(changes) if changes else base
    model = build_model(varied)
    with_seat, outputs = ride_outputs(model, seat)
    return model, with_seat, outputs


@lru_cache(maxsize=16)
def _weighting(name: str) -> tuple[tuple[FloatArray, ...], tuple[FloatArray, ...], ComplexArray]:
    """Return the even and odd parts of an ISO 2631-1 weighting's ``W(s)`` and its poles [rad/s].

    A polynomial ``c(s)`` on the imaginary axis is ``E(w^2) + j w O(w^2)`` with real
    polynomials ``E`` and ``O``, so ``|c(jw)|^2 = E^2 + w^2 O^2`` in real arithmetic.
    """
    from ..standards.iso_2631_1 import weighting as lookup

    num, den = lookup(name).analog()

    def parts(coefficients: ArrayLike) -> tuple[FloatArray, FloatArray]:
        c = np.asarray(coefficients, dtype=float)[::-1]  # lowest power first
        powers = np.arange(c.size)
        signs = np.where((powers // 2) % 2 == 0, 1.0, -1.0)  # j^k = (-1)^(k // 2) j^(k % 2)
        even, odd = (c * signs)[0::2], (c * signs)[1::2]
        return even[::-1].copy(), (odd[::-1].copy() if odd.size else np.zeros(1))

    return parts(num), parts(den), np.roots(np.asarray(den, dtype=float)).astype(complex)


def _weighting_squared_from_parts(name: str, frequency_hz: FloatArray) -> FloatArray:
    """Return ``|W(j 2 pi f)|^2`` of a weighting at any array of frequencies [Hz]."""
    (ne, no), (de, do), _ = _weighting(name)
    x = (2.0 * np.pi * frequency_hz) ** 2
    numerator = np.polyval(ne, x) ** 2 + x * np.polyval(no, x) ** 2
    return numerator / (np.polyval(de, x) ** 2 + x * np.polyval(do, x) ** 2)


def _state_space(s: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
    """Return the stacked displacement-input realisation of :meth:`VariantFamily.stack`."""
    return stacked_realisation(
        *(s[k] for k in ("M", "C", "K", "Kr", "Cr", "Dq", "Dv", "Da", "Er", "Erd"))
    )


@dataclass(frozen=True, eq=False)
class PoleResidueBatch:
    """The pole-residue forms of a batch of variants (see ``PoleResidueForm``).

    Attributes
    ----------
    eigenvalues
        ``(V, 2n)`` [rad/s].
    left, right
        ``V^-1 B`` ``(V, 2n, m)`` and ``Cy V`` ``(V, p, 2n)``.
    Dy, Ey
        ``(V, p, m)``.
    trusted
        ``(V,)``: eigenvectors well enough conditioned for the form.
    """

    eigenvalues: ComplexArray
    left: ComplexArray
    right: ComplexArray
    Dy: FloatArray
    Ey: FloatArray
    trusted: NDArray[np.bool_]


def pole_residue_batch(stacked: Mapping[str, FloatArray]) -> PoleResidueBatch:
    """Return the pole-residue forms of stacked variants (:meth:`VariantFamily.stack`)."""
    system = _state_space(stacked)
    eigenvalues, vectors = np.linalg.eig(system["A"])
    V = vectors.shape[0]
    inverse = np.full_like(vectors, np.nan)
    try:
        inverse = np.linalg.inv(vectors)
    except np.linalg.LinAlgError:  # some variant is defective: invert one by one
        for v in range(V):
            try:
                inverse[v] = np.linalg.inv(vectors[v])
            except np.linalg.LinAlgError:
                pass
    condition = np.abs(vectors).sum(axis=1).max(axis=1) * np.abs(inverse).sum(axis=1).max(axis=1)
    trusted = np.isfinite(condition) & (condition < EIGENVECTOR_CONDITION_LIMIT)
    return PoleResidueBatch(
        eigenvalues=eigenvalues,
        left=inverse @ system["B"],
        right=system["Cy"] @ vectors,
        Dy=system["Dy"],
        Ey=system["Ey"],
        trusted=trusted,
    )


def quadrature_grids(
    poles: ArrayLike, low: float, high: float, lag: ArrayLike = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Return :func:`~ridelab.analysis._ride.quadrature_grid` for many pole sets at once.

    Parameters
    ----------
    poles
        ``(V, P)`` poles [rad/s] of each variant's integrand.
    low, high
        Band [Hz].
    lag
        Largest delay difference [s], a scalar or ``(V,)``.

    Returns
    -------
    nodes, weights
        ``(V, K)`` each, ``K`` the longest grid; each shorter grid is padded at its end
        with weights 0 (and nodes at the band's top).

    Examples
    --------
    >>> poles = np.array([[-1.0 + 10.0j], [-0.5 + 20.0j]])
    >>> f, w = quadrature_grids(poles, 0.1, 10.0)
    >>> f0, w0 = quadrature_grid(poles[0], 0.1, 10.0)
    >>> bool(np.allclose(f[0, : f0.size], f0, rtol=1e-14))
    True
    """
    poles = np.atleast_2d(np.asarray(poles, dtype=complex))
    V = poles.shape[0]
    lag = np.broadcast_to(np.asarray(lag, dtype=float), (V,))
    u_low, u_high = math.log(low), math.log(high)
    magnitude = np.abs(poles)
    upper = poles.imag > 0
    safe = np.where(upper, magnitude, 1.0)
    offset = np.maximum(np.arcsin(np.where(upper, np.abs(poles.real) / safe, 0.0)), UNDAMPED_RATIO)
    graded = upper & (offset < MAX_PANEL_LOG)
    centre = np.log(safe / (2.0 * math.pi))
    reach = np.maximum(np.abs(centre - u_low), np.abs(centre - u_high))
    with np.errstate(divide="ignore", invalid="ignore"):
        # int() of the scalar rule truncates toward zero: trunc, not floor
        level = np.trunc(np.log(reach / offset) / _LOG_GRADING) + 2
    levels = np.minimum(np.max(np.where(graded, level, 1), axis=1, initial=1), _LEVELS)
    levels = levels.astype(int)
    count = 2 * int(levels.max()) + 1
    steps = _GRADED_STEPS[:count]
    points = centre[:, :, None] + offset[:, :, None] * steps  # (V, P, S)
    used = graded[:, :, None] & (np.arange(count) < (2 * levels + 1)[:, None, None])
    # unused points go onto the band's bottom, where they leave empty panels, as the
    # scalar rule's clipped points do
    points = np.where(used, np.clip(points, u_low, u_high), u_low).reshape(V, -1)
    ends = np.broadcast_to(np.array([u_low, u_high]), (V, 2))
    edges = np.sort(np.concatenate([ends, points], axis=1), axis=1)
    width = np.diff(edges, axis=1)
    allowed = np.full_like(width, MAX_PANEL_LOG)
    delayed = lag > 0
    if np.any(delayed):
        with np.errstate(divide="ignore"):
            phase = MAX_PANEL_PHASE / (2.0 * math.pi * lag[:, None]) / np.exp(edges[:, 1:])
        allowed = np.where(delayed[:, None], np.minimum(MAX_PANEL_LOG, phase), allowed)
    parts = np.ceil(width / allowed).astype(int)  # (V, E)
    sub_width = width / np.maximum(parts, 1)
    per_row = parts.sum(axis=1)
    longest = int(per_row.max())
    flat = np.repeat(sub_width.ravel(), parts.ravel())
    rows = np.repeat(np.arange(V), per_row)
    starts = np.concatenate([[0], np.cumsum(per_row)[:-1]])
    columns = np.arange(flat.size) - np.repeat(starts, per_row)
    sub = np.zeros((V, longest))
    sub[rows, columns] = flat
    half = 0.5 * sub
    # a row-wise cumulative sum over the same values in the same order as the scalar rule
    middle = (u_low - half) + np.cumsum(sub, axis=1)
    nodes = np.exp(middle[:, :, None] + half[:, :, None] * _GAUSS_NODES).reshape(V, -1)
    weights = (half[:, :, None] * _GAUSS_WEIGHTS).reshape(V, -1) * nodes
    return nodes, weights


def _grids(
    poles: ComplexArray, low: float, high: float, lag: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Return the grids of :func:`quadrature_grids`, checked against the scalar rule."""
    nodes, weights = quadrature_grids(poles, low, high, lag)
    f0, w0 = quadrature_grid(poles[0], low, high, float(lag[0]))
    K = f0.size
    same = (
        K <= nodes.shape[1]
        and np.all(weights[0, K:] == 0)
        and np.allclose(nodes[0, :K], f0, rtol=1e-12, atol=0)
        and np.allclose(weights[0, :K], w0, rtol=1e-12, atol=0)
    )
    if same:
        return nodes, weights
    # the scalar rule changed: take its own grid for every variant
    grids = [quadrature_grid(p, low, high, float(t)) for p, t in zip(poles, lag, strict=True)]
    longest = max(f.size for f, _ in grids)
    nodes = np.full((poles.shape[0], longest), high)
    weights = np.zeros((poles.shape[0], longest))
    for v, (f, w) in enumerate(grids):
        nodes[v, : f.size], weights[v, : f.size] = f, w
    return nodes, weights


@dataclass(frozen=True, eq=False)
class RideMetricsBatch:
    """Ride metrics of ``V`` variants at ``S`` speeds, the figures of :class:`~ridelab.RideMetrics`.

    Attributes
    ----------
    speeds
        ``(S,)`` [m/s].
    corners
        Corner names, in the order of the last axis of the per-corner arrays.
    body_acceleration_rms, weighted_acceleration_rms
        ``(V, S)`` [m/s^2].
    suspension_travel_rms
        ``(V, S, c)`` [m].
    travel_ratio
        ``(V, S, c)`` [-], when an available travel was given, else None.
    dynamic_tire_load_ratio_rms
        ``(V, S, c)`` [-].
    weighting
        The ISO 2631-1 weighting.
    """

    speeds: FloatArray
    corners: tuple[str, ...]
    body_acceleration_rms: FloatArray
    weighted_acceleration_rms: FloatArray
    suspension_travel_rms: FloatArray
    travel_ratio: FloatArray | None
    dynamic_tire_load_ratio_rms: FloatArray
    weighting: str

    def columns(self) -> dict[str, FloatArray]:
        """Return every metric as ``(V, S)`` arrays by name (``"suspension_travel_rms.front"``).

        Returns
        -------
        dict
        """
        data = {
            "body_acceleration_rms": self.body_acceleration_rms,
            "weighted_acceleration_rms": self.weighted_acceleration_rms,
        }
        per_corner = {
            "suspension_travel_rms": self.suspension_travel_rms,
            "travel_ratio": self.travel_ratio,
            "dynamic_tire_load_ratio_rms": self.dynamic_tire_load_ratio_rms,
        }
        for name, values in per_corner.items():
            if values is None:
                continue
            for i, corner in enumerate(self.corners):
                data[f"{name}.{corner}"] = values[:, :, i]
        return data


def ride_metrics_batch(
    base: Vehicle | Structure,
    parameters: Mapping[str, ArrayLike],
    spectrum: RoughnessSpectrum,
    speeds: float | Sequence[float],
    *,
    seat: tuple[float, float] | None = None,
    travel: float | None = None,
    weighting: str = "Wk",
    tracks: str = "identical",
) -> RideMetricsBatch:
    """Return the ride metrics of many variants of ``base`` at several speeds at once.

    Design by design the numbers of :func:`ridelab.ride_metrics` on
    ``build_model(base.with_parameters(...))`` (module notes).

    Parameters
    ----------
    base
        The vehicle or user-defined model.
    parameters
        The varied parameters [SI] by name, each ``(V,)``.
    spectrum
        The road's roughness.
    speeds
        Forward speeds [m/s], > 0.
    seat, travel, weighting, tracks
        As :func:`ridelab.ride_metrics`.

    Returns
    -------
    RideMetricsBatch

    Examples
    --------
    >>> import ridelab
    >>> from ridelab.standards.iso_8608 import class_spectrum
    >>> car = ridelab.load_vehicle("ctms-bus")
    >>> batch = ride_metrics_batch(
    ...     car, {"wheel.damping": [2e4, 4e4]}, class_spectrum("C"), [10.0, 20.0]
    ... )
    >>> batch.weighted_acceleration_rms.shape
    (2, 2)
    """
    names = list(parameters)
    columns = [np.atleast_1d(np.asarray(parameters[n], dtype=float)) for n in names]
    if not columns:
        raise ParameterError("parameters", "name at least one parameter to vary")
    lengths = {c.size for c in columns}
    if len(lengths) != 1:
        raise ParameterError("parameters", "every parameter needs the same number of values")
    family = VariantFamily.build(base, names, seat=seat)
    return evaluate_ride(
        family,
        np.stack(columns, axis=1),
        spectrum,
        np.atleast_1d(np.asarray(speeds, dtype=float)),
        travel=travel,
        weighting=weighting,
        tracks=tracks,
    )


def evaluate_ride(
    family: VariantFamily,
    values: ArrayLike,
    spectrum: RoughnessSpectrum,
    speeds: ArrayLike,
    *,
    travel: float | None = None,
    weighting: str = "Wk",
    tracks: str = "identical",
    stacked: Mapping[str, FloatArray] | None = None,
    forms: PoleResidueBatch | None = None,
) -> RideMetricsBatch:
    """Return the ride metrics of the variants ``values`` ``(V, P)`` of a family.

    ``stacked`` and ``forms`` (from :meth:`VariantFamily.stack` and
    :func:`pole_residue_batch`) may be passed when the caller has them already (a sweep
    also needs the modes). Parameters otherwise as :func:`ride_metrics_batch`.

    Returns
    -------
    RideMetricsBatch
    """
    from ..standards.iso_2631_1 import weighting as lookup
    from ._ride import TRACKS

    values = np.atleast_2d(np.asarray(values, dtype=float))
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    for speed in speeds:
        if not (np.isfinite(speed) and speed > 0):
            raise ParameterError("speed", f"{speed:g} m/s must be positive")
    if travel is not None and not (np.isfinite(travel) and travel > 0):
        raise ParameterError("travel", f"{travel:g} m must be positive")
    if tracks not in TRACKS:
        raise ParameterError("tracks", f"{tracks!r}: expected identical, independent or correlated")
    lookup(weighting)  # an unknown weighting fails here, before any work
    with blas_one_thread():
        if stacked is None:
            stacked = family.stack(values)
        if forms is None:
            forms = pole_residue_batch(stacked)
        V, c = values.shape[0], len(family.corners)
        static = _static_tire_loads(stacked)  # (V, c)
        rms = np.empty((V, speeds.size, 1 + 2 * c))
        weighted = np.empty((V, speeds.size))
        for s, speed in enumerate(speeds):
            rms[:, s], weighted[:, s] = _ride_rms(
                forms, stacked, spectrum, float(speed), weighting, tracks
            )
    untrusted = np.flatnonzero(~forms.trusted)
    if untrusted.size:
        from ._ride import ride_metrics

        for v in untrusted.tolist():
            model = family.model(values[v])
            for s, speed in enumerate(speeds):
                try:
                    m = ride_metrics(
                        model,
                        spectrum,
                        float(speed),
                        seat=family.seat,
                        weighting=weighting,
                        tracks=tracks,
                    )
                except ModelError:  # an undamped mode in the band: infinite variance
                    rms[v, s], weighted[v, s] = np.inf, np.inf
                    continue
                rms[v, s, 0] = m.body_acceleration_rms
                rms[v, s, 1 : 1 + c] = [m.suspension_travel_rms[k] for k in family.corners]
                rms[v, s, 1 + c :] = [
                    m.dynamic_tire_load_ratio_rms[k] * static[v, i]
                    for i, k in enumerate(family.corners)
                ]
                weighted[v, s] = m.weighted_acceleration_rms
    travel_rms = rms[:, :, 1 : 1 + c]
    return RideMetricsBatch(
        speeds=speeds,
        corners=family.corners,
        body_acceleration_rms=rms[:, :, 0],
        weighted_acceleration_rms=weighted,
        suspension_travel_rms=travel_rms,
        travel_ratio=travel_rms / travel if travel else None,
        dynamic_tire_load_ratio_rms=rms[:, :, 1 + c :] / static[:, None, :],
        weighting=weighting,
    )


def _static_tire_loads(stacked: Mapping[str, FloatArray]) -> FloatArray:
    """Return each corner's static tyre (or ground) force [N], ``(V, c)``, as ``static_forces``."""
    try:
        q_static = np.linalg.solve(stacked["K"], stacked["gravity"][..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise ModelError("static loads need a stiffness matrix without rigid-body modes") from None
    return stacked["tire_k"] * np.einsum("vcn,vn->vc", stacked["tire_a"], q_static)


def _ride_rms(
    forms: PoleResidueBatch,
    stacked: Mapping[str, FloatArray],
    spectrum: RoughnessSpectrum,
    speed: float,
    weighting: str,
    tracks: str,
) -> tuple[FloatArray, FloatArray]:
    """Return the RMS of each ride channel ``(V, p)`` and the weighted RMS ``(V,)`` at a speed.

    One track (or identical tracks): the grid of each variant is made, and the PSDs
    integrated over it, in one compiled pass (:func:`_fused_moments`), once the grid rule
    is checked on the first variant. Otherwise the grids are made by
    :func:`quadrature_grids`, the coherence by NumPy, and the integration compiled
    (:func:`_moments`).
    """
    from ..roads._random import isotropic_coherence

    lam = forms.eigenvalues
    V = lam.shape[0]
    low, high = spectrum.n_min * speed, spectrum.n_max * speed
    tau = stacked["lags"] / speed  # (V, m)
    lag = tau.max(axis=1) - tau.min(axis=1)
    # an undamped mode in the band (ride_metrics raises): infinite variance
    magnitude = np.abs(lam)
    natural = magnitude / (2.0 * np.pi)
    undamped = np.any(
        (lam.imag > 0)
        & (-lam.real <= UNDAMPED_RATIO * magnitude)
        & (natural >= low)
        & (natural <= high),
        axis=1,
    )
    *even_odd, weighting_poles = _weighting(weighting)
    poles = np.concatenate([lam, np.broadcast_to(weighting_poles, (V, weighting_poles.size))], 1)
    poles = np.ascontiguousarray(poles)
    y = stacked["y"]
    two_track = tracks != "identical" and bool(np.any(y > 0) and np.any(y < 0))
    mean_square = np.zeros((V, forms.right.shape[1]))
    weighted = np.zeros(V)
    (ne, no), (de, do) = even_odd
    arrays = (
        np.ascontiguousarray(tau),
        np.ascontiguousarray(lam),
        np.ascontiguousarray(forms.left),
        np.ascontiguousarray(forms.right),
        np.ascontiguousarray(forms.Dy),
        np.ascontiguousarray(forms.Ey),
    )
    if not two_track and _grid_rule_holds(poles[0], low, high, float(lag[0])):
        # dgeev returns a complex pair as adjacent exact conjugates, the one with Im > 0
        # first: 1 marks such a first, -1 its partner, 0 a real (or unpaired) eigenvalue
        first = (lam[:, :-1].imag > 0) & (lam[:, 1:] == np.conj(lam[:, :-1]))
        kind = np.zeros(lam.shape, dtype=np.int8)
        kind[:, :-1][first] = 1
        kind[:, 1:][first] = -1
        _fused_moments(
            poles,
            low,
            high,
            np.ascontiguousarray(lag),
            speed,
            np.array([spectrum.gd0, spectrum.waviness, spectrum.n_min, spectrum.n_max, N0]),
            ne,
            no,
            de,
            do,
            _GRID_CONSTANTS,
            _GAUSS_NODES,
            _GAUSS_WEIGHTS,
            _GRADED_STEPS,
            kind,
            *arrays,
            mean_square,
            weighted,
        )
    else:
        f, weights = _grids(poles, low, high, lag)
        n = f / speed
        road = spectrum.psd(n) / speed  # temporal PSD at each tyre [m^2/Hz]
        if two_track:
            # the delayed sums of ridelab.analysis._ride: all tyres, the left ones, the right
            groups = np.stack([np.ones_like(y), y > 0, y < 0], axis=1).astype(float)
            width = np.max(y, axis=1) - np.min(y, axis=1)
            gamma = (
                np.zeros_like(n)
                if tracks == "independent"
                else isotropic_coherence(n, width[:, None], spectrum.waviness)
            )
        else:
            groups = np.ones((V, 1, y.shape[1]))
            gamma = np.ones_like(n)
        _moments(
            np.ascontiguousarray(2.0 * np.pi * f),
            np.ascontiguousarray(weights),
            np.ascontiguousarray(road * _weighting_squared_from_parts(weighting, f)),
            np.ascontiguousarray(road),
            np.ascontiguousarray(gamma),
            np.ascontiguousarray(groups),
            *arrays,
            mean_square,
            weighted,
        )
    rms = np.sqrt(mean_square)
    weighted = np.sqrt(weighted)
    rms[undamped], weighted[undamped] = np.inf, np.inf
    return rms, weighted


#: ``MAX_PANEL_LOG, MAX_PANEL_PHASE, UNDAMPED_RATIO, log(GRADING), levels`` for the kernels.
_GRID_CONSTANTS = np.array(
    [MAX_PANEL_LOG, MAX_PANEL_PHASE, UNDAMPED_RATIO, _LOG_GRADING, float(_LEVELS)]
)


def _grid_rule_holds(poles: ComplexArray, low: float, high: float, lag: float) -> bool:
    """Tell whether the compiled grid (:func:`_grid`) is ``quadrature_grid``'s, on one variant."""
    nodes, weights = _grid(
        poles, low, high, lag, _GRID_CONSTANTS, _GAUSS_NODES, _GAUSS_WEIGHTS, _GRADED_STEPS
    )
    f0, w0 = quadrature_grid(poles, low, high, lag)
    return bool(
        f0.size == nodes.size
        and np.allclose(nodes, f0, rtol=1e-12, atol=0)
        and np.allclose(weights, w0, rtol=1e-12, atol=0)
    )


@numba.njit(cache=True, nogil=True)
def _grid(poles, low, high, lag, constants, gauss_x, gauss_w, graded_steps):  # pragma: no cover
    """Return :func:`~ridelab.analysis._ride.quadrature_grid`'s nodes and weights, compiled.

    The same operations in the same order, one variant at a time (``poles`` ``(P,)``).
    """
    max_log, max_phase, undamped, log_grading = (
        constants[0],
        constants[1],
        constants[2],
        constants[3],
    )
    max_levels = int(constants[4])
    u_low, u_high = math.log(low), math.log(high)
    P = poles.size
    centres = np.empty(P)
    offsets = np.empty(P)
    count = 0
    levels = 1
    for i in range(P):
        pole = poles[i]
        if pole.imag <= 0:
            continue
        magnitude = abs(pole)
        offset = max(math.asin(abs(pole.real) / magnitude), undamped)
        if offset < max_log:
            centre = math.log(magnitude / (2.0 * math.pi))
            reach = max(abs(centre - u_low), abs(centre - u_high))
            levels = max(levels, int(math.log(reach / offset) / log_grading) + 2)
            centres[count] = centre
            offsets[count] = offset
            count += 1
    S = 2 * min(levels, max_levels) + 1
    edges = np.empty(2 + count * S)
    edges[0] = u_low
    edges[1] = u_high
    e = 2
    for i in range(count):
        for k in range(S):
            edges[e] = min(max(centres[i] + offsets[i] * graded_steps[k], u_low), u_high)
            e += 1
    edges.sort()
    E = edges.size - 1
    parts = np.empty(E, dtype=np.int64)
    total = 0
    for e in range(E):
        allowed = max_log
        if lag > 0:
            allowed = min(allowed, max_phase / (2.0 * math.pi * lag) / math.exp(edges[e + 1]))
        parts[e] = math.ceil((edges[e + 1] - edges[e]) / allowed)
        total += parts[e]
    G = gauss_x.size
    nodes = np.empty(total * G)
    weights = np.empty(total * G)
    position = 0.0  # the running sum of the parts' widths (the scalar rule's cumsum)
    k = 0
    for e in range(E):
        sub = (edges[e + 1] - edges[e]) / max(parts[e], 1)
        half = 0.5 * sub
        for _ in range(parts[e]):
            position += sub
            middle = (u_low - half) + position
            for g in range(G):
                node = math.exp(middle + half * gauss_x[g])
                nodes[k] = node
                weights[k] = half * gauss_w[g] * node
                k += 1
    return nodes, weights


@numba.njit(cache=True, nogil=True, inline="always")
def _polyval(coefficients, x):  # pragma: no cover - compiled
    acc = 0.0
    for c in coefficients:
        acc = acc * x + c
    return acc


@numba.njit(cache=True, nogil=True, fastmath=True)
def _fused_moments(
    poles,
    low,
    high,
    lag,
    speed,
    road_constants,
    ne,
    no,
    de,
    do,
    constants,
    gauss_x,
    gauss_w,
    graded_steps,
    kind,
    tau,
    lam,
    left,
    right,
    Dy,
    Ey,
    ms,
    aw,
):  # pragma: no cover - compiled
    """:func:`_moments` on one track, making each variant's grid (:func:`_grid`) as it goes.

    The road's temporal PSD ``Gd(f / V) / V`` with ``Gd(n) = gd0 (n / n0)^-w`` in the band
    (``road_constants``: ``gd0, w, n_min, n_max, n0``, as ``RoughnessSpectrum.psd``) and
    ``|W|^2 = (E_n^2 + x O_n^2) / (E_d^2 + x O_d^2)``, ``x = w^2``, are evaluated at each
    node; nothing of the size of the grids outlives a variant.

    A conjugate pair of eigenvalues (``kind`` 1 for the first, -1 for its partner) has
    conjugate residue factors, ``left`` and ``right`` of the partner the conjugates of the
    first's: with ``mu, mu'`` the pair's modal terms,
    ``right mu + conj(right) mu' = X (u + u') - Y (v - v') + j (X (v + v') + Y (u - u'))``
    (``right = X + jY``, ``mu = u + jv``) costs half the products of two terms, and
    ``left . e`` and ``conj(left) . e`` come from the same four real dot products.
    """
    gd0, waviness, n_min, n_max, n0 = (
        road_constants[0],
        road_constants[1],
        road_constants[2],
        road_constants[3],
        road_constants[4],
    )
    V = lam.shape[0]
    m = tau.shape[1]
    R = lam.shape[1]
    P = right.shape[1]
    cosines = np.empty(m)
    sines = np.empty(m)
    terms = np.empty((R, 4))
    for v in range(V):
        nodes, weights = _grid(
            poles[v], low, high, lag[v], constants, gauss_x, gauss_w, graded_steps
        )
        for k in range(nodes.size):
            f = nodes[k]
            n = f / speed
            if n < n_min or n > n_max:
                continue
            road = gd0 * (n / n0) ** (-waviness) / speed
            w = 2.0 * np.pi * f
            x = w * w
            num = _polyval(ne, x) ** 2 + x * _polyval(no, x) ** 2
            den = _polyval(de, x) ** 2 + x * _polyval(do, x) ** 2
            weight = weights[k] * road
            for j in range(m):
                angle = -w * tau[v, j]
                cosines[j] = math.cos(angle)
                sines[j] = math.sin(angle)
            for r in range(R):
                which = kind[v, r]
                if which < 0:
                    continue
                pole = lam[v, r]
                a = -pole.real
                ac = 0.0
                bs = 0.0
                as_ = 0.0
                bc = 0.0
                for j in range(m):
                    lr, li = left[v, r, j].real, left[v, r, j].imag
                    ac += lr * cosines[j]
                    bs += li * sines[j]
                    as_ += lr * sines[j]
                    bc += li * cosines[j]
                # mu = (left . e) / (jw - lam), the division as conj / |.|^2
                b = w - pole.imag
                scale = 1.0 / (a * a + b * b)
                gr, gi = ac - bs, as_ + bc
                u = (gr * a + gi * b) * scale
                vv = (gi * a - gr * b) * scale
                if which == 1:  # the partner: conj(left) . e / (jw - conj(lam))
                    b2 = w + pole.imag
                    scale2 = 1.0 / (a * a + b2 * b2)
                    hr, hi = ac + bs, as_ - bc
                    u2 = (hr * a + hi * b2) * scale2
                    v2 = (hi * a - hr * b2) * scale2
                    terms[r, 0] = u + u2
                    terms[r, 1] = vv - v2
                    terms[r, 2] = vv + v2
                    terms[r, 3] = u - u2
                else:
                    terms[r, 0] = u
                    terms[r, 1] = vv
                    terms[r, 2] = vv
                    terms[r, 3] = u
            for p in range(P):
                re = 0.0
                im = 0.0
                for r in range(R):
                    if kind[v, r] < 0:
                        continue
                    X, Y = right[v, p, r].real, right[v, p, r].imag
                    re += X * terms[r, 0] - Y * terms[r, 1]
                    im += X * terms[r, 2] + Y * terms[r, 3]
                for j in range(m):
                    # (Dy + jw Ey) e_j
                    d, e = Dy[v, p, j], w * Ey[v, p, j]
                    re += d * cosines[j] - e * sines[j]
                    im += d * sines[j] + e * cosines[j]
                value = re * re + im * im
                ms[v, p] += weight * value
                if p == 0:
                    aw[v] += weight * (num / den) * value


@numba.njit(cache=True, nogil=True, fastmath=False)
def _moments(
    omega, weights, weighted_road, road, gamma, groups, tau, lam, left, right, Dy, Ey, ms, aw
):  # pragma: no cover - compiled
    """Accumulate the quadratures of the output PSDs of every variant, in one pass.

    For variant ``v`` at node ``k`` (``jw = j omega[v, k]``): the phasors
    ``e_j = exp(-jw tau[v, j])``, for each tyre group ``g`` the delayed sums
    ``T_gp = sum_r right[p, r] (sum_j left[r, j] e_j G_gj) / (jw - lam_r)
    + sum_j (Dy + jw Ey)[p, j] e_j G_gj``, and the PSD
    ``S_p = road (|T_0p|^2 - 2 (1 - gamma) Re(T_1p conj T_2p))`` (the second term only with
    three groups). ``ms[v, p] += weights S_p`` and ``aw[v] += weights |W|^2 S_0``
    (``weighted_road`` holds ``road |W|^2``). Nothing of size ``(V, K, ...)`` is stored.

    Parameters
    ----------
    omega, weights, weighted_road, road, gamma : (V, K) float64
    groups : (V, G, m) float64
    tau : (V, m) float64
    lam : (V, R) complex128
    left : (V, R, m) complex128
    right : (V, p, R) complex128
    Dy, Ey : (V, p, m) float64
    ms : (V, p) float64, accumulated
    aw : (V,) float64, accumulated
    """
    V, K = omega.shape
    m = tau.shape[1]
    G = groups.shape[1]
    R = lam.shape[1]
    P = right.shape[1]
    phase = np.empty(m, dtype=np.complex128)
    mixed = np.empty(m, dtype=np.complex128)
    modal = np.empty(R, dtype=np.complex128)
    sums = np.empty((G, P), dtype=np.complex128)
    for v in range(V):
        for k in range(K):
            weight = weights[v, k]
            if weight == 0.0:
                continue
            w = omega[v, k]
            jw = 1j * w
            for j in range(m):
                angle = -w * tau[v, j]
                phase[j] = complex(np.cos(angle), np.sin(angle))
            for g in range(G):
                for j in range(m):
                    mixed[j] = phase[j] * groups[v, g, j]
                for r in range(R):
                    acc = 0j
                    for j in range(m):
                        acc += left[v, r, j] * mixed[j]
                    modal[r] = acc / (jw - lam[v, r])
                for p in range(P):
                    acc = 0j
                    for r in range(R):
                        acc += right[v, p, r] * modal[r]
                    for j in range(m):
                        acc += (Dy[v, p, j] + jw * Ey[v, p, j]) * mixed[j]
                    sums[g, p] = acc
            for p in range(P):
                t = sums[0, p]
                value = t.real * t.real + t.imag * t.imag
                if G == 3:
                    cross = sums[1, p] * np.conj(sums[2, p])
                    value -= 2.0 * (1.0 - gamma[v, k]) * cross.real
                ms[v, p] += weight * road[v, k] * value
                if p == 0:
                    aw[v] += weight * weighted_road[v, k] * value


def modal_metrics(forms: PoleResidueBatch, n_modes: int) -> dict[str, FloatArray]:
    """Return the natural frequencies [Hz] and damping ratios [-] of each variant's modes.

    The oscillatory modes (eigenvalue pairs, the one with positive imaginary part) are
    numbered by ascending natural frequency, ``mode1`` the lowest; a variant with fewer
    oscillatory modes (some overdamped) has NaN in the columns it lacks.

    Parameters
    ----------
    forms
        From :func:`pole_residue_batch`.
    n_modes
        Number of columns of each kind (the number of coordinates).

    Returns
    -------
    dict
        ``"mode<k>.frequency_hz"`` and ``"mode<k>.damping_ratio"``, each ``(V,)``.
    """
    lam = forms.eigenvalues
    magnitude = np.abs(lam)
    oscillatory = lam.imag > 0
    natural = np.where(oscillatory, magnitude / (2.0 * np.pi), np.inf)
    order = np.argsort(natural, axis=1)[:, :n_modes]
    natural = np.take_along_axis(natural, order, axis=1)
    zeta = np.take_along_axis(-lam.real / np.where(magnitude > 0, magnitude, 1.0), order, axis=1)
    missing = ~np.isfinite(natural)
    natural[missing], zeta[missing] = np.nan, np.nan
    data = {}
    for k in range(n_modes):
        data[f"mode{k + 1}.frequency_hz"] = natural[:, k]
        data[f"mode{k + 1}.damping_ratio"] = zeta[:, k]
    return data
