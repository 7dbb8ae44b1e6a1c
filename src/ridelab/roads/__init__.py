"""Road profiles and the road inputs they give at a vehicle's tyres.

Above the models and the standards: a road is a profile (:class:`Sine`,
:class:`Bump`, a measured :class:`Profile` ...), a pair of tracks
(:class:`TrackPair`) or an ISO 8608 random road (:class:`IsoRoad`);
:func:`wheel_inputs` samples it under each tyre of a model at a speed, as the
:class:`RoadInput` a time simulation takes.

Examples
--------
>>> import numpy as np
>>> from ridelab.models import build_model, load_vehicle
>>> from ridelab.roads import parse_road, wheel_inputs
>>> model = build_model(load_vehicle("rao-car"))
>>> road = wheel_inputs(model, parse_road("sine:amplitude=10mm,wavelength=5m"), 10.0,
...                     np.linspace(0.0, 1.0, 11))
>>> road.inputs, road.elevation.shape
(('front.road', 'rear.road'), (2, 11))
"""

from ._profiles import (
    Bump,
    Pothole,
    Profile,
    Ramp,
    RoadProfile,
    Sine,
    Step,
    TrackPair,
    read_profile_csv,
)
from ._random import IsoRoad, isotropic_coherence
from ._spec import ROAD_KINDS, parse_road
from ._wheel_inputs import (
    RandomRoad,
    RoadFunction,
    RoadInput,
    input_lags,
    road_function,
    wheel_inputs,
)

__all__ = [
    "ROAD_KINDS",
    "Bump",
    "IsoRoad",
    "Pothole",
    "Profile",
    "Ramp",
    "RandomRoad",
    "RoadFunction",
    "RoadInput",
    "RoadProfile",
    "Sine",
    "Step",
    "TrackPair",
    "input_lags",
    "isotropic_coherence",
    "parse_road",
    "read_profile_csv",
    "road_function",
    "wheel_inputs",
]
