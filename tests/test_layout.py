"""The package's layout: layers in the order of the data flow, no import cycle, small modules.

Read from the source with ``ast`` (every import counts, at module level or inside a function,
and under ``TYPE_CHECKING``), so that a cycle closed by a late import is found too.
"""

from __future__ import annotations

import ast
import importlib
import sys
import warnings
from pathlib import Path

import networkx as nx
import pytest

import icrgraph
from icrgraph._moved import MOVED

PACKAGE = Path(icrgraph.__file__).resolve().parent
# Bottom to top: each layer imports only layers before it (the root helpers first).
LAYERS = ["root", "backend", "model", "structure", "icr", "kinematics", "robot", "analysis",
          "plots", "top"]
ROOT_HELPERS = {"errors", "geometry", "measures", "_report", "_files", "_graphs", "_moved", "_memo",
                "_types", "_delegation"}
TOP = {"cli", "bench", "_warm", "__main__", "__init__"}
MAX_LINES = 800


def _name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_name(p): p for p in PACKAGE.rglob("*.py")}


def _imports(name: str) -> set[str]:
    """Every module of icrgraph that module ``name`` imports, anywhere in its text."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets: list[str] = []
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [module] + [f"{module}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        found |= {t for t in targets if t in MODULES and t not in (name, "icrgraph")}
    return found


GRAPH = nx.DiGraph([(a, b) for a in MODULES for b in _imports(a)])


def _layer(name: str) -> str:
    parts = name.split(".")
    if len(parts) == 1 or parts[1] in TOP:
        return "top"
    if len(parts) == 2 and parts[1] in ROOT_HELPERS:
        return "root"
    return parts[1]


def test_every_module_is_in_a_layer():
    assert {_layer(m) for m in MODULES} <= set(LAYERS), sorted(
        m for m in MODULES if _layer(m) not in LAYERS)


def test_no_module_imports_another_in_a_loop():
    cycles = [sorted(c) for c in nx.strongly_connected_components(GRAPH) if len(c) > 1]
    assert not cycles


def test_each_layer_imports_only_the_layers_below_it():
    upward = [(a, b) for a, b in GRAPH.edges
              if LAYERS.index(_layer(b)) > LAYERS.index(_layer(a))
              and not a.endswith("__init__") and MODULES[a].name != "__init__.py"]
    assert not upward


def test_the_check_sees_an_import_inside_a_function():
    # _warm imports the robot inside warm() only, a command the centres inside itself
    tree = ast.parse(MODULES["icrgraph._warm"].read_text())
    assert not any(isinstance(n, ast.ImportFrom) and "robot" in (n.module or "")
                   for n in tree.body)
    assert "icrgraph.robot._robot" in _imports("icrgraph._warm")
    assert any(b.startswith("icrgraph.icr.") for b in _imports("icrgraph.cli._centres"))


def test_no_module_is_over_the_limit():
    sizes = {name: len(path.read_text().splitlines()) for name, path in MODULES.items()}
    assert not {n: s for n, s in sizes.items() if s > MAX_LINES}


@pytest.mark.parametrize("old", sorted(MOVED))
def test_a_moved_module_still_imports_with_a_warning_naming_its_home(old):
    sys.modules.pop(f"icrgraph.{old}", None)   # (as a fresh process: an earlier use warned)
    with pytest.warns(DeprecationWarning, match=MOVED[old].replace(".", r"\.")):
        module = importlib.import_module(f"icrgraph.{old}")
    assert module is importlib.import_module(MOVED[old])
    assert module.__spec__.name == MOVED[old]   # the module keeps its own spec


def test_the_public_names_import_from_the_top_and_from_their_subpackage():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in icrgraph.__all__:
            value = getattr(icrgraph, name)
            if callable(value) or isinstance(value, type(icrgraph)):
                module = getattr(value, "__module__", None) or value.__name__
                assert module.startswith("icrgraph"), name
    assert icrgraph.analysis.analyze is icrgraph.analyze
    assert icrgraph.model.Mechanism is icrgraph.Mechanism


BUILT_IN_ERRORS = {"ValueError", "KeyError", "TypeError", "RuntimeError", "AttributeError",
                   "IndexError", "LookupError", "OSError", "StopIteration"}


def test_every_exception_class_is_in_errors_and_no_built_in_is_raised():
    classes, raised = [], []
    for name, path in MODULES.items():
        if name == "icrgraph.backend._kernels":   # numba source: no icrgraph classes in it
            continue
        tree = ast.parse(path.read_text())
        # a module's __getattr__ must raise AttributeError: Python's protocol, not a choice
        protocol = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef)
                    and f.name == "__getattr__" for n in ast.walk(f)}
        for node in ast.walk(tree):
            if id(node) in protocol:
                continue
            if isinstance(node, ast.ClassDef) and name != "icrgraph.errors" and any(
                    getattr(b, "id", "").endswith(("Error", "Exception")) for b in node.bases):
                classes.append(f"{name}.{node.name}")
            if isinstance(node, ast.Raise) and node.exc is not None:
                exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
                if getattr(exc, "id", None) in BUILT_IN_ERRORS:
                    raised.append(f"{name}:{node.lineno} {exc.id}")
    assert not classes
    assert not raised


def test_the_renamed_public_names_still_work_with_a_warning():
    import icrgraph.measures as measures

    with pytest.warns(DeprecationWarning, match="DEFAULT_MEASURE"):
        assert measures.DEFAULT_MAXIMISE == measures.DEFAULT_MEASURE == icrgraph.DEFAULT_MEASURE
    with pytest.warns(DeprecationWarning, match="fit_for_maximizing"):
        assert measures.fit_for_maximising is measures.fit_for_maximizing


MAX_FUNCTION_LINES = 100


def test_no_function_is_over_a_hundred_lines():
    long = []
    for name, path in MODULES.items():
        if name == "icrgraph.backend._kernels":   # numba's flat loops: see pyproject's C901
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                first = node.body[0]
                documented = (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
                              and isinstance(first.value.value, str))
                start = first.end_lineno + 1 if documented else first.lineno
                if node.end_lineno - start + 1 > MAX_FUNCTION_LINES:
                    long.append(f"{name}.{node.name}")
    assert not long


def test_the_planners_have_their_own_name():
    import icrgraph.analysis as analysis

    assert analysis.PLANNERS[-2:] == ("dp", "jacobian")
    assert icrgraph.METHODS != analysis.PLANNERS   # how a centre is found: another vocabulary
    with pytest.warns(DeprecationWarning, match="PLANNERS"):
        assert analysis.METHODS == analysis.PLANNERS


def test_a_kernel_is_the_backends_compiled_function_only():
    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    assert type(robot.trace).__name__ == "CentreTrace"
    with pytest.warns(DeprecationWarning, match="Robot.trace"):
        assert robot.kernel is robot.trace
    with pytest.warns(DeprecationWarning, match="CentreTrace"):
        assert icrgraph.icr.CentreKernel is icrgraph.icr.CentreTrace


def _frozen_classes():
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ClassDef) and any(
                    isinstance(d, ast.Call) and any(k.arg == "frozen" for k in d.keywords)
                    for d in node.decorator_list):
                yield name, node


def test_an_immutable_class_keeps_its_memos_in_a_declared_field_not_its_dict():
    cached = [f"{name}.{cls.name}.{f.name}" for name, cls in _frozen_classes()
              for f in cls.body if isinstance(f, ast.FunctionDef)
              and any(getattr(d, "id", None) == "cached_property" for d in f.decorator_list)]
    assert not cached   # functools.cached_property writes into __dict__: icrgraph._memo.memo
    peeks = [name for name, path in MODULES.items() if name != "icrgraph._memo"
             and "__dict__" in path.read_text()]
    assert not peeks


def test_after_use_the_immutable_objects_hold_only_their_fields():
    import dataclasses

    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    found = icrgraph.analyze(robot)
    _ = found.arcs, found.legs, found.inverse
    plan = robot.singularity.plans[0]
    plan.evaluate(robot.mechanism.points)
    _ = plan.symbolic(), plan.needed_for([plan.chain.pair_of(1, 7)]), plan.chain.body_pairs
    for obj in (robot.mechanism, plan, plan.chain, found):
        fields = {f.name for f in dataclasses.fields(obj)}
        assert set(vars(obj)) <= fields, type(obj).__name__
        assert obj._memo   # the values were kept, where declared


def test_no_module_imports_a_private_name_of_another():
    private = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("icrgraph"):
                private += [f"{name}: {node.module}.{a.name}" for a in node.names
                            if a.name.startswith("_") and not a.name.startswith("__")]
    assert not private
