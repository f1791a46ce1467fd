"""What a sample records, and the contact part of summary.json.

A sample is the evaluation of the right-hand side's stages at the saved state (t, y), turned into
the recorded quantities (README, *What is written where*).  Why one evaluation per sample: the
recorded contact forces, sets and torques are those of the state at the save time, and among
RK4's stages only the first stage of the next step is evaluated there; it is this same
evaluation (the same state and the same warm-start memory give the same bits; a test holds
them equal), taken on a probe of the run's data (its own copy of the warm-start memory and of
the counters; the caches are shared, they memoise constants and never change a result), so the
run is left as it was.  Handing that stage's results out of the compiled step loop instead would
cost every step a copy of the evaluation's ~30 arrays or a fifth inlined copy of the right-hand
side (minutes of compilation) to save one evaluation in 200 steps (0.1 %).  *When* a sample is
taken is the output specification :class:`~beltdrive.engine.integrate.SaveAt`; *what* it records,
:data:`RECORD_VARIABLES` and :data:`CONTACT_VARIABLES`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .belt import gather_elements, point_vector
from .bodies import arm_states, bearing_torques, body_kinematics, joint_torques, wheel_angles, wheel_torques
from .constants import JIT, KIND_SPEED, STATUS_OK
from .rhs import evaluate
from .system import System

__all__ = ["RECORD_VARIABLES", "ENERGY_VARIABLES", "record_layout", "body_record", "sample", "span_tensions",
           "contact_summary", "point_lengths", "wrap_angles"]

#: recorded variables: name -> (dims, units, long name)
RECORD_VARIABLES = {
    "theta_rad": (("time", "pulley"), "rad", "pulley angle"),
    "omega_rad_s": (("time", "pulley"), "rad s-1", "pulley angular velocity"),
    "drive_torque_Nm": (("time", "pulley"), "N m", "applied or joint torque"),
    "belt_torque_Nm": (("time", "pulley"), "N m", "torque exerted by the belt"),
    "bearing_torque_Nm": (("time", "pulley"), "N m", "torque of the bearing damping on the pulley"),
    "axial_force_N": (("time", "bp"), "N", "true axial force of the belt"),
    "kinetic_energy_J": (("time",), "J", "belt kinetic energy"),
    "strain_energy_J": (("time",), "J", "belt strain energy"),
    "nodes": (("time", "node", "coord"), "m", "nodal coordinates (slopes dimensionless)"),
}
#: recorded variables of a drive with contact
CONTACT_VARIABLES = {
    "contact_pulley": (("time", "cp"), "1", "pulley index of the contact point (-1: none)"),
    "contact_wrap_angle_rad": (("time", "cp"), "rad", "angle on the pulley from the belt's arrival point"),
    "contact_set": (("time", "cp"), "1",
                    "0 open, 1 impact (I_S), 2 continuous sliding (incl. saturated I_H), 3 continuous sticking"),
    "lambda_N_N": (("time", "cp"), "N", "normal contact force"),
    "lambda_T_N": (("time", "cp"), "N", "tangential contact force on the belt (along running direction)"),
    "f_N_N_m": (("time", "cp"), "N m-1", "normal force per unit length"),
    "f_T_N_m": (("time", "cp"), "N m-1", "friction force per unit length"),
    "gT_dot_m_s": (("time", "cp"), "m s-1", "belt velocity relative to the pulley (tangential_reference point)"),
    "gN_m": (("time", "cp"), "m", "normal gap (negative: penetration)"),
    "span_tension_N": (("time", "span"), "N", "axial force at the middle of each free span"),
    "hub_load_N": (("time", "pulley"), "N", "magnitude of the force of the belt on the pulley (hub load)"),
    "hub_load_x_N": (("time", "pulley"), "N", "x component of the force of the belt on the pulley"),
    "hub_load_y_N": (("time", "pulley"), "N", "y component of the force of the belt on the pulley"),
    "slip_ratio": (("time", "pulley"), "1",
                   "1 - |omega| R / (|omega_d| R_d): surface speed behind that of the speed-driven pulley d"),
}


#: recorded variables of a system whose samples carry the energy flows (Moreau-Jean,
#: :mod:`beltdrive.engine.moreau`, module notes *Energy*; sums since the start of the run)
ENERGY_VARIABLES = {
    "drive_work_J": (("time",), "J", "work of the drives since the start (applied and speed-torque loads, joints of "
                                     "speed-driven pulleys)"),
    "body_force_work_J": (("time",), "J", "work of the bodies' other forces since the start (bearing damping, "
                                          "tensioner arm spring, damper and friction, weight)"),
    "belt_force_work_J": (("time",), "J", "work of the belt's smooth forces since the start (minus strain energy change "
                                          "and damping dissipation)"),
    "damping_dissipation_J": (("time",), "J", "energy dissipated by the belt's Kelvin damping since the start"),
    "normal_contact_work_J": (("time",), "J", "work of the normal contact impulses since the start (negative: "
                                              "dissipated by impacts)"),
    "friction_work_J": (("time",), "J", "work of the friction impulses since the start (negative: dissipated)"),
    "numerical_dissipation_J": (("time",), "J", "energy removed by the theta-method since the start, "
                                                "(theta - 1/2) |v+ - v|_M^2 summed over the steps"),
    "body_kinetic_energy_J": (("time",), "J", "kinetic energy of the pulleys and tensioner arms"),
}

#: recorded variables of a drive with tensioner arms
ARM_VARIABLES = {
    "arm_angle_rad": (("time", "tensioner"), "rad", "tensioner arm angle (polar angle of the pulley centre about the pivot)"),
    "arm_rate_rad_s": (("time", "tensioner"), "rad s-1", "tensioner arm angular velocity"),
    "arm_torque_Nm": (("time", "tensioner"), "N m", "torque of the arm's spring, damper and dry friction on the arm"),
    "arm_belt_moment_Nm": (("time", "tensioner"), "N m",
                           "moment of the belt's force on the pulley about the arm's pivot"),
}


def _tensioners(system: System) -> list[str]:
    """The names of the pulleys on tensioner arms (none for the oracle's view)."""
    def names():
        bodies = getattr(system.model, "bodies", None)
        return [] if bodies is None else [system.names[k] for k in np.flatnonzero(bodies.arm >= 0)]

    return _cached(system, "_tensioner_names", names)


def record_layout(system: System) -> dict:
    """Extra coordinates and variables of the results file for ``system``'s contact and arms."""
    out = {"coords": {}, "vars": {}}
    if system.has_contact:
        out["coords"].update({"cp": ("cp", np.arange(system.points.n)), "span": ("span", np.arange(len(system.route)))})
        out["vars"].update(CONTACT_VARIABLES)
    if getattr(system, "records_energy", False):
        out["vars"].update(ENERGY_VARIABLES)
    names = _tensioners(system)
    if names:
        out["coords"]["tensioner"] = ("tensioner", np.array(names, dtype=object))
        out["vars"].update(ARM_VARIABLES)
    return out


def sample(system: System, t: float, y: np.ndarray, bp_xi: np.ndarray, record_nodes: bool = True,
           Q_belt: np.ndarray | None = None, state: tuple | None = None,
           contact_means: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> dict:
    """The recorded quantities at (t, y); ``bp_xi`` the fractions of each element where the axial
    force is recorded.  ``Q_belt``: the belt's generalised force on the body coordinates when the
    integrator has it (Moreau-Jean: the mean of its impulses over the output interval); the state
    is then not evaluated (no contact LCP), and of the contact quantities only the span tensions
    are recorded here (the integrator records its own forces and gaps); ``state``: its
    ``(body, E, E')`` at (t, y) when the caller has them, ``body`` the :func:`body_record` of
    (t, y, Q_belt).  ``contact_means``: ``(lambda_N, lambda_T, F)``, the mean normal and
    tangential forces of every material point (P,) [N] and hub forces (npul, 2) [N] over the
    output interval (:mod:`~beltdrive.engine.rk4_mean`), recorded instead of the evaluation's for
    the points closed at (t, y)."""
    y = np.ascontiguousarray(y, dtype=float)
    model = system.model
    p, pd, qb, ub = system.split(y)
    if state is None:
        body = None
        E = gather_elements(p, model.belt.conn)
        Ed = gather_elements(pd, model.belt.conn)
    else:
        body, E, Ed = state
    if Q_belt is None:
        ev = evaluate(model, system.data.probe(), float(t), y)
        Q_belt = ev.Q_belt
    else:
        ev = None
    if body is None:
        body = body_record(model, float(t), np.ascontiguousarray(qb), np.ascontiguousarray(ub),
                           np.ascontiguousarray(Q_belt, dtype=float))
    bs, theta, joint, belt, bearing = body
    element = system.element
    rec = {
        "theta_rad": theta,
        "omega_rad_s": bs.w.copy(),
        "drive_torque_Nm": joint,
        "belt_torque_Nm": belt,
        "bearing_torque_Nm": bearing,
        "axial_force_N": element.axial_force(E, Ed, bp_xi).ravel(),
        "kinetic_energy_J": system.mesh.kinetic_energy(pd),
        # the mesh's strain energy of p, from its element coordinates E (the same numbers)
        "strain_energy_J": element.strain_energy(E),
    }
    if record_nodes:
        rec["nodes"] = system.mesh.nodes_of_elements(E)  # E: the mesh's element coordinates of p (nodal)
    if _tensioners(system):
        arm = arm_states(model, qb, bs.u)
        bodies = model.bodies
        rec.update({"arm_angle_rad": arm[:, 0], "arm_rate_rad_s": arm[:, 1], "arm_torque_Nm": arm[:, 2],
                    "arm_belt_moment_Nm": np.array([Q_belt[bodies.dof0[b] + 1]
                                                    for b in np.flatnonzero(bodies.arm >= 0)])})
    if system.has_contact:
        if ev is not None:
            rec.update(_contact_record(system, E, Ed, ev, bs.c, system.centres0, contact_means))
        else:
            rec["span_tension_N"] = span_tensions(system, E, Ed, bs.c, system.centres0)
        rec["slip_ratio"] = slip_ratios(system, bs.w)
    return rec


@njit(**JIT)
def body_record(model, t, qb, ub, Q_belt):
    """The bodies' part of a sample in one compiled call: their kinematics at (t, qb, ub)
    (:func:`~beltdrive.engine.bodies.body_kinematics`), the wheel angles [rad], the joint torques,
    the belt's torques from its generalised force ``Q_belt`` and the bearing torques [N m].  One
    call instead of five, because each call from Python unboxes the whole model (~20 us)."""
    bs = body_kinematics(model, t, qb, ub)
    return (bs, wheel_angles(model, qb), joint_torques(model, qb, bs, Q_belt), wheel_torques(model, Q_belt),
            bearing_torques(model, bs))


def _contact_record(system: System, E, Ed, ev, c_now, c_0, means=None) -> dict:
    """The contact quantities of the evaluation ``ev``; ``c_now``, ``c_0`` the wheel centres now
    and in the initial state (np, 2) [m]; ``means``: the forces to record instead of the
    evaluation's (:func:`sample`'s ``contact_means``)."""
    kin = ev.kin
    f = ev.forces
    pts = system.points
    P = pts.n
    idx = kin.idx
    pulley = np.full(P, -1)
    pulley[idx] = kin.pulley
    cset = np.zeros(P, dtype=int)
    lN = np.zeros(P)
    lT = np.zeros(P)
    if ev.status == STATUS_OK:
        cset[idx] = f.sets
        if means is None:
            lN[idx] = f.lamN
            lT[idx] = f.lamT
        else:
            lN[idx] = means[0][idx]
            lT[idx] = means[1][idx]
    else:  # the LCP of this state could not be solved: no forces
        lN[idx] = np.nan
        lT[idx] = np.nan
    gT = np.full(P, np.nan)
    gT[idx] = kin.gT_dot
    length = point_lengths(system, E, kin.active)
    with np.errstate(invalid="ignore", divide="ignore"):
        fN = np.where(pulley >= 0, lN / length, 0.0)
        fT = np.where(pulley >= 0, lT / length, 0.0)
    ang = np.full(P, np.nan)
    ang[idx] = wrap_angles(system, kin)
    return {
        "contact_pulley": pulley,
        "contact_wrap_angle_rad": ang,
        "contact_set": cset,
        "lambda_N_N": lN,
        "lambda_T_N": lT,
        "f_N_N_m": fN,
        "f_T_N_m": fT,
        "gT_dot_m_s": gT,
        "gN_m": kin.g_all.copy(),
        "span_tension_N": span_tensions(system, E, Ed, c_now, c_0),
        **(hub_loads(system, kin, lN, lT) if means is None else hub_record(means[2])),
    }


def point_lengths(system: System, E, active) -> np.ndarray:
    """Length of belt each active point stands for [m] (NaN for the others): half the material
    distance to its active neighbours, times the local stretch."""
    pts = system.points
    return _point_lengths(pts.X, np.ascontiguousarray(active, dtype=np.bool_), float(system.mesh.natural_length),
                          pts.dS4, pts.elem, np.ascontiguousarray(E, dtype=float))


@njit(**JIT)
def _point_lengths(X, active, L_tot, dS4, elem, E):
    """:func:`point_lengths` of the points at material coordinates ``X`` [m] on a loop of natural
    length ``L_tot`` [m], with shape-function x-derivatives ``dS4`` (P, 4) on elements ``elem``
    of the element coordinates ``E`` (compiled: a sample calls it on small arrays)."""
    P = X.shape[0]
    act = np.nonzero(active)[0]
    n = act.shape[0]
    length = np.full(P, np.nan)
    if n == 1:
        length[act[0]] = L_tot
    elif n > 1:
        Xa = X[act]
        order = np.argsort(Xa)
        Xs = Xa[order]
        loop = Xs[0] - Xs[n - 1] + L_tot  # from the last active point to the first, around the loop
        for k in range(n):
            nxt = Xs[k + 1] - Xs[k] if k < n - 1 else loop
            prv = Xs[k] - Xs[k - 1] if k > 0 else loop
            length[act[order[k]]] = 0.5 * (nxt + prv)
    for q in range(P):  # deformed length: times the local stretch
        rx, ry = point_vector(dS4, q, E, elem[q])
        length[q] *= np.sqrt(rx * rx + ry * ry)
    return length


def hub_loads(system: System, kin, lN, lT) -> dict:
    """The force of the belt on every pulley [N]: minus the sum of the contact forces
    ``lambda_N m + lambda_T t`` its points exert on the belt (NaN where the LCP failed)."""
    return hub_record(_hub_forces(kin.m, kin.t, kin.pulley, np.ascontiguousarray(lN[kin.idx], dtype=float),
                                  np.ascontiguousarray(lT[kin.idx], dtype=float), len(system.names)))


def hub_record(F) -> dict:
    """The recorded hub loads of the forces ``F`` (npul, 2) [N] of :func:`_hub_forces`."""
    return {"hub_load_N": np.hypot(F[:, 0], F[:, 1]), "hub_load_x_N": F[:, 0], "hub_load_y_N": F[:, 1]}


@njit(**JIT)
def _hub_forces(m, t, pulley, lN, lT, npul):
    """Per pulley minus the sum of ``lN m + lT t`` over its points (npul, 2) [N]."""
    F = np.zeros((npul, 2))
    for i in range(m.shape[0]):
        k = pulley[i]
        F[k, 0] -= m[i, 0] * lN[i] + t[i, 0] * lT[i]
        F[k, 1] -= m[i, 1] * lN[i] + t[i, 1] * lT[i]
    return F


def slip_ratios(system: System, omega) -> np.ndarray:
    """``1 - |omega_k| R_k / (|omega_d| R_d)`` of every pulley against the speed-driven pulley d
    (R the centreline radius): the fraction by which its surface speed lags the driver's (0 for the
    driver, creep > 0 on driven pulleys); NaN without exactly one speed-driven pulley or at rest."""
    pul = system.model.pulleys
    drv = np.flatnonzero(pul.kind == KIND_SPEED)
    out = np.full(len(system.names), np.nan)
    if len(drv) == 1:
        vd = abs(omega[drv[0]]) * pul.radius[drv[0]]
        if vd > 0:
            out[:] = 1.0 - np.abs(omega) * pul.radius / vd
    return out


def _cached(system, key: str, make):
    """``make()``, computed once per system object and kept in its ``__dict__`` (what the samples
    derive from the drive's path: constant for a system; also for the oracle's systems)."""
    d = system.__dict__
    if key not in d:
        d[key] = make()
    return d[key]


def _wrap_reference(system: System) -> tuple[np.ndarray, np.ndarray]:
    """Per pulley the angle of the belt's arrival point of the initial wrap and the wrap angle
    [rad] (0 and 2 pi where the belt does not wrap it)."""
    npul = len(system.names)
    start = np.zeros(npul)
    wrap = np.full(npul, 2 * np.pi)
    for a in system.path.arcs:
        if a.pulley >= 0:
            start[system.route[a.pulley]] = a.angle_start
            wrap[system.route[a.pulley]] = a.wrap
    return start, wrap


def wrap_angles(system: System, kin) -> np.ndarray:
    """Angle of each contact point on its pulley, measured from the belt's arrival point of the
    initial wrap, in the running direction (counterclockwise).  Points before the arrival point
    (or after the exit by more than half the free angle) get negative angles."""
    start, wrap = _cached(system, "_wrap_reference", lambda: _wrap_reference(system))
    side = np.ascontiguousarray(system.model.pulleys.side, dtype=float)  # back wraps run clockwise
    return _wrap_angles(kin.m, kin.pulley, side, start, wrap)


@njit(**JIT)
def _wrap_angles(m, pulley, side, start, wrap):
    """:func:`wrap_angles` of the points with normals ``m`` (n, 2) on pulleys ``pulley``, the
    pulleys' running sense ``side``, arrival angles ``start`` and wrap angles ``wrap`` [rad]."""
    out = np.empty(m.shape[0])
    for i in range(m.shape[0]):
        k = pulley[i]
        ang = (side[k] * (np.arctan2(m[i, 1], m[i, 0]) - start[k])) % (2 * np.pi)
        out[i] = ang - 2 * np.pi if ang > 0.5 * (wrap[k] + 2 * np.pi) else ang
    return out


def span_tensions(system: System, E, Ed, c_now, c_0) -> np.ndarray:
    """Axial force at the belt point nearest the middle of each free span [N]: the midpoint of
    the span's initial tangent line, shifted with the wheel centres (``c_now`` against the initial
    ``c_0``, (np, 2); eccentric pulleys move it)."""
    if not system.path.spans:
        return np.zeros(0)
    pts = system.points
    a, b, mid0 = _cached(system, "_span_reference", lambda: _span_reference(system))
    mid = mid0 + 0.5 * ((c_now[a] - c_0[a]) + (c_now[b] - c_0[b]))
    near = _nearest_points(pts.S4, pts.elem, np.ascontiguousarray(E, dtype=float), mid)
    j = pts.elem[near]
    return system.element.axial_force_with(E[j], Ed[j], pts.dS4[near][:, None, :])[:, 0]


@njit(**JIT)
def _nearest_points(S4, elem, E, mid):
    """For each position of ``mid`` (ns, 2) [m] the index of the point (shape functions ``S4``
    (P, 4) on elements ``elem`` of the element coordinates ``E``) nearest to it (the first of
    equals)."""
    ns = mid.shape[0]
    near = np.zeros(ns, dtype=np.int64)
    best = np.full(ns, np.inf)
    for q in range(S4.shape[0]):
        rx, ry = point_vector(S4, q, E, elem[q])
        for s_i in range(ns):
            dx = rx - mid[s_i, 0]
            dy = ry - mid[s_i, 1]
            d = dx * dx + dy * dy
            if d < best[s_i]:
                best[s_i] = d
                near[s_i] = q
    return near


def _span_reference(system: System) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per free span the pulleys it runs from and to and the midpoint of its initial tangent line
    (ns, 2) [m]."""
    route = system.route
    spans = system.path.spans
    a = np.array([route[s.from_pulley] for s in spans], dtype=np.int64)
    b = np.array([route[s.to_pulley] for s in spans], dtype=np.int64)
    mid0 = np.array([0.5 * (s.start + s.end) for s in spans], dtype=float).reshape(len(spans), 2)
    return a, b, mid0


def pulley_means(system: System, rec, window) -> dict:
    """Per pulley, the window means of summary.json's ``pulleys.NAME``: ``belt_torque_mean_Nm``,
    ``bearing_torque_mean_Nm``, ``hub_load_mean_N`` (of the magnitude), ``hub_load_vector_mean_N``
    ([x, y]) and ``slip_ratio_mean`` (None where not recorded)."""
    keys = {"belt_torque_mean_Nm": "belt_torque_Nm", "bearing_torque_mean_Nm": "bearing_torque_Nm",
            "hub_load_mean_N": "hub_load_N", "slip_ratio_mean": "slip_ratio"}
    means = {k: rec.window_mean(v, window) for k, v in keys.items()}
    hx = rec.window_mean("hub_load_x_N", window)
    hy = rec.window_mean("hub_load_y_N", window)
    out = {}
    for i, name in enumerate(system.names):
        d = {}
        for k, m in means.items():
            d[k] = float(m[i]) if m is not None and np.isfinite(m[i]) else None
        d["hub_load_vector_mean_N"] = [float(hx[i]), float(hy[i])] if hx is not None else None
        out[name] = d
    return out


def contact_summary(system: System, rec, window) -> dict:
    """Keys added to summary.json: spans, contact counters, speed loss of two-pulley drives, and
    per pulley (``pulleys``: merged into summary.json's ``pulleys.NAME``) the means of
    :func:`pulley_means`."""
    names = system.names
    route = system.route
    span_mean = rec.window_mean("span_tension_N", window)
    spans = []
    for i, span in enumerate(system.path.spans):
        spans.append({"from": names[route[span.from_pulley]], "to": names[route[span.to_pulley]],
                      "tension_mean_N": float(span_mean[i]) if span_mean is not None else None})
    out = {"spans": spans, "contact": system.contact_counters(), "pulleys": pulley_means(system, rec, window)}
    arm_names = _tensioners(system)
    if arm_names:
        keys = {"arm_angle_mean_rad": "arm_angle_rad", "arm_torque_mean_Nm": "arm_torque_Nm",
                "arm_belt_moment_mean_Nm": "arm_belt_moment_Nm"}
        means = {k: rec.window_mean(v, window) for k, v in keys.items()}
        out["tensioners"] = {name: {k: (float(m[i]) if m is not None else None) for k, m in means.items()}
                             for i, name in enumerate(arm_names)}
    pul = system.model.pulleys
    if len(names) == 2:
        drv = [k for k in range(2) if pul.kind[k] == KIND_SPEED]
        if len(drv) == 1:
            a = drv[0]
            b = 1 - a
            om = rec.window_mean("omega_rad_s", window)
            if om is not None:
                out["speed_loss_rad_s"] = float(om[a] * pul.radius[a] / pul.radius[b] - om[b])
    return out
