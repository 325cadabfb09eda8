"""Inverse-kinematic (leg) singularities: where, the platform and the redundancy held, a
leg can still move.

With the platform's pose and the redundant parameters held, every body they fix is one
fixed body F, and each leg (the bodies joined to one another without passing through F) is
a structure. A leg of two bodies a and b (an RRR, RPR or PRR leg) moves only where its three
primary centres, ICR(F, a), ICR(a, b) and ICR(b, F), are collinear (Kennedy's theorem): that
is the inverse-kinematic singularity, where the inverse Jacobian loses rank and the direct
Jacobian (``q̇ = J ẋ``) does not exist. Its distance is geometric, in units of length: the
distance of one finite centre (the middle one where it is finite) from the line through
the other two. An RRR leg stretched or folded straight has its elbow on the line of its end
pins; an RPR leg reaches it only at zero length; a PRR leg when its distal link is normal to
the slide.

Legs of other shapes (three or more bodies, a pin in a slot) have no geometric distance here:
the direct Jacobian's existence says whether the configuration is inverse-singular.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from .geometry import join
from .graphs import connected_parts
from .kinematics import Parameter
from .model import Mechanism

__all__ = ["Leg", "leg_distances", "legs"]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Leg:
    """One leg: its links and, for a leg of two bodies, its three primary centres in order
    from the fixed body, each as ``(kind, joint index, joint index)``: ``("pin", j, -1)``,
    ``("slide", j, -1)`` (the slide of joint j), or ``("length", a, b)`` (the slide of an
    actuated length between pins a and b)."""

    links: tuple[str, ...]
    centres: tuple[tuple[str, int, int], ...] = ()

    @property
    def geometric(self) -> bool:
        """Whether the leg has a geometric distance (two bodies, R and P joints)."""
        return len(self.centres) == 3

    @property
    def label(self) -> str:
        return "leg " + ", ".join(self.links)


@lru_cache(maxsize=64)
def legs(mechanism: Mechanism, redundant: tuple[Parameter, ...]) -> tuple[Leg, ...]:
    """The legs of a robot with its platform and ``redundant`` parameters held.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> m = icrgraph.load("3rrr")
    >>> [leg.links for leg in legs(m, PositionModel(m).redundant)]
    [('2', '5'), ('3', '6'), ('4', '7')]
    """
    m = mechanism
    split = {link.name for link in m.links if link.actuated == "length"}
    # bodies: links, and each actuated length as its two halves at its pins
    def body(link: str, joint: str) -> str:
        return f"{link}@{joint}" if link in split else link

    fixed = {m.ground, m.platform}
    welds: list[tuple[str, str]] = []
    for p in redundant:   # a held joint variable welds its two sides
        if p.kind == "length":
            a, b = (pin.name for pin in m.pins_of(p.name))
            welds.append((body(p.name, a), body(p.name, b)))
        else:
            joint = m.joint(p.name)
            welds.append((body(joint.links[0], joint.name), body(joint.links[1], joint.name)))
    names = sorted({body(link, j.name) for j in m.joints for link in j.links})
    groups = connected_parts(names, welds)
    group_of = {n: k for k, part in enumerate(groups) for n in part}
    held = {group_of[body(f, j.name)] for j in m.joints for f in j.links if f in fixed}
    # primary pairs between groups: (group, group, centre)
    pairs: list[tuple[int, int, tuple[str, int, int]]] = []
    for index, joint in enumerate(m.joints):
        members = list(dict.fromkeys(group_of[body(link, joint.name)] for link in joint.links))
        centre = ("pin", index, -1) if joint.type == "R" else (
            ("slide", index, -1) if joint.type == "P" else ("other", index, -1))
        if any(g in held for g in members):   # a pin of the fixed body is fixed
            pairs += [(-1, g, centre) for g in members if g not in held]
        else:
            pairs += [(members[0], g, centre) for g in members[1:]]
    for link in sorted(split):
        a, b = (pin.name for pin in m.pins_of(link))
        ga, gb = group_of[body(link, a)], group_of[body(link, b)]
        if ga != gb:
            pairs.append((-1 if ga in held else ga, -1 if gb in held else gb,
                          ("length", m.joint_index(a), m.joint_index(b))))
    moving = sorted({g for g in group_of.values() if g not in held})
    edges = [(a, b) for a, b, _ in pairs if a >= 0 and b >= 0]
    found = []
    for part in connected_parts(moving, edges):
        inside = set(part)
        links = tuple(dict.fromkeys(n.split("@")[0] for k in part for n in groups[k]))
        touching = [(a, b, c) for a, b, c in pairs if a in inside or b in inside]
        centres: tuple[tuple[str, int, int], ...] = ()
        if len(part) == 2 and len(touching) == 3 and all(c[0] != "other" for *_, c in touching):
            a = next(iter(part))
            first = [t for t in touching if -1 in t[:2] and a in t[:2]]
            middle = [t for t in touching if -1 not in t[:2]]
            last = [t for t in touching if -1 in t[:2] and a not in t[:2]]
            if len(first) == len(middle) == len(last) == 1:
                centres = (first[0][2], middle[0][2], last[0][2])
        found.append(Leg(tuple(sorted(links, key=m.link_index)), centres))
    return tuple(sorted(found, key=lambda leg: m.link_index(leg.links[0])))


def _centre(kind: tuple[str, int, int], points: Array, axes: Array) -> Array:
    what, a, b = kind
    if what == "pin":
        return np.concatenate([points[:, a], np.ones((len(points), 1))], axis=-1)
    u = axes[:, a] if what == "slide" else points[:, b] - points[:, a]
    return np.stack([-u[:, 1], u[:, 0], np.zeros(len(points))], axis=-1)


def leg_distances(mechanism: Mechanism, redundant: tuple[Parameter, ...],
                  points: npt.ArrayLike | None = None,
                  axes: npt.ArrayLike | None = None) -> Array:
    """The distance of each leg from its inverse-kinematic singularity ``(..., legs)``, in
    the file's units; NaN for a leg with no geometric distance (see :class:`Leg`).

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> m = icrgraph.load("3rrr")
    >>> bool((leg_distances(m, PositionModel(m).redundant) > 0).all())
    True
    """
    m = mechanism
    single, batch, axes_batch = m.batch(points, axes)
    found = legs(m, tuple(redundant))
    out = np.full((len(batch), len(found)), np.nan)
    for k, leg in enumerate(found):
        if not leg.geometric:
            continue
        h = [_centre(c, batch, axes_batch) for c in leg.centres]
        # the middle centre if finite, else the last: tested against the line of the others
        test = 1 if leg.centres[1][0] == "pin" else (2 if leg.centres[2][0] == "pin" else 0)
        others = [h[i] for i in range(3) if i != test]
        line = join(others[0], others[1])
        point = h[test]
        with np.errstate(invalid="ignore", divide="ignore"):
            distance = np.abs((line * point).sum(-1)) / (np.hypot(line[:, 0], line[:, 1])
                                                         * np.abs(point[:, 2]))
        # two of the centres at one point: any line through them holds the third
        out[:, k] = np.where(np.hypot(line[:, 0], line[:, 1]) > 0, distance, 0.0)
    return out[0] if single else out
