"""Reading YAML safely, with the location of every value kept for error messages.

A file is read only if it is a regular file no larger than :data:`MAX_BYTES` (so a FIFO, a
device or a huge file is refused before anything blocks or is allocated), and decoded as
UTF-8 with a bad byte located. Its event stream is then scanned, without recursion, for
nesting deeper than :data:`MAX_DEPTH`, more than :data:`MAX_NODES` values, and aliases to
a node that is still open (a recursive alias); only then is it *composed* into nodes, and
walked by hand: duplicate keys are reported, tags other than the plain YAML scalars, lists
and mappings are refused, and the walk stops after :data:`MAX_NODES` values, so a file built
to explode through aliases is refused at once instead of expanded.

Scalars are resolved by the YAML 1.2 core schema, as JSON would read them: ``1:30`` is text,
not 90 (YAML 1.1's base 60), ``2001-12-14`` is text, not a date, ``yes`` is text, ``010`` is
ten, and ``1e-05`` is a number. A number of more than :data:`MAX_NUMBER_DIGITS` characters
is refused.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from icrgraph.errors import Problem

__all__ = ["MAX_BYTES", "MAX_DEPTH", "MAX_NODES", "Document", "compose_document", "read_text"]

MAX_NODES = 100_000
MAX_DEPTH = 64
MAX_BYTES = 4 * 1024 * 1024
MAX_NUMBER_DIGITS = 64

_PLAIN_TAGS = {
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:str",
}
_MAP = "tag:yaml.org,2002:map"
_SEQ = "tag:yaml.org,2002:seq"


class _Loader(yaml.SafeLoader):
    """The safe loader with the YAML 1.2 core schema's implicit resolvers."""


_Loader.yaml_implicit_resolvers = {}
for _tag, _pattern, _first in (
    ("tag:yaml.org,2002:bool", r"^(?:true|True|TRUE|false|False|FALSE)$", "tTfF"),
    ("tag:yaml.org,2002:null", r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
    ("tag:yaml.org,2002:int", r"^[-+]?[0-9]+$", "-+0123456789"),
    ("tag:yaml.org,2002:float",
     r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
     r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$", "-+.0123456789"),
):
    _Loader.add_implicit_resolver(_tag, re.compile(_pattern), list(_first))


class _Constructor(yaml.constructor.SafeConstructor):
    """Plain values, integers in base 10 whatever their leading zeros."""

    def construct_yaml_int(self, node: yaml.ScalarNode) -> int:
        return int(self.construct_scalar(node))


_Constructor.add_constructor(  # type: ignore[type-var]  # the stubs want a loader class
    "tag:yaml.org,2002:int", _Constructor.construct_yaml_int)


@dataclass
class Document:
    """Plain Python data read from YAML, with the (line, column) of each path in it.

    ``texts`` keeps each scalar as it was written, so that a name stays a name.

    Attributes
    ----------
    data : object
        The plain values (dicts, lists, strings, numbers).
    marks : dict
        The (line, column) of each path.
    texts : dict
        Each scalar as written.
    problems : list of Problem
        Every problem found reading it.
    notes : list of Problem
        What is noted but not refused.
    radians : bool
        Whether the file's angles are in radians.
    exploded : bool
        Whether an alias explosion was refused (nothing sound to check).

    Examples
    --------
    >>> compose_document("a: 1").data
    {'a': 1}
    """

    data: Any
    marks: dict[tuple[str, ...], tuple[int, int]] = field(default_factory=dict)
    #: what the reader notes but does not refuse (an angle that looks like radians)
    notes: list[Problem] = field(default_factory=list)
    #: whether the document's angles are in radians (``angles: radians``)
    radians: bool = False
    texts: dict[tuple[str, ...], str] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)
    exploded: bool = False

    def locate(self, path: tuple[str, ...]) -> tuple[int | None, int | None]:
        r"""Line and column of the longest prefix of ``path`` that has a mark.

        Parameters
        ----------
        path : tuple of str
            A place in the document.

        Returns
        -------
        (int or None, int or None)
            Its line and column.

        Examples
        --------
        >>> compose_document("a:\n  b: 1\n").locate(("a", "b"))
        (2, 3)
        """
        for end in range(len(path), -1, -1):
            mark = self.marks.get(path[:end])
            if mark is not None:
                return mark
        return None, None

    def problem(self, message: str, path: tuple[str, ...] = (), hint: str = "") -> Problem:
        r"""Return a problem located at ``path`` in the document.

        Parameters
        ----------
        message : str
            What is wrong.
        path : tuple of str
            Where.
        hint : str
            How to fix it.

        Returns
        -------
        Problem
            Located at that place.

        Examples
        --------
        >>> compose_document("a:\n  b: 1\n").problem("b is wrong", ("a", "b"), "fix it").line
        2
        """
        line, column = self.locate(path)
        return Problem(message, path, hint, line, column)


class _Walker:
    def __init__(self, document: Document) -> None:
        self.document = document
        self.count = 0
        self._scalars = _Constructor()

    def walk(self, node: yaml.Node, path: tuple[str, ...]) -> Any:
        self.count += 1
        if self.count > MAX_NODES:
            if not self.document.exploded:
                self.document.exploded = True
                self.document.problems.append(
                    self.document.problem(
                        f"the document expands to more than {MAX_NODES} values "
                        "(through aliases, or simply too large); it is refused",
                        (),
                        "write the mechanism out without nested aliases",
                    )
                )
            return None
        self.document.marks.setdefault(path, (node.start_mark.line + 1, node.start_mark.column + 1))
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ:
                return self._bad_tag(node, path)
            return [self.walk(item, (*path, str(i))) for i, item in enumerate(node.value)]
        if node.tag not in _PLAIN_TAGS:
            return self._bad_tag(node, path)
        # The text as written: names such as `01` or `on` are names, not numbers or booleans.
        self.document.texts[path] = str(node.value)
        if node.tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float") and len(
                str(node.value)) > MAX_NUMBER_DIGITS:
            self._at(node, f"a number of {len(str(node.value))} characters is too long to be "
                     "a coordinate", path, f"write it with at most {MAX_NUMBER_DIGITS} "
                     "characters, in exponent form if need be (1.5e30)")
            return None
        return self._scalars.construct_object(node)

    def _mapping(self, node: yaml.MappingNode, path: tuple[str, ...]) -> Any:
        if node.tag != _MAP:
            return self._bad_tag(node, path)
        result: dict[str, Any] = {}
        seen: dict[str, yaml.Node] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                self._at(key_node, "a key must be a plain name, not a list or mapping", path,
                         "write the key as a plain word or number")
                continue
            if key_node.value == "<<":
                self._at(key_node, "YAML merge keys (<<) are not supported", path,
                         "write the fields out in full")
                continue
            # Keys are names: `1` and `"1"` name the same link, so compare their text.
            key = str(key_node.value)
            if key in seen:
                first = seen[key].start_mark.line + 1
                self._at(key_node, f"duplicate key {key!r} (first given on line {first})",
                         (*path, key), "give each key once; YAML would silently keep only "
                         "the last")
                continue
            seen[key] = key_node
            self.document.marks[(*path, key)] = (
                key_node.start_mark.line + 1,
                key_node.start_mark.column + 1,
            )
            result[key] = self.walk(value_node, (*path, key))
        return result

    def _at(self, node: yaml.Node, message: str, path: tuple[str, ...], hint: str) -> None:
        """Return a problem located where ``node`` starts."""
        self.document.problems.append(Problem(message, path, hint, node.start_mark.line + 1,
                                              node.start_mark.column + 1))

    def _bad_tag(self, node: yaml.Node, path: tuple[str, ...]) -> None:
        self._at(node, f"the tag {node.tag!r} is not allowed; only plain YAML values are read",
                 path, "remove the tag; icrgraph files hold only names, numbers, lists and "
                 "mappings")
        return None


def _scan(text: str) -> Problem | None:
    """Find the first structural problem of the event stream, before anything is composed.

    Too deep, too many values, a recursive alias; found without recursion.
    """
    depth, count = 0, 0
    open_anchors: list[str | None] = []
    try:
        for event in yaml.parse(text, Loader=_Loader):
            mark = event.start_mark
            where = (mark.line + 1, mark.column + 1) if mark else (None, None)
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                open_anchors.append(event.anchor)
                if depth > MAX_DEPTH:
                    return Problem(f"the document nests more than {MAX_DEPTH} levels deep; it "
                                   "is refused", (), "a mechanism file nests four levels: "
                                   "joints, a joint, its fields, a list", *where)
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
                open_anchors.pop()
            elif isinstance(event, yaml.AliasEvent) and event.anchor in open_anchors:
                return Problem(f"the alias *{event.anchor} refers to a node that contains it "
                               "(a recursive alias); it is refused", (),
                               "write the values out instead of the alias", *where)
            if isinstance(event, yaml.NodeEvent):
                count += 1
                if count > MAX_NODES:
                    return Problem(f"the document holds more than {MAX_NODES} values; it is "
                                   "refused", (), "a mechanism of a thousand links holds "
                                   "about 20,000", *where)
    except yaml.YAMLError:
        return None   # composing reports the syntax error, located
    return None


def compose_document(text: str) -> Document:
    r"""Read ``text`` as one YAML document without constructing anything but plain values.

    Problems (syntax errors, duplicate keys, refused tags, nesting too deep, recursive or
    exploding aliases, an empty or null document) are collected in
    :attr:`Document.problems` rather than raised.

    Parameters
    ----------
    text : str
        YAML text.

    Returns
    -------
    Document
        The plain values, their places in the text, and every problem.

    Examples
    --------
    >>> compose_document("at: [1:30, 1e-05]\nname: 2001-12-14\n").data
    {'at': ['1:30', 1e-05], 'name': '2001-12-14'}
    """
    document = Document(data=None)
    found = _scan(text)
    if found is not None:
        document.problems.append(found)
        document.exploded = True
        return document
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        message = " ".join(filter(None, [exc.context, exc.problem])) or "YAML syntax error"
        if exc.context_mark is not None and exc.problem_mark is not None:
            opened = exc.context_mark.line + 1
            if opened != exc.problem_mark.line + 1:
                message += f" (what was being read started on line {opened})"
        document.problems.append(
            Problem(
                f"YAML syntax error: {message}",
                (),
                "check the indentation and the brackets around this place",
                mark.line + 1 if mark else None,
                mark.column + 1 if mark else None,
            )
        )
        return document
    except yaml.YAMLError as exc:
        document.problems.append(Problem(f"YAML error: {exc}", (),
                                         "check the file is one YAML document", 1, 1))
        return document
    if node is None:
        document.problems.append(Problem("the file is empty", (),
                                         "describe a mechanism: icrgraph show fourbar", 1, 1))
        return document
    document.data = _Walker(document).walk(node, ())
    if document.data is None and not document.problems:
        document.problems.append(Problem("the document is null: it holds no mechanism", (),
                                         "describe a mechanism: icrgraph show fourbar",
                                         node.start_mark.line + 1, node.start_mark.column + 1))
    return document


def read_text(path: str | os.PathLike[str],
              what: str = "file") -> tuple[str, Problem | None]:
    """Read the text of ``path``, or return the problem that stops it being read.

    Only a regular file of at most :data:`MAX_BYTES` is read (a FIFO or a device would block
    or never end); it must be UTF-8, and a bad byte is located by line and column.

    Parameters
    ----------
    path : str or path-like
        The file.
    what : str
        What it is, for messages.

    Returns
    -------
    tuple
        The text (empty if unreadable) and the problem (None if read).

    Examples
    --------
    >>> text, problem = read_text("no-such-file.yaml", "mechanism file")
    >>> text, problem.message
    ('', 'no such mechanism file')
    """
    target = Path(path)
    try:
        info = os.stat(target)
    except FileNotFoundError:
        return "", Problem(f"no such {what}", (), "check the path" + (
            " (`icrgraph list` shows the bundled mechanisms)" if what == "file" else ""))
    except OSError as exc:
        return "", Problem(f"cannot read the {what}: {exc.strerror}", (),
                             "check the path and its permissions")
    if stat.S_ISDIR(info.st_mode):
        return "", Problem(f"is a folder, not a {what}", (), "name a YAML file inside it")
    if not stat.S_ISREG(info.st_mode):
        return "", Problem("is not a regular file (a pipe, a device or a socket): it is not "
                             "read", (), f"save the {what} as a file and give its path")
    if info.st_size > MAX_BYTES:
        return "", Problem(f"is {info.st_size:,} bytes, more than the limit of "
                             f"{MAX_BYTES:,}", (), "a mechanism of a thousand links takes "
                             "about 100 kB; check this is the right file")
    try:
        with open(target, "rb") as handle:
            data = handle.read(MAX_BYTES + 1)
    except OSError as exc:
        return "", Problem(f"cannot read the {what}: {exc.strerror}", (),
                             "check the path and its permissions")
    if len(data) > MAX_BYTES:
        return "", Problem(f"is more than {MAX_BYTES:,} bytes", (),
                             "check this is the right file")
    try:
        return data.decode("utf-8"), None
    except UnicodeDecodeError as exc:
        before = data[: exc.start]
        line = before.count(b"\n") + 1
        column = exc.start - (before.rfind(b"\n") + 1) + 1
        return "", Problem(f"byte {exc.start} (0x{data[exc.start]:02x}) is not UTF-8 text",
                             (), f"save the {what} as UTF-8", line, column)
