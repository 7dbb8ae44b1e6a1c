"""ISO 8608 random roads, one or two tracks, reproducible from a seed.

Two tracks ``B`` metres apart are built per harmonic from the left track's
phase ``phi_k`` and an independent phase ``psi_k``:

    z_L = sum_k A_k cos(2 pi n_k x + phi_k)
    z_R = sum_k A_k [gamma_k cos(2 pi n_k x + phi_k) + sqrt(1 - gamma_k^2) cos(2 pi n_k x + psi_k)]

so that both tracks have the PSD ``Gd`` (the right one in expectation) and
the (amplitude) coherence between them is ``gamma(n)``. ``tracks`` selects
``gamma``:

* ``"identical"``: ``gamma = 1``, the same profile under both wheels;
* ``"independent"``: ``gamma = 0``;
* ``"correlated"``: the isotropic-surface model (Dodds & Robson, J. Sound Vib.
  31(2), 175-183, 1973; Robson, Vehicle System Dynamics 8, 1979): a surface
  whose roughness is the same in every direction, with profile PSD
  ``~ n^-w``, gives tracks ``B`` apart the coherence

      gamma(n) = 2^(1 - nu) / Gamma(nu) * x^nu K_nu(x),  nu = w / 2,  x = 2 pi n B,

  (``x K_1(x)`` for ``w = 2``), from the isotropic 2-D spectrum's cross
  spectrum ``int S(sqrt(k^2 + l^2)) cos(l B) dl`` and Gradshteyn & Ryzhik
  3.771.2. It tends to 1 for long wavelengths and falls off for wavelengths
  shorter than about the track width.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.special
from numpy.typing import ArrayLike, NDArray

from .._errors import ParameterError
from ..standards.iso_8608 import RoughnessSpectrum, synthesize
from ._profiles import Profile, TrackPair

__all__ = ["IsoRoad", "isotropic_coherence"]

Tracks = Literal["identical", "independent", "correlated"]

#: Samples in one period of a realised random road (6.55 km at the default spacing);
#: longer runs double it until they fit.
PERIOD_SAMPLES = 2**17

#: Sample spacing of realised random profiles [m] (resolves 2.83 cycles/m 7 times).
DEFAULT_DX = 0.05


def isotropic_coherence(n: ArrayLike, track_width: float, waviness: float = 2.0) -> NDArray:
    """Return the amplitude coherence of two tracks ``track_width`` apart on an isotropic road.

    Parameters
    ----------
    n
        Spatial frequency [cycles/m].
    track_width
        Distance between the tracks [m].
    waviness
        Exponent ``w`` of the profile PSD ``~ n^-w``.

    Returns
    -------
    ndarray
        ``gamma(n)`` in ``[0, 1]`` (1 at ``n = 0``).
    """
    nu = waviness / 2.0
    x = 2.0 * np.pi * np.asarray(n, dtype=float) * track_width
    with np.errstate(invalid="ignore", over="ignore"):
        values = 2.0 ** (1.0 - nu) / scipy.special.gamma(nu) * x**nu * scipy.special.kv(nu, x)
    return np.where(x > 0, np.nan_to_num(values, nan=0.0), 1.0)


@dataclass(frozen=True)
class IsoRoad:
    """An ISO 8608 random road, realised over the distances a run needs.

    Parameters
    ----------
    spectrum
        The roughness spectrum (a class, or Gd(n0) and waviness).
    seed
        Seed of the random phases: the same seed gives the same road.
    tracks
        ``"identical"``, ``"independent"`` or ``"correlated"`` (two-track use only).
    dx
        Sample spacing of the realisation [m].
    """

    spectrum: RoughnessSpectrum
    seed: int = 0
    tracks: Tracks = "identical"
    dx: float = DEFAULT_DX

    def __post_init__(self) -> None:
        if self.tracks not in ("identical", "independent", "correlated"):
            raise ParameterError(
                "tracks", f"{self.tracks!r}: expected identical, independent or correlated"
            )
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise ParameterError("seed", f"{self.seed!r}: expected a whole number")
        if self.seed < 0:
            raise ParameterError("seed", f"{self.seed}: expected a whole number >= 0")

    def realize(
        self, start: float, end: float, *, track_width: float | None = None
    ) -> Profile | TrackPair:
        """Return the road over ``[start, end]`` [m]; a pair of tracks if ``track_width`` is given.

        The road is one periodic realisation along the distance, of period
        ``P = 2^17 dx`` (6.55 km at the default ``dx``), or the smallest power of two
        times ``dx`` that holds the run: every run that fits in ``P`` sees the same
        road at the same distance, whatever its length, speed or vehicle. It depends
        on the seed, the spectrum, ``dx`` and, for longer runs, on ``P``.
        """
        dx = self.dx
        first, last = int(np.floor(start / dx)) - 1, int(np.ceil(end / dx)) + 1
        samples = PERIOD_SAMPLES
        while samples < last - first + 1:
            samples *= 2
        rng = np.random.default_rng(self.seed)
        synthesis = synthesize(self.spectrum, samples * dx, dx, rng, samples=samples)
        left, amplitudes, phases = synthesis.z, synthesis.amplitudes, synthesis.phases
        k = np.arange(first, last + 1)
        x, wrapped = k * dx, k % samples  # negative distances: the end of the period
        if track_width is None:
            return Profile(x, left[wrapped], name="iso8608")
        independent = rng.uniform(0.0, 2.0 * np.pi, size=amplitudes.size)
        n = np.fft.rfftfreq(samples, d=dx)
        if self.tracks == "identical":
            gamma = np.ones_like(n)
        elif self.tracks == "independent":
            gamma = np.zeros_like(n)
        else:
            gamma = isotropic_coherence(n, track_width, self.spectrum.waviness)
        coherent = 0.5 * samples * amplitudes * gamma * np.exp(1j * phases)
        rest = 0.5 * samples * amplitudes * np.sqrt(1.0 - gamma**2) * np.exp(1j * independent)
        right = np.fft.irfft(coherent + rest, n=samples)
        return TrackPair(
            Profile(x, left[wrapped], name="iso8608 left"),
            Profile(x, right[wrapped], name="iso8608 right"),
        )
