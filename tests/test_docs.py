"""The documentation says what the code does: tables generated from the code are current."""

from __future__ import annotations

from pathlib import Path

from icrgraph.measures import REGISTRY, markdown_table

DOCS = Path(__file__).resolve().parent.parent / "docs"


def test_the_measures_table_is_the_registry():
    text = (DOCS / "singularity.md").read_text(encoding="utf-8")
    assert markdown_table() in text
    for name in REGISTRY:
        assert f"`{name}`" in text
