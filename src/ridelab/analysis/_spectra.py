"""Power spectral densities of simulated or measured signals, and their peaks.

``psd`` is Welch's method (``scipy.signal.welch``) with ``scaling="density"``
and a one-sided spectrum: for a signal in unit ``u`` sampled at ``fs`` [Hz]
the result is in ``u^2/Hz``, every bin but DC (and Nyquist) doubled, and the
window's power ``sum(w^2)`` divided out, so that ``sum(P) * df`` is the mean
power of the (detrended) windowed segments, which for a stationary signal is
its variance (Parseval). Spatial signals work alike with ``fs = 1 / dx``:
frequencies in cycles/m and densities in ``u^2 m``.

``psd_peaks`` returns the frequencies of the spectral peaks, refined between
bins by a parabola through the log-density of the three bins around each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._compat import renamed
from .._errors import ParameterError

__all__ = ["Spectrum", "psd", "psd_peaks"]


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A one-sided power spectral density.

    Attributes
    ----------
    frequency_hz
        Bin frequencies [Hz] (cycles/m for a signal sampled in distance, ``fs`` in
        samples/m), ``(K,)`` (formerly ``frequency``).
    density
        PSD [unit²/Hz], ``(K,)``.
    resolution
        Bin spacing [Hz].
    """

    frequency_hz: NDArray[np.float64]
    density: NDArray[np.float64]
    resolution: float

    frequency = renamed("frequency_hz")

    def power(self) -> float:
        """Return the integral of the density over frequency (the signal's mean power)."""
        return float(np.sum(self.density) * self.resolution)

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame` with columns ``frequency_hz`` and ``density``."""
        import pandas as pd  # heavy: only when a table is asked for

        return pd.DataFrame({"frequency_hz": self.frequency_hz, "density": self.density})


def psd(
    signal: ArrayLike,
    fs: float,
    *,
    segment: int | None = None,
    window: str = "hann",
    detrend: str | bool = "constant",
) -> Spectrum:
    """Return the Welch PSD (50 % overlap, density scaling, one-sided).

    Parameters
    ----------
    signal
        Samples, shape ``(N,)``.
    fs
        Sampling rate [Hz] (``1 / dt``; ``1 / dx`` for a profile).
    segment
        Samples per segment (the whole record if omitted: the finest resolution).
    window
        ``"hann"`` for stationary signals; ``"boxcar"`` for a transient such as
        a free response, whose energy a tapering window would discard.
    detrend
        As ``scipy.signal.welch``: ``"constant"`` removes each segment's mean.

    Returns
    -------
    Spectrum
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1 or x.size < 8:
        raise ParameterError("signal", f"needs at least 8 samples, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise ParameterError("signal", "contains NaN or infinite samples")
    nperseg = x.size if segment is None else int(segment)
    if not 8 <= nperseg <= x.size:
        raise ParameterError("segment", f"{nperseg} samples: expected 8 to {x.size}")
    import scipy.signal  # heavy: only when a spectrum is asked for

    f, P = scipy.signal.welch(
        x, fs=fs, window=window, nperseg=nperseg, detrend=detrend, scaling="density"
    )
    return Spectrum(f, P, float(f[1] - f[0]))


def psd_peaks(
    spectrum: Spectrum, *, prominence: float = 0.05, limit: int = 5
) -> NDArray[np.float64]:
    """Return the frequencies of the spectral peaks, highest first.

    Parameters
    ----------
    spectrum
        A one-sided PSD as :func:`psd` returns it (Welch's convention: every bin
        doubled but the one at 0 Hz, which is compared doubled here).
    prominence
        Smallest peak prominence kept, as a fraction of the highest density (that
        0 Hz bin doubled).
    limit
        Most peaks returned.

    Returns
    -------
    ndarray
        Peak frequencies [Hz], refined between bins, ordered by density.
    """
    if not np.any(spectrum.density > 0):
        return np.empty(0)
    import scipy.signal  # heavy: only when a spectrum is asked for

    # The one-sided density doubles every bin but 0 Hz; compared undoubled, that bin would
    # sit at half its height and a spectrum falling from 0 Hz would show a false peak at the
    # next bin. A peak may sit at 0 Hz: the spectrum is even in f, so the search runs over
    # it and its mirror image (which gives a peak at 0 Hz its true prominence; the
    # refinement below leaves it at 0 Hz), and the mirrored peaks are dropped.
    P = spectrum.density.copy()
    P[0] *= 2.0
    padded = np.concatenate([P[:0:-1] if P.size > 1 else [0.0], P, [0.0]])
    indices, _ = scipy.signal.find_peaks(padded, prominence=prominence * P.max())
    indices = indices - max(P.size - 1, 1)
    indices = indices[indices >= 0]
    order = indices[np.argsort(P[indices])[::-1]][:limit]
    peaks = []
    for i in order:
        offset = 0.0
        if 0 < i < P.size - 1 and np.all(P[i - 1 : i + 2] > 0):
            a, b, c = np.log(P[i - 1 : i + 2])
            denominator = a - 2 * b + c
            if denominator < 0:
                offset = 0.5 * (a - c) / denominator
        peaks.append(spectrum.frequency_hz[i] + offset * spectrum.resolution)
    return np.array(peaks)
