"""The ``icrgraph`` command line.

Errors in the user's input or request (:class:`~icrgraph.errors.IcrGraphError`) exit with
status 2 and a message that says where and how to fix it; anything else is a bug in icrgraph
and keeps its traceback. Output paths are checked before any long computation; JSON output
never holds NaN or Infinity.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from typing import Any

from icrgraph import __version__
from icrgraph.cli._centres import add_centrode, add_derive, add_icr, add_toggles
from icrgraph.cli._common import (
    USAGE_ERROR,
    is_file,
)
from icrgraph.cli._files import add_cache, add_info, add_list, add_show, add_validate
from icrgraph.cli._plan import add_plan
from icrgraph.cli._robots import (
    add_analyze,
    add_avoid,
    add_map,
    add_plot,
    add_self_motion,
    add_sweep,
    add_view,
)
from icrgraph.errors import FileProblemsError, IcrGraphError, IcrGraphWarning, MobilityError
from icrgraph.model._library import DEFAULT_MECHANISM

# -- commands ---------------------------------------------------------------------------------


# -- entry point ------------------------------------------------------------------------------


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

    add_list(commands, want)
    add_show(commands, want)
    add_validate(commands, want)
    add_info(commands, want)
    add_icr(commands, want)
    add_derive(commands, want)
    add_centrode(commands, want)
    add_view(commands, want)
    add_toggles(commands, want)
    add_analyze(commands, want)
    add_avoid(commands, want)
    add_plan(commands, want)
    add_plot(commands, want)
    add_map(commands, want)
    add_self_motion(commands, want)
    add_cache(commands, want)
    add_sweep(commands, want)
    return parser


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:   # argparse keeps its actions there
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _misspelt(parser: argparse.ArgumentParser, argv: list[str]) -> str:
    """Say which command or option of ``argv`` does not exist, and the one meant ('' if none).

    Argparse on Python 3.11 suggests nothing, and a misspelt option after a command with a
    required choice is reported as that choice missing.
    """
    import difflib

    commands = _subparsers(parser)
    first = next((a for a in argv if not a.startswith("-")), None)
    if first is None:
        return ""
    if first not in commands:
        close = difflib.get_close_matches(first, list(commands), n=1)
        return (f"unknown command {first!r}"
                + (f"; did you mean {close[0]!r}?" if close else "; `icrgraph --help` lists them"))
    known = {o for a in commands[first]._actions for o in a.option_strings}
    for token in argv[argv.index(first) + 1:]:
        if token == "--":
            break
        option = token.split("=", 1)[0]
        if not option.startswith("--") or option in known:
            continue
        if any(k.startswith(option) for k in known):   # an abbreviation argparse takes
            continue
        close = difflib.get_close_matches(option, sorted(known), n=1)
        return (f"{first}: unknown option {option!r}"
                + (f"; did you mean {close[0]!r}?" if close else
                   f"; `icrgraph {first} --help` lists them"))
    return ""


_NEGATIVE = re.compile(r"^-\.?\d")


def _join_negative_values(parser: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """Rewrite ``--option -10:10:5`` as ``--option=-10:10:5``.

    Argparse would read the value, which starts with a minus, as an option.
    """
    takes_value: set[str] = set()
    for sub in _subparsers(parser).values():
        takes_value.update(opt for a in sub._actions if a.nargs != 0 for opt in a.option_strings)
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


def _note(command: str) -> Any:
    """Print a warning of icrgraph's as a one-line note of ``command`` on stderr."""

    def show(message: Warning | str, category: type[Warning], *_: Any, **__: Any) -> None:
        print(f"icrgraph {command}: note: {message}", file=sys.stderr)

    return show


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line on ``argv`` (default: ``sys.argv[1:]``); return the exit status."""
    import warnings

    given = list(sys.argv[1:] if argv is None else argv)
    # the parser of the command asked for: the first word that is not an option
    first = next((a for a in given if not a.startswith("-")), "")
    parser = build_parser(first)
    wrong = _misspelt(parser, given)
    if wrong:
        print(f"icrgraph: {wrong}", file=sys.stderr)
        return USAGE_ERROR
    args = parser.parse_args(_join_negative_values(parser, given))
    streams = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _Printable(sys.stdout), _Printable(sys.stderr)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")   # library warnings are noise, never output
            # icrgraph's own are notes the user should see (a cache rebuilt, the numpy path)
            warnings.simplefilter("default", IcrGraphWarning)
            warnings.showwarning = _note(args.command)
            if getattr(args, "style", None) is None:
                return int(args.run(args) or 0)
            from icrgraph.plots import style

            if not 30 <= args.dpi <= 1200:
                raise IcrGraphError(f"--dpi {args.dpi}: give a resolution from 30 to 1200")
            with style(args.style):   # the figures a command draws, in that style
                return int(args.run(args) or 0)
    except FileProblemsError as exc:
        print(exc, file=sys.stderr)
        return USAGE_ERROR
    except IcrGraphError as exc:
        where = f"{args.mechanism}: " if is_file(getattr(args, "mechanism", None)) else ""
        said = str(exc)
        if isinstance(exc, MobilityError):   # its fixes, as far as this command has them
            said = exc.said({o for a in _subparsers(parser)[args.command]._actions
                             for o in a.option_strings})
        print(f"icrgraph {args.command}: {where}{said}", file=sys.stderr)
        return USAGE_ERROR
    except BrokenPipeError:
        return 0
    finally:
        sys.stdout, sys.stderr = streams


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
