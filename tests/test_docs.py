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


def test_the_planning_table_is_what_a_rerun_gives():
    """docs/planning.md's side-by-side table: the fixed, gradient and dp rows recomputed."""
    import icrgraph
    from icrgraph.analysis._paths import PlatformPath
    from icrgraph.analysis._planning import plan_path

    text = (DOCS / "planning.md").read_text(encoding="utf-8")
    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    path = PlatformPath.read(DOCS / "planning-path.yaml")
    for method in ("fixed", "gradient", "dp"):
        plan = plan_path(robot, path, method=method, clearance=0.1)
        value, where = plan.smallest
        rcond = float(min(plan.jacobian.reciprocal_condition))
        certified = "yes" if plan.certificate.certified else "no"
        margin = plan.smallest_margin()[0]
        row = (f"| {method} | {value:.6f} | {where} | {rcond:.6f} | {margin:.2f}° | "
               f"{plan.crossed} | {certified} | {'yes' if plan.meets else 'no'} |")
        assert row in text, row
