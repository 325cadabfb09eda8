"""How the global planners rank plans: margins, both kinds of singularity, ranges, insertion.

Checked against computations made independently of the planner's grid:
- a plan's margin (the self-motion followed both ways to its nearest singularity) against
  the singularity-free arc, whose ends are roots of the singularity function refined by
  bracketing along a sampled sweep;
- the ranking on constructed grids whose best plan is known by construction;
- the actuators' lengths from the joint positions a plan writes.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

import icrgraph
from icrgraph.analysis._bottleneck import GridMoves, Programme, robust_clearance, sign_distance
from icrgraph.analysis._margins import self_motion_margins
from icrgraph.analysis._paths import PlatformPath
from icrgraph.analysis._plan_files import write_plans
from icrgraph.analysis._planning import _rank, compare, plan_path
from icrgraph.kinematics import State
from icrgraph.robot._robot import Robot

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.fixture(scope="module")
def paper():
    return Robot.of(icrgraph.load("baron2018-rpr"))


@pytest.fixture(scope="module")
def rotating(paper):
    path = PlatformPath.read(DOCS / "planning-rotating.yaml")
    return compare(paper, path, methods=["dp", "jacobian"], clearance=0.05)


def test_a_margin_is_the_distance_to_the_ends_of_the_singularity_free_arc(paper):
    targets = [[math.radians(125.0)]]
    states = [paper.positions.solve(t, start=paper.initial) for t in targets]
    margins = self_motion_margins(paper, State.stack(states), reach=[math.radians(50)],
                                  steps=200)
    for i, state in enumerate(states):
        arc = paper.arc(state)
        below, above = arc.margins
        assert arc.low_end == arc.high_end == "singularity"
        # linear interpolation of the singularity function over a 0.25 deg step
        assert margins.below[i, 0] == pytest.approx(below, abs=math.radians(2e-3))
        assert margins.above[i, 0] == pytest.approx(above, abs=math.radians(2e-3))


def test_a_margin_beyond_its_reach_is_the_reach(paper):
    margins = self_motion_margins(paper, State.stack([paper.initial]),
                                  reach=[math.radians(5)])
    assert margins.below[0, 0] == margins.above[0, 0] == pytest.approx(math.radians(5))
    assert margins.smallest[0] == pytest.approx(1.0)


def _peak_beside_a_singularity(samples=6, n=60):
    """A grid whose best plan by the total of the clearance rides a narrow peak.

    A singularity between nodes 19 and 20 at every sample; beside it, nodes 20-21, a narrow
    peak of 0.9; nodes 35-55 a broad plateau of 0.6; 0.3 elsewhere. Sample 0 is 0.3
    everywhere (the bottleneck, which both regions pass).
    """
    clearance = np.full((samples, n), 0.3)
    clearance[1:, 20:22] = 0.9
    clearance[1:, 35:56] = 0.6
    clearance[:, 19] = clearance[:, 20] = 0.02
    clearance[1:, 21] = 0.9
    sign = np.where(np.arange(n) < 20, -1.0, 1.0)[None].repeat(samples, axis=0)
    return clearance, sign


def test_the_compiled_programme_is_the_numpy_one(monkeypatch):
    """On random grids of one parameter (ties, unusable states, both signs, wrapped or not):
    the same bottleneck and the same plan, state by state, from the numba kernels and from
    the numpy steps."""
    rng = np.random.default_rng(3)
    for trial in range(120):
        K, n = int(rng.integers(2, 12)), int(rng.integers(3, 40))
        window = rng.integers(0, 4, size=(K - 1, 1))
        wrap = bool(trial % 2)
        values = rng.random((K, n))
        values[rng.random((K, n)) < 0.2] = -np.inf
        if trial % 3 == 0:
            values = np.round(values, 1)
        usable = np.isfinite(values)
        sign = np.where(usable, np.where(rng.random((K, n)) < 0.7, 1.0, -1.0), 0.0)
        found = []
        for backend in ("numba", "numpy"):
            monkeypatch.setenv("ICRGRAPH_BACKEND", backend)
            programme = Programme(GridMoves(sign, window, wrap=[wrap], cost=[0.7]), usable)
            found.append((programme.bottleneck(values),
                          programme.best(np.where(usable, values, 0.0), 0.3)))
        assert found[0] == found[1], trial


def test_a_narrow_peak_beside_a_singularity_loses_to_a_broad_region():
    clearance, sign = _peak_beside_a_singularity()
    usable = np.ones(clearance.shape, dtype=bool)
    window = [30]    # the rate limit lets a plan reach either region from anywhere

    def robust(steps):
        return robust_clearance(clearance, sign, steps.tolist())

    moves = GridMoves(sign, window, cost=[1 / 30])   # travel per rate limit, as planned
    distance = np.minimum(sign_distance(sign, usable), 10.0)   # up to a reach, as planned
    picks, _ = _rank(Programme(moves, usable), clearance, clearance, distance, -math.inf,
                     np.array([3]), robust)
    # the broad clear region: at least the reach (10 steps) from the singularity, and where
    # the clearance is largest
    assert all(35 <= p <= 55 for p in picks[1:])
    # the old tie-break, the largest total of the clearance, rides the peak: the test can fail
    old = Programme(moves, usable)
    old.keep(clearance >= old.bottleneck(clearance))
    assert all(p == 21 for p in old.widest(clearance)[1:])


def test_the_margin_is_ranked_even_where_the_bottleneck_does_not_decide():
    # the same grid, but sample 0 holds only the peak's side: the distance's bottleneck is
    # decided there, and the total of the robust clearance still keeps the others broad
    clearance, sign = _peak_beside_a_singularity()
    clearance[0, :] = -np.inf
    clearance[0, 21] = 0.3
    usable = np.isfinite(clearance)
    sign = np.where(usable, sign, 0.0)
    moves = GridMoves(sign, [30], cost=[1 / 30])
    picks, ranked = _rank(Programme(moves, usable), clearance, clearance,
                          np.minimum(sign_distance(sign, usable), 10.0), -math.inf,
                          np.array([3]),
                          lambda steps: robust_clearance(clearance, sign, steps.tolist()))
    # (its neighbours unusable: half a step from a state of another kind)
    assert picks[0] == 21 and ranked["distance"] == pytest.approx(0.5)
    # the others in the broad region, though the bottleneck is decided at sample 0
    assert all(35 <= p <= 55 for p in picks[1:])


def test_the_ranking_keeps_the_clearance_asked_first():
    clearance, sign = _peak_beside_a_singularity()
    usable = np.ones(clearance.shape, dtype=bool)
    forward = clearance.copy()
    forward[1:, 35:56] = 0.1          # the broad region misses the forward clearance asked
    picks, _ = _rank(Programme(GridMoves(sign, [30], cost=[1 / 30]), usable), clearance, forward,
                     sign_distance(sign, usable), 0.2, np.array([3]),
                     lambda steps: robust_clearance(clearance, sign, steps.tolist()))
    assert all(forward[k, p] >= 0.2 for k, p in enumerate(picks))


def test_dp_keeps_a_larger_margin_than_the_jacobian_method_on_the_rotating_path(paper,
                                                                                 rotating):
    dp, jacobian = rotating["dp"], rotating["jacobian"]
    assert dp.meets and jacobian.meets
    margin, at, unit = dp.smallest_margin()
    theirs, _, _ = jacobian.smallest_margin()
    assert unit == "deg" and margin >= theirs
    # the dp plan's nearest singularity along the self-motion, from its arc at that sample
    arc = paper.arc(dp.states[at])
    if arc.low_end == "singularity" or arc.high_end == "singularity":
        assert math.degrees(min(arc.margins)) >= min(margin, 10.0) - 2e-3
    # both kinds: its legs longer than the Jacobian plan's
    assert np.nanmin(dp.inverse) > np.nanmin(jacobian.inverse)


def test_both_kinds_rank_by_the_smaller_and_forward_by_the_measure(paper):
    path = PlatformPath.read(DOCS / "planning-rotating.yaml")
    path = PlatformPath(path.poses[140:180], None, "part")
    both = plan_path(paper, path, method="dp", grid=120, refine=0)
    forward = plan_path(paper, path, method="dp", grid=120, refine=0, kinds="forward")
    # each is the best on the same grid by its own first criterion
    assert both.combined.min() >= forward.combined.min() - 1e-12
    assert forward.values.min() >= both.values.min() - 1e-12
    # the combined value is the smaller of the measure and the legs in the unit frame
    scale = paper.jacobians.mechanism_frame[2]
    assert np.allclose(both.combined, np.minimum(both.values, both.inverse / scale))
    assert both.meta["kinds"] == "both" and forward.meta["kinds"] == "forward"


RANGE = (0.1, 12.0)


def _ranged(tmp_path, low=RANGE[0]):
    text = icrgraph.bundled_path("baron2018-rpr").read_text()
    for link in ("5", "6"):
        text = text.replace(f"  {link}: {{label: leg, actuated: length}}",
                            f"  {link}: {{label: leg, actuated: length, range: "
                            f"[{low}, {RANGE[1]}]}}")
    file = tmp_path / "ranged.yaml"
    file.write_text(text)
    return Robot.of(icrgraph.load(str(file)))


def test_no_plan_that_meets_leaves_an_actuators_range_at_its_written_joints(tmp_path):
    robot = _ranged(tmp_path)
    # the docs path about its narrow passage (sample 62), where the legs come short
    path = PlatformPath(PlatformPath.read(DOCS / "planning-path.yaml").poses[40:100])
    plans = compare(robot, path, clearance=0.0)
    files = write_plans(list(plans.values()), tmp_path / "plan.yaml")
    with open(files[1], encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    legs = {"5": ("P4", "P6"), "6": ("P5", "P7")}
    for method, plan in plans.items():
        lengths = np.array([[math.dist((float(r[f"{a}.x"]), float(r[f"{a}.y"])),
                                       (float(r[f"{b}.x"]), float(r[f"{b}.y"])))
                             for a, b in legs.values()]
                            for r in rows if r["method"] == method and r["P4.x"]])
        inside = ((lengths >= RANGE[0] - 1e-9) & (lengths <= RANGE[1] + 1e-9)).all(axis=1)
        assert plan.range_ok == bool(inside.all()), method
        if plan.meets:
            assert inside.all(), method
        if not inside.all():
            assert not plan.meets and plan.summary()["within_ranges"] is False
    # the global planners keep the ranges at every sample
    assert plans["dp"].range_ok and plans["jacobian"].range_ok


def test_a_sample_is_inserted_where_the_move_between_two_cannot_be_certified(tmp_path):
    """Legs 5 and 6 kept 0.3 long on the docs path at 40 samples: between two samples the
    straight move leaves that range, and a sample half-way lets it be certified. Re-checked
    from the CSV by the robot's geometry written out by hand (tests/test_planning.py), at
    1000 sub-steps of every move: both legs in range, det J of one sign."""
    from test_planning import _det_by_hand, _paper_joints_by_hand

    robot = _ranged(tmp_path, 0.3)
    path = PlatformPath.from_waypoints([[8, 6, 0], [4.6, 4.6, 0], [8.6, 8.6, 35]], samples=40)
    plan = plan_path(robot, path, method="dp", clearance=0.0)
    inserted = plan.meta.get("inserted", ())
    assert inserted and len(plan) == len(path) + len(inserted)
    assert any("inserted" in note for note in plan.notes)
    assert plan.certificate.certified and plan.meets and plan.rate_ok
    for i in inserted:   # half-way in pose between its neighbours
        assert np.allclose(plan.path.poses[i, :2],
                           (plan.path.poses[i - 1, :2] + plan.path.poses[i + 1, :2]) / 2)
    with open(write_plans([plan], tmp_path / "plan.yaml")[1], encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["sample"]) for r in rows if r["inserted"] == "1"] == list(inserted)
    x, y, phi, p3 = (np.array([float(r[c]) for r in rows])
                     for c in ("x", "y", "phi_deg", "redundant.P3"))
    phi = np.radians(phi)
    reference = (p3[0], *([float(rows[0][f"{n}.x"]), float(rows[0][f"{n}.y"])]
                          for n in ("P4", "P5")))
    t = np.linspace(0, 1, 1001)
    k = np.repeat(np.arange(len(rows) - 1), len(t))
    f = np.tile(t, len(rows) - 1)
    turn = np.remainder(phi[k + 1] - phi[k] + math.pi, 2 * math.pi) - math.pi
    joints = _paper_joints_by_hand(x[k] + f * (x[k + 1] - x[k]), y[k] + f * (y[k + 1] - y[k]),
                                   phi[k] + f * turn, p3[k] + f * (p3[k + 1] - p3[k]),
                                   reference)
    for a, b in (("P4", "P6"), ("P5", "P7")):
        assert np.hypot(*(joints[b] - joints[a]).T).min() >= 0.3 - 1e-9
    det = _det_by_hand(joints)
    assert np.all(np.sign(det) == np.sign(det[0]))
    # without the inserted samples the moves leave the range: the insertion was needed
    kept = np.setdiff1d(np.arange(len(rows)), inserted)
    k2 = np.repeat(np.arange(len(kept) - 1), len(t))
    i, j = kept[k2], kept[k2 + 1]
    f2 = np.tile(t, len(kept) - 1)
    turn2 = np.remainder(phi[j] - phi[i] + math.pi, 2 * math.pi) - math.pi
    coarse = _paper_joints_by_hand(x[i] + f2 * (x[j] - x[i]), y[i] + f2 * (y[j] - y[i]),
                                   phi[i] + f2 * turn2, p3[i] + f2 * (p3[j] - p3[i]),
                                   reference)
    assert min(np.hypot(*(coarse[b] - coarse[a]).T).min()
               for a, b in (("P4", "P6"), ("P5", "P7"))) < 0.3


def test_cli_margin_and_kinds(tmp_path):
    from test_planning import run

    path = tmp_path / "p.yaml"
    path.write_text("waypoints: [[8, 6, 0], [8.4, 6.2, 5]]\nsamples: 6\n")
    code, out, err = run(["plan", "baron2018-rpr", str(path), "--margin", "-1"])
    assert code == 2 and "--margin -1" in err and "Traceback" not in err
    code, out, err = run(["plan", "baron2018-rpr", str(path), "--margin", "2", "--kinds",
                          "forward", "--grid", "90"])
    assert code == 0, err
    assert "smallest margin" in out and "deg" in out
    assert "worst value within the margin P3 2 deg" in out
    assert "to the grid's step: P3 4 deg" in out
