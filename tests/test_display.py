"""Notebook displays: each result shows itself as a compact HTML table of its own numbers."""

from __future__ import annotations

import html
import re

import numpy as np

import icrgraph
from icrgraph._report import html_table
from icrgraph.analysis._analysis import analyze
from icrgraph.analysis._avoidance import avoid
from icrgraph.icr._plan import icr_plan
from icrgraph.icr._solve import instant_centres
from icrgraph.structure._topology import topology


def _cells(text):
    return [html.unescape(c) for c in re.findall(r"<t[dh]>(.*?)</t[dh]>", text)]


def test_every_result_shows_a_table_of_its_numbers():
    m = icrgraph.load("baron2018-rpr")
    a = analyze(m)
    cells = _cells(a._repr_html_())
    assert "det J" in cells and "nan" not in " ".join(cells).lower()
    assert f"{float(a.jacobian.determinant):.6f}".rstrip("0") in " ".join(cells)
    centres = instant_centres(m, without=["4"])
    shown = _cells(centres._repr_html_())
    r = centres.xy("1", "7")
    assert f"({r[0]:.6f}, {r[1]:.6f})" in shown        # the paper's R, as printed
    plan = icr_plan(m, without=["4"])
    assert plan.explain("1", "7") in _cells(plan._repr_html_())
    t = _cells(topology(m)._repr_html_())
    assert "4 (at this configuration 4)" in t and "without 4" in t
    moved = avoid(m, lam=3)
    rows = _cells(moved._repr_html_())
    assert rows[:3] == ["", "before", "after"]
    batch = instant_centres(m, m.points[None].repeat(3, axis=0), without=["4"])
    assert "3" in _cells(batch._repr_html_())


def test_html_cells_are_escaped():
    assert "<script>" not in html_table("<script>", [("<b>", "&")])
    assert np.array_equal(_cells(html_table("t", [("<b>", "&")])), ["<b>", "&"])
