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
of the vanishing velocities).  Every point has two unknowns (P_N, P_T) and two rows in it,
whatever the basis: a vanishing velocity, or a row that fixes the impulse (``P_N = 0``,
``P_T = 0``, or ``P_T = kap P_N`` on the cone's edge), so that the bases of a step differ only in
the rows of the points whose status changes.  The belt block is ordered along the belt, each
point's unknowns after the later node of its element, so that its envelope is W's band widened
by the points and the factorisation without pivoting
(:func:`~beltdrive.engine.tangent.envelope_lu`) is linear in the number of elements.  The loop is
cut at a node that no point's element touches: its 4 coordinates, with the bodies' velocity
coordinates, form a border eliminated by a Schur complement of their size, so that the band has
no full rows.  The first basis solved in a step is factorised; the later ones (the warm start's
pivoting and local search change a few points at a time) are solved from that factor by the
Sherman-Morrison-Woodbury formula over their changed rows, at the cost of a few solves with the
factor instead of a new factorisation.  Every solution is checked against the Delassus operator
(the basis rows' residual, :func:`saddle_matvec`); when a pivot vanishes or the check fails
(after an update: also from a fresh factor) the caller solves densely.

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

__all__ = ["SaddleGeometry", "SaddleFactor", "saddle_factor_buffers", "saddle_basis_solve", "saddle_matvec",
           "saddle_dense_block", "belt_delassus",
           "approximate_scaling"]

_JIT = JIT

#: rows changed against the step's factorised basis up to which a basis is solved by the
#: Sherman-Morrison-Woodbury update of that factor (beyond: a new factorisation; 8 until
#: 2026-12-24: at 160 elements 1.86 factorisations per step, with 16 1.05)
WOODBURY_MAX_ROWS = 16
#: columns ``A0^-1 e_r`` (the factorised system's inverse on the unit vector of a row r) kept per
#: step for the updates: the warm start's rounds change mostly the same rows, so each row's column
#: is solved once per factor (a full cache starts afresh)
WOODBURY_CACHE = 64


class SaddleFactor(NamedTuple):
    """The factorised saddle system of a step (:func:`saddle_basis_solve`), reused by the step's
    later bases through the Sherman-Morrison-Woodbury formula.

    ``info`` (5,) int: factorised (1) or not (0), the band's size ``na``, the border's ``nbt``,
    the cut node, the number of cached columns.  ``rowN``, ``rowT`` (nc,) int and ``kap`` (nc,): the row codes of the factorised
    basis (:func:`_row_codes`).  The layout: ``pos`` (nc,) each point's first slot (P_N; P_T at
    ``pos + 1``), ``pos_node`` (nn,) each node's first dof (-1: the cut), ``bpos`` (nbody,) a
    body's first border position (-1: none), ``fa`` the band's envelope.  Flat buffers, their
    first values used: ``Z`` (na, 1 + nbt) the band's inverse applied to [the right-hand side,
    the border columns], ``K21`` (nbt, na) the border rows, ``Sinv`` (nbt, nbt) the inverse of the
    border's Schur complement, ``z0`` (na,), ``zb0`` (nbt,) the factorised basis's solution;
    ``slot_col`` (2 nc,) int the cached column of a point's row (2 i: its P_N slot, 2 i + 1: P_T;
    -1: none) and ``cols`` (:data:`WOODBURY_CACHE` columns of ``nq + 2 nc + nbt`` values: the band's
    part, then the border's) the columns ``A0^-1 e_r`` of :func:`_solve_codes`.  The band's LU
    factor itself is in :attr:`SaddleGeometry.K`."""

    info: np.ndarray
    rowN: np.ndarray
    rowT: np.ndarray
    kap: np.ndarray
    pos: np.ndarray
    pos_node: np.ndarray
    bpos: np.ndarray
    fa: np.ndarray
    Z: np.ndarray
    K21: np.ndarray
    Sinv: np.ndarray
    z0: np.ndarray
    zb0: np.ndarray
    slot_col: np.ndarray
    cols: np.ndarray


@njit(**_JIT)
def saddle_factor_buffers(nq, nc, nbody, nd):
    """An empty :class:`SaddleFactor` (not factorised) for ``nc`` points on a belt of ``nq``
    coordinates with ``nbody`` bodies of up to ``nd`` velocity coordinates each."""
    na = nq + 2 * nc
    nbt = 4 + nbody * nd
    return SaddleFactor(np.zeros(5, dtype=np.int64), np.zeros(nc, dtype=np.int64), np.zeros(nc, dtype=np.int64),
                        np.zeros(nc), np.zeros(nc, dtype=np.int64), np.zeros(nq // 4, dtype=np.int64),
                        np.zeros(nbody, dtype=np.int64), np.zeros(na, dtype=np.int64), np.zeros(na * (1 + nbt)),
                        np.zeros(nbt * na), np.zeros(nbt * nbt), np.zeros(na), np.zeros(nbt),
                        np.full(2 * nc, -1, dtype=np.int64), np.empty(WOODBURY_CACHE * (na + nbt)))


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
    unknowns; only the envelope of its two na x na triangles is written); ``Abuf`` (2 nc, 2 nc) the
    dense mechanical block once built (``have_A[0]``: built in this step;
    :func:`saddle_dense_block`); ``fac`` the step's factorised saddle system
    (:class:`SaddleFactor`, :func:`saddle_factor_buffers` before the first solve)."""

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
    fac: SaddleFactor


@njit(**_JIT)
def _row_codes(basis, mu, nc):
    """``(ok, rowN, rowT, kap)``: per point the rows of its two slots in the saddle system of the
    basis, rowN 1 (U_N = 0) or 0 (P_N = 0), rowT 1 (U_T = 0), 2 (P_T = kap P_N) or 0 (P_T = 0);
    ok false for an unrepaired basis."""
    rowN = np.zeros(nc, dtype=np.int64)
    rowT = np.zeros(nc, dtype=np.int64)
    kap = np.zeros(nc)
    for i in range(nc):
        bn = basis[i]
        bh = basis[nc + i]
        bk = basis[2 * nc + i]
        if bk and not bh:
            return False, rowN, rowT, kap
        if bn:
            rowN[i] = 1
            if bh and not bk:
                rowT[i] = 1
            else:
                rowT[i] = 2
                kap[i] = mu[i] if bk else -mu[i]
        elif bh and not bk:
            rowT[i] = 1
    return True, rowN, rowT, kap


@njit(inline="always", **_JIT)
def _point_row(ci, cv, na, s_, code, kap, pos_i, hi, hv, G, i, cut, pos_node, o):
    """The entries ``(ci[:n], cv[:n])`` of point i's row of slot s_ (0: N, 1: T; at
    ``pos_i + s_``) with row code ``code`` (columns of the band below ``na``, of the border from
    ``na``): ``P = 0`` (code 0), ``P_T - kap P_N = 0`` (code 2) or the relative velocity
    ``hv . dv + G du`` (code 1; ``hi`` the nodal dofs, ``o`` the body's border position or -1).
    Returns n."""
    if code == 0:
        ci[0] = pos_i + s_
        cv[0] = 1.0
        return 1
    if code == 2:
        ci[0] = pos_i
        cv[0] = -kap
        ci[1] = pos_i + 1
        cv[1] = 1.0
        return 2
    n = 0
    for j in range(8):
        g = hi[i, j]
        ci[n] = na + g % 4 if g // 4 == cut else pos_node[g // 4] + g % 4
        cv[n] = hv[i, j]
        n += 1
    if o >= 0:
        for d in range(G.shape[1]):
            ci[n] = na + o + d
            cv[n] = G[i, d]
            n += 1
    return n


@njit(**_JIT)
def _small_inverse(S, out):
    """``out = S^-1`` by Gauss-Jordan elimination with partial pivoting (S (n, n), n the border's
    size, a few to a few tens; overwritten); False when S is singular.  Written out because
    ``np.linalg.inv`` costs more in its call (copies, workspace, checks) than the inversion at
    these sizes: 17 us less per factorisation on the paper's drive (n = 5)."""
    n = S.shape[0]
    out[:, :] = 0.0
    for i in range(n):
        out[i, i] = 1.0
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(S[r, c]) > abs(S[p, c]):
                p = r
        piv = S[p, c]
        if not (abs(piv) > 0.0) or not np.isfinite(piv):
            return False
        if p != c:
            for q in range(n):
                S[c, q], S[p, q] = S[p, q], S[c, q]
                out[c, q], out[p, q] = out[p, q], out[c, q]
        inv = 1.0 / piv
        for q in range(n):
            S[c, q] *= inv
            out[c, q] *= inv
        for r in range(n):
            if r != c:
                f = S[r, c]
                if f != 0.0:
                    for q in range(n):
                        S[r, q] -= f * S[c, q]
                        out[r, q] -= f * out[c, q]
    return True


@njit(**_JIT)
def _factorise(geo, fac, rowN, rowT, kap):
    """Assemble and factorise, into ``geo.K`` and ``fac``, the saddle system of the row codes, and
    solve it: the layout of the module notes with two slots (P_N, P_T) for every point after the
    later node of its element (the same for every basis of a step), the loop cut at a node that
    no point's element touches (else node 0).  Returns False on a zero pivot."""
    W = geo.W
    first = geo.first
    conn = geo.conn
    elem = geo.elem
    hiN = geo.hiN
    hvN = geo.hvN
    hvT = geo.hvT
    kb = geo.kb
    GN = geo.GN
    GT = geo.GT
    Phi = geo.Phi
    K = geo.K
    nc = rowN.shape[0]
    nq = W.shape[1]
    nn = nq // 4
    nd = GN.shape[1]
    nbody = Phi.shape[0]
    # the cut: a node c that no point's element touches (else node 0); its 4 dofs join the
    # border, the other nodes form a path c + 1, ..., c - 1 (W banded along it, no closure)
    touched = np.zeros(nn, dtype=np.bool_)
    for i in range(nc):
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
    # each point's two slots after the later (along the path) of its element's nodes in the band
    bucket = np.empty(nc, dtype=np.int64)
    cnt = np.zeros(nn, dtype=np.int64)
    for i in range(nc):
        e = elem[i]
        ka = conn[e, 0]
        kb_ = conn[e, 1]
        k = ka if rank[ka] > rank[kb_] else kb_
        bucket[i] = k
        cnt[k] += 2
    pos_node = fac.pos_node
    pos_node[:] = -1
    nxt = np.empty(nn, dtype=np.int64)
    a = 0
    for rr in range(nn - 1):
        k = (cut + 1 + rr) % nn
        pos_node[k] = a
        nxt[k] = a + 4
        a += 4 + cnt[k]
    na = a
    if 2 * na * na > K.shape[0]:
        return False
    pos = fac.pos
    for i in range(nc):
        k = bucket[i]
        pos[i] = nxt[k]
        nxt[k] += 2
    movable = np.zeros(nbody, dtype=np.bool_)
    for bb in range(nbody):
        for d in range(nd):
            for f in range(nd):
                if Phi[bb, d, f] != 0.0:
                    movable[bb] = True
    # the border: the cut's 4 dofs, then the coordinates of the bodies that carry points and have
    # a free coordinate (a body whose coordinates are all prescribed does not move: du = 0)
    bpos = fac.bpos
    bpos[:] = -1
    nbt = 4
    for i in range(nc):
        if movable[kb[i]] and bpos[kb[i]] < 0:
            bpos[kb[i]] = nbt
            nbt += nd
    fac.info[1] = na
    fac.info[2] = nbt
    fac.info[3] = cut
    Lo = K[:na * na].reshape((na, na))  # the factor's triangles, in the buffer's first 2 na^2 values
    Up = K[na * na:2 * na * na].reshape((na, na))
    fa = fac.fa[:na]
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
            fa[pos_node[k] + d] = nfirst[k]
    for i in range(nc):
        e = elem[i]
        lo_ = na
        for kk in (conn[e, 0], conn[e, 1]):
            if kk != cut:
                lo_ = min(lo_, pos_node[kk])
        fa[pos[i]] = lo_
        fa[pos[i] + 1] = lo_
    for r in range(na):
        for c in range(fa[r], r + 1):
            Lo[r, c] = 0.0
        for c in range(fa[r], r):
            Up[r, c] = 0.0
    ZB = fac.Z[:na * (1 + nbt)].reshape((na, 1 + nbt))  # [rhs, border columns]
    ZB[:, :] = 0.0
    Z = ZB[:, 1:]
    K21 = fac.K21[:nbt * na].reshape((nbt, na))
    K21[:, :] = 0.0
    K22 = np.zeros((nbt, nbt))
    for d in range(nbt - 4):
        K22[4 + d, 4 + d] = 1.0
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
                Z[c, g % 4] = agu
            elif kk == cut:
                r = pos_node[kg] + g % 4
                Z[r, gg % 4] = agl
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
    ci = np.empty(8 + nd, dtype=np.int64)
    cv = np.empty(8 + nd)
    for i in range(nc):
        o = bpos[kb[i]]
        bb = kb[i]
        for s_ in range(2):
            r = pos[i] + s_
            # the column of the unknown (P_N: direction n, P_T: t)
            for j in range(8):
                g = hiN[i, j]
                col_w = -hvN[i, j] if s_ == 0 else -hvT[i, j]
                if g // 4 == cut:
                    K21[g % 4, r] += col_w
                else:
                    Up[r, pos_node[g // 4] + g % 4] += col_w
            if o >= 0:
                for d in range(nd):
                    sf = 0.0
                    for f in range(nd):
                        sf += Phi[bb, d, f] * (GN[i, f] if s_ == 0 else GT[i, f])
                    K21[o + d, r] = -sf
            # the row
            code = rowN[i] if s_ == 0 else rowT[i]
            n_ = _point_row(ci, cv, na, s_, code, kap[i], pos[i], hiN, hvN if s_ == 0 else hvT,
                            GN if s_ == 0 else GT, i, cut, pos_node, o)
            for e_ in range(n_):
                c = ci[e_]
                if c < na:
                    Lo[r, c] += cv[e_]
                else:
                    Z[r, c - na] += cv[e_]
    if not envelope_lu(Lo, Up, fa):
        return False
    _rhs_into(ZB[:, 0], geo, fac, rowN, rowT)
    envelope_solve(Lo, Up, fa, ZB)
    S = K22.copy()
    _subtract_product(S, K21, Z)
    Si = fac.Sinv[:nbt * nbt].reshape((nbt, nbt))
    if not _small_inverse(S, Si):
        return False
    # the solution of this basis from its band solution (the first column)
    Y = ZB[:, :1].copy()
    xb = _border_solve(fac, Y)
    fac.z0[:na] = Y[:, 0]
    fac.zb0[:nbt] = xb[:, 0]
    fac.rowN[:] = rowN
    fac.rowT[:] = rowT
    fac.kap[:] = kap
    fac.slot_col[:] = -1  # a new factor: no column cached
    fac.info[4] = 0
    fac.info[0] = 1
    return True


@njit(**_JIT)
def _subtract_product(out, A, X):
    """``out -= A X`` (A (n, na), X (na, m)), skipping A's zeros (the border rows K21 are mostly
    zero)."""
    for r in range(A.shape[0]):
        for c in range(A.shape[1]):
            w = A[r, c]
            if w != 0.0:
                for q in range(X.shape[1]):
                    out[r, q] -= w * X[c, q]


@njit(**_JIT)
def _border_solve(fac, Y):
    """The border of the factorised saddle system from band solutions Y (na, m) of right-hand
    sides zero on the border: ``xb = -S^-1 K21 Y`` returned (nbt, m), and ``Y - Z xb`` in Y (the
    band's part of the solution; Z the band's inverse applied to the border columns)."""
    na = fac.info[1]
    nbt = fac.info[2]
    m = Y.shape[1]
    t = np.zeros((nbt, m))
    _subtract_product(t, fac.K21[:nbt * na].reshape((nbt, na)), Y)
    Si = fac.Sinv[:nbt * nbt].reshape((nbt, nbt))
    xb = np.zeros((nbt, m))
    for r in range(nbt):
        for c in range(nbt):
            s = Si[r, c]
            for q in range(m):
                xb[r, q] += s * t[c, q]
    ZB = fac.Z[:na * (1 + nbt)].reshape((na, 1 + nbt))
    for r in range(na):
        for c in range(nbt):
            zz = ZB[r, 1 + c]
            if zz != 0.0:
                for q in range(m):
                    Y[r, q] -= zz * xb[c, q]
    return xb


@njit(**_JIT)
def _apply_inverse(geo, fac, R):
    """The factorised saddle system's inverse applied to the columns of R (na, m), right-hand
    sides on the band (zero on the border): the band's part of the solution in R, the border's
    returned (nbt, m)."""
    na = fac.info[1]
    K = geo.K
    Lo = K[:na * na].reshape((na, na))
    Up = K[na * na:2 * na * na].reshape((na, na))
    envelope_solve(Lo, Up, fac.fa[:na], R)
    return _border_solve(fac, R)


@njit(inline="always", **_JIT)
def _slot_rhs(geo, i, s_, code):
    """The band's right-hand side at point i's slot ``s_`` (0: P_N, 1: P_T) under the row code
    ``code``: ``-b`` on a velocity row (code 1), else 0."""
    if code != 1:
        return 0.0
    return -geo.b[i] if s_ == 0 else -geo.b[geo.mu.shape[0] + i]


@njit(**_JIT)
def _rhs_into(out, geo, fac, rowN, rowT):
    """The band's right-hand side of the row codes into ``out`` (na,) (:func:`_slot_rhs` at every
    point's two slots)."""
    for i in range(rowN.shape[0]):
        out[fac.pos[i]] = _slot_rhs(geo, i, 0, rowN[i])
        out[fac.pos[i] + 1] = _slot_rhs(geo, i, 1, rowT[i])


@njit(**_JIT)
def _cached_columns(geo, fac, ch, k):
    """The cached columns ``A0^-1 e_r`` (:attr:`SaddleFactor.cols`) of the slots ``ch[:k]``
    (2 i + s_), solved now for those not cached yet (together, by :func:`_apply_inverse`; a
    full cache starts afresh).  Returns their column indices (k,)."""
    na = fac.info[1]
    nbt = fac.info[2]
    stride = fac.cols.shape[0] // WOODBURY_CACHE
    new = 0
    for j in range(k):
        if fac.slot_col[ch[j]] < 0:
            new += 1
    if fac.info[4] + new > WOODBURY_CACHE:
        fac.slot_col[:] = -1
        fac.info[4] = 0
        new = k
    if new > 0:
        R = np.zeros((na, new))
        which = np.empty(new, dtype=np.int64)
        q = 0
        for j in range(k):
            if fac.slot_col[ch[j]] < 0:
                R[fac.pos[ch[j] // 2] + ch[j] % 2, q] = 1.0
                which[q] = ch[j]
                q += 1
        xb = _apply_inverse(geo, fac, R)
        for q in range(new):
            c = fac.info[4]
            o = c * stride
            for r in range(na):
                fac.cols[o + r] = R[r, q]
            for r in range(nbt):
                fac.cols[o + na + r] = xb[r, q]
            fac.slot_col[which[q]] = c
            fac.info[4] = c + 1
    out = np.empty(k, dtype=np.int64)
    for j in range(k):
        out[j] = fac.slot_col[ch[j]] * stride
    return out


@njit(**_JIT)
def _solve_codes(geo, fac, rowN, rowT, kap):
    """``(ok, z, zb)``: the band's (na,) and the border's (nbt,) solution of the saddle system of
    the row codes from the factorised one, ``A = A0 + E dR`` (E the unit columns of the k rows
    that differ, dR their change): ``A^-1 r = y - A0^-1 E C^-1 dR y`` with ``y = A0^-1 r`` and
    ``C = I + dR A0^-1 E`` (k, k).  The columns ``A0^-1 E`` are the cached ones
    (:func:`_cached_columns`), and ``y = z0 + A0^-1 E (r - r0)_E`` (the right-hand side r
    differs from the factorised one r0 only in changed rows).  ok false when more than
    :data:`WOODBURY_MAX_ROWS` rows differ or C is singular."""
    nc = rowN.shape[0]
    na = fac.info[1]
    nbt = fac.info[2]
    cut = fac.info[3]
    ch = np.empty(2 * nc, dtype=np.int64)
    k = 0
    for i in range(nc):
        if rowN[i] != fac.rowN[i]:
            ch[k] = 2 * i
            k += 1
        if rowT[i] != fac.rowT[i] or (rowT[i] == 2 and kap[i] != fac.kap[i]):
            ch[k] = 2 * i + 1
            k += 1
    if k > WOODBURY_MAX_ROWS:
        return False, np.empty(0), np.empty(0)
    if k == 0:
        return True, fac.z0[:na].copy(), fac.zb0[:nbt].copy()
    col = _cached_columns(geo, fac, ch, k)
    cols = fac.cols
    # y = A0^-1 r
    z = fac.z0[:na].copy()
    zb = fac.zb0[:nbt].copy()
    for j in range(k):
        i = ch[j] // 2
        s_ = ch[j] % 2
        d = (_slot_rhs(geo, i, s_, rowN[i] if s_ == 0 else rowT[i])
             - _slot_rhs(geo, i, s_, fac.rowN[i] if s_ == 0 else fac.rowT[i]))
        if d != 0.0:
            o = col[j]
            for r in range(na):
                z[r] += d * cols[o + r]
            for r in range(nbt):
                zb[r] += d * cols[o + na + r]
    nd = geo.GN.shape[1]
    ne = 8 + nd
    dci = np.empty(2 * ne, dtype=np.int64)  # a changed row, new minus old, sparse
    dcv = np.empty(2 * ne)
    C = np.eye(k)
    g = np.zeros(k)
    for j in range(k):
        i = ch[j] // 2
        s_ = ch[j] % 2
        hv = geo.hvN if s_ == 0 else geo.hvT
        G = geo.GN if s_ == 0 else geo.GT
        o = fac.bpos[geo.kb[i]]
        n1 = _point_row(dci, dcv, na, s_, rowN[i] if s_ == 0 else rowT[i], kap[i], fac.pos[i], geo.hiN, hv, G, i,
                        cut, fac.pos_node, o)
        n2 = _point_row(dci[n1:], dcv[n1:], na, s_, fac.rowN[i] if s_ == 0 else fac.rowT[i], fac.kap[i],
                        fac.pos[i], geo.hiN, hv, G, i, cut, fac.pos_node, o)
        for e_ in range(n1, n1 + n2):
            dcv[e_] = -dcv[e_]
        # C = I + dR A0^-1 E, and dR y
        for e_ in range(n1 + n2):
            c = dci[e_]
            w_ = dcv[e_]
            g[j] += w_ * (z[c] if c < na else zb[c - na])
            for q in range(k):  # a column: the band's na values, then the border's
                C[j, q] += w_ * cols[col[q] + c]
    try:
        w = np.linalg.solve(C, g)
    except Exception:
        return False, np.empty(0), np.empty(0)
    for q in range(k):
        o = col[q]
        wq = w[q]
        for r in range(na):
            z[r] -= cols[o + r] * wq
        for r in range(nbt):
            zb[r] -= cols[o + na + r] * wq
    return True, z, zb


@njit(**_JIT)
def saddle_basis_solve(basis, geo):
    """x (unscaled) of the basis system ``A_FF x_F = -b_F`` of the Moreau-Jean LCP, through the
    saddle-point system of the module notes.

    Per point i (basis over ``[P_N, P_H01, kappa_2]``; a basic kappa_2 with a non-basic P_H01 is
    not a repaired basis: not solved here) two unknowns P_N, P_T and two rows
    (:func:`_row_codes`): P_N and P_H01 basic, kappa_2 not (stick): U_N = U_T = 0 (in the LCP's
    rows, ``b + D P = 0``); P_N basic otherwise: U_N = 0 and P_T = kap P_N with kap = -mu
    (P_H01 = 0) or +mu (kappa_2 basic: P_H01 = 2 mu P_N); P_N not basic: P_N = 0 and U_T = 0
    (P_H01 basic, kappa_2 not) or P_T = 0.  kappa_2, where basic, is ``-(b_T + (D P)_T)``.

    The first basis of a step is factorised (:func:`_factorise`, kept in ``geo.fac``); a later
    basis whose rows differ from it in at most :data:`WOODBURY_MAX_ROWS` rows is solved from that
    factor by the Sherman-Morrison-Woodbury formula (:func:`_solve_codes`: one solve with the
    factor for the new right-hand side and one per changed row), else factorised anew.  Returns
    ``(ok, x, y)``: x unscaled, y the scaled ``As x_s + bs`` of :func:`saddle_matvec`; ok false: a
    zero pivot, or the basis rows' residual above ``tol`` (the scale of the warm start's check)
    also from a fresh factor: use the dense solve."""
    mu = geo.mu
    fac = geo.fac
    nc = mu.shape[0]
    size = 3 * nc
    x = np.zeros(size)
    ok, rowN, rowT, kap = _row_codes(basis, mu, nc)
    if not ok:
        return False, x, x
    if fac.info[0] == 1:  # the step's factor: the update over the changed rows
        done, z, zb = _solve_codes(geo, fac, rowN, rowT, kap)
        if done:
            ok, y = _extract_check(basis, geo, fac, rowN, rowT, kap, z, zb, x)
            if ok:
                return True, x, y
            x[:] = 0.0  # round-off of the update: once more from a fresh factor
    fac.info[0] = 0
    if not _factorise(geo, fac, rowN, rowT, kap):
        return False, x, x
    done, z, zb = _solve_codes(geo, fac, rowN, rowT, kap)  # no row changed: the stored solution
    if not done:
        return False, x, x
    ok, y = _extract_check(basis, geo, fac, rowN, rowT, kap, z, zb, x)
    return ok, x, y


@njit(**_JIT)
def _extract_check(basis, geo, fac, rowN, rowT, kap, z, zb, x):
    """The LCP's unknowns ``x`` (unscaled, written in place) from the saddle system's solution
    (``z`` the band, ``zb`` the border), and the check of :func:`saddle_basis_solve`: ``(ok,
    y)``."""
    mu = geo.mu
    nc = mu.shape[0]
    size = 3 * nc
    cut = fac.info[3]
    pos = fac.pos
    b = geo.b
    hiT = geo.hiT
    hvT = geo.hvT
    GT = geo.GT
    nd = GT.shape[1]
    for i in range(nc):
        pN = z[pos[i]] if rowN[i] == 1 else 0.0
        if rowT[i] == 1:
            pT = z[pos[i] + 1]
        else:
            pT = kap[i] * pN
        x[i] = pN
        if basis[nc + i]:
            x[nc + i] = pT + mu[i] * pN
        if basis[2 * nc + i]:
            dU = 0.0
            for j in range(8):
                g = hiT[i, j]
                dvg = zb[g % 4] if g // 4 == cut else z[fac.pos_node[g // 4] + g % 4]
                dU += hvT[i, j] * dvg
            o = fac.bpos[geo.kb[i]]
            if o >= 0:
                for d in range(nd):
                    dU += GT[i, d] * zb[o + d]
            x[2 * nc + i] = -(b[nc + i] + dU)
    dsc = geo.dsc
    xs = x / dsc
    for r in range(size):
        if not np.isfinite(xs[r]):
            return False, xs
    y = saddle_matvec(geo, xs)
    sx = 1.0
    mb = 0.0
    for r in range(size):
        sx = max(sx, abs(xs[r]))
        mb = max(mb, abs(geo.bs[r]))
    scale = 1.0 + mb + geo.maxabs_A * sx
    for r in range(size):
        if basis[r] and abs(y[r]) > geo.tol * scale:
            return False, y
    return True, y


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
