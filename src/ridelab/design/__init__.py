"""Design tools on the linear form: identification, sweeps on Dask, trade-offs, optimisation."""

from ._identify import (
    NO_FIT_TOLERANCE,
    Identification,
    Residual,
    Unknown,
    identify,
    palli2022_mass_inertia,
)
from ._measured import Eigenvalue, FrfPoint, Mode, parse_modal_data, read_modal_data
from ._optimize import OptimizationResult, optimize
from ._pareto import carpet_figure, contour_figure, non_dominated, pareto_front
from ._spec import SweepSpec, load_spec, parse_spec
from ._sweep import SweepSummary, read_metadata, read_results, run_sweep

__all__ = [
    "NO_FIT_TOLERANCE",
    "Eigenvalue",
    "FrfPoint",
    "Identification",
    "Mode",
    "OptimizationResult",
    "Residual",
    "SweepSpec",
    "SweepSummary",
    "Unknown",
    "carpet_figure",
    "contour_figure",
    "identify",
    "load_spec",
    "non_dominated",
    "optimize",
    "palli2022_mass_inertia",
    "pareto_front",
    "parse_modal_data",
    "parse_spec",
    "read_metadata",
    "read_modal_data",
    "read_results",
    "run_sweep",
]
