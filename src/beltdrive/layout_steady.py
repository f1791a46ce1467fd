"""Analytical steady state of any belt layout (serpentine drives): creep theory on every pulley.

This extends the two-pulley creep theory of :mod:`beltdrive.analytic` (same
assumptions, same belt law, same Euler-Eytelwein relation for ``S = T - m v^2``;
read its module notes first) to a route of any number of pulleys, with inner
and back-side wraps, a tensioner arm, speed-dependent loads, bearing damping
and wedge friction.  It is independent of the simulator.

Equations
---------
Pulleys are numbered in route order; span ``i`` runs from pulley ``i`` to
pulley ``i+1``.  ``sigma_i = +1`` for an inner wrap, ``-1`` for a back wrap;
``R_i`` is the radius of the belt's centreline on the pulley (``radius_m +
belt.thickness_m / 2``, see *Belt thickness*).  With ``S = T - rhoA Phi^2 lam``
(``Phi`` the material flux, :mod:`beltdrive.analytic`):

* Torque balance of pulley ``i`` (external torque ``tau_i``, counterclockwise,
  including the bearing damping ``-c_i omega_i``):
  ``tau_i = sigma_i R_i (S_in - S_out)``, ``S_in = S_{i-1}``, ``S_out = S_i``.
  The torques of all pulleys but the driver (the one pulley with
  ``drive.kind = "speed"``) give every span's ``S`` from one unknown level
  ``x`` = ``S`` of the span arriving at the driver; the driver's torque is what
  closes the loop.
* Level: the length closure (the unstretched length of spans and wraps,
  integrated over the stick and slip arcs, equals the natural length), and,
  with a tensioner, the arm's moment balance about its pivot (below).  With
  ``belt.initial_tension_N`` instead of a natural length, the natural length
  is that of the belt at rest with the uniform tension T0 (with a tensioner:
  at the arm angle where the spring balances T0, computed).
* Stick and slip: the belt enters every pulley in a stick arc and leaves it
  through a slip arc ``alpha_i = |ln(S_in/S_out)| / mu_i`` (gross slip when
  ``alpha_i`` exceeds the wrap).  ``mu_i = friction / sin(beta/2)`` with a
  groove angle ``beta`` (the planar model's wedge friction of V and ribbed
  belts), ``friction`` without.
* Speeds from creep: on the stick arc the belt moves with the pulley, so
  ``|omega_i| R_i = lam(S_in,i) Phi``; ``omega_i`` has the sign ``sigma_i`` (a
  back pulley turns clockwise when the belt runs forward).  The driver fixes
  ``Phi``; speed-dependent torques (``drive.kind = "speed_torque"``, bearing
  damping) are iterated to a fixed point with these speeds.
* Hub load (force of the belt on the pulley, through its bearing):
  ``F_i = S_i t_i - S_{i-1} t_{i-1}`` with ``t`` the unit running direction of
  a span.  In the steady state the centrifugal part ``m v^2`` of the tension
  does not load the hub (it is spent turning the belt's momentum); with the
  centrifugal term off ``F_i`` is the vector sum of the two span tensions.
* Tensioner arm (pivot ``P``, arm angle ``theta``, pulley centre
  ``C = P + L (cos theta, sin theta)``): moment balance about ``P``,
  ``M_spring(theta) + ((C - P) x F)_z + c omega = 0``, with ``M_spring =
  preload_Nm - k (theta - theta_n)`` and ``c omega`` the bearing-damping
  torque the pulley passes on to the arm.  Dry friction of the arm is left
  out of the balance: it widens the equilibrium into the band where the
  balance is off by at most ``friction_torque_Nm`` (``friction_band_rad``).
  The geometry (wraps, span lengths and directions) follows the arm.

Belt thickness
--------------
The contact model: the belt's inner surface lies on inner pulleys, its outer
surface on back pulleys, and the belt's centreline (where tension, stretch and
the belt speed are taken) lies at ``R + thickness/2`` from the centre on both
kinds.  The path, the wraps, the lengths, the torque arm and the stick-arc
speed use that radius.  ``thickness_m = 0`` is the paper's centreline contact.

Not modelled: bending stiffness (spans are straight, wraps exact arcs),
transverse span motion, gravity, eccentricity, material damping, and the
arm's dry friction (see above).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from .analytic import (
    AnalyticError,
    GrossSlip,
    PulleyState,
    _GL_W,
    _GL_X,
    _stretch_from_S,
    final_value,
    pulley_json,
    stretch_from_tension,
    tension_from_stretch,
)
from .geometry import BeltPath, GeometryError, belt_path

__all__ = [
    "SpanState",
    "TensionerState",
    "LayoutState",
    "NoTensionerEquilibrium",
    "layout_steady_state",
    "needs_layout_solver",
    "hub_loads",
    "layout_path",
    "format_layout_table",
    "SlackSpan",
    "add_two_pulley_layout_keys",
    "RestState",
    "rest_state",
]


class NoTensionerEquilibrium(AnalyticError):
    """The tensioner arm has no equilibrium inside ``angle_range_rad``."""


class SlackSpan(GrossSlip):
    """Under the loads a span would lose all tension (the belt is too long for them)."""

    def __init__(self, span: str):
        self.required_Nm = math.nan
        self.capacity_Nm = math.nan
        self.pulley = None
        self.span = span
        AnalyticError.__init__(
            self, f"gross slip: the span {span} goes slack (the loads need more belt tension than the "
                  f"belt's length gives; raise the tension or lower the loads)")


class _Slack(Exception):
    """At this arm angle the belt is too long even with zero tension in its slackest span."""


@dataclass(frozen=True)
class SpanState:
    """One free span in the steady state."""

    from_pulley: str
    to_pulley: str
    tension_N: float
    S_N: float  # T - m v^2
    stretch: float
    length_m: float
    direction: tuple[float, float]


@dataclass(frozen=True)
class TensionerState:
    """The tensioner arm in the steady state (and at rest, with T0 everywhere)."""

    pulley: str
    arm_angle_rad: float
    spring_torque_Nm: float
    hub_moment_Nm: float  # ((C - P) x F)_z of the hub load F about the pivot
    center_m: tuple[float, float]
    rest_arm_angle_rad: float  # the arm at rest (uniform tension rest_tension_N, no loads)
    rest_tension_N: float
    # with a dry-friction torque F: the arm angles where the moment balance is off by -F and +F
    # (the arm may rest anywhere between); None without friction or where a limit leaves the range
    friction_band_rad: tuple[float | None, float | None] | None = None


@dataclass(frozen=True)
class LayoutState:
    """Steady state of a layout; see the module notes.  ``spans`` in running order from route[0]."""

    closure: str
    constitutive: str
    centrifugal: bool
    T0_N: float | None
    natural_length_m: float
    path_length_m: float
    flux_m_s: float
    EA_N: float
    rho_A_kg_m: float
    thickness_m: float
    driver: str
    spans: tuple[SpanState, ...]
    rest_tension_N: float = math.nan  # uniform tension of the belt at rest (= T0 when given)
    pulleys: dict[str, PulleyState] = field(default_factory=dict)
    sides: dict[str, str] = field(default_factory=dict)
    hub_load_N: dict[str, tuple[float, float]] = field(default_factory=dict)
    tensioners: dict[str, TensionerState] = field(default_factory=dict)
    path: BeltPath | None = None

    @property
    def tight_N(self) -> float:
        return max(s.tension_N for s in self.spans)

    @property
    def slack_N(self) -> float:
        return min(s.tension_N for s in self.spans)

    def to_json_dict(self) -> dict:
        return {
            "closure": self.closure,
            "constitutive": self.constitutive,
            "centrifugal": self.centrifugal,
            "T0_N": self.T0_N,
            "rest_tension_N": self.rest_tension_N,
            "natural_length_m": self.natural_length_m,
            "path_length_m": self.path_length_m,
            "thickness_m": self.thickness_m,
            "driver": self.driver,
            "driver_omega_rad_s": self.pulleys[self.driver].omega_rad_s,
            "driver_torque_Nm": self.pulleys[self.driver].torque_Nm,
            "tight_N": self.tight_N,
            "slack_N": self.slack_N,
            "flux_m_s": self.flux_m_s,
            "EA_N": self.EA_N,
            "rho_A_kg_m": self.rho_A_kg_m,
            "spans": [{"from": s.from_pulley, "to": s.to_pulley, "tension_N": s.tension_N,
                       "length_m": s.length_m} for s in self.spans],
            "pulleys": {
                name: {
                    **pulley_json(p),
                    "wrap": self.sides[name],
                    "hub_load_N": math.hypot(*self.hub_load_N[name]),
                    "hub_load_vector_N": list(self.hub_load_N[name]),
                }
                for name, p in self.pulleys.items()
            },
            "tensioners": {
                name: {
                    "arm_angle_rad": t.arm_angle_rad,
                    "arm_angle_deg": math.degrees(t.arm_angle_rad),
                    "spring_torque_Nm": t.spring_torque_Nm,
                    "hub_moment_Nm": t.hub_moment_Nm,
                    "center_m": list(t.center_m),
                    "rest_arm_angle_rad": t.rest_arm_angle_rad,
                    "rest_tension_N": t.rest_tension_N,
                    "friction_band_rad": None if t.friction_band_rad is None else list(t.friction_band_rad),
                }
                for name, t in self.tensioners.items()
            },
        }


# --------------------------------------------------------------------------- helpers
def needs_layout_solver(drive) -> bool:
    """True unless ``drive`` is a plain two-pulley speed/torque drive (the two-pulley solver's case)."""
    ps = drive.pulleys
    if len(ps) != 2 or sorted(p.drive.kind for p in ps) != ["speed", "torque"]:
        return True
    if drive.belt.thickness_m != 0.0:
        return True
    return any(p.wrap != "inner" or p.tensioner is not None or p.bearing_damping_N_m_s != 0.0
               or p.groove_angle_rad is not None for p in ps)


def _arm_centre(p, theta: float) -> np.ndarray:
    t = p.tensioner
    L = math.hypot(p.center_m[0] - t.pivot_m[0], p.center_m[1] - t.pivot_m[1])
    return np.array([t.pivot_m[0] + L * math.cos(theta), t.pivot_m[1] + L * math.sin(theta)])


def layout_path(drive, arm_angles: dict[str, float] | None = None) -> BeltPath:
    """The belt centreline path of ``drive`` (route order, back wraps, radius + thickness/2),
    with tensioner pulleys at ``arm_angles`` (default: their nominal positions, ``center_m``)."""
    arm_angles = arm_angles or {}
    route = drive.route
    centres = []
    for p in route:
        if p.tensioner is not None and p.name in arm_angles:
            centres.append(_arm_centre(p, arm_angles[p.name]))
        else:
            centres.append(np.array(p.center_m, dtype=float))
    half = 0.5 * drive.belt.thickness_m
    return belt_path(centres, [p.radius_m + half for p in route], names=[p.name for p in route],
                     sides=[p.side for p in route])


def hub_loads(path: BeltPath, S: np.ndarray) -> np.ndarray:
    """Force of the belt on every pulley (route order), ``S_i t_i - S_{i-1} t_{i-1}`` [N], shape (n, 2)."""
    t = np.array([sp.direction for sp in path.spans])
    S = np.asarray(S, dtype=float)
    return S[:, None] * t - np.roll(S, 1)[:, None] * np.roll(t, 1, axis=0)


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


# --------------------------------------------------------------------------- the solver
class _Layout:
    """Everything of the drive that does not change while solving."""

    def __init__(self, drive, constitutive: str, centrifugal: bool, need_driver: bool = True):
        b = drive.belt
        self.drive = drive
        self.route = drive.route
        self.n = len(self.route)
        self.names = [p.name for p in self.route]
        self.EA = b.youngs_modulus_Pa * b.area_m2
        self.rhoA = b.density_kg_m3 * b.area_m2
        self.law = constitutive
        self.centrifugal = centrifugal
        half = 0.5 * b.thickness_m
        self.R = np.array([p.radius_m + half for p in self.route])
        self.sg = np.array([float(p.side) for p in self.route])
        self.mu = np.array([p.mu_sliding * p.wedge_factor for p in self.route])
        drivers = [i for i, p in enumerate(self.route) if p.drive.kind == "speed"]
        if not need_driver and len(drivers) != 1:
            drivers, self.omega_d = [0], 1.0 if self.sg[0] > 0 else -1.0  # not used at rest
        if len(drivers) != 1:
            raise AnalyticError(
                "the steady state of a layout needs exactly one pulley with drive.kind = 'speed' (the "
                f"driver); drive '{drive.name}' has {len(drivers)}")
        self.d = drivers[0]
        pd = self.route[self.d]
        self.omega_d = final_value(pd.drive.profile) if pd.drive.kind == "speed" else self.omega_d
        if need_driver and self.omega_d * self.sg[self.d] <= 0:  # (at rest the driver may stand still)
            raise AnalyticError(
                f"pulleys.{pd.name}.drive: the driver's speed {self.omega_d:g} rad/s must move the belt "
                f"forward along the route ({'positive' if self.sg[self.d] > 0 else 'negative'} for a "
                f"{pd.wrap} wrap); the layout solver does not mirror a backwards-running drive")
        self.C = self.rhoA * (abs(self.omega_d) * self.R[self.d]) ** 2 if centrifugal else 0.0
        tens = [i for i, p in enumerate(self.route) if p.tensioner is not None]
        if len(tens) > 1:
            raise AnalyticError("the analytical steady state handles one tensioner arm; drive "
                                f"'{drive.name}' has {len(tens)}")
        self.t = tens[0] if tens else None

    # torques -----------------------------------------------------------
    def torque(self, i: int, omega: float) -> float:
        """External torque on pulley i at speed omega (load + bearing damping) [N m]."""
        p = self.route[i]
        kind = p.drive.kind
        if kind == "torque":
            tau = final_value(p.drive.profile)
        elif kind == "speed_torque":
            tau = p.drive.speed_torque(omega)
        else:
            tau = 0.0
        return tau - p.bearing_damping_N_m_s * omega

    # one level ---------------------------------------------------------
    def offsets(self, tau: np.ndarray) -> np.ndarray:
        """S_i - x for every span, x = S of the span arriving at the driver."""
        n, d = self.n, self.d
        off = np.zeros(n)
        k = (d - 1) % n  # span arriving at the driver
        off[k] = 0.0
        p = k  # pulley whose exit span is k; walk backwards to the driver
        while p != d:
            # S_in(p) = S_out(p) + sigma_p tau_p / R_p ; S_in(p) is span p-1, S_out(p) is span p
            off[(p - 1) % n] = off[p] + self.sg[p] * tau[p] / self.R[p]
            p = (p - 1) % n
        return off

    def state(self, x: float, off: np.ndarray) -> dict:
        n, d = self.n, self.d
        S = x + off
        k_arr = (d - 1) % n
        C = self.C
        xa = S[k_arr]
        if C == 0.0:
            lam_a = float(_stretch_from_S(xa, self.EA, 0.0, self.law))
        else:
            h = lambda lam: float(tension_from_stretch(lam, self.EA, self.law)) - C / lam - xa
            hi = 1.0 + max(xa, 0.0) / self.EA + 1e-3
            while h(hi) < 0:
                hi = 1.0 + 2.0 * (hi - 1.0)
            lam_a = brentq(h, 1.0, hi, xtol=1e-15, rtol=1e-15, maxiter=200)
        flux = abs(self.omega_d) * self.R[d] / lam_a
        k = C / lam_a ** 2
        lam = np.array(_stretch_from_S(np.maximum(S, 0.0), self.EA, k, self.law), dtype=float)
        lam[k_arr] = lam_a
        T = np.asarray(tension_from_stretch(lam, self.EA, self.law), dtype=float)
        S_in = np.roll(S, 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(np.log(S_in / S))
            alpha = np.where(ratio == 0.0, 0.0, ratio / np.where(self.mu > 0, self.mu, np.nan))
        alpha = np.where(np.isnan(alpha), math.inf, alpha)
        return {"S": S, "lam": lam, "T": T, "flux": flux, "k": k, "alpha": alpha}

    def unstretched(self, st: dict, path: BeltPath) -> float:
        """Unstretched length of spans and wraps (stick arc at the arriving stretch, slip arc by
        64-point Gauss-Legendre over its exponential S distribution), all pulleys in one call."""
        S, lam, k, alpha = st["S"], st["lam"], st["k"], st["alpha"]
        n = self.n
        L = sum(sp.length / lam[i] for i, sp in enumerate(path.spans))
        th = np.array([arc.wrap for arc in path.arcs])
        a = np.minimum(alpha, th)
        lam_in = np.roll(lam, 1)
        S_in = np.roll(S, 1)
        sgn = np.sign(S - S_in)
        L += float(np.sum(self.R * (th - a) / lam_in))
        slip = a > 0.0
        if np.any(slip):
            xg = 0.5 * a[slip, None] * (_GL_X[None, :] + 1.0)
            Sg = S_in[slip, None] * np.exp(sgn[slip, None] * self.mu[slip, None] * xg)
            lam_s = _stretch_from_S(Sg, self.EA, k, self.law)
            L += float(np.sum(self.R[slip] * 0.5 * a[slip] * ((1.0 / lam_s) @ _GL_W)))
        return L

    def solve_level(self, path: BeltPath, L_nat: float, tau: np.ndarray) -> tuple[float, dict]:
        """x (S arriving at the driver) from the length closure; _Slack if the belt is too long."""
        off = self.offsets(tau)
        x_min = float(-np.min(off))
        scale = max(float(np.max(np.abs(off))), 1e-3 * self.EA, 1.0)
        x_lo = x_min + 1e-10 * scale
        res = lambda x: L_nat - self.unstretched(self.state(x, off), path)
        # low tension: the belt laid on the path needs more unstretched length than it has (res < 0)
        if res(x_lo) >= 0:
            raise _Slack()
        x_hi = x_min + scale
        for _ in range(200):
            if res(x_hi) > 0:
                break
            x_hi = x_min + 2.0 * (x_hi - x_min)
        else:  # pragma: no cover
            raise AnalyticError("could not bracket the span tensions")
        x = brentq(res, x_lo, x_hi, xtol=1e-13 * scale, rtol=1e-15, maxiter=300)
        return x, self.state(x, off)

    def speeds(self, st: dict) -> np.ndarray:
        lam_in = np.roll(st["lam"], 1)
        w = self.sg * lam_in * st["flux"] / self.R
        w[self.d] = self.omega_d
        return w

    def solve_speeds(self, path: BeltPath, L_nat: float) -> tuple[np.ndarray, np.ndarray, dict]:
        """Fixed point of (speeds -> speed-dependent torques -> tensions -> speeds)."""
        n = self.n
        w = self.sg * abs(self.omega_d) * self.R[self.d] / self.R  # no creep
        w[self.d] = self.omega_d
        for _ in range(100):
            tau = np.array([0.0 if i == self.d else self.torque(i, w[i]) for i in range(n)])
            _, st = self.solve_level(path, L_nat, tau)
            w_new = self.speeds(st)
            if np.all(np.abs(w_new - w) <= 1e-13 * abs(self.omega_d) * max(1.0, float(np.max(self.R / self.R[self.d])))):
                w = w_new
                break
            w = w_new
        tau = np.array([0.0 if i == self.d else self.torque(i, w[i]) for i in range(n)])
        _, st = self.solve_level(path, L_nat, tau)
        w = self.speeds(st)
        S = st["S"]
        tau[self.d] = self.sg[self.d] * self.R[self.d] * (S[(self.d - 1) % n] - S[self.d])
        return w, tau, st

    # tensioner ---------------------------------------------------------
    def spring(self, theta: float) -> float:
        p = self.route[self.t]
        t = p.tensioner
        return t.preload_Nm - t.spring_stiffness_N_m_rad * (theta - p.arm_angle_nominal_rad)

    def arm_residual(self, theta: float, S: np.ndarray, path: BeltPath, omega_t: float) -> tuple[float, float]:
        p = self.route[self.t]
        F = hub_loads(path, S)[self.t]
        r = _arm_centre(p, theta) - np.asarray(p.tensioner.pivot_m, dtype=float)
        hub_moment = _cross(r, F)
        bearing = p.bearing_damping_N_m_s * omega_t
        return self.spring(theta) + hub_moment + bearing, hub_moment

    def find_arm(self, g: Callable[[float], float], what: str) -> float:
        """Root of the arm moment g(theta) in the range (the stable one nearest the nominal angle)."""
        p = self.route[self.t]
        lo, hi = p.tensioner.angle_range_rad
        th = np.linspace(lo, hi, 25)
        vals = []
        for x in th:
            try:
                vals.append(g(float(x)))
            except (GeometryError, _Slack):
                vals.append(math.nan)
        vals = np.array(vals)
        roots = []
        for a in range(len(th) - 1):
            va, vb = vals[a], vals[a + 1]
            if np.isfinite(va) and np.isfinite(vb) and (va == 0.0 or va * vb < 0):
                roots.append(brentq(g, float(th[a]), float(th[a + 1]), xtol=1e-13, rtol=1e-15, maxiter=200))
            elif np.isfinite(vb) and vb == 0.0 and a == len(th) - 2:
                roots.append(float(th[a + 1]))
        if not roots:
            fin = np.isfinite(vals)
            field_ = f"pulleys.{p.name}.tensioner.angle_range_rad"
            if not fin.any():
                raise NoTensionerEquilibrium(
                    f"{field_}: no arm angle in [{lo:g}, {hi:g}] rad gives a usable layout ({what}): the belt "
                    f"is slack or the path invalid at every angle")
            lo_f, hi_f = th[fin][0], th[fin][-1]
            raise NoTensionerEquilibrium(
                f"{field_}: the tensioner arm has no equilibrium in its range [{lo:g}, {hi:g}] rad ({what}): "
                f"the moment about the pivot is {vals[fin][0]:.4g} N m at {lo_f:.4g} rad and "
                f"{vals[fin][-1]:.4g} N m at {hi_f:.4g} rad (spring torque plus hub-load moment; the arm "
                f"would be driven against a stop); change "
                f"preload_Nm, spring_stiffness_N_m_rad, the range or the belt length")
        # several equilibria: the one nearest the installed (nominal) arm angle
        nom = p.arm_angle_nominal_rad
        return float(min(roots, key=lambda r: abs(r - nom)))


def _friction_band(lay: "_Layout", g: Callable[[float], float], theta: float,
                   F: float) -> tuple[float | None, float | None] | None:
    """Arm angles where the running moment g equals +F and -F (dry friction holds the arm between)."""
    if F <= 0.0:
        return None
    lo_r, hi_r = lay.route[lay.t].tensioner.angle_range_rad
    out = []
    for target in (F, -F):  # g falls with the angle (k > 0): +F lies below theta, -F above
        h = lambda x: g(x) - target
        step = -0.01 if target > 0 else 0.01
        a, ha = theta, h(theta)
        found = None
        for _ in range(12):
            b = min(max(a + step, lo_r), hi_r)
            try:
                hb = h(b)
            except (GeometryError, _Slack):
                break
            if ha * hb <= 0:
                found = brentq(h, min(a, b), max(a, b), xtol=1e-12, rtol=1e-14, maxiter=100)
                break
            if b in (lo_r, hi_r):
                break
            a, ha, step = b, hb, 2.0 * step
        out.append(None if found is None else float(found))
    return (out[0], out[1])


def _slackest(lay: _Layout, path: BeltPath, L_nat: float) -> str:
    """'A -> B': the span with the least tension under the loads (the one that goes slack)."""
    w = lay.sg * abs(lay.omega_d) * lay.R[lay.d] / lay.R
    w[lay.d] = lay.omega_d
    tau = np.array([0.0 if i == lay.d else lay.torque(i, w[i]) for i in range(lay.n)])
    i = int(np.argmin(lay.offsets(tau)))
    return f"'{lay.names[i]}' -> '{lay.names[(i + 1) % lay.n]}'"


def format_layout_table(ls: LayoutState, title: str = "") -> str:
    """A fixed-width text table of a layout's steady state."""
    L = [f"analytical steady state of the layout{': ' + title if title else ''}",
         f"  closure {ls.closure}, constitutive {ls.constitutive}, centrifugal {'on' if ls.centrifugal else 'off'}"]
    rows = [("initial tension T0", ls.T0_N, "N"), ("tension at rest", ls.rest_tension_N, "N"),
            ("natural length", ls.natural_length_m, "m"),
            ("belt path length", ls.path_length_m, "m"), ("belt thickness", ls.thickness_m, "m"),
            ("driver speed", ls.pulleys[ls.driver].omega_rad_s, "rad/s"),
            ("driver torque", ls.pulleys[ls.driver].torque_Nm, "N m")]
    for label, val, unit in rows:
        if val is not None:
            L.append(f"  {label:<26s}{val:>14.6g} {unit}")
    L.append("")
    L.append(f"  {'span':<28s}{'tension [N]':>12s}{'length [m]':>12s}")
    for sp in ls.spans:
        L.append(f"  {(sp.from_pulley + ' -> ' + sp.to_pulley)[:28]:<28s}{sp.tension_N:>12.2f}{sp.length_m:>12.5f}")
    L.append("")
    L.append(f"  {'pulley':<12s}{'role':<10s}{'wrap':<6s}{'R [m]':>8s}{'wrap':>8s}{'stick':>8s}{'slip':>8s}"
             f"{'omega':>11s}{'torque':>9s}{'hub load':>10s}")
    L.append(f"  {'':<12s}{'':<10s}{'':<6s}{'':>8s}{'[deg]':>8s}{'[deg]':>8s}{'[deg]':>8s}"
             f"{'[rad/s]':>11s}{'[N m]':>9s}{'[N]':>10s}")
    for name, p in ls.pulleys.items():
        L.append(f"  {name[:12]:<12s}{p.role:<10s}{ls.sides[name]:<6s}{p.radius_m:>8.4f}"
                 f"{math.degrees(p.wrap_rad):>8.2f}{math.degrees(p.stick_arc_rad):>8.2f}"
                 f"{math.degrees(p.slip_arc_rad):>8.2f}{p.omega_rad_s:>11.4f}{p.torque_Nm:>9.3f}"
                 f"{math.hypot(*ls.hub_load_N[name]):>10.2f}")
    for name, t in ls.tensioners.items():
        L.append("")
        L.append(f"  tensioner '{name}': arm angle {math.degrees(t.arm_angle_rad):.4f} deg"
                 + f" (at rest: {math.degrees(t.rest_arm_angle_rad):.4f} deg, tension {t.rest_tension_N:.4g} N)"
                 + f", spring torque {t.spring_torque_Nm:.4g} N m, hub-load moment {t.hub_moment_Nm:.4g} N m")
        if t.friction_band_rad is not None:
            lo_b, hi_b = (("%.4f" % math.degrees(x)) if x is not None else "stop" for x in t.friction_band_rad)
            L.append(f"  with its dry friction the arm rests anywhere in [{lo_b}, {hi_b}] deg")
    return "\n".join(L)


@dataclass(frozen=True)
class RestState:
    """The belt at rest on the layout: uniform tension, the tensioner arm (if any) in equilibrium."""

    tension_N: float
    natural_length_m: float
    path: BeltPath
    arm_angle_rad: float | None  # None without a tensioner


def rest_state(drive, constitutive: str = "ancf") -> RestState:
    """The static equilibrium of belt and tensioner arm at rest (no speed, no loads, no centrifugal
    term): a uniform tension ``T`` with ``L_path(theta) = lam(T) L_nat`` and the arm balanced,
    ``M_spring(theta) + ((C - P) x T (t_out - t_in))_z = 0``.  With ``belt.initial_tension_N`` the
    tension is given and the natural length follows; with ``belt.natural_length_m`` both the arm
    angle and the tension are solved for.  Without a tensioner this is the layout at ``center_m``.

    Raises AnalyticError (field named) for a natural length that does not fit the layout and
    NoTensionerEquilibrium for an arm that balances nowhere in its range.
    """
    return _rest_state(_Layout(drive, constitutive, False, need_driver=False))


def _rest_state(lay: "_Layout") -> RestState:
    drive = lay.drive
    b = drive.belt
    n = lay.n
    T0 = b.initial_tension_N
    if T0 is not None and T0 <= 0:
        raise AnalyticError("belt.initial_tension_N: must be positive for a belt in contact")
    lam_of = lambda T: float(stretch_from_tension(T, lay.EA, lay.law))
    if lay.t is None:
        path = layout_path(drive)
        if T0 is not None:
            return RestState(float(T0), path.length / lam_of(T0), path, None)
        L_nat = float(b.natural_length_m)
        if L_nat >= path.length:
            raise AnalyticError(
                f"belt.natural_length_m: {L_nat:.6g} m is not shorter than the belt path "
                f"{path.length:.6g} m: the belt does not fit the layout tight (no tension)")
        T = float(tension_from_stretch(path.length / L_nat, lay.EA, lay.law))
        return RestState(T, L_nat, path, None)
    pt = lay.route[lay.t]
    if T0 is not None:
        def g_rest(theta: float) -> float:
            pa = layout_path(drive, {pt.name: theta})
            return lay.arm_residual(theta, np.full(n, float(T0)), pa, 0.0)[0]

        th = lay.find_arm(g_rest, f"at rest with belt.initial_tension_N = {T0:g} N")
        path = layout_path(drive, {pt.name: th})
        return RestState(float(T0), path.length / lam_of(T0), path, th)
    L_nat = float(b.natural_length_m)
    lo, hi = pt.tensioner.angle_range_rad
    longest = 0.0
    for x in np.linspace(lo, hi, 49):
        try:
            longest = max(longest, layout_path(drive, {pt.name: float(x)}).length)
        except GeometryError:
            pass
    if longest and L_nat >= longest:
        raise AnalyticError(
            f"belt.natural_length_m: {L_nat:.6g} m is not shorter than the longest belt path "
            f"{longest:.6g} m the tensioner's angle_range_rad allows: the belt cannot be tight")

    def tension_at(theta: float) -> tuple[float, BeltPath]:
        pa = layout_path(drive, {pt.name: theta})
        lam = pa.length / L_nat
        if lam <= 1.0:
            raise _Slack()
        return float(tension_from_stretch(lam, lay.EA, lay.law)), pa

    def g_rest_L(theta: float) -> float:
        T, pa = tension_at(theta)
        return lay.arm_residual(theta, np.full(n, T), pa, 0.0)[0]

    th = lay.find_arm(g_rest_L, f"at rest with belt.natural_length_m = {L_nat:g} m")
    T, path = tension_at(th)
    return RestState(T, L_nat, path, th)


def layout_steady_state(drive, closure: str = "length", constitutive: str = "ancf", *,
                        centrifugal: bool = True) -> LayoutState:
    """Steady state of any layout by creep theory (module notes).

    Raises
    ------
    GrossSlip
        A slip arc exceeds its wrap on some pulley, or a span goes slack.
    NoTensionerEquilibrium
        The tensioner arm balances nowhere in ``angle_range_rad``.
    AnalyticError
        Unusable drive (the message names the field).
    GeometryError
        The layout has no valid belt path.
    """
    if closure != "length":
        raise AnalyticError("closure: a layout other than a plain two-pulley drive takes only the "
                            "'length' closure (the classical T_tight + T_slack = 2 T0 is a two-pulley rule)")
    if constitutive not in ("ancf", "linear"):
        raise AnalyticError(f"constitutive must be 'ancf' or 'linear', not {constitutive!r}")
    lay = _Layout(drive, constitutive, centrifugal)
    b = drive.belt
    n = lay.n
    T0 = b.initial_tension_N
    rest_theta = None

    # natural length and the belt at rest ----------------------------------
    path = layout_path(drive)  # the layout as written (tensioner at center_m) must be valid
    rest = _rest_state(lay)
    L_nat = rest.natural_length_m
    rest_theta = rest.arm_angle_rad

    # running state --------------------------------------------------------
    def solve_at(path: BeltPath):
        return lay.solve_speeds(path, L_nat)

    tens_state = None
    if lay.t is None:
        try:
            w, tau, st = solve_at(path)
        except _Slack:
            raise SlackSpan(_slackest(lay, path, L_nat)) from None
    else:
        pt = lay.route[lay.t]

        def g_run(theta: float) -> float:
            pa = layout_path(drive, {pt.name: theta})
            w_, _, st_ = solve_at(pa)
            return lay.arm_residual(theta, st_["S"], pa, w_[lay.t])[0]

        theta = lay.find_arm(g_run, "running")
        path = layout_path(drive, {pt.name: theta})
        w, tau, st = solve_at(path)
        res, hub_m = lay.arm_residual(theta, st["S"], path, w[lay.t])
        c = _arm_centre(pt, theta)
        band = _friction_band(lay, g_run, theta, pt.tensioner.friction_torque_Nm)
        tens_state = TensionerState(pulley=pt.name, arm_angle_rad=theta, spring_torque_Nm=lay.spring(theta),
                                    hub_moment_Nm=hub_m, center_m=(float(c[0]), float(c[1])),
                                    rest_arm_angle_rad=rest_theta, rest_tension_N=rest.tension_N,
                                    friction_band_rad=band)

    S, T, lam, alpha = st["S"], st["T"], st["lam"], st["alpha"]

    # gross slip ------------------------------------------------------------
    for i, arc in enumerate(path.arcs):
        if alpha[i] > arc.wrap:
            S_in, S_out = S[(i - 1) % n], S[i]
            R, mu, th = lay.R[i], lay.mu[i], arc.wrap
            cap = R * S_in * ((1.0 - math.exp(-mu * th)) if S_in > S_out else (math.exp(mu * th) - 1.0))
            raise GrossSlip(abs(tau[i]), cap, lay.names[i])

    F = hub_loads(path, S)
    pulleys: dict[str, PulleyState] = {}
    for i, p in enumerate(lay.route):
        th = path.arcs[i].wrap
        a = min(alpha[i], th)
        if p.drive.kind == "speed":
            role = "driver"
        elif p.tensioner is not None:
            role = "tensioner"
        elif p.drive.kind == "free":
            role = "idler"
        else:
            role = "driven"
        pulleys[p.name] = PulleyState(
            name=p.name, role=role, radius_m=float(lay.R[i]), omega_rad_s=float(w[i]),
            torque_Nm=float(tau[i]), mu=float(lay.mu[i]), wrap_rad=th, stick_arc_rad=th - a,
            slip_arc_rad=a, zones=("stick", "slip") if a > 0 else ("stick",),
            T_in_N=float(T[(i - 1) % n]), T_out_N=float(T[i]), S_in_N=float(S[(i - 1) % n]),
            S_out_N=float(S[i]), flux_m_s=float(st["flux"]), centrifugal_k_N=float(st["k"]),
            EA_N=lay.EA, constitutive=constitutive,
        )
    spans = tuple(
        SpanState(from_pulley=lay.names[i], to_pulley=lay.names[(i + 1) % n], tension_N=float(T[i]),
                  S_N=float(S[i]), stretch=float(lam[i]), length_m=sp.length,
                  direction=(float(sp.direction[0]), float(sp.direction[1])))
        for i, sp in enumerate(path.spans)
    )
    return LayoutState(
        closure=closure, constitutive=constitutive, centrifugal=bool(centrifugal),
        T0_N=None if T0 is None else float(T0), natural_length_m=float(L_nat), rest_tension_N=rest.tension_N,
        path_length_m=path.length, flux_m_s=float(st["flux"]), EA_N=lay.EA, rho_A_kg_m=lay.rhoA,
        thickness_m=b.thickness_m, driver=lay.names[lay.d], spans=spans, pulleys=pulleys,
        sides={p.name: p.wrap for p in lay.route},
        hub_load_N={lay.names[i]: (float(F[i, 0]), float(F[i, 1])) for i in range(n)},
        tensioners={} if tens_state is None else {tens_state.pulley: tens_state},
        path=path,
    )


def add_two_pulley_layout_keys(data: dict, drive, ss) -> dict:
    """Add the layout keys (``spans`` in running order, per pulley ``hub_load_N`` and
    ``hub_load_vector_N``) to the JSON dict of a two-pulley :class:`beltdrive.analytic.SteadyState`;
    every key it had stays as it was.  The hub loads use the pulley centres ``center_m``
    (eccentricity ignored, as the two-pulley solution does)."""
    route = drive.route
    a, b = route[0].name, route[1].name
    pa, pb = ss.pulleys[a], ss.pulleys[b]
    data["spans"] = [{"from": a, "to": b, "tension_N": pa.T_out_N},
                     {"from": b, "to": a, "tension_N": pb.T_out_N}]
    path = belt_path([p.center_m for p in route], [p.radius_m for p in route], names=[a, b])
    forward = ss.driver_omega_rad_s >= 0
    # S of the geometric spans (0: a -> b of the forward path, 1: b -> a)
    S_geo = np.array([pa.S_out_N, pb.S_out_N]) if forward else np.array([pb.S_out_N, pa.S_out_N])
    F = hub_loads(path, S_geo)
    for i, name in enumerate((a, b)):
        data["pulleys"][name]["hub_load_N"] = float(math.hypot(*F[i]))
        data["pulleys"][name]["hub_load_vector_N"] = [float(F[i, 0]), float(F[i, 1])]
    return data
