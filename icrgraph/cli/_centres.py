"""The commands on centres: icr, derive, centrode, toggles."""

from __future__ import annotations

import argparse
import math
import warnings
from collections.abc import Callable
from typing import Any

from icrgraph._report import radian_like
from icrgraph.cli._common import (
    FIGURES,
    actuator_choice,
    actuator_options,
    check_written,
    figure_options,
    from_to_count,
    held,
    link_names,
    load_mechanism,
    mechanism_argument,
    num,
    numbers,
    print_json,
    table,
)
from icrgraph.errors import IcrGraphError, UnitsWarning
from icrgraph.model._library import DEFAULT_MECHANISM

__all__ = [
    "add_centrode",
    "add_derive",
    "add_icr",
    "add_toggles",
    "cmd_centrode",
    "cmd_derive",
    "cmd_icr",
    "cmd_toggles",
]


def cmd_icr(args: argparse.Namespace) -> int:
    """``icrgraph icr``: every centre of a mobility-1 (sub-)mechanism."""
    from icrgraph.icr._plan import icr_plan

    if args.mechanism is None:
        m, without = load_mechanism(DEFAULT_MECHANISM), link_names(args.without) or ("4",)
    else:
        m, without = load_mechanism(args.mechanism), link_names(args.without)
    from icrgraph.icr._steps import BOUND, FLAGS, SINGULAR, How

    plan = icr_plan(m, without=without, actuators=actuator_choice(args, m))
    centres = plan.evaluate()
    rows = centres.rows()
    by_pair = {step.pair: step for step in plan.steps}
    singular = bool(centres.singular)
    if args.json:
        print_json({"mechanism": m.name, "without": list(without),
                     "actuators": plan.chain.actuators,
                     "locked_actuators": sorted(plan.chain.locked),
                     "bodies": list(plan.chain.bodies), "singular": singular,
                     **({"singular_reason": FLAGS[SINGULAR]} if singular else {}),
                     "bound": BOUND, "centres": rows,
                     "stalled": [list(map(plan.chain.bodies.__getitem__, s))
                                 for s in plan.stalled]})
        return 0
    print(f"instantaneous centres of {plan.chain.describe()}: {len(rows)}")
    if singular:
        print(f"singular configuration: {FLAGS[SINGULAR]}")
    lines = [("pair", "x", "y", "how")]
    for row, pair in zip(rows, plan.chain.body_pairs, strict=True):
        step = by_pair[pair]
        step = by_pair[step.twin] if step.method is How.SAME else step
        how = row["method"] if step.method is not How.REST else "no relative motion"
        if how == "joint":
            how += " " + plan.chain.pairs[step.joint].source
        if row.get("at_infinity"):
            dx, dy = row["direction"]
            where = ("at infinity", f"direction ({num(dx)}, {num(dy)})")
        elif row["x"] is None:
            where = ("undefined", "")
        else:
            where = (num(row["x"]), num(row["y"]))
        if row.get("flagged"):
            how += " (flagged: ill-conditioned)"
        lines.append((",".join(row["pair"]), *where, how))
    print("\n".join(table(lines)))
    flagged = sum(1 for row in rows if row.get("flagged"))
    print(f"accuracy: each centre given is within {BOUND:g} of the mechanism's size of the "
          "exact one" + (f", except the {flagged} flagged" if flagged else ""))
    if plan.stalled:
        names = ", ".join(plan.name(p) for p in plan.stalled)
        print(f"closure alone could not find: {names}")
    return 0


def cmd_derive(args: argparse.Namespace) -> int:
    """``icrgraph derive``: the closed form of a centre."""
    import sympy

    from icrgraph.icr._plan import icr_plan
    from icrgraph.icr._solve import PointAtInfinity, closed_form, symbolic_centre

    m = load_mechanism(args.mechanism)
    pair = link_names(args.pair)
    if len(pair) != 2:
        raise IcrGraphError(f"PAIR must name two links, such as 1,7; got {args.pair!r}")
    without = link_names(args.without)
    actuators = actuator_choice(args, m)
    plan = icr_plan(m, without=without, actuators=actuators)
    if args.steps:
        symbolic_centre(plan, *pair)   # refused as derive refuses it, before any step is printed
        steps = plan.derivation(*pair, latex=args.latex)
        if args.json:
            print_json({"mechanism": m.name, "pair": list(pair), "without": list(without),
                         "how": plan.explain(*pair),
                         "steps": [{"centre": c, "expression": e} for c, e in steps]})
            return 0
        print(f"# {plan.explain(*pair)}  ({plan.chain.describe()}), step by step:")
        print("# x_J, y_J: the position of joint J; u_J, v_J: the direction of its slide or")
        print("# slot. Homogeneous coordinates: a point (x, y, 1), a direction at infinity")
        print("# (x, y, 0); p × q is the line through points p and q, l × m the meet of lines")
        print("# l and m.")
        for centre, expression in steps:
            print(f"{centre} = {expression}")
        return 0
    form = closed_form(m, *pair, without=without, actuators=actuators)
    show: Any = str
    if args.latex:   # each symbol's name from the file, as LaTeX text
        from icrgraph._report import latex_text

        names = {symbol: rf"{key[0]}_{{\text{{{latex_text(key[2:])}}}}}"
                 for key, symbol in plan.symbols.items()}

        def show(expression: Any) -> str:
            return str(sympy.latex(expression, symbol_names=names))
    at_infinity = isinstance(form, PointAtInfinity)
    if args.json:
        where = ({"direction": [str(form.x), str(form.y)]} if isinstance(form, PointAtInfinity)
                 else {"x": str(form[0]), "y": str(form[1])})
        print_json({"mechanism": m.name, "pair": list(pair), "without": list(without),
                    "how": plan.explain(*pair), "at_infinity": at_infinity, **where})
        return 0
    print(f"# {plan.explain(*pair)}  ({plan.chain.describe()})")
    if at_infinity:
        print("# at infinity whatever the configuration: the centre is the point at infinity")
        print("# in the direction (x, y) below, the homogeneous point (x, y, 0)")
    print(f"x = {show(form[0])}")
    print(f"y = {show(form[1])}")
    return 0


def cmd_centrode(args: argparse.Namespace) -> int:
    """``icrgraph centrode``: the fixed and moving centrodes of a centre."""
    import numpy as np

    from icrgraph.analysis._centrodes import centrode

    m = held(args, load_mechanism(args.mechanism))
    pair = link_names(args.pair)
    if len(pair) != 2:
        raise IcrGraphError(f"PAIR must name two links, such as 1,3; got {args.pair!r}")
    if args.plot:
        check_written(args, [args.plot], [FIGURES])
    if args.animate:
        from icrgraph.plots import animation_suffixes

        check_written(args, [args.animate], [animation_suffixes()])
    values = None
    if args.range is not None:
        values = from_to_count(numbers(args.range), 2, 100_000)
        if values is None:
            raise IcrGraphError(f"--range {args.range!r}: give FROM:TO:COUNT, COUNT a whole "
                                "number from 2 to 100000 (degrees for an angle)")
    curve = centrode(m, *pair, input=args.input, values=values, degrees=True)
    if (values is not None and len(values) and curve.input.angular
            and radian_like(float(values[0]), float(values[-1]))):
        warnings.warn(f"--range {args.range}: read in degrees, it looks like radians; give "
                      "degrees (0:360:73 for a turn)", UnitsWarning, stacklevel=1)
    angular = curve.input.angular
    shown = np.degrees(curve.values) if angular else curve.values
    unit = "deg" if angular else "length"
    if args.json:
        def xy(row: Any) -> Any:
            return [float(v) for v in row] if np.isfinite(row).all() else None

        print_json({"mechanism": m.name, "pair": list(curve.pair), "input": curve.input.name,
                     "unit": unit, "samples": [
                         {"input": float(v), "fixed": xy(f), "moving": xy(g), "world": xy(w),
                          "speed_fixed": float(sf) if np.isfinite(sf) else None,
                          "speed_moving": float(sm) if np.isfinite(sm) else None}
                         for v, f, g, w, sf, sm in zip(shown, curve.fixed, curve.moving,
                                                        curve.world, curve.speed_fixed,
                                                        curve.speed_moving, strict=True)],
                     "undefined": "null: the centre is at infinity there"})
    else:
        a, b = curve.pair
        print(f"centrodes of ICR({a},{b}) of {m.name}, {curve.input.name} driven over "
              f"{len(curve.values)} values ({unit}); fixed: in the frame of {a}, moving: in "
              f"the frame of {b}")
        rows = [(num(v), num(f[0]), num(f[1]), num(g[0]), num(g[1]), num(sf))
                for v, f, g, sf in zip(shown, curve.fixed, curve.moving, curve.speed_fixed,
                                       strict=True)]
        rate = f"{m.units or 'length'}/{'rad' if angular else (m.units or 'length')}"
        head = (curve.input.name, "fixed x", "fixed y", "moving x", "moving y",
                f"speed ({rate})")
        widths = [max(len(r[k]) for r in [head, *rows]) for k in range(len(head))]
        for r in [head, *rows]:
            print("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)))
        steps = curve.arc_steps()
        fixed, moving = (float(np.nansum(s)) for s in steps)
        gap = abs(fixed - moving) / max(fixed, moving, 1e-300)
        said = ("equal: the centrodes roll without slipping" if gap <= 1e-3 else
                f"{gap:.1%} apart, as chords of this sampling: they roll without slipping, "
                "and a finer --range brings them together")
        print(f"arc lengths: fixed {num(fixed)}, moving {num(moving)} ({said})")
    if args.plot:
        from icrgraph import plots as plotting

        plotting.save(plotting.plot_centrode(curve), args.plot, overwrite=args.overwrite,
                      dpi=args.dpi)
        if not args.json:
            print(f"written: {args.plot}")
    if args.animate:
        from icrgraph import plots as plotting

        plotting.animate_centrode(curve, args.animate, overwrite=args.overwrite)
        if not args.json:
            print(f"written: {args.animate}")
    return 0


def cmd_toggles(args: argparse.Namespace) -> int:
    """``icrgraph toggles``: a linkage's input-output singularities."""
    from icrgraph.analysis._analysis import value_text
    from icrgraph.analysis._transmission import io_singularities

    m = held(args, load_mechanism(args.mechanism))
    if args.plot:
        check_written(args, [args.plot], [FIGURES])
    found = io_singularities(m, input=args.input, output=args.output)
    if args.plot:
        from icrgraph import plots as plotting

        plotting.save(plotting.plot_toggles(m, found), args.plot, overwrite=args.overwrite,
                      dpi=args.dpi)

    def shown(parameter: Any, value: float) -> float:
        return math.degrees(value) if parameter.angular else value

    if args.json:
        print_json({"mechanism": m.name, "singularities": [
            {"kind": s.kind, "input": s.input.name, "output": s.output.name,
             "input_value": shown(s.input, s.input_value),
             "output_value": shown(s.output, s.output_value),
             "unit": {"input": "deg" if s.input.angular else "length",
                      "output": "deg" if s.output.angular else "length"},
             "centres": s.centres or None,
             "gap": s.gap if math.isfinite(s.gap) else None} for s in found],
            "undefined": "centres, gap: null where a joint is not at the ground"})
        return 0
    if not found:
        print(f"{m.name}: no input-output singularity found")
        return 0
    if args.plot:
        print(f"written: {args.plot}")
    first = found[0]
    print(f"input-output singularities of {m.name} (input {first.input.name}, output "
          f"{first.output.name}):")
    rows = [(s.kind, f"{first.input.name} = {value_text(s.input, s.input_value)}",
             f"{first.output.name} = {value_text(s.output, s.output_value)}", s.centres)
            for s in found]
    widths = [max(len(r[k]) for r in rows) for k in range(4)]
    for r in rows:
        print("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
    return 0


def add_icr(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``icr`` command and its options to ``commands``."""
    p = commands.add_parser(
        "icr", help="all instantaneous centres of a mobility-1 mechanism or sub-mechanism")
    mechanism_argument(p, None, f"default: {DEFAULT_MECHANISM} without link 4 (the paper's "
                        "SM-B)")
    p.add_argument("--without", metavar="LINKS", help="links to remove, e.g. 4 or 2,5,6")
    actuator_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_icr)


def add_derive(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``derive`` command and its options to ``commands``."""
    p = commands.add_parser("derive", help="the closed form of one centre")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    p.add_argument("pair", metavar="PAIR", help="two links, e.g. 1,7")
    p.add_argument("--without", metavar="LINKS", help="links to remove, e.g. 4")
    actuator_options(p)
    p.add_argument("--latex", action="store_true", help="print LaTeX")
    p.add_argument("--steps", action="store_true",
                   help="the centre as the line meets the plan takes, each centre named "
                   "(instead of the expanded closed form)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_derive)


def add_centrode(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``centrode`` command and its options to ``commands``."""
    p = commands.add_parser(
        "centrode", help="the fixed and moving centrodes of one centre as the linkage moves")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    p.add_argument("pair", metavar="PAIR",
                   help="two links, e.g. 1,3: the fixed centrode in the frame of the first")
    actuator_options(p)
    p.add_argument("--input", metavar="JOINT", default=None,
                   help="the joint (or actuated link) driven (default: the actuator)")
    p.add_argument("--range", metavar="FROM:TO:COUNT", default=None,
                   help="the input's values, degrees for an angle (default: a turn in 73)")
    p.add_argument("--plot", metavar="FILE", default=None, help="draw them (PNG, SVG, PDF)")
    p.add_argument("--animate", metavar="FILE", default=None,
                   help="an animation of them rolling (GIF, or MP4 where ffmpeg exists)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--json", action="store_true", help="print JSON")
    figure_options(p)
    p.set_defaults(run=cmd_centrode)


def add_toggles(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``toggles`` command and its options to ``commands``."""
    p = commands.add_parser(
        "toggles", help="input-output singularities of a linkage: output locked, input stalls")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    actuator_options(p)
    p.add_argument("--input", metavar="JOINT", default=None,
                   help="the input joint (default: the actuated one)")
    p.add_argument("--output", metavar="JOINT", default=None,
                   help="the output joint (default: the last other joint at the ground)")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="draw the linkage at each one (PNG, SVG or PDF)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--json", action="store_true", help="print JSON")
    figure_options(p)
    p.set_defaults(run=cmd_toggles)

