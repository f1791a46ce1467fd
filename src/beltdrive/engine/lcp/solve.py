"""The solution policy of the contact LCP, written once: the warm start (the basis of the
previous solution, pivoting, local search), then Lemke's algorithm, then Lemke with another
covering vector (it changes the pivot path, not the solution set), then Lemke on the LCP with a
tiny diagonal regularisation of its mechanical block (``LCP_REGULARISATION``; the solution is
accepted only if it solves the exact LCP within ``CHECK_TOL``), then Lemke on the exact LCP with
the covering vector :func:`~beltdrive.engine.lcp.lemke.spread_covering`, whose entries are all
different: on a drive symmetric in its pulleys the rows of the two wraps are equal up to
round-off, the other covering vectors keep those ties and the lexicographic ratio test can cycle
on them.  (It comes last so that every LCP the earlier runs solve is solved as before; on the
singular LCP below it finds a solution too, but not the one of smallest forces along the null
direction that the regularisation picks.)  With ``lcp_solver = "lemke"``
the warm start is skipped.

Why the last step: when every point of a long wrapped stretch sticks (all in I_N and I_H), the
rows of the LCP are nearly dependent.  Each cubic (C1) belt element is constrained in both
directions at L/4 and 3L/4, and the elements entering or leaving a pulley at x = 0, L/2 and L as
well (the paper's points).  Along such a chain the two-point constraints leave two spline modes,
one growing and one decaying by a factor 12.6 per element (the eigenvalues of the transfer
matrix of a Hermite element held at L/4 and 3L/4 are 12.6 and 1/12.6).  When the extra points
that fix them are closed at one end of the chain only, the mode that is small there is fixed
only to 12.6^-k over k elements, and the Delassus matrix W^T M^-1 W becomes singular to
round-off (condition ~1e16 over 8 elements, on the paper's drive with K_p = 1e5 N/m during the
start-up, where the whole wrap sticks and the softer contact closes more points of the element
leaving the pulley).  The contact forces along the near-null
direction are then undetermined and Lemke's pivoting breaks down (ray termination, or a basis
whose solution fails the check).  The regularisation picks the solution whose forces have the
smallest component along that direction.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..constants import (C_FAILED_SIZE, C_FAILED_STATUS, C_LCP_FAILURES, C_LCP_REGULARISED, C_LCP_RETRIES,
                         C_LEMKE_CALLS, JIT, LCP_REGULARISATION, LEMKE_ITERATIONS_PER_ROW, LEMKE_PIVOT_TOL,
                         LEMKE_SOLVED, LEMKE_TRIVIAL, MAX_PIVOT_ROUNDS, MAX_SEARCH, MAX_STALLS)
from ..bodies import inverse_inertia
from .assemble import full_scaled
from .lemke import _finish, lemke, spread_covering
from .structured import BasisGeometry
from .warm import lcp_block, lcp_warm, max_abs, repair_basis

__all__ = ["LCPSolution", "solve_lcp", "solve_lcp_geo", "lemke_regularised"]


class LCPSolution(NamedTuple):
    """Solution of the scaled LCP: ``x``, ``y`` (clipped at zero), ``y_exact = As x + bs``, the
    ``basis`` (stored as the next warm start), the scaling ``dsc``; ``size`` (-1: no LCP, only
    impact contacts), ``ok`` (false: not solved)."""

    x: np.ndarray
    y: np.ndarray
    y_exact: np.ndarray
    basis: np.ndarray
    dsc: np.ndarray
    size: int
    ok: bool


@njit(**JIT)
def _is_solved(status):
    return status == LEMKE_SOLVED or status == LEMKE_TRIVIAL


@njit(**JIT)
def lemke_regularised(As, bs, nr, max_it, check_tol):
    """Lemke's algorithm on ``As + eps I_nr`` (the mechanical block's diagonal, unit in the scaled
    LCP) for each ``eps`` of ``LCP_REGULARISATION`` in turn, until one solution solves the exact
    LCP ``As x + bs`` within ``check_tol``.  Returns ``(ok, x, y, calls)``: y of the exact LCP
    (round-off negatives clipped), ``calls`` the Lemke runs made."""
    size = bs.shape[0]
    calls = 0
    x = np.zeros(size)
    y = bs.copy()
    for eps in LCP_REGULARISATION:
        Ar = As.copy()
        for r in range(nr):
            Ar[r, r] += eps
        calls += 1
        lst, xr, _yr, _it = lemke(Ar, bs, np.ones(size), max_it, LEMKE_PIVOT_TOL, check_tol)
        if _is_solved(lst):
            x, y, ok, _merit = _finish(As, bs, xr, check_tol)
            if ok:
                return True, x, y, calls
    return False, x, y, calls


@njit(inline="always", **JIT)
def solve_lcp(prob, sets_, kin, contact, bodies, bstate, data):
    """Solve the LCP ``prob`` (:class:`~beltdrive.engine.lcp.assemble.ScaledLCP`) of the sets
    ``sets_`` (RK4's acceleration-level LCP) by :func:`solve_lcp_geo` with the
    :class:`~beltdrive.engine.lcp.structured.BasisGeometry` of the points ``kin``; ``bodies``,
    ``bstate``: the bodies' declaration and state (their inverse-inertia blocks enter the
    structured basis solve)."""
    nN = sets_.iN.shape[0]
    nH = sets_.iH.shape[0]
    if nN == 0 and nH == 0:
        e = np.empty(0)
        return LCPSolution(e, e, e, np.empty(0, dtype=np.bool_), prob.dsc, -1, True)
    free = bodies.free
    Phi = np.zeros((free.shape[0], free.shape[1], free.shape[1]))
    if contact.warm:
        for b in range(free.shape[0]):
            inverse_inertia(bodies, bstate, b, Phi[b])
    geo = BasisGeometry(prob.Am, prob.dsc, prob.b, sets_.iN, sets_.iH, kin.idx, kin.body, kin.m, kin.t, kin.GN,
                        kin.GT, sets_.mu, sets_.mu0, sets_.stick, sets_.sgn, contact.cc, free, Phi, data.ckey,
                        data.cbuf)
    return solve_lcp_geo(prob, nN, nH, geo, contact, data)


@njit(inline="always", **JIT)
def solve_lcp_geo(prob, nN, nH, geo, contact, data, max_pivot_rounds=MAX_PIVOT_ROUNDS, max_stalls=MAX_STALLS):
    """The solution policy (module notes) for the LCP ``prob`` with ``nN`` normal and ``nH``
    tangential rows (at least one), its structured basis solves by
    :func:`~beltdrive.engine.lcp.warm.basis_solve` on ``geo`` (when ``contact.structured``), the
    warm start's pivoting limited to ``max_pivot_rounds`` rounds and ``max_stalls`` stalls
    (:func:`~beltdrive.engine.lcp.warm.lcp_warm`); counts the Lemke calls, retries, regularised
    solves and failures in ``data.counters``."""
    e = np.empty(0)
    Am = prob.Am
    bs = prob.bs
    dsc = prob.dsc
    size = bs.shape[0]
    method = -1
    x = e
    yl = e
    yex = e
    basis = np.empty(0, dtype=np.bool_)
    if contact.warm:
        method, x, yl, basis, _nfact, yex = lcp_warm(Am, bs, prob.guess, prob.maxabs_As, prob.ks, contact.check_tol,
                                                     max_pivot_rounds, MAX_SEARCH, dsc, geo, contact.structured,
                                                     max_stalls)
    if method < 0:
        As = full_scaled(lcp_block(geo, Am), dsc, prob.ks)
        max_it = LEMKE_ITERATIONS_PER_ROW * (size + 1)
        data.counters[C_LEMKE_CALLS] += 1
        lst, x, yl, _it = lemke(As, bs, np.ones(size), max_it, LEMKE_PIVOT_TOL, contact.check_tol)
        if not _is_solved(lst):
            data.counters[C_LCP_RETRIES] += 1
            cov = 1.0 + np.abs(bs) / max(1.0, max_abs(bs))
            lst, x, yl, _it = lemke(As, bs, cov, max_it, LEMKE_PIVOT_TOL, contact.check_tol)
        if not _is_solved(lst):
            # near-redundant rows (see the module docstring): the regularised LCP
            ok, xr, yr, _calls = lemke_regularised(As, bs, nN + nH, max_it, contact.check_tol)
            if ok:
                data.counters[C_LCP_REGULARISED] += 1
                lst = LEMKE_SOLVED
                x = xr
                yl = yr
        if not _is_solved(lst):
            # exact ties (equal rows of a drive symmetric in its pulleys) can make all the runs
            # above cycle: a covering vector with no two entries equal
            data.counters[C_LCP_RETRIES] += 1
            lst, x, yl, _it = lemke(As, bs, spread_covering(size), max_it, LEMKE_PIVOT_TOL, contact.check_tol)
            if not _is_solved(lst):
                data.counters[C_LCP_FAILURES] += 1
                data.counters[C_FAILED_SIZE] = size
                data.counters[C_FAILED_STATUS] = lst
                return LCPSolution(x, yl, yl, np.zeros(size, dtype=np.bool_), dsc, size, False)
        basis = repair_basis(x > 0.0, nN, nH)
        yex = As @ x + bs
    return LCPSolution(x, yl, yex, basis, dsc, size, True)
