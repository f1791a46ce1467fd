"""The basis systems of the warm-started LCP, solved through the mechanics.

The compliance between two material points is ``c_ij I_2`` (the element mass matrix does not
couple x and y), so the points whose normal and tangential directions are both constrained form
the block ``c_FF (x) I_2`` plus a low-rank term per body (rank: the body's free coordinates,
``U_b Phi_b U_b^T`` with Phi_b the body's inverse-inertia block and U_b the generalised-force maps
of its points): one scalar inverse of half the size (cached for the last ``LCP_CACHE_SLOTS`` sets
of such points) and the Woodbury formula in its general (block) form; the other points a small
Schur complement.  The same system as the dense solve, solved to round-off.  Nothing here knows
which kind of body a point lies on.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..constants import CHOL_PIVOT_TOL, JIT, SMALL_SOLVE_MAX

__all__ = ["BasisGeometry", "structured_basis_solve"]

_JIT = JIT


class BasisGeometry(NamedTuple):
    """What :func:`structured_basis_solve` needs besides the basis: the LCP (``Am``, ``dsc``,
    ``b``), the sets, the kinematics of the points (``kb`` the body of each point, ``GN``, ``GT``
    its body-Jacobian rows), the compliance, the bodies' free coordinates ``free`` (nbody, nd) and
    inverse-inertia blocks ``Phi`` (nbody, nd, nd), and the cache of c_FF^-1 (``ckey``, ``cbuf``
    of :class:`~beltdrive.engine.model.Data`)."""

    Am: np.ndarray
    dsc: np.ndarray
    b: np.ndarray
    iN: np.ndarray
    iH: np.ndarray
    idx: np.ndarray
    kb: np.ndarray
    m: np.ndarray
    t: np.ndarray
    GN: np.ndarray
    GT: np.ndarray
    mu: np.ndarray
    mu0: np.ndarray
    stick: np.ndarray
    sgn: np.ndarray
    cc: np.ndarray
    free: np.ndarray
    Phi: np.ndarray
    ckey: np.ndarray
    cbuf: np.ndarray


@njit(**_JIT)
def _chol_inverse(C):
    """Inverse of the symmetric positive definite C by its Cholesky factor; ok false when C is
    not (numerically) positive definite."""
    n = C.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = C[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > CHOL_PIVOT_TOL * C[i, i]:
                    return False, L
                L[i, i] = math.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    # Linv (lower triangular), then C^-1 = Linv^T Linv
    Li = np.zeros((n, n))
    for j in range(n):
        Li[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, n):
            s = 0.0
            for k in range(j, i):
                s -= L[i, k] * Li[k, j]
            Li[i, j] = s / L[i, i]
    Ci = np.empty((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = 0.0
            for k in range(i, n):  # (Li^T Li)_ij = sum_k Li_ki Li_kj, Li lower triangular
                s += Li[k, i] * Li[k, j]
            Ci[i, j] = s
            Ci[j, i] = s
    return True, Ci


@njit(**_JIT)
def _lu_solve_small(A, b):
    """A x = b by LU with partial pivoting written out (as LAPACK's unblocked getf2/getrs): for the
    smallest systems, where the call and copy overhead of np.linalg.solve is most of its cost;
    ok false if a pivot is zero or the result is not finite.  A and b are not changed."""
    n = A.shape[0]
    M = A.copy()
    x = b.copy()
    for k in range(n):
        piv = k
        amax = abs(M[k, k])
        for i in range(k + 1, n):
            v = abs(M[i, k])
            if v > amax:
                amax = v
                piv = i
        if amax == 0.0:
            return False, x
        if piv != k:
            for j in range(n):
                tmp = M[k, j]
                M[k, j] = M[piv, j]
                M[piv, j] = tmp
            tmp = x[k]
            x[k] = x[piv]
            x[piv] = tmp
        inv = 1.0 / M[k, k]
        Mk = M[k]
        for i in range(k + 1, n):
            Mi = M[i]
            f = Mi[k] * inv
            if f != 0.0:
                Mi[k] = f
                for j in range(k + 1, n):
                    Mi[j] -= f * Mk[j]
                x[i] -= f * x[k]
    for i in range(n - 1, -1, -1):
        s = x[i]
        Mi = M[i]
        for j in range(i + 1, n):
            s -= Mi[j] * x[j]
        x[i] = s / Mi[i]
    for i in range(n):
        if not np.isfinite(x[i]):
            return False, x
    return True, x


@njit(**_JIT)
def _small_solve(A, b):
    """Solution of A x = b (LU with partial pivoting); ok false if singular.  Up to n = 12 the
    written-out LU (the same speed as LAPACK there, without its call overhead), above that
    np.linalg.solve (LAPACK; three times faster at n = 55)."""
    if A.shape[0] <= SMALL_SOLVE_MAX:
        return _lu_solve_small(A, b)
    try:
        return True, np.linalg.solve(A, b)
    except Exception:
        return False, b


@njit(inline="always", **_JIT)
def _phi_rho(Phi, b, e, rhox, rhoy, j, fxq, fyq):
    """Row e of body b's inverse-inertia block times the generalised force of point j's unit force
    along (fxq, fyq): ``sum_f Phi_b[e, f] (rho_j[:, f] . f_q)``."""
    s = Phi[b, e, 0] * (rhox[j, 0] * fxq + rhoy[j, 0] * fyq)
    for f in range(1, Phi.shape[2]):
        s += Phi[b, e, f] * (rhox[j, f] * fxq + rhoy[j, f] * fyq)
    return s


@njit(**_JIT)
def structured_basis_solve(basis, geo):
    """x of the basis system ``A_FF x_F = -b_F`` (unscaled LCP), solved through the mechanics
    instead of a dense factorisation of A_FF.

    Every entry of A is ``d_i^T G_ij f_j`` (row direction of point i, Cartesian compliance
    ``G_ij = c_ij I_2 + pulley term``, force direction of point j) apart from the friction-cone
    rows and columns (identity and 2 mu0 entries).  The latter are eliminated exactly: a basic
    kappa_2 fixes lambda_H01 = 2 mu0 lambda_N (+ b3) and takes the kappa_1 row with it.  What
    remains: "full" points (lambda_N and lambda_H01 basic: both directions constrained, an
    unknown Cartesian force F_i and the Cartesian equation (G F)_i = target) and "single" points
    (one unknown along a known force direction, one equation).  The full points' block is
    ``c_FF (x) I_2`` plus a low-rank term per body (``G_ij = c_ij I_2 + rho_i Phi_b rho_j^T`` for
    points i, j on body b, rho_i = [m t] [G_N; G_T] the map from point i's Cartesian force to the
    body's generalised force): one scalar Cholesky factorisation of c_FF (half the size, no x-y
    coupling) and the Woodbury formula over the free coordinates of the bodies that carry full
    points; the single points then form a small Schur complement.  Same system, same solution as
    the dense solve up to round-off.

    ``geo``: :class:`BasisGeometry`
    (Am the mechanical block of the scaled matrix: the entries of the unscaled A used here are
    ``Am_rq / (dsc_r dsc_q)``);
    ``ckey``, ``cbuf``: a cache of ``c_FF^-1`` for the last few sets of full points (slot s:
    ``ckey[s (P + 1)]`` their number, then their material indices, ``cbuf[s P^2:]`` the inverse,
    flat; ``ckey[-1]`` the slot written next; see :class:`~beltdrive.engine.model.Data`).  c is constant, so the
    cached inverse is the one that would be computed: results do not depend on the cache.
    Returns ``(ok, x)``; ok false (c_FF or the Schur complement singular) means: use the dense solve.
    """
    Am, dsc, b, iN, iH, idx, kb, m, t, GN, GT, mu, mu0, stick, sgn, cc, free, Phi, ckey, cbuf = geo
    nN = iN.shape[0]
    nH = iH.shape[0]
    n = idx.shape[0]
    size = nN + 2 * nH
    x = np.zeros(size)
    posN = np.full(n, -1, dtype=np.int64)
    posH = np.full(n, -1, dtype=np.int64)
    for r in range(nN):
        posN[iN[r]] = r
    for r in range(nH):
        posH[iH[r]] = r
    # types: 0 none, 1 full, 2 single normal (force m + kap t), 3 single tangential, 4 known tangential
    typ = np.zeros(n, dtype=np.int64)
    kap = np.zeros(n)
    nF = 0
    nS = 0
    nKn = 0
    for i in range(n):
        bn = posN[i] >= 0 and basis[posN[i]]
        bh = posH[i] >= 0 and basis[nN + posH[i]]
        bk = posH[i] >= 0 and basis[nN + nH + posH[i]]
        if bk and not bh:
            return False, x  # not a repaired basis
        if bn and bh and not bk:
            typ[i] = 1
            nF += 1
        elif bn:
            typ[i] = 2
            c0 = -mu0[i] if stick[i] else -mu[i] * sgn[i]
            kap[i] = c0 + 2.0 * mu0[i] if (bh and bk) else c0
            nS += 1
        elif bh and not bk:
            typ[i] = 3
            nS += 1
        elif bh and bk:
            typ[i] = 4
            nKn += 1
    # Known tangential forces (lambda_H01 = b3) and their contribution to the right-hand sides.
    kn_col = np.empty(nKn, dtype=np.int64)
    c = 0
    for i in range(n):
        if typ[i] == 4:
            col = nN + posH[i]
            x[col] = b[nN + nH + posH[i]]
            kn_col[c] = col
            c += 1

    # right-hand sides of the rows: -b minus the known tangential forces' columns
    rrow = np.empty(nN + nH)
    for row in range(nN + nH):
        v = -b[row]
        for q in range(nKn):
            v -= Am[row, kn_col[q]] / (dsc[row] * dsc[kn_col[q]]) * x[kn_col[q]]
        rrow[row] = v
    Fl = np.empty(nF, dtype=np.int64)
    Sl = np.empty(nS, dtype=np.int64)
    a_ = 0
    b_ = 0
    for i in range(n):
        if typ[i] == 1:
            Fl[a_] = i
            a_ += 1
        elif typ[i] == 2 or typ[i] == 3:
            Sl[b_] = i
            b_ += 1
    nbody = free.shape[0]
    nd = free.shape[1]
    movable = np.zeros(nbody, dtype=np.bool_)  # bodies with a free coordinate
    for bb in range(nbody):
        for e in range(nd):
            if free[bb, e]:
                movable[bb] = True
    # rho_i (2 x nd): the generalised force on point i's body of a unit Cartesian force at i
    rhox = np.empty((n, nd))
    rhoy = np.empty((n, nd))
    for i in range(n):
        for e in range(nd):
            rhox[i, e] = GN[i, e] * m[i, 0] + GT[i, e] * t[i, 0]
            rhoy[i, e] = GN[i, e] * m[i, 1] + GT[i, e] * t[i, 1]
    # Single points: row direction e, force direction f, right-hand side r.
    ex = np.empty(nS)
    ey = np.empty(nS)
    fx = np.empty(nS)
    fy = np.empty(nS)
    rS = np.empty(nS)
    for q in range(nS):
        i = Sl[q]
        if typ[i] == 2:
            ex[q] = m[i, 0]
            ey[q] = m[i, 1]
            fx[q] = m[i, 0] + kap[i] * t[i, 0]
            fy[q] = m[i, 1] + kap[i] * t[i, 1]
            rS[q] = rrow[posN[i]]
        else:
            ex[q] = t[i, 0]
            ey[q] = t[i, 1]
            fx[q] = t[i, 0]
            fy[q] = t[i, 1]
            rS[q] = rrow[nN + posH[i]]
    # Full points: Cartesian targets a = rN m + rH t.
    ax = np.empty(nF)
    ay = np.empty(nF)
    for q in range(nF):
        i = Fl[q]
        rN = rrow[posN[i]]
        rH = rrow[nN + posH[i]]
        ax[q] = rN * m[i, 0] + rH * t[i, 0]
        ay[q] = rN * m[i, 1] + rH * t[i, 1]
    # Z = G_FF^-1 [B_S, a_F] with B_j = G_Fj f_j, as x and y components (nF, nS + 1).
    Zx = np.empty((nF, nS + 1))
    Zy = np.empty((nF, nS + 1))
    CR = np.empty((0, 0))
    R = np.empty((0, 0))
    D = np.empty((0, 0))  # Z = CR[:, singles] f + CR[:, pulley columns] D (see the Schur block)
    r_ = 0
    if nF:
        # a few slots (the sets of the last bases: a pivot and the stages of a step may go back and
        # forth between two); each slot: nF, the material indices; the next slot to overwrite last
        P1 = cc.shape[0] + 1
        n_slots = (ckey.shape[0] - 1) // P1
        slot = -1
        for sl in range(n_slots):
            o = sl * P1
            if ckey[o] == nF:
                same = True
                for r in range(nF):
                    if ckey[o + 1 + r] != idx[Fl[r]]:
                        same = False
                        break
                if same:
                    slot = sl
                    break
        if slot >= 0:
            ob = slot * (P1 - 1) * (P1 - 1)
            Ci = cbuf[ob:ob + nF * nF].reshape((nF, nF))
        else:
            cF = np.empty((nF, nF))
            for r in range(nF):
                for q in range(nF):
                    cF[r, q] = cc[idx[Fl[r]], idx[Fl[q]]]
            ok, Ci = _chol_inverse(cF)
            if not ok:
                return False, x
            slot = ckey[ckey.shape[0] - 1] % n_slots
            ckey[ckey.shape[0] - 1] = slot + 1
            o = slot * P1
            ckey[o] = nF
            for r in range(nF):
                ckey[o + 1 + r] = idx[Fl[r]]
            ob = slot * (P1 - 1) * (P1 - 1)
            cbuf[ob:ob + nF * nF] = Ci.ravel()
        # Free coordinates of the bodies carrying full points (the Woodbury columns below): body
        # ksb[c], its coordinate kse[c].
        ksb = np.empty(nbody * nd, dtype=np.int64)
        kse = np.empty(nbody * nd, dtype=np.int64)
        r_ = 0
        for bb in range(nbody):
            if movable[bb]:
                for r in range(nF):
                    if kb[Fl[r]] == bb:
                        for e in range(nd):
                            if free[bb, e]:
                                ksb[r_] = bb  # branch: free-body-woodbury
                                kse[r_] = e
                                r_ += 1
                        break
        # One product with c_FF^-1 for all columns: [c_FS, a_x, a_y, U_x, U_y].
        ncol = nS + 2 + 2 * r_
        R = np.zeros((nF, ncol))
        for r in range(nF):
            crow = cc[idx[Fl[r]]]
            for q in range(nS):
                R[r, q] = crow[idx[Sl[q]]]
            R[r, nS] = ax[r]
            R[r, nS + 1] = ay[r]
        for c2 in range(r_):
            bb = ksb[c2]
            e = kse[c2]
            for r in range(nF):
                i = Fl[r]
                if kb[i] == bb:
                    R[r, nS + 2 + c2] = rhox[i, e]
                    R[r, nS + 2 + r_ + c2] = rhoy[i, e]
        CR = Ci @ R
        # C^-1 B_j = w_j f_j^T (+ pulley part below); the last column C^-1 a_F.
        Bx = np.empty((nF, nS + 1))
        By = np.empty((nF, nS + 1))
        for r in range(nF):
            for q in range(nS):
                Bx[r, q] = CR[r, q] * fx[q]
                By[r, q] = CR[r, q] * fy[q]
            Bx[r, nS] = CR[r, nS]
            By[r, nS] = CR[r, nS + 1]
        # Body terms: G_FF = C (x) I + U Phi U^T (U: the columns rho[:, e] of the full points on
        # each body, Phi block diagonal over the bodies' free coordinates), and G_Fj f_j gains
        # U_b Phi_b (rho_j^T f_j) for j on body b.  Woodbury:
        # G_FF^-1 V = C^-1 V - Y (Phi^-1 + U^T Y)^-1 U^T C^-1 V with Y = C^-1 U.
        if r_:
            # the body term of single point q in Woodbury column c2 (0 off the column's body),
            # computed once for B here and for D below
            PS = np.zeros((r_, nS))
            for c2 in range(r_):
                bb = ksb[c2]
                e = kse[c2]
                for q in range(nS):
                    j = Sl[q]
                    if kb[j] == bb:
                        sj = _phi_rho(Phi, bb, e, rhox, rhoy, j, fx[q], fy[q])
                        PS[c2, q] = sj
                        for r in range(nF):
                            Bx[r, q] += sj * CR[r, nS + 2 + c2]
                            By[r, q] += sj * CR[r, nS + 2 + r_ + c2]
            Wd = np.zeros((r_, r_))
            Tm = np.zeros((r_, nS + 1))
            for c1 in range(r_):
                for r in range(nF):
                    ux = R[r, nS + 2 + c1]
                    uy = R[r, nS + 2 + r_ + c1]
                    if ux == 0.0 and uy == 0.0:
                        continue
                    for c2 in range(r_):
                        Wd[c1, c2] += ux * CR[r, nS + 2 + c2] + uy * CR[r, nS + 2 + r_ + c2]
                    for q in range(nS + 1):
                        Tm[c1, q] += ux * Bx[r, q] + uy * By[r, q]
            # Phi^-1 on each body's block of columns (the inverse of the inverse-inertia block:
            # for one coordinate 1/phi)
            c1 = 0
            while c1 < r_:
                c_end = c1
                while c_end < r_ and ksb[c_end] == ksb[c1]:
                    c_end += 1
                nblk = c_end - c1
                if nblk == 1:
                    Wd[c1, c1] += 1.0 / Phi[ksb[c1], kse[c1], kse[c1]]
                else:
                    blk = np.empty((nblk, nblk))
                    for a in range(nblk):
                        for a2 in range(nblk):
                            blk[a, a2] = Phi[ksb[c1], kse[c1 + a], kse[c1 + a2]]
                    for a2 in range(nblk):
                        unit = np.zeros(nblk)
                        unit[a2] = 1.0
                        ok_, col = _small_solve(blk, unit)
                        if not ok_:
                            return False, x
                        for a in range(nblk):
                            Wd[c1 + a, c1 + a2] += col[a]
                c1 = c_end
            if r_ == 1:
                Sol = Tm / Wd[0, 0]
            else:
                Sol = np.empty((r_, nS + 1))
                for q in range(nS + 1):
                    ok_, col = _small_solve(Wd, Tm[:, q].copy())
                    if not ok_:
                        return False, x
                    Sol[:, q] = col
            for r in range(nF):
                for c2 in range(r_):
                    yx = CR[r, nS + 2 + c2]
                    yy = CR[r, nS + 2 + r_ + c2]
                    for q in range(nS + 1):
                        Bx[r, q] -= yx * Sol[c2, q]
                        By[r, q] -= yy * Sol[c2, q]
            D = -Sol
            for c2 in range(r_):
                bb = ksb[c2]
                for q in range(nS):
                    if kb[Sl[q]] == bb:
                        D[c2, q] += PS[c2, q]
        Zx[:, :] = Bx
        Zy[:, :] = By
    # Schur complement on the single points: S u = rS - e^T G_SF z_a
    Sm = np.empty((nS, nS))
    rhs = rS.copy()
    if nS:
        # Px = c_SF Zx, Py = c_SF Zy (nS, nS + 1) from one product Q = c_SF CR: the columns of Z are
        # those of CR times the force directions plus the pulley columns of CR times D
        Px = np.zeros((nS, nS + 1))
        Py = np.zeros((nS, nS + 1))
        if nF:
            # c_SF = c_FS^T (c is exactly symmetric, see FastContactModel): the block already in R
            cSF = np.empty((nS, nF))
            for r in range(nF):
                Rr = R[r]
                for q in range(nS):
                    cSF[q, r] = Rr[q]
            Q = cSF @ CR
            for a in range(nS):
                Qa = Q[a]
                for q in range(nS):
                    Px[a, q] = Qa[q] * fx[q]
                    Py[a, q] = Qa[q] * fy[q]
                Px[a, nS] = Qa[nS]
                Py[a, nS] = Qa[nS + 1]
                for c2 in range(r_):
                    qx = Qa[nS + 2 + c2]
                    qy = Qa[nS + 2 + r_ + c2]
                    for q in range(nS + 1):
                        Px[a, q] += qx * D[c2, q]
                        Py[a, q] += qy * D[c2, q]
        # body sums: qk[b, e, col] = sum_{l on b} rho_l[:, e] . Z[l, col]
        qk = np.zeros((nbody, nd, nS + 1))
        for r in range(nF):
            i = Fl[r]
            bb = kb[i]
            if movable[bb]:
                for e in range(nd):
                    for col in range(nS + 1):
                        qk[bb, e, col] += rhox[i, e] * Zx[r, col] + rhoy[i, e] * Zy[r, col]
        # rho_j^T f_q of each single column (the generalised force of its unit force)
        rf = np.empty((nS, nd))
        for q in range(nS):
            j = Sl[q]
            for f in range(nd):
                rf[q, f] = rhox[j, f] * fx[q] + rhoy[j, f] * fy[q]
        er = np.empty(nd)
        pe = np.empty((nd, nd))  # Phi_b[e, f] er[e] of row a
        for a in range(nS):
            i = Sl[a]
            bb = kb[i]
            mv = movable[bb]
            ia = idx[i]
            for e in range(nd):
                er[e] = ex[a] * rhox[i, e] + ey[a] * rhoy[i, e]
            for e in range(nd):
                for f in range(nd):
                    pe[e, f] = Phi[bb, e, f] * er[e]
            for q in range(nS):
                j = Sl[q]
                g = cc[ia, idx[j]] * (ex[a] * fx[q] + ey[a] * fy[q])
                if mv and kb[j] == bb:
                    for e in range(nd):
                        for f in range(nd):
                            g += pe[e, f] * rf[q, f]
                g -= ex[a] * Px[a, q] + ey[a] * Py[a, q]
                if mv:
                    for e in range(nd):
                        for f in range(nd):
                            g -= pe[e, f] * qk[bb, f, q]
                Sm[a, q] = g
            v = ex[a] * Px[a, nS] + ey[a] * Py[a, nS]
            if mv:
                for e in range(nd):
                    for f in range(nd):
                        v += pe[e, f] * qk[bb, f, nS]
            rhs[a] -= v
        ok_, u = _small_solve(Sm, rhs)
        if not ok_:
            return False, x
    else:
        u = np.empty(0)
    # Forces of the full points and the LCP variables.
    for r in range(nF):
        Fx_ = Zx[r, nS]
        Fy_ = Zy[r, nS]
        for q in range(nS):
            Fx_ -= Zx[r, q] * u[q]
            Fy_ -= Zy[r, q] * u[q]
        i = Fl[r]
        lN = m[i, 0] * Fx_ + m[i, 1] * Fy_
        lT = t[i, 0] * Fx_ + t[i, 1] * Fy_
        x[posN[i]] = lN
        x[nN + posH[i]] = lT + mu0[i] * lN
    for q in range(nS):
        i = Sl[q]
        if typ[i] == 2:
            x[posN[i]] = u[q]
            if posH[i] >= 0 and basis[nN + posH[i]]:
                x[nN + posH[i]] = 2.0 * mu0[i] * u[q]
        else:
            x[nN + posH[i]] = u[q]
    # kappa_2 of the saturated points: their kappa_1 row, A x + b with kappa_2 = 0 so far
    # (A_rq x_q = Am_rq (x_q / dsc_q) / dsc_r).
    nr = nN + nH
    xd = np.empty(nr)
    for q in range(nr):  # kappa_2 entries of x are still zero
        xd[q] = x[q] / dsc[q]
    for i in range(n):
        if posH[i] >= 0 and basis[nN + nH + posH[i]]:
            row = nN + posH[i]
            Ar = Am[row]
            s = 0.0
            for q in range(nr):
                s += Ar[q] * xd[q]
            x[nN + nH + posH[i]] = -(b[row] + s / dsc[row])
    return True, x
