"""The exception tree of icrgraph.

Every error it raises for a user's mistake or an impossible request derives from
:class:`IcrGraphError`.

The command line turns exactly these into a message and exit status 2; anything else that
escapes is a bug in icrgraph and keeps its traceback.

Examples
--------
>>> import icrgraph
>>> try:
...     icrgraph.load("fourbar").link("9")
... except icrgraph.UnknownNameError as error:
...     print(error)
fourbar has no link '9'; links: 1, 2, 3, 4
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

__all__ = [
    "ArgumentError",
    "ArgumentTypeError",
    "BackendError",
    "CacheWarning",
    "FileProblemsError",
    "IcrGraphError",
    "IcrGraphWarning",
    "ImmutableError",
    "IndeterminateCentreError",
    "InternalError",
    "MechanismFileError",
    "MobilityError",
    "NoPlanError",
    "NoPlatformError",
    "NoRedundancyError",
    "OutputPathError",
    "PathFileError",
    "Problem",
    "SweepSpecError",
    "TooLargeError",
    "UndefinedMeasureError",
    "UnitsWarning",
    "UnknownMechanismError",
    "UnknownNameError",
    "UnreachableError",
    "UnsupportedJointError",
]


class IcrGraphError(Exception):
    """Base class of every error raised by icrgraph.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.load("no-such-mechanism")
    ... except icrgraph.IcrGraphError as error:
    ...     print(type(error).__name__)
    UnknownMechanismError
    """


@dataclass(frozen=True)
class Problem:
    """One problem found in a mechanism description.

    Parameters
    ----------
    message : str
        What is wrong.
    path : tuple of str
        The place in the document, such as ``("joints", "P1", "at")``.
    hint : str
        How to fix it.
    line, column : int or None
        1-based position in the file, when the description came from one.

    Examples
    --------
    >>> problem = Problem("the ground is not a link", ("ground",), "name a link", 3, 9)
    >>> problem.line, problem.hint
    (3, 'name a link')
    """

    message: str
    path: tuple[str, ...] = ()
    hint: str = ""
    line: int | None = None
    column: int | None = None

    def format(self, filename: str | None = None) -> str:
        """Return the problem as one located message, ``file:line:column: message``, and its fix.

        Parameters
        ----------
        filename : str, optional
            The file it is in.

        Returns
        -------
        str
            ``file:line:column: message (at path)`` and the fix.

        Examples
        --------
        >>> problem = Problem("the ground is not a link", ("ground",), "name a link", 3, 9)
        >>> print(problem.format("robot.yaml"))
        robot.yaml:3:9: the ground is not a link (at ground)
            fix: name a link
        """
        where = filename or "<mechanism>"
        if self.line is not None:
            where += f":{self.line}:{self.column or 1}"
        text = f"{where}: {self.message}"
        if self.path:
            text += f" (at {'.'.join(self.path)})"
        if self.hint:
            text += f"\n    fix: {self.hint}"
        return text


class FileProblemsError(IcrGraphError, ValueError):
    """A file has one or more problems; all of them are in :attr:`problems`, located.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.Mechanism.from_yaml("name: x")
    ... except FileProblemsError as error:
    ...     print(len(error.problems) > 0)
    True
    """

    def __init__(self, problems: list[Problem], filename: str | None = None) -> None:
        self.problems = sorted(problems, key=lambda p: (p.line or 0, p.column or 0))
        self.filename = filename
        count = len(self.problems)
        head = f"{filename or '<mechanism>'}: {count} problem{'s' if count != 1 else ''}"
        super().__init__("\n".join([head, *(p.format(filename) for p in self.problems)]))


class MechanismFileError(FileProblemsError):
    """A mechanism description has one or more problems; all of them are in :attr:`problems`.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.Mechanism.from_yaml("name: x")
    ... except MechanismFileError as error:
    ...     print(error.problems[0].line, error.problems[0].column)
    1 1
    """


class SweepSpecError(FileProblemsError):
    """A sweep spec has one or more problems; all of them are in :attr:`problems`.

    Examples
    --------
    >>> from icrgraph.analysis import SweepSpec
    >>> try:
    ...     SweepSpec.from_dict({"mechanism": 3})
    ... except SweepSpecError as error:
    ...     print(error.problems[0].message)
    mechanism is 3, not a name
    """


class UnknownMechanismError(IcrGraphError, LookupError):
    """A name is neither a file nor a bundled mechanism.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.load("fourbars")
    ... except UnknownMechanismError as error:
    ...     print("did you mean fourbar" in str(error))
    True
    """


class UnknownNameError(IcrGraphError, KeyError):
    """A link, joint, actuator, body, measure or parameter that does not exist.

    It is also a :class:`KeyError`, so ``except KeyError`` keeps working; its text is the
    message itself, without the quotes :class:`KeyError` adds.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.load("fourbar").link("9")
    ... except UnknownNameError as error:
    ...     print(error)
    fourbar has no link '9'; links: 1, 2, 3, 4
    """

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class MobilityError(IcrGraphError, ValueError):
    """An operation needs a mobility-1 mechanism and was given another.

    ``fixes`` are the ways out, each the option that takes it and what it does (the command
    line says only those its command has).

    Parameters
    ----------
    what : str
        What is wrong.
    fixes : sequence of (str, str), optional
        Each fix: the command-line option that makes it (``""``: none), and the advice.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.icr_plan(icrgraph.load("3rpr"))
    ... except MobilityError as error:
    ...     print(str(error)[:37])
    3rpr (actuators free) has mobility 3;
    """

    def __init__(self, what: str, fixes: Sequence[tuple[str, str]] = ()) -> None:
        self.what = what
        self.fixes = tuple(fixes)
        super().__init__(self.said())

    def said(self, options: Iterable[str] | None = None) -> str:
        """Return the message with the fixes whose option is in ``options`` (all if None).

        Parameters
        ----------
        options : collection of str, optional
            The options a command has.

        Returns
        -------
        str
            The message.

        Examples
        --------
        >>> error = MobilityError("it has mobility 2", [("--lock", "hold an input (--lock)")])
        >>> error.said(["--lock"]), error.said([])
        ('it has mobility 2: hold an input (--lock)', 'it has mobility 2')
        """
        known = None if options is None else set(options)
        shown = [text for option, text in self.fixes
                 if known is None or not option or option in known]
        return self.what + (": " + "; ".join(shown) if shown else "")


class IndeterminateCentreError(IcrGraphError, ValueError):
    """A centre has no closed form: closure cannot reach it, only velocity analysis can.

    Examples
    --------
    >>> issubclass(IndeterminateCentreError, IcrGraphError)
    True
    """


class NoPlatformError(IcrGraphError, ValueError):
    """A robot analysis needs a platform (``platform: LINK`` in the file) or a usable one.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> try:
    ...     PositionModel(icrgraph.load("geared-fivebar"))
    ... except NoPlatformError as error:
    ...     print(str(error)[:33])
    geared-fivebar names no platform:
    """


class NoRedundancyError(IcrGraphError, ValueError):
    """A reconfiguration or self-motion needs kinematic redundancy, which the robot lacks.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.Robot.of(icrgraph.load("fourbar")).self_motion()
    ... except NoRedundancyError as error:
    ...     print(str(error)[:36])
    fourbar has no kinematic redundancy:
    """


class UnreachableError(IcrGraphError, ValueError):
    """A pose or parameter value that the mechanism cannot reach; the message says why.

    Examples
    --------
    >>> issubclass(UnreachableError, IcrGraphError)
    True
    """


class OutputPathError(IcrGraphError, OSError):
    """An output file cannot be written where asked; checked before any long computation.

    Examples
    --------
    >>> from icrgraph._files import check_outputs
    >>> try:
    ...     check_outputs(["/no/such/folder/plot.png"])
    ... except OutputPathError as error:
    ...     print(str(error)[:42])
    /no/such/folder/plot.png: the folder /no/s
    """


class TooLargeError(IcrGraphError, ValueError):
    """An enumeration would exceed its bound; the message says how to narrow it.

    Examples
    --------
    >>> import icrgraph
    >>> try:
    ...     icrgraph.submechanisms(icrgraph.load("baron2018-rpr"), limit=1)
    ... except TooLargeError:
    ...     print("bound max_removed to go on")
    bound max_removed to go on
    """


class BackendError(IcrGraphError, RuntimeError):
    """A compute backend was asked for that cannot be used here.

    See :mod:`icrgraph.backend`.

    Examples
    --------
    >>> from icrgraph.backend._launch import choose
    >>> try:
    ...     choose("cuda", 10)
    ... except BackendError as error:
    ...     print(error)
    unknown backend 'cuda'; the backends are auto, numba, numpy
    """


class UnsupportedJointError(IcrGraphError, NotImplementedError):
    """A computation that a joint kind of the mechanism does not support yet.

    For example the position kinematics of rolling contacts.

    Examples
    --------
    >>> issubclass(UnsupportedJointError, IcrGraphError)
    True
    """


class PathFileError(FileProblemsError):
    """A path file has one or more problems; all of them are in :attr:`problems`, located.

    Examples
    --------
    >>> from icrgraph.analysis import PlatformPath
    >>> try:
    ...     PlatformPath.read("no-such-path.yaml")
    ... except PathFileError as error:
    ...     print(error.problems[0].message)
    no such path file
    """


class NoPlanError(IcrGraphError, ValueError):
    """No plan meets the clearance asked for, at the resolution stated in the message.

    Examples
    --------
    >>> issubclass(NoPlanError, IcrGraphError)
    True
    """


class UndefinedMeasureError(IcrGraphError, ValueError):
    """The ICR measures are undefined for this robot: it has fewer than two distinct centres.

    Examples
    --------
    >>> issubclass(UndefinedMeasureError, IcrGraphError)
    True
    """


class ArgumentError(IcrGraphError, ValueError):
    """A function was given an argument it cannot take; the message says what it takes.

    Examples
    --------
    >>> import icrgraph
    >>> m = icrgraph.load("fourbar")
    >>> try:
    ...     m.with_configuration([[0.0, 0.0]])
    ... except ArgumentError as error:
    ...     print(error)
    points must have shape (4, 2), got (1, 2)
    """


class ArgumentTypeError(IcrGraphError, TypeError):
    """A function was given an argument of a kind it cannot take.

    Examples
    --------
    >>> import icrgraph
    >>> state = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).initial
    >>> try:
    ...     state[0]
    ... except ArgumentTypeError as error:
    ...     print(error)
    a single State cannot be indexed
    """


class ImmutableError(IcrGraphError, AttributeError):
    """An object that does not change was asked to (build another one instead).

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> try:
    ...     robot.frame = None
    ... except ImmutableError as error:
    ...     print(error)
    a Robot is immutable; build another one
    """


class InternalError(IcrGraphError, RuntimeError):
    """A check icrgraph makes on its own work failed: a bug, to be reported with the input.

    Examples
    --------
    >>> issubclass(InternalError, IcrGraphError)
    True
    """


class IcrGraphWarning(UserWarning):
    """Base class of icrgraph's warnings: a result holds, but something should be known.

    The command line prints them as notes (``icrgraph CMD: note: ...``).

    Examples
    --------
    >>> issubclass(CacheWarning, IcrGraphWarning)
    True
    """


class CacheWarning(IcrGraphWarning):
    """The kernel cache was repaired, or could not be used (the numpy path ran instead).

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warnings.warn("a damaged file was rebuilt", CacheWarning)
    >>> caught[0].category.__name__
    'CacheWarning'
    """


class UnitsWarning(IcrGraphWarning):
    """A value reads in degrees but looks like radians (a range of [0, 3.14]).

    Examples
    --------
    >>> issubclass(UnitsWarning, IcrGraphWarning)
    True
    """
