"""A system integrated by Moreau-Jean (:mod:`beltdrive.engine.moreau`): its settings, its stepper,
and samples that record the mean contact impulses / h since the previous sample (the sample's
contact part in one compiled call, :func:`_contact_sample`)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np
from numba import njit

from .belt import gather_elements
from .bodies import body_kinetic_energy
from .constants import JIT, SET_OPEN, SET_SLIDING, SET_STICKING, STICK_MARGIN
from .contact import contact_kinematics
from .moreau import ENERGY_TERMS, MoreauParams, moreau_params, moreau_stepper
from .output import _point_lengths, _wrap_angles
from .system import System

__all__ = ["MoreauSystem", "with_moreau"]

@dataclass
class MoreauSystem(System):
    """A :class:`~beltdrive.engine.system.System` integrated by Moreau-Jean: its settings
    ``par`` and the stepper.  A sample records, instead of RK4's acceleration-level evaluation,
    the mean contact forces and belt torques (generalised forces on the body coordinates, mapped
    to the wheels) since the previous sample (impulses summed over the
    steps / their time: a sample of one step would alias the step-scale oscillation of the
    theta-method), and the sets and relative velocities of the last step; it then restarts the
    sums.  With ``output.contact_forces = "last_step"`` its contact forces (and hub loads) are
    those of the last step instead (docs/stick_zone_friction.md, item 13).  It also records the energy
    flows since the start (:data:`~.moreau.ENERGY_TERMS`) and the kinetic energy of the bodies
    (:data:`~.output.ENERGY_VARIABLES`)."""

    par: MoreauParams | None = None
    #: samples carry the energy flows (:data:`~.output.ENERGY_VARIABLES`)
    records_energy: ClassVar[bool] = True

    @property
    def stepper(self):
        return moreau_stepper(self.par)

    def copy(self) -> "MoreauSystem":
        par = self.par._replace(**{k: getattr(self.par, k).copy() for k in _LAST_FIELDS},
                                **{k: np.zeros_like(getattr(self.par, k)) for k in _WORK_FIELDS})
        return replace(self, data=self.data.copy(), par=par)

    @functools.cached_property
    def _contact_all(self):
        """The contact model with every point a candidate (the samples' wrap angles)."""
        con = self.model.contact
        return con._replace(always=np.ones(con.elem.shape[0], dtype=np.bool_))

    def sample(self, t: float, y: np.ndarray, bp_xi: np.ndarray, record_nodes: bool = True) -> dict:
        from .output import _cached, _wrap_reference, body_record, hub_record, sample

        par = self.par
        dt = float(par.acc_time[0])
        acc_Q = par.acc_Q.copy()
        acc_PN = par.acc_PN.copy()
        acc_PT = par.acc_PT.copy()
        acc_F = par.acc_F.copy()
        for a in (par.acc_PN, par.acc_PT, par.acc_Q, par.acc_F, par.acc_time):
            a[...] = 0.0
        Q_belt = acc_Q / dt if dt > 0 else np.zeros_like(acc_Q)
        model = self.model
        y = np.ascontiguousarray(y, dtype=float)
        p, pd, qb, ub = self.split(y)
        body = body_record(model, float(t), np.ascontiguousarray(qb), np.ascontiguousarray(ub), Q_belt)
        bs = body[0]
        conn = model.belt.conn
        E = gather_elements(p, conn)
        Ed = gather_elements(pd, conn)
        # the torques and the arms' belt moments from the mean impulses, no RK4 evaluation
        rec = sample(self, t, y, bp_xi, record_nodes, Q_belt=Q_belt, state=(body, E, Ed))
        rec.update({name: float(par.energy[k]) for k, name in enumerate(ENERGY_TERMS)})
        rec["body_kinetic_energy_J"] = body_kinetic_energy(model, bs)
        if not self.has_contact:
            return rec
        start, wrap = _cached(self, "_wrap_reference", lambda: _wrap_reference(self))
        pts = self.points
        if self.drive.output.contact_forces == "last_step":  # the last step's impulses over its step
            PN, PT, dt_c, FI = par.last_PN, par.last_PT, float(par.last_h[0]), par.last_F
        else:  # their mean over the output interval
            PN, PT, dt_c, FI = acc_PN, acc_PT, dt, acc_F
        # one compiled call (each call from Python unboxes its arguments: ~20 us for the model's parts)
        gN, pulley, ang, sets, lN, lT, fN, fT, UT = _contact_sample(
            self._contact_all, model.contact, par.pulleys_la, model.bodies, bs, E, Ed, par.last_pulley, par.last_PN,
            par.last_PT, par.last_mu, par.last_UT, PN, PT, dt_c, par.lookahead,
            np.ascontiguousarray(model.pulleys.side, dtype=float), start, wrap, pts.X,
            float(self.mesh.natural_length), pts.dS4, pts.elem)
        rec.update({
            "gN_m": gN,
            "contact_pulley": pulley,
            "contact_wrap_angle_rad": ang,
            "contact_set": sets,
            "lambda_N_N": lN,
            "lambda_T_N": lT,
            "f_N_N_m": fN,
            "f_T_N_m": fT,
            "gT_dot_m_s": UT,
            # the hub's impulses summed step by step along each step's directions, over the same time
            **hub_record(FI / dt_c if dt_c > 0.0 else np.zeros_like(FI)),
        })
        return rec


@njit(**JIT)
def _contact_sample(con_all, con, pulleys_la, bodies, bs, E, Ed, last_pulley, last_PN, last_PT, last_mu, last_UT,
                    acc_PN, acc_PT, dt, lookahead, side, start, wrap, X, L_tot, dS4, elem):
    """The contact part of :meth:`MoreauSystem.sample` at the body states ``bs`` and element
    coordinates ``E``, ``Ed``: per material point the gap to the pulleys [m] (of the candidates'
    kinematics ``con``; ``pulleys_la`` has the radii widened by ``lookahead``), and for the points
    in the last step's contact problem with a positive normal impulse (``last_*``,
    :class:`~.moreau.MoreauParams`; the others: pulley -1, NaN or 0) the pulley, wrap angle [rad]
    (:func:`~beltdrive.engine.output._wrap_angles` of the kinematics of every point near a pulley,
    ``con_all``: an edge point of the last step may no longer be a candidate at this state), set,
    the mean forces since the previous sample (impulses ``acc_PN``, ``acc_PT`` summed over ``dt``
    s) [N] and per unit length [N/m] (:func:`~beltdrive.engine.output._point_lengths` over the candidates of this
    state and those points), and the relative tangential velocity at the end of the last step [m/s].
    (The hub forces come from the step's own sums, ``MoreauParams.acc_F``: these points' mean
    impulses along the sample's directions would miss the points that left the contact in the
    interval and turn the rest with the belt.)"""
    kin = contact_kinematics(con_all, pulleys_la, bodies, bs, E, Ed)
    kin_c = contact_kinematics(con, pulleys_la, bodies, bs, E, Ed)
    P = last_pulley.shape[0]
    on = np.empty(P, dtype=np.bool_)
    for p in range(P):
        on[p] = last_pulley[p] >= 0 and last_PN[p] > 0.0
    gN = kin_c.g_all + lookahead
    lN = np.zeros(P)
    lT = np.zeros(P)
    if dt > 0.0:
        for p in range(P):
            if on[p]:
                lN[p] = acc_PN[p] / dt
                lT[p] = acc_PT[p] / dt
    ang_all = np.full(P, np.nan)
    ang_k = _wrap_angles(kin.m, kin.pulley, side, start, wrap)
    for i in range(kin.idx.shape[0]):
        ang_all[kin.idx[i]] = ang_k[i]
    sel = np.empty(P, dtype=np.bool_)
    for p in range(P):
        sel[p] = kin_c.active[p] or on[p]
    length = _point_lengths(X, sel, L_tot, dS4, elem, E)
    pulley = np.full(P, -1, dtype=np.int64)
    ang = np.full(P, np.nan)
    sets = np.full(P, SET_OPEN, dtype=np.int64)
    fN = np.zeros(P)
    fT = np.zeros(P)
    UT = np.full(P, np.nan)
    for p in range(P):
        if on[p]:
            pulley[p] = last_pulley[p]
            ang[p] = ang_all[p]
            stick = abs(last_PT[p]) < last_mu[p] * last_PN[p] * (1.0 - STICK_MARGIN)
            sets[p] = SET_STICKING if stick else SET_SLIDING
            fN[p] = lN[p] / length[p]
            fT[p] = lT[p] / length[p]
            UT[p] = last_UT[p]
    return gN, pulley, ang, sets, lN, lT, fN, fT, UT


# the arrays of MoreauParams a step writes (W: the iteration matrix's buffer), copied with the system
_LAST_FIELDS = ("last_pulley", "last_PN", "last_PT", "last_UT", "last_mu", "last_Q", "last_h", "last_F", "acc_PN",
                "acc_PT", "acc_Q", "acc_F", "acc_time", "energy", "W")
# work buffers of a step (written before they are read): a copy gets its own, not their contents
_WORK_FIELDS = ("W0", "K")


def with_moreau(system: System, theta: float | None = None, gamma: float | None = None) -> MoreauSystem:
    """``system`` integrated by Moreau-Jean with ``theta`` and the gap stabilisation ``gamma``
    (defaults: the drive's ``solver.theta`` and ``solver.gap_stabilisation``)."""
    th = system.drive.solver.theta if theta is None else theta
    ga = system.drive.solver.gap_stabilisation if gamma is None else gamma
    fields = system.base_fields()
    fields["engine"] = "compiled"
    return MoreauSystem(**fields, par=moreau_params(system, theta=th, gamma=ga))
