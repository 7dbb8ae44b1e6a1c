"""Road profiles: elevation as a function of distance, in SI.

Every profile gives ``elevation(x)`` [m] and ``slope(x)`` [m/m] at distances
``x`` [m] (arrays welcome). The front axle starts at distance 0, so the rear
axle of a vehicle starts one wheelbase before it, at negative distances: the
analytic profiles are defined everywhere, a measured or generated profile
holds its first elevation before its first sample (a level lead-in) and is not
defined past its last sample.

Shapes
------
* :class:`Sine`: ``A sin(2 pi x / wavelength + phase)``.
* :class:`Bump`: from ``position`` to ``position + length``, a ``"cosine"``
  (``h (1 - cos(2 pi s / l)) / 2``, smooth edges) or ``"half-sine"``
  (``h sin(pi s / l)``) rise of height ``h``, ``s = x - position``.
* :class:`Pothole`: the same shapes, downwards by ``depth``.
* :class:`Step`: ``height`` from ``position`` on. At the edge the slope is a
  Dirac impulse; ``slope`` returns 0 there and a sampled step rises across one
  sample interval.
* :class:`Ramp`: a straight rise of ``height`` over ``length`` from ``position``.
* :class:`Profile`: samples ``(distance, elevation)``, linear between them (a
  measured profile from CSV, or an ISO 8608 realisation).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ParameterError
from .._units import format_si

__all__ = [
    "Bump",
    "Pothole",
    "Profile",
    "Ramp",
    "RoadProfile",
    "Sine",
    "Step",
    "TrackPair",
    "read_profile_csv",
]

FloatArray = NDArray[np.float64]
Shape = Literal["cosine", "half-sine"]


@runtime_checkable
class RoadProfile(Protocol):
    """A road elevation along one track."""

    def elevation(self, x: ArrayLike) -> FloatArray:
        """Return the elevation [m] at distances ``x`` [m]."""
        ...

    def slope(self, x: ArrayLike) -> FloatArray:
        """Return ``d elevation / dx`` [m/m] at distances ``x`` [m]."""
        ...

    @property
    def end(self) -> float:
        """Return the last distance [m] where the profile is defined."""
        ...


def _positive(name: str, value: float, unit: str = "m") -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise ParameterError(name, f"{format_si(value, unit)} must be positive")
    return value


def _finite(name: str, value: float, unit: str = "m") -> float:
    value = float(value)
    if not np.isfinite(value):
        raise ParameterError(name, f"{format_si(value, unit)} must be finite")
    return value


@dataclass(frozen=True)
class Sine:
    """A harmonic road ``amplitude * sin(2 pi x / wavelength + phase)``.

    Parameters
    ----------
    amplitude
        Amplitude [m], > 0.
    wavelength
        Wavelength [m], > 0.
    phase
        Phase at ``x = 0`` [rad].
    """

    amplitude: float
    wavelength: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", _positive("amplitude", self.amplitude))
        object.__setattr__(self, "wavelength", _positive("wavelength", self.wavelength))
        object.__setattr__(self, "phase", _finite("phase", self.phase, "rad"))

    @property
    def wavenumber(self) -> float:
        """Angular spatial frequency ``Omega = 2 pi / wavelength`` [rad/m]."""
        return 2.0 * np.pi / self.wavelength

    @property
    def end(self) -> float:
        """Return infinity: a sine road has no end."""
        return float("inf")

    @property
    def kinks(self) -> tuple[float, ...]:
        """Return the distances [m] where the profile or its slope is not smooth: none."""
        return ()

    def elevation(self, x: ArrayLike) -> FloatArray:
        """Return the elevation [m] at distances ``x`` [m]."""
        return self.amplitude * np.sin(self.wavenumber * np.asarray(x, float) + self.phase)

    def slope(self, x: ArrayLike) -> FloatArray:
        """Return the slope [m/m] at distances ``x`` [m]."""
        k = self.wavenumber
        return self.amplitude * k * np.cos(k * np.asarray(x, float) + self.phase)


def _shape_values(shape: str, s: FloatArray, length: float) -> tuple[FloatArray, FloatArray]:
    inside = (s >= 0) & (s <= length)
    if shape == "cosine":
        z = 0.5 * (1.0 - np.cos(2.0 * np.pi * s / length))
        dz = np.pi / length * np.sin(2.0 * np.pi * s / length)
    else:
        z = np.sin(np.pi * s / length)
        dz = np.pi / length * np.cos(np.pi * s / length)
    return np.where(inside, z, 0.0), np.where(inside & (s < length), dz, 0.0)


def _check_shape(shape: str) -> str:
    if shape not in ("cosine", "half-sine"):
        raise ParameterError("shape", f"{shape!r} is not a shape; expected cosine or half-sine")
    return shape


@dataclass(frozen=True)
class Bump:
    """A single bump of ``height`` over ``length``, starting at ``position``.

    Parameters
    ----------
    height
        Height [m], > 0.
    length
        Length along the road [m], > 0.
    position
        Distance where the bump starts [m].
    shape
        ``"cosine"`` (default) or ``"half-sine"``.
    """

    height: float
    length: float
    position: float
    shape: Shape = "cosine"

    def __post_init__(self) -> None:
        object.__setattr__(self, "height", _positive("height", self.height))
        object.__setattr__(self, "length", _positive("length", self.length))
        object.__setattr__(self, "position", _finite("position", self.position))
        _check_shape(self.shape)

    @property
    def end(self) -> float:
        """Return infinity: the road is level after the bump."""
        return float("inf")

    @property
    def kinks(self) -> tuple[float, ...]:
        """Return the distances [m] where the profile or its slope is not smooth."""
        return (self.position, self.position + self.length)

    def elevation(self, x: ArrayLike) -> FloatArray:
        """Return the elevation [m] at distances ``x`` [m]."""
        s = np.asarray(x, float) - self.position
        return self.height * _shape_values(self.shape, s, self.length)[0]

    def slope(self, x: ArrayLike) -> FloatArray:
        """Return the slope [m/m] at distances ``x`` [m]."""
        s = np.asarray(x, float) - self.position
        return self.height * _shape_values(self.shape, s, self.length)[1]


@dataclass(frozen=True)
class Pothole:
    """A single pothole of ``depth`` over ``length``, starting at ``position``.

    Parameters
    ----------
    depth
        Depth [m], > 0 (the road goes down by it).
    length
        Length along the road [m], > 0.
    position
        Distance where the pothole starts [m].
    shape
        ``"cosine"`` (default) or ``"half-sine"``.
    """

    depth: float
    length: float
    position: float
    shape: Shape = "cosine"

    def __post_init__(self) -> None:
        object.__setattr__(self, "depth", _positive("depth", self.depth))
        object.__setattr__(self, "length", _positive("length", self.length))
        object.__setattr__(self, "position", _finite("position", self.position))
        _check_shape(self.shape)

    @property
    def end(self) -> float:
        """Return infinity: the road is level after the pothole."""
        return float("inf")

    def _bump(self) -> Bump:
        return Bump(self.depth, self.length, self.position, self.shape)

    @property
    def kinks(self) -> tuple[float, ...]:
        """Return the distances [m] where the profile or its slope is not smooth."""
        return self._bump().kinks

    def elevation(self, x: ArrayLike) -> FloatArray:
        """Return the elevation [m] at distances ``x`` [m]: an upside-down bump."""
        return -self._bump().elevation(x)

    def slope(self, x: ArrayLike) -> FloatArray:
        """Return the slope [m/m] at distances ``x`` [m]."""
        return -self._bump().slope(x)


@dataclass(frozen=True)
class Step:
    """A step of ``height`` (negative for a step down) at ``position``.

    Parameters
    ----------
    height
        Height of the step [m], non-zero.
    position
        Distance of the step [m].
    """

    height: float
    position: float

    def __post_init__(self) -> None:
        height = _finite("height", self.height)
        if height == 0:
            raise ParameterError("height", "0 m: a step needs a non-zero height")
        object.__setattr__(self, "height", height)
        object.__setattr__(self, "position", _finite("position", self.position))

    @property
    def end(self) -> float:
        """Return infinity."""
        return float("inf")

    @property
    def kinks(self) -> tuple[float, ...]:
        """Return the distance [m] of the step."""
        return (self.position,)

    @property
    def jumps(self) -> tuple[tuple[float, float], ...]:
        """Return ``(distance, rise)`` [m] of each jump in the elevation."""
        return ((self.position, self.height),)

    def elevation(self, x: ArrayLike) -> FloatArray:
        """Return the elevation [m] at distances ``x`` [m]."""
        return np.where(np.asarray(x, float) >= self.position, self.height, 0.0)

    def slope(self, x: ArrayLike) -> FloatArray:
        """Return zero: the step's slope is an impulse at its edge, not sampled."""
        return np.zeros_like(np.asarray(x, float))


@dataclass(frozen=True)
class Ramp:
    """A straight rise of ``height`` over ``length`` from ``position``, level after.

    Parameters
    ----------
    height
        Rise [m], non-zero (negative for a descent).
    length
        Length of the ramp [m], > 0.
    position
        Distance where the ramp starts [m].
    """

    height: float
    length: float
    position: float

    def __post_init__(self) -> None:
        height = _finite("height", self.height)
        if height == 0:
            raise ParameterError("height", "0 m: a ramp needs a non-zero height")
        object.__setattr__(self, "height", height)
        object.__setattr__(self, "length", _positive("length", self.length))
        object.__setattr__(self, "position", _finite("position", self.position))

    @property
    def end(self) -> float:
        """Return infinity."""
        return float("inf")

    @property
    def kinks(self) -> tuple[float, ...]:
        """Return the distances [m] of the ramp's corners."""
        return (self.position, self.position + self.length)

    def elevation(self, x: ArrayLike) -> FloatArray:
        """Return the elevation [m] at distances ``x`` [m]."""
        s = np.clip((np.asarray(x, float) - self.position) / self.length, 0.0, 1.0)
        return self.height * s

    def slope(self, x: ArrayLike) -> FloatArray:
        """Return the slope [m/m] at distances ``x`` [m] (right-hand value at the corners)."""
        s = np.asarray(x, float) - self.position
        return np.where((s >= 0) & (s < self.length), self.height / self.length, 0.0)


@dataclass(frozen=True, eq=False)
class Profile:
    """A sampled profile, linear between samples.

    Parameters
    ----------
    distance
        Sample distances [m], strictly increasing, shape ``(N,)``, N >= 2.
    elevation
        Elevations [m], shape ``(N,)``.
    name
        Where it came from, for messages.
    """

    distance: FloatArray
    elevation_samples: FloatArray
    name: str = "profile"

    def __post_init__(self) -> None:
        x = np.array(self.distance, dtype=float)
        z = np.array(self.elevation_samples, dtype=float)
        if x.ndim != 1 or x.shape != z.shape or x.size < 2:
            raise ParameterError(self.name, "needs at least two (distance, elevation) samples")
        bad = np.flatnonzero(~np.isfinite(x))
        if bad.size:
            raise ParameterError(self.name, f"distance is not a number at sample {bad[0] + 1}")
        bad = np.flatnonzero(~np.isfinite(z))
        if bad.size:
            raise ParameterError(self.name, f"elevation is not a number at sample {bad[0] + 1}")
        bad = np.flatnonzero(np.diff(x) <= 0)
        if bad.size:
            i = bad[0] + 1
            raise ParameterError(
                self.name,
                f"distances must increase: {x[i]:g} m at sample {i + 1} follows {x[i - 1]:g} m",
            )
        for array in (x, z):
            array.setflags(write=False)
        object.__setattr__(self, "distance", x)
        object.__setattr__(self, "elevation_samples", z)

    @property
    def end(self) -> float:
        """Return the last sampled distance [m]."""
        return float(self.distance[-1])

    def elevation(self, x: ArrayLike) -> FloatArray:
        """Return the elevation [m], linear between samples; the first before the start."""
        return np.interp(np.asarray(x, float), self.distance, self.elevation_samples)

    def slope(self, x: ArrayLike) -> FloatArray:
        """Return the slope [m/m] of the segment each ``x`` lies in (right-hand at samples)."""
        x = np.asarray(x, float)
        segment = np.searchsorted(self.distance, x, side="right") - 1
        inside = (segment >= 0) & (segment < self.distance.size - 1)
        segment = np.clip(segment, 0, self.distance.size - 2)
        gradient = np.diff(self.elevation_samples) / np.diff(self.distance)
        return np.where(inside, gradient[segment], 0.0)


@dataclass(frozen=True)
class TrackPair:
    """Left and right tracks of a road (for the full car).

    Parameters
    ----------
    left, right
        The profiles under the left (``y > 0``) and right tyres.
    """

    left: RoadProfile
    right: RoadProfile


def read_profile_csv(path: str | Path) -> Profile | TrackPair:
    """Read a measured profile from a CSV file of distances and elevations [m].

    The columns are ``distance`` and ``elevation`` for one track, or ``distance``,
    ``elevation_left`` and ``elevation_right`` for two (as ``ridelab road
    --track-width`` writes them), which gives a :class:`~ridelab.TrackPair`.

    Raises
    ------
    ParameterError
        If the file cannot be read, lacks the columns, or has non-numeric,
        NaN or non-increasing distances.
    """
    import pandas as pd  # heavy: only when reading a CSV file

    path = Path(path)
    try:
        frame = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise ParameterError("path", f"{str(path)!r}: cannot read the CSV file ({exc})") from None
    two = {"elevation_left", "elevation_right"} <= set(frame.columns)
    columns = (
        ("distance", "elevation_left", "elevation_right") if two else ("distance", "elevation")
    )
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ParameterError(
            "path",
            f"{str(path)!r}: needs columns distance and elevation [m] (or elevation_left "
            f"and elevation_right); found {', '.join(map(str, frame.columns))}",
        )
    values = {c: pd.to_numeric(frame[c], errors="coerce").to_numpy(dtype=float) for c in columns}
    if not two:
        return Profile(values["distance"], values["elevation"], name=f"{path.name}")
    return TrackPair(
        Profile(values["distance"], values["elevation_left"], name=f"{path.name} left"),
        Profile(values["distance"], values["elevation_right"], name=f"{path.name} right"),
    )
