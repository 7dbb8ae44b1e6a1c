"""Design tools on top of the linear form: identification of parameters from measured data."""

from ._identify import (
    NO_FIT_TOLERANCE,
    Identification,
    Residual,
    Unknown,
    identify,
    palli2022_mass_inertia,
)
from ._measured import Eigenvalue, FrfPoint, Mode, parse_modal_data, read_modal_data

__all__ = [
    "NO_FIT_TOLERANCE",
    "Eigenvalue",
    "FrfPoint",
    "Identification",
    "Mode",
    "Residual",
    "Unknown",
    "identify",
    "palli2022_mass_inertia",
    "parse_modal_data",
    "read_modal_data",
]
