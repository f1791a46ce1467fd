"""Lemke's complementary pivoting algorithm for ``y = A x + b, x, y >= 0, x^T y = 0``."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..constants import (JIT, LEMKE_CHECK_FAILED, LEMKE_MAX_ITERATIONS, LEMKE_RAY, LEMKE_SOLVED, LEMKE_SPREAD,
                         LEMKE_TIE_TOL, LEMKE_TRIVIAL)
from .warm import max_abs as _maxabs

__all__ = ["lemke", "check_solution", "spread_covering"]

_JIT = JIT


@njit(**_JIT)
def _lexmin_row(T, rows, cvals, n, z0_row):
    """The lexicographic minimum-ratio row among ``rows`` (column values ``cvals``): the minimum
    ratio of the right-hand side, ties broken by the leaving z0 row, then by the columns of the
    identity part of the tableau in turn (this makes the pivoting terminate)."""
    if rows.shape[0] == 1:
        return rows[0]
    m = T.shape[1]
    # the columns in turn: the right-hand side q (column m - 1), then 0 .. n - 1; after q, the
    # z0 row wins a tie
    for jj in range(n + 1):
        col = T[:, m - 1] if jj == 0 else T[:, jj - 1]
        v = col[rows]
        ratios = v / cvals
        k = np.argmin(ratios)
        tol = LEMKE_TIE_TOL * np.abs(col).max()
        sel = (v - cvals * ratios[k]) <= tol
        sel[k] = True
        if sel.sum() == 1:
            return rows[k]
        rows = rows[sel]
        cvals = cvals[sel]
        if jj == 0 and z0_row >= 0:
            for r in rows:
                if r == z0_row:
                    return z0_row
    return rows[np.argmin(T[rows, m - 1] / cvals)]


@njit(**_JIT)
def spread_covering(n):
    """The covering vector ``d_i = 1 + frac(i * LEMKE_SPREAD)``, i = 0 .. n-1: entries in [1, 2),
    no two equal, so that rows equal in A and b (a drive symmetric in its pulleys) get different
    ratios (see ``LEMKE_SPREAD``)."""
    d = np.empty(n)
    for i in range(n):
        d[i] = 1.0 + (i * LEMKE_SPREAD) % 1.0
    return d


@njit(**_JIT)
def check_solution(A, b, x, y, tol):
    """Check a solution of ``y = A x + b, x, y >= 0, x^T y = 0``: (ok, violation,
    complementarity, residual), each relative (to max(1, |x|) and 1 + |b| + |A| max(1, |x|))."""
    n = b.shape[0]
    if n == 0:
        return True, 0.0, 0.0, 0.0
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return False, np.inf, np.inf, np.inf
    sx = max(1.0, _maxabs(x))
    scale = 1.0 + _maxabs(b) + np.abs(A).max() * sx
    violation = max(0.0, max(-x.min() / sx, -y.min() / scale))
    complementarity = np.abs(x * y).max() / (sx * scale)
    residual = np.abs(y - (A @ x + b)).max() / scale
    ok = violation <= tol and complementarity <= tol and residual <= tol
    return ok, violation, complementarity, residual


@njit(**_JIT)
def _finish(A, b, x, tol):
    """Clip round-off negatives of x, recompute y, clip its round-off negatives, check;
    (x, y, ok, merit)."""
    sx = max(1.0, _maxabs(x))
    x = np.where((x < 0.0) & (x >= -tol * sx), 0.0, x)
    y = A @ x + b
    scale = 1.0 + _maxabs(b) + np.abs(A).max() * max(1.0, _maxabs(x))
    y = np.where((y < 0.0) & (y >= -tol * scale), 0.0, y)
    ok, v, c, r = check_solution(A, b, x, y, tol)
    return x, y, ok, max(v, max(c, r))


@njit(**_JIT)
def lemke(A, b, d, max_iterations, pivot_tol, check_tol):
    """Lemke's algorithm with covering vector d (lexicographic, on a dense tableau); the solution
    is polished (the basic system solved directly) and checked.  Returns ``(status, x, y,
    iterations)`` with status one of ``LEMKE_*``."""
    n = b.shape[0]
    if n == 0 or b.min() >= 0.0:
        return LEMKE_TRIVIAL, np.zeros(n), b.copy(), 0
    m = 2 * n + 2
    T = np.zeros((n, m))
    for i in range(n):
        T[i, i] = 1.0
        for j in range(n):
            T[i, n + j] = -A[i, j]
        T[i, 2 * n] = -d[i]
        T[i, m - 1] = b[i]
    z0 = 2 * n
    basis = np.arange(n)
    thr = pivot_tol * max(1.0, max(np.abs(A).max(), np.abs(d).max()))
    u = np.empty(n)
    prow = np.empty(m)
    all_rows = np.arange(n)
    r = _lexmin_row(T, all_rows, d.copy(), n, -1)
    c = z0
    status = LEMKE_MAX_ITERATIONS
    iterations = 0
    z0_row = r
    while True:
        # pivot(r, c): row r becomes prow, column c becomes e_r
        piv = T[r, c]
        for j in range(m):
            prow[j] = T[r, j] / piv
        for i in range(n):
            u[i] = T[i, c]
        u[r] -= 1.0
        for i in range(n):
            ui = u[i]
            if ui != 0.0:
                for j in range(m):
                    T[i, j] -= ui * prow[j]
        for i in range(n):
            T[i, c] = 0.0
        T[r, c] = 1.0
        leaving = basis[r]
        basis[r] = c
        iterations += 1
        if iterations > 1 and leaving == z0:
            status = LEMKE_SOLVED
            break
        if iterations >= max_iterations:
            break
        entering = leaving + n if leaving < n else leaving - n
        col = T[:, entering]
        rows = np.flatnonzero(col > thr)
        if rows.shape[0] == 0:
            status = LEMKE_RAY
            break
        r = _lexmin_row(T, rows, col[rows], n, z0_row)
        c = entering
    x = np.zeros(n)
    na = 0
    for i in range(n):
        if basis[i] >= n and basis[i] < 2 * n:
            na += 1
    alpha = np.empty(na, dtype=np.int64)
    qa = np.empty(na)
    c2 = 0
    for i in range(n):
        if basis[i] >= n and basis[i] < 2 * n:
            alpha[c2] = basis[i] - n
            qa[c2] = T[i, m - 1]
            c2 += 1
    for r2 in range(na):
        x[alpha[r2]] = qa[r2]
    if status != LEMKE_SOLVED:
        return status, x, A @ x + b, iterations
    have = False
    bx = x
    by = x
    bok = False
    bmerit = np.inf
    if na:
        Aaa = np.empty((na, na))
        rhs = np.empty(na)
        for r2 in range(na):
            rhs[r2] = -b[alpha[r2]]
            for q2 in range(na):
                Aaa[r2, q2] = A[alpha[r2], alpha[q2]]
        solved = True
        try:
            xa = np.linalg.solve(Aaa, rhs)
        except Exception:
            solved = False
            xa = rhs
        if solved and np.all(np.isfinite(xa)):
            xr = np.zeros(n)
            for r2 in range(na):
                xr[alpha[r2]] = xa[r2]
            bx, by, bok, bmerit = _finish(A, b, xr, check_tol)
            have = True
    if not have or not bok:
        cx, cy, cok, cmerit = _finish(A, b, x, check_tol)
        if not have or cok or cmerit < bmerit:
            bx, by, bok, bmerit = cx, cy, cok, cmerit
    return (LEMKE_SOLVED if bok else LEMKE_CHECK_FAILED), bx, by, iterations
