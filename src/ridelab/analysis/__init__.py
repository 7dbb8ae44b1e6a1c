"""Analyses of the linear form: modes, frequency responses, random roads, time simulation.

Every analysis takes a :class:`~ridelab.LinearModel` or a batch of them; inside, each works
on a :class:`ridelab.models.LinearStack` (a single model is the batch of one). Results are
frozen dataclasses in the vocabulary of ``docs/conventions.md``.

Examples
--------
>>> from ridelab.analysis import frequency_response, modal_analysis
>>> from ridelab.models import build_model, load_vehicle
>>> model = build_model(load_vehicle("ctms-bus"))
>>> frequency_response(model, [1.0, 10.0]).fresp.shape  # (output, input, frequency)
(11, 1, 2)
"""

from ._comfort import AccelerationRecord, ComfortSummary, comfort_summary, read_acceleration_record
from ._discrete import (
    DiscreteSystem,
    DisplacementInputSystem,
    discretize_foh,
    displacement_input_form,
)
from ._frequency import (
    EIGENVECTOR_CONDITION_LIMIT,
    FrequencyResponse,
    HarmonicResponse,
    PoleResidueForm,
    TransferFunction,
    frequency_response,
    frequency_response_batch,
    harmonic_steady_state,
    pole_residue_form,
    road_frequency_response,
    stack_response,
    transfer_functions,
)
from ._modal import DampedMode, ModalAnalysis, OverdampedMode, UndampedMode, modal_analysis
from ._nonlinear import (
    AsymmetricDamper,
    BumpStop,
    PiecewiseDamper,
    ProgressiveSpring,
    TireLiftOff,
    simulate_nonlinear,
    static_forces,
)
from ._quadrature import quadrature_grid, quadrature_grids
from ._ride import (
    TRACKS,
    RideMetrics,
    RideMetricsBatch,
    RoadResponse,
    ride_metrics,
    ride_metrics_time_domain,
    road_response,
)
from ._ride_batch import VariantFamily, ride_metrics_batch
from ._runs import ChannelSummary, RoadRun, ride_on_road, simulate_on_road
from ._simulate import (
    BatchResult,
    InitialState,
    SimulationResult,
    check_time_step,
    default_time_step,
    mode_initial_state,
    simulate,
    simulate_batch,
    simulate_stack,
    time_grid,
)
from ._spectra import Spectrum, psd, psd_peaks

__all__ = [
    "EIGENVECTOR_CONDITION_LIMIT",
    "TRACKS",
    "AccelerationRecord",
    "AsymmetricDamper",
    "BatchResult",
    "BumpStop",
    "ChannelSummary",
    "ComfortSummary",
    "DampedMode",
    "DiscreteSystem",
    "DisplacementInputSystem",
    "FrequencyResponse",
    "HarmonicResponse",
    "InitialState",
    "ModalAnalysis",
    "OverdampedMode",
    "PiecewiseDamper",
    "PoleResidueForm",
    "ProgressiveSpring",
    "RideMetrics",
    "RideMetricsBatch",
    "RoadResponse",
    "RoadRun",
    "SimulationResult",
    "Spectrum",
    "TireLiftOff",
    "TransferFunction",
    "UndampedMode",
    "VariantFamily",
    "check_time_step",
    "comfort_summary",
    "default_time_step",
    "discretize_foh",
    "displacement_input_form",
    "frequency_response",
    "frequency_response_batch",
    "harmonic_steady_state",
    "modal_analysis",
    "mode_initial_state",
    "pole_residue_form",
    "psd",
    "psd_peaks",
    "quadrature_grid",
    "quadrature_grids",
    "read_acceleration_record",
    "ride_metrics",
    "ride_metrics_batch",
    "ride_metrics_time_domain",
    "ride_on_road",
    "road_frequency_response",
    "road_response",
    "simulate",
    "simulate_batch",
    "simulate_nonlinear",
    "simulate_on_road",
    "simulate_stack",
    "stack_response",
    "static_forces",
    "time_grid",
    "transfer_functions",
]
