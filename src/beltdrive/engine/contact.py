"""Contact kinematics and contact forces (Section 3: Eqs. 15-24, 28-29, 40).

For belt point r (= S(x) e) and wheel k (a pulley) of radius R, with the centre c and the rigid
velocity field ``v_b(x) = V + omega z x (x - O)`` its body states
(:class:`~beltdrive.engine.bodies.BodyState`): outward normal ``m = (r - c)/|r - c|``, tangent
``t = rot90(m)`` (the running direction on a counterclockwise wrap); gap ``g_N = |r - c| - R``
(negative: penetration); ``gN_dot = m . (r_dot - c_dot)``, ``gT_dot = t . (r_dot - v_b(C2))`` (the
belt's velocity relative to the wheel's material point at C2: the point at the belt point,
C2 = r, with ``contact.tangential_reference = "coincident"``, the default, or the surface point
C2 = c + R m with "surface"; a deviation from the paper where the gap is not zero, issue 13);
``g_ddot = W^T q_ddot + w``.  The belt part of W is ``S^T m`` (``S^T t``); the body part is the
body-Jacobian row ``G_N = -m . J(c)`` (``G_T = -t . J(C2)``), J(x) the Jacobian of the velocity of
the body's material point x with respect to the body's velocity coordinates (a pulley on a fixed
joint: ``-(c - P) x m``, ``-(C2 - P) x t``, Eqs. 15-24); w collects the quadratic velocity terms and
the body's bias accelerations.  G is also the map from the contact force to the generalised force
on the body.  A positive lambda_N pushes the belt away from the pulley, a positive lambda_T
pushes it forward along t (the paper's W_N has the opposite sign; the equations are the same).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .belt import add_point_force
from .constants import CLOSED_GAP_M, EDGE_GAP_FRACTION, JIT, SET_IMPACT, SET_SLIDING, SET_STICKING, STICK_MARGIN

__all__ = ["Kinematics", "ContactForces", "contact_kinematics", "contact_apply", "no_kinematics"]

_JIT = JIT


class Kinematics(NamedTuple):
    """Kinematics of the closed active points (arrays over those points: material point ``idx``,
    wheel ``pulley`` and the ``body`` carrying it, gaps and rates, normal ``m`` and tangent ``t``
    (n, 2), the body-Jacobian rows ``GN``, ``GT`` (n, nd) of W (body-local coordinates), the
    velocity terms ``wN``, ``wT``) and of all points (``g_all`` the gap to the nearest pulley
    ``k_all``; ``active``)."""

    idx: np.ndarray
    pulley: np.ndarray
    body: np.ndarray
    gN: np.ndarray
    gN_dot: np.ndarray
    gT_dot: np.ndarray
    m: np.ndarray
    t: np.ndarray
    GN: np.ndarray
    GT: np.ndarray
    wN: np.ndarray
    wT: np.ndarray
    g_all: np.ndarray
    k_all: np.ndarray
    active: np.ndarray


class ContactForces(NamedTuple):
    """Contact forces of the closed active points (``lamN``, ``lamT`` [N], ``sets`` SET_*), their
    generalised nodal force ``gen`` and the generalised force ``Q`` on the body coordinates
    (a pulley: the belt's torque about its joint [N m]); ``resid`` the residual of the LCP."""

    gen: np.ndarray
    Q: np.ndarray
    lamN: np.ndarray
    lamT: np.ndarray
    sets: np.ndarray
    resid: float


@njit(**_JIT)
def no_kinematics(n_points, nd):
    """The kinematics of a belt without contact: no closed point."""
    e = np.empty(0)
    ei = np.empty(0, dtype=np.int64)
    eg = np.empty((0, nd))
    return Kinematics(ei, ei, ei, e, e, e, np.empty((0, 2)), np.empty((0, 2)), eg, eg, e, e, np.full(n_points, np.inf),
                      np.zeros(n_points, dtype=np.int64), np.zeros(n_points, dtype=np.bool_))


@njit(inline="always", **_JIT)
def contact_kinematics(contact, pulleys, bodies, bs, E, Ed):
    """Gaps of all possible contact points, the active closed ones and their kinematics
    (Eqs. 15-24), as a :class:`Kinematics`.

    A point is active when it is listed in ``contact.points``, or lies on an element entering or
    leaving a pulley (one node on it, the other off it; a node is on when its gap is below
    ``EDGE_GAP_FRACTION`` L^2/(2R)).  Each point is paired with its nearest pulley; it is closed
    when its gap is at most ``CLOSED_GAP_M`` (1e-12 m, not 0: the laid belt's ties).
    """
    elem = contact.elem
    S4 = contact.S4
    always = contact.always
    first_pt = contact.first_pt
    L = contact.L
    coincident = contact.coincident
    radius = pulleys.radius
    wheel_body = bodies.wheel_body
    nd = bodies.free.shape[1]
    P = elem.shape[0]
    npul = radius.shape[0]
    n = E.shape[0]
    cs = bs.c
    Ob = bs.O
    Vb = bs.V
    Jb = bs.J
    bias = bs.bias
    r = np.empty((P, 2))
    v = np.empty((P, 2))
    g_all = np.empty(P)
    k_all = np.empty(P, dtype=np.int64)
    for p in range(P):
        j = elem[p]
        rx = 0.0
        ry = 0.0
        vx = 0.0
        vy = 0.0
        for a in range(4):
            s = S4[p, a]
            rx += s * E[j, 2 * a]
            ry += s * E[j, 2 * a + 1]
            vx += s * Ed[j, 2 * a]
            vy += s * Ed[j, 2 * a + 1]
        r[p, 0] = rx
        r[p, 1] = ry
        v[p, 0] = vx
        v[p, 1] = vy
        best = np.inf
        kb = 0
        for k in range(npul):
            dx = rx - cs[k, 0]
            dy = ry - cs[k, 1]
            gk = math.sqrt(dx * dx + dy * dy) - radius[k]
            if gk < best:
                best = gk
                kb = k
        g_all[p] = best
        k_all[p] = kb
    # Elements entering or leaving a pulley (one node on it, the other off it).
    on = np.empty(n, dtype=np.bool_)
    for j in range(n):
        best = np.inf
        kb = 0
        for k in range(npul):
            dx = E[j, 0] - cs[k, 0]
            dy = E[j, 1] - cs[k, 1]
            gk = math.sqrt(dx * dx + dy * dy) - radius[k]
            if gk < best:
                best = gk
                kb = k
        on[j] = best <= EDGE_GAP_FRACTION * L * L / (2.0 * radius[kb])
    edge = np.empty(n, dtype=np.bool_)
    for j in range(n):
        edge[j] = on[j] != on[(j + 1) % n]
    active = np.empty(P, dtype=np.bool_)
    cnt = 0
    for p in range(P):
        j = elem[p]
        a = always[p] or edge[j] or (first_pt[p] and edge[(j - 1 + n) % n])
        active[p] = a
        if a and g_all[p] <= CLOSED_GAP_M:
            cnt += 1
    idx = np.empty(cnt, dtype=np.int64)
    c = 0
    for p in range(P):
        if active[p] and g_all[p] <= CLOSED_GAP_M:
            idx[c] = p
            c += 1
    kk = np.empty(cnt, dtype=np.int64)
    kb = np.empty(cnt, dtype=np.int64)
    gN = np.empty(cnt)
    gN_dot = np.empty(cnt)
    gT_dot = np.empty(cnt)
    m = np.empty((cnt, 2))
    t = np.empty((cnt, 2))
    GN = np.empty((cnt, nd))
    GT = np.empty((cnt, nd))
    wN = np.empty(cnt)
    wT = np.empty(cnt)
    for i in range(cnt):
        p = idx[i]
        k = k_all[p]
        kk[i] = k
        kb[i] = wheel_body[k]
        gN[i] = g_all[p]
        R = radius[k]
        w = bs.w[k]
        dx = r[p, 0] - cs[k, 0]
        dy = r[p, 1] - cs[k, 1]
        rho = math.sqrt(dx * dx + dy * dy)
        mx = dx / rho
        my = dy / rho
        tx = -my
        ty = mx
        # centre relative to the body's reference point O, and its velocity V + omega z x (c - O)
        cPx = cs[k, 0] - Ob[k, 0]
        cPy = cs[k, 1] - Ob[k, 1]
        cdx = w * (-cPy)
        cdy = w * cPx
        # Tangential reference point C2 - O (issue 13): the wheel's material point at the belt
        # point, c + rho m ("coincident"), or the surface point c + R m ("surface").
        radT = rho if coincident else R
        C2x = cPx + radT * mx
        C2y = cPy + radT * my
        v2x = Vb[k, 0] + w * (-C2y)
        v2y = Vb[k, 1] + w * C2x
        ddx = v[p, 0] - (Vb[k, 0] + cdx)
        ddy = v[p, 1] - (Vb[k, 1] + cdy)
        gnd = mx * ddx + my * ddy
        tdd = tx * ddx + ty * ddy
        relx = v[p, 0] - v2x
        rely = v[p, 1] - v2y
        gtd = tx * relx + ty * rely
        f = tdd / rho
        mdx = tx * f
        mdy = ty * f
        tdx = -mx * f
        tdy = -my * f
        aOx = bias[k, 0]
        aOy = bias[k, 1]
        ab = bias[k, 2]
        crossN = cPx * my - cPy * mx  # (c - O) x m = m . (z x (c - O))
        crossT = C2x * ty - C2y * tx  # (C2 - O) x t
        # m . (r_ddot - c_ddot) without the accelerations of the coordinates: omega^2 m.(c - O)
        # minus the bias accelerations of the centre, plus m_dot . (r_dot - c_dot)
        wN[i] = (w * w * (mx * cPx + my * cPy) - ((mx * aOx + my * aOy) + ab * crossN)) + tdd * tdd / rho
        ux = v[p, 0] - Vb[k, 0] if coincident else cdx + R * mdx  # d(C2 - O)/dt
        uy = v[p, 1] - Vb[k, 1] if coincident else cdy + R * mdy
        wT[i] = ((tdx * relx + tdy * rely) - w * (ux * ty - uy * tx)) - ((tx * aOx + ty * aOy) + ab * crossT)
        # body-Jacobian rows: G = -d . J(x), J(x) = JV + (z x (x - O)) Jw
        for e in range(nd):
            GN[i, e] = -((mx * Jb[k, 0, e] + my * Jb[k, 1, e]) + crossN * Jb[k, 2, e])
            GT[i, e] = -((tx * Jb[k, 0, e] + ty * Jb[k, 1, e]) + crossT * Jb[k, 2, e])
        gN_dot[i] = gnd
        gT_dot[i] = gtd
        m[i, 0] = mx
        m[i, 1] = my
        t[i, 0] = tx
        t[i, 1] = ty
    return Kinematics(idx, kk, kb, gN, gN_dot, gT_dot, m, t, GN, GT, wN, wT, g_all, k_all, active)


@njit(inline="always", **_JIT)
def contact_apply(sol, sets_, kin, contact, belt, bodies, n_dof, nb, data):
    """Contact forces from the LCP solution (Eq. 40 and the sliding law), their generalised
    nodal force and the generalised force ``G^T lambda`` on the body coordinates (``nb`` of them);
    stores the basis in ``data`` for the next warm start.

    ``sol``: the :class:`~beltdrive.engine.lcp.solve.LCPSolution` (scaled), ``sets_`` the
    :class:`~beltdrive.engine.lcp.assemble.ContactSets`.  Returns :class:`ContactForces`; its
    ``resid`` is the residual of the unscaled LCP, ``max |A (dsc x) + b - y / dsc| =
    max |y_exact - y| / dsc``.
    """
    x = sol.x
    y = sol.y
    y_exact = sol.y_exact
    basis = sol.basis
    has_lcp = sol.size >= 0
    dsc = sol.dsc
    iS = sets_.iS
    iN = sets_.iN
    iH = sets_.iH
    impact = sets_.impact
    lamS = sets_.lamS
    stick = sets_.stick
    sgn = sets_.sgn
    mu = sets_.mu
    mu0 = sets_.mu0
    idx = kin.idx
    kb = kin.body
    m = kin.m
    t = kin.t
    GN = kin.GN
    GT = kin.GT
    n = idx.shape[0]
    dof0 = bodies.dof0
    ndof = bodies.ndof
    elem = contact.elem
    S4 = contact.S4
    conn = belt.conn
    memN = data.memN
    memH = data.memH
    memK = data.memK
    nS = iS.shape[0]
    nN = iN.shape[0]
    nH = iH.shape[0]
    lamN = np.zeros(n)
    lamT = np.zeros(n)
    sets = np.zeros(n, dtype=np.int64)
    for q in range(nS):
        i = iS[q]
        lamN[i] = lamS[i]
        if not stick[i]:
            lamT[i] = -mu[i] * sgn[i] * lamS[i]
        sets[i] = SET_IMPACT
    resid = 0.0
    if has_lcp:
        size = x.shape[0]
        xu = np.empty(size)
        for r in range(size):
            xu[r] = dsc[r] * x[r]
        for r in range(size):
            resid = max(resid, abs(y_exact[r] - y[r]) / dsc[r])
        for r in range(nN):
            memN[idx[iN[r]]] = basis[r]
        for r in range(nH):
            memH[idx[iH[r]]] = basis[nN + r]
            memK[idx[iH[r]]] = basis[nN + nH + r]
        if nN:
            posN = np.full(n, -1, dtype=np.int64)
            for r in range(nN):
                posN[iN[r]] = r
                lamN[iN[r]] = xu[r]
            for r in range(nH):
                i = iH[r]
                base = xu[posN[i]] if not impact[i] else lamS[i]
                lamT[i] = xu[nN + r] - mu0[i] * base
            for r in range(nN):
                i = iN[r]
                if not stick[i]:
                    lamT[i] = -mu[i] * sgn[i] * lamN[i]  # branch: sliding
                sets[i] = SET_SLIDING
            for r in range(nN):
                i = iN[r]
                if stick[i] and abs(lamT[i]) < mu0[i] * lamN[i] * (1.0 - STICK_MARGIN):
                    sets[i] = SET_STICKING  # branch: sticking
        else:
            for r in range(nH):
                i = iH[r]
                lamT[i] = xu[r] - mu0[i] * lamS[i]
    gen = np.zeros(n_dof)
    Q = np.zeros(nb)
    for i in range(n):
        p = idx[i]
        j = elem[p]
        Fx = m[i, 0] * lamN[i] + t[i, 0] * lamT[i]
        Fy = m[i, 1] * lamN[i] + t[i, 1] * lamT[i]
        add_point_force(gen, S4, p, conn, j, Fx, Fy)
        b = kb[i]
        o = dof0[b]
        for e in range(ndof[b]):
            Q[o + e] += GN[i, e] * lamN[i] + GT[i, e] * lamT[i]
    return ContactForces(gen, Q, lamN, lamT, sets, resid)
