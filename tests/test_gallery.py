"""Every gallery example runs (the documentation site runs them too, and keeps their
figures): each script in docs/examples, from its own folder, with figures drawn off-screen."""

from __future__ import annotations

import os
import runpy
from pathlib import Path

import matplotlib
import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "docs" / "examples").glob("plot_*.py"))


def test_the_gallery_covers_what_it_promises():
    names = " ".join(p.stem for p in EXAMPLES)
    for topic in ("paper", "mechanism", "map", "planning", "dask"):
        assert topic in names, topic


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_every_gallery_example_runs(script, monkeypatch, capsys):
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    monkeypatch.chdir(script.parent)
    monkeypatch.setitem(os.environ, "MPLBACKEND", "Agg")
    plt.close("all")
    runpy.run_path(str(script), run_name="__main__")
    assert plt.get_fignums(), "the example draws a figure"
    assert capsys.readouterr().out   # and says what it found
    plt.close("all")
