"""Failure diagnosis: the checks a run makes at every sample, and what a failure message says.

A run stops with a :class:`Failure` when

* the state is no longer finite (``non_finite``; found by the engine inside its steps);
* the contact LCP is not solved, not even by Lemke's algorithm (``lcp_failed``; the engine);
* a contact point penetrates a pulley deeper than ``solver.max_penetration_m`` (``penetration``);
  the engine keeps the deepest penetration of every right-hand-side evaluation in its counters,
  so a penetration between two samples is caught at the next sample;
* the belt's mechanical energy E = kinetic + strain energy exceeds ``solver.max_energy_growth``
  times its reference E_ref = E(0) + W+ + m |g| H (``energy_growth``).  W+ is the positive part
  of the work the pulleys do on the belt, the power -sum_k M_belt,k omega_k integrated over the
  samples by the trapezoidal rule with negative intervals left out (an upper bound of the energy
  put in); m |g| H is the potential energy of the belt's mass m over the size H of the layout.
  A physical run stays below E_ref (damping only removes energy); an unstable integration grows
  exponentially and crosses any fixed factor within a few samples.

Each failure says what happened, when (t), where (element, contact point, pulley) and what to
try.  The checks are made in Python on the sample the run records anyway (cheap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .engine.constants import C_FAILED_SIZE, C_FAILED_STATUS, C_MAX_PENETRATION, LEMKE_STATUS_NAMES, Status

__all__ = ["Failure", "Limits", "Monitor", "default_max_penetration", "ADVICE", "diverged_failure",
           "lcp_failure", "add_stable_step_hint", "STABLE_HINT_MAX_ELEMENTS", "STABLE_STEP_FRACTION"]

#: what to try, per failure kind
ADVICE = {
    "non_finite": "try a smaller solver.step_s (the stable step shrinks with finer meshes, stiffer belts and "
                  "stiffer penalties), or check the drive's parameters for absurd values",
    "lcp_failed": "try a smaller solver.step_s, contact.lcp_solver = \"lemke\", or a stiffer "
                  "contact.penalty_stiffness_N_m (deep penetrations close more points per element, and many "
                  "sticking points on a few elements make the LCP singular)",
    "penetration": "try a stiffer contact.penalty_stiffness_N_m (and penalty_damping_N_s_m), a finer mesh or more "
                   "contact points per element (contact.points; more than two can make the LCP of a sticking belt "
                   "singular), or a smaller solver.step_s; raise solver.max_penetration_m if "
                   "this depth is intended",
    "energy_growth": "the integration is unstable: try a smaller solver.step_s (about half), a smaller "
                     "penalty stiffness, or more belt damping; raise solver.max_energy_growth if the energy "
                     "input is real",
}


#: the belt meshes up to which a failed RK4 run measures the stable step of its drive (the
#: eigenvalues of a dense Jacobian of 8 (n + 1) states: 8 s at 200 elements on a 2-core machine)
STABLE_HINT_MAX_ELEMENTS = 250

#: the fraction of the stable step the hint proposes (the paper's example runs at 0.65 of it, README
#: *Stable step*)
STABLE_STEP_FRACTION = 0.65


def add_stable_step_hint(failure: "Failure", drive, h: float) -> None:
    """Put the stable RK4 step of ``drive`` at its initial state beside ``solver.step_s`` = ``h``
    [s] into an instability failure (``non_finite``, ``energy_growth``) of an RK4 run: its
    ``where`` gets ``stable_step_s`` (:func:`beltdrive.stability.stable_step` on a fresh compile of
    the drive, linearised at its initial state) and ``step_to_stable``, its advice starts with what
    they say.  Meshes above :data:`STABLE_HINT_MAX_ELEMENTS` elements and a measurement that fails
    leave the failure as it is (the diagnosis must not hide the failure)."""
    if failure.kind not in ("non_finite", "energy_growth") or drive.solver.integrator != "rk4":
        return
    if drive.belt.elements > STABLE_HINT_MAX_ELEMENTS:
        return
    try:
        from .reproduce import stable_step_of

        hs = float(stable_step_of(drive))
    except Exception:
        return
    if not (math.isfinite(hs) and hs > 0.0):
        return
    ratio = h / hs
    failure.where.update(stable_step_s=hs, step_to_stable=ratio)
    if ratio > 1.0:
        text = (f"solver.step_s = {h:.3g} s is {ratio:.3g} times the stable RK4 step of this drive at its "
                f"initial state, {hs:.3g} s (beltdrive.stability.stable_step): take at most about "
                f"{STABLE_STEP_FRACTION * hs:.2g} s ({STABLE_STEP_FRACTION:g} of it)")
    else:
        text = (f"solver.step_s = {h:.3g} s is {ratio:.2f} of the stable RK4 step of this drive at its initial "
                f"state, {hs:.3g} s (beltdrive.stability.stable_step): the state the run reached is stiffer "
                f"(contact, speed, tension) or the drive's parameters make it grow")
    failure.advice = f"{text}; {failure.advice}"


def default_max_penetration(drive) -> float:
    """``solver.max_penetration_m`` when not given: min(5e-3 m, 0.1 x the smallest pulley radius).

    The paper's drive penetrates about 4e-5 m (K_p = 5e6 N/m) and its soft-penalty variant of
    Fig. 10 about 1.3e-3 m (K_p = 1e5 N/m): 5 mm is well above both; a belt a tenth of a radius
    deep in a pulley no longer wraps the pulley the model describes."""
    if drive.solver.max_penetration_m is not None:
        return float(drive.solver.max_penetration_m)
    radii = [p.radius_m for p in drive.pulleys]
    return min(5e-3, 0.1 * min(radii)) if radii else 5e-3


@dataclass
class Failure:
    """A run that cannot go on: ``kind`` (``non_finite``, ``lcp_failed``, ``penetration``,
    ``energy_growth``), the time ``t_s`` [s], ``what`` happened, ``where`` (JSON-able) and
    ``advice``; ``status`` the engine's :class:`Status`."""

    kind: str
    status: Status
    t_s: float
    what: str
    where: dict = field(default_factory=dict)
    where_text: str = ""
    advice: str = ""

    @property
    def message(self) -> str:
        where = f"; where: {self.where_text}" if self.where_text else ""
        return f"{self.what} at t = {self.t_s:.6g} s{where}; what to try: {self.advice}"

    def summary(self, state_file: str | None) -> dict:
        """The ``failure`` block of summary.json."""
        return {"kind": self.kind, "t_s": self.t_s, "what": self.what, "where": self.where, "advice": self.advice,
                "message": self.message, "state_file": state_file}


@dataclass
class Limits:
    max_penetration_m: float
    max_energy_growth: float

    @classmethod
    def of(cls, drive) -> "Limits":
        return cls(default_max_penetration(drive), float(drive.solver.max_energy_growth))


def _point_where(system, cp: int) -> tuple[dict, str]:
    pts = system.points
    e = int(pts.elem[cp])
    return ({"contact_point": cp, "element": e, "x_m": float(pts.X[cp])},
            f"contact point {cp} (element {e}, x = {pts.X[cp]:.4g} m along the belt)")


class Monitor:
    """The per-sample checks of a run of the engine's ``system`` (penetration, energy growth).

    ``state()`` / ``restore()``: what a checkpoint keeps of it (the reference energy and W+).
    """

    def __init__(self, system, limits: Limits) -> None:
        self.system = system
        self.limits = limits
        drive = system.drive
        b = drive.belt
        m = b.density_kg_m3 * b.area_m2 * system.mesh.natural_length
        p = system.mesh.nodes(system.y0[:system.nq])[:, :2]
        H = float(np.hypot(*(p.max(axis=0) - p.min(axis=0)))) + 2.0 * max([q.radius_m for q in drive.pulleys] or [0.0])
        self.e_grav = float(m * np.hypot(*drive.gravity_m_s2) * H)
        self.e0: float | None = None
        self.w_plus = 0.0
        self.last: tuple[float, float] | None = None  # (t, power into the belt)

    def state(self) -> dict:
        return {"e0": self.e0, "w_plus": self.w_plus, "last": list(self.last) if self.last else None}

    def restore(self, st: dict) -> None:
        self.e0 = st.get("e0")
        self.w_plus = float(st.get("w_plus", 0.0))
        self.last = tuple(st["last"]) if st.get("last") else None

    def e_ref(self) -> float:
        return (self.e0 or 0.0) + self.w_plus + self.e_grav

    def observe(self, t: float, rec: dict) -> None:
        """Take the sample ``rec`` at t into the energy reference (W+)."""
        power = -float(np.sum(np.asarray(rec["belt_torque_Nm"]) * np.asarray(rec["omega_rad_s"]))) \
            if len(rec["omega_rad_s"]) else 0.0
        if self.e0 is None:
            self.e0 = float(rec["kinetic_energy_J"] + rec["strain_energy_J"])
        elif self.last is not None and math.isfinite(power):
            t0, p0 = self.last
            self.w_plus += max(0.0, 0.5 * (p0 + power) * (t - t0))
        self.last = (t, power)

    def check(self, t: float, y: np.ndarray, rec: dict) -> Failure | None:
        """The failure the sample ``rec`` at (t, y) shows, or None."""
        self.observe(t, rec)
        sysm = self.system
        # energy first: an unstable integration also drives the belt into the pulleys, and its
        # remedy is the step, not the penalty
        e = float(rec["kinetic_energy_J"] + rec["strain_energy_J"])
        ref = max(self.e_ref(), 1e-12)
        if not math.isfinite(e) or e > self.limits.max_energy_growth * ref:
            return self._energy(t, y, rec, e, ref)
        if sysm.has_contact:
            deepest = float(sysm.data.counters[C_MAX_PENETRATION])
            if deepest > self.limits.max_penetration_m:
                return self._penetration(t, rec, deepest)
        return None

    def _penetration(self, t: float, rec: dict, deepest: float) -> Failure:
        sysm = self.system
        g = np.asarray(rec["gN_m"], dtype=float)
        pul = np.asarray(rec["contact_pulley"])
        on = np.flatnonzero(pul >= 0)
        where: dict = {"max_penetration_m": deepest}
        text = ""
        if on.size:
            cp = int(on[np.argmin(g[on])])
            w, text = _point_where(sysm, cp)
            name = sysm.names[int(pul[cp])]
            ang = rec.get("contact_wrap_angle_rad")
            where.update(w, pulley=name, penetration_m=float(-g[cp]))
            text = f"{text} on pulley {name!r}, {-g[cp]:.3g} m deep at this sample"
            if ang is not None and math.isfinite(float(ang[cp])):
                where["wrap_angle_deg"] = float(np.degrees(ang[cp]))
                text += f", {np.degrees(ang[cp]):.1f} deg from the belt's arrival"
        return Failure("penetration", Status.PENETRATION, t,
                       f"a contact point penetrated a pulley {deepest:.3g} m deep, beyond solver.max_penetration_m "
                       f"= {self.limits.max_penetration_m:.3g} m", where, text, ADVICE["penetration"])

    def _energy(self, t: float, y: np.ndarray, rec: dict, e: float, ref: float) -> Failure:
        where, text = _belt_where(self.system, y, rec)
        where.update(energy_J=e, reference_J=ref)
        return Failure("energy_growth", Status.ENERGY_GROWTH, t,
                       f"the belt's energy {e:.4g} J grew beyond solver.max_energy_growth = "
                       f"{self.limits.max_energy_growth:g} times its reference {ref:.4g} J (initial energy "
                       f"{self.e0 or 0.0:.4g} J + work put in {self.w_plus:.4g} J + gravity {self.e_grav:.3g} J)",
                       where, text, ADVICE["energy_growth"])


def _belt_where(system, y: np.ndarray, rec: dict | None) -> tuple[dict, str]:
    """Where the belt is most strained and fastest (element, node)."""
    where: dict = {}
    parts = []
    qd = np.asarray(y[system.layout.qd], dtype=float).reshape(-1, 4)
    with np.errstate(invalid="ignore"):
        v = np.hypot(qd[:, 0], qd[:, 1])
    if np.any(np.isfinite(v)):
        j = int(np.nanargmax(v))
        where.update(fastest_node=j, node_speed_m_s=float(v[j]))
        parts.append(f"node {j} moving at {v[j]:.3g} m/s")
    if rec is not None and "axial_force_N" in rec:
        F = np.asarray(rec["axial_force_N"], dtype=float)
        if np.any(np.isfinite(F)):
            i = int(np.nanargmax(np.abs(F)))
            per = max(1, F.size // system.mesh.n_elements)
            where.update(element=i // per, axial_force_N=float(F[i]))
            parts.append(f"element {i // per} with the largest axial force {F[i]:.4g} N")
    return where, ", ".join(parts)


def _state_entry(system, i: int) -> tuple[dict, str]:
    """What entry i of the state vector is (node and coordinate, or pulley)."""
    lay = system.layout
    coord = ("x", "y", "dx/dX", "dy/dX")
    if i < lay.nq:
        node = i // 4
        return {"node": node, "coordinate": coord[i % 4]}, f"position {coord[i % 4]} of belt node {node}"
    if i < 2 * lay.nq:
        node = (i - lay.nq) // 4
        return {"node": node, "coordinate": "d/dt " + coord[i % 4]}, f"velocity of belt node {node}"
    c = (i - 2 * lay.nq) % lay.nb  # a body coordinate: which body declares it
    what = "angle" if i < 2 * lay.nq + lay.nb else "speed"
    bodies = getattr(getattr(system, "model", None), "bodies", None)
    if bodies is None:  # one coordinate per pulley
        return {"pulley": system.names[c], "quantity": what}, f"{what} of pulley {system.names[c]!r}"
    b = int(np.searchsorted(bodies.dof0, c, side="right")) - 1
    name = system.names[int(bodies.wheel[b])]
    if int(bodies.ndof[b]) == 1:
        return {"pulley": name, "quantity": what}, f"{what} of pulley {name!r}"
    e = c - int(bodies.dof0[b])
    return ({"pulley": name, "coordinate": e, "quantity": what},
            f"{what} of coordinate {e} of the body carrying pulley {name!r}")


def diverged_failure(system, t_last: float, y_last: np.ndarray, h: float, t_fail: float) -> Failure:
    """The ``non_finite`` failure of a step from (t_last, y_last) that left the finite numbers;
    the step is redone in Python on a copy of the data to find the first non-finite entry."""
    from .engine.integrate import SimulationError

    probe = system.copy()
    y_new = None
    try:
        d1 = probe.rhs(t_last, y_last)
        d2 = probe.rhs(t_last + 0.5 * h, y_last + 0.5 * h * d1)
        d3 = probe.rhs(t_last + 0.5 * h, y_last + 0.5 * h * d2)
        d4 = probe.rhs(t_last + h, y_last + h * d3)
        with np.errstate(all="ignore"):
            y_new = y_last + (h / 6.0) * (((d1 + 2.0 * d2) + 2.0 * d3) + d4)
    except (SimulationError, FloatingPointError):
        pass
    where, text = _belt_where(system, y_last, None)
    where = {"last_finite_state": where}
    parts = []
    if y_new is not None:
        bad = np.flatnonzero(~np.isfinite(y_new))
        if bad.size:
            w, t = _state_entry(system, int(bad[0]))
            where.update(first_non_finite=w, non_finite_entries=int(bad.size), state_size=int(y_new.size))
            parts.append(f"first non-finite entry: {t} ({bad.size} of {y_new.size} state entries non-finite)")
    if text:
        parts.append(f"in the last finite state (t = {t_last:.6g} s) {text}")
    return Failure("non_finite", Status.DIVERGED, t_fail, "the state is no longer finite (the integration diverged)",
                   where, "; ".join(parts), ADVICE["non_finite"])


def lcp_failure(system, t_last: float, y_last: np.ndarray, t_fail: float) -> Failure:
    """The ``lcp_failed`` failure of the step after (t_last, y_last): the LCP's size and Lemke's
    outcome from the counters, and the pulleys and elements in contact."""
    c = system.data.counters
    size = int(c[C_FAILED_SIZE])
    name = LEMKE_STATUS_NAMES[int(c[C_FAILED_STATUS])]
    where: dict = {"lcp_size": size, "lemke": name}
    text = ""
    try:
        rec = system.sample(t_last, y_last, np.array([0.5]), False)
        pul = np.asarray(rec["contact_pulley"])
        per = []
        for k, pname in enumerate(system.names):
            cps = np.flatnonzero(pul == k)
            if cps.size:
                el = sorted({int(e) for e in system.points.elem[cps]})
                per.append({"pulley": pname, "points": int(cps.size), "elements": el})
        where["contacts"] = per
        text = "in contact: " + ", ".join(f"{p['points']} points on pulley {p['pulley']!r} (elements "
                                          f"{', '.join(map(str, p['elements']))})" for p in per)
    except Exception:  # the diagnosis must not hide the failure itself
        pass
    advice = ADVICE["lcp_failed"]
    points = system.drive.contact.points
    if len(points) > 2:
        # two sticking points fix an element's four coordinates; more make the sticking rows of
        # the LCP linearly dependent (docs/stick_zone_friction.md, item 10)
        where["points_per_element"] = len(points)
        advice = (f"contact.points has {len(points)} points per element: more than two sticking points "
                  "over-constrain an element (its four coordinates) and can make the LCP singular; go back to two "
                  "(the default [0.25, 0.75]) and refine the mesh instead; or " + advice)
    return Failure("lcp_failed", Status.LCP_FAILED, t_fail,
                   f"the contact LCP of size {size} was not solved by Lemke's algorithm ({name})", where, text,
                   advice)
