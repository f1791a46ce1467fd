"""The oracle's belt-pulley contact (Section 3 of the paper): kinematics, contact sets, the dense
Delassus matrix W^T M^-1 W (``method="dense"``, or the constant point compliance) and the LCP
solved by Lemke's algorithm from scratch; an independent check of :mod:`beltdrive.engine`.

Possible contact points sit at fixed material positions of the belt elements:
``contact.points`` (default x = L/4, 3L/4) on every element, plus
``contact.wrap_edge_points`` (default x = 0, L/2, L) on elements entering or
leaving a pulley (an element whose candidate points are partly closed and
partly open).  A material point is stored once: x = L of element j is x = 0 of
element j+1.

Kinematics (Eqs. 15-24), for belt point r (= S(x) e) and pulley k with
geometric centre c = P + A(theta) u_e, radius R:

* outward normal ``m = (r - c)/|r - c|``, tangent ``t = rot90(m)`` (the
  running direction on a counterclockwise wrap);
* gap ``g_N = |r - c| - R`` (negative: penetration);
* ``gN_dot = m . (r_dot - c_dot)``, ``gT_dot = t . (r_dot - v_pulley)``: the
  belt's velocity relative to the pulley's material point at C2 = r (the
  point at the belt point, ``contact.tangential_reference = "coincident"``) or
  C2 = c + R m (the surface point, "surface");
* ``g_ddot = W^T q_ddot + w``: belt part ``S^T m`` (``S^T t``), pulley part
  ``-(c - P) x m`` (``-(C2 - P) x t``); w from the quadratic velocity terms.

Here the signs are chosen so that a positive lambda_N pushes the belt away
from the pulley and a positive lambda_T pushes the belt forward along t; the
paper's W_N carries the opposite sign (its normal points into the pulley) — the
equations are the same.

Deviation from the paper (``contact.velocity_relaxation_steps``, default 2): the
LCP rows of continuous and possibly sticking contacts carry ``g_dot / tau``
(tau = 2 steps), so that the relative velocity a contact has when it joins
I_N or I_H decays instead of persisting under ``g_ddot = 0``.  With explicit
RK4 a sliding point changes its relative velocity by up to mu0 p h/(rho A)
(~0.4 m/s per step on the paper's drive) and would otherwise keep a spurious
creep velocity of that order in the stick zone.

Deviation from the paper (``contact.tangential_reference``, default "coincident", issue
13): the relative tangential velocity, and with it the stick condition, refers to the pulley's
material point at the belt point r (c + rho m, rho = R + g_N), not to the surface point c + R m:
``gT_dot = t . (r_dot - omega x (r - P))``.  The paper neglects the penetration in the
kinematics (Section 3.2), where both are the same point.  A contact point keeps the
penetration it had when it joined I_N (g_ddot = 0 holds the gap); held to the surface speed
omega R it would turn at omega R/(R + g_N), so that two sticking neighbours at different gaps
stretch the belt between them steadily, and the friction of the stick zone grows along the
wrap.  Held to the coincident material point, a sticking point turns with the pulley.
"surface" restores the surface point.

Sets (Eq. 28): closed I_S* (g_N <= 0); impact I_S (|gN_dot| > tol_N): penalty
force ``max(0, -K_p g_N - C_p gN_dot)`` (Eq. 29, never adhesive); continuous
I_N (|gN_dot| <= tol_N): LCP; possibly sticking I_H (|gT_dot| <= tol_T): LCP
tangential; sliding contacts carry ``-mu sign(gT_dot) lambda_N``.

LCP (Eqs. 35-39) in these signs::

    x = [lambda_N, lambda_H01, kappa_2],   y = [gN_ddot, kappa_1, lambda_H02]
    lambda_H01 = mu0 lambda_N + lambda_H,  lambda_H02 = mu0 lambda_N - lambda_H
    gT_ddot = kappa_1 - kappa_2

and the sticking forces follow from Eq. (40): ``lambda_H = lambda_H01 - mu0 lambda_N``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..element import expand, shape, shape_dx
from ..engine.build import _velocity_tolerances, contact_points, model_step_of
from ..engine.constants import CHECK_TOL, CLOSED_GAP_M, EDGE_GAP_FRACTION, LCP_REGULARISATION, SET_IMPACT, SET_OPEN, SET_SLIDING, SET_STICKING, STICK_MARGIN
from ..engine.integrate import SimulationError
from ..engine.lcp.lemke import spread_covering
from .lcp import _finish as lcp_finish
from .lcp import _result, lemke

__all__ = ["ContactModel", "ContactFailure", "SET_OPEN", "SET_IMPACT", "SET_SLIDING", "SET_STICKING"]



class ContactFailure(SimulationError):
    """The contact problem could not be solved (the run stops; results so far are kept)."""


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _rot90(a: np.ndarray) -> np.ndarray:
    return np.stack([-a[..., 1], a[..., 0]], axis=-1)


@dataclass
class ContactState:
    """Kinematics of the closed, active contact points at one evaluation (arrays over those points)."""

    idx: np.ndarray  # material point indices
    pulley: np.ndarray
    gN: np.ndarray
    gN_dot: np.ndarray
    gT_dot: np.ndarray
    m: np.ndarray  # (n, 2) outward normal
    t: np.ndarray  # (n, 2) tangent
    armN: np.ndarray  # pulley entries of W_N
    armT: np.ndarray  # pulley entries of W_T
    wN: np.ndarray
    wT: np.ndarray


@dataclass
class ContactModel:
    """Contact between the belt and every pulley of a :class:`~beltdrive.system.CompiledSystem`.

    Parameters
    ----------
    system : the compiled system (mesh, pulleys)
    method : "compliance" (constant point-to-point compliance blocks, computed
        once) or "dense" (reference: W matrices and a mass solve per evaluation).
    """

    system: object
    method: str = "compliance"
    counters: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        sysm = self.system
        cfg = sysm.drive.contact
        mesh = sysm.mesh
        n = mesh.n_elements
        self.K = cfg.penalty_stiffness_N_m
        self.C = cfg.penalty_damping_N_s_m
        self.elem, self.xi, self.always = contact_points(cfg.points, cfg.wrap_edge_points, n)
        xis = sorted(set(self.xi[:len(self.xi) // n].tolist())) if n else []
        self.n_points = len(self.elem)
        k = len(xis)
        # Candidate points of each element: its own, plus x = L (= x = 0 of the next element) if listed.
        has_end = 0.0 in xis
        own = np.arange(n * k).reshape(n, k)
        self.elem_points = np.concatenate([own, ((own[:, :1] + k) % (n * k))], axis=1) if has_end else own
        L = mesh.element.L
        self.X = (self.elem + self.xi) * L  # material coordinate [m]
        self.S4 = shape(self.xi, L)  # (P, 4)
        self.dS4 = shape_dx(self.xi, L)
        # Phi: (P, 2, nq) maps reduced accelerations to point accelerations.
        Sfull = expand(self.S4)  # (P, 2, 8)
        Tb = mesh.T.reshape(n, 8, -1)
        self.Phi = np.einsum("pij,pjq->piq", Sfull, Tb[self.elem])
        if self.method == "compliance":
            Pf = self.Phi.reshape(2 * self.n_points, -1)
            MinvPt = mesh.solve_mass(Pf.T)
            self.Cmat = (Pf @ MinvPt).reshape(self.n_points, 2, self.n_points, 2)
        pul = sysm.pulleys
        self.free = pul.kind != 2
        self.tol_N, self.tol_T = _velocity_tolerances(sysm.drive, sysm.path, mesh.natural_length, pul)
        k = cfg.velocity_relaxation_steps
        self.inv_tau = 1.0 / (k * self.model_step_s) if k > 0 else 0.0
        self.coincident = cfg.tangential_reference == "coincident"  # issue 13
        self.solver = cfg.lcp_solver
        self.check_tol = CHECK_TOL
        # Basis of the previous LCP solution, per material point (kept for the diagnostics: the
        # oracle solves every LCP by Lemke's algorithm from scratch).
        self._memN = np.ones(self.n_points, dtype=bool)
        self._memH = np.ones(self.n_points, dtype=bool)
        self._memK = np.zeros(self.n_points, dtype=bool)
        self.reset_counters()
        from ..engine.output import CONTACT_VARIABLES

        self.record_layout = {
            "coords": {"cp": ("cp", np.arange(self.n_points)),
                       "span": ("span", np.arange(len(sysm.route)))},
            "vars": dict(CONTACT_VARIABLES),
        }

    # ------------------------------------------------------------ set-up helpers
    def snapshot(self):
        """Warm-start memory and counters (see :meth:`restore`)."""
        return (self._memN.copy(), self._memH.copy(), self._memK.copy(), dict(self.counters))

    def restore(self, saved) -> None:
        """Restore what :meth:`snapshot` saved, keeping the maximum penetration seen."""
        pen = self.counters["max_penetration_m"]
        self._memN, self._memH, self._memK, self.counters = saved[0], saved[1], saved[2], dict(saved[3])
        self.counters["max_penetration_m"] = max(pen, self.counters["max_penetration_m"])

    @property
    def model_step_s(self) -> float:
        """The step the contact model's step-scaled parameters refer to."""
        return model_step_of(self.system.drive)

    def reset_counters(self) -> None:
        self.counters = {"lcp_solves": 0, "lcp_failures": 0, "lcp_retries": 0, "lcp_regularised": 0, "lemke_calls": 0, "max_lcp_size": 0, "max_lcp_residual": 0.0,
                         "max_penetration_m": 0.0}

    # ------------------------------------------------------------ kinematics
    def point_states(self, E: np.ndarray, Ed: np.ndarray):
        """Positions and velocities of all possible contact points, (P, 2) each."""
        Ep = E[self.elem].reshape(-1, 4, 2)
        Edp = Ed[self.elem].reshape(-1, 4, 2)
        r = np.einsum("pa,pak->pk", self.S4, Ep)
        v = np.einsum("pa,pak->pk", self.S4, Edp)
        return r, v

    def kinematics(self, E: np.ndarray, Ed: np.ndarray, theta: np.ndarray, omega: np.ndarray):
        """Gaps to the nearest pulley of all points, the active closed points and their kinematics."""
        pul = self.system.pulleys
        r, v = self.point_states(E, Ed)
        cs = np.array([pul.centre(k, theta[k]) for k in range(pul.n)])  # (np, 2)
        d_all = r[:, None, :] - cs[None, :, :]
        g_all = np.linalg.norm(d_all, axis=2) - pul.radius[None, :]
        k_near = np.argmin(g_all, axis=1)
        g = g_all[np.arange(len(r)), k_near]
        closed = g <= CLOSED_GAP_M  # not 0: the laid belt's ties (engine.constants)
        # Elements entering or leaving a pulley: one node on the pulley, the other off it.  A node
        # counts as on when its gap is below delta = 0.01 L^2/(2R), 1 % of the gap of a node one
        # element away from the tangent point: far above the micrometre gaps of a wrapped belt
        # (interpolation, penetration), so interior elements never count as edges.
        nodes = E[:, :2]
        dn = np.linalg.norm(nodes[:, None, :] - cs[None, :, :], axis=2) - pul.radius[None, :]
        kn = np.argmin(dn, axis=1)
        L = self.system.mesh.element.L
        on = dn[np.arange(len(kn)), kn] <= EDGE_GAP_FRACTION * L * L / (2.0 * pul.radius[kn])
        edge_el = on != np.roll(on, -1)
        active = self.always | edge_el[self.elem]
        # x = 0 points also belong to the previous element (its x = L).
        first = self.xi == 0.0
        active |= first & np.roll(edge_el, 1)[self.elem]
        idx = np.flatnonzero(active & closed)
        st = self.pair_kinematics(r, v, idx, k_near[idx], g[idx], theta, omega)
        return st, g, k_near, active

    def pair_kinematics(self, r, v, idx, k, g, theta, omega) -> ContactState:
        """Kinematics of belt points ``idx`` (positions r, velocities v of all points) against pulleys k."""
        pul = self.system.pulleys
        cs = np.array([pul.centre(kk, theta[kk]) for kk in range(pul.n)]).reshape(-1, 2)
        c = cs[k]
        P = pul.P[k]
        om = omega[k]
        d = r[idx] - c
        rho = np.linalg.norm(d, axis=1)
        m = d / rho[:, None]
        t = _rot90(m)
        cP = c - P
        c_dot = om[:, None] * _rot90(cP)
        # Tangential reference point C2 - P: the pulley surface point c + R m, or (issue 13,
        # contact.tangential_reference = "coincident") the pulley's material point at the belt
        # point r, c + rho m: a point sticking at a gap g then turns with the pulley at omega.
        radT = rho if self.coincident else pul.radius[k]
        C2P = cP + radT[:, None] * m
        v2 = om[:, None] * _rot90(C2P)
        dd = v[idx] - c_dot
        gN_dot = np.einsum("pk,pk->p", m, dd)
        tdd = np.einsum("pk,pk->p", t, dd)
        rel = v[idx] - v2
        gT_dot = np.einsum("pk,pk->p", t, rel)
        m_dot = t * (tdd / rho)[:, None]
        t_dot = -m * (tdd / rho)[:, None]
        # w_N, w_T of Eqs. (20)-(21) in these signs.
        wN = om**2 * np.einsum("pk,pk->p", m, cP) + tdd**2 / rho
        C2P_dot = v[idx] if self.coincident else c_dot + pul.radius[k][:, None] * m_dot  # d(C2 - P)/dt
        wT = (np.einsum("pk,pk->p", t_dot, rel)
              - om * _cross(C2P_dot, t))
        return ContactState(idx=idx, pulley=k, gN=g, gN_dot=gN_dot, gT_dot=gT_dot, m=m, t=t,
                            armN=-_cross(cP, m), armT=-_cross(C2P, t), wN=wN, wT=wT)

    # ------------------------------------------------------------ compliance W_a^T H W_b
    def delassus(self, st: ContactState) -> np.ndarray:
        """W^T T H_F W for the normal and tangential directions of all closed active points.

        Returns the (2n, 2n) matrix ordered [normals of the n points, tangents of the n points]:
        the relative acceleration response of every contact direction to a unit force in every
        other, belt (M-bar inverse) plus pulley (1/J_P for a pulley that is not speed-driven)
        part.  Every LCP block of Eq. (38) is a slice or a column combination of it.
        """
        n = len(st.idx)
        Dir = np.stack([st.m, st.t], axis=1)  # (n, 2 directions, 2 components)
        if self.method == "compliance":
            sub = self.Cmat[st.idx][:, :, st.idx]  # constant compliance blocks (n, 2, n, 2)
            D = np.einsum("aik,akbl,bjl->iajb", Dir, sub, Dir, optimize=True).reshape(2 * n, 2 * n)
        else:  # reference: W matrices and a mass solve
            W = np.einsum("piq,pdi->qdp", self.Phi[st.idx], Dir).reshape(-1, 2 * n)
            D = W.T @ self.system.mesh.solve_mass(W)
        arms = np.concatenate([st.armN, st.armT])
        kk = np.concatenate([st.pulley, st.pulley])
        same = (kk[:, None] == kk[None, :]) & self.free[kk][:, None]
        D += np.where(same, arms[:, None] * arms[None, :] / self.system.pulleys.J_P[kk][:, None], 0.0)
        return D

    def free_accel(self, st: ContactState, h_belt, h_pul) -> tuple[np.ndarray, np.ndarray]:
        """W^T T h + w: normal and tangential relative accelerations under the free accelerations h."""
        a = np.einsum("piq,q->pi", self.Phi[st.idx], h_belt)
        hp = h_pul[st.pulley]
        return (np.einsum("pi,pi->p", a, st.m) + st.armN * hp + st.wN,
                np.einsum("pi,pi->p", a, st.t) + st.armT * hp + st.wT)

    # ------------------------------------------------------------ forces
    def forces(self, t, E, Ed, theta, omega, h_belt, h_pul, info=None):
        """Contact forces of Eqs. (29)-(40); returns (reduced belt acceleration, belt torque on pulleys)."""
        sysm = self.system
        pul = sysm.pulleys
        st, g_all, k_all, active = self.kinematics(E, Ed, theta, omega)
        n = len(st.idx)
        lamN = np.zeros(n)
        lamT = np.zeros(n)
        sets = np.zeros(n, dtype=int)
        if n:
            self.counters["max_penetration_m"] = max(self.counters["max_penetration_m"], float(-st.gN.min()))
            mu = pul.mu[st.pulley]
            mu0 = pul.mu0[st.pulley]
            impact = np.abs(st.gN_dot) > self.tol_N
            lamS = np.maximum(0.0, -self.K * st.gN - self.C * st.gN_dot) * impact
            # Possibly sticking (I_H): zero relative tangential velocity and a friction capacity
            # (an impact contact whose penalty force is zero carries no friction).
            stick = (np.abs(st.gT_dot) <= self.tol_T) & (~impact | (lamS > 0.0))
            sgn = np.sign(st.gT_dot)
            # Penalty forces lamS above: Eq. (29), never adhesive.
            iS = np.flatnonzero(impact)
            iN = np.flatnonzero(~impact)
            iH = np.flatnonzero(stick)
            lamN[iS] = lamS[iS]
            # Known forces of the impact contacts: normal + sliding friction (those in I_H are in the LCP).
            slideS = iS[~stick[iS]]
            lamT[slideS] = -mu[slideS] * sgn[slideS] * lamS[slideS]
            sets[iS] = SET_IMPACT
            if len(iN):
                x = self._solve_lcp(st, iS, iN, iH, lamS, mu, mu0, sgn, stick, h_belt, h_pul)
                nN, nH = len(iN), len(iH)
                lamN[iN] = x[:nN]
                lamH01 = x[nN:nN + nH]
                base = np.where(impact[iH], lamS[iH], 0.0)
                posN = np.full(n, -1)
                posN[iN] = np.arange(nN)
                inN = ~impact[iH]
                base[inN] = x[posN[iH[inN]]]
                lamT[iH] = lamH01 - mu0[iH] * base  # Eq. (40)
                slideN = iN[~stick[iN]]
                lamT[slideN] = -mu[slideN] * sgn[slideN] * lamN[slideN]
                sets[iN] = SET_SLIDING
                # Sticking: in I_H and strictly inside the friction cone (a saturated member of I_H
                # is starting to slide).
                hN = iN[stick[iN]]
                inside = np.abs(lamT[hN]) < mu0[hN] * lamN[hN] * (1.0 - STICK_MARGIN)
                sets[hN[inside]] = SET_STICKING
            elif len(iH):
                # Only impact contacts, some possibly sticking: LCP in the tangential direction only.
                x = self._solve_lcp(st, iS, iN, iH, lamS, mu, mu0, sgn, stick, h_belt, h_pul)
                lamT[iH] = x[:len(iH)] - mu0[iH] * lamS[iH]
        F = st.m * lamN[:, None] + st.t * lamT[:, None]  # force on the belt at each point
        gen = np.einsum("piq,pi->q", self.Phi[st.idx], F) if n else np.zeros(sysm.nq)
        dq = sysm.mesh.solve_mass(gen)
        torque = np.zeros(pul.n)
        np.add.at(torque, st.pulley, st.armN * lamN + st.armT * lamT)
        if info is not None:
            info["record"] = self._record(E, Ed, theta, st, g_all, k_all, active, lamN, lamT, sets)
        return dq, torque

    def _solve_lcp(self, st, iS, iN, iH, lamS, mu, mu0, sgn, stick, h_belt, h_pul) -> np.ndarray:
        """Build and solve the LCP of Eqs. (36)-(39); returns x = [lambda_N, lambda_H01, kappa_2]."""
        idx = st.idx
        n = len(idx)
        nN, nH = len(iN), len(iH)
        D = self.delassus(st)
        Dmm, Dmt, Dtm, Dtt = D[:n, :n], D[:n, n:], D[n:, :n], D[n:, n:]
        # Columns of lambda_N: W_N + sliding friction (W_GN mu_GN) - mu0 W_T for possibly sticking (W_H mu_0HN).
        coef = np.where(stick[iN], -mu0[iN], -mu[iN] * sgn[iN])
        # Known impact forces: normal, sliding friction or -mu0 W_T for those in I_H.
        coefS = np.where(stick[iS], -mu0[iS], -mu[iS] * sgn[iS])
        aN, aT = self.free_accel(st, h_belt, h_pul)
        # Velocity relaxation (velocity_relaxation_steps): g_ddot + g_dot/tau instead of g_ddot.
        bN = aN[iN] + self.inv_tau * st.gN_dot[iN]
        bH = aT[iH] + self.inv_tau * st.gT_dot[iH]
        if len(iS):
            fS = lamS[iS]
            bN = bN + (Dmm[np.ix_(iN, iS)] + Dmt[np.ix_(iN, iS)] * coefS) @ fS
            bH = bH + (Dtm[np.ix_(iH, iS)] + Dtt[np.ix_(iH, iS)] * coefS) @ fS
        A = np.zeros((nN + 2 * nH, nN + 2 * nH))
        A[:nN, :nN] = Dmm[np.ix_(iN, iN)] + Dmt[np.ix_(iN, iN)] * coef
        A[:nN, nN:nN + nH] = Dmt[np.ix_(iN, iH)]
        A[nN:nN + nH, :nN] = Dtm[np.ix_(iH, iN)] + Dtt[np.ix_(iH, iN)] * coef
        A[nN:nN + nH, nN:nN + nH] = Dtt[np.ix_(iH, iH)]
        A[nN:nN + nH, nN + nH:] = np.eye(nH)
        # lambda_H02 = 2 mu0 lambda_N - lambda_H01 (+ 2 mu0 lambda_S for impact contacts in I_H)
        posN = np.full(len(idx), -1)
        posN[iN] = np.arange(nN)
        inN = posN[iH] >= 0
        rows = np.flatnonzero(inN)
        A[nN + nH + rows, posN[iH[rows]]] = 2.0 * mu0[iH[rows]]
        A[nN + nH:, nN:nN + nH] = -np.eye(nH)
        b3 = np.where(inN, 0.0, 2.0 * mu0[iH] * lamS[iH])
        b = np.concatenate([bN, bH, b3])
        size = len(b)
        self.counters["lcp_solves"] += 1
        self.counters["max_lcp_size"] = max(self.counters["max_lcp_size"], size)
        # Symmetric diagonal scaling of the normal and tangential blocks (rows and columns by
        # 1/sqrt(diag)): the complementarity pairs are unchanged, the pivoting is better conditioned.
        dsc = np.ones(size)
        dg = np.diag(A)[:nN + nH]
        dsc[:nN + nH] = 1.0 / np.sqrt(np.maximum(dg, 1e-300))
        As = dsc[:, None] * A * dsc[None, :]
        bs = dsc * b
        res = lemke(As, bs, check_tol=self.check_tol)
        self.counters["lemke_calls"] += 1
        if not res.ok:
            # Retry with another covering vector (it changes the pivot path, not the solution set).
            self.counters["lcp_retries"] += 1
            res = lemke(As, bs, covering=1.0 + np.abs(bs) / max(1.0, np.abs(bs).max()), check_tol=self.check_tol)
        if not res.ok:
            # Near-redundant rows (a long stretch sticking: the Delassus matrix singular to
            # round-off): Lemke on As + eps I over the mechanical block, each eps of
            # LCP_REGULARISATION in turn; a solution counts only if it solves the exact LCP.
            nr = nN + nH
            for eps in LCP_REGULARISATION:
                Ar = As.copy()
                Ar[np.arange(nr), np.arange(nr)] += eps
                reg = lemke(Ar, bs, check_tol=self.check_tol)
                if reg.ok:
                    xr, yr, ok, _ = lcp_finish(As, bs, reg.x, self.check_tol)  # checked on the exact LCP
                    if ok:
                        self.counters["lcp_regularised"] += 1
                        res = _result(As, bs, xr, yr, "solved", reg.iterations)
                        break
        if not res.ok:
            # Last, a covering vector with no two entries equal: rows equal in As and bs (a drive
            # symmetric in its pulleys) can make the lexicographic ratio test cycle on the others.
            self.counters["lcp_retries"] += 1
            res = lemke(As, bs, covering=spread_covering(size), check_tol=self.check_tol)
        if not res.ok:
            self.counters["lcp_failures"] += 1
            raise ContactFailure(f"LCP of size {size} not solved by Lemke's algorithm ({res.status}, "
                                 f"residual {res.residual:.3g})")
        basic = _repair(res.x > 0, nN, nH)
        self._memN[idx[iN]] = basic[:nN]
        self._memH[idx[iH]] = basic[nN:nN + nH]
        self._memK[idx[iH]] = basic[nN + nH:]
        x = dsc * res.x
        resid = float(np.max(np.abs(A @ x + b - res.y / dsc))) if size else 0.0
        self.counters["max_lcp_residual"] = max(self.counters["max_lcp_residual"], resid)
        return x

    # ------------------------------------------------------------ output
    def _record(self, E, Ed, theta, st, g_all, k_all, active, lamN, lamT, sets) -> dict:
        """The recorded contact quantities, by the engine's output code
        (:mod:`beltdrive.engine.output`) on a view of this model."""
        from types import SimpleNamespace as NS

        from ..engine.output import _contact_record

        ev = NS(status=0, kin=NS(idx=st.idx, pulley=st.pulley, gT_dot=st.gT_dot, m=st.m, t=st.t, active=active,
                                 g_all=g_all),
                forces=NS(sets=sets, lamN=lamN, lamT=lamT))
        from ..engine.bodies import pulley_centres

        view = self._output_view()
        P, ecc = view.model.pulleys.P, view.model.pulleys.ecc
        c_now = pulley_centres(np.ascontiguousarray(theta, dtype=float), P, ecc)
        return _contact_record(view, E, Ed, ev, c_now, pulley_centres(view.theta0, P, ecc))

    def _output_view(self):
        from types import SimpleNamespace as NS

        from ..engine.system import ContactPoints

        sysm = self.system
        pul = sysm.pulleys
        return NS(points=ContactPoints(elem=self.elem, xi=self.xi, X=self.X, S4=self.S4, dS4=self.dS4),
                  mesh=sysm.mesh, path=sysm.path, route=sysm.route, names=pul.names, element=sysm.mesh.element,
                  theta0=np.ascontiguousarray(pul.theta0, dtype=float), contact_counters=lambda: dict(self.counters),
                  model=NS(pulleys=NS(P=np.ascontiguousarray(pul.P, dtype=float),
                                      ecc=np.ascontiguousarray(pul.ecc, dtype=float), kind=pul.kind,
                                      radius=pul.radius, side=np.ones(len(pul.radius), dtype=np.int64))))

    def summary(self, rec, window) -> dict:
        """Keys added to summary.json (:func:`beltdrive.engine.output.contact_summary`)."""
        from ..engine.output import contact_summary

        out = contact_summary(self._output_view(), rec, window)
        out.pop("pulleys")  # the engine's per-pulley means; the oracle's summary keeps its own
        out["contact"] = {k: (float(v) if isinstance(v, float) else int(v)) for k, v in self.counters.items()}
        return out


def _repair(basis: np.ndarray, nN: int, nH: int) -> np.ndarray:
    """Replace the singular basis choice of a possibly sticking point.

    With lambda_H01 non-basic and kappa_2 basic, kappa_2's column vanishes in the basis
    rows (its only entry is in the kappa_1 row): singular.  It occurs for points without
    normal force, whose friction variables are degenerate; the equivalent regular choice
    is both basic (lambda_H01 = 0, kappa_2 = -gT_ddot).
    """
    basis = basis.copy()
    h01 = basis[nN:nN + nH]
    k2 = basis[nN + nH:]
    bad = k2 & ~h01
    h01[bad] = True
    return basis
