"""The linear form at the centre of ridelab.

Every vehicle lowers to

    M q'' + C q' + K q = Kr r + Cr r'

with generalised coordinates ``q`` and road inputs ``r`` at the tyres. The
matrices are assembled from energy, exactly as Lagrange's equations give them
for quadratic forms:

* kinetic energy ``T = 1/2 sum_i m_i (a_i . q')^2`` (an :class:`Inertia` each),
* potential energy ``U = 1/2 sum_e k_e (a_e . q + b_e . r)^2`` and
* Rayleigh dissipation ``D = 1/2 sum_e c_e (a_e . q' + b_e . r')^2``
  (an :class:`Element` each, whose *deflection* is the linear map
  ``a_e . q + b_e . r``).

Lagrange's equation ``d/dt dT/dq' - dL/dq + dD/dq' = 0`` with ``L = T - U`` then
gives ``M = sum m a a^T``, ``K = sum k a a^T``, ``C = sum c a a^T``,
``Kr = -sum k a b^T`` and ``Cr = -sum c a b^T``.

Outputs are :class:`Channel` objects, linear in ``q, q', q'', r, r'``. The
state-space form uses the states ``x = [q, q']`` and the inputs
``u = [r, r']``, so that every output, accelerations included, is a proper
(algebraic) function of the states and inputs.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ModelError, unknown_name
from ._realisation import state_space

__all__ = [
    "GRAVITY",
    "Channel",
    "Element",
    "Inertia",
    "LinearModel",
    "StateSpace",
    "assemble",
    "gravity_loads",
]

FloatArray = NDArray[np.float64]

#: Standard acceleration of gravity [m/s^2] (ISO 80000-3).
GRAVITY = 9.80665
ElementKind = Literal["suspension", "tire", "anti_roll", "spring"]


def _frozen(values: ArrayLike, shape: tuple[int, ...], what: str) -> FloatArray:
    array = np.array(values, dtype=float)
    if array.shape != shape:
        raise ModelError(f"{what}: shape {array.shape}, expected {shape}")
    if not np.isfinite(array).all():
        raise ModelError(f"{what}: contains non-finite values")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Inertia:
    """A mass or moment of inertia moving with a linear map of the coordinate rates.

    Parameters
    ----------
    label
        Name, e.g. ``"body.mass"``.
    value
        Mass [kg] or moment of inertia [kg·m²], > 0.
    velocity_map
        Row ``a`` with the body's velocity ``v = a . q'`` [m/s or rad/s], shape ``(n_dof,)``.
    kind
        ``"mass"`` (a translation: ``v`` is a vertical velocity, and gravity acts
        on it) or ``"rotational"`` (``v`` is an angular rate).
    """

    label: str
    value: float
    velocity_map: FloatArray
    kind: Literal["mass", "rotational"] = "mass"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.value) and self.value > 0):
            raise ModelError(f"{self.label}: inertia {self.value} must be finite and positive")
        if self.kind not in ("mass", "rotational"):
            raise ModelError(f"{self.label}: kind {self.kind!r}, expected mass or rotational")
        velocity_map = np.array(self.velocity_map, dtype=float)
        velocity_map.setflags(write=False)
        object.__setattr__(self, "velocity_map", velocity_map)


@dataclass(frozen=True, eq=False)
class Element:
    """A linear spring and/or viscous damper acting on a deflection.

    The deflection is ``delta = a . q + b . r`` (``a`` = ``coordinate_map``,
    ``b`` = ``input_map``); the element stores ``U = k delta^2 / 2`` and
    dissipates ``D = c delta'^2 / 2``. Its force (positive when the deflection
    is positive) is ``k delta + c delta'``.

    Parameters
    ----------
    label
        Name, e.g. ``"front.suspension"``.
    kind
        ``"suspension"``, ``"tire"``, ``"anti_roll"`` or ``"spring"``.
    stiffness
        Spring rate [N/m, or N·m/rad for a rotational deflection], >= 0.
    damping
        Damping coefficient [N·s/m, or N·m·s/rad], >= 0.
    coordinate_map
        ``a``, shape ``(n_dof,)``.
    input_map
        ``b``, shape ``(n_inputs,)``.
    deflection_unit
        ``"m"`` or ``"rad"``.
    """

    label: str
    kind: ElementKind
    stiffness: float
    damping: float
    coordinate_map: FloatArray
    input_map: FloatArray
    deflection_unit: str = "m"

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ModelError(f"{self.label}: {name} {value} must be finite and >= 0")
        for name in ("coordinate_map", "input_map"):
            array = np.array(getattr(self, name), dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, name, array)


@dataclass(frozen=True, eq=False)
class Channel:
    """An output: ``y = Dq q + Dv q' + Da q'' + Er r + Erd r'``.

    Parameters
    ----------
    label
        Channel name, e.g. ``"front.suspension_deflection"``.
    unit
        SI unit of the output, e.g. ``"m"``, ``"m/s^2"``, ``"N"``.
    displacement, velocity, acceleration
        Rows on ``q``, ``q'`` and ``q''``, shape ``(n_dof,)``.
    road, road_rate
        Rows on ``r`` and ``r'``, shape ``(n_inputs,)``.
    description
        One line saying what the channel is and its sign.
    element
        For an element's force channel, the element's label (the nonlinear
        simulation evaluates the element's own force law there).
    """

    label: str
    unit: str
    displacement: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    road: FloatArray
    road_rate: FloatArray
    description: str = ""
    element: str = ""


def make_channel(
    label: str,
    unit: str,
    n_dof: int,
    n_inputs: int,
    *,
    displacement: ArrayLike | None = None,
    velocity: ArrayLike | None = None,
    acceleration: ArrayLike | None = None,
    road: ArrayLike | None = None,
    road_rate: ArrayLike | None = None,
    description: str = "",
    element: str = "",
) -> Channel:
    """Build a :class:`Channel`, unspecified rows being zero."""

    def row(values: ArrayLike | None, size: int, what: str) -> FloatArray:
        if values is None:
            zeros = np.zeros(size)
            zeros.setflags(write=False)
            return zeros
        return _frozen(values, (size,), f"{label}.{what}")

    return Channel(
        label=label,
        unit=unit,
        displacement=row(displacement, n_dof, "displacement"),
        velocity=row(velocity, n_dof, "velocity"),
        acceleration=row(acceleration, n_dof, "acceleration"),
        road=row(road, n_inputs, "road"),
        road_rate=row(road_rate, n_inputs, "road_rate"),
        description=description,
        element=element,
    )


@dataclass(frozen=True, eq=False)
class StateSpace:
    """A labelled continuous-time state-space model ``x' = A x + B u, y = C x + D u``.

    Attributes
    ----------
    A, B, C, D
        The matrices, shapes ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    states, inputs, outputs
        Labels of ``x``, ``u`` and ``y``.
    output_units
        SI unit of each output.
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]

    def to_scipy(self) -> Any:
        """Return a :class:`scipy.signal.StateSpace` with the same matrices.

        Returns
        -------
        scipy.signal.StateSpace
        """
        from scipy import signal  # heavy: only for the export

        return signal.StateSpace(self.A, self.B, self.C, self.D)

    def to_control(self) -> Any:
        """Return a python-control ``StateSpace`` with the labels as signal names.

        python-control reserves ``.`` in signal names, so ``front.road`` becomes
        ``front/road``. Requires the optional package ``control``.

        Returns
        -------
        control.StateSpace
        """
        import control  # optional (the dev extra): only for the export

        def names(labels: tuple[str, ...]) -> list[str]:
            return [label.replace(".", "/") for label in labels]

        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=names(self.states),
            inputs=names(self.inputs),
            outputs=names(self.outputs),
        )


def _check_symmetric(matrix: FloatArray, name: str, *, definite: bool) -> None:
    scale = max(float(np.max(np.abs(matrix))), np.finfo(float).tiny)
    if not np.allclose(matrix, matrix.T, rtol=0.0, atol=1e-12 * scale):
        raise ModelError(f"{name} matrix is not symmetric")
    if matrix.size == 0:
        return
    eigenvalues = np.linalg.eigvalsh(matrix)
    tolerance = 1e-12 * scale * matrix.shape[0]
    if definite and eigenvalues[0] <= tolerance:
        raise ModelError(f"{name} matrix is not positive definite (a coordinate has no inertia)")
    if eigenvalues[0] < -tolerance:
        raise ModelError(f"{name} matrix is not positive semi-definite")


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A vehicle (or any lumped mechanical system) in the linear form.

    ``M q'' + C q' + K q = Kr r + Cr r'``. Build one with :func:`assemble`, or
    from a vehicle with :func:`ridelab.build_model`. Arrays are read-only.

    Attributes
    ----------
    name
        Free text, e.g. the vehicle's name.
    template
        Template it was built from, e.g. ``"half-car"``; ``""`` for custom models.
    coordinates
        Labels of ``q``, e.g. ``("body.bounce", "body.pitch")``.
    coordinate_units
        ``"m"`` or ``"rad"`` for each coordinate.
    inputs
        Labels of ``r``, e.g. ``("front.road", "rear.road")``.
    M, C, K
        Mass [kg, kg·m²], damping [N·s/m, N·m·s/rad] and stiffness [N/m, N·m/rad]
        matrices, shape ``(n_dof, n_dof)``.
    Kr, Cr
        Road stiffness and damping input matrices, shape ``(n_dof, n_inputs)``.
    inertias, elements
        What the matrices were assembled from.
    channels
        The output channels.
    input_positions
        Where each road input acts, ``(x, y)`` [m] from the centre of mass (x
        forward, y left), for computing wheel inputs from a road profile; empty
        when unknown.
    channel_labels
        Derived: the labels of ``channels``, in order.
    gravity
        Derived, read-only: the generalised gravity loads [N, N·m] on the coordinates
        (:func:`gravity_loads`), ``(n_dof,)``.
    channel_matrix
        Derived, read-only: the rows ``[Dq, Dv, Da, Er, Erd]`` of every channel side by
        side, shape ``(n_channels, 3 n_dof + 2 n_inputs)``, in the order of ``channels``.
    """

    name: str
    template: str
    coordinates: tuple[str, ...]
    coordinate_units: tuple[str, ...]
    inputs: tuple[str, ...]
    M: FloatArray
    C: FloatArray
    K: FloatArray
    Kr: FloatArray
    Cr: FloatArray
    inertias: tuple[Inertia, ...] = field(default=())
    elements: tuple[Element, ...] = field(default=())
    channels: tuple[Channel, ...] = field(default=())
    input_positions: tuple[tuple[float, float], ...] = field(default=())
    channel_labels: tuple[str, ...] = field(init=False, repr=False)
    channel_matrix: FloatArray = field(init=False, repr=False)
    gravity: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n, m = len(self.coordinates), len(self.inputs)
        if self.input_positions and len(self.input_positions) != m:
            raise ModelError("one (x, y) position is needed for each road input")
        if len(set(self.coordinates)) != n or len(set(self.inputs)) != m:
            raise ModelError("coordinate and input labels must be unique")
        if len(self.coordinate_units) != n:
            raise ModelError("one unit is needed for each coordinate")
        for name, shape in (("M", (n, n)), ("C", (n, n)), ("K", (n, n)), ("Kr", (n, m))):
            object.__setattr__(self, name, _frozen(getattr(self, name), shape, name))
        object.__setattr__(self, "Cr", _frozen(self.Cr, (n, m), "Cr"))
        _check_symmetric(self.M, "mass", definite=True)
        _check_symmetric(self.C, "damping", definite=False)
        _check_symmetric(self.K, "stiffness", definite=False)
        labels = tuple(channel.label for channel in self.channels)
        if len(set(labels)) != len(labels):
            raise ModelError("channel labels must be unique")
        object.__setattr__(self, "channel_labels", labels)
        rows = []
        for channel in self.channels:
            for row, size in (
                (channel.displacement, n),
                (channel.velocity, n),
                (channel.acceleration, n),
                (channel.road, m),
                (channel.road_rate, m),
            ):
                if row.shape != (size,):
                    raise ModelError(f"channel {channel.label}: rows do not match the model")
                rows.append(row)
        # every channel's rows side by side, once: a batch of models stacks these matrices
        # instead of thousands of small rows
        matrix = np.concatenate(rows or [np.zeros(0)]).reshape(len(self.channels), 3 * n + 2 * m)
        matrix.setflags(write=False)
        object.__setattr__(self, "channel_matrix", matrix)
        loads = gravity_loads(self)
        loads.setflags(write=False)
        object.__setattr__(self, "gravity", loads)

    @property
    def n_dof(self) -> int:
        """Number of generalised coordinates."""
        return len(self.coordinates)

    @property
    def n_inputs(self) -> int:
        """Number of road inputs."""
        return len(self.inputs)

    def channel(self, label: str) -> Channel:
        """Return the channel called ``label``.

        Returns
        -------
        Channel

        Raises
        ------
        ModelError
            If there is none; the message suggests the closest labels.
        """
        for channel in self.channels:
            if channel.label == label:
                return channel
        raise ModelError(unknown_name("channel", label, self.channel_labels))

    def channel_indices(self, labels: Sequence[str]) -> list[int]:
        """Return the positions of the channels called ``labels`` in :attr:`channels`.

        Raises
        ------
        ModelError
            For an unknown label; the message suggests the closest labels.
        """
        index = {label: i for i, label in enumerate(self.channel_labels)}
        return [index[label] if label in index else self.channel(label) for label in labels]

    def with_channels(self, channels: Iterable[Channel]) -> LinearModel:
        """Return a copy with ``channels`` appended to the output channels.

        Returns
        -------
        LinearModel
        """
        return replace(self, channels=self.channels + tuple(channels))

    def state_space(self, outputs: Sequence[str] | None = None) -> StateSpace:
        """Return the state-space form with states ``[q, q']`` and inputs ``[r, r']``.

        Parameters
        ----------
        outputs
            Channel labels to include, in order; all channels if omitted.

        Returns
        -------
        StateSpace
            ``A`` is ``(2n, 2n)``, ``B`` is ``(2n, 2m)``; state labels are the
            coordinates and ``<coordinate>_velocity``; input labels are the road
            inputs and ``<input>_rate``.
        """
        labels = self.channel_labels if outputs is None else tuple(outputs)
        rows = channel_rows(self.channel_matrix[self.channel_indices(labels)], self.n_inputs)
        second_order = (self.M, self.C, self.K, self.Kr, self.Cr, *rows)
        A, B, C, D = (matrix[0] for matrix in state_space(*(a[None] for a in second_order)))
        for matrix in (A, B, C, D):
            matrix.setflags(write=False)
        return StateSpace(
            A=A,
            B=B,
            C=C,
            D=D,
            states=self.coordinates + tuple(f"{q}_velocity" for q in self.coordinates),
            inputs=self.inputs + tuple(f"{r}_rate" for r in self.inputs),
            outputs=labels,
            output_units=tuple(self.channels[i].unit for i in self.channel_indices(labels)),
        )


def gravity_loads(model: LinearModel, gravity: float = GRAVITY) -> FloatArray:
    """Return the generalised gravity forces [N, N·m] on the coordinates, ``(n_dof,)``.

    Gravity acts on every :class:`~ridelab.Inertia` of kind ``"mass"`` along its
    velocity map (its vertical motion), downwards.
    """
    f_gravity = np.zeros(len(model.coordinates))
    for inertia in model.inertias:
        if inertia.kind == "mass":
            f_gravity -= gravity * inertia.value * inertia.velocity_map
    return f_gravity


def channel_rows(matrix: FloatArray, n_inputs: int) -> tuple[FloatArray, ...]:
    """Split channel matrices ``(..., p, 3 n + 2 m)`` into ``Dq, Dv, Da`` and ``Er, Erd``."""
    n = (matrix.shape[-1] - 2 * n_inputs) // 3
    edges = np.cumsum([0, n, n, n, n_inputs, n_inputs])
    return tuple(matrix[..., edges[i] : edges[i + 1]] for i in range(5))


def assemble(
    coordinates: Sequence[str],
    coordinate_units: Sequence[str],
    inputs: Sequence[str],
    inertias: Sequence[Inertia],
    elements: Sequence[Element],
    channels: Sequence[Channel] = (),
    *,
    name: str = "",
    template: str = "",
    input_positions: Sequence[tuple[float, float]] = (),
) -> LinearModel:
    """Assemble ``M, C, K, Kr, Cr`` from inertias and elements (Lagrange's method).

    Parameters
    ----------
    coordinates
        Labels of the generalised coordinates ``q`` (length ``n``).
    coordinate_units
        ``"m"`` or ``"rad"`` for each coordinate.
    inputs
        Labels of the road inputs ``r`` (length ``m``).
    inertias
        The kinetic-energy terms.
    elements
        The springs and dampers.
    channels
        Output channels.
    name, template
        Descriptive labels.
    input_positions
        ``(x, y)`` [m] of each road input from the centre of mass.

    Returns
    -------
    LinearModel
        With ``M = sum m a a^T``, ``K = sum k a a^T``, ``C = sum c a a^T``,
        ``Kr = -sum k a b^T`` and ``Cr = -sum c a b^T``.

    Examples
    --------
    A mass on a spring and damper whose base is the road:

    >>> import numpy as np
    >>> spring = Element("s", "suspension", 1000.0, 10.0, np.array([-1.0]), np.array([1.0]))
    >>> model = assemble(["z"], ["m"], ["road"], [Inertia("m", 2.0, np.array([1.0]))], [spring])
    >>> float(model.K[0, 0]), float(model.Kr[0, 0]), float(model.Cr[0, 0])
    (1000.0, 1000.0, 10.0)
    """
    n, m = len(coordinates), len(inputs)
    M, C, K = (np.zeros((n, n)) for _ in range(3))
    Kr, Cr = (np.zeros((n, m)) for _ in range(2))
    for inertia in inertias:
        a = _frozen(inertia.velocity_map, (n,), f"{inertia.label}.velocity_map")
        M += inertia.value * np.outer(a, a)
    for element in elements:
        a = _frozen(element.coordinate_map, (n,), f"{element.label}.coordinate_map")
        b = _frozen(element.input_map, (m,), f"{element.label}.input_map")
        K += element.stiffness * np.outer(a, a)
        C += element.damping * np.outer(a, a)
        Kr -= element.stiffness * np.outer(a, b)
        Cr -= element.damping * np.outer(a, b)
    return LinearModel(
        name=name,
        template=template,
        coordinates=tuple(coordinates),
        coordinate_units=tuple(coordinate_units),
        inputs=tuple(inputs),
        M=M,
        C=C,
        K=K,
        Kr=Kr,
        Cr=Cr,
        inertias=tuple(inertias),
        elements=tuple(elements),
        channels=tuple(channels),
        input_positions=tuple((float(x), float(y)) for x, y in input_positions),
    )


def element_channels(
    element: Element, n_dof: int, n_inputs: int, deflection: str, force: str
) -> tuple[Channel, Channel]:
    """Deflection and force channels of an element, labelled ``deflection`` and ``force``."""
    a, b = element.coordinate_map, element.input_map
    force_unit = "N*m" if element.deflection_unit == "rad" else "N"
    return (
        make_channel(
            deflection,
            element.deflection_unit,
            n_dof,
            n_inputs,
            displacement=a,
            road=b,
            description=f"{element.label} deflection, compression positive",
        ),
        make_channel(
            force,
            force_unit,
            n_dof,
            n_inputs,
            displacement=element.stiffness * a,
            velocity=element.damping * a,
            road=element.stiffness * b,
            road_rate=element.damping * b,
            description=f"{element.label} dynamic force (static load excluded), "
            "compression positive",
            element=element.label,
        ),
    )
