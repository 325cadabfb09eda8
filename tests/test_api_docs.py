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
    obj = validate.Validator._load_obj(name)
    found = validate.validate(name)
    codes = {code for code, _ in found["errors"]}
    if inspect.isclass(obj):
        doc = validate.Validator(validate.get_doc_object(obj))
        assert doc.doc["Parameters"] or doc.doc["Attributes"] or not codes & {"PR01"}, name
        assert "EX01" not in codes, (name, "no example")
        return
    missing = codes & {"PR01", "PR02", "RT01", "EX01", "GL08"}
    assert not missing, (name, [m for c, m in found["errors"] if c in missing])


def _public_functions():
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
            if inspect.isfunction(obj) and obj.__module__ == module.__name__:
                found.append(f"icrgraph.{info.name}.{name}")
    return found


PUBLIC = _public_functions()


def test_there_are_public_functions_to_check():
    assert len(PUBLIC) > 60


@pytest.mark.parametrize("name", PUBLIC)
def test_every_public_function_documents_its_parameters_returns_and_an_example(name):
    found = validate.validate(name)
    missing = {code for code, _ in found["errors"]} & {"PR01", "PR02", "RT01", "EX01", "GL08"}
    assert not missing, (name, [m for c, m in found["errors"] if c in missing])


def _methods(*classes):
    out = []
    for name in classes:
        cls = validate.Validator._load_obj(name)
        for attr, value in vars(cls).items():
            if attr.startswith("_") or isinstance(value, property):
                continue
            if callable(getattr(value, "__func__", value)):
                out.append(f"{name}.{attr}")
    return out


METHODS = _methods("icrgraph.model.Mechanism", "icrgraph.icr.ICRPlan", "icrgraph.icr.Centres",
                   "icrgraph.robot.Robot", "icrgraph.kinematics.PositionModel")


@pytest.mark.parametrize("name", METHODS)
def test_the_main_classes_methods_are_documented_with_examples(name):
    found = validate.validate(name)
    missing = {code for code, _ in found["errors"]} & {"PR01", "PR02", "RT01", "EX01"}
    assert not missing, (name, [m for c, m in found["errors"] if c in missing])


def _public_classes():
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
            if inspect.isclass(obj) and obj.__module__ == module.__name__:
                found.append(f"icrgraph.{info.name}.{name}")
    return found


CLASSES = _public_classes()


@pytest.mark.parametrize("name", CLASSES)
def test_every_public_class_has_its_attributes_and_an_example(name):
    found = validate.validate(name)
    assert "EX01" not in {code for code, _ in found["errors"]}, name
    doc = validate.Validator(validate.get_doc_object(validate.Validator._load_obj(name))).doc
    codes = {code for code, _ in found["errors"]}
    assert doc["Parameters"] or doc["Attributes"] or "PR01" not in codes, name


def _all_methods():
    out = []
    for name in CLASSES:
        cls = validate.Validator._load_obj(name)
        for attr, value in vars(cls).items():
            if attr.startswith("_") or isinstance(value, property):
                continue
            if callable(getattr(value, "__func__", value)):
                out.append(f"{name}.{attr}")
    return out


ALL_METHODS = _all_methods()


@pytest.mark.parametrize("name", ALL_METHODS)
def test_every_public_method_is_documented_with_an_example(name):
    found = validate.validate(name)
    missing = {code for code, _ in found["errors"]} & {"PR01", "PR02", "RT01", "EX01"}
    assert not missing, (name, [m for c, m in found["errors"] if c in missing])
