"""The right-hand side of the equations of motion (Eqs. 25-27, 40) in named stages.

Each stage is a compiled function of the model (and, where the contact problem is solved, the
data); another integrator can call the stages it needs:

1. :func:`kinematics`: element coordinates and rates, body coordinates and what the bodies state
   (:func:`~beltdrive.engine.bodies.body_kinematics`: velocities, prescribed where speed-driven,
   prescribed accelerations, applied forces, inertia, wheel kinematics);
2. :func:`smooth_forces`: the free accelerations h of Eq. (25): element forces, gravity and the
   mass solve for the belt, the applied and weight forces through the bodies' inverse inertia;
3. :func:`contact`: contact kinematics and sets, the LCP (assembly, solution), the contact
   forces and their accelerations;
4. :func:`accelerations`: the state derivative.

:func:`evaluate` runs them all and returns what a sample records; :func:`rhs` only the status
and the derivative.

**Signatures.** A stage takes the model, the data where it touches the warm-start memory, the
caches or the counters, and the arrays the previous stages produced (``E, Ed, qb, bs, h_belt,
h_b``), and returns its own; the intermediates are not stored in work arrays of the data.  That
is deliberate: their sizes change from one evaluation to the next (the closed points, the sets,
the LCP), so work arrays would have to be allocated at their largest size and sliced, and every
stage would read its inputs back from memory instead of registers; the stages are inlined into
:func:`evaluate`, so passing them costs nothing, while a data object holding them would be one
more tuple of arrays counted at every call boundary (the reason the stages are inlined at all).
Another integrator calls the stages in order and passes their results on, as :func:`evaluate`
does.

The stages, and the functions they call once per evaluation, are inlined into their callers
(``inline="always"``): every call boundary passes the model's and the data's tuples of arrays
and counts references to each array; the inlining took about 3 % off the cost of a step
(measured against the previous implementation, which passed the arrays one by one).  The one
exception is the contact stage (:func:`contact`), compiled as a function of its own: inlined, it
made the one large function of the right-hand side slower to run (measured in one process, RK4
steps of the paper's drive at 40 elements, bit-identical trajectories: 235 -> 222 us per step,
least of 20 batches of 300; compiling ``solve_lcp`` as a function of its own as well, or the
bodies' functions instead, made it slower: 240 and 278).

**Reference counts.** Inlined or not, every array in a tuple that a function binds, passes or
receives has its reference count raised and lowered by an atomic operation wherever Numba's
pruning pass cannot pair them up; with the bodies' interface (the model's 49 arrays, the
:class:`~beltdrive.engine.bodies.BodyState`, the contact kinematics, sets and LCP) this took a
fifth of a right-hand side, and it was the whole of issue 9's slow-down against 887c7e5.
:func:`evaluate` and :func:`contact` therefore work on borrowed views
(:func:`~beltdrive.engine.borrow.borrowed`: the same memory without a reference count) of the
model, the data and the intermediates they make, each owner kept alive until its views are done
(:func:`~beltdrive.engine.borrow.keep_alive`, or returned).  Nothing else changes: the
trajectory is bit-identical.  Measured with ``benchmarks/compare_commits.py`` (RK4 at 40
elements, processor time per step, medians of 3 rounds): 887c7e5 361 us, before 433 us (+20 %),
with the borrowed views 362 us (+0.3 %); the share of ``NRT_incref``/``NRT_decref`` in a step
from ``benchmarks/refcount_share.py``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .belt import belt_forces, gather_elements, mass_solve
from .borrow import borrowed, keep_alive
from .bodies import BodyState, add_generalised_forces, body_forces, body_kinematics, free_accelerations
from .constants import (C_LCP_SOLVES, C_MAX_LCP_RESIDUAL, C_MAX_LCP_SIZE, C_MAX_PENETRATION, C_RHS, JIT,
                        STATUS_LCP_FAILED, STATUS_OK)
from .contact import ContactForces, Kinematics, contact_apply, contact_kinematics, no_kinematics
from .lcp.assemble import lcp_assemble
from .lcp.solve import solve_lcp
from .model import belt_positions, belt_rates, body_coordinates, body_rates

__all__ = ["Evaluation", "kinematics", "smooth_forces", "contact", "accelerations", "evaluate", "rhs"]


class Evaluation(NamedTuple):
    """One evaluation: ``status`` (STATUS_*), the derivative ``dy``, the body coordinates ``qb``
    and what the bodies state (``bodies``: velocities, prescribed accelerations, applied forces,
    wheel kinematics, :class:`~beltdrive.engine.bodies.BodyState`), the belt's generalised force
    on the body coordinates ``Q_belt``; the contact kinematics and forces."""

    status: int
    dy: np.ndarray
    qb: np.ndarray
    bodies: BodyState
    Q_belt: np.ndarray
    kin: Kinematics
    forces: ContactForces


@njit(inline="always", **JIT)
def kinematics(model, t, y):
    """Stage 1: ``(E, Ed, qb, bs)``: element coordinates and rates, body coordinates and the
    :class:`~beltdrive.engine.bodies.BodyState`."""
    lay = model.layout
    qb = body_coordinates(lay, y)
    bs = body_kinematics(model, t, qb, body_rates(lay, y))
    E = gather_elements(belt_positions(lay, y), model.belt.conn)
    Ed = gather_elements(belt_rates(lay, y), model.belt.conn)
    return E, Ed, qb, bs


@njit(inline="always", **JIT)
def smooth_forces(model, E, Ed, qb, bs):
    """Stage 2: the free accelerations ``(h_belt, h_b)`` of Eq. (25) (belt and body coordinates)."""
    belt = model.belt
    nq = model.layout.nq
    f = belt_forces(belt, E, Ed, nq)
    h_belt = mass_solve(belt.Ls, belt.first, f)
    h_b = free_accelerations(model.bodies, bs, body_forces(model, qb, bs))
    return h_belt, h_b


@njit(inline="always", **JIT)
def _no_forces(model):
    e = np.empty(0)
    return ContactForces(np.zeros(model.layout.nq), np.zeros(model.layout.nb), e, e, np.empty(0, dtype=np.int64),
                         0.0)


@njit(**JIT)  # not inlined: see the module notes
def contact(model, data, E, Ed, bs, h_belt, h_b):
    """Stage 3: contact kinematics, sets, LCP and forces; adds the contact accelerations to
    ``h_belt`` and ``h_b`` (in place).  Returns ``(status, kinematics, forces)``; status
    STATUS_LCP_FAILED when not even Lemke's algorithm solved the LCP (the accelerations are then
    those without contact and the warm-start memory is unchanged)."""
    model = borrowed(model)  # the caller owns them; already borrowed when called from evaluate
    data = borrowed(data)
    con = model.contact
    bodies = model.bodies
    if not con.enabled:
        return STATUS_OK, no_kinematics(con.elem.shape[0], bodies.free.shape[1]), _no_forces(model)
    pul = model.pulleys
    belt = model.belt
    kin_own = contact_kinematics(con, pul, bodies, bs, E, Ed)
    if kin_own.idx.shape[0] == 0:
        return STATUS_OK, kin_own, _no_forces(model)
    kin = borrowed(kin_own)
    cnt = data.counters
    cnt[C_MAX_PENETRATION] = max(cnt[C_MAX_PENETRATION], -kin.gN.min())
    hE = gather_elements(h_belt, belt.conn)
    sets_own, prob_own = lcp_assemble(kin, hE, h_b, con, pul, bodies, bs, data)
    sets_ = borrowed(sets_own)
    prob = borrowed(prob_own)
    sol_own = solve_lcp(prob, sets_, kin, con, bodies, bs, data)
    sol = borrowed(sol_own)
    if sol.size >= 0:
        cnt[C_LCP_SOLVES] += 1
        cnt[C_MAX_LCP_SIZE] = max(cnt[C_MAX_LCP_SIZE], sol.size)
    if not sol.ok:
        return STATUS_LCP_FAILED, kin_own, _no_forces(model)
    forces = contact_apply(sol, sets_, kin, con, belt, bodies, model.layout.nq, model.layout.nb, data)
    if sol.size >= 0:
        cnt[C_MAX_LCP_RESIDUAL] = max(cnt[C_MAX_LCP_RESIDUAL], forces.resid)
    dq = mass_solve(belt.Ls, belt.first, forces.gen)
    for i in range(h_belt.shape[0]):
        h_belt[i] += dq[i]
    add_generalised_forces(bodies, bs, h_b, forces.Q)
    keep_alive(sets_own)  # the owners of the borrowed views, released only here
    keep_alive(prob_own)
    keep_alive(sol_own)
    return STATUS_OK, kin_own, forces


@njit(inline="always", **JIT)
def accelerations(model, y, bs, h_belt, h_b):
    """Stage 4: dy/dt = [p', h_belt, u, h_b] (Eq. 27)."""
    nq = model.layout.nq
    nb = model.layout.nb
    pd = belt_rates(model.layout, y)
    u = bs.u
    dy = np.empty(2 * nq + 2 * nb)
    for i in range(nq):
        dy[i] = pd[i]
        dy[nq + i] = h_belt[i]
    for k in range(nb):
        dy[2 * nq + k] = u[k]
        dy[2 * nq + nb + k] = h_b[k]
    return dy


@njit(inline="always", **JIT)
def evaluate(model, data, t, y):
    """All stages at (t, y): the :class:`Evaluation`.  Updates the warm-start memory, the caches
    and the counters of ``data``."""
    model = borrowed(model)  # the caller owns the model and the data
    data = borrowed(data)
    data.counters[C_RHS] += 1
    E, Ed, qb, bs_own = kinematics(model, t, y)
    bs = borrowed(bs_own)  # owned by bs_own, returned below
    h_belt, h_b = smooth_forces(model, E, Ed, qb, bs)
    status, kin, forces = contact(model, data, E, Ed, bs, h_belt, h_b)
    dy = accelerations(model, y, bs, h_belt, h_b)
    return Evaluation(status, dy, qb, bs_own, forces.Q, kin, forces)


@njit(**JIT)  # not inlined: RK4 calls it four times, and four inlined copies take minutes to compile
def rhs(model, data, t, y):
    """``(status, dy/dt)`` at (t, y) (:func:`evaluate` without the rest)."""
    ev = evaluate(model, data, t, y)
    return ev.status, ev.dy
