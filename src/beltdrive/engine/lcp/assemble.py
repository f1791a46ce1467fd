"""Contact sets and the LCP of Eqs. (36)-(39), assembled from the constant point compliance.

Every entry of the LCP's mechanical block is ``c_pq (d_r . f_q) + [same body] G_r M_b^-1 F_q^T``:
the compliance ``c_pq`` of the two material points times the dot product of the row direction and
the force direction, plus, where both points lie on the same body b, its body-Jacobian rows
(:class:`~beltdrive.engine.contact.Kinematics` ``GN``, ``GT``) through the body's inverse-inertia
block (:func:`~beltdrive.engine.bodies.minv_times`; zero for prescribed coordinates): the
Delassus matrix ``W^T M^-1 W``, its friction columns combined.  Nothing here knows which kind of
body a point lies on.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..bodies import minv_times
from ..constants import ABS_MASK, JIT

__all__ = ["ContactSets", "ScaledLCP", "lcp_assemble", "full_scaled", "scaled_submatrix", "scaled_matvec"]

_JIT = JIT
_ABS_MASK = ABS_MASK


class ContactSets(NamedTuple):
    """The sets of Eq. (28) over the closed active points: impact ``iS`` (penalty force
    ``lamS``), continuous ``iN``, possibly sticking ``iH`` (``stick``); ``sgn`` the sign of the
    relative tangential velocity; ``mu``, ``mu0`` the friction of each point's pulley."""

    iS: np.ndarray
    iN: np.ndarray
    iH: np.ndarray
    impact: np.ndarray
    lamS: np.ndarray
    stick: np.ndarray
    sgn: np.ndarray
    mu: np.ndarray
    mu0: np.ndarray


class ScaledLCP(NamedTuple):
    """The scaled LCP ``As x + bs`` (``b`` unscaled, ``dsc`` the scaling, ``Am`` the mechanical
    block of As, ``ks`` the structure of the rest, ``maxabs_As`` max |As|) and the warm start's
    guess of its basis."""

    b: np.ndarray
    dsc: np.ndarray
    Am: np.ndarray
    bs: np.ndarray
    guess: np.ndarray
    maxabs_As: float
    ks: tuple


@njit(**_JIT)
def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 * x  # 0 (or nan)


@njit(**_JIT)
def _maxabs_block(M):
    """max |M_ij| (nan if M holds one; M C-contiguous).  Computed on the bit patterns: with the
    sign bit cleared, the order of non-negative IEEE doubles is the order of their bits as
    unsigned integers (and a NaN's bits exceed those of inf), and an integer maximum
    vectorises, where a floating-point one (NaN semantics) does not.  Exact."""
    bits = M.ravel().view(np.uint64)
    top = np.uint64(0)
    for i in range(bits.shape[0]):
        u = bits[i] & _ABS_MASK
        if u > top:
            top = u
    out = np.empty(1, dtype=np.uint64)
    out[0] = top
    return out.view(np.float64)[0]


@njit(**_JIT)
def full_scaled(Am, dsc, ks):
    """The whole scaled LCP matrix As from its mechanical block (for Lemke and dense solves):
    kappa_1 rows carry +1 in their kappa_2 column, lambda_H02 rows 2 mu0 in the lambda_N column
    (points of I_N) and -1 in the lambda_H01 column, all scaled symmetrically by dsc
    (:func:`scaled_submatrix` of all indices)."""
    nN, nH, _hpos, _mu0H = ks
    return scaled_submatrix(Am, dsc, ks, np.arange(nN + 2 * nH))


@njit(**_JIT)
def scaled_submatrix(Am, dsc, ks, F):
    """The rows and columns ``F`` (distinct indices) of the scaled LCP matrix As of
    :func:`full_scaled` (a basis block ``As_FF``), from its mechanical block ``Am`` and the
    constant friction-cone entries, without forming As."""
    nN, nH, hpos, mu0H = ks
    nr = nN + nH
    size = nr + nH
    nf = F.shape[0]
    pos = np.full(size, -1, dtype=np.int64)  # the place of each index in F
    for r in range(nf):
        pos[F[r]] = r
    A = np.zeros((nf, nf))
    for r in range(nf):
        fr = F[r]
        if fr < nr:
            for q in range(nf):
                fq = F[q]
                if fq < nr:
                    A[r, q] = Am[fr, fq]
    for r in range(nH):
        pk = pos[nr + r]  # kappa_2's column and lambda_H02's row
        pt = pos[nN + r]  # lambda_H01's
        if pk >= 0 and pt >= 0:
            A[pt, pk] = dsc[nN + r] * 1.0 * dsc[nr + r]
            A[pk, pt] = dsc[nr + r] * -1.0 * dsc[nN + r]
        if pk >= 0 and hpos[r] >= 0 and pos[hpos[r]] >= 0:
            A[pk, pos[hpos[r]]] = dsc[nr + r] * (2.0 * mu0H[r]) * dsc[hpos[r]]
    return A


@njit(**_JIT)
def scaled_matvec(Am, x, bs, dsc, ks):
    """``As x + bs`` from the mechanical block and the constant rows and columns."""
    nN, nH, hpos, mu0H = ks
    nr = nN + nH
    y = np.empty(nr + nH)
    ym = Am @ x[:nr]
    for r in range(nr):
        y[r] = ym[r] + bs[r]
    for r in range(nH):
        y[nN + r] += (dsc[nN + r] * dsc[nr + r]) * x[nr + r]
        v = bs[nr + r] - (dsc[nr + r] * dsc[nN + r]) * x[nN + r]
        if hpos[r] >= 0:
            v += (dsc[nr + r] * (2.0 * mu0H[r]) * dsc[hpos[r]]) * x[hpos[r]]
        y[nr + r] = v
    return y


@njit(inline="always", **_JIT)
def lcp_assemble(kin, hE, h_b, contact, pulleys, bodies, bstate, data):
    """Contact sets (Eq. 28), penalty forces (Eq. 29) and the LCP of Eqs. (36)-(39), scaled.

    ``kin``: the :class:`~beltdrive.engine.contact.Kinematics` of the closed active points;
    ``hE`` (n, 8): the free accelerations gathered per element, ``h_b`` the body coordinates';
    ``bodies``, ``bstate``: the bodies' declaration and state (inverse inertia).  The
    compliance gathered for the current rows is cached in ``data`` (``gkey``, ``gbuf``), valid
    while the rows do not change; the guessed basis comes from the warm-start memory of ``data``.

    The LCP (in these signs)::

        x = [lambda_N, lambda_H01, kappa_2],   y = [gN_ddot, kappa_1, lambda_H02]
        lambda_H01 = mu0 lambda_N + lambda_H,  lambda_H02 = mu0 lambda_N - lambda_H
        gT_ddot = kappa_1 - kappa_2

    rows of I_N and I_H carry the velocity relaxation ``g_ddot + g_dot / tau`` (``inv_tau`` = 0:
    the paper's ``g_ddot``).  The normal and tangential blocks are scaled symmetrically to unit
    diagonal.  Neither the unscaled matrix (``A = As / (dsc dsc^T)``) nor the constant
    friction-cone rows and columns of As are formed: ``Am`` is the block of the normal and
    tangential rows and columns, ``ks = (nN, nH, hpos, mu0H)`` describes the rest
    (:func:`full_scaled`).  Returns ``(ContactSets, ScaledLCP)``.
    """
    idx = kin.idx
    kk = kin.pulley
    kb = kin.body
    gN = kin.gN
    gN_dot = kin.gN_dot
    gT_dot = kin.gT_dot
    m = kin.m
    t = kin.t
    GN = kin.GN
    GT = kin.GT
    wN = kin.wN
    wT = kin.wT
    elem = contact.elem
    S4 = contact.S4
    cc = contact.cc
    Kp = contact.Kp
    Cp = contact.Cp
    tol_N = contact.tol_N
    tol_T = contact.tol_T
    inv_tau = contact.inv_tau
    free = bodies.free
    dof0 = bodies.dof0
    ndof = bodies.ndof
    nbody = free.shape[0]
    nd = free.shape[1]
    mu_p = pulleys.mu
    mu0_p = pulleys.mu0
    memN = data.memN
    memH = data.memH
    memK = data.memK
    gkey = data.gkey
    gbuf = data.gbuf
    n = idx.shape[0]
    mu = np.empty(n)
    mu0 = np.empty(n)
    impact = np.empty(n, dtype=np.bool_)
    stick = np.empty(n, dtype=np.bool_)
    lamS = np.empty(n)
    sgn = np.empty(n)
    nS = 0
    nH = 0
    for i in range(n):
        k = kk[i]
        mu[i] = mu_p[k]
        mu0[i] = mu0_p[k]
        imp = abs(gN_dot[i]) > tol_N
        impact[i] = imp
        if imp:
            nS += 1
            lamS[i] = max(0.0, -Kp * gN[i] - Cp * gN_dot[i])  # branch: impact
        else:
            lamS[i] = 0.0
        st = (abs(gT_dot[i]) <= tol_T) and ((not imp) or (lamS[i] > 0.0))
        stick[i] = st
        if st:
            nH += 1
        sgn[i] = _sign(gT_dot[i])
    nN = n - nS
    iS = np.empty(nS, dtype=np.int64)
    iN = np.empty(nN, dtype=np.int64)
    iH = np.empty(nH, dtype=np.int64)
    a_ = 0
    b_ = 0
    c_ = 0
    for i in range(n):
        if impact[i]:
            iS[a_] = i
            a_ += 1
        else:
            iN[b_] = i
            b_ += 1
        if stick[i]:
            iH[c_] = i
            c_ += 1
    posN = np.full(n, -1, dtype=np.int64)
    posH = np.full(n, -1, dtype=np.int64)
    for r in range(nN):
        posN[iN[r]] = r
    for r in range(nH):
        posH[iH[r]] = r
    # Column coefficient of lambda_N: sliding friction, or -mu0 for possibly sticking points
    # (W_N + W_GN mu_GN - mu0 W_H); the same for the known impact forces.
    coefp = np.empty(n)
    for i in range(n):
        coefp[i] = -mu0[i] if stick[i] else -mu[i] * sgn[i]
    coef = np.empty(nN)
    for r in range(nN):
        coef[r] = coefp[iN[r]]
    size = nN + 2 * nH
    nr = nN + nH
    # Rows (normal rows of iN, tangential rows of iH) and columns (lambda_N of iN along the force
    # direction m + coef t, lambda_H01 of iH along t) of the mechanical block: every entry is
    # c_pq (d_r . f_q) + [same body] (M^-1 G_r) . F_q (the Delassus matrix, its friction columns
    # combined), with the directions and body terms gathered first so that the loop over the
    # entries has no branches.
    movable = np.zeros(nbody, dtype=np.bool_)  # bodies with a free coordinate
    for bb in range(nbody):
        for d in range(nd):
            if free[bb, d]:
                movable[bb] = True
    rp = np.empty(nr, dtype=np.int64)  # material point of the row / column
    rk = np.empty(nr, dtype=np.int64)  # body (-1: prescribed, no body term)
    dx = np.empty(nr)
    dy = np.empty(nr)
    ga = np.zeros((nr, nd))  # M^-1 G of the row
    fx = np.empty(nr)
    fy = np.empty(nr)
    fa = np.zeros((nr, nd))  # G of the column (force direction)
    for r in range(nr):
        if r < nN:
            i = iN[r]
            dx[r] = m[i, 0]
            dy[r] = m[i, 1]
            G_r = GN[i]
            cf = coefp[i]
            fx[r] = m[i, 0] + cf * t[i, 0]
            fy[r] = m[i, 1] + cf * t[i, 1]
            for d in range(nd):
                fa[r, d] = GN[i, d] + cf * GT[i, d]
        else:
            i = iH[r - nN]
            dx[r] = t[i, 0]
            dy[r] = t[i, 1]
            G_r = GT[i]
            fx[r] = t[i, 0]
            fy[r] = t[i, 1]
            for d in range(nd):
                fa[r, d] = GT[i, d]
        rp[r] = idx[i]
        bb = kb[i]
        if movable[bb]:
            rk[r] = bb
            minv_times(bodies, bstate, bb, G_r, ga[r])  # branch: free-body-delassus
        else:
            rk[r] = -1
    # Only the mechanical block of the scaled matrix is stored (Am, nr x nr): the friction-cone
    # rows and columns hold constants (see :func:`full_scaled`, :func:`scaled_matvec`).
    Am = np.empty((nr, nr))
    dsc = np.ones(size)
    for r in range(nr):
        v = cc[rp[r], rp[r]] * (dx[r] * fx[r] + dy[r] * fy[r]) + ga[r, 0] * fa[r, 0]
        for d in range(1, nd):
            v += ga[r, d] * fa[r, d]
        dsc[r] = 1.0 / math.sqrt(max(v, 1e-300))
    mx = 0.0
    hit = gkey[0] == nr
    if hit:
        for r in range(nr):
            if gkey[1 + r] != rp[r]:
                hit = False
                break
    Cg = gbuf[:nr * nr].reshape((nr, nr))
    if not hit:
        for r in range(nr):
            crow = cc[rp[r]]
            for q in range(nr):
                Cg[r, q] = crow[rp[q]]
            gkey[1 + r] = rp[r]
        gkey[0] = nr
    # columns and rows pre-scaled: As_rq = c_pq (dx_r' fx_q' + dy_r' fy_q') + ga_r' fa_q' (primes: times
    # dsc), three products and two sums per entry
    fxs = np.empty(nr)
    fys = np.empty(nr)
    for q in range(nr):
        fxs[q] = fx[q] * dsc[q]
        fys[q] = fy[q] * dsc[q]
    faks = np.zeros((nbody, nd, nr))  # column body terms of the points on each body, pre-scaled
    for q in range(nr):
        if rk[q] >= 0:
            for d in range(nd):
                faks[rk[q], d, q] = fa[q, d] * dsc[q]
    for r in range(nr):
        cq = Cg[r]
        sr = dsc[r]
        dxr = dx[r] * sr
        dyr = dy[r] * sr
        Asr = Am[r]
        if rk[r] >= 0:
            gar = ga[r, 0] * sr
            fk = faks[rk[r], 0]
            for q in range(nr):
                Asr[q] = cq[q] * (dxr * fxs[q] + dyr * fys[q]) + gar * fk[q]
            for d in range(1, nd):
                gar = ga[r, d] * sr
                fk = faks[rk[r], d]
                for q in range(nr):
                    Asr[q] += gar * fk[q]
        else:
            for q in range(nr):
                Asr[q] = cq[q] * (dxr * fxs[q] + dyr * fys[q])
    mx = max(mx, _maxabs_block(Am))
    # Known impact forces: rows times the compliance towards them, along m + coefS t.
    bimp = np.zeros(nr)
    sa = np.empty(nd)
    for q in range(nS):
        jq = iS[q]
        cf = coefp[jq]
        sx = m[jq, 0] + cf * t[jq, 0]
        sy = m[jq, 1] + cf * t[jq, 1]
        for d in range(nd):
            sa[d] = GN[jq, d] + cf * GT[jq, d]
        pq = idx[jq]
        kq = kb[jq]
        lq = lamS[jq]
        ccq = cc[pq]  # c is exactly symmetric: the row of pq instead of its column (cache lines)
        for r in range(nr):
            v = ccq[rp[r]] * (dx[r] * sx + dy[r] * sy)
            if rk[r] >= 0 and rk[r] == kq:
                for d in range(nd):
                    v += ga[r, d] * sa[d]
            bimp[r] += v * lq
    bimpN = np.zeros(n)
    bimpH = np.zeros(n)
    for r in range(nN):
        bimpN[iN[r]] = bimp[r]
    for r in range(nH):
        bimpH[iH[r]] = bimp[nN + r]
    hpos = np.empty(nH, dtype=np.int64)
    mu0H = np.empty(nH)
    for r in range(nH):
        i = iH[r]
        hpos[r] = posN[i]
        mu0H[r] = mu0[i]
        mx = max(mx, abs(dsc[nN + r]))  # the entries 1 (kappa_1 row) and -1 (lambda_H02 row), scaled
        if posN[i] >= 0:
            mx = max(mx, abs(2.0 * mu0[i] * dsc[posN[i]]))
    # Free relative accelerations W^T h + w, velocity relaxation, known impact forces.
    b = np.empty(size)
    for i in range(n):
        if posN[i] < 0 and posH[i] < 0:
            continue
        p = idx[i]
        j = elem[p]
        ax = 0.0
        ay = 0.0
        for q in range(4):
            s_ = S4[p, q]
            ax += s_ * hE[j, 2 * q]
            ay += s_ * hE[j, 2 * q + 1]
        o = dof0[kb[i]]
        nbd = ndof[kb[i]]
        if posN[i] >= 0:
            gh = GN[i, 0] * h_b[o]  # G h: the body's free accelerations along the row
            for d in range(1, nbd):
                gh += GN[i, d] * h_b[o + d]
            aN = (ax * m[i, 0] + ay * m[i, 1]) + gh + wN[i]
            b[posN[i]] = (aN + inv_tau * gN_dot[i]) + bimpN[i]
        if posH[i] >= 0:
            gh = GT[i, 0] * h_b[o]
            for d in range(1, nbd):
                gh += GT[i, d] * h_b[o + d]
            aT = (ax * t[i, 0] + ay * t[i, 1]) + gh + wT[i]
            b[nN + posH[i]] = (aT + inv_tau * gT_dot[i]) + bimpH[i]
            b[nN + nH + posH[i]] = 0.0 if posN[i] >= 0 else 2.0 * mu0[i] * lamS[i]
    bs = np.empty(size)
    for r in range(size):
        bs[r] = dsc[r] * b[r]
    guess = np.empty(size, dtype=np.bool_)
    for r in range(nN):
        guess[r] = memN[idx[iN[r]]]
    for r in range(nH):
        guess[nN + r] = memH[idx[iH[r]]]
        guess[nN + nH + r] = memK[idx[iH[r]]]
    ks = (nN, nH, hpos, mu0H)
    return (ContactSets(iS, iN, iH, impact, lamS, stick, sgn, mu, mu0),
            ScaledLCP(b, dsc, Am, bs, guess, mx, ks))
