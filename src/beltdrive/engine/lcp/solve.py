"""The solution policy of the contact LCP, written once: the warm start (the basis of the
previous solution, pivoting, local search), then Lemke's algorithm, then Lemke with another
covering vector (it changes the pivot path, not the solution set).  With ``lcp_solver =
"lemke"`` the warm start is skipped.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..constants import (C_FAILED_SIZE, C_FAILED_STATUS, C_LCP_FAILURES, C_LCP_RETRIES, C_LEMKE_CALLS, JIT,
                         LEMKE_ITERATIONS_PER_ROW, LEMKE_PIVOT_TOL, LEMKE_SOLVED, LEMKE_TRIVIAL, MAX_PIVOT_ROUNDS,
                         MAX_SEARCH)
from ..bodies import inverse_inertia
from .assemble import full_scaled
from .lemke import lemke
from .structured import BasisGeometry
from .warm import lcp_warm, max_abs, repair_basis

__all__ = ["LCPSolution", "solve_lcp"]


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


@njit(inline="always", **JIT)
def solve_lcp(prob, sets_, kin, contact, bodies, bstate, data):
    """Solve the LCP ``prob`` (:class:`~beltdrive.engine.lcp.assemble.ScaledLCP`) of the sets
    ``sets_``; counts the Lemke calls, retries and failures in ``data.counters``.  ``bodies``,
    ``bstate``: the bodies' declaration and state (their inverse-inertia blocks enter the
    structured basis solve)."""
    nN = sets_.iN.shape[0]
    nH = sets_.iH.shape[0]
    e = np.empty(0)
    if nN == 0 and nH == 0:
        return LCPSolution(e, e, e, np.empty(0, dtype=np.bool_), prob.dsc, -1, True)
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
        free = bodies.free
        Phi = np.zeros((free.shape[0], free.shape[1], free.shape[1]))
        for b in range(free.shape[0]):
            inverse_inertia(bodies, bstate, b, Phi[b])
        geo = BasisGeometry(Am, dsc, prob.b, sets_.iN, sets_.iH, kin.idx, kin.body, kin.m, kin.t, kin.GN,
                            kin.GT, sets_.mu, sets_.mu0, sets_.stick, sets_.sgn, contact.cc, free, Phi, data.ckey,
                            data.cbuf)
        method, x, yl, basis, _nfact, yex = lcp_warm(Am, bs, prob.guess, prob.maxabs_As, prob.ks, contact.check_tol,
                                                     MAX_PIVOT_ROUNDS, MAX_SEARCH, dsc, geo, contact.structured)
    if method < 0:
        As = full_scaled(Am, dsc, prob.ks)
        max_it = LEMKE_ITERATIONS_PER_ROW * (size + 1)
        data.counters[C_LEMKE_CALLS] += 1
        lst, x, yl, _it = lemke(As, bs, np.ones(size), max_it, LEMKE_PIVOT_TOL, contact.check_tol)
        if not _is_solved(lst):
            data.counters[C_LCP_RETRIES] += 1
            cov = 1.0 + np.abs(bs) / max(1.0, max_abs(bs))
            lst, x, yl, _it = lemke(As, bs, cov, max_it, LEMKE_PIVOT_TOL, contact.check_tol)
            if not _is_solved(lst):
                data.counters[C_LCP_FAILURES] += 1
                data.counters[C_FAILED_SIZE] = size
                data.counters[C_FAILED_STATUS] = lst
                return LCPSolution(x, yl, yl, np.zeros(size, dtype=np.bool_), dsc, size, False)
        basis = repair_basis(x > 0.0, nN, nH)
        yex = As @ x + bs
    return LCPSolution(x, yl, yex, basis, dsc, size, True)
