"""Shared helpers for the tests: independent geometry written out by hand."""

from __future__ import annotations

import math
import os

os.environ.setdefault("MPLBACKEND", "Agg")   # figures render without a display

import numpy as np
import pytest

import icrgraph


def meet_of_lines(p1, p2, q1, q2):
    """Intersection of line p1-p2 with line q1-q2 by a 2x2 linear solve (no icrgraph code)."""
    p1, p2, q1, q2 = (np.asarray(v, dtype=float) for v in (p1, p2, q1, q2))
    matrix = np.column_stack([p2 - p1, q1 - q2])
    s, _ = np.linalg.solve(matrix, q1 - p1)
    return p1 + s * (p2 - p1)


def local_unit(h, points):
    """Homogeneous points ``(N, ..., 3)`` in a frame where the joints ``points``
    (``(N, J, 2)``) have size about 1, as unit 3-vectors (written here, not icrgraph's)."""
    points = np.asarray(points, dtype=float)
    h = np.asarray(h, dtype=float)
    shape = (len(points),) + (1,) * (h.ndim - 2)
    centre = points.mean(axis=1)
    scale = np.sqrt(((points - centre[:, None, :]) ** 2).sum(-1).mean(-1)).reshape(shape)
    cx, cy = centre[:, 0].reshape(shape), centre[:, 1].reshape(shape)
    out = np.stack([(h[..., 0] - cx * h[..., 2]) / scale,
                    (h[..., 1] - cy * h[..., 2]) / scale, h[..., 2]], axis=-1)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def local_distance(a, b, points):
    """Distance of homogeneous points ``a``, ``b`` (``(N, P, 3)``) in a frame where the joints
    have size about 1, comparing points at infinity by direction: the sine of the angle
    between the two as unit 3-vectors."""
    return np.linalg.norm(np.cross(local_unit(a, points), local_unit(b, points)), axis=-1)


PAPER_JOINTS = {"P1": (0, 2), "P2": (16, 2), "P3": (9, 1), "P4": (3.05, 5.36),
                "P5": (14.47, 1.70), "P6": (6, 6), "P7": (10, 6)}


def paper_s_q_r(joints=None):
    """S, Q and R of the paper's section 3 by line meets, at its section-4 joint coordinates
    or at ``joints`` (a name -> (x, y) mapping)."""
    p = {k: np.array(v, dtype=float) for k, v in (joints or PAPER_JOINTS).items()}
    s = meet_of_lines(p["P1"], p["P6"], p["P2"], p["P7"])
    q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
    r = meet_of_lines(p["P3"], q, p["P1"], p["P6"])
    return s, q, r


def four_bar(a, b, c, d, crank_deg, up=True):
    """A four-bar O2-A-B-O4 (crank a, coupler b, rocker c, ground d) at a crank angle."""
    th = math.radians(crank_deg)
    A = np.array([a * math.cos(th), a * math.sin(th)])
    O4 = np.array([d, 0.0])
    gap = float(np.linalg.norm(O4 - A))
    along = (b * b - c * c + gap * gap) / (2 * gap)
    h = math.sqrt(b * b - along * along)
    foot = A + along * (O4 - A) / gap
    normal = np.array([-(O4 - A)[1], (O4 - A)[0]]) / gap
    B = foot + (h if up else -h) * normal
    return icrgraph.Mechanism.from_yaml(f"""name: four-bar
ground: 1
links: {{1: {{}}, 2: {{}}, 3: {{}}, 4: {{}}}}
joints:
  O2: {{type: R, links: [1, 2], at: [0, 0], actuated: true}}
  A: {{type: R, links: [2, 3], at: [{float(A[0])!r}, {float(A[1])!r}]}}
  B: {{type: R, links: [3, 4], at: [{float(B[0])!r}, {float(B[1])!r}]}}
  O4: {{type: R, links: [1, 4], at: [{float(d)!r}, 0]}}
""")


#: Random cases of the slow tier's property tests: ICRGRAPH_FUZZ_EXAMPLES (see .ci/run) / 10.
PROPERTY_EXAMPLES = max(int(os.environ.get("ICRGRAPH_FUZZ_EXAMPLES", "150")) // 10, 10)


def random_four_bars(test):
    """Run ``test(dims, crank, up)`` on random four-bars (lengths 0.5 to 5, a crank angle in
    degrees, a branch), away from folding proportions and assembled at that angle."""
    from hypothesis import assume, given, settings
    from hypothesis import strategies as st

    @settings(max_examples=PROPERTY_EXAMPLES, deadline=None, derandomize=True, database=None)
    @given(st.tuples(*[st.floats(0.5, 5.0) for _ in range(4)]), st.floats(5.0, 355.0),
           st.booleans())
    def run(dims, crank, up):
        a, b, c, d = dims
        lengths = sorted(dims)
        assume(lengths[3] < lengths[0] + lengths[1] + lengths[2] - 0.05)   # a quadrilateral
        assume(min(abs(a + b - c - d), abs(a + c - b - d), abs(a + d - b - c)) > 0.05)
        assume(four_bar_assembles(dims, crank))
        test(dims, crank, up)

    run.__name__, run.__doc__ = test.__name__, test.__doc__
    return run


def four_bar_assembles(dims, crank_deg, margin=1e-2):
    """Whether the coupler and rocker reach from the crank's pin to the rocker's pivot."""
    a, b, c, d = dims
    th = math.radians(crank_deg)
    gap = math.hypot(d - a * math.cos(th), a * math.sin(th))
    return abs(b - c) + margin < gap < b + c - margin


def six(value):
    """A number as the command line prints it: six decimals, trailing zeros dropped."""
    return f"{value:.6f}".rstrip("0").rstrip(".")


@pytest.fixture(scope="session")
def robot():
    return icrgraph.load("baron2018-rpr")


#: A five-bar of mobility 2 (two actuated cranks), for the tests of linkages and robots.
FIVEBAR = """name: fivebar
ground: 1
links: {1: {}, 2: {}, 3: {}, 4: {}, 5: {}}
joints:
  A1: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  A2: {type: R, links: [1, 3], at: [4, 0], actuated: true}
  B1: {type: R, links: [2, 4], at: [0.5, 2]}
  B2: {type: R, links: [3, 5], at: [3.6, 2.1]}
  C: {type: R, links: [4, 5], at: [2.1, 3.9]}
"""
