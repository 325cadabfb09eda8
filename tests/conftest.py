"""Shared helpers for the tests: independent geometry written out by hand."""

from __future__ import annotations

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


def local_distance(a, b, points):
    """Distance of homogeneous points ``a``, ``b`` (``(N, P, 3)``) in a frame where the joints
    ``points`` (``(N, J, 2)``) have size about 1, comparing points at infinity by direction:
    the sine of the angle between the two as unit 3-vectors."""
    points = np.asarray(points, dtype=float)
    centre = points.mean(axis=1)[:, None, :]
    scale = np.sqrt(((points - centre) ** 2).sum(-1).mean(-1))[:, None]

    def local(h):
        h = np.asarray(h, dtype=float)
        out = np.stack([(h[..., 0] - centre[..., 0] * h[..., 2]) / scale,
                        (h[..., 1] - centre[..., 1] * h[..., 2]) / scale, h[..., 2]], axis=-1)
        return out / np.linalg.norm(out, axis=-1, keepdims=True)

    return np.linalg.norm(np.cross(local(a), local(b)), axis=-1)


@pytest.fixture(scope="session")
def robot():
    return icrgraph.load("baron2018-rpr")
