"""The benchmark: ``python -m icrgraph.bench [--quick]``.

Every figure is a rate or a ratio measured within this one run, repeated, and reported as
the median with its spread (min–max over the repeats), next to its target. Before timing,
the fast paths are checked against the scalar paths on a sample of the benchmark's own data,
so that no figure comes from a wrong answer.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import partial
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


def _rates(fn: Callable[[], Any], count: int, repeats: int) -> list[float]:
    """Return configurations a second of ``fn`` on ``count`` configurations, once a repeat."""
    return [count / t for t in _timed(fn, repeats)]


def _spread(values: list[float], scale: float = 1.0, unit: str = "", digits: int = 3) -> str:
    v = [x * scale for x in values]
    return (f"{statistics.median(v):.{digits}g}{unit} "
            f"({min(v):.{digits}g}–{max(v):.{digits}g})")


def assembled(n: int, seed: int = 1) -> tuple[Any, np.ndarray, np.ndarray]:
    """Place ``n`` random assembled configurations of the paper's robot.

    Platform poses near the file's and random turns of the moving base, placed by the robot's
    pipeline.
    """
    from icrgraph.model._library import load
    from icrgraph.robot._robot import Robot

    robot = Robot.of(load("baron2018-rpr"))
    rng = np.random.default_rng(seed)
    base = robot.positions.platform_pose(robot.initial)
    poses = base + rng.uniform(-1, 1, (n, 3)) * [2.0, 2.0, math.radians(20)]
    turns = robot.positions.values(robot.initial, robot.redundant) + rng.uniform(
        -math.radians(40), math.radians(40), (n, 1))
    states, codes = robot.place(poses, turns)
    ok = codes == 0
    return robot, robot.positions.points(states)[ok], robot.positions.axes(states)[ok]


def _general(robot: Any, points: np.ndarray, axes: np.ndarray) -> Any:
    """Compute the measures by the general path alone (plans with every alternative).

    For checks.
    """
    from icrgraph.geometry import canonical
    from icrgraph.measures import REGISTRY

    local = robot.frame.to_local_homogeneous(canonical(robot.singularity.distinct(points, axes)))
    local = local / np.linalg.norm(local, axis=-1, keepdims=True)
    return {name: m(local, robot.scale) for name, m in REGISTRY.items()}


def check_fast_paths(robot: Any, points: np.ndarray, axes: np.ndarray) -> str:
    """Check the compiled path against the general path, and batched J against single.

    The batched Jacobian is checked against one configuration at a time, on a sample; raise if they
    differ.
    """
    from icrgraph.kinematics._jacobian import jacobian_indices

    sample = np.random.default_rng(7).choice(len(points), size=min(200, len(points)),
                                             replace=False)
    fast = robot.measure(points[sample], axes[sample], backend="numba").values
    reference = robot.measure(points[sample], axes[sample], backend="numpy").values
    for name, values in reference.items():
        if not np.array_equal(fast[name], values, equal_nan=True):
            raise AssertionError(f"the numba kernel differs from the numpy path on {name}")
    slow = _general(robot, points[sample], axes[sample])
    worst = 0.0
    for name, values in slow.items():
        if not np.allclose(fast[name], values, rtol=1e-9, atol=1e-9 * robot.mechanism.size):
            raise AssertionError(f"the compiled path differs from the general path on {name}")
        worst = max(worst, float(np.max(np.abs(fast[name] - values))))
    batch = np.atleast_1d(jacobian_indices(robot.mechanism, points[sample[:20]],
                                           axes[sample[:20]],
                                           redundant=robot.redundant).reciprocal_condition)
    for k, i in enumerate(sample[:20]):
        one = float(jacobian_indices(robot.mechanism, points[i], axes[i],
                                     redundant=robot.redundant).reciprocal_condition)
        if not math.isclose(float(batch[k]), one, rel_tol=1e-9, abs_tol=1e-12):
            raise AssertionError(f"batched 1/cond(J) differs at configuration {i}")
    single = check_single_configuration(robot)
    return (f"checked: numba = numpy path exactly, compiled = general path on {len(sample)} "
            f"configurations (max |diff| {worst:.1e}), batched = one-at-a-time 1/cond(J) "
            f"on 20; {single}")


def check_single_configuration(robot: Any) -> str:
    """Check the compiled single-configuration paths against the numpy ones.

    Analyze with its velocity check, the direct Jacobian, the centres' speeds and the λ step; raise
    if they differ.
    """
    import os

    from icrgraph.analysis._analysis import analyze
    from icrgraph.analysis._avoidance import avoid, lambda_step
    from icrgraph.backend._launch import ALL

    def calls() -> int:
        return sum(k.calls for k in ALL)

    def both(run: Callable[[], Any]) -> tuple[Any, Any]:
        ran = calls()
        fast = run()
        if calls() == ran:
            raise AssertionError("the compiled path did not run")
        before = os.environ.get("ICRGRAPH_BACKEND")
        os.environ["ICRGRAPH_BACKEND"] = "numpy"
        ran = calls()
        try:
            slow = run()
        finally:
            if before is None:
                del os.environ["ICRGRAPH_BACKEND"]
            else:
                os.environ["ICRGRAPH_BACKEND"] = before
        if calls() != ran:
            raise AssertionError("a compiled kernel ran on the numpy path")
        return fast, slow

    fast, slow = both(lambda: analyze(robot))
    size = robot.mechanism.size
    pairs = [("d", fast.d, slow.d), ("speeds", fast.speeds, slow.speeds),
             ("det J", fast.jacobian.determinant, slow.jacobian.determinant)]
    for name, a, b in pairs:
        if not np.allclose(a, b, rtol=1e-8, atol=1e-9 * size):
            raise AssertionError(f"the compiled analyze differs from the numpy one on {name}")
    positions = robot.positions
    target = avoid(robot, lam=3).after.state   # near the λ = 3 reconfiguration, as timed
    start = positions.solve(positions.values(target, robot.redundant) + 0.02, start=target)
    groups, subs = robot.singularity.groups, robot.singularity.submechanisms
    fixed = subs[groups[fast.fixed_group][0]].removed
    move = subs[groups[fast.moving_group][0]].removed
    a, b = both(lambda: lambda_step(robot, 3.0, state=start, d=fast.d, fixed=fixed, move=move))
    if not np.allclose(positions.points(a), positions.points(b), rtol=0, atol=1e-8 * size):
        raise AssertionError("the compiled λ step differs from the numpy one")
    return "compiled analyze and λ step = numpy ones"


def check_baselines(robot: Any, points: np.ndarray, axes: np.ndarray) -> str:
    """Check the hand-written baselines against icrgraph on a sample.

    So that the ratios compare equal outputs; raise if they differ.
    """
    from icrgraph.kinematics._jacobian import jacobian_indices

    m = robot.mechanism
    index = {j.name: m.joint_index(j.name) for j in m.joints}
    sample = slice(0, min(2000, len(points)))
    hand = handwritten_measures(points[sample], robot.frame.centre[0], robot.scale, index)
    ours = robot.measure(points[sample], axes[sample]).values
    worst = 0.0
    for name, values in ours.items():
        gap = float(np.max(np.abs(hand[name] - values) / np.abs(values)))
        if not gap <= 1e-8:
            raise AssertionError(f"the hand-written {name} differs from icrgraph's by {gap:.1e}")
        worst = max(worst, gap)
    jac = handwritten_jacobian(points[sample], index)
    values = np.linalg.svd(jac, compute_uv=False)
    general = jacobian_indices(m, points[sample], axes[sample], redundant=robot.redundant)
    gap = float(np.max(np.abs(values[:, -1] / values[:, 0] - general.reciprocal_condition)
                       / general.reciprocal_condition))
    if not gap <= 1e-8:
        raise AssertionError(f"the hand-written Jacobian's 1/cond differs by {gap:.1e}")
    return (f"checked: hand-written measures = icrgraph's (relative {worst:.0e}), hand-written "
            f"J's 1/cond = icrgraph's (relative {gap:.0e}), on {len(hand['distance'])}")


def handwritten_measures(points: np.ndarray, centre: np.ndarray, scale: float,
                         index: dict[str, int]) -> dict[str, np.ndarray]:
    """Compute the measures by the fair baseline, written by hand for the paper's robot.

    The robot's three distinct centres (its equations 2-4 as line meets: S, R, and R' of the
    sub-mechanism without leg 3) and the five measures, in structure-of-arrays numpy, the fastest
    way a user would write them for this one robot. Finite centres assumed, no error estimates.
    """
    x = (points[..., 0] - centre[0]) / scale
    y = (points[..., 1] - centre[1]) / scale
    p = {name: (x[:, i], y[:, i]) for name, i in index.items()}

    def line(a: tuple, b: tuple) -> tuple:
        (xa, ya), (xb, yb) = a, b
        return ya - yb, xb - xa, xa * yb - xb * ya

    def cross(a: tuple, b: tuple) -> tuple:
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])

    l16, l27 = line(p["P1"], p["P6"]), line(p["P2"], p["P7"])
    q = cross(line(p["P4"], p["P6"]), line(p["P5"], p["P7"]))
    l3q = cross((p["P3"][0], p["P3"][1], 1.0), q)
    centres = [cross(l16, l27), cross(l16, l3q), cross(l27, l3q)]
    xy = [(c[0] / c[2], c[1] / c[2]) for c in centres]
    pairs = ((0, 1), (0, 2), (1, 2))
    gaps = [np.hypot(xy[i][0] - xy[j][0], xy[i][1] - xy[j][1]) for i, j in pairs]
    units = []
    for c in centres:
        n = np.sqrt(c[0] ** 2 + c[1] ** 2 + c[2] ** 2)
        units.append((c[0] / n, c[1] / n, c[2] / n))
    sines = []
    for i, j in pairs:
        v = cross(units[i], units[j])
        sines.append(np.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2))
    area = 0.5 * np.abs((xy[1][0] - xy[0][0]) * (xy[2][1] - xy[0][1])
                        - (xy[1][1] - xy[0][1]) * (xy[2][0] - xy[0][0]))
    return {"distance": np.minimum(np.minimum(gaps[0], gaps[1]), gaps[2]) * scale,
            "spread": np.maximum(np.maximum(gaps[0], gaps[1]), gaps[2]) * scale,
            "content": area * scale * scale,
            "projective": np.minimum(np.minimum(sines[0], sines[1]), sines[2]),
            "projective_spread": np.maximum(np.maximum(sines[0], sines[1]), sines[2])}


def handwritten_jacobian(points: np.ndarray, index: dict[str, int]) -> np.ndarray:
    """Compute the Jacobian by the fair baseline, written directly for the paper's robot.

    J (q̇ = J ẋ, ``(N, 4, 4)``), each leg's rate from the platform twist at the centroid of P6 and
    P7 and the moving base's turn about P3 (outputs vx, vy, ω, θ̇3; rows legs 3, 4, 5, 6).
    """
    P = {name: points[:, i] for name, i in index.items()}
    c = 0.5 * (P["P6"] + P["P7"])

    def row(a: np.ndarray, b: np.ndarray, at: np.ndarray, base: bool = False) -> np.ndarray:
        u = b - a
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
        r = at - c
        turn = u[:, 0] * -r[:, 1] + u[:, 1] * r[:, 0]
        if not base:
            moving = np.zeros(len(u))
        else:
            s = a - P["P3"]
            moving = -(u[:, 0] * -s[:, 1] + u[:, 1] * s[:, 0])
        return np.stack([u[:, 0], u[:, 1], turn, moving], axis=-1)

    return np.stack([row(P["P1"], P["P6"], P["P6"]), row(P["P2"], P["P7"], P["P7"]),
                     row(P["P4"], P["P6"], P["P6"], True), row(P["P5"], P["P7"], P["P7"], True)],
                    axis=1)


def k_rpr(k: int, seed: int = 0) -> Any:
    """Build a k-RPR planar parallel robot.

    k actuated legs from a base circle to a platform, generic (no two legs parallel or three
    concurrent). For k > 3 it is actuation-redundant; its C(k, 2) sub-mechanisms keep two legs each
    and have C(k, 2) distinct centres.
    """
    from icrgraph.model._mechanism import Mechanism

    rng = np.random.default_rng(seed + k)
    turn = np.sort(rng.uniform(0, 2 * math.pi, k))
    base = np.column_stack([10 * np.cos(turn), 10 * np.sin(turn)])
    tips = np.column_stack([3 * np.cos(turn + 0.4), 3 * np.sin(turn + 0.4)]) + np.array([0.5, 0.3])
    lines = [f"name: {k}rpr", f"title: {k}-RPR planar parallel robot", "ground: base",
             "platform: top", "links:", "  base: {}", "  top: {}"]
    lines += [f"  L{i}: {{actuated: length}}" for i in range(k)]
    lines.append("joints:")
    for i in range(k):
        lines.append(f"  A{i}: {{type: R, links: [base, L{i}], at: [{float(base[i, 0])!r}, "
                     f"{float(base[i, 1])!r}]}}")
        lines.append(f"  B{i}: {{type: R, links: [L{i}, top], at: [{float(tips[i, 0])!r}, "
                     f"{float(tips[i, 1])!r}]}}")
    return Mechanism.from_yaml("\n".join(lines) + "\n")


def chain_of_dyads(dyads: int) -> Any:
    """Build a four-bar with ``dyads`` RRR dyads added, each between the last link and the ground.

    4 + 2 dyads links, mobility 1 throughout, the last link the platform.
    """
    from icrgraph.model._mechanism import Mechanism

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


def _child_cpu(command: list[str], env: dict[str, str]) -> float:
    """Run ``command``; return the CPU seconds (user and system) it and its children took."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(command, check=True, capture_output=True, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def cold_start(quick: bool) -> list[Row]:
    """Measure what a user meets first: the shared kernels' compile, then a robot never seen.

    The compile, once per machine, in an empty kernel cache (``icrgraph cache --warm``, as a
    process; not in ``--quick``); then, with the kernels cached, a robot no process has seen (the
    paper's with its first joint moved by a thousandth of its size) planned along a 1000-sample
    path, and mapped on a 200 × 200 grid with its redundancy maximised, each as a process, in CPU
    seconds (both threads counted).
    """
    from icrgraph.analysis._paths import PlatformPath
    from icrgraph.model._library import load

    def met(value: float, target: float) -> str:
        return "met" if value <= target else "not met"

    rows: list[Row] = []
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    icrgraph = [sys.executable, "-m", "icrgraph"]
    with tempfile.TemporaryDirectory() as folder:
        if not quick:
            fresh = dict(env, ICRGRAPH_CACHE_DIR=f"{folder}/kernels")
            compile_cpu = _child_cpu([*icrgraph, "cache", "--warm"], fresh)
            rows.append(("compile of every shared kernel, empty cache (icrgraph cache --warm, "
                         "once per machine), CPU", f"{compile_cpu:.1f} s", "≤ 30 s",
                         met(compile_cpu, 30)))
        subprocess.run([*icrgraph, "cache", "--warm"], check=True, capture_output=True, env=env)
        paper = load("baron2018-rpr")
        text = paper.to_yaml()
        moved = text.replace("name: baron2018-rpr", "name: baron2018-rpr-moved", 1)
        mechanism = f"{folder}/moved.yaml"
        with open(mechanism, "w", encoding="utf-8") as out:
            out.write(_moved_pivot(moved, paper.size))
        samples = 100 if quick else 1000
        PlatformPath.from_waypoints([[8.0, 6.0, 0.0], [4.6, 4.6, 0.0], [8.6, 8.6, 35.0]],
                                    samples=samples).to_yaml(f"{folder}/path.yaml")
        plan_cpu = statistics.median(_child_cpu(
            [*icrgraph, "plan", mechanism, f"{folder}/path.yaml", "--clearance", "0.1", "-o",
             f"{folder}/plan-{k}.yaml"], env) for k in range(1 if quick else 3))
        rows.append((f"a robot never seen, first {samples}-sample plan (dp), as a process, CPU",
                     f"{plan_cpu:.2f} s", "≤ 5 s (1000 samples)",
                     met(plan_cpu, 5) if not quick else ""))
        grid = 40 if quick else 200
        map_cpu = statistics.median(_child_cpu(
            [*icrgraph, "map", mechanism, "--grid", str(grid), "--maximize", "-o",
             f"{folder}/map-{k}.png"], env) for k in range(1 if quick else 3))
        rows.append((f"a robot never seen, icrgraph map --grid {grid} --maximize, as a process, "
                     "CPU", f"{map_cpu:.2f} s", "≤ 2.5 s (200 × 200)",
                     met(map_cpu, 2.5) if not quick else ""))
    return rows


def _moved_pivot(text: str, size: float) -> str:
    """Return a mechanism file with its first joint's x moved by a thousandth of ``size``."""
    import yaml

    data = yaml.safe_load(text)
    name = next(iter(data["joints"]))
    at = data["joints"][name]["at"]
    data["joints"][name]["at"] = [float(at[0]) + 1e-3 * size, float(at[1])]
    return yaml.safe_dump(data, sort_keys=False)


@dataclass(frozen=True)
class _Bench:
    """What every section of the benchmark measures on: the robot and its batch."""

    quick: bool
    repeats: int
    robot: Any
    points: np.ndarray
    axes: np.ndarray


def _met(value: float, target: float, below: bool = False, shown: bool = True) -> str:
    if not shown:
        return ""
    return "met" if (value <= target if below else value >= target) else "not met"


def _throughput(b: _Bench) -> list[Row]:
    """Measure the throughput of the measures against the baselines, and of the Jacobian."""
    from icrgraph.kinematics._jacobian import jacobian_indices

    repeats, robot, points, axes = b.repeats, b.robot, b.points, b.axes
    mechanism = robot.mechanism
    rows: list[Row] = []
    icr_rates = _rates(lambda: robot.measure(points, axes, backend="numba"), len(points),
                       repeats)
    rows.append(("singularity measures (compiled), configurations/s", _spread(icr_rates),
                 "≥ 2.5e7", _met(statistics.median(icr_rates), 2.5e7)))
    index = {j.name: mechanism.joint_index(j.name) for j in mechanism.joints}
    centre = robot.frame.centre[0]
    hand_rates = _rates(lambda: handwritten_measures(points, centre, robot.scale, index),
                        len(points), repeats)
    rows.append(("hand-written numpy measures (this robot only), configurations/s",
                 _spread(hand_rates), "", ""))
    ratios = [a / b for a, b in zip(icr_rates, hand_rates, strict=True)]
    rows.append(("compiled / hand-written numpy", _spread(ratios, unit="×"), "≥ 3×",
                 _met(statistics.median(ratios), 3)))
    numpy_part = points[: max(20000, len(points) // 10)]
    numpy_rates = _rates(lambda: robot.measure(numpy_part, axes[: len(numpy_part)],
                                               backend="numpy"), len(numpy_part), repeats)
    rows.append(("singularity measures (numpy path), configurations/s", _spread(numpy_rates),
                 "", ""))

    def direct() -> np.ndarray:
        values = np.linalg.svd(handwritten_jacobian(points, index), compute_uv=False)
        return values[:, -1] / values[:, 0]

    direct_rates = _rates(direct, len(points), repeats)
    rows.append(("1/cond(J), J written directly + batched 4×4 SVD, configurations/s",
                 _spread(direct_rates), "", ""))
    ratios = [a / b for a, b in zip(icr_rates, direct_rates, strict=True)]
    rows.append(("ICR path / direct Jacobian path", _spread(ratios, unit="×"), "≥ 20×",
                 _met(statistics.median(ratios), 20)))
    subset = points[: max(2000, len(points) // 50)]
    sub_axes = axes[: len(subset)]
    jac_rates = _rates(lambda: jacobian_indices(mechanism, subset, sub_axes,
                                                redundant=robot.redundant), len(subset),
                       repeats)
    rows.append(("1/cond(J) by icrgraph's Jacobian (direct solve), configurations/s",
                 _spread(jac_rates), "", ""))
    return rows


def _memory_and_growth(b: _Bench) -> list[Row]:
    """Measure the memory of a batch, and the cost per configuration as the centres grow."""
    from icrgraph.robot._robot import Robot

    quick, repeats, robot, points, axes = b.quick, b.repeats, b.robot, b.points, b.axes
    rows: list[Row] = []

    # Peak memory of the batch: inputs plus what the call holds at most (numpy arrays are
    # traced; the compiled kernels' scratch is a few kB a thread).
    import tracemalloc

    tracemalloc.start()
    robot.measure(points, axes, backend="numba")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    per = (peak + points.nbytes + axes.nbytes) / len(points)
    rows.append((f"memory of a batch, inputs included, at N = {len(points)}",
                 f"{per * len(points) / 1e6:.0f} MB ({per:.0f} bytes a configuration)",
                 "≤ 400 MB at 1e6", _met(per * 1e6, 400e6, below=True)))

    # The cost per configuration as the number of distinct centres G grows: k-RPR robots,
    # G = C(k, 2). No cliff: from 3 to 6 centres the cost grows like the pairs compared.
    costs = {}
    for k in (3, 4, 5, 10):
        krpr = Robot(k_rpr(k))
        size = 4000 if quick else 40000
        rng = np.random.default_rng(k)
        batch = krpr.mechanism.points + rng.normal(scale=0.02 * krpr.mechanism.size,
                                                   size=(size, *krpr.mechanism.points.shape))
        krpr.measure(batch[:10], backend="numba")
        each = [t / size for t in _timed(partial(krpr.measure, batch, backend="numba"),
                                         repeats)]
        costs[krpr.groups] = statistics.median(each)
        rows.append((f"measures of a {k}-RPR, G = {krpr.groups} centres, per configuration",
                     _spread(each, 1e6, " µs"), "", ""))
    cliff = costs[6] / costs[3]
    rows.append(("cost at G = 6 / cost at G = 3", f"{cliff:.2f}×",
                 "≤ 5× (15 pairs / 3: no cliff)", _met(cliff, 5, below=True)))
    return rows


def _latencies(b: _Bench) -> list[Row]:
    """Time one analysis, one λ step, one solve, and the start-up of the commands."""
    from icrgraph.analysis._analysis import analyze
    from icrgraph.analysis._avoidance import avoid, lambda_step

    quick, robot = b.quick, b.robot
    rows: list[Row] = []

    analyze(robot)
    times = _timed(lambda: analyze(robot), 10 if quick else 50)
    rows.append(("one analyze, in process", _spread(times, 1e3, " ms"), "≤ 0.3 ms",
                 _met(statistics.median(times), 0.3e-3, below=True)))
    reference = avoid(robot, lam=3)
    solved = robot.positions.values(reference.after.state, robot.redundant)
    near = robot.positions.solve(solved + 0.02)
    groups, subs = robot.singularity.groups, robot.singularity.submechanisms
    fixed = subs[groups[reference.before.fixed_group][0]].removed
    move = subs[groups[reference.before.moving_group][0]].removed
    steps = _timed(lambda: lambda_step(robot, 3.0, state=near, d=reference.before.d,
                                       fixed=fixed, move=move), 10 if quick else 50)
    rows.append(("one λ step from a nearby configuration", _spread(steps, 1e3, " ms"),
                 "≤ 0.2 ms", _met(statistics.median(steps), 0.2e-3, below=True)))
    pose = robot.positions.platform_pose(robot.initial) + np.array([0.05, -0.05, 0.01])
    values = robot.positions.values(robot.initial, robot.redundant)
    solves = _timed(lambda: robot.positions.solve(values, pose=pose, start=robot.initial),
                    10 if quick else 50)
    rows.append(("one inverse-kinematics solve (pose 1% of the size away)",
                 _spread(solves, 1e6, " µs"), "≤ 50 µs",
                 _met(statistics.median(solves), 50e-6, below=True)))

    # Start-up as a user has it: the modules' bytecode cached (an install compiles it; a
    # PYTHONDONTWRITEBYTECODE in the environment would make every run compile the sources),
    # after one untimed run of each command.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    base = statistics.median(_timed(lambda: subprocess.run([sys.executable, "-c", "pass"],
                                                           check=True, env=env),
                                    3 if quick else 5))
    for command, target in ((["--help"], 0.1), (["info"], 0.35), (["icr"], 0.35),
                            (["analyze"], 0.35)):
        subprocess.run([sys.executable, "-m", "icrgraph", *command], check=True,
                       capture_output=True, env=env)
        started = _timed(partial(subprocess.run, [sys.executable, "-m", "icrgraph", *command],
                                 check=True, capture_output=True, env=env), 3 if quick else 5)
        over = [t - base for t in started]
        rows.append((f"icrgraph {command[0]}, start-up over python -c pass",
                     _spread(over, 1e3, " ms"), f"≤ {target * 1e3:.0f} ms",
                     _met(statistics.median(over), target, below=True)))
    return rows


def _scaling(b: _Bench) -> tuple[list[Row], list[Any]]:
    """Time a map and a large robot, and how plans and enumeration scale."""
    from icrgraph.analysis._maps import singularity_map
    from icrgraph.icr._plan import icr_plan
    from icrgraph.robot._robot import Robot
    from icrgraph.structure._topology import submechanisms

    quick, robot = b.quick, b.robot
    rows: list[Row] = []

    grid = 40 if quick else 200
    maps = _timed(lambda: singularity_map(robot, grid=grid, mode="maximize"),
                  1 if quick else 2)
    rows.append((f"{grid} × {grid} map, redundancy maximised", _spread(maps, 1, " s"),
                 "≤ 2 s (200 × 200)", _met(statistics.median(maps), 2, True, not quick)))

    k = 10 if quick else 20
    build = _timed(lambda: Robot(k_rpr(k)).singularity, 1)
    rows.append((f"{k}-RPR ({k * (k - 1) // 2} sub-mechanisms): topology and singularity "
                 "model", _spread(build, 1, " s"), "≤ 1 s (k = 20)",
                 _met(statistics.median(build), 1, True, not quick)))

    growth = []
    for dyads in ((0, 2, 4, 6, 10) if quick else (0, 2, 4, 6, 10, 18, 28, 38)):
        chain = chain_of_dyads(dyads)
        plan_time = statistics.median(_timed(partial(icr_plan, chain), 3))
        sub_time = statistics.median(_timed(partial(submechanisms, chain), 3))
        growth.append((len(chain.links), plan_time, sub_time, len(submechanisms(chain))))
    links = np.array([g[0] for g in growth], dtype=float)
    plan_slope = float(np.polyfit(np.log(links), np.log([g[1] for g in growth]), 1)[0])
    counted = [g for g in growth if g[3]]
    # per sub-mechanism found: fit t / found ~ L^p over the chains that have some
    per_found_slope = float(np.polyfit(np.log([g[0] for g in counted]),
                                       np.log([g[2] / g[3] for g in counted]), 1)[0])
    largest = growth[-1]
    rows.append((f"plan construction, chain of {largest[0]} links", _spread([largest[1]], 1,
                                                                          " s"),
                 "≤ 0.2 s (80 links)", _met(largest[1], 0.2, True, largest[0] >= 80)))
    rows.append(("plan construction vs links L", f"~ L^{plan_slope:.1f}", "near L^2",
                 _met(plan_slope, 2.5, below=True)))
    rows.append((f"sub-mechanism enumeration, chains of dyads (8 to {largest[0]} links), "
                 "time per one found", f"~ L^{per_found_slope:.1f}",
                 "polynomial per sub-mechanism", _met(per_found_slope, 3, below=True)))
    legs, leg_times = [], []
    for k in (4, 8, 12, 16, 20, 30):
        m = k_rpr(k)
        leg_times.append(statistics.median(_timed(partial(submechanisms, m), 3))
                         / len(submechanisms(m)))
        legs.append(len(m.links))
    leg_slope = float(np.polyfit(np.log(legs), np.log(leg_times), 1)[0])
    rows.append(("sub-mechanism enumeration, k-RPR (k = 4 to 30), time per one found",
                 f"~ L^{leg_slope:.1f}", "polynomial per sub-mechanism",
                 _met(leg_slope, 3, below=True)))
    return rows, growth


def _planning(b: _Bench) -> list[Row]:
    """Time the planners: a DP plan, the gradient controller, point to point."""
    quick, repeats, robot = b.quick, b.repeats, b.robot
    rows: list[Row] = []
    # Planning (issue 11's targets): the paper's robot along the docs' path shape.
    from icrgraph.analysis._between import plan_between
    from icrgraph.analysis._paths import PlatformPath
    from icrgraph.analysis._planning import plan_path

    samples, values = (100, 90) if quick else (1000, 360)
    route = PlatformPath.from_waypoints([[8.0, 6.0, 0.0], [4.6, 4.6, 0.0], [8.6, 8.6, 35.0]],
                                        samples=samples)
    dp = _timed(lambda: plan_path(robot, route, method="dp", grid=values), 1 if quick else 3)
    configurations = samples * values
    rows.append((f"DP plan, {samples} samples × {values} redundancy values",
                 _spread(dp, 1, " s") + f" ({configurations / statistics.median(dp):.3g} "
                 "configurations/s)", "≤ 2 s (1000 × 360)",
                 _met(statistics.median(dp), 2, True, not quick)))
    # the scale of published planners for redundant parallel robots (Schappler et al. plan a
    # 31,647-sample trajectory): a pick-and-place loop with a 35-degree turn, 100 times round,
    # dp at 5-degree redundancy steps with its refinement, in CPU seconds (one run)
    long_samples = 1000 if quick else 31647
    loop = [[8.0, 6.0, 0.0], [4.6, 4.6, 0.0], [8.6, 8.6, 35.0]]
    loops = max(1, round(long_samples / 316.47))
    long_route = PlatformPath.from_waypoints(loop * loops + [loop[0]], samples=long_samples)
    cpu = time.process_time()
    long_plan = plan_path(robot, long_route, method="dp", grid=72)
    cpu = time.process_time() - cpu
    rows.append((f"DP plan, a {loops}-loop pick and place of {long_samples} samples × 72 "
                 f"redundancy values, refined, CPU ({'meets' if long_plan.meets else 'fails'}"
                 f", {'certified' if long_plan.certificate.certified else 'not certified'})",
                 f"{cpu:.3g} s", "≤ 30 s (31,647 samples)", _met(cpu, 30, True, not quick)))
    gradient = _timed(lambda: plan_path(robot, route, method="gradient"), repeats)
    per_sample = [t / (samples - 1) for t in gradient]
    rows.append(("gradient controller, per sample", _spread(per_sample, 1e3, " ms")
                 + f" ({3 / statistics.median(per_sample):.3g} configurations/s)", "≤ 1 ms",
                 "met" if statistics.median(per_sample) <= 1e-3 else "not met"))
    lattice: dict[str, Any] = dict(steps=6, width=2, turns=1, redundancy=24) if quick else dict(
        steps=12, width=4, turns=2, redundancy=36)
    nodes = (lattice["steps"] * 3 // 2 + 1) * (2 * lattice["width"] + 1) * (
        2 * lattice["turns"] + 1) * lattice["redundancy"]
    between = _timed(lambda: plan_between(robot, (8, 6, 0), (6.5, 5, 0), clearance=0.2,
                                          degrees=True, **lattice), 1)
    rows.append((f"point to point, about {nodes} pose × redundancy nodes",
                 _spread(between, 1, " s") + f" ({nodes / statistics.median(between):.3g} "
                 "configurations/s)", "≤ 30 s",
                 "met" if statistics.median(between) <= 30 else "not met"))
    return rows


def _sweeping(b: _Bench) -> list[Row]:
    """Time a sweep on two processes against one."""
    from icrgraph.analysis._sweep import SweepSpec, run_sweep

    quick, repeats = b.quick, b.repeats
    rows: list[Row] = []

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

    # Every centre of a plan (instant_centres), compiled with its velocity check, against
    return rows


def _every_centre(b: _Bench) -> list[Row]:
    """Time every centre of a sub-mechanism, compiled with its check, and the general path."""
    from icrgraph.backend._config import LOAD_AT
    from icrgraph.backend._launch import CHECK, prepare
    from icrgraph.icr._plan import icr_plan

    quick, robot, points, axes = b.quick, b.robot, b.points, b.axes
    mechanism = robot.mechanism
    rows: list[Row] = []
    # the general path, on the paper's sub-mechanism without link 4 (15 centres). Last: its
    # gigabyte of outputs would slow what is timed after it.
    from icrgraph.icr._solve import instant_centres

    plan = icr_plan(mechanism, without=["4"])
    prepare([plan.program[1], CHECK], LOAD_AT)
    sample = slice(0, 2000)
    fast = plan.evaluate(points[sample], axes[sample], backend="numba")
    slow = plan.evaluate(points[sample], axes[sample], backend="numpy")
    if fast.flags is None or slow.flags is None or not (np.array_equal(
            fast.flags, slow.flags) and np.allclose(
            fast.homogeneous, slow.homogeneous, rtol=1e-8, atol=1e-8 * mechanism.size,
            equal_nan=True)):
        raise AssertionError("the compiled plan differs from the general path")
    every = _rates(lambda: instant_centres(mechanism, points, axes, without=["4"]),
                   len(points), 2 if quick else 3)
    part = points[:20_000], axes[:20_000]
    general = _rates(lambda: plan.evaluate(*part, backend="numpy"), len(part[0]),
                     2 if quick else 3)
    pairs = len(plan.chain.body_pairs)
    rows.append((f"every centre of a sub-mechanism ({pairs}), velocity check, compiled, "
                 "configurations/s", _spread(every), "", ""))
    rows.append(("the same by the general path, configurations/s", _spread(general), "",
                 ""))
    return rows


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark (``python -m icrgraph.bench [--quick]``).

    Each target is reported met or not met; the exit status is 0 either way (a busy machine
    is no defect of the code), and non-zero only where a check of the results fails.
    """
    parser = argparse.ArgumentParser(prog="python -m icrgraph.bench")
    parser.add_argument("--quick", action="store_true", help="small sizes: proves it runs")
    parser.add_argument("--planners", action="store_true",
                        help="only the comparison of the planners (docs/planning.md)")
    args = parser.parse_args(argv)
    from icrgraph.analysis._comparison import planner_comparison

    if args.planners:
        comparison, table = planner_comparison(args.quick)
        print(table)
        for name, value, target, status in comparison:
            print(f"{name}  {value}  {target} {status}")
        return 0
    quick = args.quick
    repeats = 3 if quick else 5
    n = 20_000 if quick else 1_000_000
    rows: list[Row] = []

    from icrgraph.backend._config import LOAD_AT
    from icrgraph.backend._launch import CHECK, DIRECT, NEWTON, POINTS, prepare
    from icrgraph.backend._programs import determinant_kernel

    rows += cold_start(quick)
    robot, points, axes = assembled(n)
    mechanism = robot.mechanism
    # A long-running program: every kernel loaded (or compiled) first, not timed.
    prepare([NEWTON, POINTS, determinant_kernel(robot.locked_chain), robot.compiled, CHECK,
             DIRECT, robot.lambda_kernel], LOAD_AT)
    robot.measure(points[:10], axes[:10], backend="numba")
    print(f"{len(points)} assembled configurations of {mechanism.name}")
    print(check_fast_paths(robot, points, axes))
    print(check_baselines(robot, points, axes))

    b = _Bench(quick, repeats, robot, points, axes)
    rows += _throughput(b)
    rows += _memory_and_growth(b)
    rows += _latencies(b)
    scaling, growth = _scaling(b)
    rows += scaling
    rows += _planning(b)
    rows += _sweeping(b)
    rows += _every_centre(b)
    comparison, table = planner_comparison(quick)
    rows += comparison


    print()
    width = max(len(r[0]) for r in rows)
    value_width = max(len(r[1]) for r in rows)
    print(f"{'figure':<{width}}  {'median (min–max)':<{value_width}}  target")
    for name, value, target, status in rows:
        print(f"{name:<{width}}  {value:<{value_width}}  {target} {status}".rstrip())
    print()
    print("growth (links, plan s, enumeration s, sub-mechanisms found): "
          + ", ".join(f"({L}, {p:.2g}, {s:.2g}, {f})" for L, p, s, f in growth))
    print()
    print("the planners compared (docs/planning.md):")
    print(table)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
