"""Trustworthy numbers: every centre is within the stated bound of the exact centre, or
flagged, on configurations built to be nearly degenerate; singular and resting
configurations are flagged; results do not depend on the mechanism's scale or position.

The exact centres come from a velocity analysis written here in 60-digit arithmetic
(mpmath): the constraints of the chain's pairs, built from the float coordinates (exactly
representable), and their null vector by an LU solve with one component fixed.
"""

from __future__ import annotations

import itertools
import math

import mpmath
import numpy as np
import pytest
from conftest import local_unit
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import icrgraph
from icrgraph.icr._plan import icr_plan
from icrgraph.icr._steps import BOUND, INVALID, OK, REST, SINGULAR, STILL

mpmath.mp.dps = 60


def exact_centres(chain, points, axes, digits=False):
    """Homogeneous centres ``(pairs, 3)`` of every body pair, by a null vector of the
    velocity constraints computed in 60 digits (as mpmath numbers with ``digits``); None where
    the chain is singular."""
    n = 3 * (len(chain.bodies) - 1)
    # singular or not, by the floats of the same chain moved to the origin (a translation
    # changes no motion; rows of x ~ 1e11 would read as a loss of rank)
    moved = np.asarray(points, dtype=np.float64) - np.mean(points, axis=0)
    values = np.linalg.svd(_float_rows(chain, moved, axes), compute_uv=False)
    if len(values) >= n - 1 and values[n - 2] < 1e-6 * values[0]:
        return None   # singular, or nearly: icrgraph must flag it
    rows = []
    for pair in chain.pairs:
        a, b = pair.bodies
        if pair.kind == "R":
            x, y = (mpmath.mpf(float(v)) for v in points[pair.point])
            equations = [(-y, 1, 0), (x, 0, 1)]       # the pin moves alike in both bodies
        else:
            if pair.axis_pins is not None:
                s, e = pair.axis_pins
                d = [mpmath.mpf(float(points[e][k])) - mpmath.mpf(float(points[s][k]))
                     for k in range(2)]
                anchor = [mpmath.mpf(float(v)) for v in points[s]]
            else:
                d = [mpmath.mpf(float(v)) for v in axes[pair.axis_joint]]
                anchor = [mpmath.mpf(float(v)) for v in points[pair.axis_joint]]
            nx, ny = -d[1], d[0]
            x, y = anchor
            equations = [(1, 0, 0), (nx * -y + ny * x, nx, ny)]   # same angle, no normal slip
        for coefficients in equations:
            row = [mpmath.mpf(0)] * (3 * len(chain.bodies))
            for body, sign in ((b, 1), (a, -1)):
                for k in range(3):
                    row[3 * body + k] += sign * coefficients[k]
            rows.append(row[3:])
    pivot = int(np.argmax(np.abs(np.linalg.svd(_float_rows(chain, moved, axes))[2][-1])))
    others = [k for k in range(n) if k != pivot]
    a = mpmath.matrix([[rows[r][k] for k in others] for r in range(len(rows))])
    rhs = mpmath.matrix([-rows[r][pivot] for r in range(len(rows))])
    # redundant rows: least squares in the exact arithmetic
    solution = mpmath.qr_solve(a, rhs)[0] if len(rows) > n - 1 else mpmath.lu_solve(a, rhs)
    twist = [mpmath.mpf(0)] * 3
    for k in others:
        twist.append(solution[others.index(k)])
    twist.insert(3 + pivot, mpmath.mpf(1))
    twist = twist[: 3 * len(chain.bodies)]
    out = []
    for i, j in chain.body_pairs:
        w = twist[3 * j] - twist[3 * i]
        vx = twist[3 * j + 1] - twist[3 * i + 1]
        vy = twist[3 * j + 2] - twist[3 * i + 2]
        out.append([-vy, vx, w] if digits else [float(-vy), float(vx), float(w)])
    return out if digits else np.array(out)


def _float_rows(chain, points, axes):
    """The velocity constraints of the chain in floats (for its rank only)."""
    rows = []
    for pair in chain.pairs:
        a, b = pair.bodies
        if pair.kind == "R":
            x, y = points[pair.point]
            equations = [(-y, 1, 0), (x, 0, 1)]
        else:
            if pair.axis_pins is not None:
                s, e = pair.axis_pins
                d, (x, y) = points[e] - points[s], points[s]
            else:
                d, (x, y) = axes[pair.axis_joint], points[pair.axis_joint]
            nx, ny = -d[1], d[0]
            equations = [(1, 0, 0), (nx * -y + ny * x, nx, ny)]
        for coefficients in equations:
            row = np.zeros(3 * len(chain.bodies))
            for body, sign in ((b, 1), (a, -1)):
                row[3 * body: 3 * body + 3] += sign * np.asarray(coefficients, dtype=float)
            rows.append(row[3:])
    return np.array(rows)


CASES = [("fourbar", ()), ("slider-crank", ()), ("offset-slider-crank", ()),
         ("inverted-slider-crank", ()), ("watt-sixbar", ()), ("stephenson-sixbar", ()),
         ("double-butterfly", ()), ("baron2018-rpr", ("4",)), ("baron2018-rpr", ("5",)),
         ("baron2018-rpr", ("2", "5", "6")), ("3rrr", ("2", "5")), ("3prrr", ("2", "5", "8"))]


def near_degenerate(m, seed, gap, kind):
    """A configuration of ``m`` built to be nearly degenerate: two pins of different links
    ``gap`` of the size apart, or three pins nearly on one line, or all displaced at random."""
    rng = np.random.default_rng(seed)
    points = m.points + rng.uniform(-1, 1, m.points.shape) * m.size / 6
    pins = [j for j, joint in enumerate(m.joints) if joint.type == "R"]
    a, b, c = rng.choice(pins, 3, replace=False)
    direction = rng.normal(size=2)
    direction /= np.linalg.norm(direction)
    if kind == "coincident":
        points[b] = points[a] + gap * m.size * direction
    elif kind == "collinear":
        t = rng.uniform(0.2, 0.8)
        normal = np.array([-direction[1], direction[0]])
        points[c] = points[a] + t * (points[b] - points[a]) + gap * m.size * normal
    return points


@pytest.mark.parametrize(("name", "without"), CASES)
@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), exponent=st.floats(3, 10),
       kind=st.sampled_from(["coincident", "collinear", "random"]))
def test_every_centre_is_within_the_bound_or_flagged(name, without, seed, exponent, kind):
    m = icrgraph.load(name)
    plan = icr_plan(m, without=without)
    points = near_degenerate(m, seed, 10.0 ** -exponent, kind)
    axes = m.axes
    centres = plan.evaluate(points, axes)
    exact = exact_centres(plan.chain, points, axes)
    if exact is None:
        # the chain is singular there, or nearly: every motion-dependent centre is flagged
        assert centres.singular or (centres.flags != OK).any()
        return
    got = local_unit(centres.homogeneous[None], points[None])[0]
    want = local_unit(exact[None], points[None])[0]
    error = np.linalg.norm(np.cross(got, want), axis=-1)
    plain = centres.flags == OK
    assert not np.isnan(got[plain]).any()
    assert (error[plain] <= BOUND).all(), (error[plain].max(), np.argmax(error * plain))
    # and the error estimate is honest: never below the true error (in 1,300 cases of this
    # set, of gaps 1e-3 to 1e-15, the largest error was 1/70 of its estimate)
    assert (error[plain] <= centres.error[plain] + 1e-15).all(), (
        (error - centres.error)[plain].max())


def test_singular_and_resting_configurations_are_flagged():
    # A parallelogram four-bar folding at its change point: all four pins on one line. The
    # chain then has two instantaneous motions; no motion-dependent centre is defined.
    text = icrgraph.load("fourbar").to_yaml()
    fourbar = icrgraph.Mechanism.from_yaml(text)
    points = np.array([[0, 0], [2, 0], [6, 0], [4, 0]], dtype=float)   # O2, A, B, O4
    centres = icr_plan(fourbar).evaluate(points)
    assert centres.singular
    assert centres.flag(1, 3) and np.isnan(centres.xy(1, 3)).all()
    # A Watt six-bar without link 5: links 1, 2 and 4 make a rigid triangle (no relative
    # motion ever), and the platform turns about its one pin D.
    watt = icrgraph.load("watt-sixbar")
    centres = icr_plan(watt, without=[5]).evaluate()
    assert centres.method(1, 2) == "undefined" and centres.flags[0] == REST
    assert "no relative motion" in centres.flag(1, 2)
    np.testing.assert_allclose(centres.xy(1, 6), watt.joint("D").at)


def test_a_four_bar_at_toggle_has_a_resting_pair():
    # Crank and coupler in line: the rocker stops for an instant. ICR(1,4) is the rocker's
    # pivot; the rocker is at rest relative to the ground at this instant.
    m = icrgraph.load("fourbar")
    o2, o4 = np.array([0.0, 0.0]), np.array([4.0, 0.0])
    crank, coupler, rocker = 2.0, 4.0, 3.0
    # B at distance crank + coupler from O2 and rocker from O4
    d = np.linalg.norm(o4 - o2)
    r = crank + coupler
    x = (r * r - rocker * rocker + d * d) / (2 * d)
    b = np.array([x, math.sqrt(r * r - x * x)])
    a = o2 + crank * b / np.linalg.norm(b)
    points = np.array([o2, a, b, o4])
    centres = icr_plan(m).evaluate(points)
    velocity = icrgraph.velocity_centres(m, points)
    assert "at this instant" in velocity.flag(1, 4) or not np.isfinite(velocity.xy(1, 4)).all()
    np.testing.assert_allclose(centres.xy(1, 3), b, atol=1e-9)   # the coupler turns about B


def test_invalid_rows_are_masked_not_raised():
    m = icrgraph.load("slider-crank")
    plan = icr_plan(m)
    points = np.repeat(m.points[None], 4, axis=0)
    axes = np.repeat(m.axes[None], 4, axis=0)
    points[1, 0, 0] = np.nan
    points[2, 2, 1] = np.inf
    axes[3, 3] = 0.0                       # the slide S has no direction
    centres = plan.evaluate(points, axes)
    assert (centres.flags[1:] == INVALID).all() and (centres.flags[0] != INVALID).all()
    assert np.isfinite(centres.homogeneous[0]).all()
    assert np.isnan(centres.homogeneous[1:]).all()


SCALES = [(1e-9, 0.0), (1e-3, 0.0), (1e3, 0.0), (1e9, 0.0), (1e12, 0.0), (1.0, 1e9),
          (1e6, -1e9)]


@pytest.mark.parametrize(("scale", "shift"), SCALES)
def test_scale_and_translation_give_the_same_results(scale, shift, robot):
    base = icrgraph.analyze(robot)
    moved = robot.with_configuration(robot.points * scale + shift)
    # the file round trip too: every coordinate written is read back exactly
    moved = icrgraph.Mechanism.from_yaml(moved.to_yaml())
    np.testing.assert_array_equal(moved.points, robot.points * scale + shift)
    tolerance = 1e-9 if shift == 0 else 1e-6   # 1e9 away, coordinates keep 7 digits of 16
    a = icrgraph.analyze(moved)
    assert [p.name for p in a.redundant] == [p.name for p in base.redundant] == ["P3"]
    np.testing.assert_allclose(a.d / scale, base.d, rtol=tolerance)
    if abs(shift) / moved.size > 1e7:
        # 6e7 sizes away the coordinates as given are known to 1.3e-8 of the size: the
        # measures cannot be vouched for within the bound, and the reason says why
        for name in ("projective", "projective_spread", "distance"):
            assert math.isnan(a.value(name))
            assert "from a nearby origin" in a.evaluation.undefined(name)
    else:
        for name in ("projective", "projective_spread"):
            assert a.value(name) == pytest.approx(base.value(name), rel=tolerance)
        assert a.value("distance") / scale == pytest.approx(base.value("distance"),
                                                            rel=tolerance)
    indices = icrgraph.jacobian_indices(moved, length=moved.size)
    reference = icrgraph.jacobian_indices(robot, length=robot.size)
    assert float(indices.reciprocal_condition) == pytest.approx(
        float(reference.reciprocal_condition), rel=tolerance)
    r = icrgraph.instant_centres(moved, without=[4]).xy(1, 7)
    np.testing.assert_allclose((r - shift) / scale, icrgraph.instant_centres(
        robot, without=[4]).xy(1, 7), rtol=tolerance)
    after = icrgraph.avoid(moved, lam=3).after
    np.testing.assert_allclose(after.d / scale, 3 * base.d, rtol=max(tolerance, 1e-8))


@pytest.mark.parametrize("scale", [1e11, 1e12])
def test_a_scaled_four_bar_keeps_its_centres_finite(scale):
    m = icrgraph.load("fourbar")
    scaled = m.with_configuration(m.points * scale)
    for pair in itertools.combinations(m.link_names, 2):
        a = icrgraph.instant_centres(m).xy(*pair)
        b = icrgraph.instant_centres(scaled).xy(*pair) / scale
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-12 * m.size)


def test_extreme_scales_are_refused_with_a_message():
    m = icrgraph.load("fourbar")
    for scale in (1e-300, 1e300):
        text = m.with_configuration(m.points * scale).to_yaml()
        with pytest.raises(icrgraph.MechanismFileError) as caught:
            icrgraph.Mechanism.from_yaml(text)
        assert "unit" in str(caught.value)


# -- the file round trip ------------------------------------------------------------------------

@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(coordinates=st.lists(st.one_of(
           st.floats(-1e6, 1e6, allow_nan=False), st.sampled_from([1e-05, 0.1, 1 / 3, 2.5e-8,
                                                                   -7.25e5, 123456789.123])),
           min_size=8, max_size=8),
       lengths=st.tuples(st.floats(1e-300, 1e300), st.floats(1e-300, 1e300)).filter(
           lambda pair: pair[0] != pair[1]),
       degrees=st.tuples(st.integers(-3600, 0), st.integers(1, 3600)))
def test_every_number_written_is_read_back_exactly(coordinates, lengths, degrees):
    m = icrgraph.load("baron2018-rpr")
    points = np.array(coordinates[:7 * 2] + [0.0] * (14 - len(coordinates))).reshape(7, 2)
    points[:, 0] += np.arange(7) * 10.0      # keep the pins of each link apart
    assume(len({tuple(p) for p in points}) == 7)   # unless the coordinates undo that
    text = m.to_yaml().replace("3: {label: leg, actuated: length}",
                               f"3: {{label: leg, actuated: length, range: "
                               f"[{min(lengths)!r}, {max(lengths)!r}]}}")
    ranged = icrgraph.Mechanism.from_yaml(text)
    moved = ranged.with_configuration(points)
    again = icrgraph.Mechanism.from_yaml(moved.to_yaml())
    np.testing.assert_array_equal(again.points, moved.points)
    assert again.link("3").range == (min(lengths), max(lengths))
    # an angle range given in degrees (a tenth of a degree here) comes back as written
    low, high = degrees[0] / 10, degrees[1] / 10
    fourbar = icrgraph.load("fourbar").to_yaml().replace("range: [-180, 180]",
                                                         f"range: [{low!r}, {high!r}]")
    once = icrgraph.Mechanism.from_yaml(fourbar)
    twice = icrgraph.Mechanism.from_yaml(once.to_yaml())
    assert twice.joint("O2").range == once.joint("O2").range
    assert f"range: [{low!r}, {high!r}]".replace(".0,", ",").replace(".0]", "]") in \
        once.to_yaml().replace(".0,", ",").replace(".0]", "]")


def test_small_numbers_round_trip_through_avoid(tmp_path):
    from icrgraph.cli import main

    m = icrgraph.load("baron2018-rpr")
    points = m.points.copy()
    points[m.joint_index("P1")] = [0.00001, 2.0]      # written 1e-05, read as a number
    path = tmp_path / "robot.yaml"
    path.write_text(m.with_configuration(points).to_yaml())
    assert "1e-05" in path.read_text()
    out = tmp_path / "out.yaml"
    assert main(["avoid", str(path), "--lambda", "2", "-o", str(out)]) == 0
    again = icrgraph.Mechanism.from_yaml(out)
    assert again.joint("P1").at == (0.00001, 2.0)


def test_the_bundled_files_round_trip_exactly():
    for name in icrgraph.bundled_names():
        m = icrgraph.load(name)
        again = icrgraph.Mechanism.from_yaml(m.to_yaml())
        assert again == m, name


def test_a_sub_mechanism_at_its_own_singularity_is_flagged_by_the_check():
    # The 3-RPR without leg 4 is a four-bar A1-B1-B2-A2; with its four pins on one line it
    # folds at a change point and its platform centre is not determined.
    m = icrgraph.load("3rpr")
    points = m.points.copy()
    points[m.joint_index("B1")] = [3.0, 0.0]
    points[m.joint_index("B2")] = [7.0, 0.0]
    robot = icrgraph.Robot(m)
    checked = robot.measure(points, check=True)
    assert not checked.valid[0] and "singular configuration of its own" in checked.reason(0)
    assert np.isnan(checked["projective"])
    centres = icr_plan(m, without=["4"]).evaluate(points)
    assert centres.singular and (centres.flags[centres.methods == 3] != OK).all()


def test_a_watt_six_bar_at_toggle_flags_the_bodies_it_stops():
    # The output dyad 5-6 stretched in line (B0, D, B collinear): loop 2 holds link 2 still,
    # and through loop 1 the crank and coupler too; only the dyad moves, B across the line.
    # So 5 turns about B0, 6 about D, and links 1 to 4 are at rest relative to each other.
    m = icrgraph.load("watt-sixbar")
    points = m.points.copy()
    b0, d = points[m.joint_index("B0")], points[m.joint_index("D")]
    points[m.joint_index("B")] = b0 + 1.3 * (d - b0)
    centres = icr_plan(m).evaluate(points)
    assert not centres.singular
    for a, b in itertools.combinations("1234", 2):
        assert "at this instant" in centres.flag(a, b), (a, b)
        assert np.isnan(centres.xy(a, b)).all()
    np.testing.assert_allclose(centres.xy(1, 6), d, atol=1e-9)
    np.testing.assert_allclose(centres.xy(1, 5), b0, atol=1e-9)
    assert centres.flag(1, 6) == "" and centres.flag(5, 6) == ""


def test_files_written_get_the_permissions_of_a_new_file(tmp_path):
    import os
    import stat

    from icrgraph._files import write_atomic

    umask = os.umask(0o022)
    try:
        write_atomic(tmp_path / "out.txt", "ok")
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "out.txt").stat().st_mode) == 0o644


def _exact_sines(got, want, points):
    """The sine of the angle between each computed and exact centre, as unit homogeneous
    vectors in the mechanism's frame, all in 60 digits (the floats given are exact numbers)."""
    mp = mpmath.mpf
    centre = [sum(mp(float(p[k])) for p in points) / len(points) for k in range(2)]
    spread = mpmath.sqrt(sum((mp(float(p[0])) - centre[0]) ** 2 + (mp(float(p[1])) - centre[1])
                             ** 2 for p in points) / len(points))

    def local(h):
        x, y, w = (mp(v) if not isinstance(v, mpmath.mpf) else v for v in h)
        v = [(x - centre[0] * w) / spread, (y - centre[1] * w) / spread, w]
        norm = mpmath.sqrt(sum(c * c for c in v))
        return [c / norm for c in v]

    out = []
    for g, e in zip(got, want, strict=True):
        if not np.all(np.isfinite(g)):
            out.append(math.nan)
            continue
        a, b = local([float(v) for v in g]), local(e)
        cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        out.append(float(mpmath.sqrt(sum(c * c for c in cross))))
    return np.array(out)


@pytest.mark.parametrize("offset", [1e6, 1e9, 1e11])
@pytest.mark.parametrize(("name", "without"), [("fourbar", ()), ("slider-crank", ()),
                                               ("watt-sixbar", ()), ("baron2018-rpr", ("4",))])
def test_far_from_the_origin_a_centre_is_within_the_bound_or_flagged_with_a_true_estimate(
        name, without, offset):
    """The coordinates as given carry a rounding of EPS |x|: far from the origin that is
    larger than the bound, and the estimates must say so (a four-bar at 1e11 was said to be
    within 1e-8 while its ICR(2,4) was 3.4e-6 of its size off)."""
    m = icrgraph.load(name)
    plan = icr_plan(m, without=without)
    rng = np.random.default_rng(int(offset) % 997)
    checked = 0
    for _ in range(6):
        points = (m.points + rng.uniform(-1, 1, m.points.shape) * m.size / 8
                  + offset * rng.uniform(-1, 1, 2))
        centres = plan.evaluate(points, m.axes)
        exact = exact_centres(plan.chain, points, m.axes, digits=True)
        if exact is None:
            continue
        error = _exact_sines(centres.homogeneous, exact, points)
        plain = centres.flags == OK
        defined = np.isfinite(error) & (centres.flags != REST)
        assert (error[plain] <= BOUND).all(), (offset, error[plain].max())
        # every estimate, flagged or not, is at least the error it estimates
        assert (error[defined] <= centres.error[defined] + 1e-15).all(), (
            offset, (error - centres.error)[defined].max())
        checked += 1
    assert checked >= 3


def _exact_motion_ranks(chain, points):
    """Each pair's centre over every motion, in exact rational arithmetic: the dimension of
    the span of its homogeneous centres over a basis of the motions, and the centre where
    that is 1 (R pairs only, as the configurations here have)."""
    from fractions import Fraction

    import sympy

    rows = []
    for pair in chain.pairs:
        a, b = pair.bodies
        x, y = (Fraction(float(v)) for v in points[pair.point])
        for coefficients in ((-y, 1, 0), (x, 0, 1)):
            row = [Fraction(0)] * (3 * len(chain.bodies))
            for body, sign in ((b, 1), (a, -1)):
                for k in range(3):
                    row[3 * body + k] += sign * coefficients[k]
            rows.append(row[3:])
    basis = sympy.Matrix(rows).nullspace()
    out = []
    for i, j in chain.body_pairs:
        centres = []
        for v in basis:
            twist = [0, 0, 0, *list(v)]
            w = twist[3 * j] - twist[3 * i]
            vx = twist[3 * j + 1] - twist[3 * i + 1]
            vy = twist[3 * j + 2] - twist[3 * i + 2]
            centres.append([-vy, vx, w])
        span = sympy.Matrix(centres)
        rank = span.rank()
        unique = None
        if rank == 1:
            row = next(r for r in span.tolist() if any(r))
            unique = np.array([float(c) for c in row])
        out.append((rank, unique))
    return len(basis), out


def test_at_a_singular_configuration_each_centre_is_what_every_motion_makes_it():
    """The Stephenson six-bar without link 5, its crank locked: the frame, rocker 3 and
    coupler 4 form a triangle of pins A, B0, B, rigid but where the three are in line, where it
    flexes. There ICR(1,3), ICR(1,4) and ICR(3,4) are defined (they were said never to move
    relative), ICR(1,6) and ICR(3,6) depend on the motion (they were given as joint C), and
    ICR(4,6) is C whatever the motion."""
    m = icrgraph.load("stephenson-sixbar")
    plan = icr_plan(m, without=["5"])
    points = m.points.copy()
    points[m.joint_index("A")] = [1.0, 2.0]
    points[m.joint_index("B0")] = [5.0, 0.0]
    points[m.joint_index("B")] = [7.0, -1.0]     # exactly on the line A-B0
    motions, exact = _exact_motion_ranks(plan.chain, points)
    assert motions == 2
    centres = plan.evaluate(points)
    assert centres.singular
    for k, (rank, unique) in enumerate(exact):
        flag = int(centres.flags[k])
        if rank == 0:
            assert flag in (REST, STILL), (centres.pairs[k], flag)
        elif rank == 1:
            assert flag == OK, (centres.pairs[k], flag)
            got = centres.homogeneous[k]
            assert np.linalg.norm(np.cross(got / np.linalg.norm(got),
                                           unique / np.linalg.norm(unique))) < 1e-9
        else:
            assert flag == SINGULAR, (centres.pairs[k], flag)
    assert sorted(rank for rank, _ in exact) == [1, 1, 1, 1, 2, 2]


@pytest.mark.parametrize("offset", [1e6, 1e9, 1e11])
def test_far_from_the_origin_a_robots_centres_are_within_the_bound_or_flagged_on_every_path(
        offset):
    """A robot whose file is far from the origin: its measures come from its traced program
    (compiled, or numpy) in its own frame, where the coordinates are small, but they carry the
    rounding of the world's (EPS |x|). Each path must count it: what the compiled and the numpy
    paths give as plain is within the bound of the exact centre (60-digit velocity analysis),
    and the general path flags a centre as its full evaluation does."""
    base = icrgraph.load("baron2018-rpr")
    m = base.with_configuration(base.points + offset * np.array([0.6, -0.8]))
    robot = icrgraph.Robot.of(m)
    rng = np.random.default_rng(int(offset) % 991)
    points = m.points + rng.uniform(-1, 1, (300, *m.points.shape)) * m.size / 20
    compiled = robot.measure(points, backend="numba", measures=["projective"])
    traced = robot.measure(points, backend="numpy", measures=["projective"])
    _, marks = robot.singularity.distinct(points, m.axes, flags=True)
    if offset > 1e10:   # 7e-7 of the size is lost in the coordinates as given: nothing is plain
        assert not compiled.valid.any() and not traced.valid.any() and (marks != OK).all()
    checked = 0
    for g, group in enumerate(robot.singularity.groups):
        plan = robot.singularity.plans[group[0]]
        at = plan.chain.position(*plan.chain.pair_of(m.ground, m.platform))
        whole = plan.evaluate(points, m.axes)
        np.testing.assert_array_equal(marks[:, g], whole.flags[:, at])   # centre() = evaluate()
        for evaluation in (compiled, traced):
            for i in np.flatnonzero(evaluation.valid)[:4]:
                exact = exact_centres(plan.chain, points[i], m.axes, digits=True)
                if exact is None:
                    continue
                error = _exact_sines(evaluation.centres[i, g][None], [exact[at]], points[i])
                assert error[0] <= BOUND, (offset, g, error[0])
                checked += 1
    assert checked or offset >= 1e9   # 1e9 away the estimates pass the bound: none plain
