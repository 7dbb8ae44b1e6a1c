"""What ``ridelab comfort`` does, as library calls: ISO 2631-1 evaluation of a record.

:func:`read_acceleration_record` reads one acceleration column and its time column
from a CSV file into an :class:`AccelerationRecord` (finite samples, uniformly spaced
in time); :func:`comfort_summary` weights it and gives the evaluation values of
ISO 2631-1:1997 clause 6 (:mod:`ridelab.standards.iso_2631_1`): the weighted RMS
``a_w``, the vibration dose value, the maximum transient vibration value and the
crest factor.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._errors import ParameterError
from ..standards import iso_2631_1 as iso

__all__ = ["AccelerationRecord", "ComfortSummary", "comfort_summary", "read_acceleration_record"]

#: Relative spread of the time steps [-] above which a record is not uniformly sampled.
UNIFORM_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class AccelerationRecord:
    """A uniformly sampled acceleration record, checked when created.

    Attributes
    ----------
    time
        Sample times [s], ``(N,)``, increasing, uniformly spaced.
    acceleration
        Acceleration [m/s^2], ``(N,)``.
    label, time_label
        Names of the two (their columns in a file), used in messages.
    """

    time: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    label: str = "acceleration"
    time_label: str = "time"

    def __post_init__(self) -> None:
        arrays = {
            "time": (self.time, self.time_label),
            "acceleration": (self.acceleration, self.label),
        }
        for field, (values, label) in arrays.items():
            array = np.array(values, dtype=float)
            if array.ndim != 1:
                raise ParameterError(
                    label, f"expected one sample per time, got shape {array.shape}"
                )
            bad = np.flatnonzero(~np.isfinite(array))
            if bad.size:
                raise ParameterError(label, f"sample {bad[0] + 1} is not a number")
            array.setflags(write=False)
            object.__setattr__(self, field, array)
        t = self.time
        if self.acceleration.size != t.size:
            raise ParameterError(self.label, f"{self.acceleration.size} samples for {t.size} times")
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ParameterError(self.time_label, "times must increase")
        steps = np.diff(t)
        if np.max(np.abs(steps - steps.mean())) > UNIFORM_TOLERANCE * steps.mean():
            raise ParameterError(self.time_label, "samples must be uniformly spaced in time")

    @property
    def fs(self) -> float:
        """Sampling rate [Hz]: one over the mean time step."""
        return float(1.0 / np.diff(self.time).mean())

    @property
    def duration(self) -> float:
        """Time from the first sample to the last [s]."""
        return float(self.time[-1] - self.time[0])

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame` with the time column and the acceleration."""
        import pandas as pd  # pandas only when asked for: `import ridelab` stays quick

        return pd.DataFrame({self.time_label: self.time, self.label: self.acceleration})


def read_acceleration_record(
    path: str | Path, column: str, *, time_column: str = "time"
) -> AccelerationRecord:
    """Read an acceleration record from a CSV file (header row, one column per signal).

    Parameters
    ----------
    path
        The CSV file.
    column
        The acceleration column [m/s^2].
    time_column
        The time column [s]; uniformly spaced.

    Returns
    -------
    AccelerationRecord

    Raises
    ------
    ParameterError
        If the file cannot be read, a column is missing (the message lists those
        found), a sample is not a number, or the times do not increase uniformly.
    """
    import pandas as pd  # pandas only when a file is read: `import ridelab` stays quick

    try:
        frame = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise ParameterError("record", f"{str(path)!r}: cannot read the CSV file ({exc})") from None
    for name in (time_column, column):
        if name not in frame.columns:
            found = ", ".join(map(str, frame.columns))
            raise ParameterError(name, f"no such column in {str(path)!r}; found {found}")
    return AccelerationRecord(
        time=pd.to_numeric(frame[time_column], errors="coerce").to_numpy(dtype=float),
        acceleration=pd.to_numeric(frame[column], errors="coerce").to_numpy(dtype=float),
        label=column,
        time_label=time_column,
    )


@dataclass(frozen=True)
class ComfortSummary:
    """ISO 2631-1:1997 evaluation values of a weighted record (clause 6).

    Attributes
    ----------
    weighting
        The frequency weighting, ``"Wk"``, ``"Wd"``, ...
    weighted_rms
        Weighted RMS acceleration ``a_w`` [m/s^2] (clause 6.1).
    vdv
        Vibration dose value [m/s^1.75] (clause 6.3.2).
    mtvv
        Maximum transient vibration value [m/s^2]: the largest running RMS, 1 s
        integration time (clause 6.3.1).
    crest_factor
        Peak over RMS of the weighted record [-] (NaN for a zero record).
    """

    weighting: str
    weighted_rms: float
    vdv: float
    mtvv: float
    crest_factor: float

    @property
    def comfort(self) -> str:
        """The likely reaction to ``weighted_rms`` (Annex C.2.3)."""
        return iso.comfort_reaction(self.weighted_rms)

    def to_dict(self) -> dict[str, Any]:
        """Return the JSON of ``ridelab comfort --json``."""
        return asdict(self)

    def to_dataframe(self) -> Any:
        """Return a one-row :class:`pandas.DataFrame` of the values and the comfort reaction."""
        import pandas as pd  # pandas only when asked for: `import ridelab` stays quick

        return pd.DataFrame([self.to_dict() | {"comfort": self.comfort}])


def comfort_summary(record: AccelerationRecord, weighting: str = "Wk") -> ComfortSummary:
    """Weight a record and return its ISO 2631-1 evaluation values.

    Parameters
    ----------
    record
        The acceleration record, e.g. from :func:`read_acceleration_record`.
    weighting
        Wk, Wd, Wf, Wc, We or Wj (any case).

    Returns
    -------
    ComfortSummary

    Raises
    ------
    ParameterError
        For an unknown weighting, a record shorter than the 1 s running RMS or than
        the period of the weighting's high-pass corner, or sampled too slowly for
        the weighting's band.

    Examples
    --------
    >>> t = np.arange(0.0, 10.0, 1e-3)
    >>> record = AccelerationRecord(t, np.sin(2 * np.pi * 5.0 * t))  # 1 m/s^2 at 5 Hz
    >>> round(comfort_summary(record, "Wk").weighted_rms, 3)  # a_w [m/s^2]
    0.733
    """
    w = iso.weighting(weighting)
    if record.duration < 1.0:
        raise ParameterError("record", f"{record.duration:g} s is shorter than the 1 s running RMS")
    if record.duration < 1.0 / w.f1:
        raise ParameterError(
            "record",
            f"{record.duration:g} s is too short for {w.name}: it needs at least {1 / w.f1:g} s",
        )
    fs = record.fs
    aw = iso.weighted_acceleration(record.acceleration, fs, w.name)
    return ComfortSummary(
        weighting=w.name,
        weighted_rms=float(np.sqrt(np.mean(aw**2))),
        vdv=iso.vdv(aw, fs),
        mtvv=iso.mtvv(aw, fs),
        crest_factor=iso.crest_factor(aw),
    )
