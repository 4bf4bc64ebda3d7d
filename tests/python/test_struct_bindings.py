"""The plain structs of activeseat._core (bound with the one helper, bindings/binding_util.hpp
Struct<T>): every field documented, a repr listing the fields, copy.deepcopy an independent copy."""

import copy
import math

import pytest

from activeseat import _core


def _structs():
    """Every class of _core bound as a plain struct (the helper gives each one __deepcopy__)."""
    return sorted(
        (
            obj
            for obj in vars(_core).values()
            if isinstance(obj, type) and "__deepcopy__" in vars(obj)
        ),
        key=lambda c: c.__name__,
    )


def _fields(cls):
    """The bound fields (data descriptors) in binding order."""
    return [name for name, attr in vars(cls).items() if isinstance(attr, property)]


def _default(cls):
    try:
        return cls()
    except TypeError:  # results: no Python constructor
        return None


STRUCTS = _structs()
DEFAULTS = [c for c in STRUCTS if _default(c) is not None]
# Structs whose repr deliberately says less than every field (kept from before the helper).
CUSTOM_REPR = {
    "CertificationResult",
    "ControllerDesign",
    "FitParameter",
    "Interval",
    "Iso7096ClassSpec",
    "PlantParams",
    "SteppedSineResult",
    "SynthesisMargin",
    "SynthesisResult",
}


def test_the_helper_binds_the_plain_structs():
    names = {c.__name__ for c in STRUCTS}
    for expected in (
        "PlantParams",
        "DesignSpec",
        "SimulationOptions",
        "ControllerFile",
        "FitResultData",
    ):
        assert expected in names
    assert len(DEFAULTS) >= 40


@pytest.mark.parametrize("cls", STRUCTS, ids=lambda c: c.__name__)
def test_every_field_has_a_docstring(cls):
    fields = _fields(cls)
    assert fields, f"{cls.__name__} binds no field"
    undocumented = [f for f in fields if not (vars(cls)[f].__doc__ or "").strip()]
    assert not undocumented, f"{cls.__name__}: fields without a docstring: {undocumented}"


@pytest.mark.parametrize("cls", DEFAULTS, ids=lambda c: c.__name__)
def test_repr_lists_every_field_in_order(cls):
    if cls.__name__ in CUSTOM_REPR:
        pytest.skip("custom repr")
    text = repr(cls())
    assert text.startswith(cls.__name__ + "(") and text.endswith(")")
    # Each field, searched after the previous one, as "(name=" or ", name=".
    position = 0
    for name in _fields(cls):
        found = [
            p
            for p in (text.find(f"({name}=", position), text.find(f", {name}=", position))
            if p >= 0
        ]
        assert found, f"{name}= not after position {position} in {text}"
        position = min(found) + 1


def test_repr_of_nested_structs_and_eigen_vectors():
    options = _core.SimulationOptions()
    assert "delay=DelayProfile(kind=" in repr(options)
    spec = repr(_core.DesignSpec())
    # Eigen vectors print as a compact list, not a multi-line numpy repr.
    assert "\n" not in spec
    scaling = list(_core.DesignSpec().state_scaling)
    assert f"state_scaling={scaling!r}" in spec


def _mutable_field(obj):
    """A read-write scalar field of obj and a value different from its current one (None if the
    struct has no such field)."""
    for name, attr in vars(type(obj)).items():
        if not isinstance(attr, property) or attr.fset is None:
            continue
        value = getattr(obj, name)
        if type(value) is bool:
            return name, not value
        if type(value) is int:
            return name, value + 1
        if type(value) is float:
            return name, value + 1.0 if math.isfinite(value) else 1.0
    return None


@pytest.mark.parametrize("cls", DEFAULTS, ids=lambda c: c.__name__)
def test_deepcopy_is_an_equal_independent_object(cls):
    original = cls()
    for clone in (copy.deepcopy(original), copy.copy(original)):
        assert type(clone) is cls and clone is not original
        assert repr(clone) == repr(original)
        change = _mutable_field(clone)
        if change is None:
            continue
        name, value = change
        before = repr(original)
        setattr(clone, name, value)
        assert getattr(clone, name) == value
        assert repr(original) == before
        assert getattr(original, name) != value
