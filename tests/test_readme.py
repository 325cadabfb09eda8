"""The README's Python runs as written, and gives what its comments say.

Each line of its ``python`` blocks runs in one namespace, in order; where a line is an
expression whose comment starts with a Python literal (``# [1.334, 0.889], the paper's d``),
the value is compared with it (numbers to the digits written).
"""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def _blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def _literal(comment: str):
    """The literal a comment starts with (after a short label such as ``R:``), or None."""
    text = re.sub(r"^[A-Za-z*]+:\s*", "", comment.strip())
    for end in range(len(text), 0, -1):
        if text[:end].rstrip().endswith(","):   # "[1, 2], the d": the list, not a tuple of it
            continue
        try:
            return ast.literal_eval(text[:end])
        except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
            continue
    return None


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return tuple(_plain(v) for v in value)
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _close(found, said) -> bool:
    if isinstance(said, (list, tuple)):
        return (isinstance(found, (list, tuple)) and len(found) == len(said)
                and all(_close(f, s) for f, s in zip(found, said, strict=True)))
    if isinstance(said, float):
        digits = len(repr(said).split(".")[1]) if "." in repr(said) else 0
        return isinstance(found, (int, float)) and math.isclose(
            found, said, abs_tol=0.6 * 10 ** -digits)
    return found == said


def test_the_readme_has_python_to_run():
    assert _blocks() and "import icrgraph" in _blocks()[0]


def test_the_readmes_python_runs_and_says_true():
    namespace: dict = {}
    checked = 0
    for block in _blocks():
        for line in block.splitlines():
            code, _, comment = line.partition("  # ")
            if not code.strip():
                continue
            tree = ast.parse(code)
            if len(tree.body) == 1 and isinstance(tree.body[0], ast.Expr):
                value = eval(compile(ast.Expression(tree.body[0].value), "README", "eval"),
                             namespace)
                said = _literal(comment) if comment else None
                if said is not None:
                    assert _close(_plain(value), said), (line, _plain(value))
                    checked += 1
            else:
                exec(compile(tree, "README", "exec"), namespace)
    assert checked >= 6   # the values the README states are checked, not only run


@pytest.mark.parametrize("said, expected", [("[1.334, 0.889], the paper's d", [1.334, 0.889]),
                                            ("R: [9.334, 8.223]", [9.334, 8.223]),
                                            ("1 (actuation redundancy: 0)", 1),
                                            ("topology only, reusable", None)])
def test_a_comments_literal_is_read(said, expected):
    assert _literal(said) == expected
