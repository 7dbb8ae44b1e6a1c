"""ISO 8608 road roughness: displacement PSD, road classes and random profiles.

ISO 8608:2016 *Mechanical vibration - Road surface profiles - Reporting of
measured data* describes a road's roughness by the one-sided displacement
power spectral density in spatial frequency ``n`` [cycles/m],

    Gd(n) = Gd(n0) (n / n0)^(-w),      n0 = 0.1 cycles/m (Sec. 5.3, Eq. 5),

with waviness ``w = 2`` for the road classes (Annex C). The classes A (very
good) to H (very poor) are bands of Gd(n0) a factor 4 wide, whose geometric
means are

    Gd(n0) = 16e-6 * 4^k m^3,  k = 0 (A), 1 (B), ..., 7 (H)      (Table C.2).

The standard reports profiles over 0.011 <= n <= 2.83 cycles/m (Sec. 5.3).
In angular spatial frequency ``Omega = 2 pi n`` [rad/m],
``Gd(Omega) = Gd(n) / (2 pi)``.

Random profiles are synthesised as a sum of harmonics with random phases
(Cebon, *Handbook of Vehicle-Road Interaction*, 1999, Sec. 3.6; Agostinacchio,
Ciampa & Olita, Eur. Transp. Res. Rev. 6, 267-275, 2014, Eq. 13):

    z(x) = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k x + phi_k),

on the FFT grid ``n_k = k / (N dx)``, ``dn = 1 / (N dx)``, with
``phi_k`` uniform on ``[0, 2 pi)`` from a seeded generator, summed by an
inverse real FFT. Each harmonic carries exactly the target variance
``Gd(n_k) dn``, so the realisation's periodogram equals the target at every
grid frequency in the band and the variance equals the band integral to
rounding; the profile is periodic with period ``N dx``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._compat import warn_renamed
from .._errors import ParameterError

__all__ = [
    "CLASSES",
    "N0",
    "N_MAX",
    "N_MIN",
    "RoughnessSpectrum",
    "Synthesis",
    "class_spectrum",
    "synthesize",
]

FloatArray = NDArray[np.float64]

#: Reference spatial frequency n0 [cycles/m] (ISO 8608:2016, Sec. 5.3).
N0 = 0.1
#: Band of spatial frequencies the standard reports [cycles/m] (ISO 8608:2016, Sec. 5.3).
N_MIN, N_MAX = 0.011, 2.83
#: Geometric-mean Gd(n0) [m^3] of each class (ISO 8608:2016, Annex C, Table C.2).
CLASSES: dict[str, float] = {c: 16e-6 * 4.0**k for k, c in enumerate("ABCDEFGH")}


@dataclass(frozen=True)
class RoughnessSpectrum:
    """``Gd(n) = gd0 (n / n0)^-waviness`` over ``n_min <= n <= n_max``.

    Parameters
    ----------
    gd0
        Gd(n0) [m^3], > 0.
    waviness
        Exponent ``w`` [-], > 0 (2 for the ISO classes).
    n_min, n_max
        Band [cycles/m], ``0 < n_min < n_max``.
    """

    gd0: float
    waviness: float = 2.0
    n_min: float = N_MIN
    n_max: float = N_MAX

    def __post_init__(self) -> None:
        for name, unit in (("gd0", "m^3"), ("waviness", ""), ("n_min", "1/m"), ("n_max", "1/m")):
            value = float(getattr(self, name))
            if not (np.isfinite(value) and value > 0):
                raise ParameterError(name, f"{value:g} {unit}".strip() + " must be positive")
            object.__setattr__(self, name, value)
        if self.n_min >= self.n_max:
            raise ParameterError(
                "n_min", f"{self.n_min:g} 1/m must be below n_max = {self.n_max:g} 1/m"
            )

    def psd(self, n: ArrayLike) -> FloatArray:
        """Return the one-sided displacement PSD Gd(n) [m^3] at ``n`` [cycles/m]; 0 off the band."""
        n = np.asarray(n, dtype=float)
        inside = (n >= self.n_min) & (n <= self.n_max)
        with np.errstate(divide="ignore"):
            values = self.gd0 * (np.where(inside, n, N0) / N0) ** (-self.waviness)
        return np.where(inside, values, 0.0)

    def variance(self) -> float:
        """Return the profile variance [m^2]: the integral of Gd(n) over the band (closed form)."""
        w = self.waviness
        if np.isclose(w, 1.0):
            return self.gd0 * N0 * np.log(self.n_max / self.n_min)
        return self.gd0 * N0**w * (self.n_max ** (1 - w) - self.n_min ** (1 - w)) / (1 - w)

    def rms(self) -> float:
        """Return the profile RMS [m]."""
        return float(np.sqrt(self.variance()))


def class_spectrum(road_class: str) -> RoughnessSpectrum:
    """Return the spectrum of ISO 8608 class ``"A"`` .. ``"H"`` (geometric-mean Gd(n0), w = 2).

    Examples
    --------
    >>> class_spectrum("C").gd0
    0.000256
    """
    key = str(road_class).strip().upper()
    if key not in CLASSES:
        raise ParameterError("class", f"{road_class!r} is not an ISO 8608 class; expected A to H")
    return RoughnessSpectrum(gd0=CLASSES[key])


@dataclass(frozen=True, eq=False)
class Synthesis:
    """A profile synthesised by harmonic superposition, and its harmonics.

    Attributes
    ----------
    x, z
        Distances from 0 [m] and elevations [m], ``(N,)``: one period of the profile.
    n, amplitudes, phases
        The harmonics' spatial frequencies ``n_k = k / (N dx)`` [cycles/m], amplitudes
        ``sqrt(2 Gd dn)`` [m] and phases [rad], ``(N // 2 + 1,)``.
    """

    x: FloatArray
    z: FloatArray
    n: FloatArray
    amplitudes: FloatArray
    phases: FloatArray

    def __iter__(self) -> Iterator[FloatArray]:
        """Unpack as ``x, z, amplitudes, phases`` (the former tuple; use the attributes)."""
        warn_renamed("synthesize returns a Synthesis: use .x, .z, .amplitudes and .phases")
        return iter((self.x, self.z, self.amplitudes, self.phases))

    def to_dataframe(self) -> Any:
        """Return the profile as a :class:`pandas.DataFrame`: ``distance``, ``elevation`` [m]."""
        import pandas as pd  # heavy: only when a table is asked for

        return pd.DataFrame({"distance": self.x, "elevation": self.z})


def synthesize(
    spectrum: RoughnessSpectrum,
    length: float,
    dx: float,
    rng: np.random.Generator,
    *,
    samples: int | None = None,
) -> Synthesis:
    """Synthesise a profile of ``spectrum`` by harmonic superposition (module notes).

    Parameters
    ----------
    spectrum
        The target PSD.
    length
        Profile length [m] (rounded up to a whole number of samples).
    dx
        Sample spacing [m]; must resolve ``n_max`` (``dx < 1 / (2 n_max)``).
    rng
        Random generator for the phases.
    samples
        Number of samples, even (one period of the profile); ``length`` gives it if
        omitted.

    Returns
    -------
    Synthesis
        The profile and the harmonics it sums.
    """
    if not (np.isfinite(dx) and dx > 0):
        raise ParameterError("dx", f"{dx:g} m must be positive")
    if dx >= 1.0 / (2.0 * spectrum.n_max):
        raise ParameterError(
            "dx",
            f"{dx:g} m cannot resolve n_max = {spectrum.n_max:g} 1/m; "
            f"expected dx < {1 / (2 * spectrum.n_max):.4g} m",
        )
    if not (np.isfinite(length) and length > 0):
        raise ParameterError("length", f"{length:g} m must be positive")
    if samples is None:
        N = int(np.ceil(length / dx)) + 1
        N += N % 2
    else:
        N = int(samples)
    n = np.fft.rfftfreq(N, d=dx)
    dn = 1.0 / (N * dx)
    amplitudes = np.sqrt(2.0 * spectrum.psd(n) * dn)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=n.size)
    coefficients = 0.5 * N * amplitudes * np.exp(1j * phases)
    z = np.fft.irfft(coefficients, n=N)
    return Synthesis(np.arange(N) * dx, z, n, amplitudes, phases)
