"""Vehicle models: parameters, templates, vehicle files and the linear form.

The bottom layer of ridelab: it imports nothing of ridelab but its errors and
units. Templates (:class:`Vehicle` of :class:`Body` and :class:`Corner`) and user
model files build a :class:`Structure` (bodies, points, connections), which lowers
to the :class:`LinearModel` ``M q'' + C q' + K q = Kr r + Cr r'`` every analysis
takes.

Examples
--------
>>> from ridelab.models import build_model, load_vehicle
>>> build_model(load_vehicle("ctms-bus")).coordinates
('body.bounce', 'wheel.hop')
"""

from ._files import (
    DEFAULT_PRESET,
    PUBLISHED_QUANTITIES,
    Published,
    PublishedValue,
    list_presets,
    load,
    load_model,
    load_structure,
    load_vehicle,
    load_vehicle_or_structure,
    parse_published,
    parse_vehicle,
    published_values,
    read_vehicle_file,
)
from ._linear import (
    GRAVITY,
    Channel,
    Element,
    Inertia,
    LinearModel,
    StateSpace,
    assemble,
    gravity_loads,
    make_channel,
)
from ._stack import FirstOrderForm, LinearStack
from ._structure import (
    VERTICAL,
    AntiRollBar,
    Connection,
    Output,
    Point,
    Quantity,
    RigidBody,
    RoadPoint,
    Structure,
    lower,
)
from ._templates import body_point_channels, build_model, linear_parameters, template_structure
from ._vehicle import (
    TEMPLATES,
    Body,
    Coil,
    Corner,
    TemplateSpec,
    Vehicle,
    coil_spring_rate,
    unit_of,
)

__all__ = [
    "DEFAULT_PRESET",
    "GRAVITY",
    "PUBLISHED_QUANTITIES",
    "TEMPLATES",
    "VERTICAL",
    "AntiRollBar",
    "Body",
    "Channel",
    "Coil",
    "Connection",
    "Corner",
    "Element",
    "FirstOrderForm",
    "Inertia",
    "LinearModel",
    "LinearStack",
    "Output",
    "Point",
    "Published",
    "PublishedValue",
    "Quantity",
    "RigidBody",
    "RoadPoint",
    "StateSpace",
    "Structure",
    "TemplateSpec",
    "Vehicle",
    "assemble",
    "body_point_channels",
    "build_model",
    "coil_spring_rate",
    "gravity_loads",
    "linear_parameters",
    "list_presets",
    "load",
    "load_model",
    "load_structure",
    "load_vehicle",
    "load_vehicle_or_structure",
    "lower",
    "make_channel",
    "parse_published",
    "parse_vehicle",
    "published_values",
    "read_vehicle_file",
    "template_structure",
    "unit_of",
]
