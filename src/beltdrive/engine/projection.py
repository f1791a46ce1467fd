"""RK4's post-step gap projection (``solver.gap_projection_m``; issue 13, a deviation from the
paper).

The continuous set of Eq. (28) enforces ``g_ddot + g_dot / tau >= 0`` (the velocity relaxation
of the contact law): it holds a point's gap, not zero gap.  A point that joins it from the
impact set keeps the penetration its penalty landing left, and those penetrations scatter from
point to point (on a 0.06 m pulley at 80 elements -20 +- 15 um).  A sticking point moves with the
pulley's material point at its radius R + g_N, so the belt stuck at different gaps is strained
differently, by about g_N / R: EA g_N / R of tension, frozen into the stick zone as friction
between neighbours (docs/stick_zone_friction.md, item 18).

After an RK4 step, :func:`project_gaps` moves the belt (its positions only) by the least change
in the metric of its mass matrix that

* lifts every point of the continuous set (closed, ``|g_N_dot| <= tol_N``) that lies deeper
  than the projection depth ``d`` to ``g_N = -d``, and keeps the gap of the others;
* keeps the tangential position of every such point that may stick (``|g_T_dot| <= tol_T``, the
  rows of I_H), so that the projection does not make stuck points slide;

whenever one of them lies deeper than ``PROJECTION_TRIGGER`` d (the first-order projection leaves
a point within about (its lift)^2 / R of -d, and a point of the continuous set drifts little: the
trigger keeps the projections to the steps that land points, not to round-off).  The rows are
those of the points of ``contact.points``: the edge points, which join and leave the contact
problem while their element enters or leaves the wrap, get none (with them an element's stuck
points would hold more rows than it has coordinates).  To first order in the corrections, with W
the belt columns of the rows (``S^T m``, ``S^T t``), ``dq = M^-1 W (W^T M^-1 W)^-1 r``, the
Delassus matrix ``W^T M^-1 W`` from the constant point compliance of the LCP
(``c_pq (d_p . d_q)``).  The velocities, the pulleys and the arms are not moved (a
post-stabilisation in the sense of Ascher, Chin and Reich, 1994, on the belt alone).  Impact
points keep their penalty law.  A projection that would move a closed point farther than
``PROJECTION_MAX_MOVE`` times its largest lift is not made (counted in
``gap_projections_refused``): near-redundant rows amplify what their regularisation leaves.  A
depth ``d`` > 0 keeps the projected points closed: at ``g_N = 0`` the first-order projection
would leave half of them just open, out of the contact problem.

The trigger's check evaluates the contact kinematics of every step's end state once more (the
next step's first stage evaluates them again): 1-6 % of a step at 80 elements
(``benchmarks/gap_projection_cost.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .belt import add_point_force, gather_elements, mass_solve, point_vector
from .constants import (C_GAP_PROJECTIONS, C_GAP_PROJECTIONS_REFUSED, C_MAX_GAP_PROJECTED, JIT, PROJECTION_MAX_MOVE,
                        PROJECTION_REGULARISATION, PROJECTION_TRIGGER)
from .contact import contact_kinematics
from .rhs import kinematics

__all__ = ["project_gaps", "projection_rows"]


@njit(**JIT)
def projection_rows(contact, kin, depth):
    """The rows of the projection of :func:`project_gaps` over the closed points ``kin``
    (:class:`~beltdrive.engine.contact.Kinematics`): ``(point, direction, target)``, the index
    into ``kin`` of each row's point, its direction (n, 2) (the normal m, or the tangent t) and the
    change of the gap (or of the tangential position) it asks for [m].  Empty when no point of the
    continuous set lies deeper than ``PROJECTION_TRIGGER`` times ``depth``."""
    n = kin.idx.shape[0]
    always = contact.always
    deep = False
    nr = 0
    for i in range(n):
        if always[kin.idx[i]] and abs(kin.gN_dot[i]) <= contact.tol_N:
            nr += 1
            if abs(kin.gT_dot[i]) <= contact.tol_T:
                nr += 1
            if kin.gN[i] < -PROJECTION_TRIGGER * depth:
                deep = True
    if not deep:
        nr = 0
    point = np.empty(nr, dtype=np.int64)
    direction = np.empty((nr, 2))
    target = np.zeros(nr)
    if nr == 0:
        return point, direction, target
    r = 0
    for i in range(n):
        if not always[kin.idx[i]] or abs(kin.gN_dot[i]) > contact.tol_N:
            continue
        point[r] = i
        direction[r, 0] = kin.m[i, 0]
        direction[r, 1] = kin.m[i, 1]
        if kin.gN[i] < -depth:
            target[r] = -depth - kin.gN[i]
        r += 1
        if abs(kin.gT_dot[i]) <= contact.tol_T:
            point[r] = i
            direction[r, 0] = kin.t[i, 0]
            direction[r, 1] = kin.t[i, 1]
            r += 1
    return point, direction, target


@njit(**JIT)
def project_gaps(model, data, t, y):
    """``y`` with the belt's positions projected (module notes; ``model.contact.proj_depth`` the
    depth d [m]); ``y`` itself where nothing is to be moved.  Counts the projections and keeps the
    largest correction in ``data.counters``."""
    con = model.contact
    E, Ed, qb, bs = kinematics(model, t, y)
    kin = contact_kinematics(con, model.pulleys, model.bodies, bs, E, Ed)
    point, direction, target = projection_rows(con, kin, con.proj_depth)
    nr = point.shape[0]
    if nr == 0:
        return y
    idx = kin.idx
    cc = con.cc
    D = np.empty((nr, nr))
    for a in range(nr):
        pa = idx[point[a]]
        for b in range(nr):
            D[a, b] = cc[pa, idx[point[b]]] * (direction[a, 0] * direction[b, 0] + direction[a, 1] * direction[b, 1])
    dmax = 0.0
    for a in range(nr):
        dmax = max(dmax, D[a, a])
    for a in range(nr):
        # rows of two stuck points per element and more are near-redundant: their dependent
        # combinations move nothing (M^-1 W mu = 0), the regularisation bounds them
        D[a, a] += PROJECTION_REGULARISATION * dmax
    mu = np.linalg.solve(D, target)
    elem = con.elem
    S4 = con.S4
    conn = model.belt.conn
    nq = model.layout.nq
    gen = np.zeros(nq)
    for a in range(nr):
        p = idx[point[a]]
        add_point_force(gen, S4, p, conn, elem[p], direction[a, 0] * mu[a], direction[a, 1] * mu[a])
    dq = mass_solve(model.belt.Ls, model.belt.first, gen)
    cnt = data.counters
    top = 0.0
    for a in range(nr):
        top = max(top, target[a])
    # the guard: no closed point may move farther than PROJECTION_MAX_MOVE times the largest lift
    # (near-redundant rows amplify what their regularisation leaves; the step is then not projected)
    bound = PROJECTION_MAX_MOVE * top
    dE = gather_elements(dq, conn)
    for i in range(idx.shape[0]):
        p = idx[i]
        dx, dy = point_vector(S4, p, dE, elem[p])
        if dx * dx + dy * dy > bound * bound:
            cnt[C_GAP_PROJECTIONS_REFUSED] += 1
            return y
    out = y.copy()
    for i in range(nq):
        out[i] += dq[i]
    cnt[C_GAP_PROJECTIONS] += 1
    cnt[C_MAX_GAP_PROJECTED] = max(cnt[C_MAX_GAP_PROJECTED], top)
    return out
