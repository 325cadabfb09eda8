"""The ``icrgraph`` command line.

Errors in the user's input or request (:class:`~icrgraph.errors.IcrGraphError`) exit with
status 2 and a message that says where and how to fix it; anything else is a bug in icrgraph
and keeps its traceback. Output paths are checked before any long computation; JSON output
never holds NaN or Infinity.
"""

from __future__ import annotations

import argparse
import math
import re
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from icrgraph import __version__
from icrgraph.errors import FileProblemsError, IcrGraphError, MechanismFileError
from icrgraph.model._library import DEFAULT_MECHANISM

USAGE_ERROR = 2
FIGURES = (".png", ".svg", ".pdf")


def _links(text: str | None) -> tuple[str, ...]:
    if not text:
        return ()
    return tuple(part for part in text.replace(",", " ").split() if part)


def _print_json(data: Any) -> None:
    from icrgraph._report import dumps

    sys.stdout.write(dumps(data) + "\n")


def _num(value: Any, reason: str = "") -> str:
    from icrgraph._report import text

    return text(value, reason)


def _is_file(name: str | None) -> bool:
    try:
        return bool(name) and Path(name).is_file()
    except OSError:
        return False


def _load(name: str | None) -> Any:
    from icrgraph.model._library import load

    return load(name)


def _actuators(args: argparse.Namespace, mechanism: Any) -> Any:
    """Return the ``actuators=`` choice from ``--lock`` / ``--free`` (default: auto)."""
    lock, free = _links(getattr(args, "lock", None)), _links(getattr(args, "free", None))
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


def _table(rows: Sequence[tuple[str, ...]], indent: str = "  ") -> list[str]:
    """Rows as aligned columns (every column as wide as its widest cell)."""
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))] if rows else []
    return [indent + "  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True))
            .rstrip() for r in rows]


# -- commands ---------------------------------------------------------------------------------

def cmd_list(args: argparse.Namespace) -> int:
    """``icrgraph list``: the bundled mechanisms."""
    from icrgraph.model._library import bundled_names

    rows = [(name, _load(name).title) for name in bundled_names()]
    if args.json:
        _print_json([{"name": n, "title": t} for n, t in rows])
        return 0
    print("\n".join(_table(rows, indent="")))
    return 0


def cmd_cache(args: argparse.Namespace) -> int:
    """``icrgraph cache``: where the compiled kernels are kept, how much, and clearing them."""
    from icrgraph.backend._compiled import cache_files, cache_folder, clear_cache

    warmed = []
    if args.warm:
        from icrgraph._warm import warm

        warmed = warm()
    folder = cache_folder()
    files = cache_files()
    modules = sum(f.suffix == ".py" for f in files)
    size = sum(f.stat().st_size for f in files if f.exists())   # (one may go meanwhile)
    removed = freed = 0
    if args.clear:
        removed, freed = clear_cache()
    if args.json:
        _print_json({"folder": str(folder), "kernels": modules, "files": len(files),
                     "bytes": size, **({"removed": removed, "freed": freed}
                                       if args.clear else {}),
                     **({"warmed": {name: round(t, 3) for name, t in warmed}}
                        if args.warm else {})})
        return 0
    if warmed:
        print("\n".join(_table([(name, f"{t:.1f} s CPU") for name, t in warmed], indent="")))
        print(f"compiled (or loaded) in {sum(t for _, t in warmed):.1f} s of CPU; every robot "
              "uses these kernels")
    print("\n".join(_table([("folder", str(folder)), ("kernels", str(modules)),
                             ("files", str(len(files))), ("size", f"{size / 1e6:.1f} MB")],
                            indent="")))
    if args.clear:
        print(f"removed {removed} files ({freed / 1e6:.1f} MB); kernels are compiled again "
              "when next needed")
    elif files:
        print("`icrgraph cache --clear` removes them (ICRGRAPH_CACHE_DIR moves the folder)")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    """``icrgraph show``: a mechanism in the file format."""
    print(_load(args.mechanism).to_yaml(), end="")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    """``icrgraph validate``: every problem of each file."""
    from icrgraph.model._library import bundled_names, bundled_path
    from icrgraph.model._mechanism import Mechanism

    status, report = 0, []
    for path in args.files:
        source = bundled_path(path) if path in bundled_names() and not _is_file(path) else path
        try:
            m = Mechanism.from_yaml(Path(source), filename=path)
        except MechanismFileError as exc:
            if not args.json:
                print(exc, file=sys.stderr)
            report.append({"file": path, "ok": False,
                           "problems": [p.format(path) for p in exc.problems]})
            status = USAGE_ERROR
            continue
        report.append({"file": path, "ok": True, "name": m.name, "links": len(m.links),
                       "joints": len(m.joints)})
        if not args.json:
            print(f"{path}: ok ({m.name}: {len(m.links)} links, {len(m.joints)} joints)")
    if args.json:
        _print_json(report)
    return status


def _grubler_line(chain: Any) -> str:
    joints, links = len(chain.pairs), len(chain.bodies)
    return (f"M = F - 3(J - L + 1) = {chain.freedoms} - 3({joints} - {links} + 1) = "
            f"{chain.grubler}")


def cmd_info(args: argparse.Namespace) -> int:
    """``icrgraph info``: topology: mobility, actuators, redundancy, sub-mechanisms."""
    from icrgraph.model._parts import Link
    from icrgraph.structure._topology import topology

    m = _load(args.mechanism)
    t = topology(m, max_removed=args.max_removed)
    if args.json:
        _print_json(t.to_dict())
        return 0
    print(f"{m.name}: {m.title}" if m.title else m.name)
    if m.source:
        print(f"source: {m.source}")
    print(f"ground: {m.ground}    platform: {m.platform if m.platform is not None else '-'}")
    print(f"\nlinks ({len(m.links)}):")
    rows = []
    for link in m.links:
        role = "ground" if link.name == m.ground else "platform" if link.name == m.platform else ""
        rows.append((link.name, link.label, role, "actuated length" if link.actuated else "",
                     "joints " + ", ".join(j.name for j in m.joints_of(link.name))))
    print("\n".join(_table(rows)))
    print(f"\njoints ({len(m.joints)}):")
    rows = []
    for joint in m.joints:
        where = f"at ({_num(joint.at[0])}, {_num(joint.at[1])})"
        if joint.axis is not None:
            where += f" axis ({_num(joint.axis[0])}, {_num(joint.axis[1])})"
        rows.append((joint.name, joint.type, "links " + ", ".join(joint.links), where,
                     "actuated" if joint.actuated else ""))
    print("\n".join(_table(rows)))
    actuators = [f"{a.name} ({'length' if isinstance(a, Link) else a.type + ' joint'})"
                 for a in m.actuators]
    print(f"\nactuators ({len(actuators)}): {', '.join(actuators) if actuators else 'none'}")
    print("\nmobility (extended Chebyshev–Kutzbach–Grübler, a k-link joint counts k - 1):")
    print("\n".join(_table([
        ("actuators free:", _grubler_line(t.free), f"at this configuration: "
         f"{t.instantaneous_free}"),
        ("actuators locked:", _grubler_line(t.locked), f"at this configuration: "
         f"{t.instantaneous_locked}")])))
    if t.locked.grubler < 0 and t.instantaneous_locked == 0:
        print(f"  locked, the chain is over-constrained by {-t.locked.grubler}"
              + (": more actuators than freedoms" if t.actuation_redundancy else
                 " (a structure with redundant constraints)"))
    for warning in t.warnings:
        print(f"  warning: {warning}")
    if m.platform is not None:
        print(f"\nplatform task freedom: {t.task_freedom}")
        print(f"degree of kinematic redundancy: {t.kinematic_redundancy}"
              "  (mobility with actuators free - task freedom)")
        print(f"degree of actuation redundancy: {t.actuation_redundancy}"
              "  (actuators - mobility with actuators free)")
        print(f"\nmobility-1 sub-mechanisms ({len(t.submechanisms)}):")
        print("\n".join(_table([("without " + ", ".join(s.removed), "links " + ", ".join(s.links))
                                for s in t.submechanisms])))
    return 0


def cmd_icr(args: argparse.Namespace) -> int:
    """``icrgraph icr``: every centre of a mobility-1 (sub-)mechanism."""
    from icrgraph.icr._plan import icr_plan

    if args.mechanism is None:
        m, without = _load(DEFAULT_MECHANISM), _links(args.without) or ("4",)
    else:
        m, without = _load(args.mechanism), _links(args.without)
    from icrgraph.icr._steps import BOUND, FLAGS, SINGULAR

    plan = icr_plan(m, without=without, actuators=_actuators(args, m))
    centres = plan.evaluate()
    rows = centres.rows()
    by_pair = {step.pair: step for step in plan.steps}
    singular = bool(centres.singular)
    if args.json:
        _print_json({"mechanism": m.name, "without": list(without),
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
    table = [("pair", "x", "y", "how")]
    for row, pair in zip(rows, plan.chain.body_pairs, strict=True):
        step = by_pair[pair]
        step = by_pair[step.same] if step.method == "same" else step
        how = row["method"] if step.method != "rest" else "no relative motion"
        if how == "joint":
            how += " " + plan.chain.pairs[step.source].source
        if row.get("at_infinity"):
            dx, dy = row["direction"]
            where = ("at infinity", f"direction ({_num(dx)}, {_num(dy)})")
        elif row["x"] is None:
            where = ("undefined", "")
        else:
            where = (_num(row["x"]), _num(row["y"]))
        if row.get("flagged"):
            how += " (flagged: ill-conditioned)"
        table.append((",".join(row["pair"]), *where, how))
    print("\n".join(_table(table)))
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
    from icrgraph.icr._solve import PointAtInfinity, closed_form

    m = _load(args.mechanism)
    pair = _links(args.pair)
    if len(pair) != 2:
        raise IcrGraphError(f"PAIR must name two links, such as 1,7; got {args.pair!r}")
    without = _links(args.without)
    actuators = _actuators(args, m)
    plan = icr_plan(m, without=without, actuators=actuators)
    if args.steps:
        steps = plan.derivation(*pair, latex=args.latex)
        if args.json:
            _print_json({"mechanism": m.name, "pair": list(pair), "without": list(without),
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
    show = sympy.latex if args.latex else str
    at_infinity = isinstance(form, PointAtInfinity)
    if args.json:
        _print_json({"mechanism": m.name, "pair": list(pair), "without": list(without),
                     "how": plan.explain(*pair), "at_infinity": at_infinity,
                     **({"direction": [str(form.x), str(form.y)]} if at_infinity else
                        {"x": str(form[0]), "y": str(form[1])})})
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

    m = _load(args.mechanism)
    pair = _links(args.pair)
    if len(pair) != 2:
        raise IcrGraphError(f"PAIR must name two links, such as 1,3; got {args.pair!r}")
    if args.plot:
        _check_written(args, [args.plot], [FIGURES])
    if args.animate:
        from icrgraph.plots._figures import animation_suffixes

        _check_written(args, [args.animate], [animation_suffixes()])
    values = None
    if args.range is not None:
        values = _from_to_count(_numbers(args.range), 2, 100_000)
        if values is None:
            raise IcrGraphError(f"--range {args.range!r}: give FROM:TO:COUNT, COUNT a whole "
                                "number from 2 to 100000 (degrees for an angle)")
    curve = centrode(m, *pair, input=args.input, values=values, degrees=True)
    angular = curve.input.angular
    shown = np.degrees(curve.values) if angular else curve.values
    unit = "deg" if angular else "length"
    if args.json:
        def xy(row: Any) -> Any:
            return [float(v) for v in row] if np.isfinite(row).all() else None

        _print_json({"mechanism": m.name, "pair": list(curve.pair), "input": curve.input.name,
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
        rows = [(_num(v), _num(f[0]), _num(f[1]), _num(g[0]), _num(g[1]), _num(sf))
                for v, f, g, sf in zip(shown, curve.fixed, curve.moving, curve.speed_fixed,
                                       strict=True)]
        head = (curve.input.name, "fixed x", "fixed y", "moving x", "moving y", "speed")
        widths = [max(len(r[k]) for r in [head, *rows]) for k in range(len(head))]
        for r in [head, *rows]:
            print("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)))
        steps = curve.arc_steps()
        fixed, moving = (float(np.nansum(s)) for s in steps)
        gap = abs(fixed - moving) / max(fixed, moving, 1e-300)
        said = ("equal: the centrodes roll without slipping" if gap <= 1e-3 else
                f"{gap:.1%} apart, as chords of this sampling: they roll without slipping, "
                "and a finer --range brings them together")
        print(f"arc lengths: fixed {_num(fixed)}, moving {_num(moving)} ({said})")
    if args.plot:
        from icrgraph.plots import _figures as plotting

        plotting.save(plotting.plot_centrode(curve), args.plot, overwrite=args.overwrite,
                      dpi=args.dpi)
        if not args.json:
            print(f"written: {args.plot}")
    if args.animate:
        from icrgraph.plots import _figures as plotting

        plotting.animate_centrode(curve, args.animate, overwrite=args.overwrite)
        if not args.json:
            print(f"written: {args.animate}")
    return 0


def cmd_toggles(args: argparse.Namespace) -> int:
    """``icrgraph toggles``: a linkage's input-output singularities."""
    import math

    from icrgraph.analysis._avoidance import value_text
    from icrgraph.analysis._transmission import io_singularities

    m = _load(args.mechanism)
    if args.plot:
        _check_written(args, [args.plot], [FIGURES])
    found = io_singularities(m, input=args.input, output=args.output)
    if args.plot:
        from icrgraph.plots import _figures as plotting

        plotting.save(plotting.plot_toggles(m, found), args.plot, overwrite=args.overwrite,
                      dpi=args.dpi)

    def shown(parameter: Any, value: float) -> float:
        return math.degrees(value) if parameter.angular else value

    if args.json:
        _print_json({"mechanism": m.name, "singularities": [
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


def _robot_header(robot: Any) -> list[str]:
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
    from icrgraph.analysis._avoidance import analyze, value_text
    from icrgraph.robot._robot import Robot

    m = _load(args.mechanism)
    robot = Robot.of(m)
    a = analyze(robot, fixed=_links(args.fixed) or None, move=_links(args.move) or None,
                jacobian_length=args.length)
    if args.json:
        data = a.to_dict()
        data["topology"] = robot.structure.to_dict()
        data["arcs"] = [arc.to_dict() for arc in a.arcs]
        _print_json(data)
        return 0
    print("\n".join(_robot_header(robot)))
    rows = a.rows()
    for arc in a.arcs:
        low, high = arc.margins
        if arc.low_end == "singular":
            rows.append((f"singularity-free arc of {arc.parameter.name}",
                         "none: the configuration is singular"))
            continue
        rows.append((f"singularity-free arc of {arc.parameter.name}",
                     f"[{value_text(arc.parameter, arc.low)}, "
                     f"{value_text(arc.parameter, arc.high)}], "
                     f"margins {value_text(arc.parameter, low)} below, "
                     f"{value_text(arc.parameter, high)} above (ends: {arc.low_end}, "
                     f"{arc.high_end})"))
    print("\n".join(_table(rows)))
    print(f"Jacobian: q' = J [v, L w, redundant rates], v at the centroid of the platform's "
          f"pins, L = {_num(args.length)} (docs/singularity.md)")
    return 0


def cmd_avoid(args: argparse.Namespace) -> int:
    """``icrgraph avoid``: reconfigure a redundant robot, the platform held."""
    from icrgraph.analysis._avoidance import avoid, value_text
    from icrgraph.robot._robot import Robot

    m = _load(args.mechanism)
    _check_written(args, [args.output, args.plot], [(".yaml", ".yml"), FIGURES])
    result = avoid(Robot.of(m), lam=args.lam, maximize=args.maximize,
                   fixed=_links(args.fixed) or None, move=_links(args.move) or None,
                   jacobian_length=args.length, cross_singularities=args.cross_singularities)
    for warning in result.warnings:
        print(f"icrgraph avoid: WARNING: {warning}", file=sys.stderr)
    figure = None
    if args.plot:   # drawn before anything is written, so that a failure writes nothing
        from icrgraph.plots import _figures as plotting

        figure = plotting.plot_before_after(result)
    if args.output:
        result.mechanism.to_yaml(args.output, overwrite=args.overwrite)
    if figure is not None:
        from icrgraph.plots import _figures as plotting

        plotting.save(figure, args.plot, overwrite=args.overwrite, dpi=args.dpi)
    if args.json:
        data = result.to_dict()
        data["written"] = [p for p in (args.output, args.plot) if p]
        _print_json(data)
        return 0
    print(f"{m.name}: {result.method}, platform pose held fixed")
    if result.target is not None:
        print(f"  target R* = S + lambda d = ({_num(result.target[0])}, "
              f"{_num(result.target[1])})")
    parameter = result.before.redundant[0] if len(result.before.redundant) == 1 else None
    if parameter is not None and result.rejected:
        print("  rejected sign changes at poles (a centre through infinity): "
              + ", ".join(value_text(parameter, v) for v in result.rejected))
    if parameter is not None and result.alternatives:
        print("  other solutions, farther along the self-motion: "
              + ", ".join(value_text(parameter, v) for v in result.alternatives))
    if result.arc is not None:
        arc = result.arc
        print(f"  singularity-free arc of {arc.parameter.name}: "
              f"[{value_text(arc.parameter, arc.low)}, {value_text(arc.parameter, arc.high)}]"
              f" (ends: {arc.low_end}, {arc.high_end})")
    print(f"  singularities crossed: {result.crossed}"
          + ("" if not result.crossed else " (asked for with --cross-singularities: the real "
             "robot cannot make this move)"))
    before, after = result.before.rows(), result.after.rows()
    rows = [("", "before", "after")]
    rows += [(label, old, new) for (label, old), (_, new) in zip(before, after, strict=True)]
    print("\n".join(_table(rows)))
    print(f"  platform pose change: {result.pose_change:.3g}")
    for written in (args.output, args.plot):
        if written:
            print(f"written: {written}")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    """``icrgraph view``: the interactive viewer's page."""
    from icrgraph.measures import measure as lookup
    from icrgraph.plots._viewer import view

    m = _load(args.mechanism)
    lookup(args.measure)
    _check_written(args, [args.output], [(".html", ".htm")])
    page = view(m, frames=args.frames, measure=args.measure)
    page.write(args.output, overwrite=args.overwrite)
    frames = len(page.data["frames"])
    if args.json:
        _print_json({"mechanism": m.name, "written": [args.output], "frames": frames,
                     "kind": page.data["kind"], "parameter": page.data["parameter"]})
        return 0
    print(f"written: {args.output} ({frames} frames of {m.name}, "
          f"{page.data['kind']} along {page.data['parameter']}; open it in a browser)")
    return 0


def _check_written(args: argparse.Namespace, paths: list[Any], suffixes: list[Any]) -> None:
    """Check the files a command will write before it works, its mechanism among the inputs.

    See :func:`~icrgraph._files.check_outputs`.
    """
    from icrgraph._files import check_outputs

    inputs = [args.mechanism] if _is_file(getattr(args, "mechanism", None)) else []
    check_outputs(paths, overwrite=args.overwrite, suffixes=suffixes, inputs=inputs)


def _figure_path(args: argparse.Namespace, default: str) -> str:
    path = args.output or default
    _check_written(args, [path], [FIGURES])
    return path


def cmd_plot(args: argparse.Namespace) -> int:
    """``icrgraph plot``: draw a mechanism, its centres or its circle diagram."""
    from icrgraph.plots import _figures as plotting

    m = _load(args.mechanism)
    without = _links(args.without)
    suffix = ("-without-" + "-".join(without) if without else "") + (
        "-circle" if args.circle_diagram else "")
    path = _figure_path(args, f"{m.name}{suffix}.png")
    actuators = _actuators(args, m)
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


def _numbers(text: str) -> list[float]:
    """Return the colon-separated numbers of an option's value (none if one is not a number)."""
    try:
        return [float(v) for v in text.split(":")]
    except ValueError:
        return []


def _from_to_count(parts: list[float], least: int, most: int) -> Any:
    """Return ``np.linspace(FROM, TO, COUNT)`` of FROM:TO:COUNT, or None if it is not one.

    COUNT is a whole number from ``least`` to ``most``.
    """
    import numpy as np

    if (len(parts) == 3 and all(np.isfinite(parts)) and float(parts[2]).is_integer()
            and least <= parts[2] <= most):
        return np.linspace(parts[0], parts[1], int(parts[2]))
    return None


def _orientation(text: str | None) -> Any:
    import math

    if text is None:
        return None
    parts = _numbers(text)
    if len(parts) == 1 and math.isfinite(parts[0]):
        return parts[0]
    found = _from_to_count(parts, 1, 3600)
    if found is None:
        raise IcrGraphError(f"--orientation {text!r}: give DEG, or FROM:TO:COUNT (COUNT a "
                            "whole number from 1 to 3600) for the worst over a range of "
                            "orientations")
    return found


def cmd_map(args: argparse.Namespace) -> int:
    """``icrgraph map``: a measure over platform positions."""
    import numpy as np

    from icrgraph.analysis._maps import singularity_map
    from icrgraph.plots import _figures as plotting
    from icrgraph.robot._robot import Robot

    m = _load(args.mechanism)
    if args.grid < 2:
        raise IcrGraphError(f"--grid {args.grid}: the grid needs at least 2 points a side")
    path = _figure_path(args, f"{m.name}-map.png")
    result = singularity_map(Robot.of(m), grid=args.grid,
                             orientation=_orientation(args.orientation), degrees=True,
                             mode="maximize" if args.maximize else "fixed",
                             measure=args.measure, kind=args.type)
    ax = plotting.plot_singularity_map(result)
    plotting.save(ax, path, overwrite=args.overwrite, dpi=args.dpi)
    reachable = np.isfinite(result.values)
    summary = {"mechanism": m.name, "measure": args.measure, "type": args.type,
               "grid": args.grid,
               "reachable": float(reachable.mean()),
               "smallest": float(np.min(result.values[reachable])) if reachable.any() else None,
               "largest": float(np.max(result.values[reachable])) if reachable.any() else None,
               "written": path}
    if args.json:
        if not reachable.any():
            summary["undefined"] = {"smallest": "no grid point is reachable",
                                    "largest": "no grid point is reachable"}
        _print_json(summary)
        return 0
    if reachable.any():
        what = {"direct": args.measure, "inverse": "inverse (leg) distance",
                "both": f"the smaller of {args.measure} and the inverse distance"}[args.type]
        print(f"{m.name}: {what} over a {args.grid} x {args.grid} grid, "
              f"{reachable.mean():.0%} reachable, from {summary['smallest']:.4g} to "
              f"{summary['largest']:.4g}")
    else:
        print(f"{m.name}: no grid point is reachable")
    print(f"written: {path}")
    return 0


def cmd_self_motion(args: argparse.Namespace) -> int:
    """``icrgraph self-motion``: a measure along the self-motion."""
    from icrgraph.analysis._maps import self_motion_curve
    from icrgraph.plots import _figures as plotting
    from icrgraph.robot._robot import Robot

    m = _load(args.mechanism)
    path = _figure_path(args, f"{m.name}-self-motion.png")
    if args.animate:
        _check_written(args, [args.animate], [plotting.animation_suffixes()])
    curve = self_motion_curve(Robot.of(m), measure=args.measure, jacobian_length=args.length)
    plotting.save(plotting.plot_self_motion(curve), path, overwrite=args.overwrite,
                  dpi=args.dpi)
    written = [path]
    if args.animate:
        plotting.animate_self_motion(Robot.of(m), args.animate, overwrite=args.overwrite)
        written.append(args.animate)
    if args.json:
        from icrgraph.analysis._avoidance import edge_value

        _print_json({"mechanism": m.name, "parameter": curve.parameter.name,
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
        _print_json(summary)
        return 0
    print(f"sweep of {spec.mechanism}: {designs} design(s) x {poses} pose(s) x "
          f"{redundant} redundant value(s) = {values.size} points, {finite.mean():.0%} "
          "reachable" + (f", {spec.measure} from {summary['smallest']:.4g} to "
                         f"{summary['largest']:.4g}" if finite.any() else ""))
    print(f"written: {summary['written']}")
    return 0


# -- entry point ------------------------------------------------------------------------------

def _mechanism_argument(p: argparse.ArgumentParser, default: str | None = DEFAULT_MECHANISM,
                        help: str | None = None) -> None:
    p.add_argument("mechanism", nargs="?", default=default, metavar="MECH",
                   help=help or f"a YAML file or a bundled name (default: {default})")


def _actuator_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--lock", metavar="NAMES",
                   help="lock these actuators and free the others, e.g. A1,A2")
    p.add_argument("--free", metavar="NAMES",
                   help="free these actuators and lock the others, e.g. 5")


def _pose(text: str, option: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(v) for v in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise IcrGraphError(f"{option} {text!r}: write the pose as X,Y,PHI (PHI in degrees), "
                            "such as 8,6,0")
    return values  # type: ignore[return-value]


def cmd_plan(args: argparse.Namespace) -> int:
    """``icrgraph plan``: plan the redundancy along a platform path."""
    from icrgraph._files import check_outputs
    from icrgraph._report import progress
    from icrgraph.analysis._paths import PlatformPath
    from icrgraph.analysis._planning import (
        METHODS,
        compare,
        csv_beside,
        plan_between,
        plans_to_dict,
        write_plans,
    )
    from icrgraph.robot._robot import Robot

    m = _load(args.mechanism)
    robot = Robot.of(m)
    between = args.start_pose is not None or args.end_pose is not None
    if between and (args.start_pose is None or args.end_pose is None):
        raise IcrGraphError("point to point needs both --from X,Y,PHI and --to X,Y,PHI")
    if between == (args.path is not None):
        raise IcrGraphError("give a path file (PATH), or --from and --to for point to point, "
                            "not both and not neither")
    inputs = [p for p in (args.mechanism, args.path) if p and _is_file(p)]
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
    if between:
        plans = [plan_between(robot, _pose(args.start_pose, "--from"),
                              _pose(args.end_pose, "--to"), clearance=args.clearance,
                              measure=args.measure, redundancy=args.grid, degrees=True,
                              inverse_clearance=args.inverse_clearance, progress=show)]
    else:
        path = PlatformPath.read(args.path)
        methods = list(METHODS) if args.method == "all" else [args.method]
        if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0):
            raise IcrGraphError(f"--rate {args.rate:g}: the rate limit is a positive number "
                                "(degrees for angles, the file's length unit for lengths)")
        rate = None if args.rate is None else [
            math.radians(args.rate) if p.angular else args.rate for p in robot.redundant]
        plans = list(compare(robot, path, methods=methods, clearance=args.clearance,
                             measure=args.measure, rate=rate, per_second=args.per_second,
                             grid=args.grid, lam=args.lam, begin=args.begin,
                             inverse_clearance=args.inverse_clearance,
                             progress=show).values())
    chosen = plans[-1] if between else next(
        (p for p in plans if p.method == ("dp" if args.method == "all" else args.method)),
        plans[-1])
    if not chosen.meets:
        value, where = chosen.smallest
        raise IcrGraphError(
            f"the {chosen.method} plan does not meet the clearance of {args.clearance:g}: "
            f"smallest {value:.6g} at sample {where}"
            + (f", {chosen.crossed} singularity(ies) crossed" if chosen.crossed else "")
            + (f", not assembled from sample {chosen.failed}" if chosen.failed is not None
               else "")
            + ("" if chosen.inverse_ok else
               f", a leg nearer than {args.inverse_clearance:g} to its inverse-kinematic "
               "singularity")
            + "; nothing written. Try --method dp (the global planner), a smaller "
            "--clearance or a larger --rate")
    figure = None
    if args.plot:   # drawn before anything is written
        import numpy as np

        from icrgraph.analysis._maps import singularity_map
        from icrgraph.plots import _figures as plotting

        poses = plans[0].path.poses
        low, high = poses[:, :2].min(axis=0), poses[:, :2].max(axis=0)
        pad = 0.3 * float(max(high - low)) + 0.05 * m.size
        background = singularity_map(
            robot, grid=60, mode="maximize", measure=plans[0].measure,
            orientation=float(np.mean(poses[:, 2])),
            bounds=(low[0] - pad, high[0] + pad, low[1] - pad, high[1] + pad))
        figure = plotting.plot_plans(plans, background)[0].figure
    written = []
    if args.output:
        written += write_plans(plans, args.output, overwrite=args.overwrite)
    if figure is not None:
        from icrgraph.plots import _figures as plotting

        plotting.save(figure.axes[0], args.plot, overwrite=args.overwrite, dpi=args.dpi)
        written.append(args.plot)
    if args.animate:
        from icrgraph.plots import _figures as plotting

        plotting.animate_plan(chosen, args.animate, overwrite=args.overwrite)
        written.append(args.animate)
    if args.json:
        data = plans_to_dict(plans)
        for entry in data["methods"].values():
            entry.pop("samples")
        data["written"] = written
        _print_json(data)
        return 0
    first = plans[0]
    print(f"{m.name}: {len(first)} samples, clearance {first.measure} >= "
          f"{args.clearance:g}" + ("" if args.inverse_clearance is None else
                                   f", legs >= {args.inverse_clearance:g}"
                                   f"{f' {m.units}' if m.units else ''} from their "
                                   "inverse-kinematic singularities"))
    rows = [("method", "smallest clearance", "at sample", "smallest 1/cond(J)",
             "nearest inverse singularity", "crossed", "meets")]
    for plan in plans:
        summary = plan.summary()
        rcond = summary["smallest_reciprocal_condition"]
        rows.append((plan.method, _num(summary["smallest_clearance"]), str(summary["at_sample"]),
                     _num(rcond, "undefined"),
                     _num(summary["smallest_inverse_distance"], "undefined"),
                     str(plan.crossed), "yes" if plan.meets else "no"))
    print("\n".join(_table(rows)))
    for note in chosen.notes:
        print(f"  {chosen.method}: {note}")
    for name in written:
        print(f"written: {name}")
    return 0


def _figure_options(p: argparse.ArgumentParser) -> None:
    """Add the options of the commands that write figures."""
    p.add_argument("--dpi", type=int, default=130, metavar="N",
                   help="resolution of a PNG, dots per inch (default 130; 300 for print)")
    p.add_argument("--style", default="screen", choices=["screen", "paper"],
                   help="screen (default) or paper: serif, small type, thin lines, for a "
                   "journal column")


def _centre_options(p: argparse.ArgumentParser) -> None:
    """Add the options of ``analyze`` and ``avoid`` that choose the centres and the Jacobian."""
    p.add_argument("--fixed", metavar="LINKS",
                   help="the fixed centre: that of the sub-mechanism without LINKS")
    p.add_argument("--move", metavar="LINKS",
                   help="the moving centre: that of the sub-mechanism without LINKS")
    p.add_argument("--length", type=float, default=1.0, metavar="L",
                   help="characteristic length for the Jacobian's angular entries (default 1)")


def _registry() -> tuple[list[str], Any, str]:
    from icrgraph.measures import DEFAULT_MAXIMISE, REGISTRY

    return list(REGISTRY), REGISTRY, DEFAULT_MAXIMISE


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """Build the argument parser of the ``icrgraph`` command.

    With ``command``, the options of the other commands are left out (their names and one-line help
    stay), so that ``--help`` and a command that takes no measure never import the measures and
    numpy.
    """

    def want(name: str) -> bool:
        return command is None or command == name

    parser = argparse.ArgumentParser(
        prog="icrgraph",
        description="Instantaneous kinematics of planar mechanisms. MECH is a YAML file or "
        f"the name of a bundled mechanism (`icrgraph list`); without it, {DEFAULT_MECHANISM}.",
    )
    parser.add_argument("--version", action="version", version=f"icrgraph {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = commands.add_parser("list", help="the bundled mechanisms")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_list)

    p = commands.add_parser("show", help="print a mechanism in the file format")
    _mechanism_argument(p)
    p.set_defaults(run=cmd_show)

    p = commands.add_parser("validate", help="check mechanism files, reporting every problem")
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="the files to check (or bundled names)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_validate)

    p = commands.add_parser("info", help="links, joints, mobility, redundancy, sub-mechanisms")
    _mechanism_argument(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--max-removed", type=int, default=None, metavar="K",
                   help="try removals of at most K links when enumerating sub-mechanisms")
    p.set_defaults(run=cmd_info)

    p = commands.add_parser(
        "icr", help="all instantaneous centres of a mobility-1 mechanism or sub-mechanism")
    _mechanism_argument(p, None, f"default: {DEFAULT_MECHANISM} without link 4 (the paper's "
                        "SM-B)")
    p.add_argument("--without", metavar="LINKS", help="links to remove, e.g. 4 or 2,5,6")
    _actuator_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_icr)

    p = commands.add_parser("derive", help="the closed form of one centre")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    p.add_argument("pair", metavar="PAIR", help="two links, e.g. 1,7")
    p.add_argument("--without", metavar="LINKS", help="links to remove, e.g. 4")
    _actuator_options(p)
    p.add_argument("--latex", action="store_true", help="print LaTeX")
    p.add_argument("--steps", action="store_true",
                   help="the centre as the line meets the plan takes, each centre named "
                   "(instead of the expanded closed form)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_derive)

    p = commands.add_parser(
        "centrode", help="the fixed and moving centrodes of one centre as the linkage moves")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    p.add_argument("pair", metavar="PAIR",
                   help="two links, e.g. 1,3: the fixed centrode in the frame of the first")
    p.add_argument("--input", metavar="JOINT", default=None,
                   help="the joint (or actuated link) driven (default: the actuator)")
    p.add_argument("--range", metavar="FROM:TO:COUNT", default=None,
                   help="the input's values, degrees for an angle (default: a turn in 73)")
    p.add_argument("--plot", metavar="FILE", default=None, help="draw them (PNG, SVG, PDF)")
    p.add_argument("--animate", metavar="FILE", default=None,
                   help="an animation of them rolling (GIF, or MP4 where ffmpeg exists)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--json", action="store_true", help="print JSON")
    _figure_options(p)
    p.set_defaults(run=cmd_centrode)

    p = commands.add_parser(
        "view", help="an interactive viewer: one self-contained HTML file with a slider")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    p.add_argument("-o", "--output", metavar="FILE.html", required=True,
                   help="the page to write")
    p.add_argument("--frames", type=int, default=121, metavar="N",
                   help="at most N frames (default 121)")
    p.add_argument("--measure", default="distance", metavar="M",
                   help="a robot's measure on the curve (default distance, in length units)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_view)

    p = commands.add_parser(
        "toggles", help="input-output singularities of a linkage: output locked, input stalls")
    p.add_argument("mechanism", metavar="MECH", help="a YAML file or a bundled name")
    p.add_argument("--input", metavar="JOINT", default=None,
                   help="the input joint (default: the actuated one)")
    p.add_argument("--output", metavar="JOINT", default=None,
                   help="the output joint (default: the last other joint at the ground)")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="draw the linkage at each one (PNG, SVG or PDF)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--json", action="store_true", help="print JSON")
    _figure_options(p)
    p.set_defaults(run=cmd_toggles)

    p = commands.add_parser(
        "analyze", help="distance to singularity: sub-mechanism centres, measures, Jacobian")
    _mechanism_argument(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    _centre_options(p)
    p.set_defaults(run=cmd_analyze)

    p = commands.add_parser(
        "avoid", help="reconfigure through the redundancy, platform fixed, away from singularity")
    if want("avoid"):
        measures, REGISTRY, DEFAULT_MAXIMISE = _registry()
        _mechanism_argument(p)
        how = p.add_mutually_exclusive_group(required=True)
        how.add_argument("--lambda", dest="lam", type=float, metavar="L",
                         help="move the moving centre to R* = S + L d (L > 1)")
        how.add_argument("--maximize", metavar="MEASURE", choices=measures, nargs="?",
                         const=DEFAULT_MAXIMISE,
                         help=f"maximise a measure ({', '.join(measures)}; default "
                         f"{DEFAULT_MAXIMISE}, which vanishes at every singularity)")
        p.add_argument("--cross-singularities", action="store_true",
                       help="search the whole self-motion, not only the singularity-free arc of "
                       "the current configuration (the real robot cannot pass a singularity)")
        p.add_argument("-o", "--output", metavar="FILE",
                       help="write the new configuration here (YAML)")
        p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
        p.add_argument("--json", action="store_true", help="print JSON")
        _centre_options(p)
        p.add_argument("--plot", metavar="FILE", help="the before/after figure (PNG, SVG, PDF)")
        _figure_options(p)
        p.set_defaults(run=cmd_avoid)

    p = commands.add_parser(
        "plan", help="plan the redundancy along a platform path, or a path between two poses")
    if want("plan"):
        measures, REGISTRY, DEFAULT_MAXIMISE = _registry()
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
        p.add_argument("--measure", default=DEFAULT_MAXIMISE,
                       choices=[n for n in measures if REGISTRY[n].at_every_singularity],
                       help=f"the clearance (default {DEFAULT_MAXIMISE})")
        p.add_argument("--rate", type=float, default=None, metavar="R",
                       help="largest change of each redundant parameter per sample (degrees or "
                       "length; default 5 deg or 5%% of the size)")
        p.add_argument("--per-second", action="store_true",
                       help="--rate is per second (the path must have times)")
        p.add_argument("--grid", type=int, default=None, metavar="N",
                       help="redundancy grid values per parameter (default 360 for one)")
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
        _figure_options(p)
        p.set_defaults(run=cmd_plan)

    p = commands.add_parser("plot", help="draw a mechanism, its centres or a circle diagram")
    _mechanism_argument(p)
    p.add_argument("-o", "--output", metavar="FILE", help="PNG, SVG or PDF (by the suffix)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
    p.add_argument("--icr", action="store_true",
                   help="every centre, and the Kennedy lines that found ICR(ground, platform)")
    p.add_argument("--centres", action="store_true",
                   help="ICR(ground, platform) of every sub-mechanism and the vector d")
    p.add_argument("--without", metavar="LINKS", help="a sub-mechanism: links removed")
    _actuator_options(p)
    p.add_argument("--circle-diagram", action="store_true", help="the circle diagram instead")
    _figure_options(p)
    p.set_defaults(run=cmd_plot)

    p = commands.add_parser("map", help="distance to singularity over platform positions")
    if want("map"):
        measures, REGISTRY, DEFAULT_MAXIMISE = _registry()
        _mechanism_argument(p)
        p.add_argument("--grid", type=int, default=100, metavar="N",
                       help="points along each side (default 100)")
        p.add_argument("--orientation", default=None, metavar="DEG",
                       help="platform orientation in degrees (default: as in the file), or "
                       "FROM:TO:COUNT for the worst over a range of orientations")
        p.add_argument("--maximize", action="store_true",
                       help="choose the redundant parameters for the largest value at each point")
        p.add_argument("--measure", default="distance", choices=measures,
                       help="the measure mapped (default distance)")
        p.add_argument("--type", default="direct", choices=("direct", "inverse", "both"),
                       help="singularities of the direct kind (the measure, default), the "
                       "inverse kind (the legs' distance), or the smaller of the two")
        p.add_argument("-o", "--output", metavar="FILE", help="PNG, SVG or PDF")
        p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
        p.add_argument("--json", action="store_true", help="print a JSON summary")
        _figure_options(p)
        p.set_defaults(run=cmd_map)

    p = commands.add_parser("self-motion",
                            help="distance and 1/cond(J) along the self-motion")
    if want("self-motion"):
        measures, REGISTRY, DEFAULT_MAXIMISE = _registry()
        _mechanism_argument(p)
        p.add_argument("--measure", default="distance", choices=measures,
                       help="the measure drawn (default distance)")
        p.add_argument("--length", type=float, default=1.0, metavar="L",
                       help="characteristic length for the Jacobian's angular entries (default 1)")
        p.add_argument("-o", "--output", metavar="FILE", help="PNG, SVG or PDF")
        p.add_argument("--animate", metavar="FILE", default=None,
                       help="also an animation of the robot along it (GIF, or MP4 where "
                       "ffmpeg exists)")
        p.add_argument("--overwrite", action="store_true", help="replace FILE if it exists")
        p.add_argument("--json", action="store_true", help="print the curve as JSON")
        _figure_options(p)
        p.set_defaults(run=cmd_self_motion)

    p = commands.add_parser("cache", help="the compiled kernels kept on disk: where, how much")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--clear", action="store_true",
                       help="remove them (they are compiled again when next needed)")
    which.add_argument("--warm", action="store_true",
                       help="compile them now, once per machine (else each on its first use)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_cache)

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
    return parser


_NEGATIVE = re.compile(r"^-\.?\d")


def _join_negative_values(parser: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """Rewrite ``--option -10:10:5`` as ``--option=-10:10:5``.

    Argparse would read the value, which starts with a minus, as an option.
    """
    takes_value = set()
    for action in parser._actions:   # argparse keeps its actions there
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                takes_value.update(opt for a in sub._actions if a.nargs != 0
                                   for opt in a.option_strings)
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token in takes_value and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


class _Printable:
    """A text stream that writes control characters as escapes.

    Names and labels in a file may hold them; printed as escapes they cannot clear the screen or
    ring the bell.
    """

    def __init__(self, stream: Any) -> None:
        self.stream = stream

    def write(self, text: str) -> int:
        return self.stream.write(_CONTROL.sub(lambda c: f"\\x{ord(c.group()):02x}", text))

    def flush(self) -> None:
        self.stream.flush()

    def isatty(self) -> bool:
        return bool(getattr(self.stream, "isatty", lambda: False)())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line on ``argv`` (default: ``sys.argv[1:]``); return the exit status."""
    import warnings

    given = list(sys.argv[1:] if argv is None else argv)
    # the parser of the command asked for: the first word that is not an option
    first = next((a for a in given if not a.startswith("-")), "")
    parser = build_parser(first)
    args = parser.parse_args(_join_negative_values(parser, given))
    streams = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _Printable(sys.stdout), _Printable(sys.stderr)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")   # library warnings are noise, never output
            if getattr(args, "style", None) is None:
                return int(args.run(args) or 0)
            from icrgraph.plots._figures import style

            if not 30 <= args.dpi <= 1200:
                raise IcrGraphError(f"--dpi {args.dpi}: give a resolution from 30 to 1200")
            with style(args.style):   # the figures a command draws, in that style
                return int(args.run(args) or 0)
    except FileProblemsError as exc:
        print(exc, file=sys.stderr)
        return USAGE_ERROR
    except IcrGraphError as exc:
        where = f"{args.mechanism}: " if _is_file(getattr(args, "mechanism", None)) else ""
        print(f"icrgraph {args.command}: {where}{exc}", file=sys.stderr)
        return USAGE_ERROR
    except BrokenPipeError:
        return 0
    finally:
        sys.stdout, sys.stderr = streams


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
