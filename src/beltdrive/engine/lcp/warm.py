"""The warm-started LCP solver: the basis of the previous solution, block principal pivoting
(Judice and Pires), then a greedy local search (single exchanges, and the two friction
variables of one point together: stick <-> slip); every candidate checked for signs,
complementarity and residual.  Lemke's algorithm (:mod:`.lemke`) is the last resort
(:func:`beltdrive.engine.lcp.solve.solve_lcp`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

from ..constants import JIT, MAX_STALLS
from .assemble import scaled_matvec, scaled_submatrix
from .saddle import SaddleGeometry, saddle_basis_solve, saddle_dense_block, saddle_matvec
from .structured import structured_basis_solve

__all__ = ["repair_basis", "lcp_warm", "max_abs", "basis_solve", "lcp_matvec", "lcp_block"]

_JIT = JIT


# The operations of the warm start that depend on the kind of LCP, chosen by the type of its
# geometry: a BasisGeometry (RK4's acceleration LCP, whose scaled matrix is formed) or a
# SaddleGeometry (Moreau-Jean's impulse LCP, whose matrix is applied through W's factor and
# formed only for a dense solve).


def _is_saddle(geo):
    return isinstance(geo, types.BaseNamedTuple) and geo.instance_class is SaddleGeometry


def basis_solve(basis, geo):
    """The structured basis solve for the kind of ``geo``: ``(ok, x, y)`` with x unscaled and y
    the scaled ``As x_s + bs`` where the solve gives it (empty otherwise), by
    :func:`~beltdrive.engine.lcp.saddle.saddle_basis_solve` for a
    :class:`~beltdrive.engine.lcp.saddle.SaddleGeometry`, by
    :func:`~beltdrive.engine.lcp.structured.structured_basis_solve` for a
    :class:`~beltdrive.engine.lcp.structured.BasisGeometry`."""
    if isinstance(geo, SaddleGeometry):
        return saddle_basis_solve(basis, geo)
    ok, x = structured_basis_solve(basis, geo)
    return ok, x, np.empty(0)


def lcp_matvec(geo, Am, x, bs, dsc, ks):
    """``As x + bs`` (x scaled) for the kind of ``geo``."""
    if isinstance(geo, SaddleGeometry):
        return saddle_matvec(geo, x)
    return scaled_matvec(Am, x, bs, dsc, ks)


def lcp_block(geo, Am):
    """The scaled mechanical block for a dense solve: ``Am``, or the one that
    :func:`~beltdrive.engine.lcp.saddle.saddle_dense_block` builds."""
    if isinstance(geo, SaddleGeometry):
        return saddle_dense_block(geo)
    return Am


@overload(basis_solve, inline="always")
def _ol_basis_solve(basis, geo):
    if _is_saddle(geo):
        return lambda basis, geo: saddle_basis_solve(basis, geo)

    def impl(basis, geo):
        ok, x = structured_basis_solve(basis, geo)
        return ok, x, np.empty(0)
    return impl


@overload(lcp_matvec, inline="always")
def _ol_lcp_matvec(geo, Am, x, bs, dsc, ks):
    if _is_saddle(geo):
        return lambda geo, Am, x, bs, dsc, ks: saddle_matvec(geo, x)
    return lambda geo, Am, x, bs, dsc, ks: scaled_matvec(Am, x, bs, dsc, ks)


@overload(lcp_block, inline="always")
def _ol_lcp_block(geo, Am):
    if _is_saddle(geo):
        return lambda geo, Am: saddle_dense_block(geo)
    return lambda geo, Am: Am


@njit(**_JIT)
def repair_basis(basis, nN, nH):
    """Replace the singular basis choice of a possibly sticking point: with lambda_H01 non-basic and
    kappa_2 basic, kappa_2's column vanishes in the basis rows; the equivalent regular choice is both
    basic (lambda_H01 = 0, kappa_2 = -gT_ddot)."""
    out = basis.copy()
    for r in range(nH):
        if out[nN + nH + r] and not out[nN + r]:
            out[nN + r] = True
    return out


@njit(**_JIT)
def _maxabs(x):
    mx = 0.0
    for i in range(x.shape[0]):
        if abs(x[i]) > mx:
            mx = abs(x[i])
    return mx


@njit(**_JIT)
def _basis_solution(Am, bs, basis, dsc, ks, geo, structured):
    """x with x_F = -A_FF^-1 b_F (F the basic indices), y = A x + b with y_F = 0 (and y before
    that); ok false when A_FF is singular.  With
    ``structured`` the basis system is solved by :func:`basis_solve` (for the kind of ``geo``),
    else (or when that fails) densely."""
    n = bs.shape[0]
    nf = 0
    for i in range(n):
        if basis[i]:
            nf += 1
    F = np.empty(nf, dtype=np.int64)
    c = 0
    for i in range(n):
        if basis[i]:
            F[c] = i
            c += 1
    done = False
    y_full = np.empty(0)
    if structured:
        ok, xu, y_full = basis_solve(basis, geo)
        if ok:
            x = xu / dsc
            done = True
    if not done:
        y_full = np.empty(0)
        x = np.zeros(n)
        if nf:
            Aff = scaled_submatrix(lcp_block(geo, Am), dsc, ks, F)
            rhs = np.empty(nf)
            for r in range(nf):
                rhs[r] = -bs[F[r]]
            try:
                xf = np.linalg.solve(Aff, rhs)
            except Exception:  # singular: stop pivoting (Lemke is the last resort)
                return False, x, bs.copy(), bs.copy()
            for r in range(nf):
                x[F[r]] = xf[r]
    if y_full.shape[0] != n:
        y_full = lcp_matvec(geo, Am, x, bs, dsc, ks)
    y = y_full.copy()
    for r in range(nf):
        y[F[r]] = 0.0
    return True, x, y, y_full


@njit(**_JIT)
def _infeasible(basis, x, y, tol, mb, maxabs_A, bad):
    """The indices whose sign is violated (a basic x below -tol max(1, |x|), a non-basic y below
    -tol (1 + |b| + |A| max(1, |x|))) into ``bad``; returns their number."""
    sx = max(1.0, _maxabs(x))
    scale = 1.0 + mb + maxabs_A * sx
    nbad = 0
    for i in range(x.shape[0]):
        if basis[i]:
            bi = x[i] < -tol * sx
        else:
            bi = y[i] < -tol * scale
        bad[i] = bi
        if bi:
            nbad += 1
    return nbad


@njit(**_JIT)
def _accept(Am, bs, x, y, y_full, dsc, ks, tol, mb, maxabs_A, geo):
    """Accept a sign-feasible basis solution after the full check (signs, complementarity,
    residual): clips x (in place) and fills y; returns ``(ok, y_exact)``."""
    n = x.shape[0]
    finite = True
    clipped = False
    for i in range(n):
        if not np.isfinite(x[i]):
            finite = False
        if x[i] < 0.0:
            x[i] = 0.0
            clipped = True
    if not finite:
        return False, y_full
    # A x + b at the clipped x (the same product as y_full when nothing was clipped)
    y_exact = lcp_matvec(geo, Am, x, bs, dsc, ks) if clipped else y_full
    # check_solution(As, bs, x, max(y_exact, 0), tol)
    sx = max(1.0, _maxabs(x))
    scale = 1.0 + mb + maxabs_A * sx
    xmin = np.inf
    ymin = np.inf
    comp = 0.0
    res = 0.0
    for i in range(n):
        yi = max(y_exact[i], 0.0)
        if not np.isfinite(yi):
            finite = False
        y[i] = yi
        xmin = min(xmin, x[i])
        ymin = min(ymin, yi)
        comp = max(comp, abs(x[i] * yi))
        res = max(res, abs(yi - y_exact[i]))
    viol = max(0.0, max(-xmin / sx, -ymin / scale))
    ok = finite and viol <= tol and comp / (sx * scale) <= tol and res / scale <= tol
    return ok, y_exact


@njit(**_JIT)
def lcp_warm(Am, bs, guess, maxabs_A, ks, tol, max_pivot_rounds, max_search, dsc, geo, structured, max_stalls=MAX_STALLS):
    """The warm start: the solution on the guessed basis, else block principal pivoting from it
    (Judice and Pires), else the greedy local search from the guess (single exchanges, and the
    two friction variables (lambda_H01, kappa_2) of a possibly sticking point together: stick <->
    slip; at most ``max_search`` solves), every candidate checked (signs, complementarity,
    residual).  Pivoting gives up after ``max_stalls`` rounds that did not reduce the number of
    infeasible variables (:data:`~beltdrive.engine.constants.MAX_STALLS`).

    Returns ``(method, x, y, basis, factorisations, y_exact)`` with method 0 (the guess was right),
    1 (pivoting), 2 (local search) or -1 (not solved: :func:`~beltdrive.engine.lcp.solve.solve_lcp`
    goes on with Lemke's algorithm); ``y_exact`` is ``A x + b`` before ``y`` was clipped at zero.
    """
    nN = ks[0]
    nH = ks[1]
    n = bs.shape[0]
    basis = guess.copy()
    any_basic = False
    for i in range(n):
        if basis[i]:
            any_basic = True
            break
    if n == 0 or (not any_basic and bs.min() >= 0.0):
        return 0, np.zeros(n), bs.copy(), np.zeros(n, dtype=np.bool_), 0, bs.copy()
    mb = _maxabs(bs)
    factorisations = 0
    best_bad = n + 1
    stalls = 0
    bad = np.zeros(n, dtype=np.bool_)
    first_basis = np.zeros(n, dtype=np.bool_)
    first_bad = np.zeros(n, dtype=np.bool_)
    first_nbad = 0
    have_first = False
    for rnd in range(max_pivot_rounds + 1):
        basis = repair_basis(basis, nN, nH)
        ok, x, y, y_full = _basis_solution(Am, bs, basis, dsc, ks, geo, structured)
        factorisations += 1
        if not ok:
            break
        nbad = _infeasible(basis, x, y, tol, mb, maxabs_A, bad)
        if rnd == 0:
            have_first = True
            first_basis[:] = basis
            first_bad[:] = bad
            first_nbad = nbad
        if nbad == 0:
            ok, y_exact = _accept(Am, bs, x, y, y_full, dsc, ks, tol, mb, maxabs_A, geo)
            if ok:
                return (0 if rnd == 0 else 1), x, y, basis, factorisations, y_exact
            break
        if nbad < best_bad:
            best_bad = nbad
            stalls = 0
            for i in range(n):
                if bad[i]:
                    basis[i] = not basis[i]
        else:
            stalls += 1
            if stalls > max_stalls:
                break
            last = -1
            for i in range(n):
                if bad[i]:
                    last = i
            basis[last] = not basis[last]
    if have_first and first_nbad > 0:
        # greedy local search from the guess, every trial basis tried once
        basis = first_basis.copy()
        bad = first_bad.copy()
        seen = np.zeros((max_search + 1, n), dtype=np.bool_)
        seen[0, :] = basis
        n_seen = 1
        solves = 0
        tbad = np.zeros(n, dtype=np.bool_)
        while solves < max_search:
            best_nb = -1
            best_basis = basis
            best_bad_v = bad
            best_x = np.empty(0)
            best_y = np.empty(0)
            best_yf = np.empty(0)
            done = False
            for i in range(n):
                if not bad[i]:
                    continue
                n_moves = 2 if i >= nN else 1
                for mv in range(n_moves):
                    if solves >= max_search:
                        done = True
                        break
                    trial = basis.copy()
                    if mv == 0:
                        trial[i] = not trial[i]
                    else:
                        r = (i - nN) % nH
                        trial[nN + r] = not trial[nN + r]
                        trial[nN + nH + r] = not trial[nN + nH + r]
                    trial = repair_basis(trial, nN, nH)
                    dup = False
                    for q in range(n_seen):
                        same = True
                        for j in range(n):
                            if seen[q, j] != trial[j]:
                                same = False
                                break
                        if same:
                            dup = True
                            break
                    if dup:
                        continue
                    seen[n_seen, :] = trial
                    n_seen += 1
                    ok, xt, yt, yft = _basis_solution(Am, bs, trial, dsc, ks, geo, structured)
                    solves += 1
                    factorisations += 1
                    if not ok:
                        continue
                    nb = _infeasible(trial, xt, yt, tol, mb, maxabs_A, tbad)
                    if best_nb < 0 or nb < best_nb:
                        best_nb = nb
                        best_basis = trial
                        best_bad_v = tbad.copy()
                        best_x = xt
                        best_y = yt
                        best_yf = yft
                    if nb == 0:
                        done = True
                        break
                if done:
                    break
            if best_nb < 0:
                break
            basis = best_basis
            bad = best_bad_v
            if best_nb == 0:
                ok, y_exact = _accept(Am, bs, best_x, best_y, best_yf, dsc, ks, tol, mb, maxabs_A, geo)
                if ok:
                    return 2, best_x, best_y, basis, factorisations, y_exact
                break
    return -1, np.zeros(n), bs.copy(), basis, factorisations, bs.copy()
max_abs = _maxabs
