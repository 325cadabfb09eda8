"""What the commands share: reading a mechanism, the common options, text, and output paths."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from icrgraph.errors import IcrGraphError
from icrgraph.model._library import DEFAULT_MECHANISM

__all__ = [
    "FIGURES",
    "USAGE_ERROR",
    "actuator_choice",
    "actuator_options",
    "centre_options",
    "check_written",
    "figure_options",
    "figure_path",
    "from_to_count",
    "is_file",
    "link_names",
    "load_mechanism",
    "mechanism_argument",
    "num",
    "numbers",
    "orientation",
    "pose",
    "print_json",
    "registry",
    "table",
]


USAGE_ERROR = 2
FIGURES = (".png", ".svg", ".pdf")


def link_names(text: str | None) -> tuple[str, ...]:
    if not text:
        return ()
    return tuple(part for part in text.replace(",", " ").split() if part)


def print_json(data: Any) -> None:
    from icrgraph._report import dumps

    sys.stdout.write(dumps(data) + "\n")


def num(value: Any, reason: str = "") -> str:
    from icrgraph._report import text

    return text(value, reason)


def is_file(name: str | None) -> bool:
    try:
        return name is not None and bool(name) and Path(name).is_file()
    except OSError:
        return False


def load_mechanism(name: str | None) -> Any:
    from icrgraph.model._library import load

    return load(name)


def actuator_choice(args: argparse.Namespace, mechanism: Any) -> Any:
    """Return the ``actuators=`` choice from ``--lock`` / ``--free`` (default: auto)."""
    lock, free = link_names(getattr(args, "lock", None)), link_names(getattr(args, "free", None))
    if lock and free:
        raise IcrGraphError("give --lock NAMES or --free NAMES, not both: --lock locks the "
                            "actuators named and frees the others, --free the reverse")
    if lock:
        return lock
    if free:
        from icrgraph.structure._chain import locked_actuators

        locked_actuators(mechanism, free)   # unknown names raise, listing the actuators
        return tuple(a.name for a in mechanism.actuators if a.name not in free)
    return "auto"


def table(rows: Sequence[tuple[str, ...]], indent: str = "  ") -> list[str]:
    """Rows as aligned columns (every column as wide as its widest cell)."""
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))] if rows else []
    return [indent + "  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True))
            .rstrip() for r in rows]


def check_written(args: argparse.Namespace, paths: list[Any], suffixes: list[Any]) -> None:
    """Check the files a command will write before it works, its mechanism among the inputs.

    See :func:`~icrgraph._files.check_outputs`.
    """
    from icrgraph._files import check_outputs

    inputs = [args.mechanism] if is_file(getattr(args, "mechanism", None)) else []
    check_outputs(paths, overwrite=args.overwrite, suffixes=suffixes, inputs=inputs)


def figure_path(args: argparse.Namespace, default: str) -> str:
    path = args.output or default
    check_written(args, [path], [FIGURES])
    return path


def numbers(text: str) -> list[float]:
    """Return the colon-separated numbers of an option's value (none if one is not a number)."""
    try:
        return [float(v) for v in text.split(":")]
    except ValueError:
        return []


def from_to_count(parts: list[float], least: int, most: int) -> Any:
    """Return ``np.linspace(FROM, TO, COUNT)`` of FROM:TO:COUNT, or None if it is not one.

    COUNT is a whole number from ``least`` to ``most``.
    """
    import numpy as np

    if (len(parts) == 3 and all(np.isfinite(parts)) and float(parts[2]).is_integer()
            and least <= parts[2] <= most):
        return np.linspace(parts[0], parts[1], int(parts[2]))
    return None


def orientation(text: str | None) -> Any:
    import math

    if text is None:
        return None
    parts = numbers(text)
    if len(parts) == 1 and math.isfinite(parts[0]):
        return parts[0]
    found = from_to_count(parts, 1, 3600)
    if found is None:
        raise IcrGraphError(f"--orientation {text!r}: give DEG, or FROM:TO:COUNT (COUNT a "
                            "whole number from 1 to 3600) for the worst over a range of "
                            "orientations")
    return found


def mechanism_argument(p: argparse.ArgumentParser, default: str | None = DEFAULT_MECHANISM,
                        help: str | None = None) -> None:
    p.add_argument("mechanism", nargs="?", default=default, metavar="MECH",
                   help=help or f"a YAML file or a bundled name (default: {default})")


def actuator_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--lock", metavar="NAMES",
                   help="lock these actuators and free the others, e.g. A1,A2")
    p.add_argument("--free", metavar="NAMES",
                   help="free these actuators and lock the others, e.g. 5")


def held(args: argparse.Namespace, mechanism: Any) -> Any:
    """Return ``mechanism`` with the actuators ``--lock`` holds (or all but ``--free``'s) held.

    For the commands that drive a linkage (centrode, toggles, view): a linkage of mobility 2
    with one input held is one of mobility 1.
    """
    choice = actuator_choice(args, mechanism)
    if isinstance(choice, str):
        return mechanism
    return mechanism.locked(choice)


def pose(text: str, option: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(v) for v in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise IcrGraphError(f"{option} {text!r}: write the pose as X,Y,PHI (PHI in degrees), "
                            "such as 8,6,0")
    return values[0], values[1], values[2]


def figure_options(p: argparse.ArgumentParser) -> None:
    """Add the options of the commands that write figures."""
    p.add_argument("--dpi", type=int, default=130, metavar="N",
                   help="resolution of a PNG, dots per inch (default 130; 300 for print)")
    p.add_argument("--style", default="screen", choices=["screen", "paper"],
                   help="screen (default) or paper: serif, small type, thin lines, for a "
                   "journal column")


def centre_options(p: argparse.ArgumentParser) -> None:
    """Add the options of ``analyze`` and ``avoid`` that choose the centres and the Jacobian."""
    p.add_argument("--fixed", metavar="LINKS",
                   help="the fixed centre: that of the sub-mechanism without LINKS")
    p.add_argument("--move", metavar="LINKS",
                   help="the moving centre: that of the sub-mechanism without LINKS")
    p.add_argument("--length", type=float, default=1.0, metavar="L",
                   help="characteristic length for the Jacobian's angular entries (default 1)")


def registry() -> tuple[list[str], Any, str]:
    from icrgraph.measures import DEFAULT_MEASURE, REGISTRY

    return list(REGISTRY), REGISTRY, DEFAULT_MEASURE
