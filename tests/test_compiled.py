"""The compiled backend against the numpy reference and the one-configuration scalar forms.

For every bundled mechanism with a platform, on configurations scattered around its own (some
far enough out that centres run to infinity or a Kennedy meet degenerates), the numba kernel
gives the same centres, measures and redo mask as the numpy program, to the last bit, and
both agree with each measure's scalar form computed one configuration at a time in plain
Python. Configurations the kernel cannot do go to the general path with the same results.
The compiled determinant of the locked constraints agrees with numpy's LU determinant of the
matrix the chain builds. Neither writes into its inputs.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import icrgraph
from icrgraph.backend._cache import MANIFEST, Module, cache_files
from icrgraph.backend._config import LOAD_AT, available, config
from icrgraph.backend._launch import CENTRES, CHECK, DIRECT, NEWTON, POINTS, Kernel, choose, prepare
from icrgraph.backend._programs import locked_determinant
from icrgraph.bench import k_rpr
from icrgraph.errors import BackendError
from icrgraph.measures import REGISTRY
from icrgraph.model._library import bundled_names
from icrgraph.robot._robot import Robot

pytestmark = pytest.mark.skipif(not available(), reason="numba is not installed")

ROBOTS = [n for n in bundled_names() if icrgraph.load(n).platform is not None]


def scattered(robot: Robot, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions around the file's (small and large displacements), with turned slide
    axes for the joints that have them."""
    m = robot.mechanism
    rng = np.random.default_rng(seed)
    spread = np.repeat([0.01, 0.1, 0.5], -(-count // 3))[:count, None, None] * m.size
    points = m.points + rng.normal(size=(count, *m.points.shape)) * spread
    angles = rng.normal(scale=0.3, size=(count, len(m.joints)))
    c, s = np.cos(angles), np.sin(angles)
    axes = np.stack([c * m.axes[:, 0] - s * m.axes[:, 1], s * m.axes[:, 0] + c * m.axes[:, 1]],
                    axis=-1)
    return points, axes


@pytest.mark.parametrize("name", ROBOTS)
def test_numba_equals_numpy_equals_scalar_on_every_bundled_robot(name):
    robot = Robot.of(icrgraph.load(name))
    points, axes = scattered(robot, 3000, seed=len(name))
    kept = points.copy(), axes.copy()
    fast = robot.measure(points, axes, backend="numba")
    slow = robot.measure(points, axes, backend="numpy")
    assert np.array_equal(points, kept[0]) and np.array_equal(axes, kept[1])
    assert np.array_equal(fast.codes, slow.codes)
    assert np.array_equal(fast.centres, slow.centres, equal_nan=True)
    for measure in REGISTRY:
        assert np.array_equal(fast.values[measure], slow.values[measure], equal_nan=True), measure
    # the kernel's own output, before the general path: the same mask and the same bits
    found, _, redo = robot.compiled(points, axes)
    reference, reference_redo = robot.trace(points, axes)
    assert np.array_equal(redo, reference_redo)
    assert np.array_equal(found[~redo], reference[~redo])
    # one configuration at a time, in plain Python
    local = robot.centres_local(points[:60], axes[:60], backend="numpy")
    for measure in REGISTRY.values():
        one = np.array([measure.scalar_value(c, robot.scale) for c in local])
        assert np.allclose(one, slow.values[measure.name][:60], rtol=1e-12, atol=0,
                           equal_nan=True), measure.name


@pytest.mark.parametrize("k", [4, 5])
def test_many_centres_hulls_and_pairs(k):
    """G = 6 and 10 centres: the hull of more than three points, and every pair."""
    robot = Robot(k_rpr(k))
    points, axes = scattered(robot, 2000, seed=k)
    fast = robot.measure(points, axes, backend="numba")
    slow = robot.measure(points, axes, backend="numpy")
    for measure in REGISTRY:
        assert np.array_equal(fast.values[measure], slow.values[measure], equal_nan=True)
    local = robot.centres_local(points[:40], axes[:40], backend="numpy")
    one = np.array([REGISTRY["content"].scalar_value(c, robot.scale) for c in local])
    assert np.allclose(one, slow.values["content"][:40], rtol=1e-12, equal_nan=True)


def test_degenerate_configurations_go_to_the_general_path():
    """Platform pins made to coincide (a Kennedy line through two equal points), legs made
    parallel, and numbers that are not finite: the kernel flags each, and what comes back is
    the general path's answer, the same by either backend."""
    robot = Robot.of(icrgraph.load("baron2018-rpr"))
    m = robot.mechanism
    base = np.repeat(m.points[None], 4, axis=0)
    platform = [m.joint_index(p.name) for p in m.pins_of(m.platform)]
    base[1, platform[1]] = base[1, platform[0]]   # may or may not be degenerate: as numpy
    base[2, :, 1] = base[2, :, 1] * 0   # every joint on one line
    base[3, 0, 0] = np.nan
    _, _, redo = robot.compiled(base, None)
    assert np.array_equal(redo, robot.trace(base, None)[1])
    assert redo[2:].all() and not redo[0]
    fast = robot.measure(base, backend="numba")
    slow = robot.measure(base, backend="numpy")
    assert np.array_equal(fast.codes, slow.codes)
    assert fast.codes[3] == 1   # not finite, said so
    for measure in REGISTRY:
        assert np.array_equal(fast.values[measure], slow.values[measure], equal_nan=True)
    world, _ = robot.singularity.distinct(base[:3], flags=True)
    assert np.allclose(fast.centres[:3], world, equal_nan=True)


@pytest.mark.parametrize("name", ROBOTS)
def test_compiled_determinant_equals_numpy_lu(name):
    robot = Robot.of(icrgraph.load(name))
    chain = robot.locked_chain
    if 2 * len(chain.pairs) != 3 * (len(chain.bodies) - 1):
        with pytest.raises(ValueError, match="not square"):
            locked_determinant(chain, robot.mechanism.points[None],
                                        robot.mechanism.axes[None], robot.frame.centre[0],
                                        robot.scale)
        return
    points, axes = scattered(robot, 500, seed=3)
    fast = robot.singularity_function(points, axes, backend="numba")
    local = robot.frame.to_local(points)
    slow = np.linalg.det(chain.constraint_matrix(local, axes))
    assert np.allclose(fast, slow, rtol=1e-9, atol=1e-12 * np.abs(slow).max())
    assert (np.sign(fast) == np.sign(slow)).all()


def test_unknown_or_unavailable_backends_are_refused(monkeypatch):
    robot = Robot.of(icrgraph.load("3rpr"))
    with pytest.raises(BackendError, match="unknown backend 'gpu'"):
        robot.measure(robot.mechanism.points, backend="gpu")
    # read at each call: set after the first use, it is taken at once, and unset, it is gone
    assert available()
    monkeypatch.setenv("ICRGRAPH_BACKEND", "numpy")
    with pytest.raises(BackendError, match="ICRGRAPH_BACKEND=numpy"):
        robot.measure(robot.mechanism.points, backend="numba")
    assert choose("auto", 10**7, CENTRES) == "numpy"
    monkeypatch.delenv("ICRGRAPH_BACKEND")
    assert choose("auto", 10**7, CENTRES) == "numba"
    config.backend = "numpy"
    try:
        assert choose("auto", 10**7, CENTRES) == "numpy"
        with pytest.raises(BackendError, match="numba backend was asked for"):
            choose("numba", 10)
    finally:
        config.backend = None
    with pytest.raises(BackendError, match="unknown backend 'cuda'"):
        config.backend = "cuda"


def test_a_symlink_in_the_cache_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("ICRGRAPH_CACHE_DIR", str(tmp_path))
    kernel = Module("def run():\n    return 1\n", "icrgraph_test")
    target = tmp_path / "elsewhere.py"
    target.write_text("print('not ours')\n")
    (tmp_path / f"{kernel.name}.py").symlink_to(target)
    with pytest.raises(BackendError, match="symbolic link"):
        kernel.load()
    assert target.read_text() == "print('not ours')\n"


def test_a_small_batch_never_imports_numba(tmp_path):
    """One configuration in a process with no kernel cached: the numpy path, no compiler."""
    code = ("import sys, icrgraph\n"
            "robot = icrgraph.Robot.of(icrgraph.load('baron2018-rpr'))\n"
            "robot.evaluate()\n"
            "print('numba' in sys.modules)\n")
    env = dict(os.environ, ICRGRAPH_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("name", [n for n in ROBOTS
                                  if Robot.of(icrgraph.load(n)).positions.newton_tables(
                                      Robot.of(icrgraph.load(n)).redundant) is not None])
def test_compiled_newton_equals_numpy_newton(name):
    """Inverse kinematics of a batch of poses and redundant values, near and far (some do
    not assemble): the compiled iterations assemble the same configurations as numpy's, to
    rounding, and fail on the same ones."""
    robot = Robot.of(icrgraph.load(name))
    positions = robot.positions
    rng = np.random.default_rng(5)
    size = robot.mechanism.size
    poses = positions.platform_pose(robot.initial) + rng.uniform(-1, 1, (400, 3)) * [
        0.2 * size, 0.2 * size, 0.5]
    values = positions.values(robot.initial, robot.redundant) + rng.uniform(
        -0.5, 0.5, (400, len(robot.redundant)))
    try:
        positions.backend = "numba"
        fast, fast_ok = positions.solve_batch(values, poses=poses)
        positions.backend = "numpy"
        slow, slow_ok = positions.solve_batch(values, poses=poses)
    finally:
        positions.backend = "auto"
    assert np.array_equal(fast_ok, slow_ok) and fast_ok.any()
    assert np.allclose(positions.points(fast)[fast_ok], positions.points(slow)[slow_ok],
                       rtol=0, atol=1e-9 * size)
    # and what they assemble is assembled: the joint equations hold
    residual, _ = positions.constraints(fast[fast_ok])
    assert np.abs(residual).max() < 1e-9 * positions.size


def test_the_jacobian_in_chunks_equals_it_whole(monkeypatch):
    """A batch larger than a chunk is done chunk by chunk (bounded memory): the same J."""
    import icrgraph.kinematics._jacobian as jacobian

    robot = Robot.of(icrgraph.load("baron2018-rpr"))
    m = robot.mechanism
    points = m.points + 0.01 * m.size * np.random.default_rng(2).normal(size=(30,
                                                                          *m.points.shape))
    axes = np.broadcast_to(m.axes, points.shape)
    whole = jacobian.velocity_jacobian(robot.mechanism, points, axes,
                                       redundant=robot.redundant)
    monkeypatch.setattr(jacobian, "CHUNK", 7)
    parts = jacobian.velocity_jacobian(robot.mechanism, points, axes,
                                       redundant=robot.redundant)
    assert np.array_equal(whole, parts, equal_nan=True)


def test_a_cache_folder_that_cannot_be_written(tmp_path, monkeypatch):
    """auto takes the numpy path; asking for numba says which folder and what to do."""
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder\n")
    monkeypatch.setenv("ICRGRAPH_CACHE_DIR", str(blocked / "kernels"))
    kernel = Kernel("run", Module("def run():\n    return 1\n",
                                                    "icrgraph_unwritable"))
    assert choose("auto", 10**7, kernel) == "numpy"
    with pytest.raises(BackendError,
                       match=r"cannot make the kernel cache .*kernels.*ICRGRAPH_CACHE"):
        kernel.load()
    assert blocked.read_text() == "not a folder\n"


def _singular_rows(robot_name):
    """Random configurations of a robot, and some built where a sub-mechanism is at a
    singularity of its own (the 3-RPR without leg 4 with its four pins in line)."""
    m = icrgraph.load(robot_name)
    rng = np.random.default_rng(4)
    points = m.points + rng.normal(scale=0.02 * m.size, size=(40, *m.points.shape))
    if robot_name == "3rpr":
        points[::5, m.joint_index("B1")] = [3.0, 0.0]
        points[::5, m.joint_index("B2")] = [7.0, 0.0]
        points[::5, m.joint_index("A1")] = [0.0, 0.0]
        points[::5, m.joint_index("A2")] = [10.0, 0.0]
    return m, points


@pytest.mark.parametrize("name", ["3rpr", "baron2018-rpr", "3rrr", "3prrr", "4rpr"])
def test_the_compiled_velocity_check_flags_what_the_general_path_flags(name):
    prepare([CHECK], LOAD_AT)
    m, points = _singular_rows(name)
    robot = Robot(m)
    axes = np.broadcast_to(m.axes, points.shape)
    fast = robot.measure(points, axes, check=True, backend="numba")
    slow = robot.measure(points, axes, check=True, backend="numpy")
    assert np.array_equal(fast.codes, slow.codes)
    if name == "3rpr":
        assert (~fast.valid[::5]).all() and fast.valid.sum() >= 30
    both = np.isfinite(slow.centres)
    assert np.array_equal(both, np.isfinite(fast.centres))
    assert np.abs(fast.centres[both] - slow.centres[both]).max() < 1e-9
    for key in slow.values:
        good = np.isfinite(slow.values[key])
        assert np.array_equal(good, np.isfinite(fast.values[key]))
        assert np.allclose(fast.values[key][good], slow.values[key][good], rtol=1e-8,
                           atol=1e-9 * m.size)


@pytest.mark.parametrize("name", ["baron2018-rpr", "3rrr-redundant", "3prrr"])
def test_the_compiled_direct_jacobian_equals_the_numpy_one(name):
    from icrgraph.kinematics._jacobian import velocity_jacobian

    m = icrgraph.load(name)
    robot = Robot(m)
    rng = np.random.default_rng(6)
    points = m.points + rng.normal(scale=0.02 * m.size, size=(30, *m.points.shape))
    axes = np.broadcast_to(m.axes, points.shape)
    before = points.copy()
    fast = velocity_jacobian(m, points, axes, redundant=robot.redundant, backend="numba")
    slow = velocity_jacobian(m, points, axes, redundant=robot.redundant, backend="numpy",
                             method="nullspace")
    assert np.array_equal(points, before)
    assert np.array_equal(np.isnan(fast), np.isnan(slow))
    assert np.nanmax(np.abs(fast - slow)) <= 1e-10 * np.nanmax(np.abs(slow))


@pytest.mark.parametrize("name", ["baron2018-rpr", "3rrr-redundant", "3prrr"])
def test_the_self_motion_from_the_direct_jacobian_is_the_position_model_s(name):
    # Two formulations: the body twists of a unit redundant rate with the platform still
    # (the direct Jacobian's columns), and the null space of the position model's joint
    # equations; the joint velocities and slide turns along the self-motion agree.
    prepare([DIRECT], LOAD_AT)
    robot = Robot(icrgraph.load(name))
    positions = robot.positions
    state = positions.solve(positions.values(robot.initial, robot.redundant) + 0.05)
    points, axes = positions.points(state), positions.axes(state)
    rates, turns = robot.self_motion_rates(state, points, axes)
    expected, expected_turns = positions.velocities(state)
    # to the accuracy of the assembly (its joint equations hold to 1e-11 of the size)
    assert np.abs(rates - expected).max() <= 1e-9 * np.abs(expected).max()
    assert np.abs(turns - expected_turns).max() <= 1e-9


@pytest.mark.parametrize("name", ["baron2018-rpr", "3rrr-redundant"])
def test_the_compiled_lambda_step_settles_where_the_general_one_does(name, monkeypatch):
    from icrgraph.analysis._analysis import analyze
    from icrgraph.analysis._avoidance import lambda_step

    robot = Robot(icrgraph.load(name))
    prepare([NEWTON, robot.compiled, robot.lambda_kernel],
                     LOAD_AT)
    positions = robot.positions
    here = analyze(robot)
    groups, subs = robot.singularity.groups, robot.singularity.submechanisms
    fixed = subs[groups[here.fixed_group][0]].removed
    move = subs[groups[here.moving_group][0]].removed
    start = positions.solve(positions.values(robot.initial, robot.redundant) + 0.01)
    at_start = analyze(robot, state=start, fixed=fixed, move=move).d
    ratio = float(at_start @ here.d) / float(here.d @ here.d)
    for lam in (ratio - 0.03, ratio + 0.01, ratio + 0.03):
        fast = lambda_step(robot, lam, state=start, d=here.d, fixed=fixed, move=move)
        with monkeypatch.context() as patch:
            patch.setenv("ICRGRAPH_BACKEND", "numpy")
            slow = lambda_step(robot, lam, state=start, d=here.d, fixed=fixed, move=move)
        size = robot.mechanism.size
        assert np.abs(positions.points(fast) - positions.points(slow)).max() < 1e-8 * size
        # and f vanishes there, measured independently by the general path's centres
        checked = analyze(robot, state=fast, fixed=fixed, move=move)
        assert abs(float(checked.d @ here.d) / float(here.d @ here.d) - lam) < 1e-8
        residual, _ = positions.constraints(fast)
        assert np.abs(residual).max() < 1e-9 * positions.size


@pytest.mark.parametrize("name, driven", [("baron2018-rpr", False), ("3prrr", False),
                                          ("4rpr", False), ("quick-return", True),
                                          ("slider-crank", True)])
def test_joints_placed_by_the_kernel_and_by_numpy_equal_the_joint_by_joint_placement(
        name, driven):
    from icrgraph.kinematics._positions import PositionModel
    from icrgraph.kinematics._state import PLACE_COMPILED_AT, State

    prepare([POINTS], LOAD_AT)
    m = icrgraph.load(name)
    model = PositionModel(m, driven=driven)
    rng = np.random.default_rng(9)
    count = PLACE_COMPILED_AT + 10
    state = State(rng.normal(scale=0.2, size=(count, model.unknowns)),
                  rng.normal(scale=0.2, size=(count, 3)))
    # one joint at a time, from each one's owner's pose (the placement's definition)
    z, platform = model.as_batch(state)
    one_by_one = np.stack([model.joint_point(z, platform, j, False)[0]
                           for j in range(len(m.joints))], axis=1)
    expected = m.points + model.scale * (one_by_one - model.reference)
    fast = model.points(state)
    model.backend = "numpy"
    slow = model.points(state)
    assert np.abs(fast - expected).max() <= 1e-12 * m.size
    assert np.array_equal(slow, expected)
    # and the slides turn with their guides (the ground's, when it is the held body, not)
    axes = model.axes(state)
    for j, joint in enumerate(m.joints):
        if joint.type == "P" and joint.links[0] == m.ground:
            assert np.allclose(axes[:, j], m.axes[j], atol=1e-15)


def _every_plan():
    from icrgraph.errors import MobilityError
    from icrgraph.icr._plan import icr_plan
    from icrgraph.structure._topology import submechanisms

    cases = []
    for name in icrgraph.bundled_names():   # each mechanism's own plan, or a sub-mechanism's
        m = icrgraph.load(name)
        try:
            cases.append(pytest.param(icr_plan(m), id=name))
        except MobilityError:
            sub = submechanisms(m)[0]
            cases.append(pytest.param(icr_plan(m, without=sub.removed),
                                      id=f"{name}-without-{'-'.join(sub.removed)}"))
    return cases


@pytest.mark.parametrize("plan", _every_plan())
def test_every_centre_of_a_plan_compiled_equals_the_general_path(plan):
    from conftest import local_distance

    prepare([CHECK], LOAD_AT)
    m = plan.chain.mechanism
    rng = np.random.default_rng(12)
    points = m.points + rng.uniform(-1, 1, (200, *m.points.shape)) * m.size / 6
    points[::50] = np.nan                                   # invalid rows stay invalid
    axes = np.broadcast_to(m.axes, points.shape)
    before = points.copy()
    for check in (True, False):
        fast = plan.evaluate(points, axes, check=check, backend="numba")
        slow = plan.evaluate(points, axes, check=check, backend="numpy")
        assert np.array_equal(points, before, equal_nan=True)
        assert np.array_equal(fast.flags, slow.flags)
        assert np.array_equal(fast.methods, slow.methods)
        assert np.array_equal(fast.singular, slow.singular)
        both = np.isfinite(slow.homogeneous).all(-1)
        assert np.array_equal(both, np.isfinite(fast.homogeneous).all(-1))
        gap = local_distance(fast.homogeneous, slow.homogeneous, points)
        assert np.nanmax(np.where(both, gap, 0.0)) < 1e-8
        plain = fast.flags == 0
        assert (fast.error[plain] <= 1e-8).all()
    if plan.program is None:   # closure stalls (velocity analysis): the numpy path alone
        assert plan.stalled


def test_the_cache_command_counts_and_clears_only_icrgraphs_files(tmp_path, monkeypatch):
    """A real kernel compiled into an empty cache, beside files of the user's (one named like
    a kernel) and a symbolic link to another: `icrgraph cache` counts the kernel's files (those
    its record names), `--clear` removes those and nothing else, and the kernel is no longer
    cached."""
    from icrgraph.cli import main

    monkeypatch.setenv("ICRGRAPH_CACHE_DIR", str(tmp_path))
    text = "import numba\n\n@numba.njit(cache=True)\ndef run(x):\n    return x + 1\n"
    kernel = Kernel("run", Module(text, "icrgraph_cachetest"))
    assert not kernel.cached() and kernel.call(1) == 2
    assert kernel.cached()
    ours = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")
            if p.is_file() and p.name != MANIFEST}
    mine = tmp_path / "notes.txt"
    mine.write_text("the user's")
    named_like = tmp_path / "icrgraph_my_analysis.py"   # the user's, with a kernel's prefix
    named_like.write_text("print('mine')\n")
    outside = tmp_path.parent / f"{tmp_path.name}-outside.py"
    outside.write_text("x = 1\n")
    (tmp_path / "icrgraph_link.py").symlink_to(outside)

    listed = {p.relative_to(tmp_path) for p in cache_files()}
    assert listed == ours and len(ours) >= 3     # the module, numba's index and machine code
    out = _cli(main, ["cache", "--json"])
    assert out["kernels"] == 1 and out["files"] == len(ours)
    assert out["bytes"] == sum((tmp_path / p).stat().st_size for p in ours)
    cleared = _cli(main, ["cache", "--clear", "--json"])
    assert cleared["removed"] == len(ours) and cleared["freed"] == out["bytes"]
    left = {p.name for p in tmp_path.rglob("*") if p.is_file() or p.is_symlink()}
    assert left == {"notes.txt", "icrgraph_my_analysis.py", "icrgraph_link.py", MANIFEST}
    assert mine.read_text() == "the user's" and named_like.read_text() == "print('mine')\n"
    assert outside.read_text() == "x = 1\n"
    assert not kernel.cached() and cache_files() == []
    assert _cli(main, ["cache", "--json"])["files"] == 0
    # the folder itself a link (the cache on another disk): what icrgraph wrote through it
    # is counted; a __pycache__ that is a link is refused, not followed
    real = tmp_path.parent / f"{tmp_path.name}-real"
    real.mkdir(mode=0o700)
    link = tmp_path.parent / f"{tmp_path.name}-link"
    link.symlink_to(real)
    monkeypatch.setenv("ICRGRAPH_CACHE_DIR", str(link))
    moved = Module("x = 1\n", "icrgraph_moved")
    moved.load()
    assert [p.name for p in cache_files()] == [f"{moved.name}.py"]
    (real / "__pycache__").rmdir()
    (real / "__pycache__").symlink_to(tmp_path)
    sys.modules.pop(moved.name)
    with pytest.raises(BackendError, match="symbolic link"):
        Module("x = 1\n", "icrgraph_moved").load()


def _cli(main, argv):
    import contextlib
    import io
    import json

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    return json.loads(out.getvalue())


def test_a_cache_that_cannot_be_read_or_cleared_is_said_not_a_traceback(tmp_path, monkeypatch,
                                                                        capsys):
    from pathlib import Path

    from icrgraph.cli import main

    monkeypatch.setenv("ICRGRAPH_CACHE_DIR", str(tmp_path))
    Module("x = 1\n", "icrgraph_a").load()
    Module("x = 2\n", "icrgraph_b").load()
    (tmp_path / "__pycache__").rmdir()
    b_name = Module("x = 2\n", "icrgraph_b").name + ".py"
    real_unlink = Path.unlink

    def refuse(self, *args, **kwargs):
        if self.name == b_name:
            raise PermissionError(13, "Permission denied")
        return real_unlink(self, *args, **kwargs)

    monkeypatch.setattr(Path, "unlink", refuse)
    assert main(["cache", "--clear"]) == 2
    err = capsys.readouterr().err
    assert "cannot remove" in err and b_name in err and "removed 1 files" in err
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST, b_name]
    real_read = Path.read_text

    def unreadable(self, *args, **kwargs):
        if self.name == MANIFEST:
            raise PermissionError(13, "Permission denied")
        return real_read(self, *args, **kwargs)

    monkeypatch.setattr(Path, "read_text", unreadable)
    assert main(["cache"]) == 2
    err = capsys.readouterr().err
    assert "cannot read the kernel cache" in err and "ICRGRAPH_CACHE_DIR" in err
