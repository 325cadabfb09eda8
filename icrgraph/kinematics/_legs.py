"""Inverse-kinematic (leg) singularities.

Where, the platform and the redundancy held, a leg can still move.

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

A leg of one body (a slotted lever: a pin to F and a slot in which a pin of the platform
runs) moves only where its two centres with F coincide: its pivot on the slot's normal
through the platform's pin. Its distance is the pivot's from that line (a lever whose slot
runs through its pivot reaches it only with the pin at the pivot).

Legs of other shapes (three or more bodies, a two-body leg with a line-valued centre) have
no geometric distance here: the direct Jacobian's existence says whether the configuration
is inverse-singular.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from icrgraph._graphs import connected_parts
from icrgraph._types import Array
from icrgraph.geometry import join
from icrgraph.kinematics._parameters import Parameter
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import Chain, free_chain

__all__ = ["Leg", "leg_distances", "legs"]



@dataclass(frozen=True)
class Leg:
    """One leg: its links and, where it has a geometric distance, its primary centres.

    The centres are indices in the pairs of the robot's chain with its actuators free
    (:func:`~icrgraph.structure.free_chain`): for a leg of two bodies a, b, ICR(F, a), ICR(a, b) and
    ICR(b, F) in order; for a leg of one body (a slotted lever), the two centres it has with F.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> m = icrgraph.load("3rrr")
    >>> legs(m, PositionModel(m).redundant)[0].label
    'leg 2, 5'
    """

    links: tuple[str, ...]
    centres: tuple[int, ...] = ()

    @property
    def geometric(self) -> bool:
        """Whether the leg has a geometric distance (see :mod:`icrgraph.kinematics`)."""
        return bool(self.centres)

    @property
    def label(self) -> str:
        """``leg A, B``: the leg named by its links."""
        return "leg " + ", ".join(self.links)


def legs(mechanism: Mechanism, redundant: tuple[Parameter, ...], *,
         chain: Chain | None = None) -> tuple[Leg, ...]:
    """Return the legs of a robot with its platform and ``redundant`` parameters held.

    Found anew at each call: a :class:`~icrgraph.robot.Robot` keeps its own (``robot.legs``).

    Parameters
    ----------
    mechanism : Mechanism
        The robot.
    redundant : tuple of Parameter
        The redundant parameters, held.
    chain : Chain, optional
        Its chain with the actuators free (default: built here).

    Returns
    -------
    tuple of Leg
        Each leg, with the centres that make it singular.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> m = icrgraph.load("3rrr")
    >>> [leg.links for leg in legs(m, PositionModel(m).redundant)]
    [('2', '5'), ('3', '6'), ('4', '7')]
    """
    m = mechanism
    chain = chain if chain is not None else free_chain(m)
    held_names = {p.name for p in redundant}
    # a held joint variable (or length) welds the two bodies of its pair
    welds = [(chain.bodies[pair.bodies[0]], chain.bodies[pair.bodies[1]]) for pair in chain.pairs
             if pair.source in held_names]
    groups = connected_parts(list(chain.bodies), welds)
    group_of = {n: k for k, part in enumerate(groups) for n in part}
    platform = m.require_platform("a leg runs from the ground to the platform")
    held = {group_of[chain.bodies[chain.body_of(f)]] for f in (m.ground, platform)}
    # primary pairs between groups: (group, group, pair), -1 the fixed body F
    pairs: list[tuple[int, int, int]] = []
    by_joint: dict[str, list[int]] = {}
    for k, pair in enumerate(chain.pairs):
        by_joint.setdefault(pair.source, []).append(k)
    for ks in by_joint.values():
        sides = [tuple(group_of[chain.bodies[i]] for i in chain.pairs[k].bodies) for k in ks]
        if any(g in held for side in sides for g in side):
            # a pin of the fixed body (a multiple joint there) is fixed for every link on it
            seen: set[int] = set()
            for k, side in zip(ks, sides, strict=True):
                for g in side:
                    if g not in held and g not in seen:
                        seen.add(g)
                        pairs.append((-1, g, k))
            continue
        pairs += [(a, b, k) for k, (a, b) in zip(ks, sides, strict=True) if a != b]
    moving = sorted({g for g in group_of.values() if g not in held})
    edges = [(a, b) for a, b, _ in pairs if a >= 0 and b >= 0]
    found = []
    for part in connected_parts(moving, edges):
        inside = set(part)
        links = tuple(dict.fromkeys(n.split("@")[0] for k in part for n in groups[k]))
        touching = [(a, b, k) for a, b, k in pairs if a in inside or b in inside]
        kinds = [chain.pairs[k].joint_kind.centre for *_, k in touching]
        centres: tuple[int, ...] = ()
        if len(part) == 2 and len(touching) == 3 and "line" not in kinds:
            a = next(iter(part))
            first = [t for t in touching if -1 in t[:2] and a in t[:2]]
            middle = [t for t in touching if -1 not in t[:2]]
            last = [t for t in touching if -1 in t[:2] and a not in t[:2]]
            if len(first) == len(middle) == len(last) == 1:
                centres = (first[0][2], middle[0][2], last[0][2])
        elif len(part) == 1 and len(touching) == 2 and sorted(kinds) in (
                ["point", "point"], ["line", "point"]):
            centres = tuple(k for *_, k in touching)
        found.append(Leg(tuple(sorted(links, key=m.link_index)), centres))
    return tuple(sorted(found, key=lambda leg: m.link_index(leg.links[0])))


def leg_distances(mechanism: Mechanism, redundant: tuple[Parameter, ...],
                  points: npt.ArrayLike | None = None,
                  axes: npt.ArrayLike | None = None, *, chain: Chain | None = None,
                  found: tuple[Leg, ...] | None = None) -> Array:
    """Compute each leg's distance from its inverse-kinematic singularity ``(..., legs)``.

    In the file's units; NaN for a leg with no geometric distance (see :class:`Leg`).

    Parameters
    ----------
    mechanism : Mechanism
        The robot.
    redundant : tuple of Parameter
        The redundant parameters, held with the platform.
    points, axes : array_like, optional
        Joint positions and slide directions, one configuration or a batch (default: the
        file's).
    chain : Chain, optional
        Its chain with the actuators free (default: built here; a robot passes its own).
    found : tuple of Leg, optional
        Its legs (default: found here).

    Returns
    -------
    ndarray, shape (..., legs)
        The distances, in the order of :func:`legs`.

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
    chain = chain if chain is not None else free_chain(m)
    found = found if found is not None else legs(m, tuple(redundant), chain=chain)
    out = np.full((len(batch), len(found)), np.nan)
    for k, leg in enumerate(found):
        if not leg.geometric:
            continue
        pairs = [chain.pairs[i] for i in leg.centres]
        h = [pair.joint_kind.primary(pair, chain, batch, axes_batch) for pair in pairs]
        finite = [pair.joint_kind.centre == "point" for pair in pairs]
        if len(h) == 2:   # one body: its two centres with F must meet (a point on a line)
            point, line = (h[0], h[1]) if finite[0] else (h[1], h[0])
            if all(finite):   # two pins: they must coincide
                out[:, k] = np.hypot(*(point[:, :2] / point[:, 2:] - line[:, :2]
                                       / line[:, 2:]).T)
                continue
        else:
            # the middle centre if finite, else the last: tested against the line of the
            # others
            test = 1 if finite[1] else (2 if finite[2] else 0)
            others = [h[i] for i in range(3) if i != test]
            line, point = join(others[0], others[1]), h[test]
        with np.errstate(invalid="ignore", divide="ignore"):
            distance = np.abs((line * point).sum(-1)) / (np.hypot(line[:, 0], line[:, 1])
                                                         * np.abs(point[:, 2]))
        # two of the centres at one point: any line through them holds the third
        out[:, k] = np.where(np.hypot(line[:, 0], line[:, 1]) > 0, distance, 0.0)
    return out[0] if single else out
