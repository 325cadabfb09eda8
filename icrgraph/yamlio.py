"""Reading YAML safely, with the location of every value kept for error messages.

PyYAML's loaders silently keep the last of two duplicate keys and expand aliases without
limit. Here the document is only *composed* into nodes by the safe loader, then walked by
hand: duplicate keys are reported, tags other than the plain YAML scalars, lists and
mappings are refused, and the walk stops after a fixed number of nodes, so a file built to
explode through aliases is refused at once instead of expanded.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import yaml

from .errors import Problem

__all__ = ["Document", "compose_document"]

MAX_NODES = 100_000

_PLAIN_TAGS = {
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:str",
}
_MAP = "tag:yaml.org,2002:map"
_SEQ = "tag:yaml.org,2002:seq"


@dataclass
class Document:
    """Plain Python data read from YAML, with the (line, column) of each path in it.

    ``texts`` keeps each scalar as it was written, so that a name stays a name.
    """

    data: Any
    marks: dict[tuple[str, ...], tuple[int, int]] = field(default_factory=dict)
    texts: dict[tuple[str, ...], str] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)
    exploded: bool = False

    def locate(self, path: tuple[str, ...]) -> tuple[int | None, int | None]:
        """Line and column of the longest prefix of ``path`` that has a mark."""
        for end in range(len(path), -1, -1):
            mark = self.marks.get(path[:end])
            if mark is not None:
                return mark
        return None, None

    def problem(self, message: str, path: tuple[str, ...] = (), hint: str = "") -> Problem:
        line, column = self.locate(path)
        return Problem(message, path, hint, line, column)


class _Walker:
    def __init__(self, document: Document) -> None:
        self.document = document
        self.count = 0
        self._scalars = yaml.constructor.SafeConstructor()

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
        """A problem located where ``node`` starts."""
        self.document.problems.append(Problem(message, path, hint, node.start_mark.line + 1,
                                              node.start_mark.column + 1))

    def _bad_tag(self, node: yaml.Node, path: tuple[str, ...]) -> None:
        self._at(node, f"the tag {node.tag!r} is not allowed; only plain YAML values are read",
                 path, "remove the tag; icrgraph files hold only names, numbers, lists and "
                 "mappings")
        return None


def compose_document(text: str) -> Document:
    """Read ``text`` as one YAML document without constructing anything but plain values.

    Problems (syntax errors, duplicate keys, refused tags, alias explosions) are collected in
    :attr:`Document.problems` rather than raised.
    """
    document = Document(data=None)
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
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
        document.problems.append(Problem(f"YAML error: {exc}", ()))
        return document
    if node is None:
        document.problems.append(Problem("the file is empty", (), "describe a mechanism", 1, 1))
        return document
    document.data = _Walker(document).walk(node, ())
    return document
