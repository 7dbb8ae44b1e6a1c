"""Ride metrics of many parameter variants of one model, vectorised across the variants.

The frequency-domain ride metrics of :func:`ridelab.ride_metrics` for a batch of
designs: the same computation (:func:`ridelab.analysis._ride.ride_moments`), on a stack
of variants instead of a stack of one. What a batch adds is the assembly:

* ``M, C, K, Kr, Cr``, the channels' rows and the gravity loads are affine in masses,
  inertias, spring rates and damping coefficients (Lagrange's sums ``sum_e k_e a_e a_e^T``
  of the linear form). A :class:`VariantFamily` builds the base model once and once per
  swept parameter, takes the exact differences, and assembles any number of variants as
  one product ``X0 + (p - p0) dX``, a :class:`~ridelab.models.LinearStack`. Geometry
  (distances, track widths, a user model's point coordinates) enters quadratically, so a
  family that sweeps it builds each variant with ``with_parameters`` and ``build_model``.

A variant with an undamped mode in the road band, for which :func:`ridelab.ride_metrics`
raises, has an infinite variance: the batch reports ``inf`` for it, so that one design
does not stop a sweep.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ParameterError
from ..models._linear import LinearModel
from ..models._stack import SECOND_ORDER_FIELDS, LinearStack
from ..models._structure import Structure
from ..models._templates import build_model, linear_parameters
from ..models._vehicle import Vehicle
from ..standards.iso_2631_1 import weighting as lookup
from ..standards.iso_8608 import RoughnessSpectrum
from ._discrete import blas_one_thread
from ._frequency import PoleResidueForm, pole_residue_form
from ._ride import RideMetricsBatch, check_road_scenario, check_travel, ride_moments, ride_outputs

__all__ = ["VariantFamily", "evaluate_ride", "ride_metrics_batch"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class VariantFamily:
    """Variants of one vehicle or user model that differ in some parameters.

    Build one with :meth:`build`; :meth:`stack` assembles the linear forms of any number
    of variants at once (module notes).

    Attributes
    ----------
    base
        The base :class:`~ridelab.Vehicle` or :class:`~ridelab.Structure`.
    names
        The varied parameters, by any name ``base.resolve`` takes (``front.damping``,
        ``front.damping_per_wheel``).
    base_values
        Their values in ``base`` [SI], ``(P,)``.
    affine
        True when every varied parameter enters the linear form linearly.
    seat
        ``(x, y)`` of the seat from the centre of mass [m], or None (the centre of mass).
    outputs
        The stacked channels: by default the ride channels, in the order of
        :func:`ridelab.analysis._ride.ride_outputs`.
    corners
        The corners (road inputs without ``.road``).
    template
        The base model's template (``""`` for a user model).
    origin
        The base model with its seat, stacked on ``outputs`` (a batch of one).
    slopes
        For an affine family, the derivatives of ``origin``'s second-order arrays by each
        varied parameter, each array flattened and all side by side, ``(P, total)``: a
        stack of variants is then one product; else None.
    """

    base: Vehicle | Structure
    names: tuple[str, ...]
    base_values: FloatArray
    affine: bool
    seat: tuple[float, float] | None
    outputs: tuple[str, ...]
    corners: tuple[str, ...]
    template: str
    origin: LinearStack
    slopes: FloatArray | None

    @classmethod
    def build(
        cls,
        base: Vehicle | Structure,
        names: Sequence[str],
        *,
        seat: tuple[float, float] | None = None,
        outputs: Sequence[str] | None = None,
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
        outputs
            The channels to stack (of the model with its seat); the ride channels
            (:func:`ridelab.analysis._ride.ride_outputs`) if None, none for ``()``.

        Returns
        -------
        VariantFamily

        Raises
        ------
        ParameterError
            For a name that is not a parameter of ``base`` (the closest are suggested).
        """
        names = tuple(names)
        keys = [base.resolve(name)[0] for name in names]  # an unknown name fails here
        if len(set(keys)) != len(keys):
            raise ParameterError("parameters", "a parameter is named twice")
        base_values = np.array([base.parameter(name) for name in names], dtype=float)
        affine = set(keys) <= linear_parameters(base)
        model, origin = _ride_stack(base, {}, seat, outputs)
        slopes = None
        if affine and names:
            rows = []
            for name, value in zip(names, base_values, strict=True):
                # the family is affine, so any step is exact up to rounding: the value's own
                # size, but never a tiny one (a denormal step turns rounding into the slope)
                step = max(abs(value), 1.0)
                shifted = _ride_stack(base, {name: value + step}, seat, origin.outputs)[1]
                rows.append((_flat(shifted) - _flat(origin)) / step)
            slopes = np.stack(rows)
        return cls(
            base=base,
            names=names,
            base_values=base_values,
            affine=affine,
            seat=seat,
            outputs=origin.outputs,
            corners=tuple(label.removesuffix(".road") for label in model.inputs),
            template=model.template,
            origin=origin,
            slopes=slopes,
        )

    @property
    def origin_size(self) -> int:
        """Return the number of entries of the second-order arrays of one variant."""
        return sum(getattr(self.origin, f)[0].size for f in SECOND_ORDER_FIELDS)

    def model(self, values: ArrayLike) -> LinearModel:
        """Return the full :class:`~ridelab.LinearModel` of one variant (``values``: ``(P,)``)."""
        changes = dict(zip(self.names, np.asarray(values, dtype=float).tolist(), strict=True))
        return build_model(self.base.with_parameters(changes) if changes else self.base)

    def stack(self, values: ArrayLike) -> LinearStack:
        """Return the linear forms of the variants ``values`` ``(V, P)`` [SI], on ``outputs``.

        Returns
        -------
        LinearStack
        """
        values = np.atleast_2d(np.asarray(values, dtype=float))
        V = values.shape[0]
        if values.shape[1] != len(self.names):
            raise ParameterError("values", f"{values.shape[1]} columns for {len(self.names)}")
        if self.affine:
            flat = np.broadcast_to(_flat(self.origin), (V, self.origin_size))
            if self.slopes is not None:
                flat = flat + (values - self.base_values) @ self.slopes
            fields, start = {}, 0
            for f in SECOND_ORDER_FIELDS:
                shape = getattr(self.origin, f).shape[1:]
                size = int(np.prod(shape))
                fields[f] = flat[:, start : start + size].reshape(V, *shape)
                start += size
            positions = np.repeat(self.origin.input_positions, V, axis=0)
            return replace(self.origin, **fields, input_positions=positions)
        models = [ride_outputs(self.model(row), self.seat)[0] for row in values]
        return LinearStack.from_models(models, self.outputs)


def _flat(stack: LinearStack) -> FloatArray:
    """Return the second-order arrays of a stack of one, flattened and side by side."""
    return np.concatenate([getattr(stack, f)[0].ravel() for f in SECOND_ORDER_FIELDS])


def _ride_stack(
    base: Vehicle | Structure,
    changes: dict[str, float],
    seat: tuple[float, float] | None,
    outputs: Sequence[str] | None,
) -> tuple[LinearModel, LinearStack]:
    """Return the model of ``base`` with ``changes``, and it with its seat stacked on ``outputs``.

    The ride outputs when ``outputs`` is None.
    """
    model = build_model(base.with_parameters(changes) if changes else base)
    with_seat, ride = ride_outputs(model, seat)
    return model, LinearStack.from_models([with_seat], ride if outputs is None else outputs)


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
    stack: LinearStack | None = None,
    forms: PoleResidueForm | None = None,
) -> RideMetricsBatch:
    """Return the ride metrics of the variants ``values`` ``(V, P)`` of a family.

    ``stack`` and ``forms`` (from :meth:`VariantFamily.stack` and
    :func:`~ridelab.analysis._frequency.pole_residue_form`) may be passed when the caller
    has them already (a sweep also needs the modes). Parameters otherwise as
    :func:`ride_metrics_batch`.

    Returns
    -------
    RideMetricsBatch
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    for speed in speeds:
        check_road_scenario(float(speed), tracks)
    check_travel(travel)
    lookup(weighting)  # an unknown weighting fails here, before any work
    with blas_one_thread():
        if stack is None:
            stack = family.stack(values)
        if forms is None:
            forms = pole_residue_form(stack.first_order())
        V, c = values.shape[0], len(family.corners)
        static = stack.static_outputs()[:, 1 + c :]  # (V, c) static tyre loads [N]
        rms = np.empty((V, speeds.size, 1 + 2 * c))
        weighted = np.empty((V, speeds.size))
        for s, speed in enumerate(speeds):
            rms[:, s], weighted[:, s] = ride_moments(
                stack, forms, spectrum, float(speed), weighting, tracks
            )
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
