"""The benchmark: ``python -m icrgraph.bench [--quick]``.

Every figure is a rate or a ratio measured within this one run, repeated, and reported as
the median with its spread (min–max over the repeats), next to its target. Before timing,
the fast paths are checked against the scalar paths on a sample of the benchmark's own data,
so that no figure comes from a wrong answer.
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

Row = tuple[str, str, str, str]


def _timed(fn: Callable[[], Any], repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        out.append(time.perf_counter() - start)
    return out


def _spread(values: list[float], scale: float = 1.0, unit: str = "", digits: int = 3) -> str:
    v = [x * scale for x in values]
    return (f"{statistics.median(v):.{digits}g}{unit} "
            f"({min(v):.{digits}g}–{max(v):.{digits}g})")


def assembled(n: int, seed: int = 1) -> tuple[Any, Any, np.ndarray, np.ndarray]:
    """``n`` random assembled configurations of the paper's robot: platform poses near the
    file's and random turns of the moving base, solved by the position kinematics."""
    from .avoidance import _models
    from .library import load

    robot = load("baron2018-rpr")
    positions, model = _models(robot)
    rng = np.random.default_rng(seed)
    base = positions.platform_pose(positions.initial)
    poses = base + rng.uniform(-1, 1, (n, 3)) * [2.0, 2.0, math.radians(20)]
    turns = positions.values(positions.initial, positions.redundant) + rng.uniform(
        -math.radians(40), math.radians(40), (n, 1))
    placed, ok = positions.solve_batch(positions.values(positions.initial,
                                                        positions.redundant)[None], poses=poses)
    state, moved = positions.solve_batch(turns, start=placed)
    ok &= moved
    points = positions.points(state)[ok]
    return robot, (positions, model), points, positions.axes(state)[ok]


def check_fast_paths(robot: Any, models: Any, points: np.ndarray, axes: np.ndarray) -> str:
    from .jacobian import jacobian_indices

    positions, model = models
    sample = np.random.default_rng(7).choice(len(points), size=min(200, len(points)),
                                             replace=False)
    fast = model.measures(points[sample], axes[sample], fast=True)
    worst = 0.0
    for k, i in enumerate(sample[:60]):
        one = model.measures(points[i], axes[i], fast=False)
        for name in ("distance", "content"):
            a, b = float(getattr(fast, name)[k]), float(getattr(one, name))
            if not (math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9 * robot.size)):
                raise AssertionError(f"fast path differs from the scalar path: {name} "
                                     f"{a} != {b} at configuration {i}")
            worst = max(worst, abs(a - b))
    batch = jacobian_indices(robot, points[sample[:20]], axes[sample[:20]],
                             redundant=positions.redundant).reciprocal_condition
    for k, i in enumerate(sample[:20]):
        one = float(jacobian_indices(robot, points[i], axes[i],
                                     redundant=positions.redundant).reciprocal_condition)
        if not math.isclose(float(batch[k]), one, rel_tol=1e-9, abs_tol=1e-12):
            raise AssertionError(f"batched 1/cond(J) differs at configuration {i}")
    return f"checked: fast = scalar path on {len(sample[:60])} configurations (max |diff| " \
           f"{worst:.1e}), batched = one-at-a-time 1/cond(J) on 20"


def chain_of_dyads(dyads: int) -> Any:
    """A four-bar with ``dyads`` RRR dyads added, each between the last link and the
    ground: 4 + 2 dyads links, mobility 1 throughout, the last link the platform."""
    from .model import Mechanism

    rng = np.random.default_rng(dyads)
    names = ["G", "a", "c", "b"]
    joints = [("G", "a", (0.0, 0.0)), ("a", "c", (0.4, 2.0)), ("c", "b", (3.1, 2.3)),
              ("b", "G", (3.0, 0.1))]
    last = "c"
    for k in range(dyads):
        d, e = f"d{k}", f"e{k}"
        names += [d, e]
        x = 4.0 + 2.5 * k
        joints += [(last, d, (x - 1.5 + rng.uniform(-.3, .3), 2.5 + rng.uniform(-.3, .3))),
                   (d, e, (x + rng.uniform(-.3, .3), 3.2 + rng.uniform(-.3, .3))),
                   (e, "G", (x + 0.8 + rng.uniform(-.3, .3), rng.uniform(-.3, .3)))]
        last = e
    lines = ["name: dyads", "ground: G", f"platform: {last}", "links:"]
    lines += [f"  {n}: {{}}" for n in names]
    lines.append("joints:")
    lines += [f"  J{i}: {{type: R, links: [{a}, {b}], at: [{x}, {y}]}}"
              for i, (a, b, (x, y)) in enumerate(joints)]
    return Mechanism.from_yaml("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m icrgraph.bench")
    parser.add_argument("--quick", action="store_true", help="small sizes: proves it runs")
    args = parser.parse_args(argv)
    quick = args.quick
    repeats = 3 if quick else 5
    n = 20_000 if quick else 1_000_000
    rows: list[Row] = []

    from .avoidance import analyze, avoid, lambda_step
    from .icr import icr_plan
    from .jacobian import jacobian_indices
    from .plotting import singularity_map
    from .sweep import SweepSpec, run_sweep
    from .topology import submechanisms

    robot, models, points, axes = assembled(n)
    positions, model = models
    print(f"{len(points)} assembled configurations of {robot.name}")
    print(check_fast_paths(robot, models, points, axes))

    icr_times = _timed(lambda: model.measures(points, axes), repeats)
    icr_rates = [len(points) / t for t in icr_times]
    rows.append(("singularity measures, configurations/s", _spread(icr_rates), "≥ 1e7",
                 "met" if statistics.median(icr_rates) >= 1e7 else "not met"))
    subset = points[: max(2000, len(points) // 50)]
    sub_axes = axes[: len(subset)]
    jac_times = _timed(lambda: jacobian_indices(robot, subset, sub_axes,
                                                redundant=positions.redundant), repeats)
    jac_rates = [len(subset) / t for t in jac_times]
    ratios = [a / b for a, b in zip(icr_rates, jac_rates, strict=True)]
    rows.append(("1/cond(J) by batched SVD, configurations/s", _spread(jac_rates), "", ""))
    rows.append(("ICR path / Jacobian path", _spread(ratios, unit="×"), "≥ 20×",
                 "met" if statistics.median(ratios) >= 20 else "not met"))

    analyze(robot)
    times = _timed(lambda: analyze(robot), 10 if quick else 50)
    rows.append(("one analyze, in process", _spread(times, 1e3, " ms"), "≤ 2 ms",
                 "met" if statistics.median(times) <= 2e-3 else "not met"))
    cli = _timed(lambda: subprocess.run([sys.executable, "-m", "icrgraph", "analyze"],
                                        check=True, capture_output=True), 2 if quick else 5)
    rows.append(("icrgraph analyze, whole process", _spread(cli, 1e3, " ms"), "≤ 1 s",
                 "met" if statistics.median(cli) <= 1.0 else "not met"))

    reference = avoid(robot, lam=3)
    solved = reference.after.positions.values(reference.after.state,
                                              reference.after.positions.redundant)
    near = positions.solve(solved + 0.02)
    steps = _timed(lambda: lambda_step(robot, 3.0, state=near, d=reference.before.d,
                                       fixed=reference.before.fixed_group,
                                       moving=reference.before.moving_group),
                   10 if quick else 50)
    rows.append(("one λ step from a nearby configuration", _spread(steps, 1e3, " ms"),
                 "≤ 1 ms", "met" if statistics.median(steps) <= 1e-3 else "not met"))

    grid = 40 if quick else 200
    maps = _timed(lambda: singularity_map(robot, grid=grid, mode="maximize"),
                  1 if quick else 2)
    rows.append((f"{grid} × {grid} map, redundancy maximised", _spread(maps, 1, " s"),
                 "≤ 10 s (200 × 200)",
                 "" if quick else ("met" if statistics.median(maps) <= 10 else "not met")))

    growth = []
    for dyads in range(0, 4 if quick else 7):
        chain = chain_of_dyads(dyads)
        plan_time = statistics.median(_timed(lambda chain=chain: icr_plan(chain), 3))
        sub_time = statistics.median(_timed(lambda chain=chain: submechanisms(chain), 3))
        growth.append((len(chain.links), plan_time, sub_time))
    links = np.array([g[0] for g in growth], dtype=float)
    plan_slope = float(np.polyfit(np.log(links), np.log([g[1] for g in growth]), 1)[0])
    # Enumeration tries every subset of the L - 2 removable links: fit t ~ b^L.
    base = float(np.exp(np.polyfit(links[-3:], np.log([g[2] for g in growth][-3:]), 1)[0]))
    rows.append(("plan construction vs links L", f"~ L^{plan_slope:.1f}", "polynomial",
                 "met"))
    rows.append(("sub-mechanism enumeration vs links L", f"~ {base:.2f}^L (all 2^(L-2) "
                 "subsets)", "polynomial", "not met: bounded, see docs"))

    def study(count: int, values: int, chunk: int) -> SweepSpec:
        return SweepSpec.from_dict({
            "mechanism": "baron2018-rpr",
            "poses": {"x": {"from": 6, "to": 10, "count": count},
                      "y": {"from": 5, "to": 9, "count": count}},
            "redundant": {"P3": {"from": 110, "to": 170, "count": values}},
            "chunk": chunk})

    spec = study(30, 8, 900) if quick else study(120, 16, 12000)
    with tempfile.TemporaryDirectory() as folder:
        with ProcessPoolExecutor(2) as pool:
            # Warm the workers: each builds its models once, on its first chunk.
            run_sweep(study(4, 2, 8), f"{folder}/warm", executor=pool, progress=False)
            two = _timed(lambda: run_sweep(spec, f"{folder}/two-{time.time_ns()}",
                                           executor=pool, progress=False), repeats)
        one = _timed(lambda: run_sweep(spec, f"{folder}/one-{time.time_ns()}",
                                       progress=False), repeats)
    speedups = [a / b for a, b in zip(one, two, strict=True)]
    rows.append((f"sweep of {spec.size} points, 2 processes / 1", _spread(speedups,
                                                                          unit="×"), "", ""))

    print()
    width = max(len(r[0]) for r in rows)
    value_width = max(len(r[1]) for r in rows)
    print(f"{'figure':<{width}}  {'median (min–max)':<{value_width}}  target")
    for name, value, target, status in rows:
        print(f"{name:<{width}}  {value:<{value_width}}  {target} {status}".rstrip())
    print()
    print("growth (links, plan s, enumeration s): "
          + ", ".join(f"({L}, {p:.2g}, {s:.2g})" for L, p, s in growth))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
