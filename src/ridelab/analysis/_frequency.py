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

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._compat import renamed, warn_renamed
from .._errors import ParameterError
from ..models._linear import LinearModel
from ..models._stack import FirstOrderForm, LinearStack
from ..roads._wheel_inputs import input_lags
from ._discrete import displacement_input_form

__all__ = [
    "EIGENVECTOR_CONDITION_LIMIT",
    "FrequencyResponse",
    "HarmonicResponse",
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
    """``fresp[..., i, j, k]``: output ``i`` per unit road input ``j`` at ``omega[k]``.

    The axes are python-control's (output, input, frequency), after a leading variant
    axis for a batch (:func:`frequency_response_batch`).

    Attributes
    ----------
    omega
        Angular frequencies [rad/s], shape ``(K,)``.
    fresp
        Complex responses, ``(p, m, K)`` (``(V, p, m, K)`` for a batch), in output units
        per metre of road input.
    output_labels, input_labels
        Labels of the outputs and the road inputs.
    output_units
        SI units of the outputs (per metre of road input).
    """

    omega: NDArray[np.float64]
    fresp: NDArray[np.complex128]
    output_labels: tuple[str, ...]
    input_labels: tuple[str, ...]
    output_units: tuple[str, ...]

    H = renamed(
        "fresp",
        lambda fresp: np.moveaxis(fresp, -1, -3),
        " (axes output, input, frequency; H had frequency, output, input)",
    )
    outputs = renamed("output_labels")
    inputs = renamed("input_labels")
    units = renamed("output_units")

    @property
    def frequency_hz(self) -> NDArray[np.float64]:
        """Frequencies [Hz]."""
        return self.omega / (2.0 * np.pi)

    def __getitem__(self, index: Any) -> NDArray[np.complex128]:
        """Index the former array ``H[v, k, i, j]`` of :func:`frequency_response_batch`."""
        warn_renamed(
            "frequency_response_batch returns a FrequencyResponse: index .fresp[v, i, j, k]"
        )
        return np.moveaxis(self.fresp, -1, -3)[index]

    def __array__(self, dtype: Any = None, copy: Any = None) -> NDArray[np.complex128]:
        """Return the former array ``H[v, k, i, j]`` of :func:`frequency_response_batch`."""
        warn_renamed("frequency_response_batch returns a FrequencyResponse: use .fresp[v, i, j, k]")
        return np.asarray(np.moveaxis(self.fresp, -1, -3), dtype=dtype)

    def to_dataframe(self) -> Any:
        """Return a long :class:`pandas.DataFrame`: a row per output, input and frequency.

        Columns ``variant`` (a batch only), ``output``, ``input``, ``omega``,
        ``frequency_hz``, ``real``, ``imag``, ``magnitude``, ``phase_deg``.
        """
        import pandas as pd  # heavy: only when a table is asked for

        fresp = self.fresp.reshape(-1, *self.fresp.shape[-3:])
        V, p, m, K = fresp.shape
        grid = np.indices((V, p, m, K)).reshape(4, -1)
        values = fresp.ravel()
        frame = pd.DataFrame(
            {
                "variant": grid[0],
                "output": np.asarray(self.output_labels, dtype=object)[grid[1]],
                "input": np.asarray(self.input_labels, dtype=object)[grid[2]],
                "omega": self.omega[grid[3]],
                "frequency_hz": self.frequency_hz[grid[3]],
                "real": values.real,
                "imag": values.imag,
                "magnitude": np.abs(values),
                "phase_deg": np.degrees(np.angle(values)),
            }
        )
        return frame if self.fresp.ndim == 4 else frame.drop(columns="variant")


@dataclass(frozen=True, eq=False)
class HarmonicResponse:
    """The steady state of each output under harmonic road inputs.

    Attributes
    ----------
    omega
        Forcing frequency [rad/s].
    amplitude
        ``(p,)`` output amplitudes [SI].
    phase
        ``(p,)`` output phases [rad] relative to ``sin(omega t)``.
    output_labels, output_units
        Labels and SI units of the outputs.
    """

    omega: float
    amplitude: NDArray[np.float64]
    phase: NDArray[np.float64]
    output_labels: tuple[str, ...]
    output_units: tuple[str, ...]

    def __iter__(self) -> Iterator[NDArray[np.float64]]:
        """Unpack as ``amplitude, phase`` (the former tuple; use the attributes)."""
        warn_renamed("harmonic_steady_state returns a HarmonicResponse: use .amplitude and .phase")
        return iter((self.amplitude, self.phase))

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame` by output: ``amplitude``, ``phase``, ``unit``."""
        import pandas as pd  # heavy: only when a table is asked for

        return pd.DataFrame(
            {"amplitude": self.amplitude, "phase": self.phase, "unit": self.output_units},
            index=pd.Index(self.output_labels, name="output"),
        )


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

    @cached_property
    def upper_half(self) -> tuple[NDArray[np.complex128], ...]:
        """Return the modal terms of the upper half-plane, each standing for its conjugate.

        dgeev returns a complex pair as adjacent exact conjugates, the one with Im > 0
        first; its partner's residue factors are the conjugates of its own, and a real
        eigenvalue's are real, its own "partner": ``right mu + conj(right) mu'`` (the ride
        moments' sum) counts the pair once, and a real eigenvalue twice, so its ``right``
        is halved. Per variant ``(V, A)`` eigenvalues, ``(V, A, m)`` left and ``(V, p, A)``
        right factors, padded with zero terms; and ``(V,)`` whether every eigenvalue is
        paired or real (else the variant takes the direct solve). Kept with the form.
        """
        lam = self.eigenvalues
        first = (lam[:, :-1].imag > 0) & (lam[:, 1:] == np.conj(lam[:, :-1]))
        keep = np.ones(lam.shape, dtype=bool)
        keep[:, 1:] &= ~first  # a pair's partner
        real = lam.imag == 0
        leader = np.zeros(lam.shape, dtype=bool)
        leader[:, :-1] = first
        paired = np.all(~keep | real | leader, axis=1)
        if np.all(keep == keep[0]):  # every variant has its pairs in the same places
            columns = np.flatnonzero(keep[0])
            scale = np.where(real[:, columns], 0.5, 1.0)
            right = self.right[:, :, columns] * scale[:, None, :]
            return lam[:, columns], self.left[:, columns], right, paired
        order = np.argsort(~keep, axis=1, kind="stable")[:, : int(keep.sum(axis=1).max())]
        valid = np.take_along_axis(keep, order, axis=1)
        half = np.where(valid, np.take_along_axis(lam, order, axis=1), -1.0)
        scale = np.where(np.take_along_axis(real, order, axis=1), 0.5, 1.0) * valid
        left = np.take_along_axis(self.left, order[:, :, None], axis=1) * valid[:, :, None]
        right = np.take_along_axis(self.right, order[:, None, :], axis=2) * scale[:, None, :]
        return half, left, right, paired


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
    K = omega.size
    # one product: the poles' terms, then 1 and jw for the feedthroughs D and E, as rows
    # of the residues: [1 / (jw - lambda), 1, jw] @ [R; D; E]
    feedthrough = [forms.D] + ([forms.E] if np.any(forms.E) else [])
    terms = np.empty((V, K, N + len(feedthrough)), dtype=complex)
    terms[:, :, :N] = 1.0 / (1j * omega[None, :, None] - forms.eigenvalues[:, None, :])
    terms[:, :, N] = 1.0
    if len(feedthrough) == 2:
        terms[:, :, N + 1] = 1j * omega
    residues = np.empty((V, N + len(feedthrough), p, m), dtype=complex)
    residues[:, :N] = (forms.right[:, :, :, None] * forms.left[:, None, :, :]).transpose(0, 2, 1, 3)
    for i, matrix in enumerate(feedthrough):
        residues[:, N + i] = matrix
    H = (terms @ residues.reshape(V, -1, p * m)).reshape(V, K, p, m)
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
    return _response(LinearStack.from_models([model], outputs), omega, batch=False)


def _response(stack: LinearStack, omega: NDArray[np.float64], *, batch: bool) -> FrequencyResponse:
    """Return :func:`stack_response` as a :class:`FrequencyResponse` (of one, or a batch)."""
    fresp = np.moveaxis(stack_response(stack, omega), 1, -1)  # (V, p, m, K)
    return FrequencyResponse(
        omega, fresp if batch else fresp[0], stack.outputs, stack.inputs, stack.output_units
    )


def harmonic_steady_state(
    model: LinearModel,
    omega: float,
    amplitude: float,
    input_phases: ArrayLike,
    outputs: Sequence[str] | None = None,
) -> HarmonicResponse:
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
    HarmonicResponse
        ``(p,)`` output amplitudes (SI) and phases [rad] relative to ``sin(omega t)``.
    """
    response = frequency_response(model, [omega], outputs)
    phasor = response.fresp[:, :, 0] @ np.exp(-1j * np.asarray(input_phases, dtype=float))
    return HarmonicResponse(
        float(omega),
        amplitude * np.abs(phasor),
        np.angle(phasor),
        response.output_labels,
        response.output_units,
    )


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
        With one input, ``"road"``: ``fresp`` has shape ``(p, 1, K)``.
    """
    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError("speed", f"{speed:g} m/s must be positive")
    response = frequency_response(model, omega, outputs)
    delays = input_lags(model) / speed
    phasors = np.exp(-1j * response.omega[:, None] * delays[None, :])  # (K, m)
    fresp = np.einsum("pmk,km->pk", response.fresp, phasors)[:, None, :]
    return FrequencyResponse(
        response.omega, fresp, response.output_labels, ("road",), response.output_units
    )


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
    output_labels, input_labels
        Labels (formerly ``outputs`` and ``inputs``).
    """

    numerators: NDArray[np.float64]
    denominator: NDArray[np.float64]
    output_labels: tuple[str, ...]
    input_labels: tuple[str, ...]

    outputs = renamed("output_labels")
    inputs = renamed("input_labels")

    def numerator(self, output: str, input_: str) -> NDArray[np.float64]:
        """Return the numerator coefficients of ``output / input_``, leading zeros removed."""
        coefficients = self.numerators[
            self.output_labels.index(output), self.input_labels.index(input_)
        ]
        nonzero = np.flatnonzero(np.abs(coefficients) > 1e-14 * np.abs(coefficients).max())
        return coefficients[nonzero[0] :] if nonzero.size else np.zeros(1)

    def response(self, s: ArrayLike) -> NDArray[np.complex128]:
        """Evaluate all entries at complex frequencies ``s`` [rad/s], shape ``(p, m, K)``."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        num = np.polynomial.polynomial.polyval(s, self.numerators[..., ::-1].transpose(2, 0, 1))
        return num / np.polyval(self.denominator, s)

    def __call__(self, s: ArrayLike) -> NDArray[np.complex128]:
        """Evaluate all entries at ``s``, shape ``(K, p, m)``: the former order of ``response``."""
        warn_renamed(
            "TransferFunction(s) is (frequency, output, input): use .response(s), "
            "(output, input, frequency)"
        )
        return np.moveaxis(self.response(s), -1, 0)

    def to_control(self, output: str, input_: str) -> Any:
        """Return one entry as a python-control ``TransferFunction``."""
        import control  # optional: python-control is not a dependency

        return control.tf(self.numerator(output, input_), self.denominator)

    def to_dataframe(self) -> Any:
        """Return a long :class:`pandas.DataFrame`: a row per output, input and power of ``s``.

        Columns ``output``, ``input``, ``power``, ``numerator``, ``denominator``.
        """
        import pandas as pd  # heavy: only when a table is asked for

        p, m, L = self.numerators.shape
        grid = np.indices((p, m, L)).reshape(3, -1)
        power = L - 1 - grid[2]
        den = self.denominator[::-1]
        return pd.DataFrame(
            {
                "output": np.asarray(self.output_labels, dtype=object)[grid[0]],
                "input": np.asarray(self.input_labels, dtype=object)[grid[1]],
                "power": power,
                "numerator": self.numerators.ravel(),
                "denominator": np.where(
                    power < den.size, den[np.minimum(power, den.size - 1)], 0.0
                ),
            }
        )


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
    FrequencyResponse
        ``fresp[v, i, j, k]``, shape ``(n_models, p, m, K)``.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    return _response(LinearStack.from_models(models, outputs), omega, batch=True)
