"""Moreau-Jean time stepping (issue 10): a theta-method with an impulse-level contact LCP per step,
compiled, over the same model and data as RK4 (:mod:`beltdrive.engine.integrate`).

The step from (t_k, q_k, v_k) to t_{k+1} = t_k + h (v: the belt's nodal rates; the bodies'
coordinates and velocity coordinates are integrated alongside, see below)::

    W = M + h theta C_t + h^2 theta^2 K_t                          (iteration matrix)
    v_free = v_k + W^-1 (h f(q_k, v_k) - h^2 theta K_t v_k)        (smooth forces, linearised once)
    v+     = v_free + W^-1 H P                                     (contact impulses P)
    q_{k+1} = q_k + h ((1 - theta) v_k + theta v+)

with f the belt's smooth nodal force (axial elasticity, Kelvin damping, bending, gravity: Eqs. 6,
9; :func:`~beltdrive.engine.belt.belt_forces`) and K_t, C_t its analytic tangent stiffness and
damping (:mod:`beltdrive.engine.tangent`): the step applies the linearised force
``f(q_k, v_k) - K_t h theta v_th - C_t theta (v+ - v_k)``, the smooth force at
``(q_k + h theta v_th, v_th)`` to first order (``v_th`` below); W is factorised in its envelope
(banded plus the closure of the loop).  The bodies (:mod:`beltdrive.engine.bodies`, through its interface only:
:func:`~beltdrive.engine.bodies.body_kinematics`, :func:`~beltdrive.engine.bodies.body_forces`,
the inverse-inertia blocks): a free coordinate takes ``u_free = u_k + M_b^-1 h Q`` (Q the
applied forces at t_k + theta h and the weight at the coordinates of t_k; a pulley: h torque /
J_P) plus ``M_b^-1 G^T P``, the contact impulse through the body-Jacobian rows G of its points; a
prescribed (speed-driven) coordinate has its profile's value at t_{k+1}.

Contact.  The points and their kinematics are those of
:func:`~beltdrive.engine.contact.contact_kinematics` at the predictor
``q* = q_k + h (1 - theta) v_k`` (so that ``q_{k+1} = q* + h theta v+``; the middle of the step
for theta = 1/2), with a look-ahead: every active point whose gap is below ``lookahead_m`` is a
candidate, and a candidate enters the contact problem when it is closed or would close during
the step without contact impulses (``g*_N + h theta min(0, U_N,free) <= 0``).  With the
relative velocities at the end of the step ``U+ = U_free + D P`` (Delassus matrix
``D = H^T W^-1 H`` plus ``G_r M_b^-1 G_c^T`` for two rows on the same body b: the
body-Jacobian rows of :func:`~beltdrive.engine.contact.contact_kinematics` through the body's
inverse-inertia block, zero on prescribed coordinates; nothing here knows which kind of body a
point lies on), the impulses solve

* Signorini with a gap-stabilising term, ``U_N+ + gamma g*_N / (h theta) >= 0 _|_ P_N >= 0``
  (the gap after the step, g*_N + h theta U_N+ to first order, is at least (1 - gamma) g*_N;
  gamma = 1 closes it, a position-level law as Stewart-Trinkle's and Anitescu-Potra's, but leaves
  a penetrating point moving away at -g*_N / (h theta); ``solver.gap_stabilisation``, default
  1/2, closes half of it per step; restitution 0);
* planar Coulomb as complementarity: ``U_T+ = kappa_1 - kappa_2``,
  ``P_T + mu P_N >= 0 _|_ kappa_1 >= 0``, ``mu P_N - P_T >= 0 _|_ kappa_2 >= 0``;

the LCP of Eqs. (36)-(39) in impulses and velocities (every point a member of I_N and of I_H: no
impact set, no velocity tolerance), solved by the engine's policy
(:func:`~beltdrive.engine.lcp.solve.solve_lcp_geo`: warm start from the previous basis, Lemke,
retry; every solution checked) without forming D: its basis systems are solved through W and
its products applied through W's factor (:mod:`beltdrive.engine.lcp.saddle`), and turned into
impulses by
:func:`~beltdrive.engine.contact.contact_apply`.  A sticking point ends the step with U_T+ = 0 to
solver precision.  :mod:`beltdrive.engine.moreau_system` is the Python side (a system whose
samples record the impulses).  Choices (documented in the README):

* impacts: restitution 0; the penalty law of I_S (Eq. 29) is not used;
* mu0 != mu: a point's cone is mu0 where its previous LCP solution stuck (the warm-start memory
  ``data.memN/memH/memK``: lambda_N and lambda_H01 basic, kappa_2 not; also at its first
  contact), mu where it slid.

Energy.  Each step adds its energy flows to ``MoreauParams.energy`` (:data:`ENERGY_TERMS`;
samples record the sums, :mod:`beltdrive.energy` balances them).  Multiplying the step's
momentum balance ``M (v+ - v_k) = h f_theta + H P`` (and the bodies' ``M_b (u+ - u_k) = h Q +
G^T P + R``, R the joint impulse of prescribed coordinates) by the theta-weighted velocities
``v_th = (1 - theta) v_k + theta v+``, for which ``q_{k+1} - q_k = h v_th``, gives exactly::

    W_drive + W_body + W_belt + W_N + W_T = dKE_belt + dKE_bodies + D_num,
    D_num = (theta - 1/2) (dv^T M dv + du^T M_b du) >= 0,

the numerical dissipation of the theta-method; ``W_N``, ``W_T`` the impulses' work
``P . U_th``, ``W_belt = v_th^T (M dv - H P)`` the work of the belt's smooth forces, which is
``-dU - D_damp`` (strain energy, Kelvin damping ``h v_th^T C_t v_th``) to the order of the
method.  Physically ``W_drive = dKE + dU + D_damp + D_friction + D_impact`` (+ the bodies'
bearing and arm terms); what the step dissipates beyond that is ``D_num``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .belt import belt_forces, gather_elements, skyline_envelope
from .bodies import add_generalised_forces, body_forces, body_kinematics, inverse_inertia
from .constants import (C_LCP_SOLVES, C_MAX_LCP_RESIDUAL, C_MAX_LCP_SIZE, C_MAX_PENETRATION, C_RHS, JIT,
                        MJ_MAX_PIVOT_ROUNDS, MJ_MAX_STALLS, STATUS_DIVERGED, STATUS_LCP_FAILED, STATUS_OK)
from .contact import Kinematics, contact_apply, contact_kinematics
from .output import _hub_forces
from .lcp.assemble import ContactSets, ScaledLCP
from .lcp.saddle import SaddleGeometry, approximate_scaling, saddle_factor_buffers
from .lcp.solve import solve_lcp_geo
from .tangent import assemble_dense, element_tangents, envelope_lu, envelope_solve, iteration_matrix_into

__all__ = ["MoreauParams", "ENERGY_TERMS", "N_ENERGY", "moreau_params", "point_columns", "impulse_lcp", "moreau_step",
           "moreau_steps", "moreau_stepper"]


class MoreauParams(NamedTuple):
    """The method's settings and constants: ``theta``, ``gamma`` (gap stabilisation), ``lookahead``
    [m]; the nodal mass matrix ``M`` and the envelope ``first`` of W; the pulleys with the
    look-ahead added to their radii (``pulleys_la``); the contact model of the LCP solve (its basis
    systems solved through W: :mod:`~beltdrive.engine.lcp.saddle`).
    ``last_*`` (P,) hold the last step's contact impulses per material point [N s]
    (``last_pulley`` -1: not in the contact problem), relative tangential velocity at the end of
    the step [m/s], cone; ``last_Q`` (nb,) the belt's generalised impulse ``G^T P`` on the body
    coordinates (a pulley: its torque impulse [N m s];
    :func:`~beltdrive.engine.bodies.wheel_torques` maps it to the wheels), ``last_h`` [s] the
    step; ``last_F`` (npul, 2) the impulse of the belt on each pulley's hub [N s] (minus the sum
    of ``P_N m + P_T t`` over its points, along the directions of the step's contact problem);
    ``acc_PN``, ``acc_PT``, ``acc_Q``, ``acc_F`` the impulses summed since the output last read
    them, over ``acc_time`` [s] (the output's forces: their mean over the output interval, sum /
    time);
    ``energy`` (:data:`N_ENERGY`,) the energy flows since the start [J], summed step by step and
    never reset (:data:`ENERGY_TERMS`, module notes *Energy*).  ``W`` (2, n_dof, n_dof) is the
    step's buffer of the iteration matrix and its factor, its lower and its transposed upper
    triangle (zero outside the envelope, :func:`~beltdrive.engine.tangent.iteration_matrix_into`);
    ``W0`` the same before the factorisation (its envelope), ``K`` (2 (nq + 2 P)^2,) the buffer
    of the saddle-point factor of the basis solves (:class:`~beltdrive.engine.lcp.saddle.SaddleGeometry`;
    only envelopes are written, so most of it is never touched)."""

    theta: float
    gamma: float
    lookahead: float
    M: np.ndarray
    first: np.ndarray
    pulleys_la: object
    contact_lcp: object
    last_pulley: np.ndarray
    last_PN: np.ndarray
    last_PT: np.ndarray
    last_UT: np.ndarray
    last_mu: np.ndarray
    last_Q: np.ndarray
    last_h: np.ndarray
    last_F: np.ndarray
    acc_PN: np.ndarray
    acc_PT: np.ndarray
    acc_Q: np.ndarray
    acc_F: np.ndarray
    acc_time: np.ndarray
    energy: np.ndarray
    W: np.ndarray
    W0: np.ndarray
    K: np.ndarray


#: the energy flows of :attr:`MoreauParams.energy`, in its order (names of the recorded variables)
ENERGY_TERMS = ("drive_work_J", "body_force_work_J", "belt_force_work_J", "damping_dissipation_J",
                "normal_contact_work_J", "friction_work_J", "numerical_dissipation_J")
E_DRIVE, E_BODY, E_BELT, E_DAMP, E_NORMAL, E_FRICTION, E_NUMERICAL = range(7)
N_ENERGY = len(ENERGY_TERMS)


def moreau_params(system, theta: float, gamma: float, lookahead_m: float = 2e-3) -> MoreauParams:
    """The :class:`MoreauParams` of ``system`` (a :class:`~beltdrive.engine.system.System`) with
    ``theta`` and the gap stabilisation ``gamma`` (no defaults here: the drive's ``solver.theta``
    and ``solver.gap_stabilisation`` are the defaults, through
    :func:`~beltdrive.engine.moreau_system.with_moreau`)."""
    model = system.model
    nq = model.layout.nq
    conn = model.belt.conn
    pattern = assemble_dense(conn, np.ones((conn.shape[0], 8, 8)), nq)
    first = skyline_envelope(pattern, 0.0)
    P = model.contact.elem.shape[0]
    pul = model.pulleys
    return MoreauParams(theta=float(theta), gamma=float(gamma), lookahead=float(lookahead_m),
                        M=np.ascontiguousarray(system.mesh.mbar, dtype=float), first=first,
                        pulleys_la=pul._replace(radius=pul.radius + float(lookahead_m)),
                        contact_lcp=model.contact._replace(structured=True),
                        last_pulley=np.full(P, -1, dtype=np.int64), last_PN=np.zeros(P), last_PT=np.zeros(P),
                        last_UT=np.zeros(P), last_mu=np.zeros(P), last_Q=np.zeros(model.layout.nb),
                        last_h=np.zeros(1), last_F=np.zeros((pul.radius.shape[0], 2)), acc_PN=np.zeros(P),
                        acc_PT=np.zeros(P), acc_Q=np.zeros(model.layout.nb),
                        acc_F=np.zeros((pul.radius.shape[0], 2)), acc_time=np.zeros(1), energy=np.zeros(N_ENERGY),
                        W=np.zeros((2, nq, nq)), W0=np.zeros((2, nq, nq)),
                        K=np.zeros(2 * (nq + 2 * P) ** 2))


@njit(**JIT)
def point_columns(contact, conn, idx, d):
    """The belt part of the columns of H for unit forces d (n, 2) at the material points ``idx``:
    the nodal dofs ``hi`` (n, 8) and weights ``hv`` (n, 8) of ``S(x_p)^T d``."""
    n = idx.shape[0]
    hi = np.empty((n, 8), dtype=np.int64)
    hv = np.empty((n, 8))
    for i in range(n):
        p = idx[i]
        j = contact.elem[p]
        for a in range(4):
            base = 4 * conn[j, a // 2] + 2 * (a % 2)
            s = contact.S4[p, a]
            hi[i, 2 * a] = base
            hi[i, 2 * a + 1] = base + 1
            hv[i, 2 * a] = s * d[i, 0]
            hv[i, 2 * a + 1] = s * d[i, 1]
    return hi, hv


@njit(**JIT)
def impulse_lcp(Uf, gterm, mu, guess, dsc):
    """The impulse-level LCP of a step (module notes), scaled by ``dsc`` (3 nc,;
    :func:`~beltdrive.engine.lcp.saddle.approximate_scaling`): the points' free relative
    velocities ``Uf`` (2 nc,: normal, then tangential) [m/s], the gap-stabilising term ``gterm``
    (nc,) [m/s], the cones ``mu`` (nc,) and the guessed basis.  Unknowns ``x = [P_N, P_H01,
    kappa_2]`` with ``P_T = P_H01 - mu P_N``, ``b = [Uf_N + gterm, Uf_T, 0]``.  The matrix
    ``A = D T`` (D the Delassus matrix, T the map to [P_N, P_T]) is not formed here: the warm
    start applies it through W's factor and forms it only for a dense solve
    (:mod:`beltdrive.engine.lcp.saddle`), so ``Am`` is empty and ``maxabs_As`` is the bound
    ``1 + max mu`` of the mechanical block (scaled to a diagonal near one; for the tolerances'
    scale) or the largest constant entry.  Returns the
    :class:`~beltdrive.engine.lcp.assemble.ScaledLCP`."""
    nc = mu.shape[0]
    size = 3 * nc
    b = np.zeros(size)
    mx = 1.0
    for i in range(nc):
        b[i] = Uf[i] + gterm[i]
        b[nc + i] = Uf[nc + i]
        mx = max(mx, 1.0 + mu[i], abs(dsc[nc + i]), abs(2.0 * mu[i] * dsc[i]))
    bs = dsc * b
    return ScaledLCP(b, dsc, np.empty((0, 0)), bs, guess, mx, (nc, nc, np.arange(nc), mu.copy()))


@njit(inline="always", **JIT)
def _dot_cols(hi, hv, r, x):
    s = 0.0
    for k in range(8):
        s += hv[r, k] * x[hi[r, k]]
    return s


@njit(inline="always", **JIT)
def _body_dot(G, r, b, dof0, ndof, u):
    """``G[r] . u_b``: body-Jacobian row r (body-local coordinates) times the velocity coordinates
    of its body b."""
    s = 0.0
    o = dof0[b]
    for e in range(ndof[b]):
        s += G[r, e] * u[o + e]
    return s


@njit(inline="always", **JIT)
def _subset(kin, keep):
    return Kinematics(kin.idx[keep], kin.pulley[keep], kin.body[keep], kin.gN[keep], kin.gN_dot[keep],
                      kin.gT_dot[keep], kin.m[keep], kin.t[keep], kin.GN[keep], kin.GT[keep], kin.wN[keep],
                      kin.wT[keep], kin.g_all, kin.k_all, kin.active)


@njit(**JIT)
def _energy_flows(model, par, h, v, v_new, u0, u_new, Ct, HP, Qb, Q_ext, Q_imp, bs0, free_c):
    """Add the step's energy flows to ``par.energy`` (module notes *Energy*); the contact
    impulses' work is added where the impulses are known.  With the theta-weighted velocities
    ``v_th = (1 - theta) v_k + theta v+`` (``q_{k+1} - q_k = h v_th``) and ``dv = v+ - v_k``:
    numerical dissipation ``(theta - 1/2) (dv^T M dv + du^T M_b du)``; the belt's internal and
    gravity forces ``v_th^T (M dv - H P)`` (what the step applied); the Kelvin damping's
    dissipation ``h v_th^T C_t v_th`` (the work of the step's damping force, C_t at q_k); on each
    body coordinate the drives' work ``u_th (h Q_ext + R)`` with R the joint impulse of a prescribed coordinate
    ``(M_b du - h Q - G^T P)``, and the other body forces' (bearing damping, arm, weight)
    ``u_th h (Q - Q_ext)``."""
    bodies = model.bodies
    conn = model.belt.conn
    nq = v.shape[0]
    th = par.theta
    M = par.M
    first = par.first
    dv = v_new - v
    vth = (1.0 - th) * v + th * v_new
    # M dv over the envelope (M symmetric, its pattern inside W's envelope)
    Mdv = np.zeros(nq)
    for i in range(nq):
        Mdv[i] += M[i, i] * dv[i]
        for j in range(first[i], i):
            m = M[i, j]
            if m != 0.0:
                Mdv[i] += m * dv[j]
                Mdv[j] += m * dv[i]
    num = 0.0
    wbelt = 0.0
    for i in range(nq):
        num += dv[i] * Mdv[i]
        wbelt += vth[i] * (Mdv[i] - HP[i])
    damp = 0.0
    for j in range(conn.shape[0]):
        a0 = 4 * conn[j, 0]
        b0 = 4 * conn[j, 1]
        for r in range(8):
            gr = a0 + r if r < 4 else b0 + r - 4
            s = 0.0
            for c in range(8):
                gc = a0 + c if c < 4 else b0 + c - 4
                s += Ct[j, r, c] * vth[gc]
            damp += vth[gr] * s
    wdrive = 0.0
    wbody = 0.0
    for b in range(bodies.kind.shape[0]):
        o = bodies.dof0[b]
        n = bodies.ndof[b]
        for d in range(n):
            i = o + d
            Mdu = 0.0
            for e in range(n):
                Mdu += bs0.M[b, d, e] * (u_new[o + e] - u0[o + e])
            du = u_new[i] - u0[i]
            uth = (1.0 - th) * u0[i] + th * u_new[i]
            num += du * Mdu
            R = 0.0 if free_c[i] else Mdu - h * Qb[i] - Q_imp[i]
            wdrive += uth * (h * Q_ext[i] + R)
            wbody += uth * h * (Qb[i] - Q_ext[i])
    par.energy[E_DRIVE] += wdrive
    par.energy[E_BODY] += wbody
    par.energy[E_BELT] += wbelt
    par.energy[E_DAMP] += h * damp
    par.energy[E_NUMERICAL] += (th - 0.5) * num


@njit(**JIT)
def moreau_step(model, data, par, t, y, h):
    """One Moreau-Jean step of size h from (t, y): ``(status, y_new)`` (y_new = y unless OK)."""
    belt = model.belt
    pul = model.pulleys
    bodies = model.bodies
    con = model.contact
    nq = model.layout.nq
    nb = model.layout.nb
    dof0 = bodies.dof0
    ndof = bodies.ndof
    th = par.theta
    cnt = data.counters
    cnt[C_RHS] += 1
    q = y[:nq]
    v = y[nq:2 * nq]
    qb = y[2 * nq:2 * nq + nb].copy()
    ub_s = y[2 * nq + nb:].copy()
    # the bodies at t_k (velocity coordinates, prescribed ones from their profile), their
    # prescribed velocities at t_{k+1} and their applied forces at t_k + theta h
    bs0 = body_kinematics(model, t, qb, ub_s)
    u0 = bs0.u
    u_next = body_kinematics(model, t + h, qb, ub_s).u
    bsm = body_kinematics(model, t + th * h, qb, ub_s)
    Qb = body_forces(model, qb, bsm)
    free_c = np.zeros(nb, dtype=np.bool_)  # the free body coordinates
    for bb in range(bodies.kind.shape[0]):
        for e in range(ndof[bb]):
            free_c[dof0[bb] + e] = bodies.free[bb, e]
    conn = belt.conn
    E = gather_elements(q, conn)
    Ed = gather_elements(v, conn)
    f = belt_forces(belt, E, Ed, nq)
    Kt, Ct = element_tangents(belt, E, Ed)
    Lo = par.W[0]
    Up = par.W[1]
    iteration_matrix_into(Lo, Up, par.first, par.M, conn, Kt, Ct, h * th, h * h * th * th)
    W0 = par.W0
    for i in range(nq):  # W before its factorisation, for the saddle-point basis solves
        for j in range(par.first[i], i + 1):
            W0[0, i, j] = Lo[i, j]
            W0[1, i, j] = Up[i, j]
    if not envelope_lu(Lo, Up, par.first):
        return STATUS_DIVERGED, y
    first = par.first
    # right-hand side h f - h^2 theta K_t v, K_t v element by element
    r = np.empty((nq, 1))
    for i in range(nq):
        r[i, 0] = h * f[i]
    c2 = h * h * th
    for j in range(conn.shape[0]):
        a0 = 4 * conn[j, 0]
        b0 = 4 * conn[j, 1]
        for rr in range(8):
            s = 0.0
            for cc in range(8):
                s += Kt[j, rr, cc] * Ed[j, cc]
            gr = a0 + rr if rr < 4 else b0 + rr - 4
            r[gr, 0] -= c2 * s
    envelope_solve(Lo, Up, first, r)
    v_free = v + r[:, 0]
    # u_free = u_k + M_b^-1 (h Q) on the free coordinates, the profile's value at t_{k+1} elsewhere
    hQ = np.empty(nb)
    for i in range(nb):
        hQ[i] = h * Qb[i]
    du = np.zeros(nb)
    add_generalised_forces(bodies, bs0, du, hQ)
    u_free = np.empty(nb)
    for i in range(nb):
        u_free[i] = u0[i] + du[i] if free_c[i] else u_next[i]
    v_new = v_free
    u_new = u_free.copy()
    Q_imp = np.zeros(nb)
    HP = np.zeros(nq)  # the contact impulse on the belt's coordinates, H P
    par.last_pulley[:] = -1
    par.last_PN[:] = 0.0
    par.last_PT[:] = 0.0
    par.last_UT[:] = 0.0
    par.last_F[:, :] = 0.0
    par.last_h[0] = h
    if con.enabled:
        # contact kinematics at the predictor q* = q_k + h (1 - theta) v_k, from which the end of
        # the step is q_{k+1} = q* + h theta v+ (the impulses act along the normals of the
        # middle of the step for theta = 1/2; at q_k they would lag by half a step, a tangential
        # bias of the normal force of order omega h / 2)
        c1 = h * (1.0 - th)
        qs = np.empty(nq)
        for i in range(nq):
            qs[i] = q[i] + c1 * v[i]
        qbs = np.empty(nb)
        for i in range(nb):
            qbs[i] = qb[i] + c1 * u0[i]
        Es = gather_elements(qs, conn)
        bss = body_kinematics(model, t, qbs, ub_s)  # the bodies at the predictor
        kin0 = contact_kinematics(con, par.pulleys_la, bodies, bss, Es, Ed)
        la = par.lookahead
        pen = 0.0
        for p in range(kin0.active.shape[0]):
            if kin0.active[p]:
                pen = max(pen, -(kin0.g_all[p] + la))
        cnt[C_MAX_PENETRATION] = max(cnt[C_MAX_PENETRATION], pen)
        n0 = kin0.idx.shape[0]
        if n0 > 0:
            hi0, hv0 = point_columns(con, conn, kin0.idx, kin0.m)
            nk = 0
            keep = np.empty(n0, dtype=np.int64)
            for i in range(n0):
                uN = _dot_cols(hi0, hv0, i, v_free) + _body_dot(kin0.GN, i, kin0.body[i], dof0, ndof, u_free)
                if kin0.gN[i] + la + h * th * min(uN, 0.0) <= 0.0:
                    keep[nk] = i
                    nk += 1
            kin = _subset(kin0, keep[:nk])
            nc = nk
            if nc > 0:
                hiN, hvN = point_columns(con, conn, kin.idx, kin.m)
                hiT, hvT = point_columns(con, conn, kin.idx, kin.t)
                n2 = 2 * nc
                nd = kin.GN.shape[1]
                Uf = np.empty(n2)  # the free relative velocities, normal then tangential
                for i in range(nc):
                    b_ = kin.body[i]
                    Uf[i] = _dot_cols(hiN, hvN, i, v_free) + _body_dot(kin.GN, i, b_, dof0, ndof, u_free)
                    Uf[nc + i] = _dot_cols(hiT, hvT, i, v_free) + _body_dot(kin.GT, i, b_, dof0, ndof, u_free)
                mu = np.empty(nc)
                for i in range(nc):
                    p = kin.idx[i]
                    stuck = data.memN[p] and data.memH[p] and not data.memK[p]
                    mu[i] = pul.mu0[kin.pulley[i]] if stuck else pul.mu[kin.pulley[i]]
                gterm = np.empty(nc)  # the gap-stabilising term gamma g*_N / (h theta)
                guess = np.empty(3 * nc, dtype=np.bool_)
                for i in range(nc):
                    gterm[i] = par.gamma * (kin.gN[i] + la) / (h * th)
                    p = kin.idx[i]
                    guess[i] = data.memN[p]
                    guess[nc + i] = data.memH[p]
                    guess[2 * nc + i] = data.memK[p]
                Phi = np.zeros((bodies.free.shape[0], nd, nd))
                for bb in range(bodies.free.shape[0]):
                    inverse_inertia(bodies, bss, bb, Phi[bb])
                dsc = approximate_scaling(con.cc, kin.idx, kin.body, kin.GN, kin.GT, Phi, nc)
                prob = impulse_lcp(Uf, gterm, mu, guess, dsc)
                ar = np.arange(nc)
                z = np.zeros(nc)
                sets_ = ContactSets(np.empty(0, dtype=np.int64), ar, ar.copy(), np.zeros(nc, dtype=np.bool_), z,
                                    np.ones(nc, dtype=np.bool_), z.copy(), mu.copy(), mu.copy())
                geo = SaddleGeometry(dsc, prob.b, prob.bs, prob.ks, prob.maxabs_As, par.contact_lcp.check_tol, mu,
                                     W0, par.W, first, conn, con.elem[kin.idx], hiN, hvN, hiT, hvT, kin.body, kin.GN,
                                     kin.GT, Phi, par.K, np.empty((n2, n2)), np.zeros(1, dtype=np.bool_),
                                     saddle_factor_buffers(nq, nc, Phi.shape[0], nd))
                sol = solve_lcp_geo(prob, nc, nc, geo, par.contact_lcp, data, MJ_MAX_PIVOT_ROUNDS, MJ_MAX_STALLS)
                cnt[C_LCP_SOLVES] += 1
                cnt[C_MAX_LCP_SIZE] = max(cnt[C_MAX_LCP_SIZE], sol.size)
                if not sol.ok:
                    return STATUS_LCP_FAILED, y
                forces = contact_apply(sol, sets_, kin, con, belt, bodies, nq, nb, data)
                cnt[C_MAX_LCP_RESIDUAL] = max(cnt[C_MAX_LCP_RESIDUAL], forces.resid)
                dv = forces.gen.reshape((nq, 1)).copy()
                for i in range(nq):
                    HP[i] = forces.gen[i]
                envelope_solve(Lo, Up, first, dv)
                v_new = v_free + dv[:, 0]
                for i in range(nb):
                    Q_imp[i] = forces.Q[i]
                add_generalised_forces(bodies, bss, u_new, Q_imp)  # u+ = u_free + M_b^-1 G^T P
                # the work of the impulses, P . U_theta (U at the theta-weighted velocities)
                vth = (1.0 - th) * v + th * v_new
                uth = (1.0 - th) * u0 + th * u_new
                wN = 0.0
                wT = 0.0
                for i in range(nc):
                    b_ = kin.body[i]
                    wN += forces.lamN[i] * (_dot_cols(hiN, hvN, i, vth) + _body_dot(kin.GN, i, b_, dof0, ndof, uth))
                    wT += forces.lamT[i] * (_dot_cols(hiT, hvT, i, vth) + _body_dot(kin.GT, i, b_, dof0, ndof, uth))
                par.energy[E_NORMAL] += wN
                par.energy[E_FRICTION] += wT
                for i in range(nc):
                    p = kin.idx[i]
                    par.last_pulley[p] = kin.pulley[i]
                    par.last_PN[p] = forces.lamN[i]
                    par.last_PT[p] = forces.lamT[i]
                    par.last_mu[p] = mu[i]
                    par.last_UT[p] = _dot_cols(hiT, hvT, i, v_new) + _body_dot(kin.GT, i, kin.body[i], dof0, ndof,
                                                                                u_new)
                    par.acc_PN[p] += forces.lamN[i]
                    par.acc_PT[p] += forces.lamT[i]
                # the hubs' impulses along this step's directions (the sample's directions would
                # turn with the points over an output interval)
                par.last_F[:, :] = _hub_forces(kin.m, kin.t, kin.pulley, forces.lamN, forces.lamT, par.last_F.shape[0])
                par.acc_F[:, :] += par.last_F
    for i in range(nb):
        par.last_Q[i] = Q_imp[i]
        par.acc_Q[i] += Q_imp[i]
    par.acc_time[0] += h
    _energy_flows(model, par, h, v, v_new, u0, u_new, Ct, HP, Qb, bsm.Q_ext, Q_imp, bs0, free_c)
    y_new = np.empty(y.shape[0])
    for i in range(nq):
        y_new[i] = q[i] + h * ((1.0 - th) * v[i] + th * v_new[i])
        y_new[nq + i] = v_new[i]
    for i in range(nb):
        y_new[2 * nq + i] = qb[i] + h * ((1.0 - th) * u0[i] + th * u_new[i])
        y_new[2 * nq + nb + i] = u_new[i]
    if not np.all(np.isfinite(y_new)):
        return STATUS_DIVERGED, y
    return STATUS_OK, y_new


@njit(**JIT)
def moreau_steps(model, data, y, t0, h, k0, k1, par):
    """Steps k0+1 .. k1 (times t0 + k h), as :func:`~beltdrive.engine.integrate.rk4_steps`, with
    the settings ``par``.  Returns ``(k, y, status)``."""
    for k in range(k0 + 1, k1 + 1):
        st, y_new = moreau_step(model, data, par, t0 + (k - 1) * h, y, h)
        if st != STATUS_OK:
            return k - 1, y, st
        y = y_new
    return k1, y, STATUS_OK


def moreau_stepper(par: MoreauParams):
    """A stepper with the signature of :func:`~beltdrive.engine.integrate.rk4_steps`
    ``(model, data, y, t0, h, k0, k1) -> (k, y, status)`` over the settings ``par``."""

    def steps(model, data, y, t0, h, k0, k1):
        return moreau_steps(model, data, y, t0, h, k0, k1, par)

    return steps
