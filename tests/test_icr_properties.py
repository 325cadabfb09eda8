"""Kennedy closure against velocity analysis, on every bundled mobility-1 mechanism and every
sub-mechanism of the bundled robots, at many random configurations.

Any positions of the pins are a configuration of a mechanism of the same topology, so the
configurations are the file's own, displaced at random by up to a third of the mechanism's
size, with slide directions turned at random.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import local_distance, local_unit
from hypothesis import given, settings
from hypothesis import strategies as st

import icrgraph
from icrgraph.errors import MobilityError
from icrgraph.geometry import Frame
from icrgraph.icr._plan import icr_plan
from icrgraph.icr._solve import velocity_centres
from icrgraph.structure._topology import submechanisms


def _cases():
    cases = []
    for name in icrgraph.bundled_names():
        m = icrgraph.load(name)
        try:
            icr_plan(m)
            cases.append(pytest.param(name, (), id=name))
        except MobilityError:
            pass
        if m.platform is not None:
            for sub in submechanisms(m):
                label = f"{name}-without-{'-'.join(sub.removed)}"
                cases.append(pytest.param(name, sub.removed, id=label))
    return cases


CASES = _cases()


def _configurations(m, seed, count=32):
    rng = np.random.default_rng(seed)
    points = m.points + rng.uniform(-1, 1, (count, *m.points.shape)) * m.size / 3
    angles = rng.uniform(-0.6, 0.6, (count, len(m.joints)))
    c, s = np.cos(angles), np.sin(angles)
    ax = m.axes
    axes = np.stack([c * ax[:, 0] - s * ax[:, 1], s * ax[:, 0] + c * ax[:, 1]], axis=-1)
    return points, axes


def _well_conditioned(chain, points, axes):
    """Configurations whose velocity constraints are far from losing rank (away from the
    sub-mechanism's own singularities, where no centre is well defined)."""
    local = Frame(points).to_local(points)
    values = np.linalg.svd(chain.constraint_matrix(local, axes), compute_uv=False)
    return values[:, -1] > 1e-3 * values[:, 0]


def _conditioned(name, without, seed, count):
    """The plan and the well-conditioned random configurations of one case."""
    m = icrgraph.load(name)
    plan = icr_plan(m, without=without)
    points, axes = _configurations(m, seed, count)
    good = _well_conditioned(plan.chain, points, axes)
    return plan, points[good], axes[good]


def test_every_bundled_mechanism_is_covered():
    ids = {case.id for case in CASES}
    for name in ("fourbar", "slider-crank", "offset-slider-crank", "inverted-slider-crank",
                 "watt-sixbar", "stephenson-sixbar", "double-butterfly"):
        assert name in ids
    assert {"baron2018-rpr-without-4", "baron2018-rpr-without-2-5-6", "3rpr-without-2",
            "3rrr-without-2-5", "3prrr-without-2-5-8"} <= ids


@pytest.mark.parametrize(("name", "without"), CASES)
@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_closure_equals_velocity_analysis(name, without, seed):
    plan, points, axes = _conditioned(name, without, seed, 32)
    if len(points) == 0:
        return
    kennedy = plan.evaluate(points, axes)
    velocity = velocity_centres(plan.chain, points, axes)
    # Bodies at relative rest have no centre: both say so, for the same pairs.
    rest = np.isnan(velocity.homogeneous).any(-1)
    np.testing.assert_array_equal(np.isnan(kennedy.homogeneous).any(-1), rest)
    error = np.where(rest, 0.0, local_distance(kennedy.homogeneous, velocity.homogeneous,
                                               points))
    assert error.max() < 1e-7, (error.max(), np.unravel_index(error.argmax(), error.shape))


@pytest.mark.parametrize(("name", "without"), CASES)
@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_three_centres_of_three_bodies_are_collinear(name, without, seed):
    plan, points, axes = _conditioned(name, without, seed, 8)
    if len(points) == 0:
        return
    local = local_unit(plan.evaluate(points, axes).homogeneous, points)
    chain = plan.chain
    for i, j, k in itertools.combinations(range(len(chain.bodies)), 3):
        triple = local[:, [chain.position(i, j), chain.position(j, k), chain.position(i, k)]]
        if np.isnan(triple).any():
            continue    # two of the bodies at relative rest: no centre to line up
        assert np.abs(np.linalg.det(triple)).max() < 1e-7


@pytest.mark.parametrize(("name", "without"), CASES)
def test_the_first_two_lines_of_every_step_are_generically_distinct(name, without):
    # Each Kennedy step's first two lines must not coincide whatever the geometry (as the
    # lines through two bodies that share a pin with i or j always do), or every evaluation
    # would fall back to the alternatives. Checked at random configurations, from the
    # centres themselves.
    plan, points, axes = _conditioned(name, without, 11, 16)
    if len(points) == 0:
        return
    local = local_unit(plan.evaluate(points, axes).homogeneous, points)
    chain = plan.chain
    for step in plan.steps:
        if step.method != "kennedy":
            continue
        i, j = step.pair
        lines = []
        for k in step.lines[:2]:   # a slot's normal through its pin, in the local frame
            pair = chain.pairs[k]
            line = pair.joint_kind.primary(pair, chain, Frame(points).to_local(points), axes)
            lines.append(line / np.linalg.norm(line, axis=-1, keepdims=True))
        for k in step.via[:max(0, 2 - len(lines))]:
            line = np.cross(local[:, chain.position(i, k)], local[:, chain.position(k, j)])
            lines.append(line / np.linalg.norm(line, axis=-1, keepdims=True))
        sine = np.linalg.norm(np.cross(*lines), axis=-1)
        assert np.median(sine) > 1e-6, (plan.name(step.pair), step.via[:2])
