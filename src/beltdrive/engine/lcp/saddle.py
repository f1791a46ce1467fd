"""The basis systems of the impulse-level LCP of Moreau-Jean time stepping, solved through the
iteration matrix W instead of a dense factorisation of the Delassus block (issue 10).

In :func:`~beltdrive.engine.moreau.moreau_step` the LCP's mechanical block is the Delassus
matrix ``D = H^T W^-1 H + G Phi G^T`` (W the banded iteration matrix of the closed belt, H the
belt part of the contact directions, G the body-Jacobian rows, Phi the bodies' inverse-inertia
blocks), dense in the contact points.  A basis of the warm start fixes, point by point, which
impulses are unknown and which relative velocities vanish; instead of factorising ``D_FF`` (cubic in
the number of contact points) the same equations are solved as the saddle-point system

    [ W      -H_f    0  ] [dv]   [ 0  ]
    [ H_c^T   0     G_c ] [p ] = [-b_c]
    [ 0     -Phi G_f^T I ] [du]   [ 0  ]

(dv, du the velocity changes of the belt and of the bodies from the contact impulses p; the
columns ``H_f``, ``G_f`` the directions of the unknown impulses, the rows ``H_c``, ``G_c`` those
of the vanishing velocities).  The belt block is ordered along the belt, each point's unknowns
after the later node of its element, so that its envelope is W's band widened by the points and
the factorisation without pivoting (:func:`~beltdrive.engine.tangent.envelope_lu`) is linear in the
number of elements.  The loop is cut at a node that no point with unknowns touches: its 4
coordinates, with the bodies' velocity coordinates, form a border eliminated by a Schur
complement of their size, so that the band has no full rows.  Every solution is checked against the Delassus operator (the basis
rows' residual, :func:`saddle_matvec`); when a pivot vanishes or the check fails the caller
solves densely.

The Delassus matrix is not formed unless a dense solve needs it: ``A x + b`` is applied through
W's factor (:func:`saddle_matvec`, linear in the elements), and the dense block
(:func:`saddle_dense_block`: :func:`belt_delassus` and the bodies' part) is built at the first
dense use in a step and kept in the geometry's buffer.  The scaling of the LCP is therefore not
D's diagonal but that of the mass matrix's compliance (:func:`approximate_scaling`; W is M plus
terms of order h theta): the scaled matrix has a diagonal near one, not exactly one.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..constants import JIT
from ..tangent import envelope_lu, envelope_solve, envelope_solve_sorted

__all__ = ["SaddleGeometry", "saddle_basis_solve", "saddle_matvec", "saddle_dense_block", "belt_delassus",
           "approximate_scaling"]

_JIT = JIT


class SaddleGeometry(NamedTuple):
    """What :func:`saddle_basis_solve` needs besides the basis.

    The LCP: ``dsc``, ``b`` (unscaled), ``bs`` (scaled), ``ks`` (its structure,
    :func:`~beltdrive.engine.lcp.assemble.scaled_matvec`), ``maxabs_A``, the acceptance tolerance
    ``tol``; the cone ``mu`` (nc,) of each point (every point in I_N and I_H, unknowns ``[P_N,
    P_H01, kappa_2]``, ``P_T = P_H01 - mu P_N``).  The mechanics: ``W`` (2, nq, nq) the
    iteration matrix before its factorisation (lower triangle and transposed strict upper
    triangle in the envelope ``first``, :func:`~beltdrive.engine.tangent.iteration_matrix_into`),
    ``LU`` (2, nq, nq) its factor (:func:`~beltdrive.engine.tangent.envelope_lu`),
    ``conn`` the elements' nodes, ``elem`` (nc,) each point's element, ``hiN``, ``hvN``, ``hiT``,
    ``hvT`` (nc, 8) the belt part of its normal and tangential columns
    (:func:`~beltdrive.engine.moreau.point_columns`), ``kb`` (nc,) its body, ``GN``, ``GT`` (nc, nd)
    its body-Jacobian rows, ``Phi`` (nbody, nd, nd) the inverse-inertia blocks (zero on prescribed
    coordinates).  ``K`` (2 na^2,): the work buffer of the saddle system's factor (na >= nq + 2 nc
    unknowns; only the envelope of its two na x na triangles is written); ``Abuf`` (2 nc, 2 nc) the dense mechanical block once built
    (``have_A[0]``: built in this step; :func:`saddle_dense_block`)."""

    dsc: np.ndarray
    b: np.ndarray
    bs: np.ndarray
    ks: tuple
    maxabs_A: float
    tol: float
    mu: np.ndarray
    W: np.ndarray
    LU: np.ndarray
    first: np.ndarray
    conn: np.ndarray
    elem: np.ndarray
    hiN: np.ndarray
    hvN: np.ndarray
    hiT: np.ndarray
    hvT: np.ndarray
    kb: np.ndarray
    GN: np.ndarray
    GT: np.ndarray
    Phi: np.ndarray
    K: np.ndarray
    Abuf: np.ndarray
    have_A: np.ndarray


@njit(**_JIT)
def saddle_basis_solve(basis, geo):
    """x (unscaled) of the basis system ``A_FF x_F = -b_F`` of the Moreau-Jean LCP, through the
    saddle-point system of the module notes.

    Per point i (basis over ``[P_N, P_H01, kappa_2]``; a basic kappa_2 with a non-basic
    P_H01 is not a repaired basis: not solved here): P_N and P_H01 basic, kappa_2 not (stick):
    unknowns P_N, P_T, equations U_N = U_T = 0 (in the LCP's rows, ``b + D P = 0``); P_N basic
    otherwise: P_T = kap P_N with kap = -mu (P_H01 = 0) or +mu (kappa_2 basic: P_H01 = 2 mu P_N),
    equation U_N = 0; P_N not basic: P_T unknown with U_T = 0 (P_H01 basic, kappa_2 not) or
    zero.  kappa_2, where basic, is ``-(b_T + (D P)_T)``.  Returns ``(ok, x, y)``: x unscaled, y
    the scaled ``As x_s + bs`` of :func:`saddle_matvec`; ok false: a zero pivot, or the basis
    rows' residual above ``tol`` (the scale of the warm start's check): use the dense solve."""
    dsc = geo.dsc
    b = geo.b
    bs = geo.bs
    maxabs_A = geo.maxabs_A
    tol = geo.tol
    mu = geo.mu
    W = geo.W
    first = geo.first
    conn = geo.conn
    elem = geo.elem
    hiN = geo.hiN
    hvN = geo.hvN
    hiT = geo.hiT
    hvT = geo.hvT
    kb = geo.kb
    GN = geo.GN
    GT = geo.GT
    Phi = geo.Phi
    K = geo.K
    nc = mu.shape[0]
    size = 3 * nc
    nq = W.shape[1]
    nn = nq // 4
    nd = GN.shape[1]
    nbody = Phi.shape[0]
    x = np.zeros(size)
    # the unknowns of each point: P_N (force direction n + kap t) where typ is 1 or 2, P_T
    # (force direction t) where typ is 1 or 3; typ 1 stick, 2 normal only, 3 tangential only,
    # 0 / 4 none
    typ = np.zeros(nc, dtype=np.int64)
    kap = np.zeros(nc)
    for i in range(nc):
        bn = basis[i]
        bh = basis[nc + i]
        bk = basis[2 * nc + i]
        if bk and not bh:
            return False, x, x
        if bn and bh and not bk:
            typ[i] = 1
        elif bn:
            typ[i] = 2
            kap[i] = mu[i] if bk else -mu[i]
        elif bh and not bk:
            typ[i] = 3
        elif bh and bk:
            typ[i] = 4
    # the cut: a node c that no element with unknowns touches (else node 0); its 4 dofs join
    # the border, the other nodes form a path c + 1, ..., c - 1 (W banded along it, no closure)
    touched = np.zeros(nn, dtype=np.bool_)
    for i in range(nc):
        if typ[i] == 1 or typ[i] == 2 or typ[i] == 3:
            touched[conn[elem[i], 0]] = True
            touched[conn[elem[i], 1]] = True
    cut = 0
    for k in range(nn):
        if not touched[k]:
            cut = k
            break
    rank = np.empty(nn, dtype=np.int64)  # position of a node along the path (-1: the cut)
    for k in range(nn):
        rank[k] = (k - cut - 1) % nn
    rank[cut] = -1
    # each point's unknowns after the later (along the path) of its element's nodes in the band
    bucket = np.full(nc, -1, dtype=np.int64)
    cnt = np.zeros(nn, dtype=np.int64)
    for i in range(nc):
        if typ[i] == 1 or typ[i] == 2 or typ[i] == 3:
            e = elem[i]
            ka = conn[e, 0]
            kb_ = conn[e, 1]
            k = ka if rank[ka] > rank[kb_] else kb_
            bucket[i] = k
            cnt[k] += 2 if typ[i] == 1 else 1
    pos_node = np.full(nn, -1, dtype=np.int64)
    nxt = np.empty(nn, dtype=np.int64)
    a = 0
    for rr in range(nn - 1):
        k = (cut + 1 + rr) % nn
        pos_node[k] = a
        nxt[k] = a + 4
        a += 4 + cnt[k]
    na = a
    if 2 * na * na > K.shape[0]:
        return False, x, x
    posN = np.full(nc, -1, dtype=np.int64)
    posT = np.full(nc, -1, dtype=np.int64)
    for i in range(nc):
        k = bucket[i]
        if k < 0:
            continue
        if typ[i] != 3:
            posN[i] = nxt[k]
            nxt[k] += 1
        if typ[i] != 2:
            posT[i] = nxt[k]
            nxt[k] += 1
    # the border: the cut's 4 dofs, then the coordinates of the bodies that carry unknowns and
    # have a free coordinate (a body whose coordinates are all prescribed does not move: du = 0)
    movable = np.zeros(nbody, dtype=np.bool_)
    for bb in range(nbody):
        for d in range(nd):
            for f in range(nd):
                if Phi[bb, d, f] != 0.0:
                    movable[bb] = True
    bpos = np.full(nbody, -1, dtype=np.int64)
    nbt = 4
    for i in range(nc):
        if bucket[i] >= 0 and movable[kb[i]] and bpos[kb[i]] < 0:
            bpos[kb[i]] = nbt
            nbt += nd
    Lo = K[:na * na].reshape((na, na))  # the factor's triangles, in the buffer's first 2 na^2 values
    Up = K[na * na:2 * na * na].reshape((na, na))
    fa = np.empty(na, dtype=np.int64)
    # the band's envelope: a node's rows from the first dof of its neighbours along the path
    nfirst = pos_node.copy()
    for e in range(conn.shape[0]):
        ka = conn[e, 0]
        kb_ = conn[e, 1]
        if ka == cut or kb_ == cut:
            continue
        lo_ = min(pos_node[ka], pos_node[kb_])
        nfirst[ka] = min(nfirst[ka], lo_)
        nfirst[kb_] = min(nfirst[kb_], lo_)
    for k in range(nn):
        if k == cut:
            continue
        for d in range(4):
            r = pos_node[k] + d
            fa[r] = nfirst[k]
    for i in range(nc):
        if bucket[i] < 0:
            continue
        e = elem[i]
        lo_ = na
        for kk in (conn[e, 0], conn[e, 1]):
            if kk != cut:
                lo_ = min(lo_, pos_node[kk])
        if posN[i] >= 0:
            fa[posN[i]] = lo_
        if posT[i] >= 0:
            fa[posT[i]] = lo_
    for r in range(na):
        for c in range(fa[r], r + 1):
            Lo[r, c] = 0.0
        for c in range(fa[r], r):
            Up[r, c] = 0.0
    B = np.zeros((na, 1 + nbt))  # [rhs, K12]: the band's right-hand side and border columns
    K21 = np.zeros((nbt, na))
    K22 = np.zeros((nbt, nbt))
    for d in range(nbt - 4):
        K22[4 + d, 4 + d] = 1.0
    # W, entry by entry from its triangles (A[g, gg] = W[0, g, gg], A[gg, g] = W[1, g, gg])
    for g in range(nq):
        kg = g // 4
        for gg in range(first[g], g + 1):
            kk = gg // 4
            agl = W[0, g, gg]
            agu = W[1, g, gg] if gg < g else agl
            if kg == cut and kk == cut:
                K22[g % 4, gg % 4] = agl
                K22[gg % 4, g % 4] = agu
            elif kg == cut:
                c = pos_node[kk] + gg % 4
                K21[g % 4, c] = agl
                B[c, 1 + g % 4] = agu
            elif kk == cut:
                r = pos_node[kg] + g % 4
                B[r, 1 + gg % 4] = agl
                K21[gg % 4, r] = agu
            else:
                r = pos_node[kg] + g % 4
                c = pos_node[kk] + gg % 4
                if c <= r:
                    Lo[r, c] = agl
                    if c < r:
                        Up[r, c] = agu
                else:
                    Lo[c, r] = agu
                    Up[c, r] = agl
    # the points' rows (vanishing velocity) and columns (unknown impulse)
    for i in range(nc):
        if bucket[i] < 0:
            continue
        o = bpos[kb[i]]
        bb = kb[i]
        for s_ in range(2):
            r = posN[i] if s_ == 0 else posT[i]
            if r < 0:
                continue
            B[r, 0] = -b[i] if s_ == 0 else -b[nc + i]
            for j in range(8):
                g = hiN[i, j]  # hiT holds the same dofs
                row_w = hvN[i, j] if s_ == 0 else hvT[i, j]
                col_w = -(hvN[i, j] + kap[i] * hvT[i, j]) if s_ == 0 else -hvT[i, j]
                if g // 4 == cut:
                    B[r, 1 + g % 4] += row_w
                    K21[g % 4, r] += col_w
                else:
                    c = pos_node[g // 4] + g % 4
                    Lo[r, c] += row_w
                    Up[r, c] += col_w
            if o < 0:
                continue
            for d in range(nd):
                B[r, 1 + o + d] = GN[i, d] if s_ == 0 else GT[i, d]
                sf = 0.0
                for f in range(nd):
                    gf = GN[i, f] + kap[i] * GT[i, f] if s_ == 0 else GT[i, f]
                    sf += Phi[bb, d, f] * gf
                K21[o + d, r] = -sf
    if not envelope_lu(Lo, Up, fa):
        return False, x, x
    envelope_solve(Lo, Up, fa, B)
    # the border: (K22 - K21 Z1) xb = -K21 Z0, then z = Z0 - Z1 xb
    S = K22.copy()
    rhs = np.zeros(nbt)
    for r in range(nbt):
        for c in range(na):
            w = K21[r, c]
            if w != 0.0:
                rhs[r] -= w * B[c, 0]
                for q in range(nbt):
                    S[r, q] -= w * B[c, 1 + q]
    try:
        xb = np.linalg.solve(S, rhs)
    except Exception:  # singular border: the dense solve
        return False, x, x
    for r in range(na):
        s = 0.0
        for q in range(nbt):
            s += B[r, 1 + q] * xb[q]
        B[r, 0] -= s
    # the impulses, then kappa_2 = -(b_T + dU_T) where basic
    for i in range(nc):
        pN = B[posN[i], 0] if posN[i] >= 0 else 0.0
        if posT[i] >= 0:
            pT = B[posT[i], 0]
        else:
            pT = kap[i] * pN
        x[i] = pN
        if basis[nc + i]:
            x[nc + i] = pT + mu[i] * pN
        if basis[2 * nc + i]:
            dU = 0.0
            for j in range(8):
                g = hiT[i, j]
                dvg = xb[g % 4] if g // 4 == cut else B[pos_node[g // 4] + g % 4, 0]
                dU += hvT[i, j] * dvg
            o = bpos[kb[i]]
            if o >= 0:
                for d in range(nd):
                    dU += GT[i, d] * xb[o + d]
            x[2 * nc + i] = -(b[nc + i] + dU)
    # the check: the basis rows of A x + b (through W's factor) vanish
    xs = x / dsc
    for r in range(size):
        if not np.isfinite(xs[r]):
            return False, x, x
    y = saddle_matvec(geo, xs)
    sx = 1.0
    mb = 0.0
    for r in range(size):
        sx = max(sx, abs(xs[r]))
        mb = max(mb, abs(bs[r]))
    scale = 1.0 + mb + maxabs_A * sx
    for r in range(size):
        if basis[r] and abs(y[r]) > tol * scale:
            return False, x, x
    return True, x, y


@njit(**_JIT)
def saddle_matvec(geo, xs):
    """``As xs + bs`` of the scaled LCP without its matrix: the impulses ``P_N = x_N``,
    ``P_T = x_H - mu x_N`` (unscaled, ``x = dsc xs``) moved to the belt's coordinates (H P) and
    the bodies' (``Phi G^T P``), the belt's velocity change ``W^-1 H P`` by W's factor, the
    relative velocities' change ``H^T dv + G du`` at the points: ``y_N = b_N + dU_N``,
    ``y_H = b_T + dU_T + kappa_2``, ``y_K = 2 mu P_N - P_H01`` (+ b_K), scaled by dsc."""
    dsc = geo.dsc
    b = geo.b
    mu = geo.mu
    hiN = geo.hiN
    hvN = geo.hvN
    hvT = geo.hvT
    kb = geo.kb
    GN = geo.GN
    GT = geo.GT
    Phi = geo.Phi
    nc = mu.shape[0]
    nq = geo.first.shape[0]
    nd = GN.shape[1]
    x = xs * dsc
    dv = np.zeros((nq, 1))
    Q = np.zeros((Phi.shape[0], nd))
    for i in range(nc):
        pN = x[i]
        pT = x[nc + i] - mu[i] * pN
        if pN == 0.0 and pT == 0.0:
            continue
        for j in range(8):
            dv[hiN[i, j], 0] += hvN[i, j] * pN + hvT[i, j] * pT
        for d in range(nd):
            Q[kb[i], d] += GN[i, d] * pN + GT[i, d] * pT
    envelope_solve(geo.LU[0], geo.LU[1], geo.first, dv)
    du = np.zeros((Phi.shape[0], nd))
    for bb in range(Phi.shape[0]):
        for d in range(nd):
            s = 0.0
            for f in range(nd):
                s += Phi[bb, d, f] * Q[bb, f]
            du[bb, d] = s
    y = np.empty(3 * nc)
    for i in range(nc):
        uN = 0.0
        uT = 0.0
        for j in range(8):
            w = dv[hiN[i, j], 0]
            uN += hvN[i, j] * w
            uT += hvT[i, j] * w
        for d in range(nd):
            uN += GN[i, d] * du[kb[i], d]
            uT += GT[i, d] * du[kb[i], d]
        y[i] = dsc[i] * (b[i] + uN)
        y[nc + i] = dsc[nc + i] * (b[nc + i] + uT + x[2 * nc + i])
        y[2 * nc + i] = dsc[2 * nc + i] * (b[2 * nc + i] + 2.0 * mu[i] * x[i] - x[nc + i])
    return y


@njit(**_JIT)
def belt_delassus(Lo, Up, first, hi, hv):
    """The belt's part ``D = H^T W^-1 H`` (n, n) of the Delassus matrix, for the columns of H
    given by their nodal dofs ``hi`` and weights ``hv`` (n, 8)
    (:func:`~beltdrive.engine.moreau.point_columns`) and the factor ``(Lo, Up)`` of W in its
    envelope ``first`` (:func:`~beltdrive.engine.tangent.envelope_lu`).

    The columns of H are solved in the order of their first nonzero row, so that the forward
    substitution skips the rows above it
    (:func:`~beltdrive.engine.tangent.envelope_solve_sorted`); row r of D is
    ``sum_a hv[r, a] (W^-1 H)[hi[r, a], :]``, summed over a in turn (the same sums as entry by
    entry)."""
    nq = Lo.shape[0]
    n = hi.shape[0]
    start = np.empty(n, dtype=np.int64)
    for c in range(n):
        s = hi[c, 0]
        for a in range(1, 8):
            s = min(s, hi[c, a])
        start[c] = s
    order = np.argsort(start, kind="mergesort")
    WH = np.zeros((nq, n))  # column j: column order[j] of H, then of W^-1 H
    st = np.empty(n, dtype=np.int64)
    for j in range(n):
        c = order[j]
        st[j] = start[c]
        for a in range(8):
            WH[hi[c, a], j] += hv[c, a]
    envelope_solve_sorted(Lo, Up, first, WH, st)
    D = np.empty((n, n))
    row = np.empty(n)
    for r in range(n):
        row[:] = 0.0
        for a in range(8):
            w = hv[r, a]
            k = hi[r, a]
            for j in range(n):
                row[j] += w * WH[k, j]
        for j in range(n):
            D[r, order[j]] = row[j]
    return D


@njit(**_JIT)
def approximate_scaling(cc, idx, kb, GN, GT, Phi, nc):
    """The scaling of the impulse LCP (3 nc,): ``1 / sqrt(c_pp + G_r Phi G_r^T)`` on the normal
    and tangential rows of point p (c the mass matrix's compliance, the bodies' part exact), 1 on
    the friction-cone rows.  It is the diagonal of the Delassus matrix with M in place of W
    (module notes)."""
    nd = GN.shape[1]
    dsc = np.ones(3 * nc)
    for i in range(nc):
        c = cc[idx[i], idx[i]]
        sN = 0.0
        sT = 0.0
        for d in range(nd):
            for f in range(nd):
                sN += GN[i, d] * Phi[kb[i], d, f] * GN[i, f]
                sT += GT[i, d] * Phi[kb[i], d, f] * GT[i, f]
        dsc[i] = 1.0 / np.sqrt(c + sN)
        dsc[nc + i] = 1.0 / np.sqrt(c + sT)
    return dsc


@njit(**_JIT)
def saddle_dense_block(geo):
    """The scaled mechanical block ``Am`` (2 nc, 2 nc) of the LCP, ``A = D T`` with T the map from
    ``[P_N, P_H01]`` to ``[P_N, P_T]`` and D the Delassus matrix (:func:`belt_delassus` plus
    ``G_r Phi_b G_c^T`` for two rows on the same body b); built at the first call in a step,
    then read from ``geo.Abuf``."""
    if geo.have_A[0]:
        return geo.Abuf
    mu = geo.mu
    nc = mu.shape[0]
    n2 = 2 * nc
    nd = geo.GN.shape[1]
    hi = np.empty((n2, 8), dtype=np.int64)
    hv = np.empty((n2, 8))
    for i in range(nc):
        for a in range(8):
            hi[i, a] = geo.hiN[i, a]
            hv[i, a] = geo.hvN[i, a]
            hi[nc + i, a] = geo.hiT[i, a]
            hv[nc + i, a] = geo.hvT[i, a]
    D = belt_delassus(geo.LU[0], geo.LU[1], geo.first, hi, hv)
    for r in range(n2):
        br = geo.kb[r % nc]
        Gr = geo.GN[r] if r < nc else geo.GT[r - nc]
        for c in range(n2):
            if geo.kb[c % nc] != br:
                continue
            Gc = geo.GN[c] if c < nc else geo.GT[c - nc]
            s = 0.0
            for d in range(nd):
                for f in range(nd):
                    s += Gr[d] * geo.Phi[br, d, f] * Gc[f]
            D[r, c] += s
    dsc = geo.dsc
    Am = geo.Abuf
    for rr in range(n2):
        for c in range(nc):
            Am[rr, c] = (D[rr, c] - D[rr, nc + c] * mu[c]) * dsc[rr] * dsc[c]
            Am[rr, nc + c] = D[rr, nc + c] * dsc[rr] * dsc[nc + c]
    geo.have_A[0] = True
    return Am
