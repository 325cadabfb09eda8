"""Connectivity of small graphs without networkx on the import path of every command.

networkx holds the mechanism's graphs where their structure is the point (the topology graph,
the circle diagram, planning); a connectivity test on a file being read needs only this.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from typing import TypeVar

__all__ = ["connected_parts"]


Node = TypeVar("Node", bound=Hashable)


def connected_parts(nodes: Iterable[Node], edges: Iterable[tuple[Node, Node]]) -> list[set[Node]]:
    """Return the connected components of the graph of ``nodes`` and ``edges``.

    In the order their first nodes come (as ``networkx.connected_components``, by union-find).

    Parameters
    ----------
    nodes : iterable of hashable
        The nodes.
    edges : iterable of (hashable, hashable)
        The edges.

    Returns
    -------
    list of set
        The connected parts, in the order of their first node.

    Examples
    --------
    >>> [sorted(part) for part in connected_parts("abcd", [("a", "b"), ("c", "c")])]
    [['a', 'b'], ['c'], ['d']]
    """
    parent: dict[Node, Node] = {n: n for n in nodes}

    def root(n: Node) -> Node:
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    for a, b in edges:
        parent.setdefault(a, a)
        parent.setdefault(b, b)
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[rb] = ra
    parts: dict[Node, set[Node]] = {}
    for n in parent:
        parts.setdefault(root(n), set()).add(n)
    return list(parts.values())
