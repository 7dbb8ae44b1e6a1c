"""Modal analysis of the linear form ``M q'' + C q' + K q = ...``.

Two eigenproblems are solved:

* the **damped** one, through the state matrix ``A = [[0, I], [-M^-1 K, -M^-1 C]]``
  (as MATLAB's ``eig``/``damp`` and python-control's ``damp`` do): each complex
  pair ``lambda = -zeta wn +/- j wd`` gives a mode with natural frequency
  ``wn = |lambda|``, damping ratio ``zeta = -Re(lambda) / |lambda|`` and damped
  frequency ``wd = Im(lambda)``; real (overdamped) eigenvalues are reported
  apart;
* the **undamped** one, ``K phi = w^2 M phi``, with M-normalised shapes
  (``phi^T M phi = I``).

Modes are labelled by the coordinate group holding most of the mode's kinetic
energy (``|psi_i|^2 M_ii`` for diagonal ``M``): ``bounce``, ``pitch``,
``roll``, ``<axle> hop``; for a full car's axle the two wheels moving in
opposite phase are ``<axle> tramp``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from .._compat import renamed
from .._errors import ModelError
from ..models._linear import LinearModel
from ..models._realisation import state_matrix

__all__ = ["DampedMode", "ModalAnalysis", "OverdampedMode", "UndampedMode", "modal_analysis"]

#: A body node farther than this from the centre of mass [m] is reported as none.
NODE_LIMIT_M = 1.0e6


@dataclass(frozen=True, eq=False)
class DampedMode:
    """One complex-conjugate pair of eigenvalues of the damped system.

    Attributes
    ----------
    label
        What the mode is, e.g. ``"bounce"``, ``"front hop"``.
    eigenvalue
        The eigenvalue with positive imaginary part [rad/s].
    natural_frequency_rad_s
        ``wn = |lambda|`` [rad/s] (formerly ``natural_frequency``).
    damped_frequency_rad_s
        ``wd = Im(lambda)`` [rad/s] (formerly ``damped_frequency``).
    damping_ratio
        ``zeta = -Re(lambda) / |lambda|`` [-].
    shape
        Complex displacement shape, shape ``(n_dof,)``, scaled so that its
        largest component is 1 (phase 0).
    coordinates
        Labels of the shape's components.
    """

    label: str
    eigenvalue: complex
    natural_frequency_rad_s: float
    damped_frequency_rad_s: float
    damping_ratio: float
    shape: NDArray[np.complex128]
    coordinates: tuple[str, ...]

    natural_frequency = renamed("natural_frequency_rad_s")
    damped_frequency = renamed("damped_frequency_rad_s")

    @property
    def natural_frequency_hz(self) -> float:
        """Natural frequency [Hz]."""
        return self.natural_frequency_rad_s / (2.0 * np.pi)

    @property
    def damped_frequency_hz(self) -> float:
        """Damped natural frequency [Hz]."""
        return self.damped_frequency_rad_s / (2.0 * np.pi)

    def shape_polar(self) -> dict[str, tuple[float, float]]:
        """Return the shape as ``{coordinate: (magnitude, phase [deg])}``."""
        return {
            label: (float(abs(value)), float(np.degrees(np.angle(value))))
            for label, value in zip(self.coordinates, self.shape, strict=True)
        }


@dataclass(frozen=True, eq=False)
class OverdampedMode:
    """A real eigenvalue of the damped system (an overdamped motion).

    Attributes
    ----------
    label
        Dominant coordinate group.
    eigenvalue
        The real eigenvalue [1/s].
    shape
        Real displacement shape, largest component 1.
    coordinates
        Labels of the shape's components.
    """

    label: str
    eigenvalue: float
    shape: NDArray[np.float64]
    coordinates: tuple[str, ...]

    @property
    def time_constant(self) -> float:
        """``-1 / lambda`` [s] (infinite for a zero eigenvalue)."""
        return -1.0 / self.eigenvalue if self.eigenvalue != 0 else float("inf")


@dataclass(frozen=True, eq=False)
class UndampedMode:
    """One mode of ``K phi = w^2 M phi``.

    Attributes
    ----------
    label
        What the mode is.
    frequency_rad_s
        Undamped natural frequency [rad/s] (formerly ``frequency``).
    shape
        M-normalised shape (``phi^T M phi = 1``), sign chosen so that the
        largest component is positive.
    coordinates
        Labels of the shape's components.
    node
        Longitudinal position [m] of the body point with no vertical motion
        (oscillation centre), from the centre of mass, positive forward;
        ``None`` where the model has no pitch, the body does not move, or the
        node is farther than :data:`NODE_LIMIT_M`.
    """

    label: str
    frequency_rad_s: float
    shape: NDArray[np.float64]
    coordinates: tuple[str, ...]
    node: float | None

    frequency = renamed("frequency_rad_s")

    @property
    def frequency_hz(self) -> float:
        """Undamped natural frequency [Hz]."""
        return self.frequency_rad_s / (2.0 * np.pi)

    def normalized_shape(self) -> NDArray[np.float64]:
        """Return the shape scaled so that its largest component is +1."""
        return self.shape / self.shape[np.argmax(np.abs(self.shape))]


@dataclass(frozen=True, eq=False)
class ModalAnalysis:
    """Result of :func:`modal_analysis`.

    Attributes
    ----------
    name, template
        Of the analysed model.
    coordinates
        Labels of the generalised coordinates.
    eigenvalues
        All ``2 n`` eigenvalues of the state matrix [rad/s].
    modes
        Underdamped modes, ascending by natural frequency.
    overdamped
        Real eigenvalues, ascending by magnitude.
    undamped
        Undamped modes, ascending by frequency.
    stable
        True when every eigenvalue has a negative real part.
    proportional_damping
        True when ``C M^-1 K = K M^-1 C`` (classical damping: the undamped
        shapes diagonalise ``C`` and the damped shapes are real).
    """

    name: str
    template: str
    coordinates: tuple[str, ...]
    eigenvalues: NDArray[np.complex128]
    modes: tuple[DampedMode, ...]
    overdamped: tuple[OverdampedMode, ...]
    undamped: tuple[UndampedMode, ...]
    stable: bool
    proportional_damping: bool

    def to_dict(self) -> dict[str, Any]:
        """Return the result as plain JSON-ready data (the ``ridelab modes --json`` contract)."""
        return {
            "vehicle": self.name,
            "model": self.template,
            "stable": self.stable,
            "proportional_damping": self.proportional_damping,
            "modes": [
                {
                    "label": mode.label,
                    "eigenvalue": [float(mode.eigenvalue.real), float(mode.eigenvalue.imag)],
                    "natural_frequency_rad_s": mode.natural_frequency_rad_s,
                    "natural_frequency_hz": mode.natural_frequency_hz,
                    "damped_frequency_rad_s": mode.damped_frequency_rad_s,
                    "damping_ratio": mode.damping_ratio,
                    "shape": {k: list(v) for k, v in mode.shape_polar().items()},
                }
                for mode in self.modes
            ],
            "real_eigenvalues": [mode.eigenvalue for mode in self.overdamped],
            "undamped_modes": [
                {
                    "label": mode.label,
                    "frequency_rad_s": mode.frequency_rad_s,
                    "frequency_hz": mode.frequency_hz,
                    "shape": dict(
                        zip(self.coordinates, map(float, mode.normalized_shape()), strict=True)
                    ),
                    "node_m": mode.node,
                }
                for mode in self.undamped
            ],
        }

    def to_dataframe(self) -> Any:
        """Return the modes as a :class:`pandas.DataFrame`, one row per mode.

        Columns: ``kind`` (damped, overdamped, undamped), ``label``,
        ``natural_frequency_rad_s``, ``natural_frequency_hz``,
        ``damped_frequency_rad_s``, ``damping_ratio``, ``eigenvalue``, ``node_m``.
        """
        import pandas as pd  # heavy: only when a table is asked for

        rows = [
            {
                "kind": "damped",
                "label": m.label,
                "natural_frequency_rad_s": m.natural_frequency_rad_s,
                "natural_frequency_hz": m.natural_frequency_hz,
                "damped_frequency_rad_s": m.damped_frequency_rad_s,
                "damping_ratio": m.damping_ratio,
                "eigenvalue": m.eigenvalue,
                "node_m": None,
            }
            for m in self.modes
        ]
        rows += [
            {"kind": "overdamped", "label": m.label, "eigenvalue": complex(m.eigenvalue)}
            for m in self.overdamped
        ]
        rows += [
            {
                "kind": "undamped",
                "label": m.label,
                "natural_frequency_rad_s": m.frequency_rad_s,
                "natural_frequency_hz": m.frequency_hz,
                "node_m": m.node,
            }
            for m in self.undamped
        ]
        return pd.DataFrame(rows)


def _group(coordinate: str) -> tuple[str, str | None]:
    """Return the label group of a coordinate and, for a side wheel, its side."""
    owner, _, quantity = coordinate.partition(".")
    if owner == "body" and quantity in ("bounce", "pitch", "roll"):
        return quantity, None
    if quantity == "hop":
        for side in ("left", "right"):
            if owner.endswith(f"_{side}"):
                return f"{owner[: -len(side) - 1]} hop", side
        return f"{owner} hop", None
    if quantity in ("bounce", "pitch", "roll", "vertical"):  # another body of a user model
        return f"{owner} {quantity}", None
    return coordinate, None


def _label(shape: NDArray[Any], coordinates: tuple[str, ...], M: NDArray[np.float64]) -> str:
    energy = np.real(np.conj(shape) * (M @ shape))
    groups: dict[str, float] = {}
    sides: dict[str, dict[str, complex]] = {}
    for value, share, coordinate in zip(shape, energy, coordinates, strict=True):
        group, side = _group(coordinate)
        groups[group] = groups.get(group, 0.0) + float(share)
        if side is not None:
            sides.setdefault(group, {})[side] = complex(value)
    ranked = sorted(groups, key=lambda g: groups[g], reverse=True)
    label = ranked[0]
    pair = sides.get(label, {})
    if len(pair) == 2 and np.real(pair["left"] * np.conj(pair["right"])) < 0:
        label = label.replace(" hop", " tramp")
    if len(ranked) > 1 and groups[ranked[1]] >= 0.8 * groups[ranked[0]]:
        # two groups share the mode about equally (a symmetric vehicle): name both
        first, second = ranked[0], ranked[1]
        if first.endswith(" hop") and second.endswith(" hop"):
            a, b = _group_value(shape, coordinates, first), _group_value(shape, coordinates, second)
            phase = "in phase" if np.real(a * np.conj(b)) >= 0 else "anti-phase"
            label = f"axle hop ({phase})"
        else:
            label = f"{first} + {second}"
    return label


def _group_value(shape: NDArray[Any], coordinates: tuple[str, ...], group: str) -> complex:
    """Return the summed shape components of a coordinate group (left + right wheels)."""
    return complex(sum(v for v, c in zip(shape, coordinates, strict=True) if _group(c)[0] == group))


def _node(
    shape: NDArray[np.float64], coordinates: tuple[str, ...], M: NDArray[np.float64]
) -> float | None:
    if "body.bounce" not in coordinates or "body.pitch" not in coordinates:
        return None
    i, j = coordinates.index("body.bounce"), coordinates.index("body.pitch")
    z, theta = float(shape[i]), float(shape[j])
    energy = shape * (M @ shape)
    if energy[i] + energy[j] <= 1e-12 * float(np.sum(energy)) or abs(z) >= NODE_LIMIT_M * abs(
        theta
    ):
        return None
    # the point x with z - x theta = 0 (pitch nose-down positive, x forward)
    return z / theta


def modal_analysis(model: LinearModel) -> ModalAnalysis:
    """Eigenvalues, natural frequencies, damping ratios and mode shapes of a model.

    Parameters
    ----------
    model
        Any :class:`~ridelab.LinearModel`.

    Returns
    -------
    ModalAnalysis
        Damped modes (ascending by natural frequency), overdamped eigenvalues,
        undamped modes (ascending) with node positions, and the stability and
        proportional-damping flags.

    Examples
    --------
    >>> from ridelab import build_model, load_vehicle
    >>> result = modal_analysis(build_model(load_vehicle("rao-car")))
    >>> [round(m.frequency_rad_s, 4) for m in result.undamped]
    [5.8593, 9.4341]
    """
    eigenvalues, vectors = _state_eigen(model)
    scale = max(float(np.max(np.abs(eigenvalues))), np.finfo(float).tiny)
    modes, overdamped = _damped_modes(model, eigenvalues, vectors)
    return ModalAnalysis(
        name=model.name,
        template=model.template,
        coordinates=model.coordinates,
        eigenvalues=eigenvalues,
        modes=modes,
        overdamped=overdamped,
        undamped=_undamped_modes(model),
        stable=bool(np.all(eigenvalues.real < -1e-12 * scale)),
        proportional_damping=_proportional(model.M, model.C, model.K),
    )


def _state_eigen(model: LinearModel) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Return the state matrix's eigenvalues (read-only, rounding noise cleaned) and vectors."""
    A = state_matrix(model.M[None], model.C[None], model.K[None])[0]
    if not np.all(np.isfinite(A)):
        raise ModelError("the state matrix M^-1 K, M^-1 C overflows: check the parameters' scale")
    eigenvalues, vectors = scipy.linalg.eig(A)
    scale = max(float(np.max(np.abs(eigenvalues))), np.finfo(float).tiny)
    # rounding leaves ~1e-16 real parts on an undamped system and on rigid-body zeros
    if not np.any(model.C) and not np.any(model.Cr):
        eigenvalues = 1j * eigenvalues.imag
    eigenvalues = np.where(np.abs(eigenvalues) <= 1e-12 * scale, 0.0, eigenvalues)
    eigenvalues.setflags(write=False)
    return eigenvalues, vectors


def _damped_modes(
    model: LinearModel, eigenvalues: NDArray[np.complex128], vectors: NDArray[np.complex128]
) -> tuple[tuple[DampedMode, ...], tuple[OverdampedMode, ...]]:
    """Return the oscillatory modes (ascending ``wn``) and the real eigenvalues (ascending)."""
    n, coordinates, M = model.n_dof, model.coordinates, model.M
    modes, overdamped = [], []
    for value, vector in zip(eigenvalues, vectors.T, strict=True):
        shape = vector[:n]
        shape = shape / shape[np.argmax(np.abs(shape))]
        shape.setflags(write=False)
        if abs(value.imag) <= 1e-10 * max(abs(value), 1e-300) or value == 0:
            real_shape = np.real(shape)
            overdamped.append(
                OverdampedMode(
                    _label(real_shape, coordinates, M), float(value.real), real_shape, coordinates
                )
            )
        elif value.imag > 0:
            wn = float(abs(value))
            modes.append(
                DampedMode(
                    label=_label(shape, coordinates, M),
                    eigenvalue=complex(value),
                    natural_frequency_rad_s=wn,
                    damped_frequency_rad_s=float(value.imag),
                    damping_ratio=float(-value.real / wn),
                    shape=shape,
                    coordinates=coordinates,
                )
            )
    modes.sort(key=lambda m: m.natural_frequency_rad_s)
    overdamped.sort(key=lambda m: abs(m.eigenvalue))
    return tuple(modes), tuple(overdamped)


def _undamped_modes(model: LinearModel) -> tuple[UndampedMode, ...]:
    """Return the modes of ``K phi = w^2 M phi``, ascending, largest component +1 in sign."""
    coordinates, M = model.coordinates, model.M
    omega_squared, phi = scipy.linalg.eigh(model.K, M)
    undamped = []
    for w2, shape in zip(omega_squared, phi.T, strict=True):
        shape = shape * np.sign(shape[np.argmax(np.abs(shape))])
        shape.setflags(write=False)
        frequency = float(np.sqrt(w2)) if w2 > 0 else 0.0
        undamped.append(
            UndampedMode(
                _label(shape, coordinates, M),
                frequency,
                shape,
                coordinates,
                _node(shape, coordinates, M),
            )
        )
    return tuple(undamped)


def _proportional(M: NDArray[np.float64], C: NDArray[np.float64], K: NDArray[np.float64]) -> bool:
    """Tell whether ``C M^-1 K = K M^-1 C`` (classical damping), to rounding."""
    commutator = C @ np.linalg.solve(M, K) - K @ np.linalg.solve(M, C)
    bound = np.linalg.norm(C) * np.linalg.norm(np.linalg.inv(M)) * np.linalg.norm(K)
    return bool(np.linalg.norm(commutator) <= 1e-9 * bound) if bound > 0 else True
