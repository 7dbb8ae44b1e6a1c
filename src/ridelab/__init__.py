"""ridelab: vehicle ride dynamics in Python.

Suspension models (quarter, bounce-pitch, half and full car) lowered to one
linear form ``M q'' + C q' + K q = Kr r + Cr r'``, and analyses of it.

Examples
--------
>>> import ridelab
>>> vehicle = ridelab.load_vehicle("rao-car")
>>> modes = ridelab.modal_analysis(ridelab.build_model(vehicle))
>>> round(modes.undamped[0].frequency_rad_s, 4)
5.8593
"""

from ._errors import ModelError, ParameterError, RidelabError, VehicleFileError
from ._version import __version__
from .analysis._comfort import (
    AccelerationRecord,
    ComfortSummary,
    comfort_summary,
    read_acceleration_record,
)
from .analysis._discrete import (
    DiscreteSystem,
    DisplacementInputSystem,
    discretize_foh,
    displacement_input_form,
)
from .analysis._frequency import (
    FrequencyResponse,
    HarmonicResponse,
    TransferFunction,
    frequency_response,
    frequency_response_batch,
    harmonic_steady_state,
    road_frequency_response,
    transfer_functions,
)
from .analysis._modal import (
    DampedMode,
    ModalAnalysis,
    OverdampedMode,
    UndampedMode,
    modal_analysis,
)
from .analysis._nonlinear import (
    GRAVITY,
    AsymmetricDamper,
    BumpStop,
    PiecewiseDamper,
    ProgressiveSpring,
    TireLiftOff,
    simulate_nonlinear,
    static_forces,
)
from .analysis._ride import (
    RideMetrics,
    RideMetricsBatch,
    RoadResponse,
    ride_metrics,
    ride_metrics_time_domain,
    road_response,
)
from .analysis._ride_batch import ride_metrics_batch
from .analysis._runs import ChannelSummary, RoadRun, ride_on_road, simulate_on_road
from .analysis._simulate import (
    BatchResult,
    InitialState,
    RoadInput,
    SimulationResult,
    check_time_step,
    default_time_step,
    mode_initial_state,
    simulate,
    simulate_batch,
    time_grid,
)
from .analysis._spectra import Spectrum, psd, psd_peaks
from .models._files import (
    DEFAULT_PRESET,
    list_presets,
    load,
    load_model,
    load_structure,
    load_vehicle,
    parse_vehicle,
    read_vehicle_file,
)
from .models._linear import Channel, Element, Inertia, LinearModel, StateSpace, assemble
from .models._structure import (
    AntiRollBar,
    Connection,
    Point,
    Quantity,
    RigidBody,
    RoadPoint,
    Structure,
)
from .models._templates import body_point_channels, build_model, template_structure
from .models._vehicle import TEMPLATES, Body, Coil, Corner, TemplateSpec, Vehicle, coil_spring_rate
from .roads._profiles import Bump, Pothole, Profile, Ramp, RoadProfile, Sine, Step, read_profile_csv
from .roads._random import IsoRoad, isotropic_coherence
from .roads._spec import parse_road
from .roads._wheel_inputs import RoadFunction, TrackPair, input_lags, road_function, wheel_inputs

__all__ = [
    "DEFAULT_PRESET",
    "GRAVITY",
    "TEMPLATES",
    "AccelerationRecord",
    "AntiRollBar",
    "AsymmetricDamper",
    "BatchResult",
    "Body",
    "Bump",
    "BumpStop",
    "Channel",
    "ChannelSummary",
    "Coil",
    "ComfortSummary",
    "Connection",
    "Corner",
    "DampedMode",
    "DiscreteSystem",
    "DisplacementInputSystem",
    "Element",
    "FrequencyResponse",
    "HarmonicResponse",
    "Identification",
    "Inertia",
    "InitialState",
    "IsoRoad",
    "LinearModel",
    "ModalAnalysis",
    "ModelError",
    "OverdampedMode",
    "ParameterError",
    "PiecewiseDamper",
    "Point",
    "Pothole",
    "Profile",
    "ProgressiveSpring",
    "Quantity",
    "Ramp",
    "RideMetrics",
    "RideMetricsBatch",
    "RidelabError",
    "RigidBody",
    "RoadFunction",
    "RoadInput",
    "RoadPoint",
    "RoadProfile",
    "RoadResponse",
    "RoadRun",
    "SimulationResult",
    "Sine",
    "Spectrum",
    "StateSpace",
    "Step",
    "Structure",
    "TemplateSpec",
    "TireLiftOff",
    "TrackPair",
    "TransferFunction",
    "UndampedMode",
    "Vehicle",
    "VehicleFileError",
    "__version__",
    "assemble",
    "body_point_channels",
    "build_model",
    "check_time_step",
    "coil_spring_rate",
    "comfort_summary",
    "default_time_step",
    "discretize_foh",
    "displacement_input_form",
    "frequency_response",
    "frequency_response_batch",
    "harmonic_steady_state",
    "identify",
    "input_lags",
    "isotropic_coherence",
    "list_presets",
    "load",
    "load_model",
    "load_structure",
    "load_vehicle",
    "modal_analysis",
    "mode_initial_state",
    "parse_road",
    "parse_vehicle",
    "psd",
    "psd_peaks",
    "read_acceleration_record",
    "read_profile_csv",
    "read_vehicle_file",
    "ride_metrics",
    "ride_metrics_batch",
    "ride_metrics_time_domain",
    "ride_on_road",
    "road_frequency_response",
    "road_function",
    "road_response",
    "simulate",
    "simulate_batch",
    "simulate_nonlinear",
    "simulate_on_road",
    "static_forces",
    "template_structure",
    "time_grid",
    "transfer_functions",
    "wheel_inputs",
]


def __getattr__(name: str) -> object:
    # identification pulls in the design package and scipy.optimize: only when asked for,
    # so that `import ridelab` (and every CLI call) stays quick
    if name in ("Identification", "identify"):
        from .design import _identify

        return getattr(_identify, name)
    raise AttributeError(f"module 'ridelab' has no attribute {name!r}")
