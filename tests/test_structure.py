"""Mobility of every bundled mechanism, worked out by hand; sub-mechanisms; redundancy."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import local_distance
from hypothesis import given, settings
from hypothesis import strategies as st

import icrgraph
from icrgraph import Mechanism, TooLargeError
from icrgraph.structure._topology import submechanisms, topology, topology_graph

# Grübler, M = F - 3 (J - L + 1), a k-link joint counting as k - 1 joints, F = J (one freedom
# each). Free: every actuated length is a slide between two bodies (one more link and one
# more joint each). Locked: actuated lengths rigid, actuated joints welded (L and J one less).
BY_HAND = {
    # name: (free M, locked M, actuators, task freedom, redundancy)
    # paper: L = 7 + 4 = 11, J = 5 + 2 + 2 (P6, P7 are 3-link) + 4 = 13 -> 13 - 3*3 = 4;
    #        locked L = 7, J = 9 -> 9 - 9 = 0
    "baron2018-rpr": (13 - 3 * (13 - 11 + 1), 9 - 3 * (9 - 7 + 1), 4, 3, 1),
    # four-bar family: L = 4, J = 4 -> 1; crank welded: L = 3, J = 3 -> 0
    "fourbar": (4 - 3 * (4 - 4 + 1), 3 - 3 * (3 - 3 + 1), 1, 1, 0),
    # quick-return: L = 5, J = 6, F = 5 + 2 (the slot) -> 1; crank welded: L = 4, J = 5,
    # F = 4 + 2 -> 0; the ram slides: task freedom 1
    "quick-return": (7 - 3 * (6 - 5 + 1), 6 - 3 * (5 - 4 + 1), 1, 1, 0),
    # geared five-bar: L = 5, J = 6, F = 5 + 2 (the mesh) -> 1; crank welded: L = 4, J = 5,
    # F = 4 + 2 -> 0; no platform: no task freedom, no redundancy
    "geared-fivebar": (7 - 3 * (6 - 5 + 1), 6 - 3 * (5 - 4 + 1), 1, 0, 0),
    # cam and roller follower: L = 3, J = 3 (the point C joins nothing), F = 1 + 2 (the cam
    # contact) + 1 -> 1; cam welded: L = 2, J = 2, F = 2 + 1 -> 0; the follower slides
    "cam-follower": (4 - 3 * (3 - 3 + 1), 3 - 3 * (2 - 2 + 1), 1, 1, 0),
    "slider-crank": (4 - 3 * (4 - 4 + 1), 3 - 3 * (3 - 3 + 1), 1, 1, 0),
    "offset-slider-crank": (4 - 3 * (4 - 4 + 1), 3 - 3 * (3 - 3 + 1), 1, 1, 0),
    "inverted-slider-crank": (4 - 3 * (4 - 4 + 1), 3 - 3 * (3 - 3 + 1), 1, 1, 0),
    # six-bars: L = 6, J = 7 -> 1; one drive welded: L = 5, J = 6 -> 0
    "watt-sixbar": (7 - 3 * (7 - 6 + 1), 6 - 3 * (6 - 5 + 1), 1, 1, 0),
    "stephenson-sixbar": (7 - 3 * (7 - 6 + 1), 6 - 3 * (6 - 5 + 1), 1, 1, 0),
    # eight-bar: L = 8, J = 10 -> 1; locked: L = 7, J = 9 -> 0
    "double-butterfly": (10 - 3 * (10 - 8 + 1), 9 - 3 * (9 - 7 + 1), 1, 1, 0),
    # 3-RPR: L = 5 + 3, J = 6 + 3 -> 3; locked L = 5, J = 6 -> 0
    "3rpr": (9 - 3 * (9 - 8 + 1), 6 - 3 * (6 - 5 + 1), 3, 3, 0),
    # 3-RRR: L = 8, J = 9 -> 3; three welds: L = 5, J = 6 -> 0
    "3rrr": (9 - 3 * (9 - 8 + 1), 6 - 3 * (6 - 5 + 1), 3, 3, 0),
    # 3-PRRR: L = 11, J = 12 -> 6; six welds: L = 5, J = 6 -> 0; six actuators, task 3
    "3prrr": (12 - 3 * (12 - 11 + 1), 6 - 3 * (6 - 5 + 1), 6, 3, 3),
    # 3-RRR with one RRRR leg: L = 9, J = 10 -> 4; four welds: L = 5, J = 6 -> 0; task 3
    "3rrr-redundant": (10 - 3 * (10 - 9 + 1), 6 - 3 * (6 - 5 + 1), 4, 3, 1),
    # slotted 3-RPR: L = 6, J = 7, F = 4 (D, A1, A2, A3) + 3 x 2 (slots) -> 4; four welds:
    # L = 2, J = 3, F = 6 -> 0; task 3
    "slotted-3rpr": (10 - 3 * (7 - 6 + 1), 6 - 3 * (3 - 2 + 1), 4, 3, 1),
    # 4-RPR: L = 6 + 4, J = 8 + 4 -> 3; locked L = 6, J = 8 -> -1 (over-constrained by one)
    "4rpr": (12 - 3 * (12 - 10 + 1), 8 - 3 * (8 - 6 + 1), 4, 3, 0),
}

# Actuation redundancy by hand: actuators less the mobility with them free, where positive.
ACTUATION = {"4rpr": 4 - 3}


def test_every_bundled_mechanism_is_counted_here():
    assert set(BY_HAND) == set(icrgraph.bundled_names())


@pytest.mark.parametrize("name", sorted(BY_HAND))
def test_mobility_matches_hand_count(name):
    free, locked, actuators, task, redundancy = BY_HAND[name]
    t = topology(icrgraph.load(name))
    assert (t.mobility_free, t.mobility_locked) == (free, locked)
    # The rank never goes below zero: a negative count is over-constraint, not a freedom.
    assert (t.instantaneous_free, t.instantaneous_locked) == (free, max(locked, 0))
    assert len(t.actuators) == actuators
    assert t.task_freedom == task
    assert t.kinematic_redundancy == t.redundancy == redundancy
    assert t.actuation_redundancy == ACTUATION.get(name, 0)
    assert not t.warnings      # the formula fails nowhere here: no special geometry


def test_paper_robot_has_exactly_the_five_submechanisms(robot):
    removed = {s.removed for s in submechanisms(robot)}
    assert removed == {("3",), ("4",), ("5",), ("6",), ("2", "5", "6")}


@pytest.mark.parametrize(("name", "expected"), [
    ("3rpr", {("2",), ("3",), ("4",)}),
    ("3rrr", {("2", "5"), ("3", "6"), ("4", "7")}),
    ("3prrr", {("2", "5", "8"), ("3", "6", "9"), ("4", "7", "10")}),
])
def test_parallel_robots_submechanisms(name, expected):
    # Removing a whole leg leaves a four-bar (the welded leg bases join the ground); removing
    # part of a leg leaves its base dangling.
    assert {s.removed for s in submechanisms(icrgraph.load(name))} == expected


def test_submechanisms_have_mobility_one_and_no_dangling_link(robot):
    for sub in submechanisms(robot):
        assert icrgraph.mobility(robot, actuators="locked", without=sub.removed) == 1
        kept = set(sub.links)
        for link in kept:
            # joints that still join this link to another kept link
            holding = [j for j in robot.joints
                       if link in j.links and len(kept & set(j.links)) >= 2]
            assert len(holding) >= 2, (sub.removed, link)


PARALLELOGRAM = """\
name: double-parallelogram
ground: 1
links:
  1: {}
  2: {}
  3: {}
  4: {}
  5: {}
joints:
  A: {type: R, links: [1, 2], at: [0, 0]}
  B: {type: R, links: [2, 3], at: [1, 2]}
  C: {type: R, links: [1, 4], at: [2, 0]}
  D: {type: R, links: [4, 3], at: [3, 2]}
  E: {type: R, links: [1, 5], at: [4, 0]}
  F: {type: R, links: [5, 3], at: [5, 2]}
"""


def test_parallelogram_warns_that_the_formula_fails():
    # L = 5, J = 6: M = 6 - 3 (6 - 5 + 1) = 0, yet three equal parallel cranks move.
    t = topology(Mechanism.from_yaml(PARALLELOGRAM))
    assert t.mobility_free == 0
    assert t.instantaneous_free == 1
    assert any("formula gives 0" in w and "allow 1" in w for w in t.warnings)


def _ladder(rungs):
    """A chain of four-bar loops sharing sides: many removable links."""
    lines = ["name: ladder", "ground: G", "platform: T", "links:", "  G: {}", "  T: {}"]
    joints = []
    for i in range(rungs):
        lines += [f"  a{i}: {{}}", f"  b{i}: {{}}"]
    for i in range(rungs):
        lower = "G" if i == 0 else f"a{i - 1}"
        joints.append(f"  L{i}: {{type: R, links: [{lower}, a{i}], at: [0, {i}]}}")
        joints.append(f"  R{i}: {{type: R, links: [a{i}, b{i}], at: [1, {i + 0.5}]}}")
    joints.append(f"  E: {{type: R, links: [a{rungs - 1}, T], at: [0.5, {rungs + 1}]}}")
    lines.append("joints:")
    return Mechanism.from_yaml("\n".join(lines + joints) + "\n")


def _mesh(width, height):
    """A width x height mesh of links, the bottom row pinned to the ground and the top row
    to the platform: tens of thousands of sub-mechanisms at 5 x 5."""
    names = [f"n{i}_{j}" for i in range(width) for j in range(height)]
    pairs = []
    for i in range(width):
        for j in range(height):
            here = f"n{i}_{j}"
            pairs += [(here, f"n{i + 1}_{j}")] if i + 1 < width else []
            pairs += [(here, f"n{i}_{j + 1}")] if j + 1 < height else []
            pairs += [("G", here)] if j == 0 else []
            pairs += [(here, "T")] if j == height - 1 else []
    lines = ["name: mesh", "ground: G", "platform: T", "links:", "  G: {}", "  T: {}"]
    lines += [f"  {n}: {{}}" for n in names] + ["joints:"]
    lines += [f"  J{k}: {{type: R, links: [{a}, {b}], at: [{k % 7 * 0.3}, {k // 7 * 0.4}]}}"
              for k, (a, b) in enumerate(pairs)]
    return Mechanism.from_yaml("\n".join(lines) + "\n")


def test_enumeration_refuses_beyond_its_bound_with_a_way_out():
    m = _mesh(6, 6)   # 36 removable links, every one joined to four others
    with pytest.raises(TooLargeError, match=r"max_removed=\d+"):
        submechanisms(m, limit=10_000)
    submechanisms(m, max_removed=2, limit=10_000)  # C(36,1) + C(36,2) = 666 subsets


def test_chains_of_dyads_are_searched_in_steps_polynomial_in_their_length():
    from icrgraph.bench import chain_of_dyads

    for dyads in (6, 38):   # 16 and 80 links: 2**14 and 2**78 subsets of removable links
        chain = chain_of_dyads(dyads)
        # Independently: removing the four-bar (a, b, c) and the first dyads down to a d
        # leaves e_j pinned to the ground as a crank driving the remaining dyads; any other
        # removal leaves a link dangling or the mobility other than 1.
        expected = {frozenset({"a", "b", "c", *(f"d{i}" for i in range(j + 1)),
                               *(f"e{i}" for i in range(j))}) for j in range(dyads)}
        budget = 20 * len(chain.links) ** 2   # partial removals visited
        found = submechanisms(chain, limit=budget)
        assert {frozenset(s.removed) for s in found} == expected


def test_topology_graph_counts_multiple_joints(robot):
    graph = topology_graph(robot)
    assert graph.number_of_edges() == 9   # P6 and P7 join three links each: two edges each
    assert graph.nodes["1"]["ground"] and graph.nodes["7"]["platform"]
    assert sorted(k for _, _, k in graph.edges("7", keys=True)) == ["P6", "P7"]


def test_actuated_length_expands_into_two_bodies_and_a_slide(robot):
    from icrgraph import kinematic_chain

    free = kinematic_chain(robot, actuators="free")
    assert {"3@P1", "3@P6"} <= set(free.bodies)
    slide = next(p for p in free.pairs if p.source == "3")
    assert slide.kind == "P"
    assert {free.bodies[b] for b in slide.bodies} == {"3@P1", "3@P6"}
    assert slide.axis_pins == (robot.joint_index("P1"), robot.joint_index("P6"))
    locked = kinematic_chain(robot, actuators="locked")
    assert "3" in locked.bodies and not any(p.kind == "P" for p in locked.pairs)


def test_locked_actuated_joints_weld_their_links():
    from icrgraph import kinematic_chain

    m = icrgraph.load("3rrr")
    locked = kinematic_chain(m, actuators="locked", without=["2", "5"])
    assert locked.members[0] == ("1", "3", "4")     # the ground with its two locked cranks
    assert locked.grubler == 1


def test_a_locked_joint_at_the_end_of_a_free_length_actuator_welds_that_end_only():
    # The 3-RPR with its base pivots A1 and A2 driven too, those locked and the legs' lengths
    # free: each of legs 2 and 3 is a cylinder welded to the ground and a rod sliding along
    # it (the fuzz battery found this chain could not be built). By hand: 6 bodies (ground
    # with two cylinders, two rods, leg 4's two parts, the platform), 4 R + 3 P pairs left,
    # mobility 3 * 5 - 2 * 7 = 1; pins B1 and B2 slide along fixed lines, so ICR(1,5) is the
    # meet of those lines' normals through B1 and B2.
    import yaml
    from conftest import meet_of_lines

    from icrgraph import instant_centres, kinematic_chain

    data = yaml.safe_load(icrgraph.bundled_path("3rpr").read_text())
    for name in ("A1", "A2"):
        data["joints"][name]["actuated"] = True
    m = icrgraph.Mechanism.from_yaml(yaml.safe_dump(data))
    chain = kinematic_chain(m, actuators=["A1", "A2"])
    assert len(chain.bodies) == 6 and chain.grubler == 1
    assert set(chain.members[0]) == {"1", "2", "3"}
    assert sorted(p.kind for p in chain.pairs) == ["P"] * 3 + ["R"] * 4
    at = {j.name: np.array(j.at, dtype=float) for j in m.joints}

    def normal(a, b):   # two points of the normal at b to the line a-b
        d = b - a
        return b, b + np.array([-d[1], d[0]])

    expected = meet_of_lines(*normal(at["A1"], at["B1"]), *normal(at["A2"], at["B2"]))
    found = instant_centres(m, actuators=["A1", "A2"])["1", "5"]
    np.testing.assert_allclose(found[:2] / found[2], expected, rtol=0, atol=1e-9 * m.size)


@pytest.mark.slow
@settings(max_examples=200, deadline=None, derandomize=True)
@given(data=st.data())
def test_each_locked_actuator_takes_one_freedom_whatever_else_is_driven(data):
    """Any bundled mechanism with any of its one-variable joints made driven (or not) and any
    of its actuators locked: the chain builds, and each lock takes at most one freedom from
    the free count: exactly one where it welds two bodies that were apart and no other pair
    falls inside a body (locking both joints of a cam and its follower to the ground leaves the
    contact between them nothing to hold). Where mobility 1 is left, closure's centres are the
    velocity analysis's."""
    import yaml

    from icrgraph import kinematic_chain
    from icrgraph.errors import IcrGraphError
    from icrgraph.icr._plan import icr_plan
    from icrgraph.icr._solve import velocity_centres
    from icrgraph.model._kinds import KINDS
    from icrgraph.structure._chain import locked_actuators

    name = data.draw(st.sampled_from(icrgraph.bundled_names()))
    document = yaml.safe_load(icrgraph.bundled_path(name).read_text())
    joints = document["joints"]
    drivable = sorted(n for n, j in joints.items() if KINDS[j["type"]].variable is not None
                      and len(j["links"]) == 2)
    for toggled in data.draw(st.lists(st.sampled_from(drivable), unique=True, max_size=3)):
        joints[toggled]["actuated"] = not joints[toggled].get("actuated", False)
        joints[toggled].pop("range", None)
    try:
        m = icrgraph.Mechanism.from_yaml(yaml.safe_dump(document))
    except IcrGraphError:
        return   # (a driven joint the file format refuses, as on a cam's link)
    names = sorted(locked_actuators(m, "locked"))
    chosen = data.draw(st.lists(st.sampled_from(names), unique=True)) if names else []
    free = kinematic_chain(m, actuators="free")
    chain = kinematic_chain(m, actuators=chosen)
    assert chain.grubler >= free.grubler - len(chosen), (name, chosen)
    plain = (len(chain.bodies) == len(free.bodies) - len(chosen)
             and len(chain.pairs) == len(free.pairs) - len(chosen))
    if plain:
        assert chain.grubler == free.grubler - len(chosen), (name, chosen)
    if chain.grubler != 1:
        return
    try:
        plan = icr_plan(m, actuators=chosen)
    except IcrGraphError:
        return   # (too many bodies, or bodies at rest: said, not a traceback)
    points, axes = m.points[None], m.axes[None]
    kennedy = plan.evaluate(points, axes)
    velocity = velocity_centres(plan.chain, points, axes)
    fine = ~(kennedy.flags.any() | velocity.singular.any())
    if fine:
        rest = np.isnan(velocity.homogeneous).any(-1)
        gap = local_distance(kennedy.homogeneous, velocity.homogeneous, points)
        assert np.where(rest, 0, gap).max() < 1e-7, (name, chosen)


def _brute_force(mechanism):
    """Every removal tried, each counted from scratch here (Grübler with actuators locked,
    a dangling-link test and connectivity by networkx): the oracle of the search."""
    import itertools

    import networkx as nx

    names = mechanism.link_names
    fixed = {mechanism.ground, mechanism.platform}
    removable = [n for n in names if n not in fixed]
    found = []
    for size in range(1, len(removable) + 1):
        for removed in itertools.combinations(removable, size):
            kept = [n for n in names if n not in removed]
            freedoms, live = 3 * (len(kept) - 1), {n: 0 for n in kept}
            graph = nx.Graph()
            graph.add_nodes_from(kept)
            for joint in mechanism.joints:
                members = [x for x in dict.fromkeys(joint.links) if x in kept]
                if len(members) < 2:
                    continue
                # what each pair takes, by hand: 3 - f (f = 1 for R and P, 2 for a slot)
                takes = {"R": 2, "P": 2, "slot": 1, "rolling": 2, "gear": 1}[joint.type]
                freedoms -= 3 if joint.actuated else takes * (len(members) - 1)
                for x in members:
                    live[x] += 1
                graph.add_edges_from((members[0], x) for x in members[1:])
            dangling = any(live[n] < 2 and n not in fixed for n in kept)
            if freedoms == 1 and not dangling and nx.is_connected(graph):
                found.append(tuple(removed))
    return found


@pytest.mark.parametrize("name", icrgraph.bundled_names())
def test_the_search_finds_what_trying_every_removal_finds(name):
    m = icrgraph.load(name)
    if m.platform is None:
        pytest.skip("no platform")
    assert [s.removed for s in submechanisms(m)] == _brute_force(m)


def test_the_search_on_leg_robots_and_chains():
    from icrgraph.bench import chain_of_dyads, k_rpr

    for mechanism in ([k_rpr(k) for k in (4, 5, 6)] + [chain_of_dyads(d) for d in range(5)]
                      + [_ladder(5), _mesh(3, 3), _mesh(4, 3), _mesh(2, 5)]):
        assert [s.removed for s in submechanisms(mechanism)] == _brute_force(mechanism)
    for k in (12, 20):   # too many removals to try: every pair of legs kept, and only those
        m = k_rpr(k)
        legs = [f"L{i}" for i in range(k)]
        kept = sorted(tuple(sorted(set(legs) - set(s.removed))) for s in submechanisms(m))
        assert kept == sorted(tuple(sorted(p)) for p in itertools.combinations(legs, 2))


def test_a_link_held_by_one_joint_only_is_warned_of():
    # the 3-PRRR with distal link 8 re-jointed to the ground at E1: proximal link 5 keeps
    # only R1 and spins about it, a freedom the mobility and the redundancy count
    import yaml

    from icrgraph.structure._topology import topology

    data = yaml.safe_load(icrgraph.bundled_path("3prrr").read_text())
    data["joints"]["E1"]["links"][0] = 1
    t = topology(icrgraph.Mechanism.from_yaml(yaml.safe_dump(data)))
    assert [w for w in t.warnings if "one joint only" in w] == [
        w for w in t.warnings if w.startswith("link '5' is joined to the rest by one joint "
                                              "only (R1)")]
    assert any("one joint only" in w for w in t.warnings)
    assert t.kinematic_redundancy == 4      # the spin among them: 3 sliders + link 5
    for name in icrgraph.bundled_names():   # none of the bundled files has such a link
        assert not any("one joint only" in w for w in topology(icrgraph.load(name)).warnings)


@pytest.mark.slow
def test_the_sub_mechanisms_of_a_500_link_ladder_are_found_not_a_recursion_error():
    """The search recurses once per removable link; 500 links went past Python's default
    limit (a RecursionError from info and analyze)."""
    from icrgraph.bench import chain_of_dyads

    m = chain_of_dyads(250)
    assert len(m.links) == 504
    found = icrgraph.submechanisms(m)
    assert found and all(len(s.links) < len(m.links) for s in found)


@pytest.mark.slow
def test_info_on_a_file_at_the_link_limit_answers_in_short_lines(tmp_path, capsys):
    """A valid file of 1,000 links (the documented limit, a chain of 498 dyads): info ran
    83 s into a 645 MB failure, then printed 500 lines of a thousand names each. It answers,
    the mobility by its own count (the velocity constraints' rank, independently of the
    formula: each dyad's two links and three joints add no freedom), each sub-mechanism on a
    line a reader can scan."""
    from icrgraph.bench import chain_of_dyads
    from icrgraph.cli import main

    m = chain_of_dyads(498)
    assert len(m.links) == 1000
    path = tmp_path / "limit.yaml"
    m.to_yaml(path)
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    t = icrgraph.topology(m)
    assert t.instantaneous_free == t.free.grubler   # a generic configuration: no special case
    listed = out.split("mobility-1 sub-mechanisms")[1].splitlines()[1:]
    assert len(listed) == len(t.submechanisms) > 0
    assert max(len(line) for line in out.splitlines()) < 400
    assert "more) …" in listed[-1]
