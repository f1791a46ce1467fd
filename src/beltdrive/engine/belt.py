"""The belt: element forces and the mass solve, in nodal coordinates (Eqs. 1-13, 25).

Nodal coordinates (4 values per node, ``[x, y, dx/dX, dy/dX]``): connectivity is a gather, its
transpose a scatter-add.  The ANCF element's mass matrix is ``M_s (x) I_2`` (x and y are not
coupled), so the nodal mass matrix splits into two equal scalar matrices ``M_s`` over the even
and the odd nodal dofs; ``M_s`` is banded apart from the closure of the loop, and its envelope
(skyline) Cholesky factor keeps that envelope: a mass solve costs O(number of nodes).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .constants import JIT

__all__ = ["gather_elements", "point_vector", "add_point_force", "transverse_damping_at", "belt_forces", "skyline_envelope", "skyline_cholesky", "mass_solve"]

_JIT = JIT


@njit(**_JIT)
def gather_elements(p, conn):
    """(n, 8) element coordinates of the nodal vector p (4 values per node)."""
    n = conn.shape[0]
    E = np.empty((n, 8))
    for j in range(n):
        a = 4 * conn[j, 0]
        b = 4 * conn[j, 1]
        for k in range(4):
            E[j, k] = p[a + k]
            E[j, 4 + k] = p[b + k]
    return E


@njit(inline="always", **_JIT)
def gauss_slopes(dsdx, g, E, Ed, j):
    """Slope r' = S_x e_j and its rate r'_dot = S_x e_j_dot of element j at Gauss point g
    (components x, y), the quantities of Eqs. (5)-(7)."""
    rx = 0.0
    ry = 0.0
    rdx = 0.0
    rdy = 0.0
    for a in range(4):
        d = dsdx[g, a]
        rx += d * E[j, 2 * a]
        ry += d * E[j, 2 * a + 1]
        rdx += d * Ed[j, 2 * a]
        rdy += d * Ed[j, 2 * a + 1]
    return rx, ry, rdx, rdy


@njit(inline="always", **_JIT)
def point_vector(w, q, E, e):
    """``sum_a w[q, a] r_a`` over the 4 nodal vectors of element e of ``E`` (components x, y):
    with ``w`` the shape functions at point q and E the element coordinates (rates), the point's
    position (velocity); with their x-derivatives, its slope."""
    x = 0.0
    y = 0.0
    for a in range(4):
        x += w[q, a] * E[e, 2 * a]
        y += w[q, a] * E[e, 2 * a + 1]
    return x, y


@njit(inline="always", **_JIT)
def add_point_force(gen, w, q, conn, e, fx, fy):
    """Add to the nodal vector ``gen`` (4 values per node) the generalised force ``S(x_q)^T f`` of
    the force f = (fx, fy) [N] at point q of element e (``w`` the shape functions at the points,
    ``conn`` the elements' nodes): the transpose of :func:`point_vector`."""
    for a in range(4):
        s = w[q, a]
        base = 4 * conn[e, a // 2] + 2 * (a % 2)
        gen[base] += s * fx
        gen[base + 1] += s * fy


@njit(inline="always", **_JIT)
def transverse_damping_at(Sg, g, Ed, j, rx, ry, cw):
    """The transverse damping force ``cw (n . r_dot) n`` [N] (the internal force: it enters the
    equations of motion with a minus sign) at Gauss point g of element j, with the slope
    r' = (rx, ry), the unit normal n = (-ry, rx)/|r'|, the velocity r_dot = S e_dot
    (:func:`point_vector`) and ``cw`` the damping [N s/m^2] times the Gauss weight times L.  A
    belt that moves along its own path (r_dot parallel to r') feels none of it."""
    vx, vy = point_vector(Sg, g, Ed, j)
    q = cw * (rx * vy - ry * vx) / (rx * rx + ry * ry)
    return -q * ry, q * rx


@njit(inline="always", **_JIT)
def belt_forces(belt, E, Ed, n_dof):
    """Nodal generalised forces B^T (Q_gravity - (K_l + C_l) e - K_M e), Eqs. (6) and (9), of the
    :class:`~beltdrive.engine.model.BeltModel` ``belt`` at element coordinates E and rates Ed, with
    the transverse damping force ``-cT (n . r_dot) n`` per unit length where ``belt.cT`` > 0
    (:func:`transverse_damping_at`)."""
    conn = belt.conn
    dsdx = belt.dsdx
    wL = belt.wL
    EA = belt.EA
    etaA = belt.etaA
    Kb = belt.Kb
    cT = belt.cT
    Sg = belt.Sg
    grav = belt.grav
    n = E.shape[0]
    G = dsdx.shape[0]
    f = np.zeros(n_dof)
    F = np.empty(8)
    for j in range(n):
        for i in range(8):
            s = 0.0
            for k in range(8):
                s += Kb[i, k] * E[j, k]
            F[i] = s
        for g in range(G):
            rx, ry, rdx, rdy = gauss_slopes(dsdx, g, E, Ed, j)
            eps = 0.5 * ((rx * rx + ry * ry) - 1.0)
            epsd = rx * rdx + ry * rdy
            sig = (EA * eps + etaA * epsd) * wL[g]
            for a in range(4):
                c = dsdx[g, a] * sig
                F[2 * a] += c * rx
                F[2 * a + 1] += c * ry
            if cT > 0.0:
                fx, fy = transverse_damping_at(Sg, g, Ed, j, rx, ry, cT * wL[g])
                for a in range(4):
                    F[2 * a] += Sg[g, a] * fx
                    F[2 * a + 1] += Sg[g, a] * fy
        a0 = 4 * conn[j, 0]
        b0 = 4 * conn[j, 1]
        for k in range(4):
            f[a0 + k] += grav[j, k] - F[k]
            f[b0 + k] += grav[j, 4 + k] - F[4 + k]
    return f


@njit(**_JIT)
def skyline_envelope(A, tol):
    """First column of the lower envelope of each row of the symmetric matrix A
    (entries with |a_ij| <= tol count as zero)."""
    n = A.shape[0]
    first = np.empty(n, dtype=np.int64)
    for i in range(n):
        f = i
        for j in range(i):
            if abs(A[i, j]) > tol:
                f = j
                break
        first[i] = f
    return first


@njit(**_JIT)
def skyline_cholesky(A, first):
    """Cholesky factor L (A = L L^T, dense storage) computed within the envelope ``first``.

    The fill of a Cholesky factorisation stays inside the envelope, so only those entries are
    touched: O(n b^2) for a band of width b (plus the full last rows of a cyclic band).
    """
    n = A.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        fi = first[i]
        for j in range(fi, i + 1):
            s = A[i, j]
            k0 = max(fi, first[j])
            for k in range(k0, j):
                s -= L[i, k] * L[j, k]
            if j == i:
                if s <= 0.0:
                    raise ValueError("matrix is not positive definite")
                L[i, i] = math.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    return L


@njit(**_JIT)
def mass_solve(Ls, first, f):
    """M^-1 f for M = M_s (x) I_2: the solves with the scalar factor Ls over the even and the
    odd nodal dofs, done together (two independent chains of operations per row, and the
    reciprocals of the diagonal computed first: the substitutions are latency-bound)."""
    n = f.shape[0] // 2
    dinv = np.empty(n)
    for i in range(n):
        dinv[i] = 1.0 / Ls[i, i]
    out = f.copy()
    for i in range(n):
        s0 = out[2 * i]
        s1 = out[2 * i + 1]
        Li = Ls[i]
        for k in range(first[i], i):
            lk = Li[k]
            s0 -= lk * out[2 * k]
            s1 -= lk * out[2 * k + 1]
        out[2 * i] = s0 * dinv[i]
        out[2 * i + 1] = s1 * dinv[i]
    for i in range(n - 1, -1, -1):
        x0 = out[2 * i] * dinv[i]
        x1 = out[2 * i + 1] * dinv[i]
        out[2 * i] = x0
        out[2 * i + 1] = x1
        Li = Ls[i]
        for k in range(first[i], i):
            lk = Li[k]
            out[2 * k] -= lk * x0
            out[2 * k + 1] -= lk * x1
    return out
