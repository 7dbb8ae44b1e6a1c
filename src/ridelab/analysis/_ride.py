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

RMS values are the square roots of ``integral S_y df`` over the road band
``[n_min V, n_max V]``, by composite Gauss-Legendre quadrature in ``u = ln f``
(:func:`quadrature_grid`). In ``u`` a damped pole ``lambda = -zeta wn + j wd``
of the response lies at ``ln(wn / 2 pi) + j arcsin(zeta)``: a distance ``~zeta``
from the real axis, the width of its resonance peak. Panel edges at
``0, +-delta, +-3 delta, +-9 delta, ...`` around each pole (``delta = arcsin(zeta)``)
keep it outside the Bernstein ellipse of parameter ``2 + sqrt(3) = 3.7`` of every
panel, so that 6 points per panel converge like ``3.7^(-12) ~ 1e-7`` however light
the damping (Trefethen, *Approximation Theory and Approximation Practice*, Ch. 19).
Poles farther from the axis than the widest panel (the ISO 2631-1 weightings')
need no grading; the smooth remainder (road spectrum, weighting, coherence) is
resolved by that widest panel, and the wheelbase-delay factor
``exp(-jw (tau_j - tau_k))`` by a largest phase change per panel. About 200
points give a half car's figures to ~1e-8 (tested against dense grids to 1e-6
over random vehicles); the 1236-point trapezoidal grid used before reached
3e-6, and 2e-4 on a lightly damped quarter car.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ModelError, ParameterError
from ..models._linear import LinearModel
from ..roads._random import isotropic_coherence
from ..roads._wheel_inputs import input_lags
from ..standards.iso_8608 import RoughnessSpectrum
from ._discrete import blas_one_thread
from ._frequency import PoleResidueForm, _second_order_response, pole_residue_form

__all__ = [
    "RideMetrics",
    "RoadResponse",
    "quadrature_grid",
    "ride_metrics",
    "ride_metrics_time_domain",
    "road_response",
]

FloatArray = NDArray[np.float64]

#: Gauss-Legendre points per panel of :func:`quadrature_grid`.
GAUSS_POINTS = 6
#: Ratio of successive panel widths away from a pole [-]: 3 keeps the pole outside the
#: Bernstein ellipse of parameter ``2 + sqrt(3) = 3.7`` of every panel.
GRADING = 3.0
#: Widest panel in ``ln f`` [-], for the smooth parts of the integrand.
MAX_PANEL_LOG = 0.5
#: Largest change of a delay phase ``2 pi f (tau_j - tau_k)`` over one panel [rad].
MAX_PANEL_PHASE = 1.5 * np.pi
#: Damping ratio [-] below which a mode counts as undamped: its variance on a random
#: road is infinite, and the grading stops at this distance from the real axis.
UNDAMPED_RATIO = 1e-9
#: Relations of the left and right tracks that :func:`road_response` accepts.
TRACKS = ("identical", "independent", "correlated")

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(GAUSS_POINTS)
#: Grading offsets in units of a pole's offset, ``0, +-1, +-GRADING, +-GRADING^2, ...``, far
#: enough for a damping ratio of UNDAMPED_RATIO over any band (``GRADING^40 > 1e19``).
_LEVELS = 40
_STEPS = GRADING ** np.arange(_LEVELS)
_GRADED_STEPS = np.concatenate([[0.0], np.stack([_STEPS, -_STEPS], axis=1).ravel()])
_LOG_GRADING = float(np.log(GRADING))


def quadrature_grid(
    poles: ArrayLike, low: float, high: float, lag: float = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Return the nodes [Hz] and weights [Hz] of a quadrature over ``[low, high]`` (module notes).

    ``sum(weights * g(nodes))`` approximates ``integral g(f) df`` for a ``g`` that is a
    smooth function of ``ln f`` times rational functions with poles at ``poles`` and
    factors ``exp(-j 2 pi f t)`` with ``|t| <= lag``.

    Parameters
    ----------
    poles
        Poles of the integrand in the ``s`` plane [rad/s] (the model's eigenvalues,
        a weighting's poles); those with ``Im <= 0`` are ignored (the integrand is
        real, so they mirror the others), as are zeros.
    low, high
        Band [Hz], ``0 < low < high``.
    lag
        Largest delay difference [s] in the integrand, ``>= 0``.

    Returns
    -------
    nodes, weights
        ``(K,)`` each, nodes ascending.

    Examples
    --------
    >>> f, w = quadrature_grid([-1.0 + 10.0j], 0.1, 10.0)
    >>> round(float(w @ (1.0 / f)), 12) == round(float(np.log(100.0)), 12)
    True
    """
    u_low, u_high = math.log(low), math.log(high)
    # a pole's image in u = ln f: centre ln(|lambda| / 2 pi), offset arcsin(zeta); poles
    # farther off the axis than the widest panel need no grading (rho >= 2 + sqrt 5 there).
    # A handful of poles: plain Python beats a dozen NumPy calls on tiny arrays.
    centres, offsets, levels = [], [], 1
    for pole in np.asarray(poles, dtype=complex).ravel().tolist():
        magnitude = abs(pole)
        if pole.imag <= 0:
            continue
        offset = max(math.asin(abs(pole.real) / magnitude), UNDAMPED_RATIO)
        if offset < MAX_PANEL_LOG:
            centre = math.log(magnitude / (2.0 * math.pi))
            reach = max(abs(centre - u_low), abs(centre - u_high))
            levels = max(levels, int(math.log(reach / offset) / _LOG_GRADING) + 2)
            centres.append(centre)
            offsets.append(offset)
    steps = _GRADED_STEPS[: 2 * min(levels, _LEVELS) + 1]
    graded = (np.array(centres)[:, None] + np.array(offsets)[:, None] * steps).ravel()
    # points outside the band clip onto its ends, where they leave empty panels
    edges = np.sort(np.concatenate([[u_low, u_high], np.clip(graded, u_low, u_high)]))
    width = np.diff(edges)
    # split each panel into equal parts no wider than the smooth and the delay limits
    allowed = MAX_PANEL_LOG
    if lag > 0:
        allowed = np.minimum(allowed, MAX_PANEL_PHASE / (2.0 * math.pi * lag) / np.exp(edges[1:]))
    parts = np.ceil(width / allowed).astype(int)
    sub = np.repeat(width / np.maximum(parts, 1), parts)  # the parts' widths, in order
    half = 0.5 * sub
    middle = (u_low - half) + np.cumsum(sub)
    nodes = np.exp(middle[:, None] + half[:, None] * _GAUSS_NODES).ravel()
    return nodes, (half[:, None] * _GAUSS_WEIGHTS).ravel() * nodes  # df = f du


@dataclass(frozen=True, eq=False)
class RoadResponse:
    """Output PSDs under a random road.

    Attributes
    ----------
    frequency_hz
        ``(K,)`` [Hz].
    psd
        ``(p, K)`` one-sided PSDs [unit^2/Hz].
    outputs, units
        Labels and SI units.
    weights
        ``(K,)`` quadrature weights [Hz] of ``frequency_hz`` (``integral S df = psd @ weights``)
        when it is the default :func:`quadrature_grid`; ``None`` for a given grid, which
        :meth:`rms` integrates by the trapezoidal rule.
    """

    frequency_hz: FloatArray
    psd: FloatArray
    outputs: tuple[str, ...]
    units: tuple[str, ...]
    weights: FloatArray | None = None

    def rms(self, weight: ArrayLike | None = None) -> FloatArray:
        """Return the RMS of each output, optionally weighted by ``|W(f)|``, shape ``(p,)``."""
        psd = self.psd if weight is None else self.psd * np.asarray(weight, float) ** 2
        if self.weights is not None:
            return np.sqrt(psd @ self.weights)
        return np.sqrt(np.trapezoid(psd, self.frequency_hz, axis=-1))

    def __getitem__(self, label: str) -> FloatArray:
        """Return the PSD of output ``label``."""
        return self.psd[self.outputs.index(label)]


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
        (:func:`quadrature_grid`, a few hundred points placed by the modes), whose
        weights :meth:`RoadResponse.rms` then uses. Pass a dense grid to plot the PSDs.

    Returns
    -------
    RoadResponse
    """
    f, weights, psd, labels, units = _road_psd(
        model, spectrum, speed, outputs, tracks, frequency_hz
    )
    return RoadResponse(f, psd, labels, units, weights)


def _road_psd(
    model: LinearModel,
    spectrum: RoughnessSpectrum,
    speed: float,
    outputs: Sequence[str] | None,
    tracks: str,
    frequency_hz: ArrayLike | None,
    extra_poles: ArrayLike = (),
) -> tuple[FloatArray, FloatArray | None, FloatArray, tuple[str, ...], tuple[str, ...]]:
    """Return the grid, its weights (``None`` for a given grid), the PSDs, labels and units.

    ``extra_poles`` [rad/s] are further poles of the integrand (a weighting's) that the
    quadrature grid is to resolve.
    """
    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError("speed", f"{speed:g} m/s must be positive")
    if tracks not in TRACKS:
        raise ParameterError("tracks", f"{tracks!r}: expected identical, independent or correlated")
    form = pole_residue_form(model, outputs)
    tau = input_lags(model) / speed
    if frequency_hz is None:
        low, high = spectrum.n_min * speed, spectrum.n_max * speed
        _check_damped(form.eigenvalues, low, high)
        poles = np.concatenate([form.eigenvalues, np.asarray(extra_poles, dtype=complex)])
        f, weights = quadrature_grid(poles, low, high, float(tau.max() - tau.min()))
    else:
        f, weights = np.atleast_1d(np.asarray(frequency_hz, dtype=float)), None
    omega = 2 * np.pi * f
    n = f / speed
    road = spectrum.psd(n) / speed  # temporal PSD at each tyre [m^2/Hz]
    groups = gamma = None
    if tracks != "identical":
        y = np.array([position[1] for position in model.input_positions])
        if np.any(y > 0) and np.any(y < 0):
            # the delayed sums of the module notes: all tyres, the left ones, the right ones
            groups = np.stack([np.ones_like(y), y > 0, y < 0], axis=1).astype(float)
            width = float(y.max() - y.min())
            gamma = (
                np.zeros_like(n)
                if tracks == "independent"
                else isotropic_coherence(n, width, spectrum.waviness)
            )
    # the products are small: BLAS threads would only add their start-up, and, spinning on
    # after it, slow everything that follows on a busy machine (5x on a full car)
    with blas_one_thread():
        sums = _delayed_sums(model, form, omega, tau, groups)  # (g, p, K)
    psd = np.abs(sums[0]) ** 2
    if gamma is not None:
        psd -= 2.0 * (1.0 - gamma) * np.real(sums[1] * np.conj(sums[2]))
    return f, weights, road * psd, form.outputs, form.units


def _check_damped(eigenvalues: NDArray[np.complex128], low: float, high: float) -> None:
    """Raise :class:`ModelError` for a mode in ``[low, high]`` [Hz] that is not damped.

    Its response to a random road has an infinite variance: no grid gives a finite answer.
    """
    magnitude = np.abs(eigenvalues)
    suspect = (eigenvalues.imag > 0) & (-eigenvalues.real <= UNDAMPED_RATIO * magnitude)
    for value in eigenvalues[suspect]:
        natural = abs(value) / (2.0 * np.pi)
        if low <= natural <= high:
            raise ModelError(
                f"the mode at {natural:.4g} Hz has damping ratio {-value.real / abs(value):.2g},"
                f" in the road band {low:.4g}-{high:.4g} Hz: its variance on a random road is"
                " infinite"
            )


def _delayed_sums(
    model: LinearModel,
    form: PoleResidueForm,
    omega: FloatArray,
    tau: FloatArray,
    groups: FloatArray | None,
) -> NDArray[np.complex128]:
    """Return ``sum_j H_pj(jw) exp(-jw tau_j) groups[j, g]``, shape ``(g, p, K)``.

    ``groups`` ``(m, g)`` selects the tyres of each sum; all of them (``g = 1``) if ``None``.
    In pole-residue form the delays enter before the residues, so that every product is a
    plain two-dimensional one over ``g K`` rows, whatever the number of inputs.
    """
    K = omega.size
    phasors = np.exp(-1j * np.outer(omega, tau))  # (K, m)
    if groups is not None:
        phasors = (groups.T[:, None, :] * phasors[None, :, :]).reshape(-1, tau.size)  # (g K, m)
    g = phasors.shape[0] // K
    if form.trusted:
        jw = 1j * np.tile(omega, g)[:, None]
        modal = (phasors @ form.left.T) / (jw - form.eigenvalues[None, :])  # (g K, 2n)
        sums = modal @ form.right.T + phasors @ form.Dy.T
        if form.Ey.any():
            sums += jw * (phasors @ form.Ey.T)
        return sums.reshape(g, K, -1).transpose(0, 2, 1)
    channels = tuple(model.channel(o) for o in form.outputs)
    H = _second_order_response(model, omega, channels).H  # (K, p, m)
    return np.einsum("kpj,gkj->gpk", H, phasors.reshape(g, K, -1))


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
    :func:`quadrature_grid` (about 200 points for a half car, relative error ~1e-7 or
    less). A model's pole-residue form and ride channels are kept between calls (models
    are frozen), so a second call on the same model, at another speed say, skips them.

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
        :data:`UNDAMPED_RATIO`): its variance on a random road is infinite.

    Examples
    --------
    >>> from ridelab import build_model, load_vehicle
    >>> from ridelab.standards.iso_8608 import class_spectrum
    >>> metrics = ride_metrics(build_model(load_vehicle("ctms-bus")), class_spectrum("C"), 20.0)
    >>> metrics.comfort
    'fairly uncomfortable'
    """
    setup = _ride_channels(model, seat, travel)
    weighting_poles = _weighting_form(weighting)[2]
    f, weights, psd, _, _ = _road_psd(
        setup.with_seat, spectrum, speed, setup.outputs, tracks, None, weighting_poles
    )
    assert weights is not None  # the quadrature grid: no frequencies were given
    weighted = float(np.sqrt((psd[0] * _weighting_squared(weighting, f)) @ weights))
    return _metrics(setup, np.sqrt(psd @ weights), weighted, travel, weighting)


@lru_cache(maxsize=32)
def _weighting_form(name: str) -> tuple[float, NDArray[np.complex128], NDArray[np.complex128]]:
    """Return the gain, zeros and poles [rad/s] of an ISO 2631-1 weighting's ``W(s)``.

    Cached: the weightings are constants, and building their polynomials costs more than
    the rest of a ride-metrics call.
    """
    from ..standards.iso_2631_1 import weighting as lookup

    num, den = lookup(name).analog()
    num = np.trim_zeros(num, "f")
    zeros, poles = np.roots(num).astype(complex), np.roots(den).astype(complex)
    zeros.setflags(write=False)
    poles.setflags(write=False)
    return float(num[0] / den[0]), zeros, poles


def _weighting_squared(name: str, frequency_hz: FloatArray) -> FloatArray:
    """Return ``|W(j 2 pi f)|^2`` of a weighting, from its zeros and poles.

    ``|jw - z|^2 = Re(z)^2 + (w - Im z)^2`` is real arithmetic: no complex Horner steps,
    which would cost more than all of the quadrature.
    """
    gain, zeros, poles = _weighting_form(name)
    omega = 2.0 * np.pi * frequency_hz[None, :]  # factors on the first axis: fast products
    top = np.prod((omega - zeros.imag[:, None]) ** 2 + zeros.real[:, None] ** 2, axis=0)
    bottom = np.prod((omega - poles.imag[:, None]) ** 2 + poles.real[:, None] ** 2, axis=0)
    return gain**2 * top / bottom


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
    from ..roads._wheel_inputs import road_function, wheel_inputs
    from ..standards.iso_2631_1 import weighted_acceleration
    from ._nonlinear import simulate_nonlinear
    from ._simulate import simulate, time_grid

    if not duration > settle:
        raise ParameterError(
            "duration", f"{duration:g} s must exceed the settling time {settle:g} s"
        )
    setup = _ride_channels(model, seat, travel)
    with_seat, outputs = setup.with_seat, list(setup.outputs)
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
    """What the ride metrics of one model and seat need besides the responses.

    Attributes
    ----------
    with_seat
        The model with its seat channels (the model itself without a seat).
    outputs
        The ride outputs: the seat (or centre-of-mass) acceleration, then each corner's
        suspension deflection, then each corner's tyre force.
    corners
        Corner names, in input order.
    static_tire_loads
        Static load of each corner's tyre [N], ``(n_corners,)``.
    """

    with_seat: LinearModel
    outputs: tuple[str, ...]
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
    from ..models._templates import body_point_channels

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
    """Return the ride channels and static tyre loads of ``model`` with ``seat``, kept per model.

    Kept because a seat makes a new model each time, which would defeat the pole-residue
    forms kept for it (:func:`ridelab.analysis._frequency.pole_residue_form`).
    """
    from ._nonlinear import static_forces

    key = None if seat is None else tuple(float(v) for v in seat)
    setups = _SETUPS.get(model)
    if setups is not None and key in setups:
        return setups[key]
    with_seat, outputs = ride_outputs(model, seat)
    corners = tuple(label.removesuffix(".road") for label in model.inputs)
    statics = dict(zip([e.label for e in model.elements], static_forces(model), strict=True))
    loads = np.array([statics[with_seat.channel(f"{c}.tire_force").element] for c in corners])
    loads.setflags(write=False)
    setup = _RideSetup(with_seat, outputs, corners, loads)
    if setups is None:
        setups = _SETUPS.setdefault(model, {})
    if len(setups) >= _SETUPS_PER_MODEL:  # a few seats per model, oldest out
        setups.pop(next(iter(setups)))
    setups[key] = setup
    return setup


def _ride_channels(
    model: LinearModel, seat: tuple[float, float] | None, travel: float | None
) -> _RideSetup:
    """Check ``travel`` and return the ride setup of ``model`` with ``seat``."""
    if travel is not None and not (np.isfinite(travel) and travel > 0):
        raise ParameterError("travel", f"{travel:g} m must be positive")
    return _ride_setup(model, seat)


def _metrics(
    setup: _RideSetup,
    rms: FloatArray,
    weighted: float,
    travel: float | None,
    weighting: str,
) -> RideMetrics:
    """Return the :class:`RideMetrics` from the RMS values of the setup's outputs."""
    from ..standards.iso_2631_1 import comfort_reaction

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
