"""The global planners' compiled programme, appended to the shared kernel module.

:mod:`icrgraph.backend._cache` compiles this file's functions with :mod:`._kernels`, as one
module (once per machine). The grid of one redundant parameter of
:class:`~icrgraph.analysis._bottleneck.GridMoves`: the same steps, in the same order, as its
numpy form.
"""
# mypy: ignore-errors
import numpy as np
from numba import njit


@njit(cache=True, error_model='numpy')
def grid_reach(score, sign_from, sign_to, w, wrap, out):
    n = score.shape[0]
    for j in range(n):
        best = -np.inf
        want = sign_to[j]
        if want == 1.0 or want == -1.0:
            for o in range(-w, w + 1):
                i = j - o
                if wrap:
                    i = i % n
                elif i < 0 or i >= n:
                    continue
                if sign_from[i] == want and score[i] > best:
                    best = score[i]
        out[j] = best


@njit(cache=True, error_model='numpy')
def grid_bottleneck(values, sign, window, wrap):
    samples, n = values.shape
    score = values[0].copy()
    reach = np.empty(n)
    for k in range(samples - 1):
        grid_reach(score, sign[k], sign[k + 1], window[k], wrap, reach)
        for j in range(n):
            score[j] = min(values[k + 1, j], reach[j])
    best = -np.inf
    for j in range(n):
        if score[j] > best:
            best = score[j]
    return best


@njit(cache=True, error_model='numpy')
def grid_best(gain, usable, sign, window, wrap, weight, cost, back, score):
    samples, n = gain.shape
    for j in range(n):
        score[j] = gain[0, j] if usable[0, j] else -np.inf
    best = np.empty(n)
    came = np.empty(n, dtype=np.int64)
    for k in range(samples - 1):
        w = window[k]
        for j in range(n):
            best[j] = -np.inf
            came[j] = -1
            # the smallest move first, down before up: among equals the first is kept
            for step in range(2 * w + 1):
                o = (step + 1) // 2 * (1 if step % 2 == 0 else -1)
                i = j - o
                if wrap:
                    i = i % n
                elif i < 0 or i >= n:
                    continue
                if sign[k, i] != sign[k + 1, j]:
                    continue
                value = score[i] - weight * abs(o) * cost
                if value > best[j]:
                    best[j] = value
                    came[j] = i
        for j in range(n):
            score[j] = gain[k + 1, j] + best[j] if usable[k + 1, j] else -np.inf
            back[k, j] = came[j]
