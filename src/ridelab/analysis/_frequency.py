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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ParameterError
from ..models._linear import LinearModel
from ..models._stack import FirstOrderForm, LinearStack
from ..roads._wheel_inputs import input_lags
from ._discrete import displacement_input_form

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
    "stack_response",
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
#: The form's relative error is about the condition number times the unit roundoff, so
#: 1e5 keeps it near 1e-11 (a defective pair, whose eigenvectors are parallel to within
#: the square root of the roundoff, has a condition number of 1e7 to 1e9).
EIGENVECTOR_CONDITION_LIMIT = 1e5


@dataclass(frozen=True, eq=False)
class PoleResidueForm:
    """``H(jw) = right diag(1 / (jw - eigenvalues)) left + D + jw E`` of ``V`` variants.

    Attributes
    ----------
    eigenvalues
        Eigenvalues of the state matrices [rad/s], ``(V, N)``.
    left
        ``V^-1 B``, ``(V, N, m)`` (``V`` the eigenvectors).
    right
        ``C V``, ``(V, p, N)``.
    D, E
        Feedthroughs of ``r`` and ``r'``, ``(V, p, m)``.
    condition
        ``(V,)``: 1-norm condition number of each variant's eigenvectors [-] (within a
        factor ``N`` of the 2-norm one); ``inf`` for a defective variant.
    """

    eigenvalues: NDArray[np.complex128]
    left: NDArray[np.complex128]
    right: NDArray[np.complex128]
    D: NDArray[np.float64]
    E: NDArray[np.float64]
    condition: NDArray[np.float64]

    @property
    def trusted(self) -> NDArray[np.bool_]:
        """``(V,)``: the eigenvectors are well enough conditioned for the form."""
        return self.condition < EIGENVECTOR_CONDITION_LIMIT


def pole_residue_form(form: FirstOrderForm) -> PoleResidueForm:
    """Return the pole-residue forms of first-order realisations, from one eigendecomposition each.

    ``A = V diag(lambda) V^-1`` turns ``C (jw I - A)^-1 B`` into
    ``(C V) diag(1 / (jw - lambda)) (V^-1 B)``.

    Parameters
    ----------
    form
        The variants' first-order forms (:meth:`ridelab.models.LinearStack.first_order`).

    Returns
    -------
    PoleResidueForm
    """
    eigenvalues, vectors = np.linalg.eig(form.A)
    try:
        inverse = np.linalg.inv(vectors)
    except np.linalg.LinAlgError:  # some variant is defective: invert one by one
        inverse = np.full_like(vectors, np.nan)
        for v in range(len(vectors)):
            try:
                inverse[v] = np.linalg.inv(vectors[v])
            except np.linalg.LinAlgError:  # exactly dependent eigenvectors
                pass
    # 1-norm condition number from the inverse needed anyway (an SVD would cost as much as eig)
    condition = np.abs(vectors).sum(axis=1).max(axis=1) * np.abs(inverse).sum(axis=1).max(axis=1)
    return PoleResidueForm(
        eigenvalues=eigenvalues,
        left=inverse @ form.B,
        right=form.C @ vectors,
        D=form.D,
        E=form.E,
        condition=np.where(np.isfinite(condition), condition, np.inf),
    )


def stack_response(
    stack: LinearStack, omega: ArrayLike, forms: PoleResidueForm | None = None
) -> NDArray[np.complex128]:
    """Return the frequency responses of stacked variants, ``(V, K, p, m)``.

    Every path that computes a frequency response comes here: the pole-residue form of
    each variant where its eigenvectors are well conditioned, and the direct solve
    ``(K - w^2 M + jw C) Q = Kr + jw Cr`` (module notes) of the others.

    Parameters
    ----------
    stack
        The variants' linear forms and output rows.
    omega
        Angular frequencies [rad/s], ``(K,)``.
    forms
        Their pole-residue forms, if the caller has them already.

    Returns
    -------
    ndarray
        ``H[v, k, i, j]``: output ``i`` per unit road input ``j`` at ``omega[k]``.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if forms is None:
        forms = pole_residue_form(stack.first_order())
    V, p, N = forms.right.shape
    m = forms.left.shape[2]
    residues = (forms.right[:, :, :, None] * forms.left[:, None, :, :]).transpose(0, 2, 1, 3)
    poles = 1.0 / (1j * omega[None, :, None] - forms.eigenvalues[:, None, :])  # (V, K, N)
    H = (poles @ residues.reshape(V, N, p * m)).reshape(V, -1, p, m)
    H += forms.D[:, None]
    if np.any(forms.E):
        H += 1j * omega[None, :, None, None] * forms.E[:, None]
    untrusted = np.flatnonzero(~forms.trusted)
    if untrusted.size:
        H[untrusted] = _direct_response(stack, untrusted, omega)
    return H


def _direct_response(
    stack: LinearStack, variants: NDArray[np.intp], omega: NDArray[np.float64]
) -> NDArray[np.complex128]:
    """Return the responses of some variants by the solve ``(K - w^2 M + jw C) Q = Kr + jw Cr``.

    ``y = (Dq + jw Dv + (jw)^2 Da) Q + Er + jw Erd``, ``(U, K, p, m)`` for ``U`` variants.
    """
    jw = 1j * omega[None, :, None, None]
    M, C, K = (a[variants][:, None] for a in (stack.M, stack.C, stack.K))
    Kr, Cr = (a[variants][:, None] for a in (stack.Kr, stack.Cr))
    Q = np.linalg.solve(K + jw * C + jw**2 * M, Kr + jw * Cr)  # (U, K, n, m)
    # one product over all frequencies: [Dq Dv Da] (p, 3n) @ [Q; jw Q; (jw)^2 Q] (3n, m)
    stacked = np.concatenate([Q, jw * Q, jw**2 * Q], axis=2)  # (U, K, 3n, m)
    rows = np.concatenate([stack.Dq, stack.Dv, stack.Da], axis=2)[variants][:, None]
    H = rows @ stacked
    Er, Erd = stack.Er[variants][:, None], stack.Erd[variants][:, None]
    if np.any(Er) or np.any(Erd):
        H = H + (Er + jw * Erd)
    return H


def frequency_response(
    model: LinearModel, omega: ArrayLike, outputs: Sequence[str] | None = None
) -> FrequencyResponse:
    """Return the response of each output to each road input at the angular frequencies ``omega``.

    Evaluated in pole-residue form from one eigendecomposition of the state matrix,
    ``H(jw) = sum_k R_k / (jw - lambda_k) + D + jw E`` (a few products per
    frequency), or, when the eigenvectors are ill-conditioned (near-repeated,
    defective modes), by the second-order solve of the module notes.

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
    stack = LinearStack.from_models([model], outputs)
    H = stack_response(stack, omega)[0]
    return FrequencyResponse(omega, H, stack.outputs, stack.inputs, stack.output_units)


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
        import control  # optional: python-control is not a dependency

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
    import scipy.signal  # heavy: only when polynomials are asked for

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

    The evaluation of :func:`frequency_response`, batched: pole-residue forms from one
    batched eigendecomposition, and the direct solve for ill-conditioned variants.

    Parameters
    ----------
    models
        Models with the same coordinates and inputs.
    omega
        Angular frequencies [rad/s], ``(K,)``.
    outputs
        Channel labels, all if omitted.

    Returns
    -------
    ndarray
        ``H[v, k, i, j]``, shape ``(n_models, K, p, m)``.
    """
    return stack_response(LinearStack.from_models(models, outputs), omega)
