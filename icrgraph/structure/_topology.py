"""Structure of a mechanism: its graph, mobility, actuators, redundancy and sub-mechanisms.

Two kinds of redundancy are told apart. *Kinematic* redundancy is the mobility with the
actuators free less the platform's task freedom: the robot can move without moving its
platform (a self-motion), which the singularity avoidance uses. *Actuation* redundancy is
the number of actuators less the mobility with them free: more actuators than freedoms, so
the locked robot is over-constrained (a 4-RPR has one).
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from dataclasses import dataclass
from math import comb
from typing import TYPE_CHECKING

import numpy as np

from icrgraph.errors import TooLargeError
from icrgraph.geometry import Frame
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import ActuatorChoice, Chain, kinematic_chain
from icrgraph.structure._velocity import null_dimension, twist_rank

if TYPE_CHECKING:
    import networkx as nx

__all__ = [
    "MAX_SUBSETS",
    "SubMechanism",
    "Topology",
    "instantaneous_mobility",
    "mobility",
    "submechanisms",
    "topology",
    "topology_graph",
]

# Sub-mechanism enumeration tries subsets of the removable links; past this many it stops
# and asks for a bound on how many links a removal may hold.
MAX_SUBSETS = 1 << 22


def topology_graph(mechanism: Mechanism) -> nx.MultiGraph:
    """Build the graph of the kinematic chain: links as nodes, one edge per joint pair.

    A multiple joint of k links gives k - 1 edges from its first link, keyed by the joint's
    name, as in the mobility count.

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism.

    Returns
    -------
    networkx.MultiGraph
        Links as nodes, one edge per pair of a joint.

    Examples
    --------
    >>> import icrgraph
    >>> g = topology_graph(icrgraph.load("baron2018-rpr"))
    >>> g.number_of_nodes(), g.number_of_edges()
    (7, 9)
    >>> sorted(g["7"])
    ['3', '4']
    """
    import networkx as nx

    graph: nx.MultiGraph[str] = nx.MultiGraph(name=mechanism.name)
    for link in mechanism.links:
        graph.add_node(
            link.name,
            label=link.label,
            actuated=link.actuated,
            ground=link.name == mechanism.ground,
            platform=link.name == mechanism.platform,
        )
    for joint in mechanism.joints:
        first = joint.links[0]
        for other in joint.links[1:]:
            graph.add_edge(first, other, key=joint.name, type=joint.type, actuated=joint.actuated)
    return graph


def mobility(
    mechanism: Mechanism, *, actuators: ActuatorChoice = "auto",
    without: Iterable[str | int] = ()
) -> int:
    """Mobility by the extended Chebyshev–Kutzbach–Grübler formula, M = F - 3 (J - L + 1).

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism.
    actuators : {"auto", "free", "locked"} or collection of str
        Free actuated lengths are slides; locked ones are rigid and locked actuated joints
        welded. The default locks them all when links are removed (a sub-mechanism) and
        none otherwise (see :func:`~icrgraph.structure.locked_actuators`).
    without : collection of str or int
        Links removed.

    Returns
    -------
    int
        The mobility; a k-link multiple joint counts as k - 1 joints.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.load("baron2018-rpr")
    >>> mobility(robot), mobility(robot, actuators="locked"), mobility(robot, without=[4])
    (4, 0, 1)
    """
    return kinematic_chain(mechanism, actuators=actuators, without=without).grubler


def instantaneous_mobility(
    mechanism: Mechanism, *, actuators: ActuatorChoice = "auto",
    without: Iterable[str | int] = ()
) -> int:
    """Return the mobility at the mechanism's configuration.

    The dimension of the null space of its velocity constraints.

    It exceeds Grübler's count where the geometry is special (parallelograms, singular
    configurations), and is never negative where the count is (an over-constrained chain).

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism, at its own configuration.
    actuators : {"auto", "free", "locked"} or collection of str
        Which actuators are locked, as for :func:`mobility`.
    without : collection of str or int, optional
        Links removed: a sub-mechanism.

    Returns
    -------
    int
        The instantaneous mobility.

    Examples
    --------
    >>> import icrgraph
    >>> instantaneous_mobility(icrgraph.load("baron2018-rpr"), actuators="locked")
    0
    """
    chain = kinematic_chain(mechanism, actuators=actuators, without=without)
    points = mechanism.points[None]
    frame = Frame(points)
    dimension = null_dimension(chain, frame.to_local(points), mechanism.axes[None])
    return int(dimension[0])


@dataclass(frozen=True)
class SubMechanism:
    """A mobility-1 sub-mechanism: the robot, actuators locked, without ``removed``.

    Examples
    --------
    >>> import icrgraph
    >>> submechanisms(icrgraph.load("baron2018-rpr"))[0].label
    'without 3'
    """

    removed: tuple[str, ...]
    links: tuple[str, ...]

    @property
    def label(self) -> str:
        """``without LINKS``: the sub-mechanism named by the links it removes."""
        return "without " + ", ".join(self.removed)


def submechanisms(
    mechanism: Mechanism, *, max_removed: int | None = None, limit: int = MAX_SUBSETS
) -> tuple[SubMechanism, ...]:
    """Find the mobility-1 sub-mechanisms.

    Links removed so that the rest, actuators locked, has mobility 1, is connected and has no
    dangling link (a link held by a single joint, which would turn about it without moving the
    rest). The platform may hang from a single joint: it then turns about it, a legitimate
    sub-mechanism whose centre is that joint.

    The ground and the platform are never removed. The removals of at most ``max_removed``
    of the r removable links are searched link by link (keep it, or remove it), and a branch
    is cut as soon as no removal of the links still undecided can bring the mobility to 1:
    each removal changes it by -3 plus, at each of the link's joints, 0 or what that joint
    took (2, or 3 for a welded actuator), or as soon as a kept link is left dangling. Links
    are decided in breadth-first order from the platform, and a partial removal whose
    frontier (the decided links still joined to undecided ones) has led nowhere before is
    not searched again. For parallel robots, whose legs each add one freedom when removed,
    the search visits a number of partial removals polynomial in r (cubic for a k-leg
    robot), and for chains of dyads (a narrow frontier) quadratic, not the 2**r subsets. It
    refuses to visit more than ``limit`` partial removals; bound ``max_removed`` to go
    on.

    Parameters
    ----------
    mechanism : Mechanism
        The robot (or any mechanism with a ground and a platform).
    max_removed : int, optional
        Remove at most this many links (default: any number).
    limit : int
        The most partial removals visited.

    Returns
    -------
    tuple of SubMechanism
        Each with the links it removes (``removed``) and keeps, in a fixed order.

    Raises
    ------
    TooLargeError
        If the search would visit more than ``limit`` partial removals.

    Examples
    --------
    >>> import icrgraph
    >>> [s.removed for s in submechanisms(icrgraph.load("baron2018-rpr"))]
    [('3',), ('4',), ('5',), ('6',), ('2', '5', '6')]
    """
    run = _RemovalSearch(mechanism, max_removed, limit)
    # The search recurses once per removable link (two frames a level): a ladder of 500 links
    # goes deeper than Python's default limit. Python's own calls do not use the C stack
    # (3.11), so the limit is raised for the search alone.
    depth = sys.getrecursionlimit()
    sys.setrecursionlimit(max(depth, 4 * len(run.removable) + 200))
    try:
        run.search(0, run.mobility())
    finally:
        sys.setrecursionlimit(depth)
    names, removable, held = run.names, run.removable, run.held
    joints_of, members = run.joints_of, run.members
    found: list[SubMechanism] = []
    for subset in sorted((tuple(sorted(removable[i] for i in t)) for t in run.found_sets),
                         key=lambda t: (len(t), t)):
        out = set(subset)
        degree = {link: sum(1 for j in joints_of[link]
                            if sum(1 for x in members[j] if x not in out) >= 2)
                  for link in range(len(names)) if link not in out}
        if any(d < 2 and link not in held for link, d in degree.items()):
            continue   # a dangling link
        removed_names = tuple(names[i] for i in subset)
        if _connected(mechanism, removed_names):
            kept = tuple(n for n in names if n not in removed_names)
            found.append(SubMechanism(removed=removed_names, links=kept))
    return tuple(found)


class _RemovalSearch:
    """The branch-and-bound search of :func:`submechanisms`, its state held here."""

    def __init__(self, mechanism: Mechanism, max_removed: int | None, limit: int) -> None:
        names = mechanism.link_names
        platform = mechanism.require_platform("its sub-mechanisms keep the ground and the "
                                              "platform")
        fixed = {mechanism.ground, platform}
        members = [sorted({mechanism.link_index(m) for m in joint.links})
                   for joint in mechanism.joints]
        welded = [bool(joint.actuated) for joint in mechanism.joints]
        # the freedoms a pair of each joint takes away: 3 - f (2 for R and P, 1 for a slot)
        takes = [KINDS[joint.type].constraints for joint in mechanism.joints]
        joints_of: list[list[int]] = [[] for _ in names]
        for j, m in enumerate(members):
            for link in m:
                joints_of[link].append(j)
        held = {mechanism.link_index(n) for n in fixed}
        # Links in breadth-first order from the platform, not passing through the ground (which
        # touches everything): a link's neighbours are decided soon after it, so a link left
        # dangling is seen a few levels down the search, not at its leaves.
        order: list[int] = []
        seen = set(held)
        frontier = [mechanism.link_index(platform)]
        while frontier:
            nxt = []
            for link in frontier:
                for j in joints_of[link]:
                    for other in members[j]:
                        if other not in seen:
                            seen.add(other)
                            order.append(other)
                            nxt.append(other)
            frontier = nxt
        removable = order + [i for i in range(len(names)) if i not in seen]
        r = len(removable)
        k = r if max_removed is None else max(0, min(max_removed, r))

        present = [len(m) for m in members]        # links of each joint still in
        # joints of each link that still join it to another link: a kept link needs two
        # (one for the ground and the platform), and removals only lower the count
        joined = [sum(1 for j in joints_of[link] if present[j] >= 2)
                  for link in range(len(names))]
        gone = [False] * len(names)
        decided = [link in held for link in range(len(names))]
        left = len(names)

        # Removing a link changes M by -3 and, at each of its joints, by 0 or by what the joint
        # took (3 - f, or 3 for a weld): the bounds that prune the search.
        most = [-3 + sum(3 if welded[j] else takes[j] for j in joints_of[link])
                for link in removable]
        rising = np.concatenate([np.cumsum(np.maximum(most, 0)[::-1])[::-1], [0]])
        # What the search below position i depends on: M, how many more links it may remove,
        # and the state of the decided links still joined to an undecided one (the frontier:
        # removed or not, and how many joints hold them). Frontiers that led nowhere are
        # remembered, so that a chain of dyads (a narrow frontier) is searched in time
        # polynomial in its length, not in the 2**r subsets.
        position = {link: p for p, link in enumerate(removable)}
        edges = [[link for link in removable[:i]
                  if any(position.get(o, -1) >= i for j in joints_of[link] for o in members[j])]
                 for i in range(r + 1)]
        dead: set[tuple[object, ...]] = set()
        self.mechanism, self.limit = mechanism, limit
        self.names = names
        self.held = held
        self.members = members
        self.welded = welded
        self.takes = takes
        self.joints_of = joints_of
        self.removable = removable
        self.r = r
        self.k = k
        self.present = present
        self.joined = joined
        self.gone = gone
        self.decided = decided
        self.rising = rising
        self.frontier = edges
        self.dead = dead
        self.left = left
        self.visited = 0
        self.found_sets: list[tuple[int, ...]] = []
        self.removed: list[int] = []

    def refuse(self) -> TooLargeError:
        affordable = 0
        while affordable < self.k and sum(
                comb(self.r, s) for s in range(1, affordable + 2)) <= self.limit:
            affordable += 1
        return TooLargeError(
            f"{self.mechanism.name} has {self.r} removable links, and the search for removals "
            f"that leave mobility 1 passed its bound of {self.limit:,} partial removals. Bound "
            f"the size of a removal: max_removed={affordable} (`--max-removed {affordable}`) "
            "tries at most "
            f"{sum(comb(self.r, s) for s in range(1, affordable + 1)):,} removals.")

    def mobility(self) -> int:   # locked: a weld takes 3 freedoms, every other pair 3 - f
        taken = sum((p - 1) * c
                    for p, w, c in zip(self.present, self.welded, self.takes, strict=True)
                    if p >= 2 and not w)
        welds = sum(1 for p, w in zip(self.present, self.welded, strict=True) if p >= 2 and w)
        return 3 * (self.left - 1) - taken - 3 * welds

    def search(self, i: int, m: int) -> None:
        self.visited += 1
        if self.visited > self.limit:
            raise self.refuse()
        room = min(self.r - i, self.k - len(self.removed))
        if m + self.rising[i] < 1 or m - 3 * room > 1:
            return   # no removal of the links still undecided reaches M = 1
        if i == self.r:
            if m == 1 and self.removed:
                self.found_sets.append(tuple(self.removed))
            return
        key = (i, m, room, bool(self.removed),
               *(-1 if self.gone[x] else self.joined[x] for x in self.frontier[i]))
        if key in self.dead:
            return
        before = len(self.found_sets)
        self.step(i, m)
        if len(self.found_sets) == before:
            self.dead.add(key)

    def step(self, i: int, m: int) -> None:
        link = self.removable[i]
        self.decided[link] = True
        if self.joined[link] >= 2:
            self.search(i + 1, m)                    # keep link i
        self.decided[link] = False
        if len(self.removed) < self.k:                    # remove it
            change = -3
            dangling = False
            loosened = []
            for j in self.joints_of[link]:
                if self.welded[j]:
                    change += 3 if self.present[j] == 2 else 0
                else:
                    change += self.takes[j] if self.present[j] >= 2 else 0
                self.present[j] -= 1
                if self.present[j] == 1:             # the joint now holds one link only
                    other = next(x for x in self.members[j] if x != link and not self.gone[x])
                    self.joined[other] -= 1
                    loosened.append(other)
                    dangling |= (self.decided[other] and other not in self.held
                                 and self.joined[other] < 2)
            self.gone[link] = True
            self.left -= 1
            self.removed.append(i)
            if not dangling:
                self.search(i + 1, m + change)
            self.removed.pop()
            self.left += 1
            self.gone[link] = False
            for other in loosened:
                self.joined[other] += 1
            for j in self.joints_of[link]:
                self.present[j] += 1


def _connected(mechanism: Mechanism, removed: tuple[str, ...]) -> bool:
    from icrgraph._graphs import connected_parts

    gone = set(removed)
    kept = [link.name for link in mechanism.links if link.name not in gone]
    edges = []
    for joint in mechanism.joints:
        members = [m for m in joint.links if m not in gone]
        edges += [(members[0], m) for m in members[1:]]
    return len(connected_parts(kept, edges)) == 1


@dataclass(frozen=True)
class Topology:
    """What a mechanism is: the summary printed by ``icrgraph info``.

    ``free`` and ``locked`` are its kinematic chains with actuators free and locked; the
    mobility counts come from them, the instantaneous ones from the rank of their velocity
    constraints at the file's configuration.

    Examples
    --------
    >>> import icrgraph
    >>> found = topology(icrgraph.load("baron2018-rpr"))
    >>> found.mobility_free, found.kinematic_redundancy
    (4, 1)
    """

    mechanism: Mechanism
    free: Chain
    locked: Chain
    instantaneous_free: int
    instantaneous_locked: int
    task_freedom: int
    submechanisms: tuple[SubMechanism, ...]
    warnings: tuple[str, ...]

    @property
    def mobility_free(self) -> int:
        """Grübler's mobility with the actuators free."""
        return self.free.grubler

    @property
    def mobility_locked(self) -> int:
        """Grübler's mobility with the actuators locked (negative: over-constrained)."""
        return self.locked.grubler

    @property
    def actuators(self) -> tuple[str, ...]:
        """Names of the actuators, links first."""
        return tuple(a.name for a in self.mechanism.actuators)

    @property
    def kinematic_redundancy(self) -> int:
        """Mobility with the actuators free less the task freedom.

        The dimension of the self-motion with the platform held (0 without a platform).
        """
        if self.mechanism.platform is None:
            return 0
        return max(self.instantaneous_free - self.task_freedom, 0)

    @property
    def actuation_redundancy(self) -> int:
        """Actuators less the mobility with them free, where positive.

        How many more actuators than freedoms.
        """
        return max(len(self.actuators) - self.instantaneous_free, 0)

    @property
    def redundancy(self) -> int:
        """The degree of kinematic redundancy (:attr:`kinematic_redundancy`)."""
        return self.kinematic_redundancy

    def _repr_html_(self) -> str:
        from icrgraph._report import html_table

        rows = [("mobility, actuators free", f"{self.free.grubler} (at this configuration "
                 f"{self.instantaneous_free})"),
                ("mobility, actuators locked", f"{self.locked.grubler} (at this "
                 f"configuration {self.instantaneous_locked})"),
                ("actuators", ", ".join(self.actuators) or "none"),
                ("task freedom", str(self.task_freedom)),
                ("kinematic redundancy", str(self.kinematic_redundancy)),
                ("actuation redundancy", str(self.actuation_redundancy))]
        rows += [("mobility-1 sub-mechanism", s.label) for s in self.submechanisms]
        return html_table(self.mechanism.name, rows)

    def to_dict(self) -> dict[str, object]:
        """Return the summary as plain data (what ``icrgraph info --json`` prints).

        Returns
        -------
        dict
            Plain data of the topology.

        Examples
        --------
        >>> import icrgraph
        >>> sorted(topology(icrgraph.load("fourbar")).to_dict())[:3]
        ['actuators', 'ground', 'joints']
        """
        m = self.mechanism

        def count(chain: Chain, instantaneous: int) -> dict[str, int]:
            joints, links = len(chain.pairs), len(chain.bodies)
            return {"M": chain.grubler, "F": chain.freedoms, "J": joints, "L": links,
                    "loops": joints - links + 1, "instantaneous": instantaneous}

        return {
            "name": m.name,
            "title": m.title,
            "source": m.source,
            "ground": m.ground,
            "platform": m.platform,
            "links": [
                {"name": link.name, "label": link.label, "actuated": link.actuated or False,
                 "joints": [j.name for j in m.joints_of(link.name)]}
                for link in m.links
            ],
            "joints": [
                {"name": j.name, "type": j.type, "links": list(j.links), "at": list(j.at),
                 **({"axis": list(j.axis)} if j.axis else {}),
                 **({"centres": list(j.centres), "radii": list(j.radii)} if j.centres
                    and j.radii else {}), "actuated": j.actuated}
                for j in m.joints
            ],
            "actuators": list(self.actuators),
            "mobility": {
                "actuators_free": count(self.free, self.instantaneous_free),
                "actuators_locked": count(self.locked, self.instantaneous_locked),
            },
            "task_freedom": self.task_freedom,
            "redundancy": {"kinematic": self.kinematic_redundancy,
                           "actuation": self.actuation_redundancy},
            "submechanisms": [
                {"removed": list(s.removed), "links": list(s.links)} for s in self.submechanisms
            ],
            "warnings": list(self.warnings),
        }


def topology(mechanism: Mechanism, *, max_removed: int | None = None) -> Topology:
    """Summarise the topology of ``mechanism``.

    Mobility both ways (formula and rank), actuators, task freedom, both redundancies and the
    mobility-1 sub-mechanisms.

    The task freedom is the number of independent platform twists the mechanism allows at
    its configuration (at most 3). A warning is given where the rank of the velocity
    constraints allows more freedom than the formula counts (special geometry); a negative
    count with a rigid chain is over-constraint, not a failure of the formula.

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism, at its own configuration.
    max_removed : int, optional
        Bound on the number of links a sub-mechanism removes (see :func:`submechanisms`).

    Returns
    -------
    Topology
        The summary.

    Raises
    ------
    TooLargeError
        If the sub-mechanism enumeration would exceed its bound.

    Examples
    --------
    >>> import icrgraph
    >>> t = topology(icrgraph.load("baron2018-rpr"))
    >>> t.mobility_free, t.mobility_locked, t.task_freedom, t.kinematic_redundancy
    (4, 0, 3, 1)
    """
    free = kinematic_chain(mechanism, actuators="free")
    locked = kinematic_chain(mechanism, actuators="locked")
    points = mechanism.points[None]
    local = Frame(points).to_local(points)
    axes = mechanism.axes[None]
    inst_free = int(null_dimension(free, local, axes)[0])
    inst_locked = int(null_dimension(locked, local, axes)[0])
    warnings = []
    for label, formula, rank in (("free", free.grubler, inst_free),
                                 ("locked", locked.grubler, inst_locked)):
        if rank > max(formula, 0):
            warnings.append(
                f"with actuators {label}, the mobility formula gives {formula} but the velocity "
                f"constraints at this configuration allow {rank} freedom(s): special geometry "
                "(parallel or equal links, a singular configuration) where the formula fails"
            )
    for link in mechanism.links:
        joined = [j.name for j in mechanism.joints_of(link.name) if len(set(j.links)) > 1]
        if link.name != mechanism.ground and len(joined) == 1:
            warnings.append(
                f"link {link.name!r} is joined to the rest by one joint only ({joined[0]}): it "
                "moves about it freely, a freedom that moves nothing else (counted in the "
                "mobility and the redundancy); join it to another link, or remove it")
    task = 0
    if mechanism.platform is not None:
        task = int(twist_rank(free, local, axes, free.body_of(mechanism.platform),
                              dimension=np.array([inst_free]))[0])
    subs: tuple[SubMechanism, ...] = ()
    if mechanism.platform is not None:
        subs = submechanisms(mechanism, max_removed=max_removed)
    return Topology(
        mechanism=mechanism,
        free=free,
        locked=locked,
        instantaneous_free=inst_free,
        instantaneous_locked=inst_locked,
        task_freedom=task,
        submechanisms=subs,
        warnings=tuple(warnings),
    )
