"""The planners compared on the same paths, measured the same way (docs/planning.md).

Run by the benchmark (``python -m icrgraph.bench``, or ``--planners`` for this alone): every
plan of every method on every path of :data:`COMPARISON`, its figures measured on the plan
itself, whatever index the method maximised.
"""

from __future__ import annotations

import math
import statistics
import time
from typing import Any

import numpy as np

__all__ = ["COMPARISON", "planner_comparison"]

Row = tuple[str, str, str, str]


#: The comparison of the planners (docs/planning.md): robot, name, waypoints as offsets from the
#: file's platform pose (x, y in robot sizes, degrees), clearance asked, whether x and y are in
#: robot sizes (else in the file's units).
COMPARISON: tuple[tuple[str, str, list[list[float]], float, bool], ...] = (
    ("baron2018-rpr", "docs path", [[0, 0, 0], [-3.4, -1.4, 0], [0.6, 2.6, 35]], 0.1, False),
    ("baron2018-rpr", "rotating", [[0, 0, 0], [-1, -0.5, 60], [0.5, 0.5, -45], [0, 0, 0]], 0.05,
     False),
    ("baron2018-rpr", "turn in place", [[0, 0, 0], [0, 0, 90], [-1, 0, -60], [0, 0, 0]], 0.05,
     False),
    ("3rrr-redundant", "rotating", [[0, 0, 0], [0.03, 0, 15], [0, 0.03, -15], [0, 0, 0]], 0.1,
     True),
    ("3rrr-redundant", "sweep", [[0, 0, 0], [0.1, 0, 0], [-0.1, 0, 5], [0, 0, 0]], 0.1, True),
)


def _figure(value: Any) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:.3g}"


def planner_comparison(quick: bool) -> tuple[list[Row], str]:
    """Plan every comparison path by every method; return its rows and a Markdown table.

    Each plan's figures are measured on the plan, the same way for every method: the
    smallest 1/cond(J), |d| (the distance measure), projective clearance and leg distance at
    the samples; the margin (the self-motion followed to the nearest singularity, up to
    10°); whether it is certified between samples; the redundancy travel; the CPU time of
    planning.
    """
    import icrgraph
    from icrgraph.analysis._paths import PlatformPath
    from icrgraph.analysis._planning import PLANNERS, plan_path
    from icrgraph.errors import IcrGraphError

    samples = 40 if quick else 200
    lines = ["| robot | path (clearance) | method | min 1/cond | min \\|d\\| | min projective "
             "| min leg distance | margin | certified | travel | CPU |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    rows: list[Row] = []
    margins: dict[tuple[str, str], dict[str, float]] = {}
    times: dict[tuple[str, str], dict[str, float]] = {}
    robots: dict[str, Any] = {}
    for name, label, offsets, clearance, scaled in COMPARISON:
        robot = robots.setdefault(name, icrgraph.Robot.of(icrgraph.load(name)))
        pose = robot.positions.platform_pose(robot.initial)
        unit = robot.mechanism.size if scaled else 1.0
        waypoints = [[pose[0] + unit * dx, pose[1] + unit * dy, math.degrees(pose[2]) + dphi]
                     for dx, dy, dphi in offsets]
        path = PlatformPath.from_waypoints(waypoints, samples=samples)
        for method in PLANNERS:
            cpu = time.process_time()
            try:
                plan = plan_path(robot, path, method=method, clearance=clearance)
            except IcrGraphError as error:
                lines.append(f"| {name} | {label} ({clearance:g}) | {method} | "
                             f"no plan: {str(error)[:60]}... | | | | | | | |")
                continue
            cpu = time.process_time() - cpu
            times.setdefault((name, label), {})[method] = cpu
            summary = plan.summary()
            values = plan.evaluation.values
            margin = summary["smallest_margin"]
            margins.setdefault((name, label), {})[method] = margin
            travel = sum(summary["redundancy_travel"].values())
            degrees = "°" if summary["margin_unit"] == "deg" else ""
            lines.append(
                f"| {name} | {label} ({clearance:g}) | {method} | "
                f"{_figure(summary['smallest_reciprocal_condition'])} | "
                f"{_figure(float(np.nanmin(np.abs(values['distance']))))} | "
                f"{_figure(summary['smallest_clearance'])} | "
                f"{_figure(summary['smallest_inverse_distance'])} | "
                f"{'≥ ' if summary['margin_beyond_reach'] else ''}{_figure(margin)}{degrees} | "
                f"{'yes' if plan.certificate.certified else 'no'}"
                f"{f' ({plan.crossed} crossed)' if plan.crossed else ''}"
                f"{f' (stops at sample {plan.failed})' if plan.failed is not None else ''} | "
                f"{travel:.0f}{degrees} | {cpu:.2g} s |")
    for (name, label), by in margins.items():
        if "dp" in by and "jacobian" in by:
            rows.append((f"margin of dp against jacobian, {name} {label}",
                         f"{by['dp']:.3g}° / {by['jacobian']:.3g}°", "dp ≥ jacobian",
                         "met" if by["dp"] >= by["jacobian"] - 1e-9 else "not met"))
    for method in ("jacobian", "lambda"):
        ratios = [by[method] / by["dp"] for by in times.values() if method in by and "dp" in by]
        if ratios:
            median = statistics.median(ratios)
            rows.append((f"{method} planning time / dp's, median of {len(ratios)} paths",
                         f"{median:.2f} ({min(ratios):.2f}–{max(ratios):.2f})", "≤ 2",
                         "met" if median <= 2 else "not met"))
    return rows, "\n".join(lines)
