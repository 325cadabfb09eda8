"""The numeric walk of an ICR plan: each step on float64 batches, with its error estimate.

A joint's centre is its primary centre (a pin, or the point at infinity normal to a slide); a
Kennedy step meets two lines through known centres, trying the other triangles where the meet is
ill-conditioned and velocity analysis (the null space of the constraint Jacobian) where none is
well-conditioned. Every centre is a unit homogeneous 3-vector in the mechanism's frame.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array, Bools, Codes
from icrgraph.geometry import join, unit
from icrgraph.icr._steps import (
    BOUND,
    EPS,
    INACCURATE,
    KENNEDY,
    OK,
    REST,
    SAFETY,
    SINGULAR,
    STILL,
    TRY,
    UNDEFINED,
    VELOCITY,
    Evaluated,
    How,
    Step,
    Steps,
)
from icrgraph.structure._chain import Chain
from icrgraph.structure._velocity import (
    RANK_TOLERANCE,
    body_twists,
    centres_from_twists,
)

__all__ = ["evaluate_local", "velocity_local"]


def _given_line(chain: Chain, k: int, local: Array, axes: Array) -> tuple[Array, Array]:
    """Return pair k's line-valued primary centre (unit) and its error.

    A normal through a point is as exact as its inputs; a join of two points loses what their
    closeness costs.
    """
    line, norm = unit(_primary(chain, k, local, axes))
    error = np.full(len(local), SAFETY * EPS)
    pair = chain.pairs[k]
    how, p, q = pair.joint_kind.line(pair)
    if how == "join":
        hp, hq = (np.hypot(np.hypot(local[:, i, 0], local[:, i, 1]), 1.0) for i in (p, q))
        with np.errstate(divide="ignore"):
            error *= np.maximum(1.0, hp * hq / norm)
    return line, error


def _primary(chain: Chain, source: int, local: Array, axes: Array) -> Array:
    pair = chain.pairs[source]
    return pair.joint_kind.primary(pair, chain, local, axes)


def _line(chain: Chain, h: Array, error: Array, i: int, k: int,
          j: int) -> tuple[Array, Array]:
    """Return the Kennedy line ICR(i, k)–ICR(k, j) as a unit vector, and its error estimate.

    The error is the ends' errors over the sine of the angle between them (their separation, near
    the mechanism), plus its own rounding.
    """
    a, b = chain.position(i, k), chain.position(k, j)
    line, sine = unit(join(h[:, a], h[:, b]))
    with np.errstate(divide="ignore", invalid="ignore"):
        return line, (error[:, a] + error[:, b]) / sine + SAFETY * EPS


def _meet(first: tuple[Array, Array], second: tuple[Array, Array]) -> tuple[Array, Array]:
    """Return the meet of two lines with their error estimates, and its own."""
    point, sine = unit(join(first[0], second[0]))
    with np.errstate(divide="ignore", invalid="ignore"):
        estimate = (first[1] + second[1]) / sine + SAFETY * EPS
    return point, np.where(np.isfinite(estimate), estimate, np.inf)


def _kennedy(chain: Chain, h: Array, error: Array, step: Step,
             normals: list[tuple[Array, Array]] | None = None) -> tuple[Array, Array]:
    """Meet the first two lines of ``step``; return the unit centres and their error estimates.

    The joints' ``normals`` come first, then the Kennedy lines; where the error estimate passes
    :data:`TRY`, the best-conditioned pair of all the alternatives is taken.
    """
    i, j = step.pair
    normals = normals or []
    first = (normals + [_line(chain, h, error, i, k, j)
                        for k in step.via[:max(0, 2 - len(normals))]])[:2]
    point, estimate = _meet(first[0], first[1])
    rows = np.flatnonzero(~(estimate <= TRY))
    if not rows.size or len(step.via) + len(normals) == 2:
        return point, estimate
    sub_h, sub_error = h[rows], error[rows]
    lines = [(line[rows], e[rows]) for line, e in normals]
    lines += [_line(chain, sub_h, sub_error, i, k, j) for k in step.via]
    best_point, best_estimate = point[rows], estimate[rows]
    for a, b in itertools.combinations(range(len(lines)), 2):
        candidate, candidate_estimate = _meet(lines[a], lines[b])
        better = candidate_estimate < best_estimate
        best_point = np.where(better[:, None], candidate, best_point)
        best_estimate = np.where(better, candidate_estimate, best_estimate)
    point[rows], estimate[rows] = best_point, best_estimate
    return point, estimate


@dataclass(frozen=True)
class _Found:
    """Velocity analysis of a batch.

    Unit centres, their error estimates, which pairs are at rest at that instant, and which
    configurations are singular. At a singular configuration (more than one instantaneous
    motion) a pair's centre is the same for every motion where the pair's relative twists
    over the motions are parallel (``dependent`` False: the centre given, by velocity
    analysis), depends on the motion where they are not (``dependent`` True), and the pair is
    at rest where they all vanish (``still``).
    """

    centres: Array
    error: Array
    still: npt.NDArray[np.bool_]
    singular: npt.NDArray[np.bool_]
    dependent: npt.NDArray[np.bool_] | None = None


class _Velocity:
    """Velocity analysis on demand: of every configuration (once), or of some rows."""

    def __init__(self, chain: Chain, local: Array, axes: Array) -> None:
        self.chain, self.local, self.axes = chain, local, axes
        self._all: _Found | None = None

    def all(self) -> _Found:
        if self._all is None:
            self._all = velocity_local(self.chain, self.local, self.axes)
        return self._all

    def rows(self, rows: npt.NDArray[np.intp]) -> _Found:
        if self._all is not None:
            a = self._all
            return _Found(a.centres[rows], a.error[rows], a.still[rows], a.singular[rows],
                          None if a.dependent is None else a.dependent[rows])
        return velocity_local(self.chain, self.local[rows], self.axes[rows])


def velocity_local(chain: Chain, local: Array, axes: Array) -> _Found:
    """Velocity-analysis centres in the local frame, with error estimates.

    The rounding of the null vector grows as the gap between the zero singular value and the next
    closes, and a centre's relative error as its bodies' relative twist is small.
    """
    matrix = chain.constraint_matrix(local, axes)
    n = len(local)
    if matrix.shape[-1] == 0:
        empty = np.zeros((n, len(chain.body_pairs), 3))
        return _Found(empty, np.zeros(empty.shape[:2]), np.zeros(empty.shape[:2], bool),
                      np.zeros(n, bool))
    _, values, vh = np.linalg.svd(matrix, full_matrices=True)
    unknowns = matrix.shape[-1]
    largest = np.maximum(values[:, :1], 1e-300)
    rank = (values > RANK_TOLERANCE * largest).sum(axis=-1)
    singular = unknowns - rank > 1
    # the smallest singular value of the constraints on the motion (the gap)
    gap = np.take_along_axis(values, np.clip(unknowns - 2, 0, values.shape[1] - 1)
                             * np.ones((n, 1), dtype=int), axis=1)[:, 0] / largest[:, 0]
    twists = body_twists(chain, vh[:, -1, :])
    centres = centres_from_twists(chain, twists)
    size = np.linalg.norm(centres, axis=-1)
    # At rest at this instant: a relative twist at the level of rounding. (A small but
    # real one gives a centre whose error estimate says how far to trust it.)
    still = size <= 1e3 * EPS * size.max(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        error = SAFETY * EPS / (gap[:, None] * size)
        unit_centres = centres / size[..., None]
    error = np.where(still | singular[:, None], np.inf, error)
    unit_centres = np.where(still[..., None], 0.0, unit_centres)
    dependent = np.zeros(still.shape, dtype=bool)
    for row in np.flatnonzero(singular):
        k = int(rank[row])
        gap = float(values[row, k - 1] / largest[row, 0]) if k > 0 else 1.0
        _motions(chain, vh[row, k:], gap, int(row), unit_centres, error, still, dependent)
    return _Found(unit_centres, error, still, singular, dependent)


def _motions(chain: Chain, basis: Array, gap: float, row: int, centres: Array, error: Array,
             still: Bools, dependent: Bools) -> None:
    """Each pair's centre over every motion of a singular configuration, in place.

    The pair's homogeneous centre is linear in the motion: over a basis of the motions it
    spans a space of dimension 0 (at rest at this instant), 1 (one centre for every motion:
    given, with the error of the null space's own gap, relative to the constraints'
    largest singular value) or more (it depends on the motion).
    """
    per_motion = centres_from_twists(chain, body_twists(chain, basis))   # (k, pairs, 3)
    stacked = np.transpose(per_motion, (1, 0, 2))                       # (pairs, k, 3)
    _, sigma, right = np.linalg.svd(stacked)                # (pairs, min(k, 3)), (pairs, 3, 3)
    scale = max(float(sigma[:, 0].max(initial=0.0)), 1e-300)
    nonzero = sigma[:, 0] > 1e3 * EPS * scale
    spread = np.where(nonzero, sigma[:, 1] / np.maximum(sigma[:, 0], 1e-300), 0.0) \
        if sigma.shape[1] > 1 else np.zeros(len(sigma))
    several = nonzero & (spread > 1e3 * RANK_TOLERANCE)
    one = nonzero & ~several
    for at in np.flatnonzero(one):
        direction = right[at, 0] / np.linalg.norm(right[at, 0])
        centres[row, at] = direction * (1.0 if direction[2] >= 0 else -1.0)
        error[row, at] = SAFETY * EPS / max(gap * float(sigma[at, 0]) / scale, 1e-300) + \
            float(spread[at])
    still[row] = ~nonzero
    dependent[row] = several


def evaluate_local(plan: Steps, local: Array, axes: Array, check: bool) -> Evaluated:
    """Evaluate a plan's steps on valid configurations in the mechanism's frame.

    Parameters
    ----------
    plan : ICRPlan
        The plan.
    local : ndarray, shape (N, joints, 2)
        Joint positions, in the mechanism's frame.
    axes : ndarray, shape (N, joints, 2)
        Slide directions.
    check : bool
        Whether to flag singular configurations and pairs at rest.

    Returns
    -------
    tuple of ndarray
        Unit homogeneous centres ``(N, pairs, 3)``, methods, error estimates, flags and the
        singular mask.
    """
    chain = plan.chain
    batch = local.shape[0]
    pairs = len(chain.body_pairs)
    h = np.zeros((batch, pairs, 3))
    methods = np.zeros((batch, pairs), dtype=np.int8)
    error = np.zeros((batch, pairs))
    flags = np.zeros((batch, pairs), dtype=np.int8)
    velocity = _Velocity(chain, local, axes)
    singular = velocity.all().singular if check else np.zeros(batch, dtype=bool)
    for step in plan.steps:
        at = chain.position(*step.pair)
        if step.method is How.JOINT:
            h[:, at], _ = unit(_primary(chain, step.joint, local, axes))
            error[:, at] = SAFETY * EPS
            if check:   # two bodies pinned together but at rest: every point is a centre
                flags[velocity.all().still[:, at], at] = STILL
            continue
        if step.method is How.SAME:
            other = chain.position(*step.twin)
            h[:, at], methods[:, at] = h[:, other], methods[:, other]
            error[:, at], flags[:, at] = error[:, other], flags[:, other]
            continue
        if step.method is How.REST:
            methods[:, at], flags[:, at], error[:, at] = UNDEFINED, REST, 0.0
            continue
        if step.method is How.VELOCITY:
            found = velocity.all()
            h[:, at], error[:, at] = found.centres[:, at], found.error[:, at]
            methods[:, at] = VELOCITY
        else:
            normals = [_given_line(chain, k, local, axes) for k in step.lines]
            h[:, at], error[:, at] = _kennedy(chain, h, error, step, normals)
            methods[:, at] = KENNEDY
            rows = np.flatnonzero(~(error[:, at] <= BOUND))
            if rows.size:   # no triangle is well conditioned: velocity analysis
                found = velocity.rows(rows)
                better = found.error[:, at] < error[rows, at]
                chosen = rows[better]
                h[chosen, at] = found.centres[better, at]
                error[chosen, at] = found.error[better, at]
                methods[chosen, at] = VELOCITY
        flags[:, at] = np.where(error[:, at] <= BOUND, OK, INACCURATE)
        if check:
            flags[velocity.all().still[:, at], at] = STILL
    if check and singular.any():
        _at_singular(velocity.all(), singular, h, methods, error, flags)
    methods[(flags == STILL) | (flags == SINGULAR)] = UNDEFINED
    return h, methods, error, flags, singular


def _at_singular(found: _Found, singular: Bools, h: Array, methods: Codes, error: Array,
                 flags: Codes) -> None:
    """At a singular configuration, each centre as the motions have it, whatever step found it.

    One centre for every motion: velocity analysis gives it (a rigid cluster that flexes at
    this instant moves, so its pairs are not at rest); several: flagged singular; none (at rest
    at this instant): still, or at rest for good where the topology says so.
    """
    if found.dependent is None:
        return
    rows = np.flatnonzero(singular)
    still, dependent = found.still[rows], found.dependent[rows]
    r, c = np.nonzero(~still & ~dependent)
    r = rows[r]
    h[r, c], error[r, c], methods[r, c] = found.centres[r, c], found.error[r, c], VELOCITY
    flags[r, c] = np.where(error[r, c] <= BOUND, OK, INACCURATE)
    r, c = np.nonzero(dependent)
    flags[rows[r], c] = SINGULAR
    r, c = np.nonzero(still)
    r = rows[r]
    flags[r, c] = np.where(flags[r, c] == REST, REST, STILL)
