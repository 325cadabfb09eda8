"""The examples in the docstrings run, as written, against the icrgraph being tested."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import icrgraph

MODULES = sorted(name for _, name, _ in pkgutil.walk_packages(icrgraph.__path__, "icrgraph.")
                 if not name.endswith("__main__"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples fail in {name}"


def test_the_package_has_examples():
    finder = doctest.DocTestFinder()
    examples = sum(len(test.examples) for name in MODULES
                   for test in finder.find(importlib.import_module(name)))
    assert examples > 40
