"""Road inputs at the tyres of a vehicle running at constant speed.

The front axle is at distance 0 at time 0; a tyre ``d`` metres behind it is at
``V t - d``, so the rear wheels see the front's road exactly ``wheelbase / V``
later (an exact delay, no Pade approximation). The road rate is
``r' = V dz/dx``. A full car's left tyres (``y > 0``) run on the left track
and its right tyres on the right track of a :class:`TrackPair`.

For harmonic roads the rear inputs may instead be given an explicit phase lag
(``rear_phase``), as Palli et al. (2022) assume (``phi = pi``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ModelError, ParameterError
from ..models._linear import LinearModel
from ._profiles import RoadProfile, Sine, TrackPair

__all__ = [
    "RandomRoad",
    "RoadFunction",
    "RoadInput",
    "input_lags",
    "road_function",
    "wheel_inputs",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class RoadInput:
    """Road elevations and their rates at the tyres, sampled in time.

    Attributes
    ----------
    time
        Sample times [s], uniform, shape ``(N,)``.
    elevation
        ``r``, road elevation under each tyre [m], shape ``(m, N)``.
    rate
        ``r'`` [m/s], shape ``(m, N)``.
    inputs
        Labels of the rows, e.g. ``("front.road", "rear.road")``.
    """

    time: FloatArray
    elevation: FloatArray
    rate: FloatArray
    inputs: tuple[str, ...]

    def __post_init__(self) -> None:
        for name in ("time", "elevation", "rate"):
            array = np.array(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(array)):
                raise ParameterError(name, "road input contains non-finite values")
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        shape = (len(self.inputs), self.time.size)
        if self.elevation.shape != shape or self.rate.shape != shape:
            raise ModelError(f"road input arrays must have shape {shape}")


@runtime_checkable
class RandomRoad(Protocol):
    """A road that is realised over the distances a run needs (e.g. ISO 8608)."""

    def realize(
        self, start: float, end: float, *, track_width: float | None
    ) -> RoadProfile | TrackPair:
        """Return profiles covering ``[start, end]`` [m] (a pair if ``track_width`` is given)."""
        ...


def input_lags(model: LinearModel) -> np.ndarray:
    """Distance of each road input behind the front-most one [m], shape ``(n_inputs,)``."""
    if not model.input_positions:
        raise ModelError("the model does not say where its road inputs act (input_positions)")
    x = np.array([position[0] for position in model.input_positions])
    return x.max() - x


def _track_width(model: LinearModel) -> float | None:
    y = np.array([position[1] for position in model.input_positions])
    if np.all(y == 0):
        return None
    return float(y.max() - y.min())


def wheel_inputs(
    model: LinearModel,
    road: RoadProfile | TrackPair | RandomRoad,
    speed: float,
    time: ArrayLike,
    *,
    rear_phase: float | None = None,
) -> RoadInput:
    """Sample the road under each tyre of ``model`` at ``time``, at constant ``speed``.

    Parameters
    ----------
    model
        The model (its ``input_positions`` say where the tyres are).
    road
        A profile (both tracks alike), a :class:`TrackPair`, or a random road
        realised over the distances needed.
    speed
        Forward speed [m/s], > 0.
    time
        Sample times [s], shape ``(N,)``.
    rear_phase
        For a :class:`~ridelab.Sine` road only: the phase lag [rad] of every
        input behind the front axle, replacing the exact wheelbase delay.

    Returns
    -------
    RoadInput
        ``r`` and ``r'`` at each tyre, shape ``(n_inputs, N)``.

    Examples
    --------
    >>> import numpy as np
    >>> from ridelab import Sine, build_model, load_vehicle
    >>> model = build_model(load_vehicle())
    >>> road = wheel_inputs(model, Sine(0.01, 5.0), speed=50 / 3.6, time=np.array([0.0, 0.1]))
    >>> road.elevation.shape
    (2, 2)
    """
    t = np.asarray(time, dtype=float)
    road_at = road_function(
        model, road, speed, t_start=float(t[0]), t_end=float(t[-1]), rear_phase=rear_phase
    )
    elevation, rate = road_at(t)
    return RoadInput(t, elevation, rate, model.inputs)


@dataclass(frozen=True, eq=False)
class RoadFunction:
    """Road elevation and rate at every tyre as a function of time (vectorised).

    Call it with times [s] ``(N,)`` to get ``(r, r')``, each ``(n_inputs, N)``.
    Built by :func:`road_function`.
    """

    profiles: tuple[RoadProfile, ...]
    lags: np.ndarray
    speed: float
    rear_phase: float | None

    def breakpoints(self, t_start: float, t_end: float) -> np.ndarray | None:
        """Return the times in ``(t_start, t_end)`` [s] when a tyre meets a kink of its road.

        Between them the road at every tyre is smooth. ``None`` when a profile does not
        list its kinks (a sampled profile has one at every sample).
        """
        times = []
        for profile, lag in zip(self.profiles, self.lags, strict=True):
            kinks = getattr(profile, "kinks", None)
            if kinks is None:
                return None
            if self.rear_phase is None or lag == 0:  # a phase-shifted sine has none
                times.extend((np.asarray(kinks, float) + lag) / self.speed)
        times = np.unique(np.asarray(times, float))
        return times[(times > t_start) & (times < t_end)]

    def jump(self, time: float) -> np.ndarray:
        """Return the rise [m] of each tyre's road at ``time`` [s]: non-zero at a step."""
        rise = np.zeros(len(self.profiles))
        for i, (profile, lag) in enumerate(zip(self.profiles, self.lags, strict=True)):
            x = self.speed * time - lag
            for position, height in getattr(profile, "jumps", ()):
                if abs(x - position) <= 1e-9 * max(1.0, abs(position)):
                    rise[i] += height
        return rise

    def __call__(self, time: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(r, r')`` [m, m/s] at ``time`` [s]."""
        t = np.atleast_1d(np.asarray(time, dtype=float))
        elevation = np.empty((len(self.profiles), t.size))
        rate = np.empty_like(elevation)
        for i, profile in enumerate(self.profiles):
            if self.rear_phase is not None and self.lags[i] > 0:
                k = profile.wavenumber
                phase = k * self.speed * t + profile.phase - self.rear_phase
                elevation[i] = profile.amplitude * np.sin(phase)
                rate[i] = profile.amplitude * k * self.speed * np.cos(phase)
            else:
                distance = self.speed * t - self.lags[i]
                elevation[i] = profile.elevation(distance)
                rate[i] = self.speed * profile.slope(distance)
        return elevation, rate


def road_function(
    model: LinearModel,
    road: RoadProfile | TrackPair | RandomRoad,
    speed: float,
    *,
    t_start: float,
    t_end: float,
    rear_phase: float | None = None,
) -> RoadFunction:
    """Return the road at each tyre of ``model`` as a function of time over ``[t_start, t_end]``.

    Parameters are those of :func:`wheel_inputs`; a random road is realised over
    the distances the interval needs, and a profile that ends before them is an
    error.

    Returns
    -------
    RoadFunction
    """
    speed = float(speed)
    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError("speed", f"{speed:g} m/s must be positive with a road")
    if rear_phase is not None and not np.isfinite(rear_phase):
        raise ParameterError("rear_phase", f"{rear_phase} rad must be finite")
    lags = input_lags(model)
    start, end = speed * t_start - float(lags.max()), speed * t_end
    if isinstance(road, RandomRoad):
        road = road.realize(start, end, track_width=_track_width(model))
    profiles = []
    for i, (label, position) in enumerate(zip(model.inputs, model.input_positions, strict=True)):
        lateral = position[1]
        if isinstance(road, TrackPair):
            if lateral == 0:
                raise ModelError(f"{label} is on the centre line: give one profile, not a pair")
            profile = road.left if lateral > 0 else road.right
        else:
            profile = road
        needed = speed * t_end - float(lags[i])
        if needed > profile.end:
            raise ParameterError(
                "road",
                f"the profile ends at {profile.end:g} m; the run needs {needed:g} m "
                f"({t_end:g} s at {speed:g} m/s)",
            )
        if rear_phase is not None and lags[i] > 0 and not isinstance(profile, Sine):
            raise ParameterError("rear_phase", "applies to sine roads only")
        profiles.append(profile)
    return RoadFunction(tuple(profiles), lags, speed, rear_phase)
