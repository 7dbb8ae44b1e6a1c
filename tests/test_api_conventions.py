"""The public API follows docs/conventions.md: a walk over every public name.

Public: the names in the ``__all__`` of ``ridelab`` and of its public subpackages and
modules. A *result* is a ridelab class that a public function returns and that is not a
description of a model, a road or an input (those are built, not computed).
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import typing

import numpy as np
import pytest

import ridelab
from ridelab._compat import renamed

MODULES = (
    "ridelab",
    "ridelab.models",
    "ridelab.roads",
    "ridelab.standards.iso_2631_1",
    "ridelab.standards.iso_8608",
    "ridelab.symbolic",
    "ridelab.design",
    "ridelab.report",
    "ridelab.plotting",
)

#: Classes that describe what is analysed (models, roads, inputs, specs, errors): built by
#: the user or a loader, not results of an analysis.
DESCRIPTIONS = {
    "AntiRollBar",
    "AsymmetricDamper",
    "Body",
    "Bump",
    "BumpStop",
    "Channel",
    "Coil",
    "Connection",
    "Corner",
    "DiscreteSystem",
    "DisplacementInputSystem",
    "Eigenvalue",
    "Element",
    "FirstOrderForm",
    "FrfPoint",
    "Inertia",
    "IsoRoad",
    "LinearModel",
    "LinearStack",
    "Mode",
    "Output",
    "PiecewiseDamper",
    "Point",
    "Pothole",
    "Profile",
    "ProgressiveSpring",
    "Published",
    "PublishedValue",
    "Quantity",
    "Ramp",
    "RandomRoad",
    "RigidBody",
    "RoadFunction",
    "RoadInput",
    "RoadPoint",
    "RoadProfile",
    "RoughnessSpectrum",
    "Sine",
    "StateSpace",
    "Step",
    "Structure",
    "SweepSpec",
    "TemplateSpec",
    "TireLiftOff",
    "TrackPair",
    "Unknown",
    "Vehicle",
    "Weighting",
}


def public_objects() -> dict[str, object]:
    found: dict[str, object] = {}
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                found.setdefault(f"{module_name}.{name}", obj)
    return found


PUBLIC = public_objects()
FUNCTIONS = {k: v for k, v in PUBLIC.items() if inspect.isfunction(v)}
CLASSES = {
    k: v
    for k, v in PUBLIC.items()
    if inspect.isclass(v) and v.__module__.startswith("ridelab") and not issubclass(v, Exception)
}


def hints(function: object) -> dict[str, object]:
    module = importlib.import_module(function.__module__)
    return typing.get_type_hints(function, vars(module))


def returned_classes(annotation: object) -> set[type]:
    """The ridelab classes an annotation names (through unions and containers)."""
    if inspect.isclass(annotation):
        return {annotation} if annotation.__module__.startswith("ridelab") else set()
    return set().union(*(returned_classes(a) for a in typing.get_args(annotation)))


def methods(cls: type) -> dict[str, object]:
    return {
        name: member
        for name, member in vars(cls).items()
        if inspect.isfunction(member) and not name.startswith("_")
    }


def test_the_walk_sees_the_api():
    # a walk that sees nothing checks nothing
    assert "ridelab.frequency_response" in FUNCTIONS
    assert "ridelab.FrequencyResponse" in CLASSES
    assert len(FUNCTIONS) > 60 and len(CLASSES) > 60


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_public_function_has_a_return_annotation(name):
    assert "return" in FUNCTIONS[name].__annotations__, f"{name} has no return annotation"


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_every_public_method_has_a_return_annotation(name):
    missing = [m for m, f in methods(CLASSES[name]).items() if "return" not in f.__annotations__]
    assert not missing, f"{name}: {missing} have no return annotation"


def is_anonymous_tuple(annotation: object) -> bool:
    """A tuple of fixed, different items (``tuple[X, ...]`` is a sequence, allowed)."""
    origin = typing.get_origin(annotation)
    if origin is tuple:
        args = typing.get_args(annotation)
        return not (len(args) == 2 and args[1] is Ellipsis)
    return any(is_anonymous_tuple(a) for a in typing.get_args(annotation))


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_no_public_function_returns_a_tuple(name):
    annotation = hints(FUNCTIONS[name]).get("return")
    assert not is_anonymous_tuple(annotation), f"{name} returns {annotation}"


def results() -> dict[str, type]:
    found: dict[str, type] = {}
    for function in FUNCTIONS.values():
        for cls in returned_classes(hints(function).get("return")):
            if cls.__name__ not in DESCRIPTIONS and not issubclass(cls, Exception):
                found.setdefault(cls.__name__, cls)
    return found


RESULTS = results()


def test_the_results_include_the_analyses():
    for name in ("FrequencyResponse", "ModalAnalysis", "SimulationResult", "RideMetrics"):
        assert name in RESULTS


@pytest.mark.parametrize("name", sorted(RESULTS))
def test_every_result_is_a_frozen_dataclass_with_to_dataframe(name):
    cls = RESULTS[name]
    assert dataclasses.is_dataclass(cls), f"{name} is not a dataclass"
    assert cls.__dataclass_params__.frozen, f"{name} is not frozen"
    assert callable(getattr(cls, "to_dataframe", None)), f"{name} has no to_dataframe"


NUMERIC = (float, int, complex, np.ndarray)


def is_numeric(annotation: object) -> bool:
    if annotation in NUMERIC:
        return True
    if typing.get_origin(annotation) is np.ndarray or "NDArray" in str(annotation):
        return True
    return any(is_numeric(a) for a in typing.get_args(annotation))


def frequency_names(cls: type) -> list[str]:
    """Numeric fields and properties whose name says frequency, without its unit."""
    names = []
    module = importlib.import_module(cls.__module__)
    for field in dataclasses.fields(cls) if dataclasses.is_dataclass(cls) else ():
        annotation = typing.get_type_hints(cls, vars(module)).get(field.name)
        if is_numeric(annotation):
            names.append(field.name)
    for name, member in vars(cls).items():
        if isinstance(member, property):
            annotation = typing.get_type_hints(member.fget, vars(module)).get("return")
            if is_numeric(annotation):
                names.append(name)
    wrong = []
    for name in names:
        if ("frequency" in name or "omega" in name) and not (
            name == "omega" or name.endswith(("_hz", "_rad_s"))
        ):
            wrong.append(name)
    return wrong


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_frequencies_carry_their_unit_in_the_name(name):
    wrong = frequency_names(CLASSES[name])
    assert not wrong, f"{name}: {wrong} do not say rad/s (omega, _rad_s) or Hz (_hz)"


def test_renamed_names_are_not_counted_as_attributes():
    # the former names live on as `renamed` descriptors, not as fields or properties
    assert isinstance(vars(ridelab.UndampedMode)["frequency"], renamed)
    assert frequency_names(ridelab.UndampedMode) == []


def test_the_frequency_rule_can_fail():
    @dataclasses.dataclass(frozen=True)
    class Bad:
        natural_frequency: float
        frequency_hz: float

    assert frequency_names(Bad) == ["natural_frequency"]
    assert is_anonymous_tuple(tuple[float, float])
    assert not is_anonymous_tuple(tuple[float, ...])
