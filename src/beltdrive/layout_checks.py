"""Checks of a simulated steady state of any layout against creep theory (issue 12, *Tests must show*).

From the window means of a run's ``summary.json`` (span tensions, pulley speeds and torques, hub
loads, tensioner arm angles) and the drive, :func:`steady_checks` evaluates:

* **torque balance** of every pulley on the route: the external torque (applied or joint torque
  plus bearing damping, ``torque_mean_Nm + bearing_torque_mean_Nm``) against
  ``sigma R (T_arriving - T_leaving)`` from the run's own span tensions (``R`` the centreline
  radius ``radius_m + thickness_m / 2``, ``sigma`` +1 inner, -1 back wrap; the steady form of the
  belt's torque on a pulley, :mod:`beltdrive.layout_steady`).  The error is relative to the
  pulley's torque; on a pulley whose torque is below ``SMALL_TORQUE_FRACTION`` of the largest
  (free idlers and a tensioner's pulley, loaded by bearing damping only) relative to the largest,
  since a relative error of a near-zero torque measures noise.  A speed-driven pulley's torque is
  its joint torque, which comes from its contact forces: where points enter its wrap with an
  impact, its samples carry rare large spikes and a window mean of a hundred samples scatters by
  several per cent (tests/test_tensioner_sim.py);
* **creep kinematics** of every pulley but the driver (required for the *driven* pulleys, those
  with a load torque, as the issue says; reported for idlers and tensioner pulleys): on the stick arc the belt runs with the
  pulley, ``|omega_i| R_i = lam(T_w,i) Phi`` with ``Phi = |omega_d| R_d / lam(T_w,d)``, ``lam``
  the stretch of the belt force where the belt arrives on the pulley, from the arriving span's
  tension (the run's own): ``T_w = T_in - S_in + N`` with ``N`` the belt's constitutive force where
  it touches the pulley (:func:`beltdrive.layout_steady.wrap_force`, with the tail angle of
  :func:`beltdrive.layout_steady.junctions` at the run's span tensions and arm angles: about
  ``T_in - 3 EI / (2 R^2)`` on a wrap; ``T_in`` without bending stiffness).  The speed
  loss ``|omega_d| R_d / R_i - |omega_i|`` of the run against that of the kinematics, relative to
  the latter.  Where the window has the mean normal gap ``g`` of the sticking contact points of
  each pulley (``stick_gap_mean_m``, from :func:`window_summary`), the kinematics take the radius
  where the run's belt runs on the stick arc, ``R + g`` (penalty contact: ``g < 0``; a sticking
  point moves with the pulley at ``omega (R + g)``), on the driver and on the pulley:
  ``|omega_i| (R_i + g_i) = lam(T_w,i) Phi``.  On small pulleys that is not negligible against
  the creep: on ``examples/fead_serpentine.toml`` ``g / R`` is -3.7e-4 on the alternator at 120 elements
  (-2.7e-4 at 160), whose creep is 1.5e-3.  Both are reported (``speed_loss_creep_rigid_rad_s``: with
  ``R``); the error is that of the run's own radius where the gaps are known;
* **tensioner balance**: the spring torque at the mean arm angle, ``preload - k (phi - phi_n)``,
  against the moment about the pivot ``-((C - P) x F)_z`` of the mean hub load ``F`` (the
  contact forces' sum, ``hub_load_vector_mean_N``), plus the bearing damping the pulley passes on
  to the arm; with dry friction the error is the part of the imbalance beyond the friction torque
  (the arm may rest anywhere the friction holds it).  Beside it, the moment of the hub load of
  the run's span tensions, ``F = S_out t_out - S_in t_in`` (``S = T - rho A v^2``), with the
  span directions ``t`` of the bending model at those tensions (reported, not required).  Where the window
  means come from ``summary.json`` the hub load is the mean of samples of RK4's first stage,
  which on a short wrap where points enter with an impact is off by a few per cent from the force
  the steps apply; :func:`window_summary` averages the four stages;
* **spans against** :func:`beltdrive.layout_steady.layout_steady_state` (``beltdrive
  analytic``), and, for a tensioner with dry friction (which holds the arm anywhere in a band, so
  the run's arm angle depends on its history), also reported against the steady state with the
  arm held at the run's mean angle (:func:`held_arm_drive`; its tensions then follow from the
  length closure alone, the most sensitive to the belt's length).

:func:`format_checks` prints them as a table.
"""

from __future__ import annotations

import math

import numpy as np

from .analytic import stretch_from_tension

__all__ = ["LIMITS", "SMALL_TORQUE_FRACTION", "STEADY_SPEED_FLOOR", "window_steady", "steady_checks", "format_checks",
           "held_arm_drive", "arm_centre", "window_summary", "staged_sample"]

#: the issue's tolerances: torque 1 %, speed loss 3 %, arm balance 1 %, spans 1 %
LIMITS = {"torque": 0.01, "speed_loss": 0.03, "arm_balance": 0.01, "span": 0.01}
#: a pulley whose torque is below this fraction of the largest has its torque error taken relative
#: to the largest
SMALL_TORQUE_FRACTION = 0.05
#: the least drift of a pulley's speed over the window, relative to the speed, that counts as
#: unsteady where the speed loss is about zero (an unloaded idler, a drive without load)
STEADY_SPEED_FLOOR = 1e-4


def window_steady(drift_rad_s: float | None, speed_loss_rad_s: float, omega_rad_s: float) -> bool | None:
    """Whether a pulley's speed is steady enough over the averaging window for the speed-loss
    check: the drift of its speed loss ``drift_rad_s`` (from ``omega_window_drift_rad_s`` of
    ``summary.json``, the mean speed over the window's second half minus that over its first
    half, of the pulley and of the driver) must not exceed the check's own tolerance,
    :data:`LIMITS` ``["speed_loss"]`` times the speed loss it is checked against (nor
    :data:`STEADY_SPEED_FLOOR` times the speed, where the loss is about zero).  A larger
    drift (a transient still decaying, a slow oscillation the window does not hold whole
    periods of) moves the window's mean by more than the check allows.  None where the summary
    has no drift (a run written before it was recorded)."""
    if drift_rad_s is None:
        return None
    tol = max(LIMITS["speed_loss"] * abs(speed_loss_rad_s), STEADY_SPEED_FLOOR * abs(omega_rad_s))
    return bool(abs(drift_rad_s) <= tol)


def arm_centre(pulley, phi: float) -> np.ndarray:
    """Centre [m] of a tensioner's pulley at arm angle ``phi``: pivot + L (cos phi, sin phi)."""
    t = pulley.tensioner
    L = math.hypot(pulley.center_m[0] - t.pivot_m[0], pulley.center_m[1] - t.pivot_m[1])
    return np.array([t.pivot_m[0] + L * math.cos(phi), t.pivot_m[1] + L * math.sin(phi)])


def held_arm_drive(drive, arm_angles: dict[str, float]):
    """``drive`` with each tensioner pulley fixed at its centre for ``arm_angles[name]`` (no arm)
    and the belt's natural length that of the drive (from its rest state), for the analytic steady
    state of the layout with the arm held where a run left it."""
    from .layout_steady import rest_state
    from .model import parse_drive

    L_nat = rest_state(drive).natural_length_m
    d = drive.model_dump(mode="json", exclude_none=True)
    d["belt"].pop("initial_tension_N", None)
    d["belt"]["natural_length_m"] = L_nat
    by_name = {p.name: p for p in drive.pulleys}
    for p in d["pulleys"]:
        if p["name"] in arm_angles:
            p["center_m"] = [float(x) for x in arm_centre(by_name[p["name"]], arm_angles[p["name"]])]
            p.pop("tensioner", None)
    return parse_drive(d, name=drive.name)


def _rel(a: float, b: float, scale: float | None = None) -> float:
    s = abs(b) if scale is None else scale
    return abs(a - b) / s if s > 0 else math.inf


def steady_checks(drive, summary: dict, analytic=None, held=None) -> dict:
    """The checks of the module notes for the window means of ``summary`` (``summary.json``).

    ``analytic``: the :class:`~beltdrive.layout_steady.LayoutState` of ``drive`` (computed if
    None); ``held``: that of :func:`held_arm_drive` at the run's arm angles (computed if None and
    a tensioner has dry friction).  Returns a dict of rows per check and ``passed`` (every
    required check within :data:`LIMITS`); ``max_error`` per check.
    """
    from .layout_steady import _Slack, hub_loads, junctions, layout_path, layout_steady_state, wrap_force

    if analytic is None:
        analytic = layout_steady_state(drive)
    b = drive.belt
    EA = b.youngs_modulus_Pa * b.area_m2
    route = drive.route
    n = len(route)
    names = [p.name for p in route]
    pul = summary["pulleys"]
    span_T = {(s["from"], s["to"]): s["tension_mean_N"] for s in summary["spans"]}
    T_out = np.array([span_T[(names[i], names[(i + 1) % n])] for i in range(n)])
    T_in = np.roll(T_out, 1)
    R = np.array([drive.centreline_radius_m(p) for p in route])
    sg = np.array([float(p.side) for p in route])
    d = next(i for i, p in enumerate(route) if p.drive.kind == "speed")
    # S = T - rho A Phi^2 lam of the run's spans (Phi from the driver's speed and arriving span)
    lam_T = lambda T: np.asarray(stretch_from_tension(np.maximum(T, 0.0), EA), dtype=float)
    v_d0 = abs(pul[names[d]]["omega_mean_rad_s"]) * R[d]
    S_out = T_out - b.density_kg_m3 * b.area_m2 * (v_d0 / lam_T(T_in[d])) ** 2 * lam_T(T_out)
    # the bending model's span directions and tail angles at the run's tensions and arm angles
    arm_angles = {nm: tv["arm_angle_mean_rad"] for nm, tv in (summary.get("tensioners") or {}).items()}
    path = layout_path(drive, arm_angles)
    EI = b.youngs_modulus_Pa * b.inertia_m4
    try:
        geo = junctions(path, EI, S_out)
    except _Slack:  # the run's tensions do not let the belt wrap in the model: straight spans
        geo = junctions(path, 0.0, S_out)
    lam_in = lam_T(T_in - np.roll(S_out, 1) + wrap_force(np.roll(S_out, 1), geo.theta_in_rad, lam_T(T_in)))

    # torque balance
    pred = sg * R * (T_in - T_out)
    tau = np.array([pul[nm]["torque_mean_Nm"] + (pul[nm].get("bearing_torque_mean_Nm") or 0.0) for nm in names])
    big = float(np.max(np.abs(pred)))
    torques = []
    for i, nm in enumerate(names):
        small = abs(pred[i]) < SMALL_TORQUE_FRACTION * big
        torques.append({"pulley": nm, "torque_Nm": float(tau[i]), "tension_torque_Nm": float(pred[i]),
                        "relative_to": "largest torque" if small else "own torque",
                        "error": _rel(tau[i], pred[i], big if small else None)})

    # creep kinematics
    om = np.array([pul[nm]["omega_mean_rad_s"] for nm in names])
    v_d = abs(om[d]) * R[d]
    gaps = [pul[nm].get("stick_gap_mean_m") for nm in names]
    with_gap = all(g is not None and math.isfinite(g) for g in gaps)
    g = np.array(gaps, dtype=float) if with_gap else np.zeros(n)
    speeds = []
    for i, nm in enumerate(names):
        if i == d:
            continue
        loss_sim = v_d / R[i] - abs(om[i])
        loss_rigid = v_d / R[i] * (1.0 - lam_in[i] / lam_in[d])
        loss_kin = v_d / R[i] - abs(om[d]) * (R[d] + g[d]) / (R[i] + g[i]) * lam_in[i] / lam_in[d]
        # the drift of the loss between the window's halves (of the loss, from the pulley's and the driver's)
        dd, di = pul[names[d]].get("omega_window_drift_rad_s"), pul[nm].get("omega_window_drift_rad_s")
        drift = (float(np.sign(om[d]) * dd * R[d] / R[i] - np.sign(om[i]) * di)
                 if dd is not None and di is not None else None)
        speeds.append({"pulley": nm, "omega_rad_s": float(om[i]), "speed_loss_rad_s": float(loss_sim),
                       "speed_loss_creep_rad_s": float(loss_kin), "speed_loss_creep_rigid_rad_s": float(loss_rigid),
                       "stick_gap_mean_m": float(g[i]) if with_gap else None,
                       "error": _rel(loss_sim, loss_kin), "error_rigid": _rel(loss_sim, loss_rigid),
                       "speed_loss_window_drift_rad_s": drift, "window_steady": window_steady(drift, loss_kin, om[i]),
                       "required": route[i].drive.kind in ("torque", "speed_torque")})

    # tensioner arms
    arms = []
    friction = False
    for nm, tv in (summary.get("tensioners") or {}).items():
        p = next(q for q in drive.pulleys if q.name == nm)
        t = p.tensioner
        phi = tv["arm_angle_mean_rad"]
        spring = t.preload_Nm - t.spring_stiffness_N_m_rad * (phi - p.arm_angle_nominal_rad)
        r = arm_centre(p, phi) - np.array(t.pivot_m, dtype=float)
        # the hub load of the run's span tensions at the arm's mean position
        k = route.index(p)
        F = hub_loads(None, S_out, geo.directions)[k]
        hub_moment = float(r[0] * F[1] - r[1] * F[0])
        Fs = pul[nm].get("hub_load_vector_mean_N")
        sampled = float(r[0] * Fs[1] - r[1] * Fs[0]) if Fs is not None else None
        # the balance with the contact forces' hub load (the force of the belt on the pulley); the
        # spans' hub load is reported beside it
        moment = sampled if sampled is not None else hub_moment
        # the pulley's bearing damping torque acts on the pulley; its reaction on the arm
        bearing = -(pul[nm].get("bearing_torque_mean_Nm") or 0.0)
        ta = analytic.tensioners.get(nm)
        friction = friction or t.friction_torque_Nm > 0
        arms.append({"pulley": nm, "arm_angle_rad": phi, "arm_angle_analytic_rad": ta.arm_angle_rad if ta else None,
                     "friction_band_rad": (list(ta.friction_band_rad) if ta and ta.friction_band_rad else None),
                     "spring_torque_Nm": float(spring), "hub_moment_Nm": hub_moment,
                     "hub_moment_sampled_Nm": sampled,
                     "bearing_reaction_Nm": float(bearing), "friction_torque_Nm": t.friction_torque_Nm,
                     "imbalance_Nm": float(spring + moment + bearing),
                     # dry friction holds any imbalance up to its torque: the error is what exceeds it
                     "error": max(0.0, abs(spring + moment + bearing) - t.friction_torque_Nm) / abs(spring)})

    # spans against the analytic steady state
    def span_rows(ls):
        rows = []
        for i, sp in enumerate(ls.spans):
            rows.append({"from": sp.from_pulley, "to": sp.to_pulley, "tension_N": float(T_out[i]),
                         "analytic_N": sp.tension_N, "error": _rel(T_out[i], sp.tension_N)})
        return rows

    out = {"drive": drive.name, "window_s": summary.get("window_s"), "limits": dict(LIMITS),
           "torques": torques, "speeds": speeds, "tensioners": arms, "spans": span_rows(analytic)}
    if friction:
        if held is None:
            held = layout_steady_state(held_arm_drive(drive, arm_angles))
        out["spans_held_arm"] = span_rows(held)
    mx = lambda rows: max((r["error"] for r in rows), default=0.0)
    out["max_error"] = {"torque": mx(torques), "speed_loss": mx([r for r in speeds if r["required"]]),
                        "speed_loss_all": mx(speeds), "arm_balance": mx(arms),
                        "span": mx(out["spans"])}
    if friction:
        out["max_error"]["span_held_arm"] = mx(out["spans_held_arm"])
    # the spans against the frictionless analytic state (the held-arm comparison, for a tensioner
    # with dry friction, is reported only: the length closure it then rests on is the most
    # sensitive to the belt's length)
    out["passed"] = bool(all(out["max_error"][k] <= LIMITS[k] for k in ("torque", "speed_loss", "arm_balance", "span")))
    # the pulleys whose speed drifts over the window by more than the speed-loss check's tolerance:
    # there the check (passed or not) says more of the window than of the steady state
    out["unsteady"] = [r["pulley"] for r in speeds if r["window_steady"] is False]
    return out


def format_checks(c: dict) -> str:
    """A fixed-width table of :func:`steady_checks` (measured against required)."""
    lim = c["limits"]
    pc = lambda x: f"{100 * x:8.3f} %"
    L = [f"steady-state checks: {c['drive']}  (window {c['window_s']})",
         f"  {'pulley':<12s}{'torque [N m]':>14s}{'R dT [N m]':>14s}{'error':>11s}   (limit {100 * lim['torque']:g} %)"]
    for r in c["torques"]:
        L.append(f"  {r['pulley'][:12]:<12s}{r['torque_Nm']:>14.5g}{r['tension_torque_Nm']:>14.5g}{pc(r['error']):>11s}"
                 + ("   of the largest" if r["relative_to"] == "largest torque" else ""))
    L.append(f"  {'pulley':<12s}{'omega':>12s}{'loss run':>12s}{'loss creep':>12s}{'error':>11s}   (limit "
             f"{100 * lim['speed_loss']:g} %)")
    for r in c["speeds"]:
        drift = r.get("speed_loss_window_drift_rad_s")
        unsteady = (f"   not steady: its loss drifts {drift:+.3g} rad/s between the window's halves "
                    f"({pc(abs(drift) / abs(r['speed_loss_creep_rad_s'])).strip() if r['speed_loss_creep_rad_s'] else '-'}"
                    " of the loss)" if r.get("window_steady") is False else "")
        L.append(f"  {r['pulley'][:12]:<12s}{r['omega_rad_s']:>12.5g}{r['speed_loss_rad_s']:>12.5g}"
                 f"{r['speed_loss_creep_rad_s']:>12.5g}{pc(r['error']):>11s}" + ("" if r["required"] else "   (not loaded)")
                 + unsteady)
    for r in c["tensioners"]:
        L.append(f"  tensioner {r['pulley']}: arm angle {math.degrees(r['arm_angle_rad']):.4f} deg (analytic "
                 + (f"{math.degrees(r['arm_angle_analytic_rad']):.4f}" if r["arm_angle_analytic_rad"] is not None else "-")
                 + " deg"
                 + (", friction band [" + ", ".join("stop" if x is None else f"{math.degrees(x):.4f}"
                                                    for x in r["friction_band_rad"]) + "] deg"
                    if r["friction_band_rad"] else "") + ")")
        L.append(f"    spring torque {r['spring_torque_Nm']:.5g} N m, hub-load moment "
                 + (f"{r['hub_moment_sampled_Nm']:.5g} N m (from the spans' tensions {r['hub_moment_Nm']:.5g}), "
                    if r["hub_moment_sampled_Nm"] is not None else f"(spans) {r['hub_moment_Nm']:.5g} N m, ")
                 + f"bearing {r['bearing_reaction_Nm']:.3g} N m: imbalance {r['imbalance_Nm']:.4g} N m, "
                 + ("beyond the dry friction " if r["friction_torque_Nm"] else "") + f"{pc(r['error']).strip()} of the spring torque "
                 f"(limit {100 * lim['arm_balance']:g} %" + (f"; dry friction up to {r['friction_torque_Nm']:g} N m"
                                                            if r["friction_torque_Nm"] else "") + ")")
    keys = [("spans", "analytic")] + ([("spans_held_arm", "held arm")] if "spans_held_arm" in c else [])
    for key, label in keys:
        L.append(f"  {'span (' + label + ')':<28s}{'run [N]':>10s}{'theory [N]':>12s}{'error':>11s}   (limit "
                 f"{100 * lim['span']:g} %)")
        for r in c[key]:
            L.append(f"  {(r['from'] + ' -> ' + r['to'])[:28]:<28s}{r['tension_N']:>10.2f}{r['analytic_N']:>12.2f}"
                     f"{pc(r['error']):>11s}")
    L.append(f"  all checks within their limits: {'yes' if c['passed'] else 'NO'}")
    if c.get("unsteady"):
        L.append(f"  the window is not steady: the speed loss of {', '.join(c['unsteady'])} drifts between its halves by "
                 f"more than {100 * lim['speed_loss']:g} % of creep kinematics' (summary.json: omega_window_drift_rad_s); "
                 "the speed-loss check needs a longer run or a later output.window_s")
    return "\n".join(L)


#: the recorded variables a check window keeps (the per-point contact arrays and the nodes are
#: dropped); ``_STAGED``: those averaged over RK4's stages (forces and what depends on them)
_WINDOW_KEYS = ("theta_rad", "omega_rad_s", "drive_torque_Nm", "belt_torque_Nm", "bearing_torque_Nm", "span_tension_N",
                "hub_load_N", "hub_load_x_N", "hub_load_y_N", "slip_ratio", "arm_angle_rad", "arm_rate_rad_s",
                "arm_torque_Nm", "arm_belt_moment_Nm", "gN_m", "contact_set", "contact_pulley")
_STAGED = ("drive_torque_Nm", "belt_torque_Nm", "bearing_torque_Nm", "span_tension_N", "hub_load_N",
           "hub_load_x_N", "hub_load_y_N", "arm_torque_Nm", "arm_belt_moment_Nm")


def staged_sample(system, t: float, y: np.ndarray, h: float) -> dict:
    """The recorded quantities of the RK4 step of length ``h`` from (t, y) as the step applies them:
    the forces (:data:`_STAGED`) averaged over the four stages with RK4's weights (1, 2, 2, 1)/6
    (the step changes every velocity by h times that average), the rest at (t, y).  Evaluated on a
    probe of the system's data (the run is left as it is)."""
    from dataclasses import replace

    probe = replace(system, data=system.data.probe())
    bp = np.array([0.5])
    out = {}
    yk, tk, ks = y, t, []
    for i, (w, c) in enumerate(((1.0, 0.5), (2.0, 0.5), (2.0, 1.0), (1.0, None))):
        rec = probe.sample(tk, yk, bp, False)
        if i == 0:
            out = {k: np.asarray(rec[k], dtype=float) for k in _WINDOW_KEYS if k in rec}
            for k in _STAGED:
                if k in out:
                    out[k] = out[k] / 6.0
        else:
            for k in _STAGED:
                if k in out:
                    out[k] = out[k] + w / 6.0 * np.asarray(rec[k], dtype=float)
        if c is not None:
            ks.append(probe.rhs(tk, yk))
            yk = y + c * h * ks[-1]
            tk = t + c * h
    return out


def window_summary(system, t0: float, y0: np.ndarray, duration: float, interval_s: float = 1e-3) -> dict:
    """Continue ``system`` (a compiled drive, :func:`beltdrive.engine.build.build`) from the state
    ``y0`` at ``t0`` for ``duration`` [s], sampling every ``interval_s`` with
    :func:`staged_sample`, and return the window means in the layout of ``summary.json``
    (``pulleys``, ``spans``, ``tensioners``; also ``y_end`` and ``recorder``).

    Why the stages: a sample of a run is RK4's first stage at the output time, and on a wrap where
    points enter with an impact the contact forces of the other three stages differ from it
    systematically: the mean of sampled contact forces (hub loads, a speed-driven pulley's joint
    torque) is then off by a few per cent from the force the steps apply (which the pulleys' and
    the arm's momentum balance hold), while the staged mean is that force.
    """
    from .engine import SaveAt, integrate
    from .engine.output import contact_summary
    from .results import Recorder

    step = system.drive.solver.step_s

    class _Staged(Recorder):
        def __call__(self, t, y):
            rec = staged_sample(self.system, t, y, step)
            self.times.append(t)
            for key, val in rec.items():
                self.data.setdefault(key, []).append(val)

    rec = _Staged(system, record_nodes=False)
    res = integrate(system.model, system.data, y0, t0 + duration, step, SaveAt.interval(interval_s, step), rec, t0=t0)
    if not res.success:
        raise RuntimeError(f"the check window failed: {res.message}")
    window = (t0, t0 + duration)
    # the mean speed over the window from the angles at its ends (exact, where a mean of sampled
    # speeds scatters with the pulleys' torsional vibration)
    th = rec.data["theta_rad"]
    ts = rec.times
    om = (th[-1] - th[0]) / (ts[-1] - ts[0])
    m = len(ts) // 2  # the same from the angles over each half (the window's drift)
    drift = (th[-1] - th[m]) / (ts[-1] - ts[m]) - (th[m] - th[0]) / (ts[m] - ts[0])
    tq = rec.window_mean("drive_torque_Nm", window)
    summary = {"window_s": [t0, t0 + duration], "t_end_s": res.t, "samples": len(rec.times),
               "pulleys": {name: {"omega_mean_rad_s": float(om[k]), "omega_window_drift_rad_s": float(drift[k]),
                                  "torque_mean_Nm": float(tq[k])}
                           for k, name in enumerate(system.names)}}
    extra = contact_summary(system, rec, window)
    for name, vals in extra.pop("pulleys").items():
        summary["pulleys"][name].update(vals)
    # the mean normal gap of the sticking points of every pulley (the radius the belt runs at)
    if "gN_m" in rec.data:
        from .engine.constants import SET_STICKING

        gN = np.stack(rec.data["gN_m"])
        cs = np.stack(rec.data["contact_set"])
        cp = np.stack(rec.data["contact_pulley"])
        for k, name in enumerate(system.names):
            sel = (cp == k) & (cs == SET_STICKING)
            summary["pulleys"][name]["stick_gap_mean_m"] = float(gN[sel].mean()) if sel.any() else math.nan
    summary.update(extra)
    summary["y_end"] = res.y
    summary["recorder"] = rec
    return summary
