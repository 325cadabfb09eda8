"""Input–output singularities against the law of cosines and line meets written here."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import four_bar, random_four_bars

import icrgraph
from icrgraph.analysis._transmission import io_singularities
from icrgraph.cli import main


def _lengths(m):
    p = {j.name: np.array(j.at) for j in m.joints}
    dist = lambda a, b: float(np.linalg.norm(p[a] - p[b]))   # noqa: E731
    return dist("O2", "O4"), dist("O2", "A"), dist("A", "B"), dist("O4", "B"), p


def _meet(p1, p2, q1, q2):
    h = np.cross(np.cross([*p1, 1.0], [*p2, 1.0]), np.cross([*q1, 1.0], [*q2, 1.0]))
    return h[:2] / h[2]


def test_four_bar_toggles_are_where_the_law_of_cosines_puts_them():
    m = icrgraph.load("fourbar")
    ground, crank, coupler, rocker, _ = _lengths(m)
    # crank and coupler in line: |O2 B| = coupler + crank (extended) or coupler - crank
    # (folded); the angle of B seen from O2 (O4 on the x axis) by the law of cosines
    extended = math.acos((ground ** 2 + (coupler + crank) ** 2 - rocker ** 2)
                         / (2 * ground * (coupler + crank)))
    folded = math.acos((ground ** 2 + (coupler - crank) ** 2 - rocker ** 2)
                       / (2 * ground * (coupler - crank)))
    expected = sorted([math.degrees(extended) % 360, (180 + math.degrees(folded)) % 360])
    found = [s for s in io_singularities(m) if s.kind == "output locked"]
    assert len(found) == 2
    got = sorted(math.degrees(s.input_value) % 360 for s in found)
    np.testing.assert_allclose(got, expected, atol=1e-7)
    for s in found:
        j = {joint.name: s.points[m.joint_index(joint.name)] for joint in m.joints}
        # ICR(2,4): the meet of the ground line O2-O4 and the coupler line A-B, here
        centre = _meet(j["O2"], j["O4"], j["A"], j["B"])
        assert np.linalg.norm(centre - j["O2"]) < 1e-7 * m.size
        assert s.centres == "ICR(2,4) at ICR(1,2)" and s.gap < 1e-7 * m.size


def test_which_driver_makes_which_configuration_singular():
    # The same two configurations: for the crank as input the rocker locks there; for the
    # rocker as input they are where it stalls (it is at the end of its swing).
    m = icrgraph.load("fourbar")
    locks = io_singularities(m, input="O2", output="O4")
    stalls = io_singularities(m, input="O4", output="O2")
    assert {s.kind for s in locks} == {"output locked"}
    assert {s.kind for s in stalls} == {"input stalls"}
    a = sorted(round(s.output_value, 9) for s in locks)
    b = sorted(round(s.input_value, 9) for s in stalls)
    np.testing.assert_allclose(a, b, atol=1e-8)


def test_slider_crank_dead_centres():
    # An in-line slider-crank locks its slider at the two dead centres, crank 0 and 180 deg.
    m = icrgraph.load("slider-crank")
    got = sorted(round(math.degrees(s.input_value) % 360, 6) % 360
                 for s in io_singularities(m))
    assert got == [0.0, 180.0]


def test_toggles_command(capsys):
    assert main(["toggles", "fourbar"]) == 0
    out = capsys.readouterr().out
    assert "output locked" in out and "ICR(2,4) at ICR(1,2)" in out
    assert main(["toggles", "fourbar", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["singularities"]) == 2
    assert main(["toggles", "fourbar", "--input", "Q"]) == 2
    assert main(["toggles", "baron2018-rpr"]) == 2


def test_toggles_are_drawn(tmp_path, capsys):
    path = tmp_path / "toggles.png"
    assert main(["toggles", "fourbar", "--plot", str(path)]) == 0
    assert path.stat().st_size > 1000
    assert main(["toggles", "fourbar", "--plot", str(path)]) == 2   # exists: kept
    assert "exists" in capsys.readouterr().err


def _law_of_cosines(a, b, c, d):
    """Every crank angle (deg, in [0, 360)) where the crank stalls or the rocker locks."""
    stalls, locks = [], []
    for reach in (b + c, abs(b - c)):   # A at this distance from O4: coupler and rocker in line
        cos = (a * a + d * d - reach * reach) / (2 * a * d)
        if -1 < cos < 1:
            stalls += [math.degrees(math.acos(cos)), 360 - math.degrees(math.acos(cos))]
    for reach in (a + b, abs(a - b)):   # B at this distance from O2: crank and coupler in line
        if reach == 0:
            continue
        cos = (reach * reach + d * d - c * c) / (2 * reach * d)
        if -1 < cos < 1:
            beta = math.degrees(math.acos(cos))   # the angle of B from O2
            for side in (beta, -beta):
                locks.append((side if reach == a + b else side + 180) % 360)
    return sorted(stalls), sorted(locks)


@pytest.mark.parametrize("dims", [(3, 3, 3, 4), (2, 4, 3.5, 3), (1, 3, 2.5, 3),
                                  (2.5, 2, 3, 4), (1.5, 4.5, 3, 4), (2, 2, 2, 2.5)])
def test_every_toggle_the_law_of_cosines_gives_is_reported(dims):
    """Double rockers, cranks and rockers: the toggles on the branch of the file's
    configuration, mirror images included (a drive by one variable stops at its fold and
    missed the roots beyond)."""
    a, b, c, d = dims
    for start in (60.0, 300.0):
        try:
            m = four_bar(a, b, c, d, start)
        except (ValueError, icrgraph.IcrGraphError):
            continue
        stalls, locks = _law_of_cosines(a, b, c, d)
        found = io_singularities(m)
        got_stalls = sorted(math.degrees(s.input_value) % 360 for s in found
                            if s.kind == "input stalls")
        got_locks = sorted(math.degrees(s.input_value) % 360 for s in found
                           if s.kind == "output locked")
        # on one assembly branch: every stall of the law (both mirror images), and the
        # locks the branch passes
        np.testing.assert_allclose(got_stalls, stalls, atol=1e-6)
        assert all(min(abs(g - e) for e in locks) < 1e-6 for g in got_locks), (dims, got_locks)
        if not stalls:   # a crank turns round: both locks of its branch
            assert len(got_locks) == 2
        return
    pytest.fail(f"{dims} does not assemble")


@pytest.mark.slow
@random_four_bars
def test_every_toggle_the_root_scan_finds_is_reported_on_random_four_bars(dims, crank, up):
    """The independent scan is the law of cosines: the input stalls where the coupler and the
    rocker are in line, at the ends of the crank's range. The file's configuration lies on one
    circuit, the crank's interval between two stalls (its two mirror images, unless the range is
    cut in two); toggles must report both ends of it (about a second a case: with the slow
    checks; the six above run by default)."""
    a, b, c, d = dims
    m = four_bar(a, b, c, d, crank, up)
    stalls, _ = _law_of_cosines(a, b, c, d)
    expected = []
    if stalls:   # the two stalls about the crank, along which the linkage assembles
        after = [s for s in stalls if s > crank]
        before = [s for s in stalls if s < crank]
        expected = [before[-1] if before else stalls[-1], after[0] if after else stalls[0]]
    found = sorted(math.degrees(s.input_value) % 360 for s in io_singularities(m)
                   if s.kind == "input stalls")
    for value in expected:
        assert min(abs((g - value + 180) % 360 - 180) for g in found) < 1e-6, (
            dims, crank, found, stalls)
