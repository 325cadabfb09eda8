"""The compiled kernels, one module for every robot: programs and tables come in as data.

Nothing here is generated per mechanism. A robot's centres are a straight-line program (op
codes over registers, traced once from its plans by :class:`~icrgraph.icr.CentreTrace`),
run by :func:`centres` one op at a time over a block of configurations held in a register
file ``(registers, block)``; its measures are computed in the same pass, lane by lane. The
determinant, the velocity check and the direct Jacobian read a chain's pairs from tables
(:func:`~icrgraph.backend._programs.pair_tables`); Newton's method reads a position model's
equations from tables (:meth:`~icrgraph.kinematics.PositionModel.newton_tables`).

:mod:`icrgraph.backend` copies this file into the kernel cache with the registry's scalar
measures appended, and numba keeps the machine code beside it: it is compiled once per
machine, not per robot. A batched kernel's last two arguments are the range of configurations
it does (``start``, ``stop``): the caller's threads take a range each (the kernels release the
GIL).
"""
# ruff: noqa: SIM201
# mypy: ignore-errors
import math

import numpy as np
from numba import njit

# -- a chain's velocity-constraint rows (chain.Chain.constraint_matrix, in a frame) ----------
# written one configuration at a time into a scratch of the kernel's own, and a small LU
# solve: the pieces the determinant, the velocity check and the direct Jacobian are made of.

@njit(cache=True, error_model='numpy')
def fill(m, row, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint,
         first, last):
    # The velocity-constraint rows of pairs first..last-1 from row ``row``, in the frame of
    # (cx, cy, scale): R (kind 0) two rows, P (1) two, a pin in a slot (2) one. Columns are
    # the twists (omega, vx, vy) of bodies 1.. (the ground, body 0, has none).
    for k in range(first, last):
        kind = kinds[k]
        x = 0.0
        y = 0.0
        nx = 0.0
        ny = 0.0
        if kind == 0:
            x = (points[i, point[k], 0] - cx) / scale
            y = (points[i, point[k], 1] - cy) / scale
        else:
            if ends[k, 0] >= 0:
                s, e = ends[k, 0], ends[k, 1]
                dx = (points[i, e, 0] - cx) / scale - (points[i, s, 0] - cx) / scale
                dy = (points[i, e, 1] - cy) / scale - (points[i, s, 1] - cy) / scale
                x = (points[i, s, 0] - cx) / scale
                y = (points[i, s, 1] - cy) / scale
            else:
                dx, dy = axes[i * step, joint[k], 0], axes[i * step, joint[k], 1]
                at = point[k] if kind == 2 else joint[k]
                x = (points[i, at, 0] - cx) / scale
                y = (points[i, at, 1] - cy) / scale
            norm = np.sqrt(dx * dx + dy * dy)
            if norm > 0:
                dx, dy = dx / norm, dy / norm
            nx, ny = -dy, dx
        for side in range(2):
            body = bodies[k, 1 - side]
            sign = 1.0 if side == 0 else -1.0
            if body == 0:
                continue
            c = 3 * (body - 1)
            if kind == 0:
                m[row, c] = -sign * y
                m[row, c + 1] = sign
                m[row + 1, c] = sign * x
                m[row + 1, c + 2] = sign
            elif kind == 1:
                m[row, c] = sign
                m[row + 1, c] = sign * (nx * -y + ny * x)
                m[row + 1, c + 1] = sign * nx
                m[row + 1, c + 2] = sign * ny
            else:
                m[row, c] = sign * (nx * -y + ny * x)
                m[row, c + 1] = sign * nx
                m[row, c + 2] = sign * ny
        row += 1 if kind == 2 else 2
    return row


@njit(cache=True, error_model='numpy')
def lu_factor(m, right):
    # m = LU by partial pivoting (as LAPACK's getrf), in place, the rows of ``right`` swapped
    # and eliminated with it; returns (False, det so far) at a pivot that vanishes (or is not
    # a number), else (True, det).
    size = m.shape[0]
    det = 1.0
    for c in range(size):
        p = c
        for r in range(c + 1, size):
            if abs(m[r, c]) > abs(m[p, c]):
                p = r
        if p != c:
            det = -det
            for q in range(size):
                m[c, q], m[p, q] = m[p, q], m[c, q]
            for q in range(right.shape[1]):
                right[c, q], right[p, q] = right[p, q], right[c, q]
        pivot = m[c, c]
        det *= pivot
        if pivot == 0.0 or pivot != pivot:
            return False, det
        for r in range(c + 1, size):
            f = m[r, c] / pivot
            if f != 0.0:
                for q in range(c + 1, size):
                    m[r, q] -= f * m[c, q]
                for q in range(right.shape[1]):
                    right[r, q] -= f * right[c, q]
    return True, det


@njit(cache=True, error_model='numpy')
def lu_solve(m, right):
    # m x = right by LU with partial pivoting, in place; False where a pivot vanishes.
    ok, _ = lu_factor(m, right)
    if not ok:
        return False
    size = m.shape[0]
    for c in range(size - 1, -1, -1):
        for q in range(right.shape[1]):
            total = right[c, q]
            for r in range(c + 1, size):
                total -= m[c, r] * right[r, q]
            right[c, q] = total / m[c, c]
    return True


# -- the determinant of a chain's velocity constraints -----------------------------------------
@njit(cache=True, error_model='numpy', nogil=True)
def determinant(points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint, size,
                out, start, stop):
    # det of each configuration's square constraint matrix (size x size), built and
    # factorised in a scratch of its own: the numpy path builds the whole batch of matrices
    # first, and that copy is most of its time.
    pairs = kinds.shape[0]
    none = np.empty((size, 0))   # no right-hand side
    for block in range(start // 64, (stop + 63) // 64):
        m = np.empty((size, size))
        for i in range(max(start, block * 64), min(stop, block * 64 + 64)):
            m.fill(0.0)
            fill(m, 0, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends,
                 joint, 0, pairs)
            _, det = lu_factor(m, none)
            out[i] = det


# -- Newton's method on a position model ----------------------------------------------------
# one configuration at a time, from tables that encode its constraints and target parameters.
# A body is -1 (the ground), -2 (the platform, whose pose each configuration gives) or the
# slot of its pose (tx, ty, θ) in the unknowns; a joint point is its owner body's point at the
# joint's reference position, or (kind 3) a free point whose two unknowns start at ``slot``.

@njit(cache=True, error_model='numpy')
def pose(z, platform, body):
    if body == -1:
        return 0.0, 0.0, 0.0
    if body == -2:
        return platform[0], platform[1], platform[2]
    return z[body], z[body + 1], z[body + 2]


@njit(cache=True, error_model='numpy')
def body_point(z, platform, body, px, py, jac, row):
    # the point (px, py) of body, and its derivatives into jac[row:row + 2]
    tx, ty, th = pose(z, platform, body)
    c, s = math.cos(th), math.sin(th)
    rx, ry = c * px - s * py, s * px + c * py
    if body >= 0:
        jac[row, body] += 1.0
        jac[row + 1, body + 1] += 1.0
        jac[row, body + 2] += -ry
        jac[row + 1, body + 2] += rx
    return rx + tx, ry + ty


@njit(cache=True, error_model='numpy')
def joint_point(z, platform, kind, slot, ref, j, jac, row):
    if kind[j] == 3:
        s = slot[j]
        jac[row, s] += 1.0
        jac[row + 1, s + 1] += 1.0
        return ref[j, 0] + z[s], ref[j, 1] + z[s + 1]
    return body_point(z, platform, slot[j], ref[j, 0], ref[j, 1], jac, row)


@njit(cache=True, error_model='numpy')
def residual(z, platform, kind, slot, ref, rows, data, targets, r, jac, scratch):
    # rows (type, a, b, c) and data (6 numbers) per equation; see the encoder in Python
    jac.fill(0.0)
    n = z.shape[0]
    m = 0
    for q in range(rows.shape[0]):
        t, a, b, c = rows[q, 0], rows[q, 1], rows[q, 2], rows[q, 3]
        scratch.fill(0.0)
        if t == 0:   # pin: point of body b minus point of body a, at joint c
            xa, ya = body_point(z, platform, a, ref[c, 0], ref[c, 1], scratch, 0)
            xb, yb = body_point(z, platform, b, ref[c, 0], ref[c, 1], scratch, 2)
            r[m], r[m + 1] = xb - xa, yb - ya
            for k in range(n):
                jac[m, k] = scratch[2, k] - scratch[0, k]
                jac[m + 1, k] = scratch[3, k] - scratch[1, k]
            m += 2
        elif t == 1:   # slide of joint c: guide a, slider b, normal data[0:2]
            _, _, thg = pose(z, platform, a)
            _, _, ths = pose(z, platform, b)
            if b >= 0:
                jac[m, b + 2] += 1.0
            if a >= 0:
                jac[m, a + 2] -= 1.0
            xs, ys = body_point(z, platform, b, ref[c, 0], ref[c, 1], scratch, 0)
            xg, yg = body_point(z, platform, a, ref[c, 0], ref[c, 1], scratch, 2)
            cg, sg = math.cos(thg), math.sin(thg)
            nx = cg * data[q, 0] - sg * data[q, 1]
            ny = sg * data[q, 0] + cg * data[q, 1]
            wx, wy = xs - xg, ys - yg
            for k in range(n):
                jac[m + 1, k] = nx * (scratch[0, k] - scratch[2, k]) + ny * (
                    scratch[1, k] - scratch[3, k])
            if a >= 0:
                jac[m + 1, a + 2] += wx * -ny + wy * nx
            r[m], r[m + 1] = ths - thg, wx * nx + wy * ny
            m += 2
        elif t == 2:   # length between joints a and b, less target c
            xa, ya = joint_point(z, platform, kind, slot, ref, a, scratch, 0)
            xb, yb = joint_point(z, platform, kind, slot, ref, b, scratch, 2)
            dx, dy = xb - xa, yb - ya
            length = math.sqrt(dx * dx + dy * dy)
            ux, uy = dx / length, dy / length
            for k in range(n):
                jac[m, k] = ux * (scratch[2, k] - scratch[0, k]) + uy * (
                    scratch[3, k] - scratch[1, k])
            r[m] = length - targets[c]
            m += 1
        elif t == 3:   # joint angle: second side's direction minus the first's, less target c
            value = 0.0
            for side in range(2):
                sign = -1.0 if side == 0 else 1.0
                body = a if side == 0 else b
                if body != -3:   # a rigid body: its angle plus a constant, data[4 + side]
                    _, _, th = pose(z, platform, body)
                    value += sign * (th + data[q, 4 + side])
                    if body >= 0:
                        jac[m, body + 2] += sign
                else:            # a leg: the direction between joints data[2 side : 2 side + 2]
                    j0, j1 = int(data[q, 2 * side]), int(data[q, 2 * side + 1])
                    scratch.fill(0.0)
                    x0, y0 = joint_point(z, platform, kind, slot, ref, j0, scratch, 0)
                    x1, y1 = joint_point(z, platform, kind, slot, ref, j1, scratch, 2)
                    dx, dy = x1 - x0, y1 - y0
                    norm2 = dx * dx + dy * dy
                    value += sign * math.atan2(dy, dx)
                    for k in range(n):
                        jac[m, k] += sign * (dx * (scratch[3, k] - scratch[1, k]) - dy * (
                            scratch[2, k] - scratch[0, k])) / norm2
            r[m] = value - targets[c]
            m += 1
        else:   # slide value: guide a, slider b, axis data[0:2], joint data[2], origin data[3:5]
            j = int(data[q, 2])
            xs, ys = body_point(z, platform, b, ref[j, 0], ref[j, 1], scratch, 0)
            xo, yo = body_point(z, platform, a, data[q, 3], data[q, 4], scratch, 2)
            _, _, thg = pose(z, platform, a)
            cg, sg = math.cos(thg), math.sin(thg)
            ux = cg * data[q, 0] - sg * data[q, 1]
            uy = sg * data[q, 0] + cg * data[q, 1]
            wx, wy = xs - xo, ys - yo
            for k in range(n):
                jac[m, k] = ux * (scratch[0, k] - scratch[2, k]) + uy * (
                    scratch[1, k] - scratch[3, k])
            if a >= 0:
                jac[m, a + 2] += wx * -uy + wy * ux
            r[m] = wx * ux + wy * uy - targets[c]
            m += 1
    return m


@njit(cache=True, error_model='numpy')
def newton_one(z, platform, kind, slot, ref, rows, data, targets, wraps, tolerance,
               iterations, r, jac, scratch):
    # 1 converged, 0 failed, -1 singular step (the caller redoes it by the numpy path)
    n = z.shape[0]
    for it in range(iterations + 1):
        m = residual(z, platform, kind, slot, ref, rows, data, targets, r, jac, scratch)
        worst = 0.0
        for k in range(m):
            if wraps[k]:
                r[k] = (r[k] + math.pi) % (2 * math.pi) - math.pi
            a = abs(r[k])
            if not a <= worst:
                worst = a if a == a else math.inf
        if worst < tolerance:
            return 1
        if it == iterations:
            return 1 if worst < 1e3 * tolerance else 0
        for k in range(n):
            r[k] = -r[k]
        if not lu_solve(jac, r.reshape((n, 1))):
            return -1
        finite = True
        for k in range(n):
            z[k] += r[k]
            if not (z[k] - z[k] == 0.0):
                finite = False
        if not finite:
            return 0
    return 0


@njit(cache=True, error_model='numpy', nogil=True)
def newton(z, platform, kind, slot, ref, rows, data, targets, wraps, tolerance, iterations,
           status, start, stop):
    n = z.shape[1]
    for block in range(start // 64, (stop + 63) // 64):
        r = np.empty(n)
        jac = np.empty((n, n))
        scratch = np.empty((4, n))
        for i in range(max(start, block * 64), min(stop, block * 64 + 64)):
            status[i] = newton_one(z[i], platform[i], kind, slot, ref, rows, data,
                                   targets[i], wraps, tolerance, iterations, r, jac, scratch)


# -- the sub-mechanisms' velocity check --------------------------------------------------------
@njit(cache=True, error_model='numpy')
def relative_twist(null, a, b):
    # |twist of body b relative to body a| in a null vector of body twists (body 0, the
    # ground, has none)
    size = 0.0
    for q in range(3):
        ta = null[3 * (a - 1) + q] if a > 0 else 0.0
        tb = null[3 * (b - 1) + q]
        size += (tb - ta) * (tb - ta)
    return np.sqrt(size)


@njit(cache=True, error_model='numpy')
def plain_null_vector(m, r, cols, order, x, null, margin):
    # Gaussian elimination of the r x cols matrix m with complete pivoting: whether its rank is
    # cols - 1 with every pivot above ``margin`` of the first and nothing left below them; if
    # so, its null vector (the last free unknown set to 1) is written into ``null``.
    for c in range(cols):
        order[c] = c
    rank = 0
    first_pivot = 0.0
    for c in range(min(r, cols - 1)):
        best, pr, pc = 0.0, c, c
        for a in range(c, r):
            for b in range(c, cols):
                if abs(m[a, b]) > best:
                    best, pr, pc = abs(m[a, b]), a, b
        if c == 0:
            first_pivot = best
        if not best > margin * first_pivot or best != best:
            return False
        for b in range(cols):
            m[c, b], m[pr, b] = m[pr, b], m[c, b]
        for a in range(r):
            m[a, c], m[a, pc] = m[a, pc], m[a, c]
        order[c], order[pc] = order[pc], order[c]
        for a in range(c + 1, r):
            f = m[a, c] / m[c, c]
            if f != 0.0:
                for b in range(c, cols):
                    m[a, b] -= f * m[c, b]
        rank += 1
    if rank != cols - 1:
        return False
    rest = 0.0   # rows past the rank must have been eliminated to nothing
    for a in range(rank, r):
        for b in range(rank, cols):
            rest = max(rest, abs(m[a, b]))
    if not rest <= margin * first_pivot:
        return False
    x[:cols] = 0.0
    x[cols - 1] = 1.0
    for c in range(cols - 2, -1, -1):
        total = 0.0
        for b in range(c + 1, cols):
            total -= m[c, b] * x[b]
        x[c] = total / m[c, c]
    for c in range(cols):
        null[order[c]] = x[c]
    return True


@njit(cache=True, error_model='numpy')
def moves(null, count, platform, still_below):
    # Whether the motion ``null`` of ``count`` bodies moves the platform (body ``platform``)
    # relative to the ground by more than ``still_below`` of the largest relative twist, or,
    # with no platform (-1), every pair of bodies relative to each other.
    most = 0.0
    for a in range(count):
        for b in range(a + 1, count):
            most = max(most, relative_twist(null, a, b))
    if platform >= 0:
        own = 0.0
        for q in range(3):
            own += null[3 * (platform - 1) + q] * null[3 * (platform - 1) + q]
        return np.sqrt(own) > still_below * most
    for a in range(count):
        for b in range(a + 1, count):
            if not relative_twist(null, a, b) > still_below * most:
                return False
    return True


@njit(cache=True, error_model='numpy', nogil=True)
def check(points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint, first, rows,
          count, platform, margin, still_below, doubtful, start, stop):
    # For each configuration: whether some sub-mechanism g (its pairs first[g]..first[g+1]-1,
    # rows[g] constraint rows, count[g] bodies) is not plainly regular: Gaussian elimination
    # with complete pivoting finds its rank one short of its unknowns with every pivot
    # above ``margin`` of the first and nothing left after them, and its null vector (back
    # substitution) moves the platform (body platform[g]) relative to the ground by more
    # than ``still_below`` of the largest relative twist. The bounds are wide of the general
    # path's (a singular value below 1e-9 of the largest, a twist at rounding level): a
    # configuration that is not plainly regular is for the general path to decide.
    groups = count.shape[0]
    widest = 3 * (count.max() - 1) if groups else 0
    # one scratch a block (the matrix one a sub-mechanism: fill writes whole C arrays)
    for block in range(start // 64, (stop + 63) // 64):
      order = np.empty(max(widest, 1), dtype=np.int64)
      x = np.empty(max(widest, 1))
      null = np.empty(max(widest, 1))
      for i in range(max(start, block * 64), min(stop, block * 64 + 64)):
        doubtful[i] = False
        for g in range(groups):
            cols = 3 * (count[g] - 1)
            if cols == 0:
                continue
            r = rows[g]
            m = np.zeros((max(r, 1), cols))
            fill(m, 0, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends,
                 joint, first[g], first[g + 1])
            if not plain_null_vector(m, r, cols, order, x, null, margin) or not moves(
                    null, count[g], platform[g], still_below):
                doubtful[i] = True
                break


# -- the direct Jacobian -----------------------------------------------------------------------
@njit(cache=True, error_model='numpy')
def rate_rows(coefficients, i, points, axes, step, cx, cy, scale, rate_type, rate_bodies,
              rate_joints, rate_factor, pins):
    # Each rate's row over the body twists (the frame's): an angle (type 0), a slide (1) or a
    # length (2) between its two bodies, the platform point's vx (3) and vy (4), its turn (5).
    rx = 0.0
    ry = 0.0
    for k in range(pins.shape[0]):
        rx += points[i, pins[k], 0] / pins.shape[0]
        ry += points[i, pins[k], 1] / pins.shape[0]
    for r in range(rate_type.shape[0]):
        kind = rate_type[r]
        f = rate_factor[r]
        ux = 0.0
        uy = 0.0
        if kind == 1:
            ux, uy = axes[i * step, rate_joints[r, 0], 0], axes[i * step, rate_joints[r, 0], 1]
        elif kind == 2:
            ux = points[i, rate_joints[r, 1], 0] - points[i, rate_joints[r, 0], 0]
            uy = points[i, rate_joints[r, 1], 1] - points[i, rate_joints[r, 0], 1]
        norm = np.sqrt(ux * ux + uy * uy)
        if norm > 0:
            ux, uy = ux / norm, uy / norm
        for side in range(2):
            body = rate_bodies[r, side]
            sign = 1.0 if side == 1 else -1.0
            if body <= 0:
                continue
            c = 3 * (body - 1)
            if kind == 0 or kind == 5:   # an angle, or the platform's turn: the relative turn
                coefficients[r, c] += sign * f
            elif kind <= 2:   # a slide or a length: the velocity along u
                coefficients[r, c] += sign * f * (ux * cy - uy * cx)
                coefficients[r, c + 1] += sign * f * scale * ux
                coefficients[r, c + 2] += sign * f * scale * uy
            elif kind == 3:   # the platform point's vx
                coefficients[r, c] += sign * f * (cy - ry)
                coefficients[r, c + 1] += sign * f * scale
            else:             # and its vy
                coefficients[r, c] += sign * f * (rx - cx)
                coefficients[r, c + 2] += sign * f * scale


@njit(cache=True, error_model='numpy')
def equilibrate(m, norms):
    # Each row of m scaled to unit length (its norm kept in ``norms``); whether all are finite.
    n = m.shape[0]
    finite = True
    for r in range(n):
        total = 0.0
        for q in range(m.shape[1]):
            total += m[r, q] * m[r, q]
        total = np.sqrt(total)
        if total != total or total == np.inf:
            finite = False
        if total > 0 and total == total and total != np.inf:
            norms[r] = total
            for q in range(m.shape[1]):
                m[r, q] /= total
    return finite


@njit(cache=True, error_model='numpy', nogil=True)
def direct(points, axes, step, cx, cy, scale, kinds, bodies, point, ends, joint, unknowns,
           rate_type, rate_bodies, rate_joints, rate_factor, outputs, pins, jac, twists, ok,
           start, stop):
    # The direct Jacobian of each configuration: the chain's constraints stacked with the
    # output rates (rate rows 0..outputs-1), rows equilibrated, solved for the body twists of
    # unit outputs; the actuator rates (the other rate rows) of those twists are J.
    pairs = kinds.shape[0]
    rates = rate_type.shape[0]
    for i in range(start, stop):
        m = np.zeros((unknowns, unknowns))
        coefficients = np.zeros((rates, unknowns))
        row = fill(m, 0, i, points, axes, step, cx, cy, scale, kinds, bodies, point, ends,
                   joint, 0, pairs)
        rate_rows(coefficients, i, points, axes, step, cx, cy, scale, rate_type, rate_bodies,
                  rate_joints, rate_factor, pins)
        for r in range(outputs):
            for q in range(unknowns):
                m[row + r, q] = coefficients[r, q]
        right = np.zeros((unknowns, outputs))
        norms = np.ones(unknowns)
        finite = equilibrate(m, norms)
        for k in range(outputs):
            right[row + k, k] = 1.0 / norms[row + k]
        good = finite and lu_solve(m, right)
        largest = 0.0
        for r in range(unknowns):
            for k in range(outputs):
                largest = max(largest, abs(right[r, k] * norms[row + k]))
        ok[i] = good and largest <= 1e12
        for r in range(unknowns):
            for k in range(outputs):
                twists[i, r, k] = right[r, k]
        for a in range(rates - outputs):
            for k in range(outputs):
                total = 0.0
                for q in range(unknowns):
                    total += coefficients[outputs + a, q] * right[q, k]
                jac[i, a, k] = total


# -- the joints of a batch of states, placed ---------------------------------------------------
@njit(cache=True, error_model='numpy', nogil=True)
def points(z, platform, kind, slot, ref, out, start, stop):
    # the joints of each state in the model's frame (as PositionModel's placement)
    n = z.shape[1]
    joints = ref.shape[0]
    for block in range(start // 256, (stop + 255) // 256):
        scratch = np.zeros((4, max(n, 1)))
        for i in range(max(start, block * 256), min(stop, block * 256 + 256)):
            for j in range(joints):
                x, y = joint_point(z[i], platform[i], kind, slot, ref, j, scratch, 0)
                out[i, j, 0] = x
                out[i, j, 1] = y


# -- straight-line programs: a robot's centres, run as data ----------------------------------
# A program is op codes over registers (``code``, ``dst``, ``lhs``, ``rhs``): registers
# 0..4J-1 hold the joints' x, then y, then the slide directions' x and y (in the robot's
# frame), ``const_reg`` get ``const_val`` before the first op, and ``results`` (G, 3) and
# ``errors`` (G,) name the registers of each centre and its error estimate; ``checked`` (G, 3)
# says which results are computed (a centre's constant NaN, of two bodies at relative rest,
# is not a failure).

MUL, ADD, SUB, DIV, NEG, SQRT = 0, 1, 2, 3, 4, 5


@njit(cache=True, error_model='numpy')
def execute(code, dst, lhs, rhs, regs, size):
    # every op over lanes 0..size-1 of the register file ``regs`` (registers, lanes)
    for k in range(code.shape[0]):
        out = regs[dst[k]]
        a = regs[lhs[k]]
        op = code[k]
        if op == MUL:
            b = regs[rhs[k]]
            for lane in range(size):
                out[lane] = a[lane] * b[lane]
        elif op == ADD:
            b = regs[rhs[k]]
            for lane in range(size):
                out[lane] = a[lane] + b[lane]
        elif op == SUB:
            b = regs[rhs[k]]
            for lane in range(size):
                out[lane] = a[lane] - b[lane]
        elif op == DIV:
            b = regs[rhs[k]]
            for lane in range(size):
                out[lane] = a[lane] / b[lane]
        elif op == NEG:
            for lane in range(size):
                out[lane] = -a[lane]
        else:
            for lane in range(size):
                out[lane] = np.sqrt(a[lane])


@njit(cache=True, error_model='numpy')
def redone(regs, size, results, checked, errors, bound, bad):
    # bad[lane] for lanes 0..size-1: an error estimate above the bound or not a number, or a
    # centre not finite (row by row, each register's row read in order)
    for lane in range(size):
        bad[lane] = False
    for g in range(errors.shape[0]):
        e = regs[errors[g]]
        for lane in range(size):
            if not e[lane] <= bound:
                bad[lane] = True
        for k in range(3):
            if checked[g, k]:
                v = regs[results[g, k]]
                for lane in range(size):
                    if v[lane] - v[lane] != 0.0:
                        bad[lane] = True


def measure_all(c, work, euclidean, sine, unit, values, i):
    # the registry's measures of one configuration into values[i]: this placeholder is
    # replaced in the cached module by the registry's own (icrgraph.backend)
    pass


@njit(cache=True, error_model='numpy', nogil=True)
def centres(points, axes, step, slides, cx, cy, scale, code, dst, lhs, rhs, const_reg,
            const_val, registers, results, checked, errors, bound, block, out, redo,
            estimates, want_estimates, values, want_values, unit, start, stop):
    # The program on blocks of ``block`` configurations in a register file (registers,
    # block); out (N, G, 3) the unit homogeneous centres, redo (N,) where the general path
    # must redo a configuration, estimates (N, G) each centre's error estimate (if
    # want_estimates) and values (N, M) the measures (if want_values; NaN where redone);
    # configurations start..stop-1 (start a multiple of the block: the caller's threads take
    # a range each).
    n = points.shape[0]
    joints = points.shape[1]
    groups = results.shape[0]
    pairs = groups * (groups - 1) // 2
    # rows one block long and a few more: a power-of-two stride between registers would map
    # a configuration's registers to the same cache sets
    regs = np.empty((registers, block + 8))
    for k in range(const_reg.shape[0]):
        regs[const_reg[k], :] = const_val[k]
    c = np.empty((groups, 3))
    bad = np.empty(block, dtype=np.bool_)
    work = np.empty((groups, 11))
    euclidean = np.empty(pairs)
    sine = np.empty(pairs)
    for first in range(start, stop, block):
        size = min(n, stop, first + block) - first
        for j in range(joints):   # register by register: each row written in order
            x, y = regs[j], regs[joints + j]
            for lane in range(size):
                x[lane] = (points[first + lane, j, 0] - cx) / scale
                y[lane] = (points[first + lane, j, 1] - cy) / scale
            if slides:
                u, v = regs[2 * joints + j], regs[3 * joints + j]
                for lane in range(size):
                    u[lane] = axes[(first + lane) * step, j, 0]
                    v[lane] = axes[(first + lane) * step, j, 1]
        execute(code, dst, lhs, rhs, regs, size)
        redone(regs, size, results, checked, errors, bound, bad)
        for lane in range(size):
            i = first + lane
            redo[i] = bad[lane]
            for g in range(groups):
                for k in range(3):
                    c[g, k] = regs[results[g, k], lane]
                    out[i, g, k] = c[g, k]
                if want_estimates:
                    estimates[i, g] = regs[errors[g], lane]
            if want_values:
                if bad[lane]:
                    for m in range(values.shape[1]):
                        values[i, m] = math.nan
                else:
                    scalar_gaps(c, euclidean, sine, work)   # noqa: F821 (appended)
                    measure_all(c, work, euclidean, sine, unit, values, i)


# -- the λ step of one configuration, whole ----------------------------------------------------
@njit(cache=True, error_model='numpy')
def gap(z, platform, kind, slot, ref, world0, mscale, turned, guide, u0, cx, cy, cs, moving,
        fixed, dx, dy, dd, lam, code, dst, lhs, rhs, results, checked, errors, bound, slides,
        regs, flags, scratch):
    # f at the configuration z: 0 and f, or 1 where a centre is ill-conditioned or at
    # infinity (the general path decides)
    joints = world0.shape[0]
    for j in range(joints):   # the joints, in the frame of the centres
        x, y = joint_point(z, platform, kind, slot, ref, j, scratch, 0)
        regs[j, 0] = (world0[j, 0] + mscale * (x - ref[j, 0]) - cx) / cs
        regs[joints + j, 0] = (world0[j, 1] + mscale * (y - ref[j, 1]) - cy) / cs
    if slides:
        for j in range(joints):
            regs[2 * joints + j, 0] = 0.0
            regs[3 * joints + j, 0] = 0.0
        for q in range(turned.shape[0]):
            _, _, th = pose(z, platform, guide[q])
            c, s = math.cos(th), math.sin(th)
            regs[2 * joints + turned[q], 0] = c * u0[q, 0] - s * u0[q, 1]
            regs[3 * joints + turned[q], 0] = s * u0[q, 0] + c * u0[q, 1]
    execute(code, dst, lhs, rhs, regs, 1)
    a, b = results[moving], results[fixed]
    redone(regs, 1, results, checked, errors, bound, flags)
    if flags[0] or regs[a[2], 0] == 0.0 or regs[b[2], 0] == 0.0:
        return 1, 0.0
    gx = cs * (regs[a[0], 0] / regs[a[2], 0] - regs[b[0], 0] / regs[b[2], 0])
    gy = cs * (regs[a[1], 0] / regs[a[2], 0] - regs[b[1], 0] / regs[b[2], 0])
    return 0, (gx * dx + gy * dy) / dd - lam


@njit(cache=True, error_model='numpy')
def lambda_step(z, platform, kind, slot, ref, rows, data, wraps, tolerance, iterations, world0,
                mscale, turned, guide, u0, cx, cy, cs, code, dst, lhs, rhs, const_reg,
                const_val, registers, results, checked, errors, bound, slides, moving, fixed,
                dx, dy, lam, value0, delta, ftol, largest, steps, out):
    # The root of f(v) = (R - S) . d / |d|^2 - lam along the self-motion, by the secant
    # method from v = value0 (z there) and value0 + delta, each iterate placed by Newton's
    # method from the one before; z is left at the root. out = (v, f, status): status 1
    # settled, 0 not (the caller goes the general way).
    n = z.shape[0]
    r = np.empty(n)
    jac = np.empty((n, n))
    scratch = np.empty((4, n))
    regs = np.empty((registers, 1))
    for k in range(const_reg.shape[0]):
        regs[const_reg[k], 0] = const_val[k]
    flags = np.empty(1, dtype=np.bool_)
    targets = np.empty(1)
    dd = dx * dx + dy * dy
    out[2] = 0.0
    bad, f0 = gap(z, platform, kind, slot, ref, world0, mscale, turned, guide, u0, cx, cy,
                  cs, moving, fixed, dx, dy, dd, lam, code, dst, lhs, rhs, results, checked,
                  errors, bound, slides, regs, flags, scratch)
    if bad:
        return
    v0 = value0
    if abs(f0) < ftol:
        out[0], out[1], out[2] = v0, f0, 1.0
        return
    current = z.copy()
    v1 = value0 + delta
    for _ in range(steps):
        trial = current.copy()
        targets[0] = v1
        if newton_one(trial, platform, kind, slot, ref, rows, data, targets, wraps,
                      tolerance, iterations, r, jac, scratch) != 1:
            return
        bad, f1 = gap(trial, platform, kind, slot, ref, world0, mscale, turned, guide, u0,
                      cx, cy, cs, moving, fixed, dx, dy, dd, lam, code, dst, lhs, rhs, results,
                      checked, errors, bound, slides, regs, flags, scratch)
        if bad:
            return
        if abs(f1) < ftol:
            for k in range(n):   # (a loop: slice assignment compiles its error messages)
                z[k] = trial[k]
            out[0], out[1], out[2] = v1, f1, 1.0
            return
        slope = (f1 - f0) / (v1 - v0)
        if not (slope != 0.0 and slope - slope == 0.0):
            return
        v2 = v1 - f1 / slope
        if abs(v2 - v1) > largest:
            return   # a step too long to take without continuation
        current = trial
        v0, f0, v1 = v1, f1, v2
