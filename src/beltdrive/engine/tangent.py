"""Tangent stiffness and damping of the belt's smooth forces (Eqs. 6 and 9), for implicit steps.

The element force of :func:`beltdrive.engine.belt.belt_forces` is
``F(e, e') = K_M e + sum_g wL_g sigma_g D_g^T r'_g`` with ``r'_g = D_g e`` the slope at axial
Gauss point g (``D_g = dS/dx (x_g) (x) I_2``), ``sigma = EA eps + etaA eps'``,
``eps = (r'.r' - 1)/2``, ``eps' = r'.r_dot'`` (Kelvin material); the nodal force is
``B^T (Q_gravity - F)``.  Its derivatives, element by element::

    K_t = dF/de  = K_M + sum_g wL_g D_g^T (sigma_g I_2 + r'_g (EA r'_g + etaA r_dot'_g)^T) D_g
    C_t = dF/de' =       sum_g wL_g D_g^T (etaA r'_g r'_g^T) D_g

(K_t is not symmetric where the belt stretches: the term etaA r' r_dot'^T), assembled over the
closed belt's nodal coordinates (the coordinates the engine integrates: connectivity is a
gather), so that ``-K_t`` and ``-C_t`` are the Jacobians of the nodal smooth force with respect
to the positions and the rates.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .belt import gauss_slopes, point_vector
from .constants import JIT

__all__ = ["element_tangents", "assemble_dense", "iteration_matrix", "iteration_matrix_into", "envelope_lu",
           "envelope_solve", "envelope_solve_sorted"]


@njit(inline="always", **JIT)
def _add_block(A, j, a, b, s, m00, m01, m10, m11):
    """Add s times the 2x2 block [[m00, m01], [m10, m11]] to element j's matrix A at the (x, y)
    dofs of its local nodal coordinates a (rows) and b (columns)."""
    A[j, 2 * a, 2 * b] += s * m00
    A[j, 2 * a, 2 * b + 1] += s * m01
    A[j, 2 * a + 1, 2 * b] += s * m10
    A[j, 2 * a + 1, 2 * b + 1] += s * m11


@njit(**JIT)
def element_tangents(belt, E, Ed):
    """Element tangent stiffness and damping ``(K_t, C_t)``, each (n, 8, 8) [N/m, N s/m], of the
    element forces F at element coordinates E and rates Ed (n, 8) of the
    :class:`~beltdrive.engine.model.BeltModel` ``belt`` (derivatives of F, not of -F), the transverse
    damping's (:func:`~beltdrive.engine.belt.transverse_damping_at`) included."""
    dsdx = belt.dsdx
    Sg = belt.Sg
    cT = belt.cT
    wL = belt.wL
    EA = belt.EA
    etaA = belt.etaA
    Kb = belt.Kb
    n = E.shape[0]
    G = dsdx.shape[0]
    Kt = np.empty((n, 8, 8))
    Ct = np.zeros((n, 8, 8))
    for j in range(n):
        for i in range(8):
            for k in range(8):
                Kt[j, i, k] = Kb[i, k]
        for g in range(G):
            rx, ry, rdx, rdy = gauss_slopes(dsdx, g, E, Ed, j)
            w = wL[g]
            sig = EA * 0.5 * ((rx * rx + ry * ry) - 1.0) + etaA * (rx * rdx + ry * rdy)
            ax = EA * rx + etaA * rdx
            ay = EA * ry + etaA * rdy
            # 2x2 blocks: stiffness sigma I + r' a^T, damping etaA r' r'^T
            k00 = sig + rx * ax
            k01 = rx * ay
            k10 = ry * ax
            k11 = sig + ry * ay
            c00 = etaA * rx * rx
            c01 = etaA * rx * ry
            c11 = etaA * ry * ry
            for a in range(4):
                da = dsdx[g, a] * w
                for b in range(4):
                    s = da * dsdx[g, b]
                    _add_block(Kt, j, a, b, s, k00, k01, k10, k11)
                    _add_block(Ct, j, a, b, s, c00, c01, c01, c11)
            if cT > 0.0:
                _transverse_damping_tangents(Kt, Ct, Sg, dsdx, g, Ed, j, rx, ry, cT * w)
    return Kt, Ct


@njit(inline="always", **JIT)
def _transverse_damping_tangents(Kt, Ct, Sg, dsdx, g, Ed, j, rx, ry, cw):
    """Add the derivatives of the transverse damping force f = cw (p.v / |p|^2) p at Gauss point g
    of element j (p = (-r'_y, r'_x), v = S e_dot) to ``Kt`` and ``Ct``: df/dv = cw p p^T/|p|^2 and
    df/dr' = cw ((p.v) I + p v^T - 2 (p.v) p p^T/|p|^2) J / |p|^2 with J = dp/dr'."""
    vx, vy = point_vector(Sg, g, Ed, j)
    px = -ry
    py = rx
    P2 = px * px + py * py
    sv = px * vx + py * vy
    # A = (sv I + p v^T - 2 sv p p^T / P2) / P2; df/dr' = cw A J, (A J)[:, 0] = A[:, 1], (A J)[:, 1] = -A[:, 0]
    a00 = (sv + px * vx - 2.0 * sv * px * px / P2) / P2
    a01 = (px * vy - 2.0 * sv * px * py / P2) / P2
    a10 = (py * vx - 2.0 * sv * py * px / P2) / P2
    a11 = (sv + py * vy - 2.0 * sv * py * py / P2) / P2
    k00 = cw * a01
    k01 = -cw * a00
    k10 = cw * a11
    k11 = -cw * a10
    c00 = cw * px * px / P2
    c01 = cw * px * py / P2
    c11 = cw * py * py / P2
    for a in range(4):
        for b in range(4):
            _add_block(Ct, j, a, b, Sg[g, a] * Sg[g, b], c00, c01, c01, c11)
            _add_block(Kt, j, a, b, Sg[g, a] * dsdx[g, b], k00, k01, k10, k11)


@njit(**JIT)
def assemble_dense(conn, Ke, n_dof):
    """The nodal matrix sum_j B_j^T Ke_j B_j (n_dof, n_dof) of element matrices Ke (n, 8, 8) on the
    connectivity ``conn`` (element j's local dofs 0-3 are node conn[j, 0]'s, 4-7 node conn[j, 1]'s)."""
    A = np.zeros((n_dof, n_dof))
    for j in range(conn.shape[0]):
        a0 = 4 * conn[j, 0]
        b0 = 4 * conn[j, 1]
        for r in range(8):
            gr = a0 + r if r < 4 else b0 + r - 4
            for c in range(8):
                gc = a0 + c if c < 4 else b0 + c - 4
                A[gr, gc] += Ke[j, r, c]
    return A


@njit(**JIT)
def iteration_matrix(M, conn, Kt, Ct, a, b):
    """The iteration matrix ``W = M + a C_t + b K_t`` (n_dof, n_dof) of the nodal mass matrix M and
    the element tangents Kt, Ct (n, 8, 8) (:func:`element_tangents`) on the connectivity ``conn``;
    a theta-method takes ``a = h theta``, ``b = h^2 theta^2`` (dense, from the two triangles of
    :func:`iteration_matrix_into`)."""
    n = M.shape[0]
    Lo = np.zeros((n, n))
    Up = np.zeros((n, n))
    iteration_matrix_into(Lo, Up, np.zeros(n, dtype=np.int64), M, conn, Kt, Ct, a, b)
    W = Lo.copy()
    for i in range(n):
        for k in range(i):
            W[k, i] = Up[i, k]
    return W


@njit(**JIT)
def iteration_matrix_into(Lo, Up, first, M, conn, Kt, Ct, a, b):
    """:func:`iteration_matrix` W written as its lower triangle with the diagonal, ``Lo[i, k] =
    W[i, k]`` (k <= i), and its strict upper triangle transposed, ``Up[i, k] = W[k, i]`` (k < i),
    both (n_dof, n_dof) and inside the envelope ``first`` only (row i from column first[i]; the
    envelope must hold the pattern of M and of the connectivity): the entries outside keep their
    value, so buffers that are zero there (:func:`envelope_lu` writes inside the envelope only)
    hold the whole matrix without a copy of M.  Both triangles are then read row by row
    (contiguously) by the factorisation and the substitutions."""
    n = M.shape[0]
    for i in range(n):
        for k in range(first[i], i):
            Lo[i, k] = M[i, k]
            Up[i, k] = M[k, i]
        Lo[i, i] = M[i, i]
    for j in range(conn.shape[0]):
        a0 = 4 * conn[j, 0]
        b0 = 4 * conn[j, 1]
        for r in range(8):
            gr = a0 + r if r < 4 else b0 + r - 4
            for c in range(8):
                gc = a0 + c if c < 4 else b0 + c - 4
                if gc <= gr:
                    Lo[gr, gc] += a * Ct[j, r, c] + b * Kt[j, r, c]
                else:
                    Up[gc, gr] += a * Ct[j, r, c] + b * Kt[j, r, c]


@njit(**JIT)
def envelope_lu(Lo, Up, first):
    """LU factorisation without pivoting, in place, of a matrix A given as
    :func:`iteration_matrix_into`'s triangles ``Lo`` (lower with the diagonal) and ``Up`` (the
    strict upper transposed), whose nonzero pattern is symmetric and lies in the envelope
    ``first`` (row i's lower part from column first[i], column i's upper part from row first[i];
    :func:`beltdrive.engine.belt.skyline_envelope` of the pattern): the fill stays inside the
    envelope, so a band of width b costs O(n b^2) plus the full last rows and columns of a closed
    loop.  On return ``Lo`` holds L (strict lower part, unit diagonal) and the diagonal of U,
    ``Up[i, k] = U[k, i]``.  No pivoting: meant for matrices whose symmetric part is positive
    definite (W = M + h theta C_t + h^2 theta^2 K_t with the mass dominating), for which
    elimination without pivoting is stable.  Returns False on a zero or non-finite pivot."""
    n = Lo.shape[0]
    for i in range(n):
        fi = first[i]
        for j in range(fi, i):
            k0 = max(fi, first[j])
            s = Lo[i, j]
            u = Up[i, j]
            for k in range(k0, j):
                s -= Lo[i, k] * Up[j, k]
                u -= Lo[j, k] * Up[i, k]
            Lo[i, j] = s / Lo[j, j]
            Up[i, j] = u
        s = Lo[i, i]
        for k in range(fi, i):
            s -= Lo[i, k] * Up[i, k]
        if not (abs(s) > 0.0) or not math.isfinite(s):
            return False
        Lo[i, i] = s
    return True


@njit(**JIT)
def envelope_solve(Lo, Up, first, B):
    """Solve ``A X = B`` in place with the factor ``(Lo, Up)`` of :func:`envelope_lu` (B (n, m))."""
    return envelope_solve_sorted(Lo, Up, first, B, np.zeros(B.shape[1], dtype=np.int64))


@njit(**JIT)
def envelope_solve_sorted(Lo, Up, first, B, start):
    """Solve ``A X = B`` in place with the factor ``(Lo, Up)`` of :func:`envelope_lu` (B (n, m)),
    knowing that column c of B is zero above row ``start[c]`` (``start`` nondecreasing).

    Forward substitution ``L Y = B`` leaves column c zero above start[c] and gets nothing from
    those rows, so row i updates only the columns with start[c] <= i: the products skipped are
    exact zeros, the result is that of the full substitution bit for bit.  The back
    substitution ``U X = Y`` is the full one (column i of U is row i of ``Up``).  The zeros inside
    the envelope are not skipped (the factor's fill leaves few, and a test per entry costs more
    than the product); subtracting their zero products changes no bit.  One column is a dot
    product per row, the same subtractions in the same order (about half the time of the loop
    over columns: 13 against 23 us for the saddle system of the paper's drive).
    """
    n = Lo.shape[0]
    m = B.shape[1]
    p = 0  # columns 0 .. p - 1 are nonzero from row i on
    for i in range(n):
        while p < m and start[p] <= i:
            p += 1
        if p == 0:
            continue
        fi = first[i]
        if m == 1:  # one column: a dot product (the same subtractions in the same order)
            s = B[i, 0]
            for k in range(fi, i):
                s -= Lo[i, k] * B[k, 0]
            B[i, 0] = s
        else:
            for k in range(fi, i):
                l = Lo[i, k]
                for c in range(p):
                    B[i, c] -= l * B[k, c]
    for i in range(n - 1, -1, -1):
        d = 1.0 / Lo[i, i]
        for c in range(m):
            B[i, c] *= d
        for k in range(first[i], i):
            u = Up[i, k]
            for c in range(m):
                B[k, c] -= u * B[i, c]
    return B
