"""Names from a file reach HTML, LaTeX and CSV as text: never markup, code or a formula.

And files written together (a plan's YAML and CSV) are written both or neither.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import io
import json
import os
import re

import numpy as np
import pytest
import yaml

import icrgraph
from icrgraph.cli import main


def _renamed(name: str, old: str, new: str):
    """A bundled mechanism with joint ``old`` renamed ``new`` everywhere it is named."""
    data = yaml.safe_load(icrgraph.load(name).to_yaml())
    data["joints"] = {new if k == old else k: v for k, v in data["joints"].items()}
    for fields in data["joints"].values():
        for key in ("centres",):
            if key in fields:
                fields[key] = [new if c == old else c for c in fields[key]]
    if data.get("redundant"):
        data["redundant"] = [new if r == old else r for r in data["redundant"]]
    return yaml.safe_dump(data, sort_keys=False)


def test_a_name_with_markup_and_a_placeholder_leaves_the_viewer_whole():
    from icrgraph.plots import view

    name = "<!--<script>@DATA@</script>&amp;"
    m = dataclasses.replace(icrgraph.load("fourbar"), name=name)
    page = view(m, frames=3)
    html = page.html
    opened = '<script id="data" type="application/json">'
    assert html.count(opened) == 1
    body = html.split(opened, 1)[1].split("</script>", 1)[0]
    assert "<" not in body and ">" not in body and "&" not in body
    assert json.loads(body) == json.loads(json.dumps(page.data))   # the data, whole
    title = re.search("<title>(.*)</title>", html).group(1)
    assert "@DATA@" in title and "<" not in title   # the name as text, not filled in


def test_derive_latex_writes_names_as_text(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(_renamed("fourbar", "A", r"\input{secret}"))
    for argv in (["derive", str(path), "1,3", "--latex"],
                 ["derive", str(path), "1,3", "--latex", "--steps"]):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert main(argv) == 0
        text = out.getvalue()
        assert r"\input" not in text
        assert r"\textbackslash{}input\{secret\}" in text


def test_a_name_that_looks_like_a_formula_is_text_in_the_plans_csv(tmp_path):
    from icrgraph.analysis import PlatformPath, plan_path, write_plans

    path = tmp_path / "robot.yaml"
    path.write_text(_renamed("baron2018-rpr", "P1", "=HYPERLINK(1)"))
    robot = icrgraph.Robot.of(icrgraph.load(str(path)))
    poses = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    plan = plan_path(robot, poses, method="fixed")
    written = write_plans([plan], tmp_path / "plan.yaml")
    with open(written[1], newline="") as handle:
        header = next(csv.reader(handle))
    assert not any(cell[:1] in "=+-@" for cell in header)
    assert "'=HYPERLINK(1).x" in header


def test_files_written_together_are_both_or_neither(tmp_path, monkeypatch):
    from icrgraph._files import write_together

    first, second = tmp_path / "p.yaml", tmp_path / "p.csv"
    first.write_text("old yaml\n")
    real = os.replace
    calls = []

    def interrupted(a, b):
        calls.append(b)
        if len(calls) == 2:   # the second file's rename: a kill, as it lands
            raise KeyboardInterrupt
        return real(a, b)

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_together([(first, "new yaml\n"), (second, "new csv\n")])
    monkeypatch.setattr(os, "replace", real)
    assert first.read_text() == "old yaml\n" and not second.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.yaml"]   # no temporaries left
    write_together([(first, "new yaml\n"), (second, "new csv\n")])
    assert first.read_text() == "new yaml\n" and second.read_text() == "new csv\n"


def test_a_plans_yaml_written_line_by_line_reads_back_as_its_data(tmp_path):
    """The plan's YAML is streamed (a plan of 200,000 samples was gigabytes as PyYAML's
    nodes); read back by PyYAML it is the data, every float exact, names with any character."""
    from icrgraph.analysis import PlatformPath, plan_path, plans_to_dict, write_plans

    path = tmp_path / "robot.yaml"
    path.write_text(_renamed("baron2018-rpr", "P1", "P1:'odd'\"name\"#1\\"))
    robot = icrgraph.Robot.of(icrgraph.load(str(path)))
    poses = PlatformPath(robot.positions.platform_pose(robot.initial)
                         + np.linspace(0, 0.05, 4)[:, None] * [1, 1, 0])
    plans = [plan_path(robot, poses, method=m, grid=36) for m in ("fixed", "dp")]
    written = write_plans(plans, tmp_path / "plan.yaml")
    with open(written[0], encoding="utf-8") as handle:
        assert yaml.safe_load(handle) == plans_to_dict(plans)
