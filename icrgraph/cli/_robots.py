"""The commands on robots: analyze, avoid, view, plot, map, self-motion, sweep."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from icrgraph.cli._common import (
    FIGURES,
    actuator_choice,
    actuator_options,
    centre_options,
    check_written,
    figure_options,
    figure_path,
    held,
    link_names,
    load_mechanism,
    mechanism_argument,
    num,
    orientation,
    print_json,
    registry,
    table,
)
from icrgraph.errors import IcrGraphError

__all__ = [
    "add_analyze",
    "add_avoid",
    "add_map",
    "add_plot",
    "add_self_motion",
    "add_sweep",
    "add_view",
    "cmd_analyze",
    "cmd_avoid",
    "cmd_map",
    "cmd_plot",
    "cmd_self_motion",
    "cmd_sweep",
    "cmd_view",
]


def arc_text(arc: Any) -> str:
    """Return a singularity-free arc's ends as users read them.

    An angle's ends from the value as it is shown (degrees in (-180, 180]) by the margins, so that
    an arc through ±180 degrees, or longer than half a turn, does not print as its ends wrapped
    (a whole turn once printed as ``[-26.57 deg, -26.57 deg]``).
    """
    from icrgraph._report import text
    from icrgraph.analysis._analysis import degrees, value_text

    if arc.low_end == arc.high_end == "turn":
        return "a full turn: no singularity on it"
    if not arc.parameter.angular:
        return f"[{value_text(arc.parameter, arc.low)}, {value_text(arc.parameter, arc.high)}]"
    below, above = (math.degrees(m) for m in arc.margins)
    shown = degrees(arc.value)
    return f"[{text(shown - below)} deg, {text(shown + above)} deg]"


def robot_header(robot: Any) -> list[str]:
    t = robot.structure
    m = robot.mechanism
    lines = [f"{m.name}: {m.title}" if m.title else m.name,
             f"mobility {t.mobility_free} with actuators free, {t.mobility_locked} locked; "
             f"{len(t.actuators)} actuators; task freedom {t.task_freedom}; redundancy: "
             f"kinematic {t.kinematic_redundancy}, actuation {t.actuation_redundancy}"
             + (f"; redundant parameter(s): {', '.join(p.name for p in robot.redundant)}"
                if robot.redundant else "")]
    lines.append(f"mobility-1 sub-mechanisms: {len(robot.singularity.submechanisms)}, "
                 f"{robot.groups} distinct platform centres")
    return lines


def cmd_analyze(args: argparse.Namespace) -> int:
    """``icrgraph analyze``: the distance to singularity of a robot."""
    from icrgraph.analysis._analysis import analyze, value_text
    from icrgraph.robot._robot import Robot

    m = load_mechanism(args.mechanism)
    robot = Robot.of(m)
    a = analyze(robot, fixed=link_names(args.fixed) or None, move=link_names(args.move) or None,
                jacobian_length=args.length)
    if args.json:
        data = a.to_dict()
        data["topology"] = robot.structure.to_dict()
        data["arcs"] = [arc.to_dict() for arc in a.arcs]
        print_json(data)
        return 0
    print("\n".join(robot_header(robot)))
    rows = a.rows()
    for arc in a.arcs:
        low, high = arc.margins
        if arc.low_end == "singular":
            rows.append((f"singularity-free arc of {arc.parameter.name}",
                         "none: the configuration is singular"))
            continue
        rows.append((f"singularity-free arc of {arc.parameter.name}",
                     f"{arc_text(arc)}, "
                     f"margins {value_text(arc.parameter, low)} below, "
                     f"{value_text(arc.parameter, high)} above (ends: {arc.low_end}, "
                     f"{arc.high_end})"))
    print("\n".join(table(rows)))
    if not a.linkage:
        print(f"Jacobian: q' = J [v, L w, redundant rates], v at the centroid of the "
              f"platform's pins, L = {num(args.length)} (docs/singularity.md)")
    return 0


def cmd_avoid(args: argparse.Namespace) -> int:
    """``icrgraph avoid``: reconfigure a redundant robot, the platform held."""
    from icrgraph.analysis._analysis import value_text
    from icrgraph.analysis._avoidance import avoid
    from icrgraph.robot._robot import Robot

    m = load_mechanism(args.mechanism)
    check_written(args, [args.output, args.plot], [(".yaml", ".yml"), FIGURES])
    result = avoid(Robot.of(m), lam=args.lam, maximize=args.maximize,
                   fixed=link_names(args.fixed) or None, move=link_names(args.move) or None,
                   jacobian_length=args.length, cross_singularities=args.cross_singularities)
    for warning in result.warnings:
        print(f"icrgraph avoid: WARNING: {warning}", file=sys.stderr)
    figure = None
    if args.plot:   # drawn before anything is written, so that a failure writes nothing
        from icrgraph import plots as plotting

        figure = plotting.plot_before_after(result)
    if args.output:
        result.mechanism.to_yaml(args.output, overwrite=args.overwrite)
    if figure is not None:
        from icrgraph import plots as plotting

        plotting.save(figure, args.plot, overwrite=args.overwrite, dpi=args.dpi)
    if args.json:
        data = result.to_dict()
        data["written"] = [p for p in (args.output, args.plot) if p]
        print_json(data)
        return 0
    print(f"{m.name}: {result.method}, platform pose held fixed")
    if result.target is not None:
        print(f"  target R* = S + lambda d = ({num(result.target[0])}, "
              f"{num(result.target[1])})")
    parameter = result.before.redundant[0] if len(result.before.redundant) == 1 else None
    if parameter is not None and result.rejected:
        print("  rejected sign changes at poles (a centre through infinity): "
              + ", ".join(value_text(parameter, v) for v in result.rejected))
    if parameter is not None and result.alternatives:
        print("  other solutions, farther along the self-motion: "
              + ", ".join(value_text(parameter, v) for v in result.alternatives))
    if result.arc is not None:
        arc = result.arc
        print(f"  singularity-free arc of {arc.parameter.name}: {arc_text(arc)}"
              f" (ends: {arc.low_end}, {arc.high_end})")
    print(f"  singularities crossed: {result.crossed}"
          + ("" if not result.crossed else " (asked for with --cross-singularities: the real "
             "robot cannot make this move)"))
    before, after = result.before.rows(), result.after.rows()
    rows = [("", "before", "after")]
    rows += [(label, old, new) for (label, old), (_, new) in zip(before, after, strict=True)]
    print("\n".join(table(rows)))
    print(f"  platform pose change: {result.pose_change:.3g}")
    for written in (args.output, args.plot):
        if written:
            print(f"written: {written}")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    """``icrgraph view``: the interactive viewer's page."""
    from icrgraph.measures import measure as lookup
    from icrgraph.plots._viewer import view

    m = held(args, load_mechanism(args.mechanism))
    lookup(args.measure)
    check_written(args, [args.output], [(".html", ".htm")])
    page = view(m, frames=args.frames, measure=args.measure)
    page.write(args.output, overwrite=args.overwrite)
    frames = len(page.data["frames"])
    if args.json:
        print_json({"mechanism": m.name, "written": [args.output], "frames": frames,
                     "kind": page.data["kind"], "parameter": page.data["parameter"]})
        return 0
    print(f"written: {args.output} ({frames} frames of {m.name}, "
          f"{page.data['kind']} along {page.data['parameter']}; open it in a browser)")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    """``icrgraph plot``: draw a mechanism, its centres or its circle diagram."""
    from icrgraph import plots as plotting

    m = load_mechanism(args.mechanism)
    without = link_names(args.without)
    suffix = ("-without-" + "-".join(without) if without else "") + (
        "-circle" if args.circle_diagram else "")
    path = figure_path(args, f"{m.name}{suffix}.png")
    actuators = actuator_choice(args, m)
    if args.circle_diagram:
        from icrgraph.icr._plan import icr_plan

        ax = plotting.plot_circle_diagram(icr_plan(m, without=without, actuators=actuators))
    else:
        ax = plotting.plot_mechanism(m, centres=args.icr, without=without,
                                     kennedy_lines=args.icr, platform_centres=args.centres,
                                     actuators=actuators)
    plotting.save(ax, path, overwrite=args.overwrite, dpi=args.dpi)
    print(f"written: {path}")
    return 0


def cmd_map(args: argparse.Namespace) -> int:
    """``icrgraph map``: a measure over platform positions."""
    import numpy as np

    from icrgraph import plots as plotting
    from icrgraph.analysis._maps import singularity_map
    from icrgraph.robot._robot import Robot

    m = load_mechanism(args.mechanism)
    if args.grid < 2:
        raise IcrGraphError(f"--grid {args.grid}: the grid needs at least 2 points a side")
    path = figure_path(args, f"{m.name}-map.png")
    result = singularity_map(Robot.of(m), grid=args.grid,
                             orientation=orientation(args.orientation), degrees=True,
                             mode="maximize" if args.maximize else "fixed",
                             measure=args.measure, kind=args.type)
    ax = plotting.plot_singularity_map(result)
    plotting.save(ax, path, overwrite=args.overwrite, dpi=args.dpi)
    reachable = np.isfinite(result.values)
    summary = {"mechanism": m.name, "measure": result.measure, "type": args.type,
               "grid": args.grid,
               "reachable": float(reachable.mean()),
               "smallest": float(np.min(result.values[reachable])) if reachable.any() else None,
               "largest": float(np.max(result.values[reachable])) if reachable.any() else None,
               "written": path}
    if args.json:
        if not reachable.any():
            summary["undefined"] = {"smallest": "no grid point is reachable",
                                    "largest": "no grid point is reachable"}
        print_json(summary)
        return 0
    if reachable.any():
        what = {"direct": result.measure, "inverse": "inverse (leg) distance",
                "both": f"the smaller of {result.measure} and the inverse distance"}[args.type]
        print(f"{m.name}: {what} over a {args.grid} x {args.grid} grid, "
              f"{reachable.mean():.0%} reachable, from {summary['smallest']:.4g} to "
              f"{summary['largest']:.4g}")
    else:
        print(f"{m.name}: no grid point is reachable")
    print(f"written: {path}")
    return 0


def cmd_self_motion(args: argparse.Namespace) -> int:
    """``icrgraph self-motion``: a measure along the self-motion."""
    from icrgraph import plots as plotting
    from icrgraph.analysis._maps import self_motion_curve
    from icrgraph.robot._robot import Robot

    m = load_mechanism(args.mechanism)
    path = figure_path(args, f"{m.name}-self-motion.png")
    if args.animate:
        check_written(args, [args.animate], [plotting.animation_suffixes()])
    curve = self_motion_curve(Robot.of(m), measure=args.measure, jacobian_length=args.length)
    plotting.save(plotting.plot_self_motion(curve), path, overwrite=args.overwrite,
                  dpi=args.dpi)
    written = [path]
    if args.animate:
        plotting.animate_self_motion(Robot.of(m), args.animate, overwrite=args.overwrite)
        written.append(args.animate)
    if args.json:
        from icrgraph.analysis._analysis import edge_value

        print_json({"mechanism": m.name, "parameter": curve.parameter.name,
                     "values": [edge_value(curve.parameter, v) for v in curve.values],
                     "measure": args.measure, "measured": curve.measured,
                     "reciprocal_condition": curve.rcn, "in_range": curve.in_range,
                     "start": curve.start, "written": written})
        return 0
    for name in written:
        print(f"written: {name}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """``icrgraph sweep``: a parameter study in resumable chunks."""
    import numpy as np

    from icrgraph.analysis._sweep import SweepSpec, executor_for, run_sweep

    spec = SweepSpec.from_yaml(args.spec)
    output = args.output or str(Path(args.spec).with_suffix("")) + "-sweep"
    executor, closer = executor_for(args.workers, args.dask)
    try:
        values = run_sweep(spec, output, executor=executor)
    finally:
        closer.close()
    finite = np.isfinite(values)
    designs, poses, redundant = spec.shape()
    summary = {"mechanism": spec.mechanism, "shape": [designs, poses, redundant],
               "points": int(values.size), "reachable": float(finite.mean()),
               "measure": spec.measure,
               "smallest": float(np.min(values[finite])) if finite.any() else None,
               "largest": float(np.max(values[finite])) if finite.any() else None,
               "written": str(Path(output) / "result.npz")}
    if args.json:
        print_json(summary)
        return 0
    print(f"sweep of {spec.mechanism}: {designs} design(s) x {poses} pose(s) x "
          f"{redundant} redundant value(s) = {values.size} points, {finite.mean():.0%} "
          "reachable" + (f", {spec.measure} from {summary['smallest']:.4g} to "
                         f"{summary['largest']:.4g}" if finite.any() else ""))
    print(f"written: {summary['written']}")
    return 0


def add_view(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``view`` command and its options to ``commands``."""
    p = commands.add_parser(
        "view", help="an interactive viewer: one self-contained HTML file with a slider")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    p.add_argument("-o", "--output", metavar="FILE.html", required=True,
                   help="the page to write")
    actuator_options(p)
    p.add_argument("--frames", type=int, default=121, metavar="N",
                   help="at most N frames (default 121)")
    chosen = registry()[2] if want("view") else None   # (a help of every command: no import)
    p.add_argument("--measure", default=chosen, metavar="M",
                   help=f"a robot's measure on the curve (default {chosen or 'the recommended'})")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_view)


def add_analyze(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``analyze`` command and its options to ``commands``."""
    p = commands.add_parser(
        "analyze", help="distance to singularity: sub-mechanism centres, measures, Jacobian")
    mechanism_argument(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    centre_options(p)
    p.set_defaults(run=cmd_analyze)


def add_avoid(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``avoid`` command and its options to ``commands``."""
    p = commands.add_parser(
        "avoid", help="reconfigure through the redundancy, platform fixed, away from singularity")
    if want("avoid"):
        measures, _, DEFAULT_MEASURE = registry()
        mechanism_argument(p)
        how = p.add_mutually_exclusive_group(required=True)
        how.add_argument("--lambda", dest="lam", type=float, metavar="L",
                         help="move the moving centre to R* = S + L d (L > 1)")
        how.add_argument("--maximize", metavar="MEASURE", choices=measures, nargs="?",
                         const=DEFAULT_MEASURE,
                         help=f"maximise a measure ({', '.join(measures)}; default "
                         f"{DEFAULT_MEASURE}, which vanishes at every singularity)")
        p.add_argument("--cross-singularities", action="store_true",
                       help="search the whole self-motion, not only the singularity-free arc of "
                       "the current configuration (the real robot cannot pass a singularity)")
        p.add_argument("-o", "--output", metavar="FILE",
                       help="write the new configuration here (YAML)")
        p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
        p.add_argument("--json", action="store_true", help="print JSON")
        centre_options(p)
        p.add_argument("--plot", metavar="FILE", help="the before/after figure (PNG, SVG, PDF)")
        figure_options(p)
        p.set_defaults(run=cmd_avoid)


def add_plot(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``plot`` command and its options to ``commands``."""
    p = commands.add_parser("plot", help="draw a mechanism, its centres or a circle diagram")
    mechanism_argument(p)
    p.add_argument("-o", "--output", metavar="FILE", help="PNG, SVG or PDF (by the suffix)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--icr", action="store_true",
                   help="every centre, and the Kennedy lines that found ICR(ground, platform)")
    p.add_argument("--centres", action="store_true",
                   help="ICR(ground, platform) of every sub-mechanism and the vector d")
    p.add_argument("--without", metavar="LINKS", help="a sub-mechanism: links removed")
    actuator_options(p)
    p.add_argument("--circle-diagram", action="store_true", help="the circle diagram instead")
    figure_options(p)
    p.set_defaults(run=cmd_plot)


def add_map(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``map`` command and its options to ``commands``."""
    p = commands.add_parser("map", help="distance to singularity over platform positions")
    if want("map"):
        measures, _, _ = registry()
        mechanism_argument(p)
        p.add_argument("--grid", type=int, default=100, metavar="N",
                       help="points along each side (default 100)")
        p.add_argument("--orientation", default=None, metavar="DEG",
                       help="platform orientation in degrees (default: as in the file), or "
                       "FROM:TO:COUNT for the worst over a range of orientations")
        p.add_argument("--maximize", action="store_true",
                       help="choose the redundant parameters for the largest value at each point")
        p.add_argument("--measure", default=None, choices=measures,
                       help=f"the measure mapped (default {registry()[2]}; distance with "
                       "--type both, which compares lengths)")
        p.add_argument("--type", default="direct", choices=("direct", "inverse", "both"),
                       help="singularities of the direct kind (the measure, default), the "
                       "inverse kind (the legs' distance), or the smaller of the two")
        p.add_argument("-o", "--output", metavar="FILE", help="PNG, SVG or PDF")
        p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
        p.add_argument("--json", action="store_true", help="print a JSON summary")
        figure_options(p)
        p.set_defaults(run=cmd_map)


def add_self_motion(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``self-motion`` command and its options to ``commands``."""
    p = commands.add_parser("self-motion",
                            help="distance and 1/cond(J) along the self-motion")
    if want("self-motion"):
        measures, _, _ = registry()
        mechanism_argument(p)
        p.add_argument("--measure", default=registry()[2], choices=measures,
                       help=f"the measure drawn (default {registry()[2]})")
        p.add_argument("--length", type=float, default=1.0, metavar="L",
                       help="characteristic length for the Jacobian's angular entries (default 1)")
        p.add_argument("-o", "--output", metavar="FILE", help="PNG, SVG or PDF")
        p.add_argument("--animate", metavar="FILE", default=None,
                       help="also an animation of the robot along it (GIF, or MP4 where "
                       "ffmpeg exists)")
        p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
        p.add_argument("--json", action="store_true", help="print the curve as JSON")
        figure_options(p)
        p.set_defaults(run=cmd_self_motion)


def add_sweep(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``sweep`` command and its options to ``commands``."""
    p = commands.add_parser("sweep", help="a parameter study from a YAML spec, in chunks")
    p.add_argument("spec", metavar="SPEC.yaml", help="the sweep spec (docs/performance.md)")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="folder for the chunks and result.npz (default: SPEC-sweep)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="a process pool of N workers")
    p.add_argument("--dask", metavar="ADDRESS",
                   help="a Dask scheduler address, or 'local' for a local cluster")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(run=cmd_sweep)

