"""Random-road response in the frequency domain, and ride metrics.

A tyre running at speed ``V`` over a road of spatial PSD ``Gd(n)`` sees the
temporal PSD ``G(f) = Gd(f / V) / V`` [m^2/Hz]. Tyre ``j``, ``d_j`` behind the
front one, sees it ``tau_j = d_j / V`` later, and tyres on the other track
with coherence ``gamma(n)``. The cross-spectral matrix of the inputs is

    S_jk(f) = G(f) gamma_jk(f) exp(-j w (tau_j - tau_k)),

and each output's PSD is ``S_y(f) = sum_jk H_j(jw) S_jk(f) conj(H_k(jw))``
(Newland, *An Introduction to Random Vibrations*, 3rd ed., Sec. 7.3). Tyres on
one track are fully coherent, so with the delayed sums ``T = sum_j H_j e^(-jw tau_j)``
over all tyres and ``L``, ``R`` over the left (``y > 0``) and right (``y < 0``) ones,

    S_y(f) = G(f) (|T|^2 - 2 (1 - gamma) Re(L conj(R))),

exactly, without the ``(m, m)`` matrix at each frequency.

RMS values are the square roots of ``integral S_y df`` over the road band, by the
quadrature of :mod:`ridelab.analysis._quadrature`, one grid per variant placed by its
own poles. Every ride metric, of one model or of a batch of variants, comes from
:func:`ride_moments`: the pole-residue forms of the variants and one compiled pass that
accumulates the integrals (nothing of the size of a grid times the outputs is kept), and,
for a variant whose eigenvectors are ill-conditioned, the same integrals of the
direct-solve frequency response (:func:`ridelab.analysis._frequency.stack_response`).
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._compat import renamed
from .._errors import ModelError, ParameterError
from ..models._linear import LinearModel
from ..models._stack import LinearStack
from ..models._templates import body_point_channels
from ..roads._random import isotropic_coherence
from ..roads._wheel_inputs import road_function, wheel_inputs
from ..standards.iso_2631_1 import (
    comfort_reaction,
    weighted_acceleration,
    weighting_poles,
    weighting_squared,
)
from ..standards.iso_8608 import RoughnessSpectrum
from ._discrete import blas_one_thread
from ._frequency import PoleResidueForm, _direct_response, pole_residue_form, stack_response
from ._nonlinear import simulate_nonlinear
from ._quadrature import UNDAMPED_RATIO, quadrature_grid, quadrature_grids
from ._simulate import simulate, time_grid

__all__ = [
    "TRACKS",
    "RideMetrics",
    "RideMetricsBatch",
    "RoadResponse",
    "ride_metrics",
    "ride_metrics_time_domain",
    "ride_moments",
    "road_response",
]

FloatArray = NDArray[np.float64]

#: Relations of the left and right tracks that :func:`road_response` accepts.
TRACKS = ("identical", "independent", "correlated")


@dataclass(frozen=True, eq=False)
class RoadResponse:
    """Output PSDs under a random road.

    Attributes
    ----------
    frequency_hz
        ``(K,)`` [Hz].
    psd
        ``(p, K)`` one-sided PSDs [unit^2/Hz].
    output_labels, output_units
        Labels and SI units (formerly ``outputs`` and ``units``).
    weights
        ``(K,)`` quadrature weights [Hz] of ``frequency_hz`` (``integral S df = psd @ weights``)
        when it is the default quadrature grid; ``None`` for a given grid, which :meth:`rms`
        integrates by the trapezoidal rule.
    """

    frequency_hz: FloatArray
    psd: FloatArray
    output_labels: tuple[str, ...]
    output_units: tuple[str, ...]
    weights: FloatArray | None = None

    outputs = renamed("output_labels")
    units = renamed("output_units")

    def rms(self, weight: ArrayLike | None = None) -> FloatArray:
        """Return the RMS of each output, optionally weighted by ``|W(f)|``, shape ``(p,)``."""
        psd = self.psd if weight is None else self.psd * np.asarray(weight, float) ** 2
        if self.weights is not None:
            return np.sqrt(psd @ self.weights)
        return np.sqrt(np.trapezoid(psd, self.frequency_hz, axis=-1))

    def __getitem__(self, label: str) -> FloatArray:
        """Return the PSD of output ``label``."""
        return self.psd[self.output_labels.index(label)]

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame`: ``frequency_hz``, then one PSD column per output."""
        import pandas as pd  # heavy: only when a table is asked for

        frame = pd.DataFrame(self.psd.T, columns=list(self.output_labels))
        frame.insert(0, "frequency_hz", self.frequency_hz)
        return frame


def road_response(
    model: LinearModel,
    spectrum: RoughnessSpectrum,
    speed: float,
    outputs: Sequence[str] | None = None,
    *,
    tracks: str = "identical",
    frequency_hz: ArrayLike | None = None,
) -> RoadResponse:
    """Return the output PSDs of a model running at ``speed`` over a random road.

    Parameters
    ----------
    model
        The linear model (its ``input_positions`` give delays and tracks).
    spectrum
        The road's roughness (e.g. :func:`ridelab.standards.iso_8608.class_spectrum`).
    speed
        Forward speed [m/s], > 0.
    outputs
        Channel labels, all if omitted.
    tracks
        Left/right relation for two-track models: ``"identical"``,
        ``"independent"`` or ``"correlated"`` (isotropic coherence).
    frequency_hz
        Frequency grid [Hz]; if omitted, the quadrature grid over the road band
        (:func:`~ridelab.analysis._quadrature.quadrature_grid`, a few hundred points placed
        by the modes), whose weights :meth:`RoadResponse.rms` then uses. Pass a dense grid
        to plot the PSDs.

    Returns
    -------
    RoadResponse
    """
    check_road_scenario(speed, tracks)
    stack = LinearStack.from_models([model], outputs)
    forms = pole_residue_form(stack.first_order())
    tau = stack.input_lags()[0] / speed
    if frequency_hz is None:
        low, high = spectrum.n_min * speed, spectrum.n_max * speed
        check_damped(forms.eigenvalues[0], low, high)
        f, weights = quadrature_grid(forms.eigenvalues[0], low, high, float(np.ptp(tau)))
    else:
        f, weights = np.atleast_1d(np.asarray(frequency_hz, dtype=float)), None
    n = f / speed
    groups, gamma = track_mixing(stack.input_positions[:, :, 1], tracks, n[None], spectrum)
    # the products are small: BLAS threads would only add their start-up, and, spinning on
    # after it, slow everything that follows on a busy machine (5x on a full car)
    with blas_one_thread():
        H = stack_response(stack, 2.0 * np.pi * f, forms)[0]
        psd = mixed_psd(H, 2.0 * np.pi * f, tau, groups[0], gamma[0])
    road = spectrum.psd(n) / speed  # temporal PSD at each tyre [m^2/Hz]
    return RoadResponse(f, road * psd, stack.outputs, stack.output_units, weights)


def check_road_scenario(speed: float, tracks: str) -> None:
    """Raise :class:`ParameterError` for a speed that is not positive or an unknown ``tracks``."""
    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError("speed", f"{speed:g} m/s must be positive")
    if tracks not in TRACKS:
        raise ParameterError("tracks", f"{tracks!r}: expected identical, independent or correlated")


def check_damped(eigenvalues: NDArray[np.complex128], low: float, high: float) -> None:
    """Raise :class:`ModelError` for a mode in ``[low, high]`` [Hz] that is not damped.

    Its response to a random road has an infinite variance: no grid gives a finite answer.
    """
    suspect = _undamped_in_band(eigenvalues[None], low, high)[0]
    for value in eigenvalues[suspect]:
        natural = abs(value) / (2.0 * np.pi)
        raise ModelError(
            f"the mode at {natural:.4g} Hz has damping ratio {-value.real / abs(value):.2g},"
            f" in the road band {low:.4g}-{high:.4g} Hz: its variance on a random road is"
            " infinite"
        )


def _undamped_in_band(lam: NDArray[np.complex128], low: float, high: float) -> NDArray[np.bool_]:
    """Mark the eigenvalues ``(V, N)`` of undamped modes in ``[low, high]`` [Hz]."""
    magnitude = np.abs(lam)
    natural = magnitude / (2.0 * np.pi)
    undamped = (lam.imag > 0) & (-lam.real <= UNDAMPED_RATIO * magnitude)
    return undamped & (natural >= low) & (natural <= high)


def track_mixing(
    y: FloatArray, tracks: str, n: FloatArray, spectrum: RoughnessSpectrum
) -> tuple[FloatArray, FloatArray]:
    """Return the tyre groups of the delayed sums and the tracks' coherence (module notes).

    Parameters
    ----------
    y
        ``(V, m)`` lateral position of each road input [m].
    tracks
        One of :data:`TRACKS`.
    n
        ``(V, K)`` spatial frequencies [cycles/m].
    spectrum
        The road's roughness (its waviness shapes the isotropic coherence).

    Returns
    -------
    groups, gamma
        ``(V, G, m)``: ``G = 1`` (every tyre) on one track or identical tracks, else
        ``G = 3`` (every tyre, the left ones, the right ones); ``(V, K)``: the coherence
        of the two tracks (1 for identical ones).
    """
    V, m = y.shape
    two_track = tracks != "identical" and bool(np.any(y > 0) and np.any(y < 0))
    if not two_track:
        return np.ones((V, 1, m)), np.ones_like(n)
    groups = np.stack([np.ones_like(y), y > 0, y < 0], axis=1).astype(float)
    if tracks == "independent":
        return groups, np.zeros_like(n)
    width = np.max(y, axis=1) - np.min(y, axis=1)
    return groups, isotropic_coherence(n, width[:, None], spectrum.waviness)


def mixed_psd(
    H: NDArray[np.complex128],
    omega: FloatArray,
    tau: FloatArray,
    groups: FloatArray,
    gamma: FloatArray,
) -> FloatArray:
    """Return ``|T|^2 - 2 (1 - gamma) Re(L conj R)`` per unit road PSD, ``(p, K)`` (module notes).

    ``H`` ``(K, p, m)`` is the frequency response at ``omega`` ``(K,)`` [rad/s], ``tau``
    ``(m,)`` [s] the inputs' delays, ``groups`` ``(G, m)`` and ``gamma`` ``(K,)`` as
    :func:`track_mixing` gives them.
    """
    phasors = np.exp(-1j * np.outer(omega, tau))  # (K, m)
    sums = np.einsum("kpj,kj,gj->gpk", H, phasors, groups)  # (G, p, K)
    psd = np.abs(sums[0]) ** 2
    if groups.shape[0] == 3:
        psd -= 2.0 * (1.0 - gamma) * np.real(sums[1] * np.conj(sums[2]))
    return psd


@dataclass(frozen=True)
class RideMetrics:
    """Ride comfort, suspension travel and road holding of a vehicle on a random road.

    Attributes
    ----------
    body_acceleration_rms
        Unweighted RMS vertical acceleration at the seat point (the centre of
        mass if none) [m/s^2].
    weighted_acceleration_rms
        The same under the ISO 2631-1 weighting [m/s^2].
    comfort
        ISO 2631-1 Annex C.2.3 reaction to the weighted value.
    suspension_travel_rms
        RMS suspension deflection per corner [m].
    travel_ratio
        ``suspension_travel_rms`` over the available travel, per corner, when
        an available travel is given.
    dynamic_tire_load_ratio_rms
        RMS dynamic tyre force over the static tyre load, per corner [-].
    weighting
        The weighting used.
    """

    body_acceleration_rms: float
    weighted_acceleration_rms: float
    comfort: str
    suspension_travel_rms: dict[str, float]
    travel_ratio: dict[str, float] | None
    dynamic_tire_load_ratio_rms: dict[str, float]
    weighting: str

    def to_dict(self) -> dict[str, Any]:
        """Return the ``ridelab ride --json`` contract."""
        data: dict[str, Any] = {
            "body_acceleration_rms": self.body_acceleration_rms,
            "weighted_acceleration_rms": self.weighted_acceleration_rms,
            "comfort": self.comfort,
            "suspension_travel_rms": dict(self.suspension_travel_rms),
            "dynamic_tire_load_ratio_rms": dict(self.dynamic_tire_load_ratio_rms),
            "weighting": self.weighting,
        }
        if self.travel_ratio is not None:
            data["travel_ratio"] = dict(self.travel_ratio)
        return data

    def to_dataframe(self) -> Any:
        """Return a one-row :class:`pandas.DataFrame` of every figure.

        Per-corner figures are columns ``<metric>.<corner>``, as
        :meth:`RideMetricsBatch.columns` names them.
        """
        import pandas as pd  # heavy: only when a table is asked for

        row: dict[str, Any] = {
            "body_acceleration_rms": self.body_acceleration_rms,
            "weighted_acceleration_rms": self.weighted_acceleration_rms,
            "comfort": self.comfort,
        }
        for name in ("suspension_travel_rms", "travel_ratio", "dynamic_tire_load_ratio_rms"):
            for corner, value in (getattr(self, name) or {}).items():
                row[f"{name}.{corner}"] = value
        row["weighting"] = self.weighting
        return pd.DataFrame([row])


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

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame`, a row per variant and speed, a column per figure."""
        import pandas as pd  # heavy: only when a table is asked for

        V = self.body_acceleration_rms.shape[0]
        index = pd.MultiIndex.from_product(
            [range(V), self.speeds.tolist()], names=["variant", "speed"]
        )
        return pd.DataFrame({k: v.ravel() for k, v in self.columns().items()}, index=index)


def ride_metrics(
    model: LinearModel,
    spectrum: RoughnessSpectrum,
    speed: float,
    *,
    seat: tuple[float, float] | None = None,
    travel: float | None = None,
    weighting: str = "Wk",
    tracks: str = "identical",
) -> RideMetrics:
    """Return ride metrics of a model on a random road, from the frequency domain.

    The RMS values are integrals of the output PSDs over the road band by the quadrature of
    :func:`~ridelab.analysis._quadrature.quadrature_grid` (about 200 points for a half car,
    relative error ~1e-7 or less): :func:`ride_moments` on the batch of one. A model's
    stacked ride channels, pole-residue form and static tyre loads are kept between calls
    (models are frozen), so a second call on the same model, at another speed say, skips
    them.

    Parameters
    ----------
    model
        The linear model.
    spectrum
        The road's roughness.
    speed
        Forward speed [m/s].
    seat
        ``(x, y)`` of the seat from the centre of mass [m]; the centre of mass if omitted.
    travel
        Available suspension travel [m], for the travel ratio.
    weighting
        ISO 2631-1 weighting of the vertical acceleration.
    tracks
        Left/right relation for two-track models.

    Returns
    -------
    RideMetrics

    Raises
    ------
    ModelError
        If a mode in the road band is undamped (damping ratio below
        :data:`~ridelab.analysis._quadrature.UNDAMPED_RATIO`): its variance on a random
        road is infinite.

    Examples
    --------
    >>> from ridelab import build_model, load_vehicle
    >>> from ridelab.standards.iso_8608 import class_spectrum
    >>> metrics = ride_metrics(build_model(load_vehicle("ctms-bus")), class_spectrum("C"), 20.0)
    >>> metrics.comfort
    'fairly uncomfortable'
    """
    check_travel(travel)
    check_road_scenario(speed, tracks)
    setup = _ride_setup(model, seat)
    check_damped(setup.forms.eigenvalues[0], spectrum.n_min * speed, spectrum.n_max * speed)
    with blas_one_thread():
        rms, weighted = ride_moments(setup.stack, setup.forms, spectrum, speed, weighting, tracks)
    return _metrics(setup, rms[0], float(weighted[0]), travel, weighting)


def check_travel(travel: float | None) -> None:
    """Raise :class:`ParameterError` for an available travel that is given but not positive."""
    if travel is not None and not (np.isfinite(travel) and travel > 0):
        raise ParameterError("travel", f"{travel:g} m must be positive")


def ride_moments(
    stack: LinearStack,
    forms: PoleResidueForm,
    spectrum: RoughnessSpectrum,
    speed: float,
    weighting: str,
    tracks: str,
) -> tuple[FloatArray, FloatArray]:
    """Return the RMS of each output ``(V, p)`` and the weighted RMS of the first ``(V,)``.

    Each variant on its own quadrature grid (:func:`quadrature_grids`, placed by its poles
    and the weighting's); the pole-residue integrals in one compiled pass
    (:func:`_moments`), the direct-solve response for variants whose eigenvectors are
    ill-conditioned. A variant with an undamped mode in the road band gets ``inf``.

    Parameters
    ----------
    stack, forms
        The variants and their pole-residue forms.
    spectrum, speed, weighting, tracks
        The road, the speed [m/s], the ISO 2631-1 weighting of the first output and the
        left/right relation of the tracks.

    Returns
    -------
    rms, weighted
    """
    lam = forms.eigenvalues
    V = lam.shape[0]
    low, high = spectrum.n_min * speed, spectrum.n_max * speed
    tau = stack.input_lags() / speed  # (V, m)
    extra = weighting_poles(weighting)
    poles = np.concatenate([lam, np.broadcast_to(extra, (V, extra.size))], axis=1)
    f, weights = quadrature_grids(poles, low, high, np.ptp(tau, axis=1))
    n = f / speed
    road = weights * spectrum.psd(n) / speed  # quadrature weight x temporal PSD [m^2]
    squared = weighting_squared(weighting, f)
    groups, gamma = track_mixing(stack.input_positions[:, :, 1], tracks, n, spectrum)
    ms = np.zeros((V, stack.Dq.shape[1]))
    aw = np.zeros(V)
    half, left, right, paired = forms.upper_half
    trusted = forms.trusted & paired
    arrays = (2.0 * np.pi * f, road, squared, gamma, groups, tau, trusted)
    arrays += (half, left, right, forms.D, forms.E)
    _moments(*(np.ascontiguousarray(a) for a in arrays), ms, aw)
    for v in np.flatnonzero(~trusted).tolist():
        omega = 2.0 * np.pi * f[v]
        H = _direct_response(stack, np.array([v]), omega)[0]
        psd = mixed_psd(H, omega, tau[v], groups[v], gamma[v]) * road[v]
        ms[v], aw[v] = psd.sum(axis=1), psd[0] @ squared[v]
    rms, weighted = np.sqrt(ms), np.sqrt(aw)
    undamped = np.any(_undamped_in_band(lam, low, high), axis=1)
    rms[undamped], weighted[undamped] = np.inf, np.inf
    return rms, weighted


def ride_metrics_time_domain(
    model: LinearModel,
    road: Any,
    speed: float,
    duration: float,
    *,
    dt: float = 1e-3,
    nonlinearities: Sequence[Any] = (),
    seat: tuple[float, float] | None = None,
    travel: float | None = None,
    weighting: str = "Wk",
    settle: float = 5.0,
    rtol: float = 1e-6,
) -> RideMetrics:
    """Return ride metrics from a time simulation, for vehicles with nonlinear elements.

    The same figures as :func:`ride_metrics`, estimated from a run of ``duration``
    over ``road`` (any road: a random road is realised from its seed), the first
    ``settle`` seconds discarded. With ``nonlinearities`` the run takes the
    nonlinear path (:func:`ridelab.simulate_nonlinear`); the weighting is the
    ISO 2631-1 time-domain filter at ``1 / dt``.

    Parameters
    ----------
    model
        The linear model.
    road
        A road profile, track pair or random road.
    speed
        Forward speed [m/s].
    duration
        Simulated time [s], longer than ``settle``.
    dt
        Time step [s].
    nonlinearities
        Nonlinear elements (tyre lift-off, bump stops, ...), none for the linear path.
    seat, travel, weighting
        As :func:`ride_metrics`.
    settle
        Initial time left out of the statistics [s].
    rtol
        Relative tolerance of the nonlinear path. A sampled (random or measured)
        road is linear between its samples, so its slope kinks at every sample:
        the adaptive solver then takes steps no longer than the sample spacing
        and the nonlinear path runs far slower than the linear one (seconds per
        simulated second on a rough road).

    Returns
    -------
    RideMetrics
    """
    if not duration > settle:
        raise ParameterError(
            "duration", f"{duration:g} s must exceed the settling time {settle:g} s"
        )
    check_travel(travel)
    setup = _ride_setup(model, seat)
    with_seat, outputs = setup.with_seat, list(setup.stack.outputs)
    t = time_grid(duration, dt)
    if nonlinearities:
        road_at = road_function(with_seat, road, speed, t_start=0.0, t_end=float(t[-1]))
        result = simulate_nonlinear(
            with_seat, t, list(nonlinearities), road_at, outputs=outputs, rtol=rtol
        )
    else:
        result = simulate(with_seat, t, wheel_inputs(with_seat, road, speed, t), outputs=outputs)
    settled = t >= settle
    weighted = weighted_acceleration(result[outputs[0]], 1.0 / dt, weighting)[settled]
    rms = np.sqrt(np.mean(result.outputs[:, settled] ** 2, axis=1))
    aw = float(np.sqrt(np.mean(weighted**2)))
    return _metrics(setup, rms, aw, travel, weighting)


@dataclass(frozen=True, eq=False)
class _RideSetup:
    """What the ride metrics of one model and seat need besides the road.

    Attributes
    ----------
    with_seat
        The model with its seat channels (the model itself without a seat).
    stack
        That model, stacked (a batch of one) on the ride outputs:
        the seat (or centre-of-mass) acceleration, then each corner's suspension
        deflection, then each corner's tyre force.
    forms
        Its pole-residue form.
    corners
        Corner names, in input order.
    static_tire_loads
        Static load of each corner's tyre [N], ``(n_corners,)``.
    """

    with_seat: LinearModel
    stack: LinearStack
    forms: PoleResidueForm
    corners: tuple[str, ...]
    static_tire_loads: FloatArray


#: Ride setups by model (weakly, by identity: models are frozen) and seat.
_SETUPS: weakref.WeakKeyDictionary[LinearModel, dict[Any, _RideSetup]] = weakref.WeakKeyDictionary()
_SETUPS_PER_MODEL = 8


def ride_outputs(
    model: LinearModel, seat: tuple[float, float] | None
) -> tuple[LinearModel, tuple[str, ...]]:
    """Return the model with its seat channels and the ride outputs, in :func:`_metrics` order.

    The outputs: the seat (or centre-of-mass) acceleration, then each corner's suspension
    deflection, then each corner's tyre force.
    """
    if seat is None:
        with_seat, point = model, "body.bounce_acceleration"
    else:
        with_seat, point = body_point_channels(model, "seat", *seat), "seat.acceleration"
    corners = [label.removesuffix(".road") for label in model.inputs]
    outputs = (
        point,
        *(f"{c}.suspension_deflection" for c in corners),
        *(f"{c}.tire_force" for c in corners),
    )
    return with_seat, outputs


def _ride_setup(model: LinearModel, seat: tuple[float, float] | None) -> _RideSetup:
    """Return the ride setup of ``model`` with ``seat``, kept per model (models are frozen)."""
    key = None if seat is None else tuple(float(v) for v in seat)
    setups = _SETUPS.get(model)
    if setups is not None and key in setups:
        return setups[key]
    with_seat, outputs = ride_outputs(model, seat)
    stack = LinearStack.from_models([with_seat], outputs)
    corners = tuple(label.removesuffix(".road") for label in model.inputs)
    loads = stack.static_outputs()[0, 1 + len(corners) :]
    loads.setflags(write=False)
    setup = _RideSetup(with_seat, stack, pole_residue_form(stack.first_order()), corners, loads)
    if setups is None:
        setups = _SETUPS.setdefault(model, {})
    if len(setups) >= _SETUPS_PER_MODEL:  # a few seats per model, oldest out
        setups.pop(next(iter(setups)))
    setups[key] = setup
    return setup


def _metrics(
    setup: _RideSetup,
    rms: FloatArray,
    weighted: float,
    travel: float | None,
    weighting: str,
) -> RideMetrics:
    """Return the :class:`RideMetrics` from the RMS values of the setup's outputs."""
    n = len(setup.corners)
    travel_rms = dict(zip(setup.corners, rms[1 : 1 + n].tolist(), strict=True))
    loads = (rms[1 + n :] / setup.static_tire_loads).tolist()
    return RideMetrics(
        body_acceleration_rms=float(rms[0]),
        weighted_acceleration_rms=weighted,
        comfort=comfort_reaction(weighted),
        suspension_travel_rms=travel_rms,
        travel_ratio={c: v / travel for c, v in travel_rms.items()} if travel else None,
        dynamic_tire_load_ratio_rms=dict(zip(setup.corners, loads, strict=True)),
        weighting=weighting,
    )


@numba.njit(cache=True, nogil=True, fastmath=True)
def _moments(
    omega,
    road,
    weighting,
    gamma,
    groups,
    tau,
    trusted,
    lam,
    left,
    right,
    D,
    E,
    ms,
    aw,
):  # pragma: no cover - compiled
    """Accumulate the quadratures of the output PSDs of every trusted variant, in one pass.

    For variant ``v`` at node ``k`` (``jw = j omega[v, k]``): the phasors
    ``e_j = exp(-jw tau[v, j])``, for each tyre group ``g`` the delayed sums
    ``T_gp = sum_r right[p, r] (sum_j left[r, j] e_j G_gj) / (jw - lam_r)
    + sum_j (D + jw E)[p, j] e_j G_gj``, and the PSD per unit road PSD
    ``S_p = |T_0p|^2 - 2 (1 - gamma) Re(T_1p conj T_2p)`` (the second term only with
    three groups). ``ms[v, p] += road S_p`` and ``aw[v] += road weighting S_0``, where
    ``road`` holds the quadrature weights times the road's PSD and ``weighting`` the
    weighting's ``|W|^2``. Nothing of size ``(V, K, ...)`` is stored.

    The modal terms are those of the upper half-plane
    (:attr:`~ridelab.analysis._frequency.PoleResidueForm.upper_half`), each
    standing for its conjugate: with ``mu, mu'`` the modal terms of ``lam`` and
    ``conj(lam)``, ``right mu + conj(right) mu' = X (u + u') - Y (v - v') +
    j (X (v + v') + Y (u - u'))`` (``right = X + jY``, ``mu = u + jv``) costs half the
    products of two terms, and ``left . e`` and ``conj(left) . e`` come from the same four
    real dot products.

    Parameters
    ----------
    omega, road, weighting, gamma : (V, K) float64
    groups : (V, G, m) float64
    tau : (V, m) float64
    trusted : (V,) bool, the variants to accumulate
    lam : (V, A) complex128
    left : (V, A, m) complex128
    right : (V, p, A) complex128
    D, E : (V, p, m) float64
    ms : (V, p) float64, accumulated
    aw : (V,) float64, accumulated
    """
    V, K = omega.shape
    G, m = groups.shape[1], groups.shape[2]
    A = lam.shape[1]
    P = right.shape[1]
    phase_cos = np.empty(m)
    phase_sin = np.empty(m)
    cosines = np.empty(m)
    sines = np.empty(m)
    terms = np.empty((4, A))
    sums = np.empty((G, P, 2))
    for v in range(V):
        if not trusted[v]:
            continue
        for k in range(K):
            weight = road[v, k]
            if weight == 0.0:
                continue
            w = omega[v, k]
            for j in range(m):
                angle = -w * tau[v, j]
                phase_cos[j] = math.cos(angle)
                phase_sin[j] = math.sin(angle)
            for g in range(G):
                for j in range(m):
                    cosines[j] = phase_cos[j] * groups[v, g, j]
                    sines[j] = phase_sin[j] * groups[v, g, j]
                for r in range(A):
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
                    # mu = (left . e) / (jw - lam), the division as conj / |.|^2, and its
                    # partner conj(left) . e / (jw - conj(lam))
                    b = w - pole.imag
                    b2 = w + pole.imag
                    scale = 1.0 / (a * a + b * b)
                    scale2 = 1.0 / (a * a + b2 * b2)
                    gr, gi = ac - bs, as_ + bc
                    hr, hi = ac + bs, as_ - bc
                    u = (gr * a + gi * b) * scale
                    vv = (gi * a - gr * b) * scale
                    u2 = (hr * a + hi * b2) * scale2
                    v2 = (hi * a - hr * b2) * scale2
                    terms[0, r] = u + u2
                    terms[1, r] = vv - v2
                    terms[2, r] = vv + v2
                    terms[3, r] = u - u2
                for p in range(P):
                    re = 0.0
                    im = 0.0
                    for r in range(A):
                        X, Y = right[v, p, r].real, right[v, p, r].imag
                        re += X * terms[0, r] - Y * terms[1, r]
                        im += X * terms[2, r] + Y * terms[3, r]
                    for j in range(m):
                        # (D + jw E) e_j
                        d, e = D[v, p, j], w * E[v, p, j]
                        re += d * cosines[j] - e * sines[j]
                        im += d * sines[j] + e * cosines[j]
                    sums[g, p, 0] = re
                    sums[g, p, 1] = im
            for p in range(P):
                value = sums[0, p, 0] ** 2 + sums[0, p, 1] ** 2
                if G == 3:
                    cross = sums[1, p, 0] * sums[2, p, 0] + sums[1, p, 1] * sums[2, p, 1]
                    value -= 2.0 * (1.0 - gamma[v, k]) * cross
                ms[v, p] += weight * value
                if p == 0:
                    aw[v] += weight * weighting[v, k] * value


def modal_metrics(forms: PoleResidueForm, n_modes: int) -> dict[str, FloatArray]:
    """Return the natural frequencies [Hz] and damping ratios [-] of each variant's modes.

    The oscillatory modes (eigenvalue pairs, the one with positive imaginary part) are
    numbered by ascending natural frequency, ``mode1`` the lowest; a variant with fewer
    oscillatory modes (some overdamped) has NaN in the columns it lacks.

    Parameters
    ----------
    forms
        The variants' pole-residue forms.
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
