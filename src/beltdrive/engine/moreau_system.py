"""A system integrated by Moreau-Jean (:mod:`beltdrive.engine.moreau`): its settings, its stepper,
and samples that record the last step's contact impulses / h (kept apart from the compiled
module so that editing it does not invalidate the compiled kernels)."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from .belt import gather_elements
from .bodies import body_kinetic_energy
from .constants import SET_OPEN, SET_SLIDING, SET_STICKING, STICK_MARGIN
from .contact import contact_kinematics
from .moreau import ENERGY_TERMS, MoreauParams, moreau_params, moreau_stepper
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
    sums.  It also records the energy flows since the start (:data:`~.moreau.ENERGY_TERMS`) and
    the kinetic energy of the bodies (:data:`~.output.ENERGY_VARIABLES`)."""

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
        from .output import body_record, hub_loads, point_lengths, sample, wrap_angles

        par = self.par
        dt = float(par.acc_time[0])
        acc_Q = par.acc_Q.copy()
        acc_PN = par.acc_PN.copy()
        acc_PT = par.acc_PT.copy()
        for a in (par.acc_PN, par.acc_PT, par.acc_Q, par.acc_time):
            a[:] = 0.0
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
        on = (par.last_pulley >= 0) & (par.last_PN > 0.0)
        P = on.shape[0]
        # wrap angles of every point near a pulley (an edge point of the last step may no longer
        # be a candidate at this state); point lengths over the candidates of this state
        kin = contact_kinematics(self._contact_all, par.pulleys_la, model.bodies, bs, E, Ed)
        kin_c = contact_kinematics(model.contact, par.pulleys_la, model.bodies, bs, E, Ed)
        # the gaps to the pulleys themselves: those to the radii widened by the look-ahead, plus it
        rec["gN_m"] = kin_c.g_all + par.lookahead
        lN = np.where(on, acc_PN / dt, 0.0) if dt > 0 else np.zeros(P)
        lT = np.where(on, acc_PT / dt, 0.0) if dt > 0 else np.zeros(P)
        stick = np.abs(par.last_PT) < par.last_mu * par.last_PN * (1.0 - STICK_MARGIN)
        ang = np.full(P, np.nan)
        ang[kin.idx] = wrap_angles(self, kin)
        ang = np.where(on, ang, np.nan)
        length = point_lengths(self, E, kin_c.active | on)
        with np.errstate(invalid="ignore", divide="ignore"):
            fN = np.where(on, lN / length, 0.0)
            fT = np.where(on, lT / length, 0.0)
        rec.update({
            "contact_pulley": np.where(on, par.last_pulley, -1),
            "contact_wrap_angle_rad": ang,
            "contact_set": np.where(on, np.where(stick, SET_STICKING, SET_SLIDING), SET_OPEN),
            "lambda_N_N": lN,
            "lambda_T_N": lT,
            "f_N_N_m": fN,
            "f_T_N_m": fT,
            "gT_dot_m_s": np.where(on, par.last_UT, np.nan),
            **hub_loads(self, kin, lN, lT),  # from the interval-mean impulses, as the forces above
        })
        return rec


# the arrays of MoreauParams a step writes (W: the iteration matrix's buffer), copied with the system
_LAST_FIELDS = ("last_pulley", "last_PN", "last_PT", "last_UT", "last_mu", "last_Q", "last_h", "acc_PN", "acc_PT",
                "acc_Q", "acc_time", "energy", "W")
# work buffers of a step (written before they are read): a copy gets its own, not their contents
_WORK_FIELDS = ("W0", "K")


def with_moreau(system: System, theta: float | None = None, gamma: float | None = None) -> MoreauSystem:
    """``system`` integrated by Moreau-Jean with ``theta`` and the gap stabilisation ``gamma``
    (defaults: the drive's ``solver.theta`` and ``solver.gap_stabilisation``)."""
    th = system.drive.solver.theta if theta is None else theta
    ga = system.drive.solver.gap_stabilisation if gamma is None else gamma
    fields = {f.name: getattr(system, f.name) for f in dataclasses.fields(System)}
    fields["engine"] = "compiled"
    return MoreauSystem(**fields, par=moreau_params(system, theta=th, gamma=ga))
