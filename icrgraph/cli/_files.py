"""The commands on mechanism files and their structure: list, show, validate, info, cache."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from icrgraph._report import names_text
from icrgraph.cli._common import (
    USAGE_ERROR,
    is_file,
    load_mechanism,
    mechanism_argument,
    num,
    print_json,
    table,
)
from icrgraph.errors import MechanismFileError

__all__ = [
    "add_cache",
    "add_info",
    "add_list",
    "add_show",
    "add_validate",
    "cmd_cache",
    "cmd_info",
    "cmd_list",
    "cmd_show",
    "cmd_validate",
]


def cmd_list(args: argparse.Namespace) -> int:
    """``icrgraph list``: the bundled mechanisms."""
    from icrgraph.model._library import bundled_names

    rows = [(name, load_mechanism(name).title) for name in bundled_names()]
    if args.json:
        print_json([{"name": n, "title": t} for n, t in rows])
        return 0
    print("\n".join(table(rows, indent="")))
    return 0


def cmd_cache(args: argparse.Namespace) -> int:
    """``icrgraph cache``: where the compiled kernels are kept, how much, and clearing them."""
    from icrgraph.backend._cache import cache_files, cache_folder, clear_cache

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
        print_json({"folder": str(folder), "kernels": modules, "files": len(files),
                     "bytes": size, **({"removed": removed, "freed": freed}
                                       if args.clear else {}),
                     **({"warmed": {name: round(t, 3) for name, t in warmed}}
                        if args.warm else {})})
        return 0
    if warmed:
        print("\n".join(table([(name, f"{t:.1f} s CPU") for name, t in warmed], indent="")))
        print(f"compiled (or loaded) in {sum(t for _, t in warmed):.1f} s of CPU; every robot "
              "uses these kernels")
    print("\n".join(table([("folder", str(folder)), ("kernels", str(modules)),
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
    print(load_mechanism(args.mechanism).to_yaml(), end="")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    """``icrgraph validate``: every problem of each file."""
    from icrgraph.model._library import bundled_names, bundled_path
    from icrgraph.model._mechanism import Mechanism

    status, report = 0, []
    for path in args.files:
        source = bundled_path(path) if path in bundled_names() and not is_file(path) else path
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
        print_json(report)
    return status


def grubler_line(chain: Any) -> str:
    joints, links = len(chain.pairs), len(chain.bodies)
    return (f"M = F - 3(J - L + 1) = {chain.freedoms} - 3({joints} - {links} + 1) = "
            f"{chain.grubler}")


def cmd_info(args: argparse.Namespace) -> int:
    """``icrgraph info``: topology: mobility, actuators, redundancy, sub-mechanisms."""
    from icrgraph.model._parts import Link
    from icrgraph.structure._topology import topology

    m = load_mechanism(args.mechanism)
    t = topology(m, max_removed=args.max_removed)
    if args.json:
        print_json(t.to_dict())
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
                     "joints " + names_text([j.name for j in m.joints_of(link.name)])))
    print("\n".join(table(rows)))
    print(f"\njoints ({len(m.joints)}):")
    rows = []
    for joint in m.joints:
        where = f"at ({num(joint.at[0])}, {num(joint.at[1])})"
        if joint.axis is not None:
            where += f" axis ({num(joint.axis[0])}, {num(joint.axis[1])})"
        rows.append((joint.name, joint.type, "links " + ", ".join(joint.links), where,
                     "actuated" if joint.actuated else ""))
    print("\n".join(table(rows)))
    actuators = [f"{a.name} ({'length' if isinstance(a, Link) else a.type + ' joint'})"
                 for a in m.actuators]
    print(f"\nactuators ({len(actuators)}): {', '.join(actuators) if actuators else 'none'}")
    print("\nmobility (extended Chebyshev–Kutzbach–Grübler, a k-link joint counts k - 1):")
    print("\n".join(table([
        ("actuators free:", grubler_line(t.free), f"at this configuration: "
         f"{t.instantaneous_free}"),
        ("actuators locked:", grubler_line(t.locked), f"at this configuration: "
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
        print("\n".join(table([("without " + names_text(s.removed), "links " + names_text(s.links))
                                for s in t.submechanisms])))
    return 0


def add_list(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``list`` command and its options to ``commands``."""
    p = commands.add_parser("list", help="the bundled mechanisms")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_list)


def add_show(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``show`` command and its options to ``commands``."""
    p = commands.add_parser("show", help="print a mechanism in the file format")
    mechanism_argument(p)
    p.set_defaults(run=cmd_show)


def add_validate(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``validate`` command and its options to ``commands``."""
    p = commands.add_parser("validate", help="check mechanism files, reporting every problem")
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="the files to check (or bundled names)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_validate)


def add_info(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``info`` command and its options to ``commands``."""
    p = commands.add_parser("info", help="links, joints, mobility, redundancy, sub-mechanisms")
    mechanism_argument(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--max-removed", type=int, default=None, metavar="K",
                   help="try removals of at most K links when enumerating sub-mechanisms")
    p.set_defaults(run=cmd_info)


def add_cache(commands: Any, want: Callable[[str], bool]) -> None:
    """Add the ``cache`` command and its options to ``commands``."""
    p = commands.add_parser("cache", help="the compiled kernels kept on disk: where, how much")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--clear", action="store_true",
                       help="remove them (they are compiled again when next needed)")
    which.add_argument("--warm", action="store_true",
                       help="compile them now, once per machine (else each on its first use)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_cache)

