"""The exception tree of icrgraph: every error it raises derives from :class:`IcrGraphError`."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "IcrGraphError",
    "MechanismFileError",
    "MobilityError",
    "Problem",
    "TooLargeError",
    "UnknownMechanismError",
]


class IcrGraphError(Exception):
    """Base class of every error raised by icrgraph."""


@dataclass(frozen=True)
class Problem:
    """One problem found in a mechanism description.

    ``path`` names the place in the document (``("joints", "P1", "at")``); ``line`` and
    ``column`` are 1-based and point at it in the file when the description came from one.
    """

    message: str
    path: tuple[str, ...] = ()
    hint: str = ""
    line: int | None = None
    column: int | None = None

    def format(self, filename: str | None = None) -> str:
        where = filename or "<mechanism>"
        if self.line is not None:
            where += f":{self.line}:{self.column or 1}"
        text = f"{where}: {self.message}"
        if self.path:
            text += f" (at {'.'.join(self.path)})"
        if self.hint:
            text += f"\n    fix: {self.hint}"
        return text


class MechanismFileError(IcrGraphError, ValueError):
    """A mechanism description has one or more problems; all of them are in :attr:`problems`."""

    def __init__(self, problems: list[Problem], filename: str | None = None) -> None:
        self.problems = sorted(problems, key=lambda p: (p.line or 0, p.column or 0))
        self.filename = filename
        count = len(self.problems)
        head = f"{filename or '<mechanism>'}: {count} problem{'s' if count != 1 else ''}"
        super().__init__("\n".join([head, *(p.format(filename) for p in self.problems)]))


class UnknownMechanismError(IcrGraphError, LookupError):
    """A name is neither a file nor a bundled mechanism."""


class MobilityError(IcrGraphError, ValueError):
    """An operation needs a mobility-1 mechanism and was given another."""


class TooLargeError(IcrGraphError, ValueError):
    """An enumeration would exceed its bound; the message says how to narrow it."""
