"""The docstrings are numpydoc, checked with numpydoc's own validation (a test dependency).

Every function the API reference lists, every public function of every public module and
subpackage (its ``__all__``) and every public method of their classes passes every check
numpydoc has, but for
a See Also section and an extended summary (optional): parameters documented in order and with
types, a return value described, a one-line summary in the imperative, sections in order, a
runnable example (the doctests run them). Every class documents its parameters or attributes
and has an example. Every function that raises an exception, itself or through the private
helpers of its module, names it (or a base of it) in its Raises section.
"""

from __future__ import annotations

import ast
import builtins
import functools
import inspect
import re
import textwrap
from pathlib import Path

import pytest

from icrgraph.errors import ArgumentError, MobilityError

validate = pytest.importorskip("numpydoc.validate")
API = Path(__file__).resolve().parents[1] / "docs" / "api.rst"
NAMES = ["icrgraph." + n for n in re.findall(r"^   (\S+)$", API.read_text(), re.M)]


def test_the_reference_lists_the_main_entry_points():
    for name in ("load", "icr_plan", "Robot", "analysis.analyze", "analysis.plan_path",
                 "plots.view", "model.JointKind"):
        assert f"icrgraph.{name}" in NAMES


@pytest.mark.parametrize("name", NAMES)
def test_every_entry_has_a_numpydoc_docstring(name):
    if inspect.isclass(validate.Validator._load_obj(name)):
        _assert_class_documented(name)
    else:
        _assert_documented(name)


# Optional sections: "See Also" and an extended summary.
OPTIONAL = {"SA01", "ES01"}


def _public(kind):
    """Every public object of ``kind`` (``inspect.isfunction``, ``inspect.isclass``): what each
    public module or subpackage lists in ``__all__`` and defines (a subpackage's private
    modules included)."""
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
            if kind(obj) and (obj.__module__ == module.__name__
                              or obj.__module__.startswith(module.__name__ + "._")):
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


def _assert_documented(name, inherits=False):
    """Every numpydoc check but the optional ones passes; with ``inherits``, a method without
    a docstring of its own passes if it inherits one (Sphinx shows the base's)."""
    obj = validate.Validator._load_obj(name)
    allowed = OPTIONAL | ({"GL08"} if inherits and inspect.getdoc(obj) else set())
    errors = [(c, m) for c, m in validate.validate(name)["errors"] if c not in allowed]
    assert not errors, (name, errors)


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
    _assert_documented(name)


@pytest.mark.parametrize("name", CLASSES)
def test_every_public_class_has_its_attributes_and_an_example(name):
    _assert_class_documented(name)


@pytest.mark.parametrize("name", ALL_METHODS)
def test_every_public_method_is_documented_with_an_example(name):
    _assert_documented(name, inherits=True)


def _raised(obj, seen=None):
    """The exception classes ``obj`` raises by name: in its own body (not its nested functions)
    and in the internal helpers it calls (private names, or functions of icrgraph's private
    modules that no public face exports), theirs in turn."""
    fn = inspect.unwrap(getattr(obj, "fget", obj))
    fn = getattr(fn, "__func__", fn)
    seen = set() if seen is None else seen
    tree = ast.parse(textwrap.dedent(inspect.getsource(fn))).body[0]
    names, helpers = set(), set()
    todo = list(ast.iter_child_nodes(tree))
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name):
                names.add(exc.id)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            helpers.add(node.func.id)
        todo.extend(ast.iter_child_nodes(node))
    found = {fn.__globals__.get(n, getattr(builtins, n, None)) for n in names}
    for name in helpers:
        helper = fn.__globals__.get(name)
        if inspect.isfunction(helper) and helper not in seen and _internal(name, helper):
            seen.add(helper)
            found |= _raised(helper, seen)
    # An abstract method's NotImplementedError is the base class's, not the user's.
    return {c for c in found if isinstance(c, type) and issubclass(c, Exception)
            and c is not NotImplementedError}


def _internal(name, fn):
    """Whether a function called by ``name`` is an internal helper, not public API."""
    if name.startswith("_"):
        return True
    module = fn.__module__ or ""
    return module.startswith("icrgraph.") and "._" in module and fn not in _public_objects()


@functools.cache
def _public_objects():
    return frozenset(validate.Validator._load_obj(n) for n in PUBLIC)


def _listed(obj):
    """The exception names a docstring's Raises section gives."""
    doc = validate.Validator(validate.get_doc_object(obj)).doc
    words = " ".join(f"{item.name} {item.type}" for item in doc["Raises"]).replace(",", " ")
    return {w.split(".")[-1].strip("`~:") for w in words.split()}


CALLABLES = sorted({n for n in NAMES + PUBLIC + ALL_METHODS
                    if not inspect.isclass(validate.Validator._load_obj(n))})


@pytest.mark.parametrize("name", CALLABLES)
def test_what_a_function_raises_is_in_its_raises_section(name):
    obj = validate.Validator._load_obj(name)
    listed = _listed(obj)
    missing = [c.__name__ for c in _raised(obj)
               if not any(base.__name__ in listed for base in c.__mro__)]
    assert not missing, (name, "raises", missing, "but its Raises section lists", listed)


def test_the_raises_check_finds_a_raise_and_a_missing_section():
    from icrgraph.geometry import join
    from icrgraph.robot._results import Evaluation

    assert _raised(Evaluation.state) == {ArgumentError}   # a ValueError
    assert _raised(join) == set()

    def documented_wrongly():
        """Do nothing.

        Raises
        ------
        MobilityError
            Never.
        """
        def inner():
            raise KeyError("x")          # a nested function's: not this one's
        raise ValueError("x")

    assert _raised(documented_wrongly) == {ValueError}
    assert _listed(documented_wrongly) == {"MobilityError"}

    def _helper():
        raise KeyError("x")

    def through_a_helper():
        """Do nothing."""
        _helper()

    through_a_helper.__globals__["_helper"] = _helper   # a helper of "its module"
    try:
        assert _raised(through_a_helper) == {KeyError}
    finally:
        del through_a_helper.__globals__["_helper"]
    # velocity_centres raises MobilityError only through the plan module's mobility_one_chain,
    # an internal helper of another module
    from icrgraph.icr import velocity_centres

    assert MobilityError in _raised(velocity_centres)
