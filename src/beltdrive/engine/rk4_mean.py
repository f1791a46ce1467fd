"""RK4 whose samples record the contact forces as their mean over the output interval
(``output.contact_forces = "interval_mean"`` with ``solver.integrator = "rk4"``).

A sample of RK4 normally holds the forces of the sampled state (``"at_sample"``): an instant of
forces that, in a stick zone, change within a fraction of a millisecond where a point nears the
slip zone.  Moreau-Jean's samples hold the mean of its impulses over the output interval
(:mod:`beltdrive.engine.moreau_system`).  This stepper gives RK4 the same kind of sample, so
that both integrators can be compared on the same measure (README, *Stick-zone friction
(issue 13)*): every stage's contact forces, weighted with RK4's weights b
(:data:`~beltdrive.engine.integrate.RK4_WEIGHTS`) and the step, are summed per material point
(normal and tangential force [N s]) and per pulley (the hub force [N s]); a sample divides the
sums by the time since the previous sample and restarts them.  The weighted stage forces of a
step are its share of the step's contact impulse / h: the same weights advance the state
(:func:`~beltdrive.engine.integrate.rk4_update`).

The trajectory is the one of :func:`~beltdrive.engine.integrate.rk4_steps`, bit for bit (the
same stages in the same order; tested).  The points a sample reports are those closed at the
sampled state (their sets, wrap angles, gaps and relative velocities are the sampled state's);
a point that left its pulley during the interval is not reported, one that landed during it
reports its mean since the previous sample over the whole interval.  The belt torques stay
those of the sampled state.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from .constants import JIT, STATUS_OK
from .integrate import RK4_WEIGHTS, rk4_finish, rk4_update
from .output import _hub_forces
from .rhs import evaluate
from .system import System

__all__ = ["Rk4MeanSystem", "with_rk4_mean", "rk4_mean_steps"]

_B1, _B2, _B3, _B4 = RK4_WEIGHTS


@njit(**JIT)  # not inlined: four inlined copies of the right-hand side take minutes to compile
def _stage(model, data, t, y, w, acc_N, acc_T, acc_F):
    """``(status, dy/dt)`` at (t, y) (:func:`~beltdrive.engine.rhs.evaluate`); adds ``w`` times
    the contact forces of the closed points to ``acc_N``, ``acc_T`` (P,) [N s] and their hub
    forces to ``acc_F`` (npul, 2) [N s]."""
    ev = evaluate(model, data, t, y)
    if ev.status == STATUS_OK:
        idx = ev.kin.idx
        f = ev.forces
        n = f.lamN.shape[0]
        for i in range(n):
            acc_N[idx[i]] += w * f.lamN[i]
            acc_T[idx[i]] += w * f.lamT[i]
        if n > 0:
            F = _hub_forces(ev.kin.m, ev.kin.t, ev.kin.pulley, f.lamN, f.lamT, acc_F.shape[0])
            for k in range(acc_F.shape[0]):
                acc_F[k, 0] += w * F[k, 0]
                acc_F[k, 1] += w * F[k, 1]
    return ev.status, ev.dy


@njit(**JIT)
def rk4_mean_steps(model, data, y, t0, h, k0, k1, acc_N, acc_T, acc_F, acc_time):
    """:func:`~beltdrive.engine.integrate.rk4_steps` (steps k0+1 .. k1, ``(k, y, status)``),
    summing every completed step's weighted stage forces into ``acc_N``, ``acc_T``, ``acc_F``
    [N s] and its length into ``acc_time[0]`` [s].  A step that fails adds what its stages
    before the failure added (the run stops there)."""
    hh = 0.5 * h
    for k in range(k0 + 1, k1 + 1):
        t = t0 + (k - 1) * h
        st, d1 = _stage(model, data, t, y, _B1 * h, acc_N, acc_T, acc_F)
        if st != STATUS_OK:
            return k - 1, y, st
        st, d2 = _stage(model, data, t + hh, y + hh * d1, _B2 * h, acc_N, acc_T, acc_F)
        if st != STATUS_OK:
            return k - 1, y, st
        st, d3 = _stage(model, data, t + hh, y + hh * d2, _B3 * h, acc_N, acc_T, acc_F)
        if st != STATUS_OK:
            return k - 1, y, st
        st, d4 = _stage(model, data, t + h, y + h * d3, _B4 * h, acc_N, acc_T, acc_F)
        if st != STATUS_OK:
            return k - 1, y, st
        st, y_new = rk4_update(y, h, d1, d2, d3, d4)
        if st != STATUS_OK:
            return k - 1, y, st
        y = rk4_finish(model, data, t + h, y_new)
        acc_time[0] += h
    return k1, y, STATUS_OK


@dataclass
class Rk4MeanSystem(System):
    """A :class:`~beltdrive.engine.system.System` integrated by RK4 whose samples record the
    contact forces and hub loads as their mean over the output interval (module notes).  The
    sums (``acc_*``) are mutable data of the run, as the warm-start memory is."""

    acc_N: np.ndarray = field(default_factory=lambda: np.zeros(0))
    acc_T: np.ndarray = field(default_factory=lambda: np.zeros(0))
    acc_F: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    acc_time: np.ndarray = field(default_factory=lambda: np.zeros(1))

    @property
    def stepper(self):
        def steps(model, data, y, t0, h, k0, k1):
            return rk4_mean_steps(model, data, y, t0, h, k0, k1, self.acc_N, self.acc_T, self.acc_F, self.acc_time)

        return steps

    def copy(self) -> "Rk4MeanSystem":
        return replace(self, data=self.data.copy(), acc_N=self.acc_N.copy(), acc_T=self.acc_T.copy(),
                       acc_F=self.acc_F.copy(), acc_time=self.acc_time.copy())

    def restart_means(self) -> None:
        """Zero the sums (a sample, or the start of a resumed run)."""
        for a in (self.acc_N, self.acc_T, self.acc_F, self.acc_time):
            a[...] = 0.0

    def sample(self, t: float, y: np.ndarray, bp_xi: np.ndarray, record_nodes: bool = True) -> dict:
        """:meth:`System.sample` with the contact forces (``lambda_*``, ``f_*``) and hub loads
        the means since the previous sample; the sums restart.  A sample with no time since the
        previous one (the run's first) keeps the forces of its state."""
        from .output import sample

        dt = float(self.acc_time[0])
        means = None
        if dt > 0.0:
            means = (self.acc_N / dt, self.acc_T / dt, self.acc_F / dt)
        rec = sample(self, t, y, bp_xi, record_nodes, contact_means=means)
        self.restart_means()
        return rec


def with_rk4_mean(system: System) -> Rk4MeanSystem:
    """``system`` integrated by RK4 with interval-mean contact forces in its samples."""
    P = system.model.contact.elem.shape[0]
    return Rk4MeanSystem(**system.base_fields(), acc_N=np.zeros(P), acc_T=np.zeros(P), acc_F=np.zeros((len(system.names), 2)),
                         acc_time=np.zeros(1))
