"""ISO 2631-1:1997 whole-body vibration: frequency weightings and the evaluation values.

*Mechanical vibration and shock - Evaluation of human exposure to whole-body
vibration - Part 1: General requirements* (ISO 2631-1:1997).

Frequency weightings (Annex A; the same filters as ISO 8041-1:2017, Formulae 1-5
and Table 3). With ``p = j 2 pi f`` and
``w_i = 2 pi f_i``, a weighting is the product of

* band limiting, a 2nd-order Butterworth high pass at ``f1`` and low pass at ``f2``:
  ``H_h = 1 / (1 + sqrt(2) w1 / p + (w1 / p)^2)``,
  ``H_l = 1 / (1 + sqrt(2) p / w2 + (p / w2)^2)``;
* the acceleration-velocity transition
  ``H_t = (1 + p / w3) / (1 + p / (Q4 w4) + (p / w4)^2)``;
* the upward step
  ``H_s = (1 + p / (Q5 w5) + (p / w5)^2) / (1 + p / (Q6 w6) + (p / w6)^2) * (w5 / w6)^2``,

with the parameters of :data:`WEIGHTINGS` (gain K = 1 for all six); an absent
stage (``inf``) is 1. ``Wk`` (z, seated, standing, lying, health/comfort), ``Wd`` (x, y),
``Wf`` (motion sickness), ``Wc`` (seat back x), ``We`` (rotational), ``Wj``
(head, lying).

Evaluation (clause 6): the weighted RMS ``a_w``; the running RMS with
integration time ``tau = 1 s`` and the maximum transient vibration value MTVV,
its largest value; the vibration dose value ``VDV = (integral a_w^4 dt)^(1/4)``;
the crest factor ``peak / a_w`` (the basic evaluation method is adequate up to
9). The vibration total value combines axes as ``a_v = sqrt(sum (k_i a_wi)^2)``
with the multiplying factors for a seated person, health (clause 7) and comfort
(clause 8, seat surface) (:data:`AXIS_FACTORS`).
Annex C.2.3 gives the likely comfort reactions (:data:`COMFORT_REACTIONS`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ParameterError

__all__ = [
    "AXIS_FACTORS",
    "COMFORT_REACTIONS",
    "WEIGHTINGS",
    "Weighting",
    "comfort_reaction",
    "crest_factor",
    "mtvv",
    "running_rms",
    "vdv",
    "weighted_rms",
    "weighting",
    "weighting_filter",
    "weighting_magnitude",
    "weighting_poles",
    "weighting_squared",
]

FloatArray = NDArray[np.float64]
INF = float("inf")


@dataclass(frozen=True)
class Weighting:
    """The parameters of one frequency weighting (ISO 2631-1:1997, Table A.2).

    Attributes
    ----------
    name
        ``"Wk"``, ``"Wd"``, ...
    f1, f2
        Band-limiting high-pass and low-pass corners [Hz].
    f3, f4, q4
        Acceleration-velocity transition [Hz, Hz, -] (``inf`` when absent).
    f5, q5, f6, q6
        Upward step [Hz, -, Hz, -] (``inf`` when absent).
    """

    name: str
    f1: float
    f2: float
    f3: float = INF
    f4: float = INF
    q4: float = 1.0
    f5: float = INF
    q5: float = 1.0
    f6: float = INF
    q6: float = 1.0

    def analog(self) -> tuple[FloatArray, FloatArray]:
        """Return the analogue transfer function ``(numerator, denominator)`` in ``s`` [rad/s]."""
        w = {k: 2 * np.pi * getattr(self, k) for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
        num, den = np.array([1.0, 0.0, 0.0]), np.array([1.0, np.sqrt(2) * w["f1"], w["f1"] ** 2])
        num = np.polymul(num, [w["f2"] ** 2])
        den = np.polymul(den, [1.0, np.sqrt(2) * w["f2"], w["f2"] ** 2])
        if np.isfinite(w["f4"]):
            top = [1.0 / w["f3"], 1.0] if np.isfinite(w["f3"]) else [1.0]
            num = np.polymul(num, top)
            den = np.polymul(den, [1.0 / w["f4"] ** 2, 1.0 / (self.q4 * w["f4"]), 1.0])
        if np.isfinite(w["f5"]):
            num = np.polymul(num, [1.0 / w["f5"] ** 2, 1.0 / (self.q5 * w["f5"]), 1.0])
            den = np.polymul(den, [1.0 / w["f6"] ** 2, 1.0 / (self.q6 * w["f6"]), 1.0])
            num = num * (w["f5"] / w["f6"]) ** 2
        return num, den


#: ISO 2631-1:1997 Annex A parameters (as ISO 8041-1:2017 Table 3) of the six weightings.
WEIGHTINGS: dict[str, Weighting] = {
    "Wk": Weighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": Weighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63),
    "Wf": Weighting("Wf", 0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80),
    "Wc": Weighting("Wc", 0.4, 100.0, 8.0, 8.0, 0.63),
    "We": Weighting("We", 0.4, 100.0, 1.0, 1.0, 0.63),
    "Wj": Weighting("Wj", 0.4, 100.0, INF, INF, 1.0, 3.75, 0.91, 5.32, 0.91),
}

#: Multiplying factors k of the vibration total value, seated person, translational axes
#: at the seat surface (ISO 2631-1:1997, clauses 7 and 8): {(purpose, axis): k}.
AXIS_FACTORS: dict[tuple[str, str], float] = {
    ("health", "x"): 1.4,
    ("health", "y"): 1.4,
    ("health", "z"): 1.0,
    ("comfort", "x"): 1.0,
    ("comfort", "y"): 1.0,
    ("comfort", "z"): 1.0,
}

#: Likely reactions to the overall vibration total value in public transport (Annex C.2.3):
#: (lower [m/s^2], upper [m/s^2], reaction). The ranges overlap as printed.
COMFORT_REACTIONS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, INF, "extremely uncomfortable"),
)


def weighting(name: str) -> Weighting:
    """Return the weighting called ``name``: Wk, Wd, Wf, Wc, We or Wj (any case)."""
    key = str(name).strip()
    match = {k.lower(): k for k in WEIGHTINGS}.get(key.lower())
    if match is None:
        raise ParameterError(
            "weighting",
            f"{name!r} is not an ISO 2631-1 weighting; expected {', '.join(WEIGHTINGS)}",
        )
    return WEIGHTINGS[match]


@lru_cache(maxsize=16)
def _squared_parts(name: str) -> FloatArray:
    """Return the even and odd parts of the numerator and denominator of ``W(s)``, ``(4, D)``.

    A real polynomial ``c(s)`` on the imaginary axis is ``E(w^2) + j w O(w^2)`` with real
    polynomials ``E`` and ``O``, so ``|c(jw)|^2 = E^2 + w^2 O^2`` in real arithmetic. The
    rows are ``E`` and ``O`` of the numerator, then of the denominator, highest power of
    ``w^2`` first, padded with leading zeros to one length. Cached: the weightings are
    constants.
    """
    rows = []
    for coefficients in weighting(name).analog():
        c = np.asarray(coefficients, dtype=float)[::-1]  # lowest power first
        powers = np.arange(c.size)
        signed = c * np.where((powers // 2) % 2 == 0, 1.0, -1.0)  # j^k = (-1)^(k // 2) j^(k % 2)
        rows += [signed[0::2][::-1], signed[1::2][::-1]]
    parts = np.zeros((4, max(row.size for row in rows)))
    for i, row in enumerate(rows):
        parts[i, parts.shape[1] - row.size :] = row
    parts.setflags(write=False)
    return parts


def weighting_squared(name: str, frequency_hz: ArrayLike) -> FloatArray:
    """Return ``|W(f)|^2`` of a weighting at frequencies [Hz] (Annex A formulas).

    Evaluated in real arithmetic from the even and odd parts of the numerator and
    denominator polynomials of ``W(s)`` in ``w^2``, all four by one Horner scheme.

    Examples
    --------
    >>> round(float(weighting_squared("Wk", 8.0)), 4)
    1.0741
    """
    parts = _squared_parts(weighting(name).name)
    x = (2.0 * np.pi * np.asarray(frequency_hz, dtype=float)) ** 2
    out = np.empty(x.size)
    _squared(np.ascontiguousarray(x.ravel()), parts, out)
    return out.reshape(x.shape) if x.ndim else out[0]


@numba.njit(cache=True, nogil=True)
def _squared(x, parts, out):  # pragma: no cover - compiled
    """``out = (E_n^2 + x O_n^2) / (E_d^2 + x O_d^2)`` at each ``x = w^2``, by Horner."""
    for i in range(x.size):
        xi = x[i]
        ne = no = de = do = 0.0
        for d in range(parts.shape[1]):
            ne = ne * xi + parts[0, d]
            no = no * xi + parts[1, d]
            de = de * xi + parts[2, d]
            do = do * xi + parts[3, d]
        out[i] = (ne * ne + xi * no * no) / (de * de + xi * do * do)


def weighting_magnitude(name: str, frequency_hz: ArrayLike) -> FloatArray:
    """Return ``|W(f)|`` of a weighting at frequencies [Hz] (Annex A formulas).

    Examples
    --------
    >>> round(float(weighting_magnitude("Wk", 8.0)), 3)
    1.036
    """
    return np.sqrt(weighting_squared(name, frequency_hz))


@lru_cache(maxsize=16)
def weighting_poles(name: str) -> NDArray[np.complex128]:
    """Return the poles [rad/s] of a weighting's ``W(s)``, read-only (cached)."""
    poles = np.roots(weighting(name).analog()[1]).astype(complex)
    poles.setflags(write=False)
    return poles


def weighting_filter(name: str, fs: float) -> NDArray[np.float64]:
    """Return the digital weighting filter at sampling rate ``fs`` [Hz] as second-order sections.

    The analogue filter of Annex A mapped by the bilinear transform
    (``scipy.signal.bilinear_zpk``). The transform compresses frequencies towards
    Nyquist: the digital weighting is within 1 % of the analogue one for
    ``f <= fs / 40`` (at most 0.6 % over fs = 500 to 8000 Hz in ridelab's tests);
    sample at least 40 times the highest frequency of interest.

    Returns
    -------
    ndarray
        ``(n_sections, 6)`` for ``scipy.signal.sosfilt``.
    """
    if not (np.isfinite(fs) and fs > 0):
        raise ParameterError("fs", f"{fs:g} Hz must be positive")
    w = weighting(name)
    if w.f2 >= fs / 2:
        raise ParameterError(
            "fs",
            f"{fs:g} Hz is too low for {w.name}: its band reaches {w.f2:g} Hz "
            f"(need > {2 * w.f2:g} Hz)",
        )
    import scipy.signal  # heavy: only when filtering a record

    num, den = w.analog()
    z, p, k = scipy.signal.tf2zpk(num, den)
    zd, pd, kd = scipy.signal.bilinear_zpk(z, p, k, fs)
    return scipy.signal.zpk2sos(zd, pd, kd)


def _record(acceleration: ArrayLike, fs: float) -> FloatArray:
    a = np.asarray(acceleration, dtype=float)
    if a.ndim != 1 or a.size < 2:
        raise ParameterError("record", "needs at least two samples")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise ParameterError("record", f"sample {bad[0] + 1} is not a number")
    if not (np.isfinite(fs) and fs > 0):
        raise ParameterError("fs", f"{fs:g} Hz must be positive")
    return a


def weighted_acceleration(acceleration: ArrayLike, fs: float, name: str = "Wk") -> FloatArray:
    """Return the frequency-weighted acceleration [m/s^2] of a record sampled at ``fs`` [Hz]."""
    import scipy.signal  # heavy: only when filtering a record

    a = _record(acceleration, fs)
    return scipy.signal.sosfilt(weighting_filter(name, fs), a)


def weighted_rms(acceleration: ArrayLike, fs: float, name: str = "Wk") -> float:
    """Return the weighted RMS acceleration ``a_w`` [m/s^2]."""
    aw = weighted_acceleration(acceleration, fs, name)
    return float(np.sqrt(np.mean(aw**2)))


def running_rms(weighted: ArrayLike, fs: float, tau: float = 1.0) -> FloatArray:
    """Return the running RMS of a weighted record with integration time ``tau`` [s].

    ``a_w(t0) = sqrt(1/tau integral_{t0 - tau}^{t0} a_w(t)^2 dt)``, for each sample
    from ``tau`` on.
    """
    aw = _record(weighted, fs)
    window = round(tau * fs)
    if not 1 <= window <= aw.size:
        raise ParameterError("record", f"is shorter than the integration time {tau:g} s")
    cumulative = np.concatenate([[0.0], np.cumsum(aw**2)])
    return np.sqrt((cumulative[window:] - cumulative[:-window]) / window)


def mtvv(weighted: ArrayLike, fs: float, tau: float = 1.0) -> float:
    """Return the maximum transient vibration value [m/s^2]: the largest running RMS."""
    return float(np.max(running_rms(weighted, fs, tau)))


def vdv(weighted: ArrayLike, fs: float) -> float:
    """Return the vibration dose value [m/s^1.75]."""
    aw = _record(weighted, fs)
    return float((np.sum(aw**4) / fs) ** 0.25)


def crest_factor(weighted: ArrayLike) -> float:
    """Return the crest factor: peak over RMS of a weighted record."""
    aw = np.asarray(weighted, dtype=float)
    rms = float(np.sqrt(np.mean(aw**2)))
    return float(np.max(np.abs(aw)) / rms) if rms > 0 else float("nan")


def vibration_total_value(values: dict[str, float], purpose: str = "comfort") -> float:
    """Return ``a_v = sqrt(sum (k_i a_wi)^2)`` over the axes given, seated person.

    Parameters
    ----------
    values
        Weighted RMS per axis, e.g. ``{"x": 0.2, "y": 0.1, "z": 0.5}`` [m/s^2].
    purpose
        ``"comfort"`` or ``"health"``.
    """
    total = 0.0
    for axis, value in values.items():
        key = (purpose, axis)
        if key not in AXIS_FACTORS:
            raise ParameterError("axis", f"{axis!r} for {purpose!r}: expected x, y or z")
        total += (AXIS_FACTORS[key] * value) ** 2
    return float(np.sqrt(total))


def comfort_reaction(value: float) -> str:
    """Return the Annex C.2.3 reaction(s) for a vibration total value [m/s^2].

    Where the printed ranges overlap, both reactions are named, e.g.
    ``"a little uncomfortable to fairly uncomfortable"``.
    """
    matches = [text for low, high, text in COMFORT_REACTIONS if low <= value < high]
    return " to ".join([matches[0], matches[-1]]) if len(matches) > 1 else matches[0]
