"""What ``ridelab simulate`` and ``ridelab ride`` do, as library calls.

:func:`simulate_on_road` drives a vehicle along a road at a constant speed (or lets it
ring from an undamped mode, or both), on the exact linear path or, with tyre lift-off,
on the event-located nonlinear one, and summarises every channel: RMS, peak, the
closed-form steady-state amplitude under a sine road (linear path only) and, on
request, the peak frequencies of its PSD. :func:`ride_on_road` gives the ride metrics
on an ISO 8608 road, from the frequency domain or from a simulated run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from .._errors import ParameterError
from ..models._linear import LinearModel
from ..models._templates import build_model
from ..models._vehicle import Vehicle
from ..roads._profiles import RoadProfile, Sine
from ..roads._random import IsoRoad
from ..roads._spec import parse_road
from ..roads._wheel_inputs import RandomRoad, TrackPair, input_lags, road_function, wheel_inputs
from ._frequency import harmonic_steady_state
from ._nonlinear import TireLiftOff, simulate_nonlinear
from ._ride import RideMetrics, ride_metrics, ride_metrics_time_domain
from ._simulate import (
    SimulationResult,
    default_time_step,
    mode_initial_state,
    simulate,
    time_grid,
)
from ._spectra import psd as welch_psd
from ._spectra import psd_peaks

__all__ = ["ChannelSummary", "RoadRun", "ride_on_road", "simulate_on_road"]

Road = RoadProfile | TrackPair | RandomRoad


@dataclass(frozen=True)
class ChannelSummary:
    """Summary of one simulated channel, in the channel's SI unit.

    Attributes
    ----------
    rms, peak
        Root mean square and largest magnitude over the whole record.
    steady_state_amplitude
        Amplitude of the closed-form steady state under a sine road, from the exact
        frequency response; None for other roads and on the nonlinear path (where the
        tyres may leave the road).
    psd_peaks_hz
        Peak frequencies of the channel's PSD [Hz], highest first (see
        :func:`ridelab.psd_peaks`); None if not asked for, or if the channel is zero
        throughout.
    """

    rms: float
    peak: float
    steady_state_amplitude: float | None = None
    psd_peaks_hz: tuple[float, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        """Return the entry ``ridelab simulate --json`` prints: only the values computed."""
        entry: dict[str, Any] = {"rms": self.rms, "peak": self.peak}
        if self.steady_state_amplitude is not None:
            entry["steady_state_amplitude"] = self.steady_state_amplitude
        if self.psd_peaks_hz is not None:
            entry["psd_peaks_hz"] = list(self.psd_peaks_hz)
        return entry


@dataclass(frozen=True, eq=False)
class RoadRun:
    """A simulated run and its per-channel summary, from :func:`simulate_on_road`.

    Attributes
    ----------
    result
        Every channel at every sample time.
    summary
        :class:`ChannelSummary` per channel label, in the order of ``result.output_labels``.
    nonlinear
        True if the run took the nonlinear path (tyre lift-off), False for the exact
        linear one.
    """

    result: SimulationResult
    summary: Mapping[str, ChannelSummary]
    nonlinear: bool

    def to_dict(self) -> dict[str, Any]:
        """Return the JSON of ``ridelab simulate --json``: ``{"channels": {label: entry}}``."""
        return {"channels": {label: entry.to_dict() for label, entry in self.summary.items()}}

    def to_dataframe(self) -> Any:
        """Return the summary as a :class:`pandas.DataFrame`, one row per channel.

        Columns ``unit``, ``rms`` and ``peak``, then ``steady_state_amplitude`` and
        ``psd_peaks_hz`` where any channel has them. The samples themselves are
        ``run.result.to_dataframe()``.
        """
        import pandas as pd

        rows = [
            {"unit": unit} | entry.to_dict()
            for unit, entry in zip(self.result.output_units, self.summary.values(), strict=True)
        ]
        frame = pd.DataFrame(rows, index=pd.Index(list(self.summary), name="channel"))
        columns = ["unit", "rms", "peak", "steady_state_amplitude", "psd_peaks_hz"]
        return frame[[c for c in columns if c in frame.columns]]


def simulate_on_road(
    vehicle: LinearModel | Vehicle,
    road: Road | str | None,
    speed: float | None,
    duration: float,
    dt: float | None = None,
    *,
    rear_phase: float | None = None,
    lift_off: bool = False,
    initial_mode: int | None = None,
    outputs: Sequence[str] | None = None,
    psd: bool = False,
) -> RoadRun:
    """Simulate a vehicle on a road at a constant speed, from an undamped mode, or both.

    Parameters
    ----------
    vehicle
        The linear model, or a vehicle (built with :func:`ridelab.build_model`).
    road
        A road profile, a pair of tracks, an ISO 8608 road or a road spec such as
        ``"sine:amplitude=10mm,wavelength=5m"`` (see :func:`ridelab.parse_road`); None
        for a free response.
    speed
        Forward speed [m/s]; needed with a road, refused without one.
    duration
        Simulated time [s], from 0.
    dt
        Time step [s]; :func:`ridelab.default_time_step` if omitted.
    rear_phase
        Sine roads only: the phase lag of the rear tyres [rad], in place of the
        wheelbase delay.
    lift_off
        Tyres cannot pull: :func:`ridelab.simulate_nonlinear` with :class:`ridelab.TireLiftOff`
        (adaptive, slower), else the exact linear :func:`ridelab.simulate`.
    initial_mode
        Start from that undamped mode (1 = lowest, :func:`ridelab.mode_initial_state`).
    outputs
        Channel labels to compute, all if omitted.
    psd
        Also give each channel's PSD peak frequencies (Hann window, mean removed,
        under a road; boxcar, as recorded, for a free response).

    Returns
    -------
    RoadRun
        The result and its summary per channel.

    Raises
    ------
    ParameterError
        For a road without a speed or a speed without a road, a rear phase on a road
        that is not a sine, nothing to simulate (no road, no initial mode), and the
        errors of the functions named above.

    Examples
    --------
    >>> from ridelab import load_model
    >>> run = simulate_on_road(load_model("ctms-bus"), "sine:amplitude=10mm,wavelength=5m",
    ...                        speed=10.0, duration=5.0)
    >>> round(run.summary["body.bounce"].steady_state_amplitude * 1e3, 3)  # mm
    2.331
    """
    model = vehicle if isinstance(vehicle, LinearModel) else build_model(vehicle)
    step = default_time_step(model) if dt is None else dt
    time = time_grid(duration, step)
    road = parse_road(road) if isinstance(road, str) else road
    _check_run(road, speed, rear_phase, initial_mode)
    start = None if initial_mode is None else mode_initial_state(model, initial_mode)
    q0, qdot0 = (None, None) if start is None else (start.q0, start.qdot0)
    result = _run(model, road, speed, time, rear_phase, lift_off, q0, qdot0, outputs)
    steady = None
    if isinstance(road, Sine) and not lift_off:  # the closed form is the linear response's
        steady = _sine_steady_state(model, road, speed, rear_phase, result.output_labels)
    summary = {
        label: _summarise(result.outputs[i], result.dt, steady, i, psd=psd, free=road is None)
        for i, label in enumerate(result.output_labels)
    }
    return RoadRun(result, MappingProxyType(summary), nonlinear=lift_off)


def _run(
    model: LinearModel,
    road: Road | None,
    speed: float | None,
    time: np.ndarray,
    rear_phase: float | None,
    lift_off: bool,
    q0: np.ndarray | None,
    qdot0: np.ndarray | None,
    outputs: Sequence[str] | None,
) -> SimulationResult:
    """Simulate on the nonlinear path with tyre lift-off, or on the exact linear one."""
    if lift_off:
        road_at = None
        if road is not None:
            road_at = road_function(
                model, road, speed, t_start=0.0, t_end=float(time[-1]), rear_phase=rear_phase
            )
        return simulate_nonlinear(
            model, time, [TireLiftOff()], road_at, q0=q0, qdot0=qdot0, outputs=outputs
        )
    inputs = None
    if road is not None:
        inputs = wheel_inputs(model, road, speed, time, rear_phase=rear_phase)
    return simulate(model, time, inputs, q0=q0, qdot0=qdot0, outputs=outputs)


def _check_run(
    road: Road | None, speed: float | None, rear_phase: float | None, initial_mode: int | None
) -> None:
    if road is not None and speed is None:
        raise ParameterError("speed", "missing; a road needs a speed [m/s]")
    if road is None and speed is not None:
        raise ParameterError("speed", f"{speed:g} m/s given without a road")
    if rear_phase is not None and not isinstance(road, Sine):
        raise ParameterError("rear_phase", "applies to sine roads only")
    if road is None and initial_mode is None:
        raise ParameterError(
            "simulate", "nothing to simulate: give a road and a speed, an initial mode, or both"
        )


def _sine_steady_state(
    model: LinearModel,
    road: Sine,
    speed: float,
    rear_phase: float | None,
    channels: Sequence[str],
) -> np.ndarray:
    """Return each channel's steady-state amplitude under the sine road."""
    omega = road.wavenumber * speed
    lags = input_lags(model)
    if rear_phase is None:
        phases = road.wavenumber * lags
    else:
        phases = np.where(lags > 0, rear_phase, 0.0)
    amplitude = harmonic_steady_state(model, omega, road.amplitude, phases, channels).amplitude
    return amplitude


def _summarise(
    y: np.ndarray, dt: float, steady: np.ndarray | None, i: int, *, psd: bool, free: bool
) -> ChannelSummary:
    """Return the summary of channel ``i``, samples ``y``."""
    peaks = None
    if psd and np.any(y != 0):
        window, detrend = ("boxcar", False) if free else ("hann", "constant")
        spectrum = welch_psd(y, 1.0 / dt, window=window, detrend=detrend)
        peaks = tuple(float(f) for f in psd_peaks(spectrum))
    return ChannelSummary(
        rms=float(np.sqrt(np.mean(y**2))),
        peak=float(np.max(np.abs(y))),
        steady_state_amplitude=None if steady is None else float(steady[i]),
        psd_peaks_hz=peaks,
    )


def ride_on_road(
    vehicle: LinearModel | Vehicle,
    road: IsoRoad | str,
    speed: float,
    *,
    seat: tuple[float, float] | None = None,
    travel: float | None = None,
    time_domain: float | None = None,
    lift_off: bool = False,
) -> RideMetrics:
    """Return the ride metrics of a vehicle on an ISO 8608 road at a constant speed.

    Parameters
    ----------
    vehicle
        The linear model, or a vehicle (built with :func:`ridelab.build_model`).
    road
        An ISO 8608 road, or its spec such as ``"iso8608:class=C"``.
    speed
        Forward speed [m/s].
    seat
        Seat point ``(x, y)`` from the centre of mass [m]; the centre of mass if omitted.
    travel
        Available suspension travel [m], for the travel ratios.
    time_domain
        Estimate from a simulated run of this duration [s]
        (:func:`ridelab.ride_metrics_time_domain`) instead of the frequency domain
        (:func:`ridelab.ride_metrics`, with the road's spectrum and tracks).
    lift_off
        With ``time_domain``: tyres cannot pull (the nonlinear path).

    Returns
    -------
    RideMetrics

    Raises
    ------
    ParameterError
        For a road that is not an ISO 8608 road, ``lift_off`` without
        ``time_domain``, and the errors of the functions named above.

    Examples
    --------
    >>> from ridelab import load_model
    >>> ride_on_road(load_model("ctms-bus"), "iso8608:class=C", speed=20.0).comfort
    'fairly uncomfortable'
    """
    model = vehicle if isinstance(vehicle, LinearModel) else build_model(vehicle)
    spec = road
    road = parse_road(road) if isinstance(road, str) else road
    if not isinstance(road, IsoRoad):
        shown = repr(spec) if isinstance(spec, str) else type(road).__name__
        raise ParameterError("road", f"{shown}: ride metrics need a random road (iso8608:...)")
    if lift_off and time_domain is None:
        raise ParameterError("lift_off", "needs a time_domain duration (a nonlinear simulation)")
    if time_domain is None:
        return ride_metrics(
            model, road.spectrum, speed, seat=seat, travel=travel, tracks=road.tracks
        )
    return ride_metrics_time_domain(
        model,
        road,
        speed,
        time_domain,
        nonlinearities=[TireLiftOff()] if lift_off else (),
        seat=seat,
        travel=travel,
    )
