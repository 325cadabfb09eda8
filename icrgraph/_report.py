"""Reporting numbers, never NaN or Infinity, in text, JSON and notebook HTML tables.

A quantity that is undefined (or infinite) is reported in words in text output and as
``null`` in JSON, with the reason beside it in an ``"undefined"`` mapping from the key's path
to the reason. :func:`dumps` is the one way JSON leaves icrgraph: it refuses to write a bare
``NaN`` or ``Infinity``; any that a caller missed is written as ``null`` and its path listed
under ``"undefined"`` with what it was.

Examples
--------
>>> undefined = {}
>>> number(float("nan"), "d", "no centre moves", undefined)
>>> undefined
{'d': 'no centre moves'}
>>> print(dumps({"a": 1.5, "b": float("inf")}))
{
  "a": 1.5,
  "b": null,
  "undefined": {
    "b": "infinite"
  }
}
>>> text(-0.0), text(2.50000001), text(float("nan"), "no centre moves")
('0', '2.5', 'undefined (no centre moves)')
"""

from __future__ import annotations

import html
import importlib
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from icrgraph.errors import InternalError

__all__ = [
    "DRAWINGS",
    "clean",
    "csv_text",
    "drawing",
    "dumps",
    "html_table",
    "latex_text",
    "names_text",
    "number",
    "point_text",
    "progress",
    "text",
    "yaml_lines",
]

#: The function that draws each kind of object a notebook shows as a picture (``_repr_svg_``),
#: as ``"module:function"``. Resolved when the picture is shown, so that the model, which sits
#: below the plots layer, shows a drawing of that layer without importing it.
DRAWINGS = {"mechanism": "icrgraph.plots:svg"}


def number(value: Any, key: str, reason: str, undefined: dict[str, str]) -> float | None:
    """Return ``value`` as a float, or None with ``reason`` recorded.

    The reason is recorded under ``key`` in ``undefined`` when the value is not a finite number.

    Parameters
    ----------
    value : object
        A number.
    key : str
        Where it goes.
    reason : str
        Why it would be undefined.
    undefined : dict
        Filled with ``key: reason`` where the number is not finite.

    Returns
    -------
    float or None
        The number, or None where it is not finite.

    Examples
    --------
    >>> undefined = {}
    >>> number(float("inf"), "d", "the centres coincide", undefined), undefined
    (None, {'d': 'the centres coincide'})
    """
    value = float(value)
    if math.isfinite(value):
        return value
    undefined[key] = reason or ("infinite" if math.isinf(value) else "undefined")
    return None


def clean(data: Any, undefined: dict[str, str] | None = None, path: str = "") -> Any:
    """Return plain JSON-able data from ``data``, every non-finite float replaced by None.

    Numpy scalars and arrays included; the path of each replaced value is recorded in ``undefined``.

    Parameters
    ----------
    data : object
        Plain data (dicts, lists, numbers, arrays).
    undefined : dict, optional
        Filled with the path and reason of every number left undefined.
    path : str
        Where ``data`` is, for those paths.

    Returns
    -------
    object
        The same data, JSON-safe: NaN and infinities as null.

    Examples
    --------
    >>> undefined = {}
    >>> clean({"x": [1.0, float("nan")]}, undefined), undefined
    ({'x': [1.0, None]}, {'x[1]': 'not a number'})
    """
    undefined = {} if undefined is None else undefined
    if isinstance(data, Mapping):
        return {str(k): clean(v, undefined, f"{path}.{k}" if path else str(k))
                for k, v in data.items()}
    if isinstance(data, list | tuple | np.ndarray):
        return [clean(v, undefined, f"{path}[{i}]") for i, v in enumerate(list(data))]
    if isinstance(data, bool | np.bool_):
        return bool(data)
    if isinstance(data, int | np.integer):
        return int(data)
    if isinstance(data, float | np.floating):
        value = float(data)
        if math.isfinite(value):
            return value
        undefined.setdefault(path, "infinite" if math.isinf(value) else "not a number")
        return None
    return data


def dumps(data: Any) -> str:
    """Write ``data`` as strict JSON (two-space indent): no NaN, no Infinity.

    Non-finite values a caller left in become null, their paths listed under ``"undefined"``.

    Parameters
    ----------
    data : object
        Plain data.

    Returns
    -------
    str
        Strict JSON text (no NaN or Infinity).

    Examples
    --------
    >>> print(dumps({"x": 1.5}))
    {
      "x": 1.5
    }
    """
    found: dict[str, str] = {}
    cleaned = clean(data, found)
    if found:
        if not isinstance(cleaned, dict):
            cleaned = {"value": cleaned}
        given = dict(cleaned.get("undefined") or {})
        given.update({k: v for k, v in found.items() if k not in given})
        cleaned["undefined"] = given
    return json.dumps(cleaned, indent=2, allow_nan=False, ensure_ascii=False)


def text(value: Any, reason: str = "", digits: int = 6) -> str:
    """Return a number as the command line prints it.

    ``digits`` decimals with trailing zeros dropped, never ``-0``; an undefined or infinite value in
    words, with ``reason``.

    Parameters
    ----------
    value : object
        A number.
    reason : str
        Said in words where the number is undefined.
    digits : int
        Significant digits.

    Returns
    -------
    str
        The number as the command line prints it (no -0).

    Examples
    --------
    >>> text(-0.0), text(1 / 3), text(float("nan"), "no centre")
    ('0', '0.333333', 'undefined (no centre)')
    """
    value = float(value)
    if math.isnan(value):
        return "undefined" + (f" ({reason})" if reason else "")
    if math.isinf(value):
        return ("infinite" if value > 0 else "-infinite") + (f" ({reason})" if reason else "")
    out = f"{value:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if out in ("-0", "") else out


def progress(done: int, total: int, label: str, *, always: bool = False) -> None:
    """Draw a progress bar on standard error, where it is a terminal (or ``always``).

    Parameters
    ----------
    done, total : int
        How far along.
    label : str
        What is being done.
    always : bool
        Show it even when standard error is not a terminal.

    Examples
    --------
    >>> progress(1, 2, "map")              # quiet: standard error is not a terminal
    """
    import sys

    if total > 0 and (always or sys.stderr.isatty()):
        bar = "#" * int(30 * done / total)
        sys.stderr.write(f"\r{label} [{bar:<30}] {done}/{total}")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def names_text(names: Sequence[str], most: int = 12) -> str:
    """Return names joined by commas, the middle of a long list left out and counted.

    Parameters
    ----------
    names : sequence of str
        The names.
    most : int
        The most names written in full; a longer list keeps its first ``most - 1`` and its
        last.

    Returns
    -------
    str
        The list as a reader scans it.

    Examples
    --------
    >>> names_text(["a", "b", "c"])
    'a, b, c'
    >>> names_text([f"d{i}" for i in range(500)], most=4)
    'd0, d1, d2, … (496 more) …, d499'
    """
    if len(names) <= most:
        return ", ".join(names)
    head = ", ".join(names[: most - 1])
    return f"{head}, … ({len(names) - most} more) …, {names[-1]}"


def point_text(h: Any) -> str:
    """Return a homogeneous point as users read it.

    ``(x, y)``, a direction at infinity, or undefined.

    Parameters
    ----------
    h : array_like, shape (3,)
        A homogeneous point.

    Returns
    -------
    str
        ``(x, y)``, or ``at infinity, direction (dx, dy)``, or ``undefined``.

    Examples
    --------
    >>> point_text((1.5, 2.0, 1.0)), point_text((0.0, 1.0, 0.0))
    ('(1.5, 2)', 'at infinity, direction (0, 1)')
    """
    if any(math.isnan(v) for v in h):
        return "undefined"
    if h[2] == 0:
        return f"at infinity, direction ({text(h[0])}, {text(h[1])})"
    return f"({text(h[0])}, {text(h[1])})"


_LATEX = {"\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "&": r"\&",
          "#": r"\#", "^": r"\textasciicircum{}", "_": r"\_", "%": r"\%",
          "~": r"\textasciitilde{}"}


def latex_text(name: str) -> str:
    r"""Return ``name`` as LaTeX text: its special characters written as themselves.

    A joint named ``\input{x}`` then prints, and runs nothing.

    Parameters
    ----------
    name : str
        A name from a file.

    Returns
    -------
    str
        The name, escaped for LaTeX's text mode.

    Examples
    --------
    >>> print(latex_text(r"P_1 \input{x}"))
    P\_1 \textbackslash{}input\{x\}
    """
    return "".join(_LATEX.get(c, c) for c in name)


def yaml_lines(data: Any, indent: int = 0) -> Iterator[str]:
    r"""Write plain data as YAML, line by line, in constant memory.

    For the large files icrgraph writes (a plan of 200,000 samples): mappings and lists in
    block style, a mapping of scalars (a sample's row) or a list of scalars on one line in
    flow style. Strings and keys are double-quoted (JSON's escapes are YAML's), floats keep a
    dot or an exponent so that YAML 1.1 reads them back as floats, and NaN or infinities are
    refused (clean the data first: they are null with a reason).

    Parameters
    ----------
    data : object
        Plain data: dicts, lists, strings, numbers, booleans, None.
    indent : int
        The indentation of the top level.

    Yields
    ------
    str
        Each line, without its newline.

    Examples
    --------
    >>> import yaml
    >>> data = {"a": 1, "rows": [{"x": 1e-05, "y": None}], "name": "P1: 'x'"}
    >>> print("\n".join(yaml_lines(data)))
    "a": 1
    "rows":
    - {"x": 1.0e-05, "y": null}
    "name": "P1: 'x'"
    >>> yaml.safe_load("\n".join(yaml_lines(data))) == data
    True
    """
    pad = " " * indent
    if isinstance(data, Mapping):
        for key, value in data.items():
            name = json.dumps(str(key), ensure_ascii=False)
            if _flat(value):
                yield f"{pad}{name}: {_flow(value)}"
            else:
                yield f"{pad}{name}:"
                yield from yaml_lines(value, indent + (0 if isinstance(value, list) else 2))
    elif isinstance(data, list):
        for value in data:
            if _flat(value):
                yield f"{pad}- {_flow(value)}"
            else:
                lines = iter(yaml_lines(value, indent + 2))
                first = next(lines, None)
                if first is None:
                    yield f"{pad}- {{}}" if isinstance(value, Mapping) else f"{pad}- []"
                    continue
                yield f"{pad}- {first[indent + 2:]}"
                yield from lines
    else:
        yield pad + _scalar(data)


def _flat(value: Any) -> bool:
    if isinstance(value, Mapping):
        return not value or all(not isinstance(v, Mapping | list) for v in value.values())
    if isinstance(value, list):
        return not value or all(not isinstance(v, Mapping | list) for v in value)
    return True


def _flow(value: Any) -> str:
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{json.dumps(str(k), ensure_ascii=False)}: {_scalar(v)}"
                               for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_scalar(v) for v in value) + "]"
    return _scalar(value)


def _scalar(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        number = float(value)
        if not math.isfinite(number):
            raise InternalError("a non-finite number reached a YAML writer: clean it first")
        text = repr(number)
        if "e" in text and "." not in text.split("e")[0]:   # 1e-05: YAML 1.1 wants 1.0e-05
            mantissa, exponent = text.split("e")
            text = f"{mantissa}.0e{exponent}"
        return text
    return json.dumps(str(value), ensure_ascii=False)


def radian_like(*values: float) -> bool:
    """Whether angles read in degrees look like radians (0 and 3.14, not 0 and 3).

    None is beyond a turn in radians, they differ, and one is no whole degree.

    Parameters
    ----------
    *values : float
        The angles, as read (degrees).

    Returns
    -------
    bool
        Whether they look like radians.

    Examples
    --------
    >>> radian_like(0, 3.14), radian_like(0, 3), radian_like(-10, 170)
    (True, False, False)
    """
    finite = [v for v in values if math.isfinite(v)]
    return (bool(finite) and max(abs(v) for v in finite) <= 2 * math.pi + 1e-9
            and max(finite) - min(finite) > 0
            and any(abs(v - round(v)) > 1e-9 for v in finite))


def csv_text(value: str) -> str:
    """Return a text cell for a CSV file that a spreadsheet reads as text, never as a formula.

    A cell that begins with ``=``, ``+``, ``-``, ``@``, a tab or a carriage return (a joint
    named ``=HYPERLINK(...)``) gets a leading apostrophe.

    Parameters
    ----------
    value : str
        The text (a name from a file).

    Returns
    -------
    str
        The cell.

    Examples
    --------
    >>> csv_text("=HYPERLINK(1)"), csv_text("P1.x")
    ("'=HYPERLINK(1)", 'P1.x')
    """
    return "'" + value if value[:1] in ("=", "+", "-", "@", "\t", "\r") else value


def html_table(title: str, rows: Sequence[Sequence[str]],
               header: Sequence[str] | None = None) -> str:
    """Return an HTML table with a caption, every cell escaped.

    Parameters
    ----------
    title : str
        The caption.
    rows : sequence of sequence of str
        The cells.
    header : sequence of str, optional
        The column heads.

    Returns
    -------
    str
        An HTML table, its text escaped.

    Examples
    --------
    >>> html_table("a <b>", [("x", "1")])
    '<table><caption>a &lt;b&gt;</caption><tr><td>x</td><td>1</td></tr></table>'
    """
    cells = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row)
                    + "</tr>" for row in rows)
    head = ("<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr>"
            if header else "")
    return f"<table><caption>{html.escape(title)}</caption>{head}{cells}</table>"


def drawing(kind: str, obj: object) -> str:
    """Return the SVG drawing of ``obj`` by the function :data:`DRAWINGS` names for ``kind``.

    Parameters
    ----------
    kind : str
        A key of :data:`DRAWINGS`.
    obj : object
        What to draw.

    Returns
    -------
    str
        The SVG text.

    Examples
    --------
    >>> import icrgraph
    >>> drawing("mechanism", icrgraph.load("fourbar")).lstrip().startswith("<?xml")
    True
    """
    module, _, name = DRAWINGS[kind].partition(":")
    draw = getattr(importlib.import_module(module), name)
    return str(draw(obj))
