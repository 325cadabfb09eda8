"""The docstrings are numpydoc: every function the API reference lists, and every public
function of every module (its ``__all__``), documents its parameters and what it returns and
has a runnable example (the doctests run them); every class of the reference documents its
parameters or attributes and has an example. Checked with numpydoc's own validation (a test
dependency)."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

validate = pytest.importorskip("numpydoc.validate")
API = Path(__file__).resolve().parents[1] / "docs" / "api.rst"
NAMES = ["icrgraph." + n for n in re.findall(r"^   (\S+)$", API.read_text(), re.M)]


def test_the_reference_lists_the_main_entry_points():
    for name in ("load", "icr_plan", "Robot", "avoidance.analyze", "planning.plan_path",
                 "viewer.view", "joints.JointKind"):
        assert f"icrgraph.{name}" in NAMES


@pytest.mark.parametrize("name", NAMES)
def test_every_entry_has_a_numpydoc_docstring(name):
    if inspect.isclass(validate.Validator._load_obj(name)):
        _assert_class_documented(name)
    else:
        _assert_documented(name, {"PR01", "PR02", "RT01", "EX01", "GL08"})


def _public(kind):
    """Every public object of ``kind`` (``inspect.isfunction``, ``inspect.isclass``) of every
    module: its ``__all__``, defined there."""
    import importlib
    import pkgutil

    import icrgraph

    found = []
    for info in pkgutil.iter_modules(icrgraph.__path__):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"icrgraph.{info.name}")
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            if kind(obj) and obj.__module__ == module.__name__:
                found.append(f"icrgraph.{info.name}.{name}")
    return found


def _methods(classes):
    """The public methods (not properties) each of ``classes`` defines."""
    out = []
    for name in classes:
        cls = validate.Validator._load_obj(name)
        for attr, value in vars(cls).items():
            if attr.startswith("_") or isinstance(value, property):
                continue
            if callable(getattr(value, "__func__", value)):
                out.append(f"{name}.{attr}")
    return out


def _assert_documented(name, codes):
    found = validate.validate(name)
    missing = {code for code, _ in found["errors"]} & codes
    assert not missing, (name, [m for c, m in found["errors"] if c in missing])


def _assert_class_documented(name):
    """A class has an example, and its parameters or attributes documented."""
    codes = {code for code, _ in validate.validate(name)["errors"]}
    assert "EX01" not in codes, (name, "no example")
    doc = validate.Validator(validate.get_doc_object(validate.Validator._load_obj(name))).doc
    assert doc["Parameters"] or doc["Attributes"] or "PR01" not in codes, name


PUBLIC = _public(inspect.isfunction)
CLASSES = _public(inspect.isclass)
ALL_METHODS = _methods(CLASSES)


def test_there_are_public_functions_classes_and_methods_to_check():
    assert len(PUBLIC) > 60 and len(CLASSES) > 50 and len(ALL_METHODS) > 150
    for main in ("model.Mechanism", "icr.ICRPlan", "icr.Centres", "robot.Robot",
                 "kinematics.PositionModel"):
        assert f"icrgraph.{main}" in CLASSES


@pytest.mark.parametrize("name", PUBLIC)
def test_every_public_function_documents_its_parameters_returns_and_an_example(name):
    _assert_documented(name, {"PR01", "PR02", "RT01", "EX01", "GL08"})


@pytest.mark.parametrize("name", CLASSES)
def test_every_public_class_has_its_attributes_and_an_example(name):
    _assert_class_documented(name)


@pytest.mark.parametrize("name", ALL_METHODS)
def test_every_public_method_is_documented_with_an_example(name):
    _assert_documented(name, {"PR01", "PR02", "RT01", "EX01"})
