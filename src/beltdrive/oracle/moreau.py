"""EXPERIMENTAL prototype (issue 10): a Moreau-Jean theta-method step with an impulse-level
contact LCP, in plain NumPy (dense) over the engine's model and data.  Not selectable from a
drive file; the reference the compiled stepper is tested against.

The step from (t_k, q_k, v_k) to t_{k+1} = t_k + h (v: the belt's nodal rates and the pulleys'
angular velocities)::

    W = M + h theta C_t + h^2 theta^2 K_t                          (iteration matrix)
    v_free = v_k + W^-1 (h f(q_k, v_k) - h^2 theta K_t v_k)        (smooth forces, linearised once)
    v+     = v_free + W^-1 H P                                     (contact impulses P)
    q_{k+1} = q_k + h ((1 - theta) v_k + theta v+)

with f the belt's smooth nodal force (axial elasticity, Kelvin damping, bending, gravity: Eqs. 6,
9) and K_t, C_t its tangent stiffness and damping (:mod:`beltdrive.engine.tangent`).  A free
pulley takes h (applied torque at t_k + theta h + weight torque at theta_k)/J_P plus its contact
torque impulse; a speed-driven pulley has the profile's speed at t_{k+1}.

Contact (the points and kinematics of :func:`beltdrive.engine.contact.contact_kinematics`,
taken at the predictor q* = q_k + h (1 - theta) v_k, from which q_{k+1} = q* + h theta v+, with a
look-ahead: every active point whose gap is below ``lookahead_m``): the relative velocities at
the end of the step are ``U+ = U_free + D P`` with the Delassus matrix ``D = H^T W^-1 H``
(+ arm arm'/J_P of free pulleys), and the impulses solve

* Signorini with a gap-stabilising term: ``U_N+ + gamma g*_N / (h theta) >= 0, P_N >= 0``,
  complementary (gamma = 1: the gap after the step, to first order, is closed: a
  position-level law in the spirit of Stewart-Trinkle / Anitescu-Potra, restitution 0);
* planar Coulomb as complementarity: ``U_T+ = kappa_1 - kappa_2``,
  ``P_T + mu P_N >= 0 _|_ kappa_1 >= 0``, ``mu P_N - P_T >= 0 _|_ kappa_2 >= 0``;

the LCP of Eqs. (36)-(39) in impulses and velocities (every point a member of I_N and of I_H),
solved by the engine's policy (:func:`beltdrive.engine.lcp.solve.solve_lcp`: warm start, Lemke,
retry; every solution checked) and turned into impulses by
:func:`beltdrive.engine.contact.contact_apply`.  Sticking points end the step with U_T+ = 0 to
solver precision; no velocity tolerance enters.  Choices:

* impacts: restitution 0 (the penalty law of I_S, Eq. 29, is not used);
* mu0 != mu: the cone of a point is mu0 where its previous LCP solution stuck (the warm-start
  memory ``data.memN/memH/memK``: lambda_N and lambda_H01 basic, kappa_2 not; also a point's
  first contact), mu where it slid.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..engine.belt import belt_forces, gather_elements
from ..engine.bodies import gravity_torque, prescribed
from ..engine.constants import (C_LCP_SOLVES, C_MAX_LCP_RESIDUAL, C_MAX_LCP_SIZE, C_MAX_PENETRATION, STATUS_LCP_FAILED,
                                STATUS_OK)
from ..engine.contact import contact_apply, contact_kinematics
from ..engine.lcp.assemble import ContactSets, ScaledLCP
from ..engine.lcp.solve import solve_lcp
from ..engine.tangent import assemble_dense, element_tangents

__all__ = ["MoreauJeanPrototype", "StepInfo", "point_directions"]

#: the fields of :class:`~beltdrive.engine.contact.Kinematics` over the closed points
KIN_POINT_FIELDS = ("idx", "pulley", "gN", "gN_dot", "gT_dot", "m", "t", "armN", "armT", "wN", "wT")


@dataclass
class StepInfo:
    """What one step produced: ``status``; the contact points ``idx`` (material points), their
    pulley, gaps at t_k ``gN``, impulses ``PN``, ``PT`` [N s], sets (SET_*), relative velocities at
    the end of the step ``UN``, ``UT`` [m/s]; the belt's torque impulse on each pulley [N m s]."""

    status: int
    idx: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    pulley: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    gN: np.ndarray = field(default_factory=lambda: np.empty(0))
    PN: np.ndarray = field(default_factory=lambda: np.empty(0))
    PT: np.ndarray = field(default_factory=lambda: np.empty(0))
    sets: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    UN: np.ndarray = field(default_factory=lambda: np.empty(0))
    UT: np.ndarray = field(default_factory=lambda: np.empty(0))
    torque_impulse: np.ndarray = field(default_factory=lambda: np.empty(0))
    mu: np.ndarray = field(default_factory=lambda: np.empty(0))
    kin: object = None


def point_directions(contact, conn, idx, d, n_dof):
    """The nodal vectors S(x_p)^T d_i (n_dof, len(idx)) of the material points ``idx`` and the
    directions d (len(idx), 2): the belt part of a column of H (a unit force d_i at point p)."""
    H = np.zeros((n_dof, len(idx)))
    for i, p in enumerate(idx):
        j = contact.elem[p]
        for a in range(4):
            base = 4 * conn[j, a // 2] + 2 * (a % 2)
            s = contact.S4[p, a]
            H[base, i] += s * d[i, 0]
            H[base + 1, i] += s * d[i, 1]
    return H


class MoreauJeanPrototype:
    """The dense NumPy Moreau-Jean step over a :class:`~beltdrive.engine.system.System`.

    Parameters
    ----------
    system : System
        Model and data (the data's warm-start memory and counters are used and updated).
    theta : float
        The theta of the method (1/2 <= theta <= 1).
    gamma : float
        Gap stabilisation: the fraction of the gap closed per step.
    lookahead_m : float
        Points whose gap is below this [m] enter the contact problem.
    """

    def __init__(self, system, theta: float = 0.5, gamma: float = 1.0, lookahead_m: float = 2e-3):
        self.system = system
        self.model = system.model
        self.data = system.data
        self.theta = float(theta)
        self.gamma = float(gamma)
        self.lookahead = float(lookahead_m)
        self.M = np.asarray(system.mesh.mbar, dtype=float)
        pul = self.model.pulleys
        self.pulleys_la = pul._replace(radius=pul.radius + self.lookahead)
        self.contact_lcp = self.model.contact._replace(structured=False)

    def step(self, t: float, y: np.ndarray, h: float):
        """One step from (t, y): ``(y_new, StepInfo)`` (y_new = y when the LCP failed)."""
        model = self.model
        belt = model.belt
        pul = model.pulleys
        con = model.contact
        lay = model.layout
        nq, npul = lay.nq, lay.npul
        th = self.theta
        q = y[:nq]
        v = y[nq:2 * nq]
        ang = y[2 * nq:2 * nq + npul]
        om_state = y[2 * nq + npul:]
        om, _alpha, _tq = prescribed(pul, model.profiles, float(t), om_state.copy())
        om_next, _a1, _t1 = prescribed(pul, model.profiles, float(t + h), om_state.copy())
        _o, _a2, tq_th = prescribed(pul, model.profiles, float(t + th * h), om_state.copy())
        E = gather_elements(q, belt.conn)
        Ed = gather_elements(v, belt.conn)
        f = belt_forces(belt, E, Ed, nq)
        Kte, Cte = element_tangents(belt, E, Ed)
        K = assemble_dense(belt.conn, Kte, nq)
        C = assemble_dense(belt.conn, Cte, nq)
        W = self.M + (h * th) * C + (h * h * th * th) * K
        lu = sla.lu_factor(W)
        v_free = v + sla.lu_solve(lu, h * f - (h * h * th) * (K @ v))
        torque = tq_th + gravity_torque(np.ascontiguousarray(ang), pul.ecc, pul.mass, pul.g)
        om_free = np.where(pul.free, om + h * torque / pul.J_P, om_next)
        info = StepInfo(status=STATUS_OK, torque_impulse=np.zeros(npul))
        gen = np.zeros(nq)
        tq_imp = np.zeros(npul)
        if con.enabled:
            c1 = h * (1.0 - th)  # kinematics at the predictor q* = q_k + h (1 - theta) v_k
            Es = gather_elements(q + c1 * v, belt.conn)
            kin = contact_kinematics(con, self.pulleys_la, Es, Ed, np.ascontiguousarray(ang + c1 * om), om)
            nc = kin.idx.shape[0]
            cnt = self.data.counters
            if nc:
                res = self._contact(kin, v_free, om_free, lu, h)
                if res is None:
                    return y, StepInfo(status=STATUS_LCP_FAILED, kin=kin)
                gen, tq_imp, info = res
            gall = kin.g_all + self.lookahead
            act = kin.active
            if act.any():
                cnt[C_MAX_PENETRATION] = max(cnt[C_MAX_PENETRATION], -gall[act].min())
        v_new = v_free + sla.lu_solve(lu, gen) if np.any(gen) else v_free
        om_new = np.where(pul.free, om_free + tq_imp / pul.J_P, om_next)
        q_new = q + h * ((1.0 - th) * v + th * v_new)
        ang_new = ang + h * ((1.0 - th) * om + th * om_new)
        y_new = np.concatenate([q_new, v_new, ang_new, om_new])
        if info.idx.shape[0]:
            # relative velocities at the end of the step
            HN = point_directions(con, belt.conn, info.idx, info.kin.m, nq)
            HT = point_directions(con, belt.conn, info.idx, info.kin.t, nq)
            info.UN = HN.T @ v_new + info.kin.armN * om_new[info.pulley]
            info.UT = HT.T @ v_new + info.kin.armT * om_new[info.pulley]
        info.torque_impulse = tq_imp
        return y_new, info

    def cone(self, kin):
        """The friction coefficient of each point's cone: mu0 where its previous solution stuck
        (or at its first contact), mu where it slid."""
        pul = self.model.pulleys
        d = self.data
        p = kin.idx
        stuck = d.memN[p] & d.memH[p] & ~d.memK[p]
        return np.where(stuck, pul.mu0[kin.pulley], pul.mu[kin.pulley])

    def _contact(self, kin, v_free, om_free, lu, h):
        model = self.model
        belt = model.belt
        pul = model.pulleys
        con = model.contact
        nq = model.layout.nq
        npul = model.layout.npul
        gN = kin.gN + self.lookahead
        # the points that would close in this step without contact forces (and the closed ones)
        HN = point_directions(con, belt.conn, kin.idx, kin.m, nq)
        UfN = HN.T @ v_free + kin.armN * om_free[kin.pulley]
        keep = np.flatnonzero(gN + h * self.theta * np.minimum(UfN, 0.0) <= 0.0)
        kin = kin._replace(**{k: getattr(kin, k)[keep] for k in KIN_POINT_FIELDS})
        gN = gN[keep]
        nc = kin.idx.shape[0]
        if nc == 0:
            return np.zeros(nq), np.zeros(npul), StepInfo(status=STATUS_OK, kin=kin)
        HN = point_directions(con, belt.conn, kin.idx, kin.m, nq)
        HT = point_directions(con, belt.conn, kin.idx, kin.t, nq)
        H = np.hstack([HN, HT])
        WH = sla.lu_solve(lu, H)
        D = H.T @ WH
        arm = np.concatenate([kin.armN, kin.armT])
        kk = np.concatenate([kin.pulley, kin.pulley])
        free = pul.free[kk]
        same = (kk[:, None] == kk[None, :]) & free[:, None] & free[None, :]
        D = D + np.where(same, np.outer(arm, arm) / pul.J_P[kk][:, None], 0.0)
        UfN = HN.T @ v_free + kin.armN * om_free[kin.pulley]
        UfT = HT.T @ v_free + kin.armT * om_free[kin.pulley]
        mu = self.cone(kin)
        # mechanical block, lambda_N columns combined with -mu times the tangential ones
        # (x = [P_N, P_H01, kappa_2], P_T = P_H01 - mu P_N)
        A = np.empty((2 * nc, 2 * nc))
        A[:, :nc] = D[:, :nc] - D[:, nc:] * mu[None, :]
        A[:, nc:] = D[:, nc:]
        b = np.zeros(3 * nc)
        b[:nc] = UfN + self.gamma * gN / (h * self.theta)
        b[nc:2 * nc] = UfT
        dsc = np.ones(3 * nc)
        dsc[:2 * nc] = 1.0 / np.sqrt(np.maximum(np.diag(A), 1e-300))
        Am = np.ascontiguousarray(A * dsc[:2 * nc, None] * dsc[None, :2 * nc])
        bs = dsc * b
        ar = np.arange(nc, dtype=np.int64)
        mx = max(np.abs(Am).max(), np.abs(dsc[nc:2 * nc]).max(), np.abs(2.0 * mu * dsc[:nc]).max())
        d = self.data
        guess = np.concatenate([d.memN[kin.idx], d.memH[kin.idx], d.memK[kin.idx]])
        prob = ScaledLCP(b, dsc, Am, bs, guess, float(mx), (nc, nc, ar, mu.copy()))
        z = np.zeros(nc)
        sets_ = ContactSets(np.empty(0, dtype=np.int64), ar, ar.copy(), np.zeros(nc, dtype=np.bool_), z,
                            np.ones(nc, dtype=np.bool_), z.copy(), mu.copy(), mu.copy())
        sol = solve_lcp(prob, sets_, kin, self.contact_lcp, pul, d)
        d.counters[C_LCP_SOLVES] += 1
        d.counters[C_MAX_LCP_SIZE] = max(d.counters[C_MAX_LCP_SIZE], sol.size)
        if not sol.ok:
            return None
        forces = contact_apply(sol, sets_, kin, con, belt, nq, npul, d)
        d.counters[C_MAX_LCP_RESIDUAL] = max(d.counters[C_MAX_LCP_RESIDUAL], forces.resid)
        info = StepInfo(status=STATUS_OK, idx=kin.idx.copy(), pulley=kin.pulley.copy(), gN=gN, PN=forces.lamN.copy(),
                        PT=forces.lamT.copy(), sets=forces.sets.copy(), mu=mu, kin=kin)
        return forces.gen, forces.torque, info
