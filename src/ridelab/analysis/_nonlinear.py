"""Nonlinear time simulation: tyre lift-off, bump stops, nonlinear dampers and springs.

When to use which path
----------------------
* :func:`ridelab.simulate` (linear) is exact for piecewise-linear road inputs
  and fast; use it whenever every element is linear.
* :func:`simulate_nonlinear` integrates ``M q'' = -sum_e a_e F_e(delta_e, delta_e')``
  with an adaptive Runge-Kutta method (``scipy.integrate.solve_ivp``, DOP853)
  and event location at every kink of a force law (a tyre leaving or meeting
  the road, a bump stop engaging, a damper changing direction or slope), so
  that no step straddles a kink. Use it when a tyre may leave the road, a bump
  stop may be hit, or a damper or spring is not linear. The integration also
  restarts where a tyre meets a kink of its road (a bump's edges), so no step
  straddles one or steps over a bump; a road that does not list its kinks (a
  sampled profile) bounds the steps by the output time step instead.
  With no nonlinearity active, both paths agree: to the integration tolerance
  for a free response; under a road to the linear path's interpolation of the
  road between samples, ``O(dt^2)`` (this path evaluates the road function
  itself), and ``O(dt)`` at a step in the road. Where a step meets a tyre with
  damping, both give the damper's impulse, a jump of ``M^-1 Cr dr`` in the
  rates (with lift-off, a step down gives none: a tyre cannot pull).

Each element ``e`` of the linear model keeps its deflection
``delta_e = a_e . q + b_e . r`` (compression positive, from static
equilibrium) and, unless a nonlinearity replaces it, its force
``k_e delta_e + c_e delta_e'``. The nonlinearities:

* :class:`TireLiftOff`: a tyre cannot pull. Its total force
  ``F_static + k delta + c delta'`` is clipped at zero, so the dynamic force
  never goes below ``-F_static``. Static loads come from gravity
  (``g = 9.80665 m/s^2``) on every mass, through ``K q_static = f_gravity``.
* :class:`BumpStop`: an extra spring ``k_stop (delta - clearance)`` once the
  deflection passes ``clearance`` in compression (or ``-clearance`` in rebound).
* :class:`AsymmetricDamper`: damping ``compression`` for ``delta' > 0`` and
  ``rebound`` for ``delta' < 0`` [N s/m], replacing the linear damping.
* :class:`PiecewiseDamper`: force [N] against velocity [m/s], linear between
  points and extrapolated from the end segments, replacing the linear damping.
* :class:`ProgressiveSpring`: force [N] against deflection [m] from static
  equilibrium, through ``(0, 0)``, replacing the linear spring.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ModelError, ParameterError, unknown_name
from ..models._linear import GRAVITY, LinearModel
from ..models._stack import LinearStack
from ._simulate import SimulationResult, _uniform_step, check_time_step

__all__ = [
    "GRAVITY",
    "AsymmetricDamper",
    "BumpStop",
    "PiecewiseDamper",
    "ProgressiveSpring",
    "TireLiftOff",
    "simulate_nonlinear",
    "static_forces",
]

FloatArray = NDArray[np.float64]


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise ParameterError(name, f"{value:g} must be positive")
    return value


@dataclass(frozen=True)
class TireLiftOff:
    """Tyres that cannot pull on the road.

    Parameters
    ----------
    elements
        Tyre element labels (e.g. ``("front.tire",)``); every tyre if empty.
    """

    elements: tuple[str, ...] = ()


@dataclass(frozen=True)
class BumpStop:
    """A bump (or rebound) stop on an element's deflection.

    Parameters
    ----------
    element
        Element label, e.g. ``"front.suspension"``.
    clearance
        Free travel from static equilibrium before the stop engages [m], > 0.
    stiffness
        Stop rate [N/m], > 0.
    direction
        ``"compression"`` (bump stop) or ``"rebound"``.
    """

    element: str
    clearance: float
    stiffness: float
    direction: Literal["compression", "rebound"] = "compression"

    def __post_init__(self) -> None:
        object.__setattr__(self, "clearance", _positive("clearance", self.clearance))
        object.__setattr__(self, "stiffness", _positive("stiffness", self.stiffness))
        if self.direction not in ("compression", "rebound"):
            raise ParameterError(
                "direction", f"{self.direction!r}: expected compression or rebound"
            )


@dataclass(frozen=True)
class AsymmetricDamper:
    """Different damping in compression and rebound.

    Parameters
    ----------
    element
        Element label.
    compression, rebound
        Damping coefficients [N s/m], >= 0, for ``delta' > 0`` and ``delta' < 0``.
    """

    element: str
    compression: float
    rebound: float

    def __post_init__(self) -> None:
        for name in ("compression", "rebound"):
            value = float(getattr(self, name))
            if not (np.isfinite(value) and value >= 0):
                raise ParameterError(name, f"{value:g} N·s/m must be zero or positive")
            object.__setattr__(self, name, value)


def _table(name: str, x: ArrayLike, y: ArrayLike) -> tuple[FloatArray, FloatArray]:
    x, y = np.array(x, dtype=float), np.array(y, dtype=float)
    if x.ndim != 1 or x.shape != y.shape or x.size < 2:
        raise ParameterError(name, "needs at least two points of equal-length arrays")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ParameterError(name, "points must be finite")
    if np.any(np.diff(x) <= 0):
        raise ParameterError(name, "abscissae must increase")
    if not (x[0] <= 0 <= x[-1]) or abs(np.interp(0.0, x, y)) > 1e-12 * max(1.0, np.abs(y).max()):
        raise ParameterError(name, "the curve must pass through (0, 0)")
    x.setflags(write=False)
    y.setflags(write=False)
    return x, y


def _interp_extrapolate(x: FloatArray, y: FloatArray, value: FloatArray) -> FloatArray:
    inside = np.interp(value, x, y)
    low = y[0] + (value - x[0]) * (y[1] - y[0]) / (x[1] - x[0])
    high = y[-1] + (value - x[-1]) * (y[-1] - y[-2]) / (x[-1] - x[-2])
    return np.where(value < x[0], low, np.where(value > x[-1], high, inside))


@dataclass(frozen=True, eq=False)
class PiecewiseDamper:
    """A damper force [N] against deflection rate [m/s], piecewise linear.

    Parameters
    ----------
    element
        Element label.
    velocity
        Rates [m/s], increasing, spanning 0.
    force
        Forces [N] (compression positive), ``0`` at zero rate.
    """

    element: str
    velocity: FloatArray
    force: FloatArray

    def __post_init__(self) -> None:
        v, f = _table("velocity", self.velocity, self.force)
        object.__setattr__(self, "velocity", v)
        object.__setattr__(self, "force", f)


@dataclass(frozen=True, eq=False)
class ProgressiveSpring:
    """A spring force [N] against deflection from static equilibrium [m], piecewise linear.

    Parameters
    ----------
    element
        Element label.
    deflection
        Deflections [m], increasing, spanning 0.
    force
        Dynamic forces [N] (compression positive), ``0`` at zero deflection.
    """

    element: str
    deflection: FloatArray
    force: FloatArray

    def __post_init__(self) -> None:
        d, f = _table("deflection", self.deflection, self.force)
        object.__setattr__(self, "deflection", d)
        object.__setattr__(self, "force", f)


Nonlinearity = TireLiftOff | BumpStop | AsymmetricDamper | PiecewiseDamper | ProgressiveSpring


def static_forces(model: LinearModel, gravity: float = GRAVITY) -> FloatArray:
    """Return each element's static force [N] under gravity (compression positive).

    Gravity acts on every :class:`~ridelab.Inertia` of kind ``"mass"`` along its
    velocity map (its vertical motion); the static displacements solve
    ``K q_s = f_g`` with the road at zero.

    Returns
    -------
    ndarray
        ``(n_elements,)``, in the order of ``model.elements``.
    """
    stack = LinearStack.from_models([model], outputs=(), gravity=gravity)
    q_static = stack.static_coordinates()[0]
    return np.array([e.stiffness * (e.coordinate_map @ q_static) for e in model.elements])


class _ForceLaw:
    """Element forces ``F(delta, delta')`` with the nonlinearities applied, and their kinks."""

    def __init__(self, model: LinearModel, nonlinearities: Sequence[Nonlinearity]) -> None:
        labels = [e.label for e in model.elements]
        self.k = np.array([e.stiffness for e in model.elements])
        self.c = np.array([e.damping for e in model.elements])
        self.static = static_forces(model)
        self.lift_off = np.zeros(len(labels), dtype=bool)
        self.stops: list[tuple[int, float, float]] = []  # (element, signed clearance, rate)
        self.asymmetric: dict[int, tuple[float, float]] = {}
        self.dampers: dict[int, PiecewiseDamper] = {}
        self.springs: dict[int, ProgressiveSpring] = {}

        def index(label: str) -> int:
            if label not in labels:
                raise ParameterError("element", unknown_name("element", label, labels))
            return labels.index(label)

        for item in nonlinearities:
            if isinstance(item, TireLiftOff):
                chosen = item.elements or tuple(e.label for e in model.elements if e.kind == "tire")
                if not chosen:
                    raise ModelError("tyre lift-off needs tyre elements; this model has none")
                for label in chosen:
                    i = index(label)
                    if model.elements[i].kind != "tire":
                        raise ParameterError("element", f"{label!r} is not a tyre")
                    self.lift_off[i] = True
            elif isinstance(item, BumpStop):
                sign = 1.0 if item.direction == "compression" else -1.0
                self.stops.append((index(item.element), sign * item.clearance, item.stiffness))
            elif isinstance(item, AsymmetricDamper):
                self.asymmetric[index(item.element)] = (item.compression, item.rebound)
            elif isinstance(item, PiecewiseDamper):
                self.dampers[index(item.element)] = item
            elif isinstance(item, ProgressiveSpring):
                self.springs[index(item.element)] = item
            else:
                raise ParameterError("nonlinearities", f"{item!r} is not a nonlinearity")
        for i in set(self.asymmetric) & set(self.dampers):
            raise ParameterError("element", f"{labels[i]!r} has two damper laws")

    def __call__(self, delta: FloatArray, rate: FloatArray) -> FloatArray:
        """Return the dynamic element forces (static load excluded), ``(n_elements,)``."""
        spring = self.k * delta
        for i, law in self.springs.items():
            spring[i] = _interp_extrapolate(law.deflection, law.force, np.array(delta[i]))
        damper = self.c * rate
        for i, (compression, rebound) in self.asymmetric.items():
            damper[i] = (compression if rate[i] > 0 else rebound) * rate[i]
        for i, law in self.dampers.items():
            damper[i] = _interp_extrapolate(law.velocity, law.force, np.array(rate[i]))
        force = spring + damper
        for i, clearance, stiffness in self.stops:
            beyond = delta[i] - clearance
            if beyond * np.sign(clearance) > 0:
                force[i] += stiffness * beyond
        if np.any(self.lift_off):
            total = self.static + force
            force = np.where(self.lift_off & (total < 0), -self.static, force)
        return force

    def kinks(self) -> list[tuple[Callable[[FloatArray, FloatArray], float], float]]:
        """Return ``(g, tolerance)`` pairs: ``g(delta, rate)`` is zero at a kink of a force law.

        ``tolerance`` is the size below which ``g`` counts as zero (a value sitting
        on a kink, such as a damper at rest, arms no event).
        """
        kinks: list[tuple[Callable[[FloatArray, FloatArray], float], float]] = []
        for i in np.flatnonzero(self.lift_off):
            k, c, s = self.k[i], self.c[i], self.static[i]
            kinks.append((lambda d, v, i=i, k=k, c=c, s=s: s + k * d[i] + c * v[i], 1e-9 * s))
        for i, clearance, _ in self.stops:
            kinks.append((lambda d, v, i=i, x=clearance: d[i] - x, 1e-12))
        for i in self.asymmetric:
            kinks.append((lambda d, v, i=i: v[i], 1e-12))
        for i, law in self.dampers.items():
            for x in law.velocity[1:-1]:
                kinks.append((lambda d, v, i=i, x=x: v[i] - x, 1e-12))
        for i, law in self.springs.items():
            for x in law.deflection[1:-1]:
                kinks.append((lambda d, v, i=i, x=x: d[i] - x, 1e-12))
        return kinks


def simulate_nonlinear(
    model: LinearModel,
    time: ArrayLike,
    nonlinearities: Sequence[Nonlinearity],
    road: Callable[[ArrayLike], tuple[FloatArray, FloatArray]] | None = None,
    *,
    q0: ArrayLike | None = None,
    qdot0: ArrayLike | None = None,
    outputs: Sequence[str] | None = None,
    rtol: float = 1e-9,
    atol: float | None = None,
    max_step: float | None = None,
) -> SimulationResult:
    """Simulate a model with nonlinear elements (see the module notes for when).

    Parameters
    ----------
    model
        The linear model whose elements the nonlinearities modify.
    time
        Output times [s], uniform, shape ``(N,)``.
    nonlinearities
        :class:`TireLiftOff`, :class:`BumpStop`, :class:`AsymmetricDamper`,
        :class:`PiecewiseDamper`, :class:`ProgressiveSpring` objects.
    road
        Road at the tyres as a function of time, ``t -> (r, r')``, e.g. from
        :func:`ridelab.road_function`; the road is at rest if omitted.
    q0, qdot0
        Initial displacements and rates from static equilibrium.
    outputs
        Channel labels, all if omitted. Force channels of elements report the
        element's nonlinear force (dynamic part).
    rtol, atol
        Integration tolerances (``atol`` defaults to ``rtol`` times 1 mm).
    max_step
        Longest integration step [s]. If omitted: unbounded for a road that lists its
        kinks (:meth:`ridelab.RoadFunction.breakpoints`; the integration restarts at
        each), else the output time step. At rest on a level road the solver's steps
        grow to seconds: without either it would step over a bump further on.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        If the output time step cannot resolve the fastest mode of the linear model
        (the limit of :func:`ridelab.simulate`), or ``max_step`` is not positive.
    """
    t = np.asarray(time, dtype=float)
    dt = _uniform_step(t)
    check_time_step(model, dt)
    stops, max_step = _stops(road, t, dt, max_step)
    system = _System(model, _ForceLaw(model, nonlinearities), road)
    x = _initial_state(model.n_dof, q0, qdot0)
    scale = max(1e-3, float(np.max(np.abs(x))))
    atol = rtol * scale if atol is None else atol
    may_lift = any(isinstance(nl, TireLiftOff) for nl in nonlinearities)
    states = _integrate(system, t, x, stops, may_lift, rtol=rtol, atol=atol, max_step=max_step)
    return _outputs(model, t, states, system, outputs)


def _stops(
    road: Callable[[ArrayLike], tuple[FloatArray, FloatArray]] | None,
    t: FloatArray,
    dt: float,
    max_step: float | None,
) -> tuple[FloatArray, float]:
    """Return the times the integration restarts at (the road's kinks, the end) and its step.

    Where the road has kinks (a bump's edges at each tyre), the integration restarts, so
    no step straddles one or steps over a bump; a road that does not list them (sampled)
    bounds the steps by the output step instead.
    """
    if road is None:
        breaks: NDArray[np.float64] | None = np.empty(0)
    else:
        listed = getattr(road, "breakpoints", None)
        breaks = listed(float(t[0]), float(t[-1])) if listed is not None else None
    if max_step is None:
        max_step = np.inf if breaks is not None else dt
    elif not max_step > 0:
        raise ParameterError("max_step", f"{max_step:g} s: expected a positive step")
    return np.append(breaks if breaks is not None else [], float(t[-1])), max_step


def _initial_state(n: int, q0: ArrayLike | None, qdot0: ArrayLike | None) -> FloatArray:
    """Return ``[q0, qdot0]`` (zeros where omitted), checked against ``n`` coordinates."""
    x = np.concatenate(
        [
            np.zeros(n) if q0 is None else np.asarray(q0, float),
            np.zeros(n) if qdot0 is None else np.asarray(qdot0, float),
        ]
    )
    if x.shape != (2 * n,):
        raise ModelError(f"initial displacements and rates need shape ({n},)")
    return x


class _System:
    """``M q'' = -sum_e a_e F_e(delta_e, delta_e')`` of a model and its force law, by state."""

    def __init__(self, model: LinearModel, law: _ForceLaw, road: Any) -> None:
        n, m = model.n_dof, model.n_inputs
        self.n, self.law, self.road = n, law, road
        self.A = np.array([e.coordinate_map for e in model.elements]).reshape(-1, n)
        self.B = np.array([e.input_map for e in model.elements]).reshape(-1, m)
        self.M_inv = np.linalg.inv(model.M)
        self.Cr = model.Cr
        self._zero_road = (np.zeros((m, 1)), np.zeros((m, 1)))
        self.kinks = law.kinks()
        self.events = [self._event(g) for g, _ in self.kinks]

    def road_at(self, ti: float) -> tuple[FloatArray, FloatArray]:
        """Return ``r`` and ``r'`` at the tyres at time ``ti``."""
        r, rd = self.road(ti) if self.road is not None else self._zero_road
        return np.asarray(r, float)[:, 0], np.asarray(rd, float)[:, 0]

    def deflections(self, ti: float, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return the elements' deflections and rates, and the road, at ``ti`` in state ``x``."""
        r, rd = self.road_at(ti)
        return self.A @ x[: self.n] + self.B @ r, self.A @ x[self.n :] + self.B @ rd, r

    def rhs(self, ti: float, x: FloatArray) -> FloatArray:
        """Return ``x'``."""
        delta, rate, _ = self.deflections(ti, x)
        return np.concatenate([x[self.n :], -self.M_inv @ (self.A.T @ self.law(delta, rate))])

    def _event(
        self, g: Callable[[FloatArray, FloatArray], float]
    ) -> Callable[[float, FloatArray], float]:
        def event(ti: float, x: FloatArray) -> float:
            delta, rate, _ = self.deflections(ti, x)
            return float(g(delta, rate))

        event.terminal = True  # type: ignore[attr-defined]
        event.direction = 0.0  # type: ignore[attr-defined]
        return event

    def armed(self, start: float, x: FloatArray, fired: int | None) -> list[Callable]:
        """Arm the events not sitting on their kink (a damper at rest arms none).

        The one that just fired is armed only for the opposite crossing.
        """
        armed = []
        for i, (event, (_, tolerance)) in enumerate(zip(self.events, self.kinks, strict=True)):
            if i == fired or abs(event(start, x)) > tolerance:
                armed.append(event)
            if i != fired:
                event.direction = 0.0  # type: ignore[attr-defined]
        return armed

    def after_step(self, x: FloatArray, stop: float, may_lift: bool) -> FloatArray:
        """Return the state after a restart at a kink of the road ``stop`` [s].

        A step under a damped tyre: the damper's impulse jumps the rates by ``M^-1 Cr dr``,
        as in the linear path; a step down cannot pull a tyre that may lift off.
        """
        rise = self.road.jump(stop) if hasattr(self.road, "jump") else None
        if rise is None or not np.any(rise):
            return x
        if may_lift:
            rise = np.maximum(rise, 0.0)
        return np.concatenate([x[: self.n], x[self.n :] + self.M_inv @ (self.Cr @ rise)])


def _integrate(
    system: _System,
    t: FloatArray,
    x: FloatArray,
    stops: FloatArray,
    may_lift: bool,
    **options: float,
) -> FloatArray:
    """Integrate from ``x`` at ``t[0]``, restarting at each stop and kink; states ``(N, 2n)``.

    ``options`` are ``solve_ivp``'s ``rtol``, ``atol`` and ``max_step``.
    """
    import scipy.integrate  # heavy: only for a nonlinear run, not on `import ridelab`

    states = np.empty((t.size, x.size))
    states[0] = x
    start, done, fired = float(t[0]), 1, None
    while done < t.size:
        armed = system.armed(start, x, fired)
        stop = float(stops[np.searchsorted(stops, start, side="right")])
        solution = scipy.integrate.solve_ivp(
            system.rhs,
            (start, stop),
            x,
            method="DOP853",
            dense_output=True,
            events=armed or None,
            **options,
        )
        if solution.status == -1:
            raise ModelError(
                f"the integration failed at t = {solution.t[-1]:g} s: {solution.message}"
            )
        end = float(solution.t[-1])
        upto = int(np.searchsorted(t, end, side="right"))
        if upto > done:
            states[done:upto] = solution.sol(t[done:upto]).T
            done = upto
        if solution.status == 0:  # reached the end of the run, or a kink of the road
            if stop >= t[-1]:
                break
            x, start = system.after_step(solution.y[:, -1], stop, may_lift), stop
            continue
        which = next(j for j, times in enumerate(solution.t_events) if len(times))
        event = armed[which]
        before = end - 1e-6 * (end - start)
        event.direction = np.sign(event(before, solution.sol(before)))  # type: ignore[attr-defined]
        fired = system.events.index(event)
        x, start = solution.y_events[which][0], end
    return states


def _outputs(
    model: LinearModel,
    t: FloatArray,
    states: FloatArray,
    system: _System,
    outputs: Sequence[str] | None,
) -> SimulationResult:
    """Return the chosen channels at the states; element forces by the nonlinear force law."""
    n = model.n_dof
    chosen = model.channels if outputs is None else tuple(model.channel(o) for o in outputs)
    labels = [e.label for e in model.elements]
    Y = np.empty((len(chosen), t.size))
    for k, (ti, x) in enumerate(zip(t, states, strict=True)):
        r, rd = system.road_at(float(ti))
        delta, rate = system.A @ x[:n] + system.B @ r, system.A @ x[n:] + system.B @ rd
        force = system.law(delta, rate)
        qdd = -system.M_inv @ (system.A.T @ force)
        for j, ch in enumerate(chosen):
            if ch.element:
                Y[j, k] = force[labels.index(ch.element)]
            else:
                Y[j, k] = (
                    ch.displacement @ x[:n]
                    + ch.velocity @ x[n:]
                    + ch.acceleration @ qdd
                    + ch.road @ r
                    + ch.road_rate @ rd
                )
    Y.setflags(write=False)
    return SimulationResult(t, Y, tuple(ch.label for ch in chosen), tuple(ch.unit for ch in chosen))
