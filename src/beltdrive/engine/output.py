"""What a sample records, and the contact part of summary.json.

A sample evaluates the right-hand side at (t, y) on a probe of the run's data (its own copy of
the warm-start memory and counters: it leaves the run as it was) and turns the evaluation into the recorded quantities (README, *What is
written where*).
"""

from __future__ import annotations

import numpy as np

from .belt import gather_elements
from .bodies import joint_torques, pulley_centres
from .constants import KIND_SPEED, STATUS_OK
from .rhs import evaluate
from .system import System

__all__ = ["RECORD_VARIABLES", "record_layout", "sample", "span_tensions", "contact_summary", "point_lengths",
           "wrap_angles"]

#: recorded variables: name -> (dims, units, long name)
RECORD_VARIABLES = {
    "theta_rad": (("time", "pulley"), "rad", "pulley angle"),
    "omega_rad_s": (("time", "pulley"), "rad s-1", "pulley angular velocity"),
    "drive_torque_Nm": (("time", "pulley"), "N m", "applied or joint torque"),
    "belt_torque_Nm": (("time", "pulley"), "N m", "torque exerted by the belt"),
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
}


def record_layout(system: System) -> dict:
    """Extra coordinates and variables of the results file for ``system``'s contact."""
    if not system.has_contact:
        return {}
    return {"coords": {"cp": ("cp", np.arange(system.points.n)), "span": ("span", np.arange(len(system.route)))},
            "vars": dict(CONTACT_VARIABLES)}


def sample(system: System, t: float, y: np.ndarray, bp_xi: np.ndarray, record_nodes: bool = True) -> dict:
    """The recorded quantities at (t, y); ``bp_xi`` the fractions of each element where the axial
    force is recorded."""
    y = np.ascontiguousarray(y, dtype=float)
    ev = evaluate(system.model, system.data.probe(), float(t), y)
    p, pd, theta, _ = system.split(y)
    conn = system.model.belt.conn
    E = gather_elements(p, conn)
    Ed = gather_elements(pd, conn)
    pul = system.model.pulleys
    rec = {
        "theta_rad": theta.copy(),
        "omega_rad_s": ev.omega.copy(),
        "drive_torque_Nm": joint_torques(pul, theta, ev.alpha_p, ev.torque_ext, ev.belt_torque),
        "belt_torque_Nm": ev.belt_torque.copy(),
        "axial_force_N": system.element.axial_force(E, Ed, bp_xi).ravel(),
        "kinetic_energy_J": system.mesh.kinetic_energy(pd),
        "strain_energy_J": system.mesh.strain_energy(p),
    }
    if record_nodes:
        rec["nodes"] = system.mesh.nodes(p)
    if system.has_contact:
        rec.update(_contact_record(system, E, Ed, theta, ev))
    return rec


def _contact_record(system: System, E, Ed, theta, ev) -> dict:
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
        lN[idx] = f.lamN
        lT[idx] = f.lamT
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
        "span_tension_N": span_tensions(system, E, Ed, theta),
    }


def point_lengths(system: System, E, active) -> np.ndarray:
    """Length of belt each active point stands for [m] (NaN for the others): half the material
    distance to its active neighbours, times the local stretch."""
    pts = system.points
    L_tot = system.mesh.natural_length
    act = np.flatnonzero(active)
    Xa = pts.X[act]
    order = np.argsort(Xa)
    Xs = Xa[order]
    trib = np.empty_like(Xs)
    if len(Xs) > 1:
        nxt = np.roll(Xs, -1) - Xs
        nxt[-1] += L_tot
        trib[:] = 0.5 * (nxt + np.roll(nxt, 1))
    else:
        trib[:] = L_tot
    length = np.full(pts.n, np.nan)
    length[act[order]] = trib
    ds = np.einsum("pa,pak->pk", pts.dS4, E[pts.elem].reshape(-1, 4, 2))
    return length * np.linalg.norm(ds, axis=1)  # deformed length: times the local stretch


def wrap_angles(system: System, kin) -> np.ndarray:
    """Angle of each contact point on its pulley, measured from the belt's arrival point of the
    initial wrap, in the running direction (counterclockwise).  Points before the arrival point
    (or after the exit by more than half the free angle) get negative angles."""
    npul = len(system.names)
    start = np.zeros(npul)
    wrap = np.full(npul, 2 * np.pi)
    for a in system.path.arcs:
        if a.pulley >= 0:
            start[system.route[a.pulley]] = a.angle_start
            wrap[system.route[a.pulley]] = a.wrap
    phi = np.arctan2(kin.m[:, 1], kin.m[:, 0])
    ang = (phi - start[kin.pulley]) % (2 * np.pi)
    w = wrap[kin.pulley]
    return np.where(ang > 0.5 * (w + 2 * np.pi), ang - 2 * np.pi, ang)


def span_tensions(system: System, E, Ed, theta) -> np.ndarray:
    """Axial force at the belt point nearest the middle of each free span [N]: the midpoint of
    the span's initial tangent line, shifted with the centres (eccentric pulleys move it)."""
    pts = system.points
    pul = system.model.pulleys
    route = system.route
    c_now = pulley_centres(np.ascontiguousarray(theta, dtype=float), pul.P, pul.ecc)
    c_0 = pulley_centres(system.theta0, pul.P, pul.ecc)
    r = np.einsum("pa,pak->pk", pts.S4, E[pts.elem].reshape(-1, 4, 2))
    out = np.zeros(len(system.path.spans))
    for s_i, span in enumerate(system.path.spans):
        a, b = route[span.from_pulley], route[span.to_pulley]
        mid = 0.5 * (span.start + span.end) + 0.5 * ((c_now[a] - c_0[a]) + (c_now[b] - c_0[b]))
        p = int(np.argmin(np.sum((r - mid) ** 2, axis=1)))
        j = pts.elem[p]
        out[s_i] = system.element.axial_force(E[j:j + 1], Ed[j:j + 1], np.array([pts.xi[p]]))[0, 0]
    return out


def contact_summary(system: System, rec, window) -> dict:
    """Keys added to summary.json: spans, contact counters, speed loss of two-pulley drives."""
    names = system.names
    route = system.route
    span_mean = rec.window_mean("span_tension_N", window)
    spans = []
    for i, span in enumerate(system.path.spans):
        spans.append({"from": names[route[span.from_pulley]], "to": names[route[span.to_pulley]],
                      "tension_mean_N": float(span_mean[i]) if span_mean is not None else None})
    out = {"spans": spans, "contact": system.contact_counters()}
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
