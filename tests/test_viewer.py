"""The interactive viewer: its frames against computations written here, the page's
self-containment, and the page itself in a real headless browser (Debian's chromium, driven
by playwright): the slider moved by key presses, the centres drawn read back from the page
and checked against the paper's line meets at the joints drawn in the same frame.

The browser test is skipped where chromium or playwright is missing, unless
ICRGRAPH_BROWSER=1 (as in CI, which installs them) makes it a failure.
"""

from __future__ import annotations

import json
import os
import re
import shutil

import numpy as np
import pytest
from conftest import meet_of_lines

import icrgraph
from icrgraph.cli import main
from icrgraph.plots._viewer import view, view_data


def _paper_centres(joints):
    """The paper robot's three distinct platform centres by line meets: S (legs 3 and 4),
    R (without leg 4) and T (without leg 3)."""
    p = {k: np.asarray(v, dtype=float) for k, v in joints.items()}
    s = meet_of_lines(p["P1"], p["P6"], p["P2"], p["P7"])
    q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
    r = meet_of_lines(p["P3"], q, p["P1"], p["P6"])
    t = meet_of_lines(p["P3"], q, p["P2"], p["P7"])
    return np.array([s, r, t])


def _same_points(a, b, tolerance):
    """Every point of ``a`` has one of ``b`` within ``tolerance`` (and the counts agree)."""
    a, b = np.asarray(a), np.asarray(b)
    assert len(a) == len(b)
    gaps = np.linalg.norm(a[:, None] - b[None], axis=-1)
    assert gaps.min(axis=1).max() < tolerance, gaps


def test_the_frames_follow_the_self_motion_with_the_papers_centres():
    m = icrgraph.load("baron2018-rpr")
    data = view_data(m, frames=31)
    assert data["kind"] == "self-motion" and data["parameter"] == "P3"
    assert 20 <= len(data["frames"]) <= 31
    names = data["joint_names"]
    platform = None
    for frame in data["frames"]:
        joints = dict(zip(names, frame["joints"], strict=True))
        _same_points(frame["centres"], _paper_centres(joints), 1e-8 * m.size)
        here = np.array([joints["P6"], joints["P7"]])
        if platform is not None:   # the platform held along the self-motion
            np.testing.assert_allclose(here, platform, atol=1e-9 * m.size)
        platform = here
        # d runs between two of the centres, and the curve's measure is finite there
        _same_points(frame["d"], [c for c in frame["centres"]
                                  if min(np.hypot(*np.subtract(c, e)) for e in frame["d"])
                                  < 1e-12 * m.size], 1e-12 * m.size)
        assert frame["measure"] is not None and frame["measure"] > 0
    values = [f["value"] for f in data["frames"]]
    assert all(np.diff(values) > 0)


def test_a_linkage_is_driven_by_its_input_with_its_output_on_the_curve():
    m = icrgraph.load("fourbar")
    data = view_data(m, frames=13)
    assert data["kind"] == "drive" and data["parameter"] == "O2"
    assert len(data["frames"]) == 13 and data["curve"].startswith("O4")
    names = data["joint_names"]
    for frame in data["frames"]:
        p = dict(zip(names, (np.array(v) for v in frame["joints"]), strict=True))
        # the link lengths hold, and ICR(1,3) is the meet of the crank and the rocker
        for a, b in (("O2", "A"), ("A", "B"), ("B", "O4")):
            assert np.hypot(*(p[b] - p[a])) == pytest.approx(
                np.hypot(*np.subtract(m.joint(b).at, m.joint(a).at)), rel=1e-9)
        pair = data["labels"].index("1,3")
        np.testing.assert_allclose(frame["centres"][pair],
                                   meet_of_lines(p["O2"], p["A"], p["O4"], p["B"]),
                                   atol=1e-8 * m.size)


def test_the_page_is_self_contained_and_its_data_strict_json():
    page = view(icrgraph.load("baron2018-rpr"), frames=11).html
    body = page.split("<body>", 1)[1]
    assert not re.search(r"\b(src|href)\s*=", body)
    assert "fetch(" not in page and "XMLHttpRequest" not in page and "<link" not in page
    # the only address is the SVG namespace, which is a name, not a fetch
    assert set(re.findall(r"https?://[^\"' ]+", page)) == {"http://www.w3.org/2000/svg"}
    raw = re.search(r'<script id="data" type="application/json">(.*?)</script>', page,
                    re.S).group(1)

    def refuse(token):
        raise AssertionError(f"{token} in the page's data")

    json.loads(raw.replace("<\\/", "</"), parse_constant=refuse)


def test_the_view_command_writes_the_page_and_refuses_what_it_cannot(tmp_path, capsys):
    out = tmp_path / "robot.html"
    assert main(["view", "baron2018-rpr", "-o", str(out), "--frames", "21"]) == 0
    assert out.read_text().startswith("<!DOCTYPE html>")
    assert main(["view", "baron2018-rpr", "-o", str(out)]) == 2        # exists
    assert "exists" in capsys.readouterr().err
    assert main(["view", "fourbar", "-o", str(tmp_path / "x.txt")]) == 2
    assert ".html" in capsys.readouterr().err
    assert main(["view", "3rrr", "-o", str(tmp_path / "y.html")]) == 2  # mobility 3
    assert "self-motion" in capsys.readouterr().err
    assert not (tmp_path / "y.html").exists()


def _browser():
    """playwright's sync API and the chromium to drive, or a skip (a failure in CI)."""
    required = os.environ.get("ICRGRAPH_BROWSER") == "1"
    executable = shutil.which("chromium") or shutil.which("chromium-browser")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if executable is None or sync_playwright is None:
        if required:
            pytest.fail("ICRGRAPH_BROWSER=1 but chromium or playwright is missing")
        pytest.skip("no chromium or playwright here (CI installs both)")
    return sync_playwright, executable


def test_the_viewer_in_a_headless_browser(tmp_path):
    from PIL import Image

    sync_playwright, executable = _browser()
    m = icrgraph.load("baron2018-rpr")
    page_file = tmp_path / "robot.html"
    shown = view(m, frames=41)
    shown.write(page_file)
    data = shown.data
    presses = 7
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run"])
        try:
            page = browser.new_page(viewport={"width": 700, "height": 720})
            errors = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            requests = []
            page.on("request", lambda r: requests.append(r.url))
            page.goto(page_file.as_uri())
            assert int(page.get_attribute("body", "data-frame")) == data["start"]
            page.focus("#frame")
            for _ in range(presses):   # the slider moved as a user would, by its keys
                page.keyboard.press("ArrowRight")
            k = int(page.get_attribute("body", "data-frame"))
            assert k == data["start"] + presses
            joints = page.eval_on_selector_all(
                "circle.joint", "cs => cs.map(c => [c.dataset.joint, +c.getAttribute('cx'),"
                " +c.getAttribute('cy')])")
            centres = page.eval_on_selector_all(
                "circle.centre", "cs => cs.filter(c => c.style.display !== 'none')"
                ".map(c => [+c.getAttribute('cx'), +c.getAttribute('cy')])")
            readout = page.text_content("#readout")
            page.screenshot(path=str(tmp_path / "shot.png"))
        finally:
            browser.close()
    assert not errors and all(u.startswith("file:") for u in requests), (errors, requests)
    drawn = {name: (x, y) for name, x, y in joints}
    # the centres drawn are the paper's line meets at the joints drawn in that frame, and
    # icrgraph's numbers for that frame
    _same_points(centres, _paper_centres(drawn), 1e-8 * m.size)
    _same_points(centres, data["frames"][k]["centres"], 1e-12 * m.size)
    assert f"{data['frames'][k]['value']:.3f}" in readout
    image = np.asarray(Image.open(tmp_path / "shot.png").convert("L"), dtype=float)
    assert image.std() > 5   # something is drawn
