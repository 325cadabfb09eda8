"""Joint kinds against an independent velocity analysis written here.

The oracle: every link a body with twist (ω, vx, vy), the ground at rest; an R joint makes the
velocities of its pin equal in both links (two rows), a P joint makes the links turn together
and the slider's point keep to the guide's line (two rows), a pin in a slot keeps the pin's
velocity relative to the slotted link along the slot (one row), and so does a cam's follower
point relative to the cam along the common normal (one row: normal to a flat face, or through
a circle's centre); a point of one link writes nothing. Its null space (mobility 1)
gives every relative twist, and ICR(i, j) is where that twist has no velocity: the
homogeneous point (-vy, vx, ω). Mechanisms with slots: the bundled quick-return, and every
bundled R-only linkage with one binary link replaced by a pin in a slot between its two
neighbours (the same mobility: three freedoms of the link and four of its pins' constraints
traded for the slot's one), at random configurations and slot directions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import local_distance

import icrgraph
from icrgraph.cli import main
from icrgraph.errors import MechanismFileError
from icrgraph.icr._plan import icr_plan
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import kinematic_chain


def oracle_centres(m, points, axes):
    """Every ICR(i, j), i < j over the links in file order, ``(N, pairs, 3)``."""
    names = [link.name for link in m.links]
    index = {n: i for i, n in enumerate(names)}
    count = len(names)
    out = []
    for p, u in zip(points, axes, strict=True):
        rows = []

        def row(a, b, at, normal, turn=False):
            r = np.zeros(3 * count)
            for link, sign in ((b, 1.0), (a, -1.0)):
                k = 3 * index[link]
                if turn:
                    r[k] = sign
                else:   # normal . (v - ω × ...) at the point
                    r[k] = sign * (-normal[0] * at[1] + normal[1] * at[0])
                    r[k + 1] = sign * normal[0]
                    r[k + 2] = sign * normal[1]
            return r

        for j, joint in enumerate(m.joints):
            at = p[j]
            direction = (u[j] / np.linalg.norm(u[j]) if joint.type in ("P", "slot") or (
                joint.type == "cam" and joint.profile_radius is None) else None)
            for other in joint.links[1:]:
                a, b = joint.links[0], other
                if joint.type in ("R", "rolling"):   # no slip, no parting: a pin at the contact
                    rows += [row(a, b, at, (1.0, 0.0)), row(a, b, at, (0.0, 1.0))]
                elif joint.type == "gear":   # no slip along the tangent at the pitch point
                    c1, c2 = (p[m.joint_index(c)] for c in joint.centres)
                    d = (c2 - c1) / np.linalg.norm(c2 - c1)
                    rows.append(row(a, b, at, (-d[1], d[0])))
                elif joint.type == "P":
                    rows += [row(a, b, at, None, turn=True),
                             row(a, b, at, (-direction[1], direction[0]))]
                elif joint.type == "cam":   # nothing along the common normal
                    if direction is None:   # a circle: the normal through its centre
                        w = at - p[m.joint_index(joint.profile)]
                        normal = w / np.linalg.norm(w)
                    else:                   # a flat face: the normal to it
                        normal = (-direction[1], direction[0])
                    rows.append(row(a, b, at, normal))
                else:   # slot
                    rows.append(row(a, b, at, (-direction[1], direction[0])))
        matrix = np.array(rows)
        ground = 3 * index[m.ground]
        matrix = np.delete(matrix, [ground, ground + 1, ground + 2], axis=1)
        twist = np.linalg.svd(matrix)[2][-1]
        twist = np.insert(twist, ground, [0.0, 0.0, 0.0]).reshape(count, 3)
        centres = []
        for i in range(count):
            for k in range(i + 1, count):
                w, vx, vy = twist[k] - twist[i]
                centres.append((-vy, vx, w))
        out.append(centres)
    return np.array(out)


def _oracle_order(m, found):
    """The plan's centres in the oracle's order: the oracle's pairs are links in file order,
    the plan's are bodies (links here)."""
    names = [link.name for link in m.links]
    return [found.pairs.index((a, b)) if (a, b) in found.pairs else found.pairs.index((b, a))
            for i, a in enumerate(names) for b in names[i + 1:]]


def _replace_with_slot(m, link, rng):
    """``m`` with binary ``link`` (two R joints, each binary) replaced by a pin in a slot:
    the pin at the link's second pin, on the first neighbour's slot in a random direction."""
    first, second = m.pins_of(link)
    a = next(x for x in first.links if x != link)
    b = next(x for x in second.links if x != link)
    angle = float(rng.uniform(0, np.pi))
    lines = [f"name: {m.name}-slot-{link}", f"ground: {m.ground}", "links:"]
    lines += [f"  {n.name}: {{}}" for n in m.links if n.name != link]
    lines.append("joints:")
    for joint in m.joints:
        if joint.name == first.name:
            continue
        if joint.name == second.name:
            lines.append(f"  {joint.name}: {{type: slot, links: [{a}, {b}], "
                         f"at: [{joint.at[0]!r}, {joint.at[1]!r}], "
                         f"axis: [{math.cos(angle)!r}, {math.sin(angle)!r}]}}")
            continue
        axis = f", axis: [{joint.axis[0]!r}, {joint.axis[1]!r}]" if joint.axis else ""
        lines.append(f"  {joint.name}: {{type: {joint.type}, links: [{', '.join(joint.links)}], "
                     f"at: [{joint.at[0]!r}, {joint.at[1]!r}]{axis}}}")
    return Mechanism.from_yaml("\n".join(lines) + "\n")


def _slotted():
    rng = np.random.default_rng(11)
    out = [icrgraph.load("quick-return")]
    for name in ("fourbar", "watt-sixbar", "stephenson-sixbar", "slider-crank"):
        m = icrgraph.load(name)
        for link in m.links:
            pins = m.pins_of(link.name)
            if (link.name == m.ground or len(m.joints_of(link.name)) != 2 or len(pins) != 2
                    or any(len(p.links) != 2 for p in pins)):
                continue
            out.append(_replace_with_slot(m, link.name, rng))
    return out


SLOTTED = _slotted()


def test_the_family_is_what_it_claims():
    assert len(SLOTTED) >= 8
    for m in SLOTTED:
        assert any(j.type == "slot" for j in m.joints)
        assert kinematic_chain(m, actuators="free").grubler == 1


@pytest.mark.parametrize("m", SLOTTED, ids=[m.name for m in SLOTTED])
def test_kennedy_equals_the_velocity_analysis_with_slots(m):
    plan = icr_plan(m, actuators="free")
    rng = np.random.default_rng(len(m.name))
    count = 64
    points = m.points + rng.uniform(-1, 1, (count, *m.points.shape)) * m.size / 4
    turn = rng.uniform(-0.8, 0.8, (count, len(m.joints)))
    c, s = np.cos(turn), np.sin(turn)
    axes = np.stack([c * m.axes[:, 0] - s * m.axes[:, 1], s * m.axes[:, 0] + c * m.axes[:, 1]],
                    axis=-1)
    found = plan.evaluate(points, axes)
    expected = oracle_centres(m, points, axes)
    order = _oracle_order(m, found)
    mine = found.homogeneous[:, order]
    plain = (found.flags[:, order] == 0)
    assert plain.mean() > 0.95
    gap = local_distance(mine, expected, points)
    assert np.nanmax(np.where(plain, gap, 0.0)) < 1e-7
    # the kernel the robot model compiles takes the slot's normal too
    slots = [k for k, step in enumerate(plan.steps) if step.lines]
    assert slots, "some centre of a slotted linkage comes from a slot's normal"


def test_the_slot_normal_is_a_line_of_the_meet_in_closed_form():
    m = icrgraph.load("quick-return")
    plan = icr_plan(m)
    assert "normal to slot A through its pin" in plan.explain("2", "3")
    expression = icrgraph.closed_form(m, "2", "3")
    numbers = {s: v for s, v in zip(plan.symbols.values(), _values(m, plan), strict=True)}
    point = np.array([float(e.subs(numbers)) for e in expression], dtype=float)
    expected = oracle_centres(m, m.points[None], m.axes[None])[0]
    pair = [(a.name, b.name) for i, a in enumerate(m.links) for b in m.links[i + 1:]]
    h = expected[pair.index(("2", "3"))]
    np.testing.assert_allclose(point, h[:2] / h[2], rtol=0, atol=1e-12 * m.size)


def _values(m, plan):
    out = []
    for name in plan.symbols:
        kind, joint = name.split("_", 1)
        j = m.joint_index(joint)
        out.append({"x": m.points[j, 0], "y": m.points[j, 1], "u": m.axes[j, 0],
                    "v": m.axes[j, 1]}[kind])
    return out


def test_gruebler_counts_the_slot_as_two_freedoms():
    # by hand: quick-return L = 5, J = 6 (O2, O3, B, C, S one freedom each, A two)
    chain = kinematic_chain(icrgraph.load("quick-return"), actuators="free")
    assert (len(chain.bodies), len(chain.pairs), chain.freedoms) == (5, 6, 7)
    assert chain.grubler == 7 - 3 * (6 - 5 + 1) == 1
    assert KINDS["slot"].freedoms == 2 and KINDS["slot"].constraints == 1
    assert chain.row_starts[-1] == 2 * 5 + 1   # rows of the velocity constraints


def _located_at_line_7(tmp_path, text, words):
    """The file ``text`` is refused with a problem holding ``words``, at line 7 with a hint,
    and ``validate`` exits 2."""
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(MechanismFileError) as info:
        icrgraph.load(str(path))
    found = [p for p in info.value.problems if all(w in p.message for w in words)]
    assert found, [p.message for p in info.value.problems]
    assert found[0].line == 7 and found[0].hint
    assert main(["validate", str(path)]) == 2


BASE = """name: bad
ground: 1
links: {1: {}, 2: {}, 3: {}}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0]}
  O3: {type: R, links: [1, 3], at: [0, -3]}
"""


@pytest.mark.parametrize("line, words", [
    ("  A: {type: slot, links: [3, 2], at: [1, 1], axis: [0, 0]}", ["zero axis"]),
    ("  A: {type: slot, links: [3, 2], at: [1, 1]}", ["axis"]),
    ("  A: {type: slot, links: [3, 2, 1], at: [1, 1], axis: [1, 0]}", ["joins exactly two"]),
    ("  A: {type: slot, links: [3, 2], at: [1, 1], axis: [1, 0], actuated: true}",
     ["no single joint variable"]),
    ("  A: {type: cam, links: [3, 2], at: [1, 1]}", ["profile"]),
    ("  A: {type: gadget, links: [3, 2], at: [1, 1]}", ["gadget", "one of"]),
])
def test_bad_slots_are_located_and_exit_2(tmp_path, capsys, line, words):
    _located_at_line_7(tmp_path, BASE + line + "\n", words)
    err = capsys.readouterr()
    assert "bad.yaml:7" in err.out + err.err


@pytest.mark.parametrize("m", SLOTTED, ids=[m.name for m in SLOTTED])
def test_the_traced_centre_program_takes_the_slot_normal(m):
    # The straight-line program the compiled backend is generated from, for ICR(ground, L)
    # of every link L, against the oracle.
    from icrgraph.geometry import Frame
    from icrgraph.icr._trace import CentreTrace

    plan = icr_plan(m, actuators="free")
    rng = np.random.default_rng(7)
    points = m.points + rng.uniform(-1, 1, (40, *m.points.shape)) * m.size / 4
    axes = np.broadcast_to(m.axes, points.shape)
    expected = oracle_centres(m, points, axes)
    names = [link.name for link in m.links]
    frame = Frame(m.points[None])
    for link in names:
        if link == m.ground:
            continue
        kernel = CentreTrace([plan], m.ground, link, frame)
        local, redo = kernel(points, axes)
        world = frame.canonical_world(local)[:, 0]
        a, b = sorted((names.index(m.ground), names.index(link)))
        column = [(i, k) for i in range(len(names))
                  for k in range(i + 1, len(names))].index((a, b))
        gap = local_distance(world[:, None], expected[:, column][:, None], points)[:, 0]
        assert redo.mean() < 0.1
        assert gap[~redo].max() < 1e-7


def test_the_family_puts_slot_normals_into_centres_with_the_ground():
    used = 0
    for m in SLOTTED:
        plan = icr_plan(m, actuators="free")
        for link in m.links:
            if link.name != m.ground:
                key = plan.chain.pair_of(m.ground, link.name)
                used += any(s.lines for s in plan.needed_for([key]).steps)
    assert used >= 5


ROLLING = """name: rolling-disc
ground: 1
links: {1: {}, 2: {}, 3: {}, 4: {}}
joints:
  O: {type: R, links: [1, 3], at: [0, 0]}
  E: {type: R, links: [3, 4], at: [1.0, 3.2]}
  W: {type: R, links: [4, 2], at: [2.4, 2.4]}
  C: {type: rolling, links: [1, 2], at: [1.6970562748477143, 1.6970562748477143],
      centres: [O, W], radii: [2.4, 0.9941125496954282]}
"""


def _contacts(m, points):
    """Contact points put back where their profiles touch (on the line of the centres,
    at the ratio of the radii), for random joint positions."""
    points = points.copy()
    for joint in m.joints:
        if joint.type in ("rolling", "gear"):
            c1, c2 = (points[:, m.joint_index(c)] for c in joint.centres)
            r1, r2 = joint.radii
            points[:, m.joint_index(joint.name)] = c1 + r1 / (r1 + r2) * (c2 - c1)
    return points


@pytest.mark.parametrize("name", ["geared-fivebar", "rolling-disc"])
def test_kennedy_equals_the_velocity_analysis_with_gears_and_rolling(name):
    m = (icrgraph.load(name) if name != "rolling-disc" else Mechanism.from_yaml(ROLLING))
    plan = icr_plan(m, actuators="free")
    assert plan.chain.grubler == 1
    rng = np.random.default_rng(8)
    count = 64
    points = _contacts(m, m.points + rng.uniform(-1, 1, (count, *m.points.shape)) * m.size / 6)
    axes = np.broadcast_to(m.axes, points.shape)
    found = plan.evaluate(points, axes)
    expected = oracle_centres(m, points, axes)
    order = _oracle_order(m, found)
    # bodies that never move relative to each other (the disc's arm, made rigid by the
    # contact's fixed centre distance) have no centre: the oracle's relative twist is 0
    still = np.linalg.norm(expected, axis=-1) <= 1e-12 * np.linalg.norm(expected, axis=-1).max()
    assert np.array_equal(still.all(axis=0), found.flags[:, order].min(axis=0) != 0)
    plain = (found.flags[:, order] == 0)[:, ~still.all(axis=0)]
    assert plain.mean() > 0.95
    gap = local_distance(found.homogeneous[:, order], expected, points)[:, ~still.all(axis=0)]
    assert np.nanmax(np.where(plain, gap, 0.0)) < 1e-7
    # the contact (pitch) point is the centre of the two profiles' links
    contact = next(j for j in m.joints if j.type in ("rolling", "gear"))
    np.testing.assert_allclose(found.xy(*contact.links), points[:, m.joint_index(contact.name)],
                               atol=1e-9 * m.size)


def test_gruebler_counts_a_gear_as_two_freedoms_and_rolling_as_one():
    gears = kinematic_chain(icrgraph.load("geared-fivebar"), actuators="free")
    # by hand: L = 5, J = 6 (five pins, one freedom each, and the mesh with two)
    assert (len(gears.bodies), len(gears.pairs), gears.freedoms) == (5, 6, 7)
    assert gears.grubler == 7 - 3 * (6 - 5 + 1) == 1
    disc = kinematic_chain(Mechanism.from_yaml(ROLLING), actuators="free")
    assert disc.freedoms == 4 and disc.grubler == 4 - 3 * (4 - 4 + 1) == 1


GEARS = """name: bad
ground: 1
links: {1: {}, 2: {}, 3: {}}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0]}
  O3: {type: R, links: [1, 3], at: [4, 0]}
"""


@pytest.mark.parametrize("line, words", [
    ("  G: {type: gear, links: [2, 3], at: [1.6, 0], radii: [1.6, 2.4]}", ["centres"]),
    ("  G: {type: gear, links: [2, 3], at: [1.6, 0], centres: [O3, O2], radii: [1.6, 2.4]}",
     ["is not a pin"]),
    ("  G: {type: gear, links: [2, 3], at: [1.7, 0], centres: [O2, O3], radii: [1.6, 2.4]}",
     ["does not touch"]),
    ("  G: {type: rolling, links: [2, 3], at: [1.6, 0], centres: [O2, O3], radii: [0, 2.4]}",
     ["non-zero"]),
    ("  G: {type: R, links: [2, 3], at: [1.6, 0], radii: [1.6, 2.4]}", ["only rolling"]),
])
def test_bad_contacts_are_located_and_exit_2(tmp_path, line, words):
    _located_at_line_7(tmp_path, GEARS + line + "\n", words)


def test_the_geared_five_bar_has_no_toggle_between_its_gears(capsys):
    # the mesh turns gear 3 at a fixed ratio: its rate never vanishes
    assert main(["toggles", "geared-fivebar"]) == 0
    assert "no input-output singularity" in capsys.readouterr().out


def test_gears_drive_at_the_ratio_of_their_radii_and_their_centrodes_are_the_pitch_circles():
    from icrgraph.analysis._centrodes import centrode
    from icrgraph.kinematics._positions import PositionModel

    m = icrgraph.load("geared-fivebar")
    model = PositionModel(m, driven=True)
    crank, other = (next(p for p in model.parameters if p.name == n) for n in ("O2", "O3"))
    start = model.values(model.initial, [crank, other])
    state = model.solve([start[0] + 0.3], parameters=[crank])
    after = model.values(state, [crank, other])
    assert after[1] - start[1] == pytest.approx(-(1.6 / 2.4) * 0.3, abs=1e-9)
    residual, _ = model.constraints(state)
    assert np.abs(residual).max() < 1e-9
    # ICR(2, 3) traces each gear's pitch circle in that gear's frame, and they roll
    curve = centrode(m, "2", "3", values=np.linspace(60, 120, 31), degrees=True)
    o2, o3 = m.points[m.joint_index("O2")], m.points[m.joint_index("O3")]
    np.testing.assert_allclose(np.hypot(*(curve.fixed - o2).T), 1.6, atol=1e-9)
    np.testing.assert_allclose(np.hypot(*(curve.moving - o3).T), 2.4, atol=1e-9)
    fixed, moving = curve.arc_steps()
    np.testing.assert_allclose(fixed, moving, rtol=1e-3)


def test_a_wheel_rolling_on_a_wheel_traces_both_profiles():
    from icrgraph.analysis._centrodes import centrode

    m = Mechanism.from_yaml(ROLLING)
    curve = centrode(m, "1", "2", input="O", values=np.linspace(30, 60, 16), degrees=True)
    o, w = m.points[m.joint_index("O")], m.points[m.joint_index("W")]
    radii = m.joint("C").radii
    np.testing.assert_allclose(np.hypot(*(curve.fixed - o).T), radii[0], atol=1e-9)
    np.testing.assert_allclose(np.hypot(*(curve.moving - w).T), radii[1], atol=1e-9)
    fixed, moving = curve.arc_steps()
    np.testing.assert_allclose(fixed, moving, rtol=1e-3)


# -- cams -----------------------------------------------------------------------------------
def _xy(v):
    return f"[{float(v[0])!r}, {float(v[1])!r}]"


def _cam_text(rng, follower, profile, roller):
    """A cam (link 2, pivot O) and a follower (link 3) at random: an eccentric circle on the
    cam against the follower's roller or point, or the cam's circle against a flat face of
    the follower; the follower translating on a guide or turning about a ground pivot."""
    e, alpha = rng.uniform(0.3, 1.2), rng.uniform(0, 2 * np.pi)
    c = e * np.array([np.cos(alpha), np.sin(alpha)])
    big = rng.uniform(1.5, 3.0)
    r = rng.uniform(0.2, 0.8) if roller else 0.0
    lines = ["name: random-cam", "ground: 1", "links: {1: {}, 2: {}, 3: {}}", "joints:",
             "  O: {type: R, links: [1, 2], at: [0, 0], actuated: true}"]
    if profile == "circle":
        gamma = rng.uniform(0, 2 * np.pi)
        k = c + (big + r) * np.array([np.cos(gamma), np.sin(gamma)])
        lines += [f"  C: {{type: point, links: [2], at: {_xy(c)}}}",
                  f"  K: {{type: cam, links: [2, 3], at: {_xy(k)}, radius: {float(r)!r}, "
                  f"profile: {{centre: C, radius: {float(big)!r}}}}}"]
        face = None
    else:   # the cam's circle (about C, a point of the cam) on the follower's face
        nu = rng.uniform(0, 2 * np.pi)
        n = np.array([np.cos(nu), np.sin(nu)])
        face = np.array([-n[1], n[0]])
        k = c + big * n + rng.uniform(-1, 1) * face
        length = rng.uniform(0.5, 2.0)
        lines += [f"  F: {{type: point, links: [3], at: {_xy(k)}}}",
                  f"  K: {{type: cam, links: [3, 2], at: {_xy(c)}, radius: {float(big)!r},"
                  f" profile: {{point: F, axis: {_xy(length * face)}}}}}"]
    if follower == "translating":
        while True:   # a guide not along the face (the follower would be free on it)
            beta = rng.uniform(0, np.pi)
            g = np.array([np.cos(beta), np.sin(beta)])
            if face is None or abs(g[0] * face[1] - g[1] * face[0]) > 0.3:
                break
        lines.append(f"  G: {{type: P, links: [1, 3], at: {_xy(k)}, "
                     f"axis: {_xy(g)}}}")
    else:
        delta = rng.uniform(0, 2 * np.pi)
        a = k + rng.uniform(2, 4) * np.array([np.cos(delta), np.sin(delta)])
        lines.append(f"  A: {{type: R, links: [1, 3], at: {_xy(a)}}}")
    return "\n".join(lines) + "\n"


CAMS = [Mechanism.from_yaml(_cam_text(np.random.default_rng(seed), follower, profile, roller))
        for seed, (follower, profile, roller) in enumerate(
            [(f, p, r) for f in ("translating", "oscillating") for p in ("circle", "face")
             for r in (True, False)] * 3)]


def test_the_cam_family_is_what_it_claims():
    assert len(CAMS) == 24
    for m in CAMS:
        chain = kinematic_chain(m, actuators="free")
        # by hand: L = 3, J = 3 (O, the cam, the guide or pivot; a point joins nothing),
        # F = 1 + 2 + 1
        assert (len(chain.bodies), len(chain.pairs), chain.freedoms) == (3, 3, 4)
        assert chain.grubler == 4 - 3 * (3 - 3 + 1) == 1
    assert KINDS["cam"].freedoms == 2 and KINDS["cam"].constraints == 1
    assert KINDS["point"].freedoms == 0


@pytest.mark.parametrize("m", [icrgraph.load("cam-follower"), *CAMS],
                         ids=["cam-follower", *(f"cam{i}" for i in range(len(CAMS)))])
def test_kennedy_equals_the_velocity_analysis_with_cams(m):
    plan = icr_plan(m, actuators="free")
    rng = np.random.default_rng(5)
    count = 64
    # at the file's configuration and at random joint positions and face directions: the
    # velocity constraints hold whether or not the profiles touch there
    points = m.points + rng.uniform(-1, 1, (count, *m.points.shape)) * m.size / 6
    points[0] = m.points
    turn = rng.uniform(-0.8, 0.8, (count, len(m.joints)))
    turn[0] = 0
    c, s = np.cos(turn), np.sin(turn)
    axes = np.stack([c * m.axes[:, 0] - s * m.axes[:, 1], s * m.axes[:, 0] + c * m.axes[:, 1]],
                    axis=-1)
    expected = oracle_centres(m, points, axes)
    order = _oracle_order(m, plan.evaluate(points[:1], axes[:1]))
    for backend in ("numpy", "numba"):   # the general path and the compiled program
        found = plan.evaluate(points, axes, backend=backend)
        plain = found.flags[:, order] == 0
        assert plain.mean() > 0.95 and plain[0].all()
        gap = local_distance(found.homogeneous[:, order], expected, points)
        assert np.nanmax(np.where(plain, gap, 0.0)) < 1e-7
    # the cam-follower centre comes from the cam's common normal
    assert any(step.lines for step in plan.steps)


def test_the_cam_drives_the_follower_as_the_closed_form_says():
    from icrgraph.kinematics._positions import PositionModel

    m = icrgraph.load("cam-follower")
    model = PositionModel(m, driven=True)
    crank = model.parameter("O")
    # O's angle is that of OC (the cam's one other point), 53.13 degrees here
    start = float(model.values(model.initial, [crank])[0])
    assert start == pytest.approx(np.arctan2(0.8, 0.6), abs=1e-12)
    values, states = model.drive(crank, start + np.linspace(0, 2 * np.pi, 73))
    assert len(states) == 73
    k = m.joint_index("K")
    for value, state in zip(values, states, strict=True):
        c = np.array([np.cos(value), np.sin(value)])   # |OC| = 1
        # the roller's centre on the guide x = 0.6, at R + r = 3 from C, above it
        y = c[1] + np.sqrt(9 - (0.6 - c[0]) ** 2)
        np.testing.assert_allclose(model.points(state)[k], [0.6, y], atol=1e-9)
        # the follower's speed per unit cam speed, dy/dθ, is ICR(2, 3)'s x (on the line
        # through O normal to the guide)
        dy = c[0] + (0.6 - c[0]) * -c[1] / np.sqrt(9 - (0.6 - c[0]) ** 2)
        centre = icrgraph.instant_centres(model.configuration(state), actuators="free")
        np.testing.assert_allclose(centre.xy("2", "3"), [dy, 0.0], atol=1e-9)


def test_the_follower_dwells_where_the_closed_form_has_its_extremes(capsys):
    from icrgraph.analysis._transmission import io_singularities

    found = io_singularities(icrgraph.load("cam-follower"))
    phi = np.linspace(-np.pi, np.pi, 200001)
    y = np.sin(phi) + np.sqrt(9 - (0.6 - np.cos(phi)) ** 2)
    top, bottom = phi[np.argmax(y)], phi[np.argmin(y)]
    got = sorted((s.output_value, s.input_value) for s in found)   # bottom, then top
    assert [s.kind for s in found] == ["output locked"] * 2
    turn = np.array([g[1] for g in got]) - [bottom, top]
    np.testing.assert_allclose((turn + np.pi) % (2 * np.pi) - np.pi, 0, atol=1e-4)
    np.testing.assert_allclose([g[0] for g in got], [y.min(), y.max()], atol=1e-8)


CAM_BASE = """name: bad
ground: 1
links: {1: {}, 2: {}, 3: {}}
joints:
  O: {type: R, links: [1, 2], at: [0, 0]}
  C: {type: point, links: [2], at: [0.6, 0.8]}
"""


@pytest.mark.parametrize("line, words", [
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], radius: 0.5, "
     "profile: {centre: C, radius: 0}}", ["radius", "above 0"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], radius: 0.5, "
     "profile: {centre: C, radius: -2.5}}", ["radius", "above 0"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], radius: -0.5, "
     "profile: {centre: C, radius: 2.5}}", ["radius", "0 or more"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.9], radius: 0.5, "
     "profile: {centre: C, radius: 2.5}}", ["does not touch"]),
    ("  K: {type: cam, links: [3, 2], at: [0.6, 0.8], radius: 1, "
     "profile: {point: C, axis: [0, 0]}}", ["face axis"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 2.9], radius: 2, "
     "profile: {point: C, axis: [1, 0]}}", ["does not touch"]),
    ("  K: {type: cam, links: [3, 2], at: [0.6, 3.8], radius: 0.5, "
     "profile: {centre: C, radius: 2.5}}", ["not a point of link '3'"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], radius: 0.5, "
     "profile: {centre: C}}", ["neither a circle nor a flat face"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], radius: 0.5, "
     "profile: {centre: C, radius: 2.5}, axis: [1, 0]}", ["'axis'", "only P and slot"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], radius: big, "
     "profile: {centre: C, radius: 2.5}}", ["'radius'", "should be a number"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], profile: {}}", ["'profile'", "empty"]),
    ("  K: {type: cam, links: [2, 3], at: [0.6, 3.8], radius: 0.5, "
     "profile: {centre: Z, radius: 2.5}}", ["'Z' is not a point of link '2'"]),
    ("  K: {type: point, links: [2, 3], at: [1, 1]}", ["a point is a point of one link"]),
    ("  K: {type: R, links: [2, 3], at: [1, 1], radius: 2}", ["'radius'", "only cam joints"]),
])
def test_bad_cams_are_located_and_exit_2(tmp_path, line, words):
    text = CAM_BASE + line + "\n  G: {type: P, links: [1, 3], at: [0.6, 3.8], axis: [0, 1]}\n"
    _located_at_line_7(tmp_path, text, words)


def test_a_cam_is_written_back_as_it_was_read(tmp_path):
    for m in (icrgraph.load("cam-follower"), *CAMS[:8]):
        again = Mechanism.from_yaml(m.to_yaml())
        assert again.joints == m.joints


PLANETARY = """name: planetary
ground: 1
links: {1: {label: ring}, 2: {label: arm}, 3: {label: planet}}
joints:
  O: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  P: {type: R, links: [2, 3], at: [1.75, 0]}
  G: {type: KIND, links: [3, 1], at: [3, 0], centres: [P, O], radii: [1.25, -3]}
  Q: {type: point, links: [3], at: [1.75, 0.5]}
"""


@pytest.mark.parametrize("kind", ["gear", "rolling"])
def test_a_planet_turns_continuously_over_two_turns_of_its_arm(kind):
    """Ring fixed: no slip at the contact gives the planet's absolute turn
    θ_planet = θ_arm (1 - r_ring / r_planet), whatever the arm has turned (the angle of the
    line of centres, wrapped, once made the planet jump by a fraction of a turn each time the
    arm passed half a turn)."""
    from icrgraph.analysis._centrodes import drive_linkage

    m = icrgraph.Mechanism.from_yaml(PLANETARY.replace("KIND", kind))
    _, _, reached, states = drive_linkage(m, values=np.radians(np.linspace(0, 720, 241)))
    assert len(reached) == 241
    model = icrgraph.kinematics.PositionModel(m, driven=True)
    points = model.points(states)
    p, q = points[:, m.joint_index("P")], points[:, m.joint_index("Q")]
    planet = np.unwrap(np.arctan2(q[:, 1] - p[:, 1], q[:, 0] - p[:, 0])) - np.pi / 2
    arm = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
    assert arm[-1] == pytest.approx(4 * np.pi)
    np.testing.assert_allclose(planet, arm * (1 - 3 / 1.25), atol=1e-9)
