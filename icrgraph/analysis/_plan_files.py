"""A plan's files: its summary and every sample as YAML, the samples as CSV beside it."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from typing import Any

from icrgraph._report import csv_text, yaml_lines
from icrgraph.analysis._plans import Plan

__all__ = ["csv_beside", "plans_to_dict", "write_plans"]


def plans_to_dict(plans: Sequence[Plan]) -> dict[str, Any]:
    """Return plain data of one or more plans on one path: summaries and every sample.

    Angles in degrees; undefined numbers as null with a reason.

    Parameters
    ----------
    plans : sequence of Plan
        Plans on one path.

    Returns
    -------
    dict
        Plain data, undefined numbers null with their reason.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> data = plans_to_dict([icrgraph.analysis.plan_path(robot, path, method="fixed")])
    >>> data["samples"], list(data["methods"])
    (3, ['fixed'])
    """
    from icrgraph._report import clean

    first = plans[0]
    undefined: dict[str, str] = {}
    data = {"mechanism": first.robot.mechanism.name, "path": first.path.source,
            "samples": len(first), "measure": first.measure,
            "clearance_required": first.clearance,
            "methods": {plan.method: {"summary": plan.summary(), "samples": plan.rows()}
                        for plan in plans}}
    out = clean(data, undefined)
    if undefined:   # one note for all: a sample's value is null where it is not defined
        out["undefined"] = {"values": len(undefined), "meaning": (
            "null where not defined at that sample: not assembled (a local method that could "
            "not go on), a centre at a singular configuration of its own, or det J of a "
            "non-square J")}
    return out


def csv_beside(path: str | Any) -> str:
    """Return the CSV that :func:`write_plans` writes beside the YAML ``path``.

    Parameters
    ----------
    path : str or path-like
        The plans' YAML file.

    Returns
    -------
    str
        The CSV file beside it, the same stem.

    Examples
    --------
    >>> csv_beside("out/plan.yaml")
    'out/plan.csv'
    """
    from pathlib import Path

    return str(Path(path).with_suffix(".csv"))


def write_plans(plans: Sequence[Plan], path: str | Any, *, overwrite: bool = False) -> list[str]:
    """Write plans as YAML and CSV, each atomically; both paths are checked first.

    The YAML at ``path`` holds summaries and samples; the CSV beside it, of the same stem, one row
    per method and sample.

    Parameters
    ----------
    plans : sequence of Plan
        Plans on one path.
    path : str or path-like
        The YAML file.
    overwrite : bool
        Whether to replace existing files.

    Returns
    -------
    list of str
        The files written.

    Raises
    ------
    OutputPathError
        If either file cannot be written (nothing is written then).
    InternalError
        If a number that is not finite reaches the YAML writer (the data is cleaned first:
        this is a bug to report).

    Examples
    --------
    >>> import icrgraph, numpy as np, pathlib, tempfile
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> plan = icrgraph.analysis.plan_path(robot, path, method="fixed")
    >>> [pathlib.Path(f).name for f in write_plans([plan], folder / "p.yaml")]
    ['p.yaml', 'p.csv']
    """
    from icrgraph._files import check_outputs, write_together

    target = str(path)
    csv_path = csv_beside(target)
    check_outputs([target, csv_path], overwrite=overwrite, suffixes=[(".yaml", ".yml"),
                                                                      (".csv",)])
    data = plans_to_dict(plans)
    columns: list[str] = ["method"]
    rows = []
    for plan in plans:
        for row in plan.rows():
            rows.append({"method": plan.method, **row})
            for key in row:
                if key not in columns:
                    columns.append(key)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([csv_text(c) for c in columns])   # names from the file: never formulas
    for row in rows:
        writer.writerow([_cell(row.get(c, "")) for c in columns])
    # the YAML line by line (a plan of 200,000 samples is gigabytes as PyYAML's nodes)
    write_together([(target, (line + "\n" for line in yaml_lines(data))),
                    (csv_path, buffer.getvalue())])
    return [target, csv_path]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return csv_text(value) if isinstance(value, str) else str(value)
