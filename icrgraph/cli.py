"""The ``icrgraph`` command line. Errors in the user's input exit with status 2 and a message
that says where and how to fix it, never a traceback."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .errors import IcrGraphError, MechanismFileError
from .library import DEFAULT_MECHANISM

USAGE_ERROR = 2


def _links(text: str | None) -> tuple[str, ...]:
    if not text:
        return ()
    return tuple(part for part in text.replace(",", " ").split() if part)


def _number(value: float) -> str:
    return f"{value:.6f}".rstrip("0").rstrip(".") if value == value else "nan"


def _print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2)
    sys.stdout.write("\n")


# -- commands ---------------------------------------------------------------------------------

def cmd_list(args: argparse.Namespace) -> int:
    from .library import bundled_names, load

    rows = [(name, load(name).title) for name in bundled_names()]
    if args.json:
        _print_json([{"name": n, "title": t} for n, t in rows])
        return 0
    width = max(len(n) for n, _ in rows)
    for name, title in rows:
        print(f"{name:<{width}}  {title}")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    from .library import load

    print(load(args.mechanism).to_yaml(), end="")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from .model import Mechanism

    status = 0
    for path in args.files:
        try:
            m = Mechanism.from_yaml(Path(path))
        except MechanismFileError as exc:
            print(exc, file=sys.stderr)
            status = USAGE_ERROR
            continue
        print(f"{path}: ok ({m.name}: {len(m.links)} links, {len(m.joints)} joints)")
    return status


def _grubler_line(chain: Any) -> str:
    joints, links = len(chain.pairs), len(chain.bodies)
    return (f"M = F - 3(J - L + 1) = {joints} - 3({joints} - {links} + 1) = {chain.grubler}")


def cmd_info(args: argparse.Namespace) -> int:
    from .library import load
    from .model import Link
    from .topology import topology

    m = load(args.mechanism)
    t = topology(m, max_removed=args.max_removed)
    if args.json:
        _print_json(t.to_dict())
        return 0
    print(f"{m.name}: {m.title}" if m.title else m.name)
    if m.source:
        print(f"source: {m.source}")
    print(f"ground: {m.ground}    platform: {m.platform if m.platform is not None else '-'}")
    print(f"\nlinks ({len(m.links)}):")
    for link in m.links:
        role = "ground" if link.name == m.ground else "platform" if link.name == m.platform else ""
        drive = "actuated length" if link.actuated else ""
        joints = ", ".join(j.name for j in m.joints_of(link.name))
        print(f"  {link.name:<6} {link.label:<16} {role:<9} {drive:<16} joints {joints}")
    print(f"\njoints ({len(m.joints)}):")
    for joint in m.joints:
        where = f"at ({_number(joint.at[0])}, {_number(joint.at[1])})"
        if joint.axis is not None:
            where += f" axis ({_number(joint.axis[0])}, {_number(joint.axis[1])})"
        drive = "actuated" if joint.actuated else ""
        print(f"  {joint.name:<6} {joint.type}  links {', '.join(joint.links):<12} {where} {drive}")
    actuators = [f"{a.name} ({'length' if isinstance(a, Link) else a.type + ' joint'})"
                 for a in m.actuators]
    print(f"\nactuators ({len(actuators)}): {', '.join(actuators) if actuators else 'none'}")
    print("\nmobility (extended Chebyshev–Kutzbach–Grübler, a k-link joint counts k - 1):")
    print(f"  actuators free:   {_grubler_line(t.free):<40} at this configuration: "
          f"{t.instantaneous_free}")
    print(f"  actuators locked: {_grubler_line(t.locked):<40} at this configuration: "
          f"{t.instantaneous_locked}")
    for warning in t.warnings:
        print(f"  warning: {warning}")
    if m.platform is not None:
        print(f"\nplatform task freedom: {t.task_freedom}")
        print(f"degree of kinematic redundancy: {t.redundancy}")
        print(f"\nmobility-1 sub-mechanisms ({len(t.submechanisms)}):")
        for sub in t.submechanisms:
            print(f"  without {', '.join(sub.removed):<12} links {', '.join(sub.links)}")
    return 0


def cmd_icr(args: argparse.Namespace) -> int:
    from .icr import icr_plan
    from .library import load

    if args.mechanism is None:
        m, without = load(DEFAULT_MECHANISM), _links(args.without) or ("4",)
    else:
        m, without = load(args.mechanism), _links(args.without)
    plan = icr_plan(m, without=without)
    centres = plan.evaluate()
    rows = centres.rows()
    if args.json:
        _print_json({"mechanism": m.name, "without": list(without),
                     "actuators": plan.chain.actuators, "bodies": list(plan.chain.bodies),
                     "centres": rows,
                     "stalled": [list(map(plan.chain.bodies.__getitem__, s))
                                 for s in plan.stalled]})
        return 0
    print(f"instantaneous centres of {plan.chain.describe()}: {len(rows)}")
    print(f"  {'pair':<12} {'x':>12} {'y':>12}  how")
    for row, step in zip(rows, _steps_by_pair(plan), strict=True):
        pair = ",".join(row["pair"])
        how = row["method"]
        if how == "joint":
            how += " " + plan.chain.pairs[step.source].source
        if row.get("at_infinity"):
            dx, dy = row["direction"]
            where = f"{'at infinity, direction':>25} ({_number(dx)}, {_number(dy)})"
        elif row["x"] is None:
            where = f"{'undefined':>25}"
        else:
            where = f"{_number(row['x']):>12} {_number(row['y']):>12}"
        print(f"  {pair:<12} {where}  {how}")
    if plan.stalled:
        names = ", ".join(plan.name(p) for p in plan.stalled)
        print(f"closure alone could not find: {names}")
    return 0


def _steps_by_pair(plan: Any) -> list[Any]:
    by_pair = {step.pair: step for step in plan.steps}
    return [by_pair[pair] for pair in plan.chain.body_pairs]


def cmd_derive(args: argparse.Namespace) -> int:
    import sympy

    from .icr import closed_form, icr_plan
    from .library import load

    m = load(args.mechanism)
    pair = _links(args.pair)
    if len(pair) != 2:
        raise IcrGraphError(f"PAIR must name two links, such as 1,7; got {args.pair!r}")
    without = _links(args.without)
    x, y = closed_form(m, *pair, without=without)
    plan = icr_plan(m, without=without)
    print(f"# {plan.explain(*pair)}  ({plan.chain.describe()})")
    if args.latex:
        print(f"x = {sympy.latex(x)}")
        print(f"y = {sympy.latex(y)}")
    else:
        print(f"x = {x}")
        print(f"y = {y}")
    return 0


def _point(h: Any) -> str:
    if h[2] == 0:
        return f"at infinity ({_number(h[0])}, {_number(h[1])})"
    return f"({_number(h[0])}, {_number(h[1])})"


def _analysis_lines(a: Any) -> list[tuple[str, str]]:
    """(label, value) rows describing one configuration, shared by analyze and avoid."""
    from .avoidance import degrees
    from .geometry import canonical

    rows: list[tuple[str, str]] = []
    pose = a.positions.platform_pose(a.state)
    rows.append(("platform pose", f"({_number(pose[0])}, {_number(pose[1])}), "
                                  f"{_number(degrees(pose[2]))} deg"))
    for p, v in zip(a.redundant, a.positions.values(a.state, a.redundant), strict=True):
        rows.append((f"redundant {p.name} ({p.kind})", _value(p, v)))
    for p, v in zip(a.positions.actuators, a.positions.actuator_values(a.state), strict=True):
        rows.append((f"actuator {p.name} ({p.kind})", _value(p, v)))
    centres = canonical(a.measures.centres)
    for g in range(len(a.model.groups)):
        role = " (fixed)" if g == a.fixed_group else " (moving)" if g == a.moving_group else ""
        rows.append((f"ICR({a.mechanism.ground},{a.mechanism.platform}) "
                     f"{a.model.group_label(g)}{role}", _point(centres[g])))
    d = a.d
    rows.append(("d = moving - fixed", f"({_number(d[0])}, {_number(d[1])}), "
                                       f"|d| = {_number(float(np.hypot(*d)))}"))
    m = a.measures
    rows.append(("smallest distance", f"{_number(float(m.distance))} "
                                      f"({_number(float(m.relative))} of {_number(m.length)})"))
    rows.append(("largest distance", f"{_number(float(m.spread))} "
                                     f"({_number(float(m.spread) / m.length)} of it)"))
    power = 1 if len(a.model.groups) == 2 else 2
    rows.append(("simplex content", f"{_number(float(m.content))} "
                                    f"({_number(float(m.content) / m.length ** power)} of "
                                    f"{'it' if power == 1 else 'its square'})"))
    rows.append(("projective distance", _number(float(m.projective))))
    rows.append(("det J", f"{float(a.jacobian.determinant):.6g}"))
    rows.append(("1/cond(J)", f"{float(a.jacobian.reciprocal_condition):.6g}"))
    return rows


def _value(parameter: Any, value: float) -> str:
    from .avoidance import _edge

    text = _number(_edge(parameter, value))
    return text + (" deg" if parameter.angular else "")


def cmd_analyze(args: argparse.Namespace) -> int:
    from .avoidance import analyze
    from .library import load
    from .topology import topology

    m = load(args.mechanism)
    a = analyze(m, fixed=_links(args.fixed) or None, move=_links(args.move) or None,
                jacobian_length=args.length)
    t = topology(m)
    if args.json:
        data = a.to_dict()
        data["topology"] = t.to_dict()
        _print_json(data)
        return 0
    print(f"{m.name}: {m.title}" if m.title else m.name)
    print(f"mobility {t.mobility_free} with actuators free, {t.mobility_locked} locked; "
          f"{len(t.actuators)} actuators; task freedom {t.task_freedom}; "
          f"redundancy {t.redundancy}"
          + (f"; redundant parameter(s): {', '.join(p.name for p in a.redundant)}"
             if a.redundant else ""))
    print(f"mobility-1 sub-mechanisms: {len(a.model.submechanisms)}, "
          f"{len(a.model.groups)} distinct platform centres")
    rows = _analysis_lines(a)
    width = max(len(label) for label, _ in rows)
    for label, value in rows:
        print(f"  {label:<{width}}  {value}")
    print(f"Jacobian: q' = J [v, L w, redundant rates], v at the centroid of the platform's "
          f"pins, L = {_number(args.length)} (docs/singularity.md)")
    return 0


def cmd_avoid(args: argparse.Namespace) -> int:
    from .avoidance import avoid
    from .library import load

    m = load(args.mechanism)
    for target in (args.output, args.plot):
        if target and Path(target).exists() and not args.overwrite:
            raise FileExistsError(f"{target} exists; choose another name or pass --overwrite")
    result = avoid(m, lam=args.lam, maximize=args.maximize, fixed=_links(args.fixed) or None,
                   move=_links(args.move) or None, jacobian_length=args.length)
    if args.output:
        result.mechanism.to_yaml(args.output, overwrite=args.overwrite)
    if args.plot:
        from . import plotting

        plotting.save(plotting.plot_before_after(result), args.plot, overwrite=args.overwrite)
    if args.json:
        data = result.to_dict()
        data["written"] = args.output
        _print_json(data)
        return 0
    print(f"{m.name}: {result.method}, platform pose held fixed")
    if result.target is not None:
        print(f"  target R* = S + lambda d = ({_number(result.target[0])}, "
              f"{_number(result.target[1])})")
    parameter = result.before.redundant[0] if len(result.before.redundant) == 1 else None
    if parameter is not None and result.rejected:
        print("  rejected sign changes at poles (a centre through infinity): "
              + ", ".join(_value(parameter, v) for v in result.rejected))
    if parameter is not None and result.alternatives:
        print("  other solutions, farther along the self-motion: "
              + ", ".join(_value(parameter, v) for v in result.alternatives))
    before, after = _analysis_lines(result.before), _analysis_lines(result.after)
    width = max(len(label) for label, _ in before)
    column = max(len(value) for _, value in before)
    print(f"  {'':<{width}}  {'before':<{column}}  after")
    for (label, old), (_, new) in zip(before, after, strict=True):
        print(f"  {label:<{width}}  {old:<{column}}  {new}")
    print(f"  platform pose change: {result.pose_change:.3g}")
    for written in (args.output, args.plot):
        if written:
            print(f"written: {written}")
    return 0


def _figure_path(args: argparse.Namespace, default: str) -> str:
    path = args.output or default
    if Path(path).exists() and not args.overwrite:
        raise FileExistsError(f"{path} exists; choose another name (-o) or pass --overwrite")
    if Path(path).suffix.lower() not in (".png", ".svg", ".pdf"):
        raise IcrGraphError(f"{path}: the picture's file must end in .png, .svg or .pdf")
    return path


def cmd_plot(args: argparse.Namespace) -> int:
    from . import plotting
    from .library import load

    m = load(args.mechanism)
    without = _links(args.without)
    suffix = ("-without-" + "-".join(without) if without else "") + (
        "-circle" if args.circle_diagram else "")
    path = _figure_path(args, f"{m.name}{suffix}.png")
    if args.circle_diagram:
        ax = plotting.plot_circle_diagram(m, without=without)
    else:
        ax = plotting.plot_mechanism(m, centres=args.icr, without=without,
                                     kennedy_lines=args.icr, platform_centres=args.centres)
    plotting.save(ax, path, overwrite=args.overwrite)
    print(f"written: {path}")
    return 0


def cmd_map(args: argparse.Namespace) -> int:
    import math

    from . import plotting
    from .library import load

    m = load(args.mechanism)
    path = _figure_path(args, f"{m.name}-map.png")
    orientation: Any = None
    if args.orientation is not None:
        try:
            parts = [float(v) for v in args.orientation.split(":")]
        except ValueError:
            parts = []
        if len(parts) == 1:
            orientation = math.radians(parts[0])
        elif len(parts) == 3 and parts[2] >= 1:
            orientation = np.radians(np.linspace(parts[0], parts[1], int(parts[2])))
        else:
            raise IcrGraphError(f"--orientation {args.orientation!r}: give DEG, or FROM:TO:COUNT "
                                "for the worst over a range of orientations")
    result = plotting.singularity_map(m, grid=args.grid, orientation=orientation,
                                      mode="maximize" if args.maximize else "fixed",
                                      measure=args.measure)
    ax = plotting.plot_singularity_map(result)
    plotting.save(ax, path, overwrite=args.overwrite)
    reachable = np.isfinite(result.values)
    print(f"{m.name}: {args.measure} over a {args.grid} x {args.grid} grid, "
          f"{reachable.mean():.0%} reachable, from {np.nanmin(result.values):.4g} "
          f"to {np.nanmax(result.values):.4g}" if reachable.any() else
          f"{m.name}: no grid point is reachable")
    print(f"written: {path}")
    return 0


def cmd_self_motion(args: argparse.Namespace) -> int:
    from . import plotting
    from .library import load

    m = load(args.mechanism)
    path = _figure_path(args, f"{m.name}-self-motion.png")
    ax = plotting.plot_self_motion(m, measure=args.measure, jacobian_length=args.length)
    plotting.save(ax, path, overwrite=args.overwrite)
    print(f"written: {path}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from .sweep import SweepSpec, executor_for, run_sweep

    spec = SweepSpec.from_yaml(args.spec)
    output = args.output or str(Path(args.spec).with_suffix("")) + "-sweep"
    executor, closer = executor_for(args.workers, args.dask)
    try:
        values = run_sweep(spec, output, executor=executor)
    finally:
        closer.close()
    finite = np.isfinite(values)
    designs, poses, redundant = spec.shape()
    print(f"sweep of {spec.mechanism}: {designs} design(s) x {poses} pose(s) x "
          f"{redundant} redundant value(s) = {values.size} points, {finite.mean():.0%} "
          "reachable" + (f", {spec.measure} from {np.nanmin(values):.4g} to "
                         f"{np.nanmax(values):.4g}" if finite.any() else ""))
    print(f"written: {Path(output) / 'result.npz'}")
    return 0


# -- entry point ------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="icrgraph",
        description="Instantaneous kinematics of planar mechanisms. MECH is a YAML file or "
        f"the name of a bundled mechanism (`icrgraph list`); without it, {DEFAULT_MECHANISM}.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = commands.add_parser("list", help="the bundled mechanisms")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=cmd_list)

    p = commands.add_parser("show", help="print a mechanism in the file format")
    p.add_argument("mechanism", nargs="?", default=DEFAULT_MECHANISM, metavar="MECH")
    p.set_defaults(run=cmd_show)

    p = commands.add_parser("validate", help="check mechanism files, reporting every problem")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.set_defaults(run=cmd_validate)

    p = commands.add_parser("info", help="links, joints, mobility, redundancy, sub-mechanisms")
    p.add_argument("mechanism", nargs="?", default=DEFAULT_MECHANISM, metavar="MECH")
    p.add_argument("--json", action="store_true", help="the same as JSON")
    p.add_argument("--max-removed", type=int, default=None, metavar="K",
                   help="try removals of at most K links when enumerating sub-mechanisms")
    p.set_defaults(run=cmd_info)

    p = commands.add_parser(
        "icr", help="all instantaneous centres of a mobility-1 mechanism or sub-mechanism")
    p.add_argument("mechanism", nargs="?", default=None, metavar="MECH",
                   help=f"default: {DEFAULT_MECHANISM} without link 4 (the paper's SM-B)")
    p.add_argument("--without", metavar="LINKS", help="links to remove, e.g. 4 or 2,5,6")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=cmd_icr)

    p = commands.add_parser("derive", help="the closed form of one centre")
    p.add_argument("mechanism", metavar="MECH")
    p.add_argument("pair", metavar="PAIR", help="two links, e.g. 1,7")
    p.add_argument("--without", metavar="LINKS", help="links to remove, e.g. 4")
    p.add_argument("--latex", action="store_true", help="print LaTeX")
    p.set_defaults(run=cmd_derive)
    p = commands.add_parser(
        "analyze", help="distance to singularity: sub-mechanism centres, measures, Jacobian")
    p.add_argument("mechanism", nargs="?", default=DEFAULT_MECHANISM, metavar="MECH")
    p.add_argument("--json", action="store_true")
    p.add_argument("--fixed", metavar="LINKS",
                   help="the fixed centre: that of the sub-mechanism without LINKS")
    p.add_argument("--move", metavar="LINKS",
                   help="the moving centre: that of the sub-mechanism without LINKS")
    p.add_argument("--length", type=float, default=1.0, metavar="L",
                   help="characteristic length for the Jacobian's angular columns (default 1)")
    p.set_defaults(run=cmd_analyze)

    p = commands.add_parser(
        "avoid", help="reconfigure through the redundancy, platform fixed, away from singularity")
    p.add_argument("mechanism", nargs="?", default=DEFAULT_MECHANISM, metavar="MECH")
    how = p.add_mutually_exclusive_group(required=True)
    how.add_argument("--lambda", dest="lam", type=float, metavar="L",
                     help="move the moving centre to R* = S + L d (L > 1)")
    how.add_argument("--maximize", metavar="MEASURE",
                     choices=["distance", "content", "projective", "spread"],
                     help="maximise distance, content, projective or spread")
    p.add_argument("-o", "--output", metavar="FILE", help="write the new configuration here")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--json", action="store_true")
    p.add_argument("--fixed", metavar="LINKS")
    p.add_argument("--move", metavar="LINKS")
    p.add_argument("--length", type=float, default=1.0, metavar="L")
    p.add_argument("--plot", metavar="FILE", help="the before/after figure")
    p.set_defaults(run=cmd_avoid)
    p = commands.add_parser("plot", help="draw a mechanism, its centres or a circle diagram")
    p.add_argument("mechanism", nargs="?", default=DEFAULT_MECHANISM, metavar="MECH")
    p.add_argument("-o", "--output", metavar="FILE", help="PNG, SVG or PDF (by the suffix)")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--icr", action="store_true",
                   help="every centre, and the Kennedy lines that found ICR(ground, platform)")
    p.add_argument("--centres", action="store_true",
                   help="ICR(ground, platform) of every sub-mechanism and the vector d")
    p.add_argument("--without", metavar="LINKS", help="a sub-mechanism: links removed")
    p.add_argument("--circle-diagram", action="store_true", help="the circle diagram instead")
    p.set_defaults(run=cmd_plot)

    p = commands.add_parser("map", help="distance to singularity over platform positions")
    p.add_argument("mechanism", nargs="?", default=DEFAULT_MECHANISM, metavar="MECH")
    p.add_argument("--grid", type=int, default=100, metavar="N")
    p.add_argument("--orientation", default=None, metavar="DEG",
                   help="platform orientation in degrees (default: as in the file), or "
                   "FROM:TO:COUNT for the worst over a range of orientations")
    p.add_argument("--maximize", action="store_true",
                   help="choose the redundant parameters for the largest value at each point")
    p.add_argument("--measure", default="distance",
                   choices=["distance", "projective", "content", "spread"])
    p.add_argument("-o", "--output", metavar="FILE")
    p.add_argument("--overwrite", action="store_true")
    p.set_defaults(run=cmd_map)

    p = commands.add_parser("self-motion",
                            help="distance and 1/cond(J) along the self-motion")
    p.add_argument("mechanism", nargs="?", default=DEFAULT_MECHANISM, metavar="MECH")
    p.add_argument("--measure", default="distance",
                   choices=["distance", "projective", "content", "spread"])
    p.add_argument("--length", type=float, default=1.0, metavar="L")
    p.add_argument("-o", "--output", metavar="FILE")
    p.add_argument("--overwrite", action="store_true")
    p.set_defaults(run=cmd_self_motion)
    p = commands.add_parser("sweep", help="a parameter study from a YAML spec, in chunks")
    p.add_argument("spec", metavar="SPEC.yaml")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="folder for the chunks and result.npz (default: SPEC-sweep)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="a process pool of N workers")
    p.add_argument("--dask", metavar="ADDRESS",
                   help="a Dask scheduler address, or 'local' for a local cluster")
    p.set_defaults(run=cmd_sweep)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except MechanismFileError as exc:
        print(exc, file=sys.stderr)
        return USAGE_ERROR
    except (IcrGraphError, KeyError, FileExistsError, ValueError) as exc:
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"icrgraph {args.command}: {message}", file=sys.stderr)
        return USAGE_ERROR
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
