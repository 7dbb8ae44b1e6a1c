"""The linear form of many variants of one model, stacked on a leading axis.

Every numerical path of ridelab (frequency responses, ride metrics, time simulation,
sweeps) works on a batch of variants of one model structure: the same coordinates,
road inputs and output channels, different matrices. A single model is the batch of
one. :class:`LinearStack` holds the second-order form

    M q'' + C q' + K q = Kr r + Cr r',     y = Dq q + Dv q' + Da q'' + Er r + Erd r'

with arrays shaped ``(V, ...)`` (``V`` variants), and :class:`FirstOrderForm` its
first-order (displacement-input) realisation (:mod:`ridelab.models._realisation`), which
the frequency-domain and the linear time-domain paths take. A model with first-order
states of its own (a controller in a closed loop) is one more first-order form.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ModelError
from ._linear import GRAVITY, LinearModel, channel_rows, gravity_loads
from ._realisation import displacement_input

__all__ = ["FirstOrderForm", "LinearStack"]

FloatArray = NDArray[np.float64]

#: The second-order arrays of a stack: those a parameter family is affine in.
SECOND_ORDER_FIELDS = ("M", "C", "K", "Kr", "Cr", "Dq", "Dv", "Da", "Er", "Erd", "gravity")


def _gravity(model: LinearModel, gravity: float) -> FloatArray:
    """Return a model's gravity loads: its own at standard gravity, else computed."""
    return model.gravity if gravity == GRAVITY else gravity_loads(model, gravity)


def _stacked(arrays: list[FloatArray]) -> FloatArray:
    """Stack arrays on a new first axis; one array is a view of it (the batch of one)."""
    return arrays[0][None] if len(arrays) == 1 else np.stack(arrays)


@dataclass(frozen=True, eq=False)
class LinearStack:
    """The second-order linear forms of ``V`` variants of one model structure.

    Attributes
    ----------
    coordinates, inputs
        Labels of ``q`` (``n``) and of the road inputs ``r`` (``m``).
    outputs, output_units
        Labels and SI units of the ``p`` chosen output channels.
    M, C, K
        ``(V, n, n)``: mass [kg, kg·m²], damping and stiffness matrices.
    Kr, Cr
        ``(V, n, m)``: road stiffness and damping input matrices.
    Dq, Dv, Da
        ``(V, p, n)``: output rows on ``q``, ``q'`` and ``q''``.
    Er, Erd
        ``(V, p, m)``: output rows on ``r`` and ``r'``.
    gravity
        ``(V, n)``: generalised gravity loads [N, N·m] (:func:`~ridelab.models.gravity_loads`).
    input_positions
        ``(V, m, 2)``: ``(x, y)`` [m] of each road input from the centre of mass (x
        forward, y left); NaN where the model does not say.
    """

    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]
    M: FloatArray
    C: FloatArray
    K: FloatArray
    Kr: FloatArray
    Cr: FloatArray
    Dq: FloatArray
    Dv: FloatArray
    Da: FloatArray
    Er: FloatArray
    Erd: FloatArray
    gravity: FloatArray
    input_positions: FloatArray

    def __post_init__(self) -> None:
        V, n, m, p = len(self.M), len(self.coordinates), len(self.inputs), len(self.outputs)
        shapes = {
            "M": (V, n, n),
            "C": (V, n, n),
            "K": (V, n, n),
            "Kr": (V, n, m),
            "Cr": (V, n, m),
            "Dq": (V, p, n),
            "Dv": (V, p, n),
            "Da": (V, p, n),
            "Er": (V, p, m),
            "Erd": (V, p, m),
            "gravity": (V, n),
            "input_positions": (V, m, 2),
        }
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise ModelError(f"{name}: shape {getattr(self, name).shape}, expected {shape}")
        if len(self.output_units) != p:
            raise ModelError("one unit is needed for each output")

    @classmethod
    def from_models(
        cls,
        models: Sequence[LinearModel],
        outputs: Sequence[str] | None = None,
        *,
        gravity: float = GRAVITY,
    ) -> LinearStack:
        """Stack models with the same coordinates and road inputs.

        Parameters
        ----------
        models
            One or more models of one structure.
        outputs
            Channel labels, every channel of the first model if omitted.
        gravity
            Acceleration of gravity [m/s^2] for the gravity loads.

        Returns
        -------
        LinearStack

        Raises
        ------
        ModelError
            For an empty batch, models of other structures, or an unknown channel.
        """
        if not models:
            raise ModelError("the batch is empty")
        first = models[0]
        for model in models[1:]:
            if model.coordinates != first.coordinates or model.inputs != first.inputs:
                raise ModelError("every model of a batch needs the same coordinates and inputs")
        labels = first.channel_labels if outputs is None else tuple(outputs)
        chosen = first.channel_indices(labels) if outputs is not None else slice(None)
        if all(model.channel_labels == first.channel_labels for model in models):
            flat = _stacked([model.channel_matrix for model in models])[:, chosen]
        else:  # models with other channels: each its own lookup
            flat = np.stack(
                [model.channel_matrix[model.channel_indices(labels)] for model in models]
            )
        rows = channel_rows(flat, first.n_inputs)
        positions = np.full((len(models), first.n_inputs, 2), np.nan)
        known: dict[tuple[tuple[float, float], ...], FloatArray] = {}  # a batch shares a few
        for v, model in enumerate(models):
            if model.input_positions:
                where = model.input_positions
                positions[v] = (
                    known[where] if where in known else known.setdefault(where, np.array(where))
                )
        return cls(
            coordinates=first.coordinates,
            inputs=first.inputs,
            outputs=labels,
            output_units=tuple(
                ch.unit
                for ch in (
                    first.channels if outputs is None else map(first.channels.__getitem__, chosen)
                )
            ),
            M=_stacked([model.M for model in models]),
            C=_stacked([model.C for model in models]),
            K=_stacked([model.K for model in models]),
            Kr=_stacked([model.Kr for model in models]),
            Cr=_stacked([model.Cr for model in models]),
            Dq=rows[0],
            Dv=rows[1],
            Da=rows[2],
            Er=rows[3],
            Erd=rows[4],
            gravity=_stacked(
                [
                    model.gravity if gravity == GRAVITY else gravity_loads(model, gravity)
                    for model in models
                ]
            ),
            input_positions=positions,
        )

    def __len__(self) -> int:
        """Return the number of variants ``V``."""
        return len(self.M)

    def take(self, indices: ArrayLike) -> LinearStack:
        """Return the variants at ``indices`` (an integer array or a boolean mask), in order."""
        index = np.asarray(indices)
        arrays = {f: getattr(self, f)[index] for f in (*SECOND_ORDER_FIELDS, "input_positions")}
        return replace(self, **arrays)

    @property
    def n_dof(self) -> int:
        """Number of generalised coordinates ``n``."""
        return len(self.coordinates)

    def input_lags(self) -> FloatArray:
        """Distance of each road input behind the front-most one [m], ``(V, m)``.

        Raises
        ------
        ModelError
            If the models do not say where their road inputs act.
        """
        x = self.input_positions[..., 0]
        if np.isnan(x).any():
            raise ModelError("the model does not say where its road inputs act (input_positions)")
        return x.max(axis=1, keepdims=True) - x

    def static_coordinates(self) -> FloatArray:
        """Return the static displacements under gravity, ``K q_s = gravity``, ``(V, n)``.

        Raises
        ------
        ModelError
            If a stiffness matrix is singular (a rigid-body mode).
        """
        try:
            return np.linalg.solve(self.K, self.gravity[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise ModelError(
                "static loads need a stiffness matrix without rigid-body modes"
            ) from None

    def static_outputs(self) -> FloatArray:
        """Return each output's static value under gravity, road at zero, ``(V, p)``.

        For an element's force channel this is the element's static load.
        """
        return np.einsum("vpn,vn->vp", self.Dq, self.static_coordinates())

    def second_order(self) -> tuple[FloatArray, ...]:
        """Return ``M, C, K, Kr, Cr, Dq, Dv, Da, Er, Erd``, the arguments of the realisations."""
        return (
            self.M,
            self.C,
            self.K,
            self.Kr,
            self.Cr,
            self.Dq,
            self.Dv,
            self.Da,
            self.Er,
            self.Erd,
        )

    def first_order(self) -> FirstOrderForm:
        """Return the displacement-input realisation (module notes), batch-first.

        Returns
        -------
        FirstOrderForm
        """
        A, B, C, D, E, G = displacement_input(*self.second_order())
        return FirstOrderForm(
            A=A,
            B=B,
            C=C,
            D=D,
            E=E,
            G=G,
            states=self.coordinates + tuple(f"{q}_velocity" for q in self.coordinates),
            inputs=self.inputs,
            outputs=self.outputs,
            output_units=self.output_units,
        )


@dataclass(frozen=True, eq=False)
class FirstOrderForm:
    """``x' = A x + B r``, ``y = C x + D r + E r'`` of ``V`` variants (module notes).

    Attributes
    ----------
    A, B
        ``(V, N, N)`` and ``(V, N, m)``.
    C, D, E
        ``(V, p, N)``, ``(V, p, m)``, ``(V, p, m)``: output matrices on ``x``, ``r``
        and ``r'``.
    G
        ``(V, n, m)``: ``M^-1 Cr``, the velocity states' offset, ``q' = x[n:] + G r``.
    states, inputs, outputs, output_units
        Labels (and SI units of the outputs).
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    E: FloatArray
    G: FloatArray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]

    def __len__(self) -> int:
        """Return the number of variants ``V``."""
        return len(self.A)
