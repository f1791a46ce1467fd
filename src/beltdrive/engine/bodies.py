"""The rigid bodies, and the one interface through which the rest of the engine sees them.

A body declares (in :class:`~beltdrive.engine.model.BodyModel`) its degrees of freedom: a block
of ``ndof`` coordinates of the state's body block (``dof0`` its first), which of them are free
(integrated under forces) and which prescribed (a speed profile: the acceleration is the
profile's derivative, the force is an output).  Each evaluation it states, in a
:class:`BodyState` built by :func:`body_kinematics`:

* its velocity coordinates ``u`` (prescribed ones from their profile) and prescribed
  accelerations, and the applied generalised forces;
* its **inertia block** ``M`` (ndof x ndof) over its free coordinates, whose inverse, the
  inverse-inertia block, :func:`minv_times` applies and :func:`inverse_inertia` forms (zero
  rows and columns for prescribed coordinates: a prescribed motion takes any force);
* the **kinematics of its wheels** (the circles the belt touches): centre ``c`` and radius, and the
  rigid velocity field of the wheel, ``v(x) = V + omega z x (x - O)`` with reference point O,
  linear in u (``V = JV u``, ``omega = Jw u``) plus the bias accelerations ``aO``, ``alpha_b``
  (the parts of dV/dt and d omega/dt not proportional to du/dt).  The velocity of a material
  point x of the wheel is therefore ``v(x) = J(x) u`` with the Jacobian
  ``J(x) = JV + (z x (x - O)) Jw`` (2 x ndof), which :mod:`beltdrive.engine.contact` projects on
  the contact directions (the body-Jacobian rows G of each contact point).

The contact code (:mod:`.contact`, :mod:`.lcp`) uses only this interface: the Delassus term of two
contact points on one body is ``G_r M^-1 G_q^T``, a low-rank update of rank ndof per body.  A new
body type (a tensioner arm, an idler on a lever) adds its branch to the functions of this module
and its fields to the model; the contact and LCP code stay as they are.

Body types (a new type adds its branch to :func:`body_kinematics`, :func:`body_forces`,
:func:`wheel_centres`, :func:`wheel_angles`, :func:`wheel_torques`, :func:`bearing_torques`,
:func:`joint_torques`):

* ``BODY_PULLEY``: a pulley on a revolute joint to ground at P (Section 2, Eqs. 14-15); one
  coordinate, its angle theta; O = P, V = 0, Jw = 1, no bias; the geometric centre
  ``P + A(theta) u_e`` (eccentricity u_e); inverse inertia ``1/J_P`` about P,
  ``J_P = J + m |e|^2``; the torque of its weight about P.
* ``BODY_ARM``: a pulley on a tensioner arm pivoting about a fixed point (issue 12); two
  coordinates, the pulley's (absolute) angle and the arm angle phi (the polar angle of the pulley
  centre about the pivot).  Centre ``c = pivot + L (cos phi, sin phi)``; O = c, ``V = L phi_dot
  (-sin phi, cos phi)`` (JV: the arm column), ``Jw = (1, 0)``, bias ``aO = -L phi_dot^2 (cos phi,
  sin phi)``; inertia ``diag(J, J_arm + m L^2)`` (the kinetic energy of pulley and arm in these
  coordinates); forces: the pulley's drive, the bearing damping on the relative rotation of pulley
  and arm (on both), and on the arm the torsion spring ``preload - k (phi - phi_n)``, its viscous
  damping and regularised dry friction (:func:`arm_torque`) and the pulley's weight about the pivot.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .constants import BODY_ARM, BODY_PULLEY, JIT, KIND_SPEED, KIND_SPEED_TORQUE, KIND_TORQUE
from .profiles import profile_value

__all__ = ["BodyState", "pulley_centres", "wheel_centres", "wheel_angles", "gravity_torque", "body_kinematics", "body_forces", "minv_times",
           "inverse_inertia", "free_accelerations", "add_generalised_forces", "wheel_torques", "joint_torques",
           "body_kinetic_energy"]


class BodyState(NamedTuple):
    """What the bodies state at one evaluation (arrays over the wheels ``k`` or over the body
    coordinates ``i``, blocks over the bodies ``b``).

    ``u`` (nb,) the velocity coordinates (prescribed ones from their profile), ``alpha_p`` (nb,)
    prescribed accelerations (0 where free), ``Q_ext`` (nb,) applied generalised forces [N m];
    ``M`` (nbody, nd, nd) the inertia blocks of the free coordinates (see :func:`minv_times`); per wheel: centre ``c`` (nw, 2) [m],
    reference point ``O`` (nw, 2), its velocity ``V`` (nw, 2) [m/s], angular velocity ``w`` (nw,)
    [rad/s], the Jacobians ``J`` (nw, 3, nd) of (V_x, V_y, omega) with respect to the body's
    velocity coordinates, and the bias accelerations ``bias`` (nw, 3): (aO_x, aO_y, alpha_b)."""

    u: np.ndarray
    alpha_p: np.ndarray
    Q_ext: np.ndarray
    M: np.ndarray
    c: np.ndarray
    O: np.ndarray
    V: np.ndarray
    w: np.ndarray
    J: np.ndarray
    bias: np.ndarray


@njit(inline="always", **JIT)
def _pulley_centre(Pj, ecc, k, theta, out):
    """Geometric centre P + A(theta) u_e of pulley k into ``out`` (2,) [m] (Eq. 15)."""
    c = math.cos(theta)
    s = math.sin(theta)
    out[0] = Pj[k, 0] + (c * ecc[k, 0] - s * ecc[k, 1])
    out[1] = Pj[k, 1] + (s * ecc[k, 0] + c * ecc[k, 1])


@njit(**JIT)
def pulley_centres(theta, Pj, ecc):
    """Geometric centres P + A(theta) u_e (np, 2) [m] of pulleys at the angles theta (Eq. 15)."""
    npul = Pj.shape[0]
    cs = np.empty((npul, 2))
    for k in range(npul):
        _pulley_centre(Pj, ecc, k, theta[k], cs[k])
    return cs


@njit(inline="always", **JIT)
def _arm_centre(arms, a, phi, out):
    """Centre of the pulley on arm a at the arm angle phi, pivot + L (cos phi, sin phi) [m]."""
    out[0] = arms.pivot[a, 0] + arms.L[a] * math.cos(phi)
    out[1] = arms.pivot[a, 1] + arms.L[a] * math.sin(phi)


@njit(inline="always", **JIT)
def arm_torque(arms, a, phi, phid):
    """Torque of arm a's torsion spring, viscous damper and (regularised) dry friction on the arm
    at angle phi and rate phid [N m] (counterclockwise positive)."""
    tq = arms.preload[a] - arms.k[a] * (phi - arms.theta_n[a]) - arms.c[a] * phid
    if arms.Tf[a] != 0.0:
        tq -= arms.Tf[a] * math.tanh(phid / arms.w_eps[a])  # branch: arm-friction
    return tq


@njit(**JIT)
def wheel_centres(model, qb):
    """The centre of every wheel (np, 2) [m] at the body coordinates ``qb``."""
    bodies = model.bodies
    pul = model.pulleys
    c = np.empty((pul.P.shape[0], 2))
    for b in range(bodies.kind.shape[0]):
        k = bodies.wheel[b]
        if bodies.kind[b] == BODY_PULLEY:
            _pulley_centre(pul.P, pul.ecc, k, qb[bodies.dof0[b]], c[k])
        elif bodies.kind[b] == BODY_ARM:
            _arm_centre(model.arms, bodies.arm[b], qb[bodies.dof0[b] + 1], c[k])
    return c


@njit(**JIT)
def wheel_angles(model, qb):
    """The angle of every wheel [rad] at the body coordinates ``qb`` (a pulley: its coordinate)."""
    bodies = model.bodies
    out = np.zeros(model.pulleys.P.shape[0])
    for b in range(bodies.kind.shape[0]):
        out[bodies.wheel[b]] = qb[bodies.dof0[b]]  # a pulley and an arm's pulley: the first coordinate
    return out


@njit(**JIT)
def arm_states(model, qb, ub):
    """Per arm: angle [rad], rate [rad/s], the torque of spring, damper and friction [N m]."""
    bodies = model.bodies
    na = model.arms.L.shape[0]
    out = np.zeros((na, 3))
    for b in range(bodies.kind.shape[0]):
        if bodies.kind[b] == BODY_ARM:
            a = bodies.arm[b]
            i = bodies.dof0[b] + 1
            out[a, 0] = qb[i]
            out[a, 1] = ub[i]
            out[a, 2] = arm_torque(model.arms, a, qb[i], ub[i])
    return out


@njit(inline="always", **JIT)
def _weight_torque(ecc, mass, g, k, theta):
    """Torque about P of pulley k's weight acting at its geometric centre [N m]."""
    c = math.cos(theta)
    s = math.sin(theta)
    ax = c * ecc[k, 0] - s * ecc[k, 1]
    ay = s * ecc[k, 0] + c * ecc[k, 1]
    return mass[k] * (ax * g[1] - ay * g[0])


@njit(**JIT)
def gravity_torque(theta, ecc, mass, g):
    """Torque about P of each pulley's weight acting at its geometric centre [N m]."""
    npul = theta.shape[0]
    out = np.zeros(npul)
    for k in range(npul):
        out[k] = _weight_torque(ecc, mass, g, k, theta[k])
    return out


@njit(inline="always", **JIT)
def body_kinematics(model, t, qb, ub):
    """The :class:`BodyState` at time t with body coordinates ``qb`` and velocities ``ub``."""
    bodies = model.bodies
    pul = model.pulleys
    nb = ub.shape[0]
    nbody = bodies.kind.shape[0]
    nd = bodies.free.shape[1]
    nw = pul.P.shape[0]
    u = ub.copy()
    alpha_p = np.zeros(nb)
    Q_ext = np.zeros(nb)
    M = np.zeros((nbody, nd, nd))
    c = np.empty((nw, 2))
    O = np.empty((nw, 2))
    V = np.zeros((nw, 2))
    w = np.empty(nw)
    J = np.zeros((nw, 3, nd))
    bias = np.zeros((nw, 3))
    for b in range(nbody):
        k = bodies.wheel[b]
        i = bodies.dof0[b]
        # the wheel's drive (its first coordinate, for both body types)
        if pul.kind[k] == KIND_SPEED:
            u[i], alpha_p[i] = profile_value(model.profiles, k, t)  # branch: speed-driven
        elif pul.kind[k] == KIND_TORQUE:
            Q_ext[i] = profile_value(model.profiles, k, t)[0]  # branch: torque-driven
        elif pul.kind[k] == KIND_SPEED_TORQUE:
            Q_ext[i] = speed_torque(model, k, u[i])  # branch: speed-torque
        if bodies.kind[b] == BODY_ARM:
            a = bodies.arm[b]
            arms = model.arms
            phi = qb[i + 1]
            phid = u[i + 1]
            L = arms.L[a]
            cph = math.cos(phi)
            sph = math.sin(phi)
            M[b, 0, 0] = pul.J_P[k]
            M[b, 1, 1] = arms.J[a]
            _arm_centre(arms, a, phi, c[k])
            O[k, 0] = c[k, 0]
            O[k, 1] = c[k, 1]
            V[k, 0] = -L * phid * sph  # branch: arm-kinematics
            V[k, 1] = L * phid * cph
            w[k] = u[i]
            J[k, 0, 1] = -L * sph
            J[k, 1, 1] = L * cph
            J[k, 2, 0] = 1.0
            bias[k, 0] = -L * phid * phid * cph
            bias[k, 1] = -L * phid * phid * sph
        elif bodies.kind[b] == BODY_PULLEY:
            M[b, 0, 0] = pul.J_P[k]
            _pulley_centre(pul.P, pul.ecc, k, qb[i], c[k])
            O[k, 0] = pul.P[k, 0]
            O[k, 1] = pul.P[k, 1]
            w[k] = u[i]
            J[k, 2, 0] = 1.0
    return BodyState(u, alpha_p, Q_ext, M, c, O, V, w, J, bias)


@njit(inline="always", **JIT)
def speed_torque(model, k, omega):
    """The speed-dependent torque of pulley k at angular velocity omega [N m]: ``a + b omega``, or
    the torque-speed table (piecewise linear, constant outside; the profile encoding with omega in
    place of time)."""
    pul = model.pulleys
    if pul.st_table[k]:
        return profile_value(model.profiles, k, omega)[0]
    return pul.st_a[k] + pul.st_b[k] * omega


@njit(inline="always", **JIT)
def bearing_torque(pul, k, omega):
    """Torque of pulley k's bearing damping at angular velocity omega (relative to its mount) [N m]."""
    return -pul.damping[k] * omega


@njit(inline="always", **JIT)
def body_forces(model, qb, bs):
    """The generalised forces on the bodies without the belt: applied forces, weight and bearing
    damping [N m]."""
    bodies = model.bodies
    pul = model.pulleys
    Q = bs.Q_ext.copy()
    for b in range(bodies.kind.shape[0]):
        if bodies.kind[b] == BODY_PULLEY:
            k = bodies.wheel[b]
            i = bodies.dof0[b]
            Q[i] += _weight_torque(pul.ecc, pul.mass, pul.g, k, qb[i])
            if pul.damping[k] != 0.0:
                Q[i] += bearing_torque(pul, k, bs.u[i])  # branch: bearing-damping
        elif bodies.kind[b] == BODY_ARM:
            k = bodies.wheel[b]
            i = bodies.dof0[b]
            a = bodies.arm[b]
            phi = qb[i + 1]
            if pul.damping[k] != 0.0:  # on the rotation of the pulley relative to the arm
                tb = bearing_torque(pul, k, bs.u[i] - bs.u[i + 1])
                Q[i] += tb
                Q[i + 1] -= tb
            Q[i + 1] += arm_torque(model.arms, a, phi, bs.u[i + 1])
            L = model.arms.L[a]
            Q[i + 1] += pul.mass[k] * L * (math.cos(phi) * pul.g[1] - math.sin(phi) * pul.g[0])
    return Q


@njit(inline="always", **JIT)
def minv_times(bodies, bs, b, v, out):
    """``out = M_b^-1 v`` on body b's free coordinates (0 on its prescribed ones): Gaussian
    elimination on the free block (symmetric positive definite, no pivoting), so that one
    coordinate gives ``v / M`` exactly.  ``v``, ``out``: length nd (body-local coordinates)."""
    n = bodies.ndof[b]
    M = bs.M[b]
    fr = bodies.free[b]
    for d in range(out.shape[0]):
        out[d] = 0.0
    if n == 1:
        if fr[0]:
            out[0] = v[0] / M[0, 0]
        return
    A = np.zeros((n, n))
    x = np.zeros(n)
    for d in range(n):
        if fr[d]:
            x[d] = v[d]
            for e in range(n):
                if fr[e]:
                    A[d, e] = M[d, e]
        else:
            A[d, d] = 1.0
    for p in range(n):
        for r in range(p + 1, n):
            f = A[r, p] / A[p, p]
            if f != 0.0:
                for e in range(p, n):
                    A[r, e] -= f * A[p, e]
                x[r] -= f * x[p]
    for p in range(n - 1, -1, -1):
        s = x[p]
        for e in range(p + 1, n):
            s -= A[p, e] * x[e]
        out[p] = s / A[p, p] if fr[p] else 0.0


@njit(inline="always", **JIT)
def inverse_inertia(bodies, bs, b, out):
    """The inverse-inertia block of body b, ``M_b^-1`` on its free coordinates (0 rows and columns
    on prescribed ones), into ``out`` (nd, nd)."""
    nd = out.shape[0]
    if bodies.ndof[b] == 1 and nd == 1:  # one coordinate: 1/M (no work arrays)
        out[0, 0] = 1.0 / bs.M[b, 0, 0] if bodies.free[b, 0] else 0.0
        return
    e_ = np.zeros(nd)
    col = np.zeros(nd)
    for e in range(nd):
        e_[:] = 0.0
        e_[e] = 1.0
        minv_times(bodies, bs, b, e_, col)
        for d in range(nd):
            out[d, e] = col[d]


@njit(inline="always", **JIT)
def free_accelerations(bodies, bs, Q):
    """Accelerations of the body coordinates without the belt: ``M^-1 Q`` on each body's free
    coordinates (Eq. 14 reduced to the body's coordinates), the prescribed acceleration elsewhere."""
    h = bs.alpha_p.copy()
    add_generalised_forces(bodies, bs, h, Q)
    return h


@njit(inline="always", **JIT)
def add_generalised_forces(bodies, bs, h, Q):
    """``h += M^-1 Q`` on every body's free coordinates (prescribed ones keep their acceleration)."""
    for b in range(bodies.kind.shape[0]):
        o = bodies.dof0[b]
        n = bodies.ndof[b]
        if n == 1:  # one coordinate: Q / M (no work array)
            if bodies.free[b, 0]:
                h[o] += Q[o] / bs.M[b, 0, 0]  # branch: free-body-force
            continue
        x = np.empty(n)
        minv_times(bodies, bs, b, Q[o:o + n], x)
        for d in range(n):
            if bodies.free[b, d]:
                h[o + d] += x[d]


def body_kinetic_energy(model, bs) -> float:
    """Kinetic energy of all bodies [J], ``sum_b u_b^T M_b u_b / 2`` with the inertia blocks of the
    :class:`BodyState` ``bs`` (prescribed coordinates included)."""
    bodies = model.bodies
    e = 0.0
    for b in range(bodies.kind.shape[0]):
        o = int(bodies.dof0[b])
        n = int(bodies.ndof[b])
        u = np.asarray(bs.u[o:o + n], dtype=float)
        e += 0.5 * float(u @ np.asarray(bs.M[b, :n, :n]) @ u)
    return e


@njit(**JIT)
def wheel_torques(model, Q):
    """The torque on each wheel about its joint from the generalised forces ``Q`` on the bodies
    [N m] (a pulley: its one coordinate)."""
    bodies = model.bodies
    out = np.zeros(model.pulleys.P.shape[0])
    for b in range(bodies.kind.shape[0]):
        out[bodies.wheel[b]] = Q[bodies.dof0[b]]  # a pulley and an arm's pulley: the first coordinate
    return out


@njit(**JIT)
def bearing_torques(model, bs):
    """The bearing-damping torque on every wheel [N m] (what the bearing passes to the mount)."""
    bodies = model.bodies
    pul = model.pulleys
    out = np.zeros(pul.P.shape[0])
    for b in range(bodies.kind.shape[0]):
        k = bodies.wheel[b]
        i = bodies.dof0[b]
        if bodies.kind[b] == BODY_PULLEY:
            out[k] = bearing_torque(pul, k, bs.u[i])
        elif bodies.kind[b] == BODY_ARM:
            out[k] = bearing_torque(pul, k, bs.u[i] - bs.u[i + 1])
    return out


@njit(**JIT)
def joint_torques(model, qb, bs, Q_belt):
    """The torque each pulley's joint carries: the applied torque where free (a profile or the
    speed-dependent torque; the bearing damping apart); where speed-driven the joint torque that
    realises the prescribed motion, J_P alpha - belt torque - weight torque - bearing torque."""
    bodies = model.bodies
    pul = model.pulleys
    out = np.zeros(pul.P.shape[0])
    for b in range(bodies.kind.shape[0]):
        k = bodies.wheel[b]
        i = bodies.dof0[b]
        if bodies.free[b, 0]:
            out[k] = bs.Q_ext[i]
        elif bodies.kind[b] == BODY_PULLEY:
            out[k] = (pul.J_P[k] * bs.alpha_p[i] - Q_belt[i] - _weight_torque(pul.ecc, pul.mass, pul.g, k, qb[i])
                      - bearing_torque(pul, k, bs.u[i]))
        elif bodies.kind[b] == BODY_ARM:  # a speed-driven pulley on an arm
            out[k] = pul.J_P[k] * bs.alpha_p[i] - Q_belt[i] - bearing_torque(pul, k, bs.u[i] - bs.u[i + 1])
    return out
