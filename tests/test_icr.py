"""Textbook centres worked out by hand, degenerate geometry, batches, the indeterminate
eight-bar, and the plan and circle diagram a user reads."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import local_distance, meet_of_lines

import icrgraph
from icrgraph.errors import MobilityError
from icrgraph.icr._plan import ICRPlan, icr_plan
from icrgraph.icr._solve import instant_centres, velocity_centres
from icrgraph.icr._steps import METHODS


def test_fourbar_coupler_centre_is_meet_of_crank_and_rocker_lines():
    m = icrgraph.load("fourbar")
    o2, a, b, o4 = (m.joint(n).at for n in ("O2", "A", "B", "O4"))
    expected = meet_of_lines(o2, a, o4, b)
    np.testing.assert_allclose(instant_centres(m).xy(1, 3), expected, rtol=1e-12)
    # ICR(2,4): line of the ground pivots meets the coupler line.
    np.testing.assert_allclose(instant_centres(m).xy(2, 4), meet_of_lines(o2, o4, a, b),
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["slider-crank", "offset-slider-crank"])
def test_slider_centre_is_at_infinity_normal_to_the_slide(name):
    m = icrgraph.load(name)
    centres = instant_centres(m)
    assert centres.at_infinity(1, 4)
    np.testing.assert_allclose(centres[1, 4], [0, 1, 0], atol=1e-15)
    assert centres.method(1, 4) == "joint"
    # ICR(1,3): crank line O2-A meets the normal to the slide through B.
    o2, a, b = (np.array(m.joint(n).at) for n in ("O2", "A", "B"))
    np.testing.assert_allclose(centres.xy(1, 3), meet_of_lines(o2, a, b, b + np.array([0, 1])),
                               rtol=1e-12)


def test_inverted_slider_crank_block_centre():
    m = icrgraph.load("inverted-slider-crank")
    o2, a, o4 = (np.array(m.joint(n).at) for n in ("O2", "A", "O4"))
    slide = np.array(m.joint("G").axis)
    normal = np.array([-slide[1], slide[0]])
    # ICR(1,3): the crank line meets the normal to the guide through O4.
    np.testing.assert_allclose(instant_centres(m).xy(1, 3),
                               meet_of_lines(o2, a, o4, o4 + normal), rtol=1e-12)


def test_parallel_crank_and_rocker_put_the_coupler_centre_at_infinity():
    m = icrgraph.load("fourbar")
    points = np.array([[0, 0], [0, 2], [4, 3], [4, 0]], dtype=float)  # O2, A, B, O4
    centres = instant_centres(m, points)
    assert centres.at_infinity(1, 3)
    np.testing.assert_allclose(centres[1, 3], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(centres.xy(2, 4), meet_of_lines([0, 0], [4, 0], [0, 2], [4, 3]),
                               rtol=1e-12, atol=1e-12)
    assert not np.isnan(centres.homogeneous).any()


def test_coincident_kennedy_lines_fall_back_to_another_pair_of_triangles(robot):
    # In SM-B, ICR(1,5) lies on link 3's line P1-P6 and ICR(5,7) is the pin P6, so the Kennedy
    # lines for ICR(1,7) through link 3 and through link 5 always coincide. Put that pair first
    # in the plan: evaluation must notice and use another pair of triangles.
    plan = icr_plan(robot, without=[4])
    bodies = plan.chain.bodies
    three, five = bodies.index("3"), bodies.index("5")
    step = plan.step_for(1, 7)
    assert {three, five} <= set(step.via)
    forced = (three, five, *(k for k in step.via if k not in (three, five)))
    steps = tuple(replace(s, via=forced) if s is step else s for s in plan.steps)
    degenerate = ICRPlan(plan.chain, steps, plan.stalled)
    rng = np.random.default_rng(3)
    points = robot.points + rng.normal(scale=0.4, size=(50, *robot.points.shape))
    centres = degenerate.evaluate(points)
    velocity = velocity_centres(plan.chain, points)
    assert (centres.method(1, 7) == "kennedy").all()
    assert not np.isnan(centres.homogeneous).any()
    assert local_distance(centres[1, 7][:, None], velocity[1, 7][:, None], points).max() < 1e-9


def test_double_butterfly_stalls_and_the_fallback_finds_all_28():
    m = icrgraph.load("double-butterfly")
    plan = icr_plan(m)
    assert len(plan.chain.body_pairs) == 28
    assert plan.stalled, "closure from the joints alone must stall on this linkage"
    kennedy_only = {s.pair for s in plan.steps if s.method in ("joint",)}
    assert len(kennedy_only) == 10  # ten pins
    centres = plan.evaluate()
    methods = [METHODS[c] for c in centres.methods]
    assert "velocity" in methods and "undefined" not in methods
    assert methods.count("velocity") == sum(s.method == "velocity" for s in plan.steps)
    velocity = velocity_centres(m)
    points = m.points[None]
    assert local_distance(centres.homogeneous[None], velocity.homogeneous[None],
                          points).max() < 1e-9


def test_batch_equals_one_at_a_time(robot):
    rng = np.random.default_rng(7)
    points = robot.points + rng.normal(scale=0.5, size=(20, *robot.points.shape))
    plan = icr_plan(robot, without=[4])
    batch = plan.evaluate(points)
    assert batch.homogeneous.shape == (20, 15, 3)
    for n in range(20):
        np.testing.assert_allclose(batch.homogeneous[n], plan.evaluate(points[n]).homogeneous,
                                   rtol=1e-13, atol=1e-13)


def test_scalar_in_scalar_out(robot):
    centres = instant_centres(robot, without=[5])
    assert centres.homogeneous.shape == (15, 3)
    assert centres.xy(1, 7).shape == (2,)
    assert isinstance(centres.method(1, 7), str)


def test_robot_with_mobility_other_than_one_gets_a_clear_error():
    # Actuators free (no links removed): the 3-RPR moves with three freedoms.
    with pytest.raises(MobilityError, match=r"3rpr \(actuators free\) has mobility 3.*--lock"
                                            r".*sub-mechanisms"):
        icr_plan(icrgraph.load("3rpr"))
    with pytest.raises(MobilityError, match=r"actuators locked\) has mobility 0"):
        icr_plan(icrgraph.load("3rpr"), actuators="locked")


def test_circle_diagram_records_the_triangles(robot):
    plan = icr_plan(robot, without=[4])
    graph = plan.circle_diagram()
    assert graph.number_of_nodes() == 6 and graph.number_of_edges() == 15
    edge = graph.edges["1", "7"]
    assert edge["method"] == "kennedy"
    assert set(edge["triangles"]) == {("1", "3", "7"), ("1", "2", "7")}
    assert graph.edges["2", "7"]["method"] == "kennedy"   # Q comes first, as in the paper
    assert graph.edges["2", "7"]["order"] < edge["order"]
    assert graph.edges["1", "3"] == {"method": "joint", "order": 0, "joint": "P1"}


def test_plan_is_topology_only_and_reusable(robot):
    plan = icr_plan(robot, without=[5])
    moved = robot.points + 0.3
    np.testing.assert_allclose(plan.evaluate(moved).homogeneous,
                               icr_plan(robot.with_configuration(moved), without=[5])
                               .evaluate().homogeneous, rtol=1e-13)


def test_a_centre_a_cut_plan_does_not_find_is_refused_by_name():
    from icrgraph.errors import UnknownNameError

    plan = icr_plan(icrgraph.load("baron2018-rpr"), without=[4])
    cut = plan.needed_for([plan.chain.pair_of(1, 2)])
    assert cut.step_for(1, 2).method == "joint"
    with pytest.raises(UnknownNameError, match="not in this plan"):
        cut.step_for(1, 7)
