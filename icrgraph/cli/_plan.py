"""The plan command: a path for the platform, planned through the redundancy."""

from __future__ import annotations

import argparse
import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from icrgraph.cli._common import (
    FIGURES,
    figure_options,
    is_file,
    load_mechanism,
    num,
    pose,
    print_json,
    registry,
    table,
)
from icrgraph.errors import IcrGraphError

__all__ = ["add_plan", "cmd_plan"]


def cmd_plan(args: argparse.Namespace) -> int:
    """``icrgraph plan``: plan the redundancy along a platform path."""
    from icrgraph._files import check_outputs
    from icrgraph._report import progress
    from icrgraph.analysis._plan_files import csv_beside, plans_to_dict, write_plans
    from icrgraph.robot._robot import Robot

    m = load_mechanism(args.mechanism)
    robot = Robot.of(m)
    between = args.start_pose is not None or args.end_pose is not None
    if between and (args.start_pose is None or args.end_pose is None):
        raise IcrGraphError("point to point needs both --from X,Y,PHI and --to X,Y,PHI")
    if between == (args.path is not None):
        raise IcrGraphError("give a path file (PATH), or --from and --to for point to point, "
                            "not both and not neither")
    inputs = [p for p in (args.mechanism, args.path) if p and is_file(p)]
    if args.animate and Path(args.animate).suffix.lower() == ".mp4" and not shutil.which(
            "ffmpeg"):
        raise IcrGraphError(f"--animate {args.animate}: an MP4 needs ffmpeg, which is not on "
                            "this machine; write a .gif instead (through pillow)")
    check_outputs([args.output, None if args.output is None else csv_beside(args.output),
                   args.plot, args.animate], overwrite=args.overwrite,
                  suffixes=[(".yaml", ".yml"), (".csv",), FIGURES, (".gif", ".mp4")],
                  inputs=inputs)
    import functools

    show = functools.partial(progress, always=args.progress)
    plans = _plans_asked(args, robot, between, show)
    chosen = plans[-1] if between else next(
        (p for p in plans if p.method == ("dp" if args.method == "all" else args.method)),
        plans[-1])
    _refuse_unmet(chosen, args)
    figure = _plan_figure(plans, robot) if args.plot else None
    written = []
    if args.output:
        written += write_plans(plans, args.output, overwrite=args.overwrite)
    if figure is not None:
        from icrgraph import plots as plotting

        plotting.save(figure.axes[0], args.plot, overwrite=args.overwrite, dpi=args.dpi)
        written.append(args.plot)
    if args.animate:
        from icrgraph import plots as plotting

        plotting.animate_plan(chosen, args.animate, overwrite=args.overwrite)
        written.append(args.animate)
    if args.json:
        data = plans_to_dict(plans)
        for entry in data["methods"].values():
            entry.pop("samples")
        data["written"] = written
        print_json(data)
        return 0
    _print_plans(m, plans, chosen, args, written)
    return 0


def _plans_asked(args: argparse.Namespace, robot: Any, between: bool, show: Any) -> list[Any]:
    """Plan point to point, or along the path by each method asked for."""
    from icrgraph.analysis._between import plan_between
    from icrgraph.analysis._paths import PlatformPath
    from icrgraph.analysis._planning import PLANNERS, compare

    if between:
        return [plan_between(robot, pose(args.start_pose, "--from"),
                              pose(args.end_pose, "--to"), clearance=args.clearance,
                              measure=args.measure, redundancy=args.grid, degrees=True,
                              inverse_clearance=args.inverse_clearance, progress=show)]
    else:
        path = PlatformPath.read(args.path)
        methods = list(PLANNERS) if args.method == "all" else [args.method]
        rate = _per_parameter(robot, args.rate, "--rate", "the rate limit is a positive number",
                              zero=False)
        margin = _per_parameter(robot, args.margin, "--margin",
                                "the margin is a number of 0 or more", zero=True)
        return list(compare(robot, path, methods=methods, clearance=args.clearance,
                             measure=args.measure, rate=rate, per_second=args.per_second,
                             grid=args.grid, lam=args.lam, begin=args.begin,
                             inverse_clearance=args.inverse_clearance, margin=margin,
                             kinds=args.kinds, progress=show).values())


def _per_parameter(robot: Any, value: float | None, option: str, rule: str, *,
                   zero: bool) -> list[float] | None:
    """Return an option's value for each redundant parameter, radians for an angle.

    Given in degrees for angles and the file's length unit for lengths; refused, saying
    ``rule``, where it is not finite or not above 0 (``zero``: 0 allowed).
    """
    if value is None:
        return None
    if not (math.isfinite(value) and (value >= 0 if zero else value > 0)):
        raise IcrGraphError(f"{option} {value:g}: {rule} (degrees for angles, the file's "
                            "length unit for lengths)")
    return [math.radians(value) if p.angular else value for p in robot.redundant]


def _refuse_unmet(chosen: Any, args: argparse.Namespace) -> None:
    """Refuse a plan that does not meet what was asked, saying where and why."""
    if not chosen.meets:
        value, where = chosen.smallest
        raise IcrGraphError(
            f"the {chosen.method} plan does not meet what was asked: "
            + (f"its smallest clearance is {value:.6g} at sample {where}, below the "
               f"{args.clearance:g} asked" if value < args.clearance else
               f"its smallest clearance is {value:.6g}")
            + (f", {chosen.crossed} singularity(ies) crossed" if chosen.crossed else "")
            + (f", not assembled from sample {chosen.failed}" if chosen.failed is not None
               else "")
            + ("" if chosen.inverse_ok else
               f", a leg nearer than {args.inverse_clearance:g} to its inverse-kinematic "
               "singularity")
            + ("" if chosen.range_ok else
               f", an actuator outside its range at sample {int(chosen.out_of_range[0])}")
            + ("" if chosen.certificate.certified or chosen.crossed else
               f", not certified {chosen.certificate.reason}")
            + "; nothing written. Try --method dp (the global planner), a smaller "
            "--clearance or a larger --rate")


def _margin_text(summary: dict[str, Any]) -> str:
    """Return the plan's smallest margin as shown: at least the reach where none lies in it."""
    value = summary["smallest_margin"]
    if summary["failed_at_sample"] is not None or value is None:
        return ""
    unit = {"deg": " deg", "length": "", "fraction of reach": " of reach"}[
        summary["margin_unit"]]
    return (">= " if summary["margin_beyond_reach"] else "") + num(value) + unit


def _plan_figure(plans: list[Any], robot: Any) -> Any:
    """Draw the plans over a map of the measure, before anything is written."""
    import numpy as np

    from icrgraph import plots as plotting
    from icrgraph.analysis._maps import singularity_map

    poses = plans[0].path.poses
    low, high = poses[:, :2].min(axis=0), poses[:, :2].max(axis=0)
    pad = 0.3 * float(max(high - low)) + 0.05 * robot.mechanism.size
    background = singularity_map(
        robot, grid=60, mode="maximize", measure=plans[0].measure,
        orientation=float(np.mean(poses[:, 2])),
        bounds=(low[0] - pad, high[0] + pad, low[1] - pad, high[1] + pad))
    return plotting.plot_plans(plans, background)[0].figure


def _print_plans(m: Any, plans: list[Any], chosen: Any, args: argparse.Namespace,
                 written: list[str]) -> None:
    """Print each plan's clearances, the chosen plan's notes and what was written."""
    first = plans[0]
    print(f"{m.name}: {len(first)} samples, clearance {first.measure} >= "
          f"{args.clearance:g}" + ("" if args.inverse_clearance is None else
                                   f", legs >= {args.inverse_clearance:g}"
                                   f"{f' {m.units}' if m.units else ''} from their "
                                   "inverse-kinematic singularities"))
    rows = [("method", "smallest clearance", "at sample", "smallest 1/cond(J)",
             "nearest inverse singularity", "smallest margin", "crossed",
             "certified between samples", "meets")]
    for plan in plans:
        summary = plan.summary()
        rcond = summary["smallest_reciprocal_condition"]
        smallest = plan.failure or num(summary["smallest_clearance"])   # never "0" for a stop
        rows.append((plan.method, smallest, "" if plan.failure else str(summary["at_sample"]),
                     num(rcond, "undefined"),
                     num(summary["smallest_inverse_distance"], "undefined"),
                     _margin_text(summary),
                     str(plan.crossed), "yes" if plan.certificate.certified else "no",
                     "yes" if plan.meets else "no"))
    print("\n".join(table(rows)))
    for plan in plans:
        if plan.certificate.reason and not plan.crossed and plan.failed is None:
            print(f"  {plan.method}: not certified {plan.certificate.reason}")
    for note in chosen.notes:
        print(f"  {chosen.method}: {note}")
    for name in written:
        print(f"written: {name}")


def add_plan(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``plan`` command and its options to ``commands``."""
    p = commands.add_parser(
        "plan", help="plan the redundancy along a platform path, or a path between two poses")
    if want("plan"):
        measures, REGISTRY, DEFAULT_MEASURE = registry()
        p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
        p.add_argument("path", metavar="PATH", nargs="?",
                       help="the platform path: YAML (poses or waypoints) or CSV "
                       "(docs/planning.md)")
        p.add_argument("--from", dest="start_pose", metavar="X,Y,PHI",
                       help="point to point: the first pose (PHI in degrees)")
        p.add_argument("--to", dest="end_pose", metavar="X,Y,PHI",
                       help="point to point: the last pose")
        p.add_argument("--clearance", type=float, default=0.0, metavar="C",
                       help="the smallest clearance allowed, in the measure's unit (default 0)")
        p.add_argument("--inverse-clearance", type=float, default=None, metavar="C",
                       help="also keep every leg at least C (the file's length unit) from its "
                       "inverse-kinematic singularity: dp, jacobian and --from/--to keep it, "
                       "the local methods report it")
        p.add_argument("--method", default="dp", choices=["fixed", "lambda", "gradient", "dp",
                                                           "jacobian", "all"],
                       help="fixed (baseline), lambda (the paper's, per sample), gradient "
                       "(local), dp (global, default), jacobian (dp on 1/cond J), or all")
        p.add_argument("--measure", default=DEFAULT_MEASURE,
                       choices=[n for n in measures if REGISTRY[n].at_every_singularity],
                       help=f"the clearance (default {DEFAULT_MEASURE})")
        p.add_argument("--rate", type=float, default=None, metavar="R",
                       help="largest change of each redundant parameter per sample (degrees or "
                       "length; default 5 deg or 5%% of the size)")
        p.add_argument("--per-second", action="store_true",
                       help="--rate is per second (the path must have times)")
        p.add_argument("--grid", type=int, default=None, metavar="N",
                       help="redundancy grid values per parameter (default 360 for one)")
        p.add_argument("--margin", type=float, default=None, metavar="M",
                       help="dp, jacobian: the error of each redundant parameter the plan "
                       "stands (degrees or length; default a quarter of the rate limit)")
        p.add_argument("--kinds", default="both", choices=["both", "forward"],
                       help="dp: rank by the smaller of the clearance and the legs' distance "
                       "to their inverse singularities in the unit frame (both, default), or "
                       "by the clearance alone (forward)")
        p.add_argument("--lambda", dest="lam", type=float, default=2.0, metavar="L",
                       help="lambda of the lambda method (default 2)")
        p.add_argument("--begin", default="arc", choices=["arc", "current", "free"],
                       help="redundancy at the first sample: within the singularity-free region "
                       "of the file's configuration (default), as in the file, or free")
        p.add_argument("-o", "--output", metavar="FILE.yaml",
                       help="write the plans here (YAML) and beside it as FILE.csv")
        p.add_argument("--plot", metavar="FILE", help="clearance per method and the path (PNG, "
                       "SVG, PDF)")
        p.add_argument("--animate", metavar="FILE.gif", help="an animation of the plan (GIF; "
                       "MP4 where ffmpeg exists)")
        p.add_argument("--overwrite", action="store_true", help="replace files that exist")
        p.add_argument("--progress", action="store_true", help="show progress on standard error")
        p.add_argument("--json", action="store_true", help="print a JSON summary")
        figure_options(p)
        p.set_defaults(run=cmd_plan)

