"""Frequency response of the linear form, exact and vectorised over frequencies.

Straight from ``M q'' + C q' + K q = Kr r + Cr r'``: at angular frequency ``w``
the coordinates respond as

    Q(jw) = (K - w^2 M + jw C)^-1 (Kr + jw Cr),

one batched ``n x n`` solve over all frequencies, and a channel
``y = Dq q + Dv q' + Da q'' + Er r + Erd r'`` as
``(Dq + jw Dv - w^2 Da) Q + Er + jw Erd``. This equals the state-space
``Cy (jw I - A)^-1 B + Dy + jw Ey`` of the displacement-input realisation. The road seen
by a tyre ``d`` metres behind the front one is delayed by ``d / V``: a factor
``exp(-jw d / V)``, exact in the frequency domain.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..models._linear import LinearModel
from ._discrete import displacement_input_form, stack_displacement_input_forms

__all__ = [
    "EIGENVECTOR_CONDITION_LIMIT",
    "FrequencyResponse",
    "PoleResidueForm",
    "TransferFunction",
    "frequency_response",
    "frequency_response_batch",
    "harmonic_steady_state",
    "pole_residue_form",
    "road_frequency_response",
    "transfer_functions",
]


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """``H[k, i, j]``: output ``i`` per unit road input ``j`` at ``omega[k]``.

    Attributes
    ----------
    omega
        Angular frequencies [rad/s], shape ``(K,)``.
    H
        Complex responses, shape ``(K, p, m)``, in output units per metre.
    outputs, inputs
        Labels.
    units
        SI units of the outputs (per metre of road input).
    """

    omega: NDArray[np.float64]
    H: NDArray[np.complex128]
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    units: tuple[str, ...]

    @property
    def frequency_hz(self) -> NDArray[np.float64]:
        """Frequencies [Hz]."""
        return self.omega / (2.0 * np.pi)


#: Eigenvector condition number [-] above which the pole-residue form is not trusted
#: (near-repeated or defective modes) and the batched second-order solve is used instead.
EIGENVECTOR_CONDITION_LIMIT = 1e8

#: Pole-residue forms by model (weakly: a form goes with its model) and channel selection.
_FORMS: weakref.WeakKeyDictionary[LinearModel, dict[tuple[str, ...], PoleResidueForm]] = (
    weakref.WeakKeyDictionary()
)
_FORMS_PER_MODEL = 8


@dataclass(frozen=True, eq=False)
class PoleResidueForm:
    """``H(jw) = right diag(1 / (jw - eigenvalues)) left + Dy + jw Ey`` of chosen channels.

    Attributes
    ----------
    eigenvalues
        Eigenvalues of the state matrix [rad/s], ``(2n,)``.
    left
        ``V^-1 B``, ``(2n, m)`` (``V`` the eigenvectors).
    right
        ``Cy V``, ``(p, 2n)``.
    Dy, Ey
        Feedthroughs of ``r`` and ``r'``, ``(p, m)``.
    condition
        1-norm condition number of the eigenvectors [-] (within a factor ``2n`` of the
        2-norm one): the form is exact to rounding only below
        :data:`EIGENVECTOR_CONDITION_LIMIT`.
    outputs, units
        Channel labels and SI units.
    """

    eigenvalues: NDArray[np.complex128]
    left: NDArray[np.complex128]
    right: NDArray[np.complex128]
    Dy: NDArray[np.float64]
    Ey: NDArray[np.float64]
    condition: float
    outputs: tuple[str, ...]
    units: tuple[str, ...]

    @property
    def trusted(self) -> bool:
        """True when the eigenvectors are well conditioned enough for the form."""
        return self.condition < EIGENVECTOR_CONDITION_LIMIT


def pole_residue_form(model: LinearModel, outputs: Sequence[str] | None = None) -> PoleResidueForm:
    """Return the pole-residue form of the displacement-input realisation's channels.

    One eigendecomposition of the state matrix ``A = V diag(lambda) V^-1`` turns
    ``Cy (jw I - A)^-1 B`` into ``(Cy V) diag(1 / (jw - lambda)) (V^-1 B)``. Models are
    frozen, so the form is kept for each model (by identity, while the model lives) and
    channel selection: a second call is a dictionary look-up.

    Parameters
    ----------
    model
        The linear model.
    outputs
        Channel labels, all if omitted.

    Returns
    -------
    PoleResidueForm
    """
    labels = model.channel_labels if outputs is None else tuple(outputs)
    forms = _FORMS.get(model)
    if forms is not None and labels in forms:
        return forms[labels]
    units = tuple(model.channel(o).unit for o in labels)  # raises for an unknown label
    # the stacked form of one model: its wrapper would only repeat the channel look-ups
    stacked = stack_displacement_input_forms([model], labels)
    A, B, Cy, Dy, Ey = (stacked[name][0] for name in ("A", "B", "Cy", "Dy", "Ey"))
    eigenvalues, vectors = np.linalg.eig(A)
    try:
        inverse = np.linalg.inv(vectors)
    except np.linalg.LinAlgError:  # defective: exactly dependent eigenvectors
        inverse = np.full_like(vectors, np.nan)
    # 1-norm condition number from the inverse needed anyway (an SVD would cost as much as eig)
    condition = float(np.abs(vectors).sum(axis=0).max() * np.abs(inverse).sum(axis=0).max())
    form = PoleResidueForm(
        eigenvalues=eigenvalues,
        left=inverse @ B,
        right=Cy @ vectors,
        Dy=Dy,
        Ey=Ey,
        condition=condition if np.isfinite(condition) else float("inf"),
        outputs=labels,
        units=units,
    )
    for array in (form.eigenvalues, form.left, form.right, form.Dy, form.Ey):
        array.setflags(write=False)
    if forms is None:
        forms = _FORMS.setdefault(model, {})
    if len(forms) >= _FORMS_PER_MODEL:  # a few channel selections per model, oldest out
        forms.pop(next(iter(forms)))
    forms[labels] = form
    return form


def frequency_response(
    model: LinearModel, omega: ArrayLike, outputs: Sequence[str] | None = None
) -> FrequencyResponse:
    """Return the response of each output to each road input at the angular frequencies ``omega``.

    Evaluated in pole-residue form from one eigendecomposition of the state matrix,
    ``H(jw) = sum_k R_k / (jw - lambda_k) + Dy + jw Ey`` (a few products per
    frequency), or, when the eigenvectors are ill-conditioned (near-repeated,
    defective modes), by the batched second-order solve of the module notes.

    Parameters
    ----------
    model
        The linear model.
    omega
        Angular frequencies [rad/s], shape ``(K,)``.
    outputs
        Channel labels, all if omitted.

    Returns
    -------
    FrequencyResponse
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    form = pole_residue_form(model, outputs)
    if form.trusted:
        residues = form.right[:, :, None] * form.left[None, :, :]  # (p, 2n, m)
        p, order, m = residues.shape
        poles = 1.0 / (1j * omega[:, None] - form.eigenvalues[None, :])  # (K, 2n)
        H = (poles @ residues.transpose(1, 0, 2).reshape(order, p * m)).reshape(-1, p, m)
        H += form.Dy
        if np.any(form.Ey):
            H += 1j * omega[:, None, None] * form.Ey
        return FrequencyResponse(omega, H, form.outputs, model.inputs, form.units)
    return _second_order_response(model, omega, tuple(model.channel(o) for o in form.outputs))


def _second_order_response(
    model: LinearModel, omega: NDArray[np.float64], chosen: Sequence
) -> FrequencyResponse:
    """Return the response by the batched solve ``(K - w^2 M + jw C) Q = Kr + jw Cr``."""
    jw = 1j * omega[:, None, None]
    Z = model.K + jw * model.C + jw**2 * model.M  # (K, n, n)
    Q = np.linalg.solve(Z, model.Kr + jw * model.Cr)  # (K, n, m)
    rows = {
        name: np.array([getattr(ch, name) for ch in chosen]).reshape(len(chosen), -1)
        for name in ("displacement", "velocity", "acceleration", "road", "road_rate")
    }
    # y = (Dq + jw Dv + (jw)^2 Da) Q + Er + jw Erd: one plain product over all frequencies,
    # [Dq Dv Da] (p, 3n) @ [Q; jw Q; (jw)^2 Q] (3n, K m)
    K, n, m = Q.shape
    stacked = np.concatenate([Q, jw * Q, jw**2 * Q], axis=1)  # (K, 3n, m)
    D = np.hstack([rows["displacement"], rows["velocity"], rows["acceleration"]])
    H = (D @ stacked.transpose(1, 0, 2).reshape(3 * n, K * m)).reshape(-1, K, m)
    H = H.transpose(1, 0, 2)
    if np.any(rows["road"]) or np.any(rows["road_rate"]):
        H = H + (rows["road"] + jw * rows["road_rate"])
    return FrequencyResponse(
        omega,
        H,
        tuple(ch.label for ch in chosen),
        model.inputs,
        tuple(ch.unit for ch in chosen),
    )


def harmonic_steady_state(
    model: LinearModel,
    omega: float,
    amplitude: float,
    input_phases: ArrayLike,
    outputs: Sequence[str] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the steady-state amplitude and phase of each output under harmonic road inputs.

    Road input ``j`` is ``amplitude * sin(omega t - input_phases[j])``.

    Parameters
    ----------
    model
        The linear model.
    omega
        Forcing frequency [rad/s].
    amplitude
        Road amplitude [m].
    input_phases
        Phase lag of each road input [rad], shape ``(n_inputs,)`` (``omega d / V``
        for a tyre ``d`` behind the front one, or an explicit rear phase).
    outputs
        Channel labels, all if omitted.

    Returns
    -------
    amplitude, phase
        ``(p,)``: output amplitudes (SI) and phases [rad] relative to
        ``sin(omega t)``.
    """
    response = frequency_response(model, [omega], outputs)
    phasor = response.H[0] @ np.exp(-1j * np.asarray(input_phases, dtype=float))
    return amplitude * np.abs(phasor), np.angle(phasor)


def road_frequency_response(
    model: LinearModel,
    omega: ArrayLike,
    speed: float,
    outputs: Sequence[str] | None = None,
) -> FrequencyResponse:
    """Return the response to "the road": every tyre on one profile, each delayed exactly.

    ``H_road(jw) = sum_j H_j(jw) exp(-jw d_j / V)`` with ``d_j`` the distance of
    tyre ``j`` behind the front one (for a full car, both tracks identical).

    Parameters
    ----------
    model
        The linear model (its ``input_positions`` give the delays).
    omega
        Angular frequencies [rad/s], ``(K,)``.
    speed
        Forward speed [m/s], > 0.
    outputs
        Channel labels, all if omitted.

    Returns
    -------
    FrequencyResponse
        With one input, ``"road"``: ``H`` has shape ``(K, p, 1)``.
    """
    from .._errors import ParameterError
    from ..roads._wheel_inputs import input_lags

    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError("speed", f"{speed:g} m/s must be positive")
    response = frequency_response(model, omega, outputs)
    delays = input_lags(model) / speed
    phasors = np.exp(-1j * response.omega[:, None] * delays[None, :])  # (K, m)
    H = np.einsum("kpm,km->kp", response.H, phasors)[..., None]
    return FrequencyResponse(response.omega, H, response.outputs, ("road",), response.units)


@dataclass(frozen=True, eq=False)
class TransferFunction:
    """Rational transfer functions ``num(s) / den(s)`` from each road input to each output.

    Attributes
    ----------
    numerators
        ``(p, m, L)`` coefficients, highest power of ``s`` first (as
        ``numpy.polyval`` and MATLAB ``tf``), trailing zeros trimmed per entry
        in :meth:`numerator`.
    denominator
        ``(2 n + 1,)`` coefficients of ``det(M s^2 + C s + K) / det(M)``, monic.
    outputs, inputs
        Labels.
    """

    numerators: NDArray[np.float64]
    denominator: NDArray[np.float64]
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]

    def numerator(self, output: str, input_: str) -> NDArray[np.float64]:
        """Return the numerator coefficients of ``output / input_``, leading zeros removed."""
        coefficients = self.numerators[self.outputs.index(output), self.inputs.index(input_)]
        nonzero = np.flatnonzero(np.abs(coefficients) > 1e-14 * np.abs(coefficients).max())
        return coefficients[nonzero[0] :] if nonzero.size else np.zeros(1)

    def __call__(self, s: ArrayLike) -> NDArray[np.complex128]:
        """Evaluate all entries at complex frequencies ``s``, shape ``(K, p, m)``."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        num = np.polynomial.polynomial.polyval(s, self.numerators[..., ::-1].transpose(2, 0, 1))
        return np.moveaxis(num, -1, 0) / np.polyval(self.denominator, s)[:, None, None]

    def to_control(self, output: str, input_: str):
        """Return one entry as a python-control ``TransferFunction``."""
        import control

        return control.tf(self.numerator(output, input_), self.denominator)


def transfer_functions(
    model: LinearModel, outputs: Sequence[str] | None = None
) -> TransferFunction:
    """Return the transfer functions from each road input to each output as polynomials in s.

    Computed from the displacement-input realisation with ``scipy.signal.ss2tf``
    (the output's feedthrough of ``r'`` adds ``s Ey den(s)`` to the numerator).

    Returns
    -------
    TransferFunction
    """
    import scipy.signal

    system = displacement_input_form(model, outputs)
    p, m = system.Cy.shape[0], system.B.shape[1]
    order = system.n_states
    numerators = np.zeros((p, m, order + 2))
    denominator = None
    for j in range(m):
        num, den = scipy.signal.ss2tf(
            system.A, system.B[:, j : j + 1], system.Cy, system.Dy[:, j : j + 1]
        )
        denominator = den
        numerators[:, j, 1:] = num
        numerators[:, j, :-1] += system.Ey[:, j : j + 1] * den[None, :]
    assert denominator is not None
    return TransferFunction(numerators, denominator, system.outputs, system.inputs)


def frequency_response_batch(
    models: Sequence[LinearModel], omega: ArrayLike, outputs: Sequence[str] | None = None
) -> NDArray[np.complex128]:
    """Return the frequency responses of many variants of one model structure at once.

    Pole-residue form from one batched eigendecomposition of the stacked state
    matrices (see :func:`frequency_response`).

    Parameters
    ----------
    models
        Models with the same coordinates, inputs and channels.
    omega
        Angular frequencies [rad/s], ``(K,)``.
    outputs
        Channel labels, all if omitted.

    Returns
    -------
    ndarray
        ``H[v, k, i, j]``, shape ``(n_models, K, p, m)``.
    """
    from .._errors import ModelError

    if not models:
        raise ModelError("the batch is empty")
    first = models[0]
    labels = first.channel_labels if outputs is None else tuple(outputs)
    for model in models[1:]:
        if model.coordinates != first.coordinates or model.inputs != first.inputs:
            raise ModelError("every model of a batch needs the same coordinates and inputs")
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    stacked = stack_displacement_input_forms(models, labels)
    eigenvalues, vectors = np.linalg.eig(stacked["A"])  # (V, 2n), (V, 2n, 2n)
    left = np.linalg.solve(vectors, stacked["B"].astype(complex))  # (V, 2n, m)
    right = stacked["Cy"] @ vectors  # (V, p, 2n)
    poles = 1.0 / (1j * omega[None, :, None] - eigenvalues[:, None, :])  # (V, K, 2n)
    H = np.einsum("vkr,vpr,vrm->vkpm", poles, right, left, optimize=True)
    H += stacked["Dy"][:, None]
    if np.any(stacked["Ey"]):
        H += 1j * omega[None, :, None, None] * stacked["Ey"][:, None]
    return H
