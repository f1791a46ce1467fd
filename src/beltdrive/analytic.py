"""Analytical steady state of an open two-pulley belt drive (creep theory).

This module is independent of the simulator: it reads a drive file (or plain
numbers) and returns the classical creep-theory solution, so that every
simulation can be checked against theory (the paper's Section 4.1).

Assumptions (the paper's list, Section 4.1, plus what this implementation adds)
------------------------------------------------------------------------------
* The motion is steady: pulley speeds, span tensions and belt speeds do not
  change in time; every field is stationary in the lab frame.
* The belt has no bending stiffness (a string); it seats on the pulley at the
  pulley radius R and has no normal (radial) motion relative to the pulley
  ("the normal belt acceleration is zero").  The centripetal acceleration
  v^2/R of the running belt is kept (centrifugal tension) unless
  ``centrifugal=False``.
* The span tensions and speeds are constant along each span; the spans are
  straight (no sag, no transverse vibration) and have the geometric length of
  the common tangent.
* There is no sliding in the stick zone: there the belt speed equals the
  pulley surface speed, so the stretch, the tension and the speed are constant
  and the friction force is zero.  The belt enters each pulley in a stick arc
  and leaves it through a slip arc (classical creep pattern); on the slip arc
  the friction is saturated with the sliding coefficient (``Pulley.friction``).
* Material damping plays no part (steady: no strain rate in the spans and the
  stick arcs).  On the slip arcs the material strain rate is not zero; the
  Kelvin term eta*A*d(eps)/dt this would add (about 1 N for the paper's drive)
  is neglected.
* The pulleys are rigid, centred at ``center_m``; eccentricity is ignored.
  Gravity is ignored.

Constitutive law
----------------
``constitutive="ancf"`` (default) is the law of beltdrive's ANCF belt in the
steady state: Lagrangian (Green) strain with force per unstretched area,
giving the true axial force ``T = EA * lam * (lam**2 - 1) / 2`` at stretch
``lam``.  ``constitutive="linear"`` is the textbook small-strain law
``T = EA * (lam - 1)``.  With the paper's EA = 1e4 N and T ~ 800 N the strain
is ~8 %, so the two laws differ by several percent in the creep.

Steady belt running and creep
-----------------------------
Mass is conserved, so the unstretched (material) length that passes any fixed
point per second, the *flux* ``Phi`` [m/s], is the same everywhere; the belt
speed at a point of stretch ``lam`` is ``v = lam * Phi``.  On the stick arcs
``v = omega R``; so ``Phi = omega1 R1 / lam(T into driver) =
omega2 R2 / lam(T into driven)`` ("into" = the span arriving at that pulley).

Equations solved on the wrap
----------------------------
With ``m = rhoA / lam`` the mass per deformed length and ``ds = R dphi`` the
deformed arc length, the steady momentum balance of the belt on the pulley is
(tangential, normal)::

    dT/ds + f = m v dv/ds = d(m v^2)/ds        (m v = rhoA Phi is constant)
    T/R - p   = m v^2 / R

with ``m v^2 = rhoA * lam * Phi**2``.  Hence, with ``S = T - m v^2``::

    p = S / R,     f = -dS/ds,     and on a slip arc  |f| = mu p  =>
    dS/dphi = +-mu S    =>    S(phi) = S_in * exp(+-mu (phi - phi_stick)),

i.e. Euler-Eytelwein holds *exactly* for ``S = T - m v^2`` even though
``m v^2`` varies with the stretch (the tangential inertia term d(m v^2)/ds is
what makes it exact).  With ``m v^2`` frozen at a constant this is the familiar
``(T_t - m v^2) / (T_s - m v^2) = exp(mu alpha)``.  The tension follows from
``S`` by inverting ``T(lam) - rhoA Phi^2 lam = S`` for ``lam``.  Consequently
the torque each pulley transmits is ``R (S_in - S_out)``, which differs from
``R (T_in - T_out)`` by ``R rhoA Phi^2 (lam_in - lam_out)`` (0.01 N m for the
paper's drive).

Quantities along the wrap are per unit *deformed* length of belt on the pulley
surface (= per unit arc length R dphi of the pulley); multiply by the stretch
for per unit unstretched length.

Signs
-----
* The wrap angle ``phi`` is measured from the belt's arrival point on that
  pulley in the running direction, 0 ... wrap.
* ``friction_force_N_m`` is the friction force on the *belt*, positive along
  the running direction (positive on a driver, negative on a driven pulley).
* ``rel_velocity_m_s`` is belt speed minus pulley surface speed, along the
  running direction (negative on a driver's slip arc, positive on a driven's).
* Torques are signed counterclockwise like the drive file; the driven torque
  is the load profile's final value (e.g. -45 N m), the driver torque is the
  torque the speed drive must supply in the steady state.

Closures for the level of the span tensions
-------------------------------------------
* ``"classical"``: ``T_tight + T_slack = 2 T0``.
* ``"length"``: the unstretched length of the whole loop, integrated over both
  spans and both wraps with their stick/slip distributions,
  ``int ds / lam(T(s))``, equals the belt's natural length.

``T0`` and the natural length are two views of the stationary wrapped belt
(uniform tension, centrifugal absent at rest): ``L_path = lam(T0) L_nat``.
When the drive gives one, the other is derived from it.  With zero torque both
closures give ``T = T0`` on the whole loop.  For a very stiff belt the length
closure tends to ``int T ds = T0 L_path``, which equals the classical closure
only when the wraps carry the mean of the span tensions (no slip arcs and
equal radii); with slip arcs the slip-arc tension is the logarithmic mean of
the span tensions, below their arithmetic mean, and the length closure gives
a larger tension sum.  (The textbook classical closure neglects the wraps.)

Geometry (open belt)
--------------------
``D = |c2 - c1|``, ``beta = asin((R_big - R_small)/D)``, wraps ``pi + 2 beta``
(bigger pulley) and ``pi - 2 beta`` (smaller), span length
``sqrt(D^2 - (R2 - R1)^2)``, path ``L_path = 2 sqrt(D^2 - (R2-R1)^2) + R1 th1
+ R2 th2``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
from scipy.optimize import brentq

from . import geometry
from .profiles import final_value

__all__ = [
    "AnalyticError",
    "GrossSlip",
    "PulleyState",
    "SteadyState",
    "final_value",
    "open_belt_geometry",
    "tension_from_stretch",
    "stretch_from_tension",
    "steady_state",
    "steady_state_from_drive",
    "compare_with_simulation",
    "plot_comparison",
    "add_parser",
    "run_cli",
]

CLOSURES = ("classical", "length")
CONSTITUTIVE = ("ancf", "linear")

_GL_X, _GL_W = np.polynomial.legendre.leggauss(64)


class AnalyticError(ValueError):
    """A drive or a parameter set the analytical solution cannot handle."""


class GrossSlip(AnalyticError):
    """The required torque exceeds what friction on the wraps can carry.

    Attributes: ``required_Nm`` (|driven torque| asked for), ``capacity_Nm``
    (largest |driven torque| with the same closure and belt), ``pulley`` (the
    pulley whose slip arc reaches its whole wrap first).
    """

    def __init__(self, required_Nm: float, capacity_Nm: float, pulley: str | None = None):
        self.required_Nm = float(required_Nm)
        self.capacity_Nm = float(capacity_Nm)
        self.pulley = pulley
        where = f" (pulley '{pulley}' slips on its whole wrap)" if pulley else ""
        super().__init__(
            f"gross slip: required torque {self.required_Nm:.4g} N m exceeds capacity "
            f"{self.capacity_Nm:.4g} N m{where}"
        )


# --------------------------------------------------------------------------- material law
def tension_from_stretch(lam, EA: float, constitutive: str = "ancf"):
    """True axial force at stretch ``lam``: ancf ``EA lam (lam^2-1)/2``, linear ``EA (lam-1)``."""
    lam = np.asarray(lam, dtype=float)
    if constitutive == "ancf":
        return geometry.tension_from_stretch(EA, lam)
    if constitutive == "linear":
        return EA * (lam - 1.0)
    raise AnalyticError(f"constitutive must be one of {CONSTITUTIVE}, not {constitutive!r}")


def _stretch_from_S(S, EA: float, k: float, constitutive: str):
    """Solve ``T(lam) - k lam = S`` for lam (the branch with dT/dlam > k); S >= 0 expected."""
    S = np.asarray(S, dtype=float)
    if constitutive == "linear":
        if EA <= k:
            raise AnalyticError("belt speed reaches the longitudinal wave speed (EA <= rhoA Phi^2)")
        return (EA + S) / (EA - k)
    if constitutive != "ancf":
        raise AnalyticError(f"constitutive must be one of {CONSTITUTIVE}, not {constitutive!r}")
    # lam^3 - (1 + a) lam - b = 0, a = 2k/EA, b = 2S/EA.  lam0 = r + |b| with
    # r = sqrt(1 + a) lies right of the root (g(lam0) = b[(r+b)(2r+b) - 1] >= 0
    # for b >= 0), and Newton converges monotonically there (g is convex).
    a = 2.0 * k / EA
    b = 2.0 * S / EA
    r = math.sqrt(1.0 + a)
    lam = r + np.abs(b)
    for _ in range(100):
        g = lam ** 3 - (1.0 + a) * lam - b
        dg = 3.0 * lam ** 2 - (1.0 + a)
        step = g / dg
        lam = lam - step
        if np.all(np.abs(step) <= 1e-15 * lam):
            break
    if np.any(3.0 * lam ** 2 - 1.0 <= a):
        raise AnalyticError("belt speed reaches the longitudinal wave speed")
    return lam


def stretch_from_tension(T, EA: float, constitutive: str = "ancf"):
    """Inverse of :func:`tension_from_stretch` (T >= 0 expected)."""
    return _stretch_from_S(T, EA, 0.0, constitutive)


# --------------------------------------------------------------------------- geometry
def open_belt_geometry(R1: float, R2: float, D: float) -> dict:
    """Open-belt geometry: wraps, span length, path length (see the module notes)."""
    if not (R1 > 0 and R2 > 0 and D > 0):
        raise AnalyticError("radii and centre distance must be positive")
    if D <= abs(R2 - R1):
        raise AnalyticError("centre distance must exceed the difference of the radii")
    beta = math.asin(abs(R2 - R1) / D)
    th1 = math.pi - 2.0 * beta if R1 < R2 else math.pi + 2.0 * beta
    th2 = 2.0 * math.pi - th1
    span = math.sqrt(D * D - (R2 - R1) ** 2)
    return {
        "beta_rad": beta,
        "wrap1_rad": th1,
        "wrap2_rad": th2,
        "span_m": span,
        "path_m": 2.0 * span + R1 * th1 + R2 * th2,
    }


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class PulleyState:
    """Steady state on one pulley.

    ``phi`` is the wrap angle from the belt's arrival point in the running
    direction.  The stick arc is ``[0, stick_arc_rad]``, the slip arc
    ``[stick_arc_rad, wrap_rad]``.  ``T_in_N``/``T_out_N`` are the tensions of
    the arriving/leaving spans.  Use :meth:`evaluate` for values at any angles
    or the properties (``phi_rad``, ``tension_N``, ...) for a default grid.
    """

    name: str
    role: str  # "driver" or "driven"
    radius_m: float
    omega_rad_s: float
    torque_Nm: float
    mu: float
    wrap_rad: float
    stick_arc_rad: float
    slip_arc_rad: float
    zones: tuple[str, ...]
    T_in_N: float
    T_out_N: float
    S_in_N: float
    S_out_N: float
    flux_m_s: float
    centrifugal_k_N: float  # rhoA Phi^2; the centrifugal term is k * lam
    EA_N: float
    constitutive: str

    def evaluate(self, phi_rad) -> dict[str, np.ndarray]:
        """Distributions at the wrap angles ``phi_rad`` (0 ... wrap, clipped).

        At the stick/slip boundary itself the stick values are returned.
        Keys: phi_rad, tension_N, stretch, centrifugal_N (m v^2),
        normal_force_N_m, friction_force_N_m, rel_velocity_m_s, belt_speed_m_s
        (speeds in the running direction; see the module notes for signs).
        """
        phi = np.clip(np.asarray(phi_rad, dtype=float), 0.0, self.wrap_rad)
        sigma = 0.0 if self.S_out_N == self.S_in_N else math.copysign(1.0, self.S_out_N - self.S_in_N)
        slip = phi > self.stick_arc_rad
        S = np.where(slip, self.S_in_N * np.exp(sigma * self.mu * (phi - self.stick_arc_rad)), self.S_in_N)
        lam = _stretch_from_S(S, self.EA_N, self.centrifugal_k_N, self.constitutive)
        T = tension_from_stretch(lam, self.EA_N, self.constitutive)
        p = S / self.radius_m
        f = np.where(slip, -sigma * self.mu * p, 0.0)
        v = lam * self.flux_m_s
        vp = abs(self.omega_rad_s) * self.radius_m
        rel = np.where(slip, v - vp, 0.0)
        return {
            "phi_rad": phi,
            "tension_N": T,
            "stretch": lam,
            "centrifugal_N": self.centrifugal_k_N * lam,
            "normal_force_N_m": p,
            "friction_force_N_m": f,
            "rel_velocity_m_s": rel,
            "belt_speed_m_s": v,
        }

    def arc_means(self, a_rad, b_rad) -> dict[str, np.ndarray]:
        """The mean normal and friction force per unit length [N/m] over the arcs of wrap
        ``[a_rad, b_rad]`` (arrays; each clipped to the wrap, a < b): what a contact point that
        stands for that arc of belt carries in creep theory (docs/stick_zone_friction.md,
        item 16).  Exact: p = S/R, with S constant on the stick arc and
        S_in exp(sigma mu (phi - phi_s)) on the slip arc, and f = -sigma mu p there.
        Keys: normal_force_N_m, friction_force_N_m (NaN for an arc off the wrap)."""
        a = np.clip(np.asarray(a_rad, dtype=float), 0.0, self.wrap_rad)
        b = np.clip(np.asarray(b_rad, dtype=float), 0.0, self.wrap_rad)
        width = b - a
        sigma = 0.0 if self.S_out_N == self.S_in_N else math.copysign(1.0, self.S_out_N - self.S_in_N)
        phi_s = self.stick_arc_rad
        stick = np.clip(np.minimum(b, phi_s) - a, 0.0, None)
        lo = np.maximum(a, phi_s) - phi_s
        hi = np.maximum(b, phi_s) - phi_s
        k = sigma * self.mu
        slip = (np.exp(k * hi) - np.exp(k * lo)) / k if k != 0.0 else hi - lo  # integral of S / S_in
        with np.errstate(invalid="ignore", divide="ignore"):
            p = self.S_in_N / self.radius_m * (stick + slip) / width
            f = -sigma * self.mu * self.S_in_N / self.radius_m * slip / width
        return {"normal_force_N_m": np.where(width > 0, p, np.nan),
                "friction_force_N_m": np.where(width > 0, f, np.nan)}

    def grid(self, n: int = 721) -> dict[str, np.ndarray]:
        """:meth:`evaluate` on ``n`` equidistant angles plus the stick/slip
        boundary twice (stick value, then slip value), so that the jump of the
        friction force is resolved exactly (for plots and trapezoid rules)."""
        phi = np.linspace(0.0, self.wrap_rad, n)
        out = self.evaluate(phi)
        b = self.stick_arc_rad
        if self.slip_arc_rad > 0.0 and b > 0.0:
            i = int(np.searchsorted(phi, b, side="right"))
            edge = self.evaluate(np.array([b, b]))
            sigma = math.copysign(1.0, self.S_out_N - self.S_in_N)
            edge["friction_force_N_m"][1] = -sigma * self.mu * self.S_in_N / self.radius_m
            for key in out:
                out[key] = np.concatenate([out[key][:i], edge[key], out[key][i:]])
        return out

    @property
    def phi_rad(self) -> np.ndarray:
        return self.grid()["phi_rad"]

    @property
    def tension_N(self) -> np.ndarray:
        return self.grid()["tension_N"]

    @property
    def normal_force_N_m(self) -> np.ndarray:
        return self.grid()["normal_force_N_m"]

    @property
    def friction_force_N_m(self) -> np.ndarray:
        return self.grid()["friction_force_N_m"]

    @property
    def rel_velocity_m_s(self) -> np.ndarray:
        return self.grid()["rel_velocity_m_s"]


def pulley_json(p: "PulleyState") -> dict:
    """The ``--json`` keys of one pulley's steady state."""
    return {
        "role": p.role,
        "radius_m": p.radius_m,
        "omega_rad_s": p.omega_rad_s,
        "torque_Nm": p.torque_Nm,
        "mu": p.mu,
        "wrap_deg": math.degrees(p.wrap_rad),
        "stick_arc_deg": math.degrees(p.stick_arc_rad),
        "slip_arc_deg": math.degrees(p.slip_arc_rad),
        "zones": list(p.zones),
        "arrival_tension_N": p.T_in_N,
        "exit_tension_N": p.T_out_N,
    }


@dataclass(frozen=True)
class SteadyState:
    """The analytical steady state; see the module notes for assumptions and signs.

    ``tight_span`` says which span is tight, by running direction:
    ``"driven->driver"`` (the span arriving at the driver; the usual case, the
    driver pulls) or ``"driver->driven"`` (the driven pulley drives).
    ``flux_m_s`` is the unstretched length passing per second.
    ``capacity_Nm`` is the largest |driven torque| this belt carries without
    gross slip under the same closure.
    """

    closure: str
    constitutive: str
    centrifugal: bool
    tight_N: float
    slack_N: float
    tight_span: str
    driver_omega_rad_s: float
    driven_omega_rad_s: float
    speed_loss_rad_s: float
    driver_torque_Nm: float
    driven_torque_Nm: float
    flux_m_s: float
    T0_N: float
    natural_length_m: float
    path_length_m: float
    span_length_m: float
    center_distance_m: float
    EA_N: float
    rho_A_kg_m: float
    capacity_Nm: float
    pulleys: dict[str, PulleyState] = field(default_factory=dict)

    @property
    def tension_sum_N(self) -> float:
        return self.tight_N + self.slack_N

    @property
    def driver(self) -> PulleyState:
        return next(p for p in self.pulleys.values() if p.role == "driver")

    @property
    def driven(self) -> PulleyState:
        return next(p for p in self.pulleys.values() if p.role == "driven")

    def to_json_dict(self) -> dict:
        return {
            "closure": self.closure,
            "constitutive": self.constitutive,
            "centrifugal": self.centrifugal,
            "tight_N": self.tight_N,
            "slack_N": self.slack_N,
            "tension_sum_N": self.tension_sum_N,
            "tight_span": self.tight_span,
            "T0_N": self.T0_N,
            "natural_length_m": self.natural_length_m,
            "path_length_m": self.path_length_m,
            "driver_omega_rad_s": self.driver_omega_rad_s,
            "driven_omega_rad_s": self.driven_omega_rad_s,
            "speed_loss_rad_s": self.speed_loss_rad_s,
            "driver_torque_Nm": self.driver_torque_Nm,
            "driven_torque_Nm": self.driven_torque_Nm,
            "capacity_Nm": self.capacity_Nm,
            "flux_m_s": self.flux_m_s,
            "EA_N": self.EA_N,
            "rho_A_kg_m": self.rho_A_kg_m,
            "pulleys": {name: pulley_json(p) for name, p in self.pulleys.items()},
        }


# --------------------------------------------------------------------------- the solution
@dataclass
class _Core:
    """One solution of the creep equations for a given torque (no gross-slip check)."""

    S_B: float  # span arriving at the driver (driven -> driver)
    S_A: float  # span arriving at the driven (driver -> driven)
    lam_B: float
    lam_A: float
    T_B: float
    T_A: float
    phi_flux: float
    k: float
    alpha1: float
    alpha2: float


class _Problem:
    def __init__(self, R1, R2, th1, th2, span, EA, rhoA, mu1, mu2, w, tau, constitutive, centrifugal):
        self.R1, self.R2, self.th1, self.th2, self.span = R1, R2, th1, th2, span
        self.EA, self.rhoA, self.mu1, self.mu2 = EA, rhoA, mu1, mu2
        self.w = w  # |omega1|
        self.tau = tau  # driven torque in the frame where the driver runs forward
        self.law = constitutive
        self.C = (rhoA * (w * R1) ** 2) if centrifugal else 0.0  # rhoA (omega R1)^2

    def T(self, lam):
        return float(tension_from_stretch(lam, self.EA, self.law))

    def core(self, S_B: float, tau: float | None = None) -> _Core:
        tau = self.tau if tau is None else tau
        C = self.C
        # S_B = T(lam_B) - C / lam_B  (k = C / lam_B^2, centrifugal k lam_B)
        if C == 0.0:
            lam_B = float(_stretch_from_S(S_B, self.EA, 0.0, self.law))
        else:
            h = lambda lam: self.T(lam) - C / lam - S_B
            hi = 1.0 + max(S_B, 0.0) / self.EA + 1e-3
            while h(hi) < 0:
                hi = 1.0 + 2.0 * (hi - 1.0)
            # h(1) = -C - S_B < 0 for S_B >= 0 (T <= 0 for lam <= 1, so no root below 1)
            lam_B = brentq(h, 1.0, hi, xtol=1e-15, rtol=1e-15, maxiter=200)
        phi_flux = self.w * self.R1 / lam_B
        k = C / lam_B ** 2
        S_A = S_B + tau / self.R2
        lam_A = float(_stretch_from_S(max(S_A, 0.0), self.EA, k, self.law))
        T_B = self.T(lam_B)
        T_A = self.T(lam_A)
        if S_A > 0 and S_B > 0:
            ratio = abs(math.log(S_B / S_A))
            a1, a2 = ratio / self.mu1 if self.mu1 > 0 else math.inf, ratio / self.mu2 if self.mu2 > 0 else math.inf
            if ratio == 0.0:
                a1 = a2 = 0.0
        else:
            a1 = a2 = math.inf
        return _Core(S_B, S_A, lam_B, lam_A, T_B, T_A, phi_flux, k, a1, a2)

    def wrap_unstretched(self, R, th, alpha, S_in, S_out, lam_in, k, mu) -> float:
        if alpha == 0.0:
            return R * th / lam_in
        sigma = math.copysign(1.0, S_out - S_in)
        x = 0.5 * alpha * (_GL_X + 1.0)
        S = S_in * np.exp(sigma * mu * x)
        lam = _stretch_from_S(S, self.EA, k, self.law)
        return R * ((th - alpha) / lam_in + 0.5 * alpha * float(np.dot(_GL_W, 1.0 / lam)))

    def unstretched_length(self, c: _Core) -> float:
        # driver: arrival span B, exit span A; driven: arrival A, exit B
        L = self.span / c.lam_A + self.span / c.lam_B
        L += self.wrap_unstretched(self.R1, self.th1, c.alpha1, c.S_B, c.S_A, c.lam_B, c.k, self.mu1)
        L += self.wrap_unstretched(self.R2, self.th2, c.alpha2, c.S_A, c.S_B, c.lam_A, c.k, self.mu2)
        return L


def _solve_level(pb: _Problem, closure: str, T0: float, L_nat: float, tau: float) -> _Core | None:
    """Find the tension level for torque ``tau``; None if no solution keeps both spans in contact."""
    S_min = max(0.0, -tau / pb.R2)
    scale = max(abs(T0), abs(tau) / pb.R2, 1.0)
    S_lo = S_min + 1e-9 * scale

    if closure == "classical":
        res = lambda S: (lambda c: c.T_A + c.T_B - 2.0 * T0)(pb.core(S, tau))
        sign_feasible = -1.0  # residual must be negative at the low end
    else:
        res = lambda S: (lambda c: L_nat - pb.unstretched_length(c))(pb.core(S, tau))
        sign_feasible = -1.0  # too low tension: belt too long, L_nat - L_un < 0

    r_lo = res(S_lo)
    if r_lo * sign_feasible <= 0:
        return None
    S_hi = S_min + 2.0 * scale
    for _ in range(200):
        if res(S_hi) * sign_feasible < 0:
            break
        S_hi = S_min + 2.0 * (S_hi - S_min)
    else:  # pragma: no cover - would need an absurd belt
        raise AnalyticError("could not bracket the span tensions")
    S_B = brentq(res, S_lo, S_hi, xtol=1e-13 * scale, rtol=1e-15, maxiter=300)
    return pb.core(S_B, tau)


def _overload(pb: _Problem, c: _Core | None) -> float:
    """max over pulleys of slip arc / wrap, minus 1 (>0: gross slip)."""
    if c is None:
        return 1e3
    return max(c.alpha1 / pb.th1, c.alpha2 / pb.th2) - 1.0


def _capacity(pb: _Problem, closure: str, T0: float, L_nat: float, sign: float, upper: float | None) -> float:
    """Largest |driven torque| (with the given sign) that the wraps carry."""
    h = lambda t: min(_overload(pb, _solve_level(pb, closure, T0, L_nat, sign * t)), 1e3)
    if upper is None or h(upper) <= 0:
        upper = max(upper or 0.0, pb.R2 * max(T0, 1.0))
        for _ in range(80):
            if h(upper) > 0:
                break
            upper *= 2.0
    return brentq(h, 0.0, upper, xtol=1e-10 * upper, rtol=1e-13, maxiter=300)


def steady_state(
    R1: float,
    R2: float,
    center_distance: float,
    EA: float,
    rho_A: float,
    mu1: float,
    mu2: float,
    omega1: float,
    load_torque: float,
    T0: float | None = None,
    natural_length: float | None = None,
    closure: str = "length",
    constitutive: str = "ancf",
    names: tuple[str, str] = ("driver", "driven"),
    *,
    centrifugal: bool = True,
) -> SteadyState:
    """Steady state of an open two-pulley drive by creep theory.

    Parameters
    ----------
    R1, R2 : radii of the driver (speed prescribed) and the driven pulley [m].
    center_distance : distance between the pulley centres [m].
    EA : axial stiffness [N];  rho_A : mass per unstretched length [kg/m].
    mu1, mu2 : sliding friction coefficients on driver / driven.
    omega1 : driver speed [rad/s] (ccw positive; the belt runs forward for > 0).
    load_torque : external torque on the driven pulley [N m], ccw positive;
        a load opposing forward running is negative.
    T0 / natural_length : exactly one: the tension of the stationary wrapped
        belt or the belt's unstretched length.
    closure : "length" (conserved unstretched length) or "classical"
        (T_tight + T_slack = 2 T0).
    constitutive : "ancf" (beltdrive's belt, default) or "linear".
    names : pulley names (driver, driven) for ``SteadyState.pulleys``.
    centrifugal : include the centrifugal term m v^2 (default True).

    Raises
    ------
    GrossSlip
        The torque exceeds the friction capacity (a slip arc would exceed its
        wrap, or the slack span would lose contact).
    AnalyticError
        Inconsistent input.
    """
    if closure not in CLOSURES:
        raise AnalyticError(f"closure must be one of {CLOSURES}, not {closure!r}")
    if constitutive not in CONSTITUTIVE:
        raise AnalyticError(f"constitutive must be one of {CONSTITUTIVE}, not {constitutive!r}")
    if (T0 is None) == (natural_length is None):
        raise AnalyticError("give exactly one of T0 and natural_length")
    if not (EA > 0 and rho_A >= 0 and mu1 >= 0 and mu2 >= 0):
        raise AnalyticError("EA must be positive; rho_A and the friction coefficients non-negative")
    geo = open_belt_geometry(R1, R2, center_distance)
    L_path = geo["path_m"]
    if T0 is None:
        lam0 = L_path / natural_length
        T0 = float(tension_from_stretch(lam0, EA, constitutive))
        L_nat = float(natural_length)
        if lam0 <= 1.0:
            raise AnalyticError(
                f"natural_length {natural_length} m is not shorter than the belt path {L_path:.6g} m: no tension"
            )
    else:
        T0 = float(T0)
        if T0 <= 0:
            raise AnalyticError("the initial tension must be positive for a belt in contact")
        L_nat = L_path / float(stretch_from_tension(T0, EA, constitutive))

    # Mirror a backwards-running drive so that the belt runs forward.
    sgn = 1.0 if omega1 >= 0 else -1.0
    tau = sgn * float(load_torque)
    pb = _Problem(R1, R2, geo["wrap1_rad"], geo["wrap2_rad"], geo["span_m"], EA, rho_A, mu1, mu2,
                  abs(omega1), tau, constitutive, centrifugal)

    c = _solve_level(pb, closure, T0, L_nat, tau)
    torque_sign = -1.0 if tau < 0 else 1.0
    if c is None or _overload(pb, c) > 0:
        cap = _capacity(pb, closure, T0, L_nat, torque_sign, abs(tau))
        cc = _solve_level(pb, closure, T0, L_nat, torque_sign * cap * 0.999999)
        limiting = None
        if cc is not None:
            limiting = names[0] if cc.alpha1 / pb.th1 >= cc.alpha2 / pb.th2 else names[1]
        raise GrossSlip(abs(load_torque), cap, limiting)
    cap = _capacity(pb, closure, T0, L_nat, torque_sign, None)

    # speeds (mirrored frame, running forward)
    w1 = abs(omega1)
    w2 = c.phi_flux * c.lam_A / R2
    driver_torque = R1 * (c.S_B - c.S_A)  # = -tau R1/R2
    k = c.k

    def pulley(name, role, R, w, torque, mu, th, alpha, S_in, S_out, T_in, T_out):
        alpha = min(alpha, th)
        return PulleyState(
            name=name, role=role, radius_m=R, omega_rad_s=sgn * w, torque_Nm=sgn * torque, mu=mu,
            wrap_rad=th, stick_arc_rad=th - alpha, slip_arc_rad=alpha,
            zones=("stick", "slip") if alpha > 0 else ("stick",),
            T_in_N=T_in, T_out_N=T_out, S_in_N=S_in, S_out_N=S_out, flux_m_s=c.phi_flux,
            centrifugal_k_N=k, EA_N=EA, constitutive=constitutive,
        )

    p1 = pulley(names[0], "driver", R1, w1, driver_torque, mu1, pb.th1, c.alpha1, c.S_B, c.S_A, c.T_B, c.T_A)
    p2 = pulley(names[1], "driven", R2, w2, tau, mu2, pb.th2, c.alpha2, c.S_A, c.S_B, c.T_A, c.T_B)
    tight_B = c.S_B >= c.S_A
    omega2 = sgn * w2
    return SteadyState(
        closure=closure,
        constitutive=constitutive,
        centrifugal=bool(centrifugal),
        tight_N=max(c.T_A, c.T_B),
        slack_N=min(c.T_A, c.T_B),
        tight_span="driven->driver" if tight_B else "driver->driven",
        driver_omega_rad_s=float(omega1),
        driven_omega_rad_s=omega2,
        speed_loss_rad_s=float(omega1) * R1 / R2 - omega2,
        driver_torque_Nm=sgn * driver_torque,
        driven_torque_Nm=float(load_torque),
        flux_m_s=sgn * c.phi_flux,
        T0_N=T0,
        natural_length_m=L_nat,
        path_length_m=L_path,
        span_length_m=geo["span_m"],
        center_distance_m=float(center_distance),
        EA_N=float(EA),
        rho_A_kg_m=float(rho_A),
        capacity_Nm=cap,
        pulleys={names[0]: p1, names[1]: p2},
    )


def _drive_roles(drive) -> tuple[int, int]:
    """Indices (driver, driven) in drive.pulleys; AnalyticError if not a two-pulley speed/torque drive."""
    if len(drive.pulleys) != 2:
        raise AnalyticError(
            f"the analytical solution needs exactly two pulleys; drive '{drive.name}' has {len(drive.pulleys)}"
        )
    kinds = [p.drive.kind for p in drive.pulleys]
    if sorted(kinds) != ["speed", "torque"]:
        raise AnalyticError(
            "the analytical solution needs one pulley with drive.kind = 'speed' (driver) and one with "
            f"drive.kind = 'torque' (driven); got {kinds}"
        )
    i = kinds.index("speed")
    return i, 1 - i


def steady_state_from_drive(drive, closure: str = "length", constitutive: str = "ancf", *,
                            centrifugal: bool = True) -> SteadyState:
    """:func:`steady_state` for a :class:`beltdrive.model.Drive` (the file ``run`` reads).

    EA = E A, rhoA = rho A, the radii those of the belt's centreline
    (:meth:`Drive.centreline_radius_m`, radius + thickness / 2, where the contact acts in the
    simulation), mu = ``Pulley.friction`` (sliding) times the groove's wedge factor (as the
    simulation's contact takes it), speeds and torques = the profiles' final values
    (:func:`final_value`), T0 or the natural length from ``[belt]``.  Eccentricity, damping,
    bending stiffness, gravity and ``belt.initial_speed_m_s`` are ignored
    (:func:`beltdrive.layout_steady.steady_state_of` takes bending and bearing damping in).
    """
    i1, i2 = _drive_roles(drive)
    p1, p2 = drive.pulleys[i1], drive.pulleys[i2]
    b = drive.belt
    D = math.hypot(p2.center_m[0] - p1.center_m[0], p2.center_m[1] - p1.center_m[1])
    return steady_state(
        R1=drive.centreline_radius_m(p1), R2=drive.centreline_radius_m(p2), center_distance=D,
        EA=b.youngs_modulus_Pa * b.area_m2, rho_A=b.density_kg_m3 * b.area_m2,
        mu1=p1.mu_sliding * p1.wedge_factor, mu2=p2.mu_sliding * p2.wedge_factor,
        omega1=final_value(p1.drive.profile), load_torque=final_value(p2.drive.profile),
        T0=b.initial_tension_N, natural_length=b.natural_length_m,
        closure=closure, constitutive=constitutive, names=(p1.name, p2.name), centrifugal=centrifugal,
    )


# --------------------------------------------------------------------------- simulation comparison
def compare_with_simulation(results, drive, pulley: str, window: tuple[float, float] | None = None,
                            closure: str = "length", constitutive: str = "ancf", n: int = 721) -> dict:
    """Simulation contact samples on one pulley beside the analytical curves.

    ``results``: an xarray Dataset or a path to ``results.nc`` with, on dims
    (time, cp): ``contact_pulley`` (index into ``drive.pulleys``, -1 = none),
    ``contact_wrap_angle_rad`` (from the arrival point, running direction),
    ``contact_set`` (0 open, 1 impact, 2 sliding, 3 sticking), ``f_N_N_m``,
    ``f_T_N_m``, ``gT_dot_m_s``; coordinate ``time`` [s].  Assumed signs
    (those of this module): ``f_T`` is the friction force on the belt along the
    running direction, ``gT_dot`` the belt velocity minus the pulley surface
    velocity along the running direction; forces per unit length.

    ``window``: [t0, t1] of the samples (default ``drive.window``).

    Returns a dict: "pulley", "window_s", "simulation" {angle_deg, f_N_N_m,
    f_T_N_m, gT_dot_m_s, time_s, contact_set} (1-D arrays, only samples on
    that pulley), "analytic" {angle_deg, normal_force_N_m,
    friction_force_N_m, rel_velocity_m_s, tension_N}, "wrap_deg",
    "stick_arc_deg", "slip_arc_deg", and "steady_state" (the SteadyState).
    """
    import xarray as xr

    if not isinstance(results, xr.Dataset):
        results = xr.load_dataset(Path(results))
    names = [p.name for p in drive.pulleys]
    if pulley not in names:
        raise AnalyticError(f"no pulley named {pulley!r}; the drive has {names}")
    idx = names.index(pulley)
    ss = steady_state_from_drive(drive, closure=closure, constitutive=constitutive)
    ps = ss.pulleys[pulley]
    t0, t1 = drive.window if window is None else window
    ds = results.sel(time=slice(t0, t1))

    cpul = np.asarray(ds["contact_pulley"].values)
    mask = cpul == idx
    ang = np.asarray(ds["contact_wrap_angle_rad"].values, dtype=float)
    mask &= np.isfinite(ang)
    time = np.broadcast_to(np.asarray(ds["time"].values, dtype=float)[:, None], cpul.shape)
    sim = {
        "angle_deg": np.degrees(ang[mask]),
        "f_N_N_m": np.asarray(ds["f_N_N_m"].values, dtype=float)[mask],
        "f_T_N_m": np.asarray(ds["f_T_N_m"].values, dtype=float)[mask],
        "gT_dot_m_s": np.asarray(ds["gT_dot_m_s"].values, dtype=float)[mask],
        "time_s": time[mask],
    }
    if "contact_set" in ds:
        sim["contact_set"] = np.asarray(ds["contact_set"].values)[mask]
    g = ps.grid(n)
    ana = {
        "angle_deg": np.degrees(g["phi_rad"]),
        "normal_force_N_m": g["normal_force_N_m"],
        "friction_force_N_m": g["friction_force_N_m"],
        "rel_velocity_m_s": g["rel_velocity_m_s"],
        "tension_N": g["tension_N"],
    }
    return {
        "pulley": pulley,
        "window_s": (float(t0), float(t1)),
        "simulation": sim,
        "analytic": ana,
        "wrap_deg": math.degrees(ps.wrap_rad),
        "stick_arc_deg": math.degrees(ps.stick_arc_rad),
        "slip_arc_deg": math.degrees(ps.slip_arc_rad),
        "steady_state": ss,
    }


def plot_comparison(cmp: Mapping, path) -> Path:
    """Plot :func:`compare_with_simulation` output (f_N, f_T, gT_dot vs wrap angle) to ``path``.

    Needs matplotlib (imported here; ImportError if it is not installed).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sim, ana = cmp["simulation"], cmp["analytic"]
    fig, axes = plt.subplots(3, 1, figsize=(6.5, 8.0), sharex=True)
    rows = [
        ("f_N_N_m", "normal_force_N_m", "normal force [N/m]"),
        ("f_T_N_m", "friction_force_N_m", "friction force [N/m]"),
        ("gT_dot_m_s", "rel_velocity_m_s", "rel. tangential velocity [m/s]"),
    ]
    for ax, (ks, ka, label) in zip(axes, rows):
        ax.plot(sim["angle_deg"], sim[ks], ".", ms=2, alpha=0.4, label="simulation")
        ax.plot(ana["angle_deg"], ana[ka], "k-.", lw=1.2, label="analytical")
        ax.axvline(cmp["stick_arc_deg"], color="0.6", lw=0.8, ls=":")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(f"pulley '{cmp['pulley']}', t in [{cmp['window_s'][0]:g}, {cmp['window_s'][1]:g}] s")
    axes[-1].set_xlabel("wrap angle from arrival point [deg]")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- CLI
def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``analytic`` sub-command on an argparse subparsers object."""
    p = subparsers.add_parser(
        "analytic",
        help="analytical steady state (creep theory) of any layout",
        description=(
            "Print the creep-theory steady state of a drive: span tensions, stick and slip arcs, driven "
            "speeds, speed loss and driver torque; for a layout other than a plain two-pulley drive "
            "(more pulleys, back-side wraps, a tensioner arm, speed-dependent loads, bearing damping, "
            "groove angles, a belt thickness) also every span's tension, the hub loads and the "
            "tensioner's arm angle. Reads the same drive file as 'run'; the driver is the pulley with "
            "drive.kind = 'speed'; speeds and torques are the profiles' final values. Exit status 2 "
            "for an unusable drive or layout, 3 for gross slip."
        ),
    )
    p.add_argument("drive", metavar="DRIVE", help="drive file (TOML)")
    p.add_argument(
        "--closure", choices=CLOSURES, default="length",
        help="how the level of the span tensions is fixed: 'length' = conserved unstretched belt length "
             "(default), 'classical' = T_tight + T_slack = 2 T0",
    )
    p.add_argument(
        "--constitutive", choices=CONSTITUTIVE, default="ancf",
        help="belt law: 'ancf' = T = EA lam (lam^2-1)/2 as in the simulator (default), "
             "'linear' = T = EA (lam-1)",
    )
    p.add_argument("--no-bending", action="store_true",
                   help="a layout: leave the belt's bending stiffness out (straight spans tangent to the "
                        "pulleys); the two-pulley solution has none anyway")
    p.add_argument("--no-centrifugal", action="store_true",
                   help="leave out the centrifugal term m v^2 (default: included)")
    p.add_argument("--json", metavar="FILE", default=None, help="also write the results as JSON to FILE")
    p.add_argument("--plot", metavar="PNG", default=None,
                   help="also draw the layout (pulleys, belt path, span tensions) to PNG")
    p.set_defaults(func=run_cli)
    return p


def format_table(ss: SteadyState, title: str = "") -> str:
    """A fixed-width text table of a steady state."""
    L = []
    L.append(f"analytical steady state{': ' + title if title else ''}")
    L.append(f"  closure {ss.closure}, constitutive {ss.constitutive}, "
             f"centrifugal {'on' if ss.centrifugal else 'off'}")
    rows = [
        ("initial tension T0", ss.T0_N, "N"),
        ("natural length", ss.natural_length_m, "m"),
        ("belt path length", ss.path_length_m, "m"),
        ("tight span tension", ss.tight_N, "N"),
        ("slack span tension", ss.slack_N, "N"),
        ("tension sum", ss.tension_sum_N, "N"),
        ("driver speed", ss.driver_omega_rad_s, "rad/s"),
        ("driven speed", ss.driven_omega_rad_s, "rad/s"),
        ("speed loss", ss.speed_loss_rad_s, "rad/s"),
        ("driver torque", ss.driver_torque_Nm, "N m"),
        ("driven torque", ss.driven_torque_Nm, "N m"),
        ("torque capacity |driven|", ss.capacity_Nm, "N m"),
    ]
    for label, val, unit in rows:
        L.append(f"  {label:<26s}{val:>14.6g} {unit}")
    L.append(f"  tight span runs {ss.tight_span}")
    L.append("")
    hdr = f"  {'pulley':<12s}{'role':<8s}{'R [m]':>9s}{'wrap':>9s}{'stick':>9s}{'slip':>9s}  {'zones':<12s}" \
          f"{'omega':>10s}{'torque':>10s}"
    L.append(hdr)
    L.append(f"  {'':<12s}{'':<8s}{'':>9s}{'[deg]':>9s}{'[deg]':>9s}{'[deg]':>9s}  {'':<12s}"
             f"{'[rad/s]':>10s}{'[N m]':>10s}")
    for name, p in ss.pulleys.items():
        L.append(
            f"  {name[:12]:<12s}{p.role:<8s}{p.radius_m:>9.5g}{math.degrees(p.wrap_rad):>9.2f}"
            f"{math.degrees(p.stick_arc_rad):>9.2f}{math.degrees(p.slip_arc_rad):>9.2f}  "
            f"{'/'.join(p.zones):<12s}{p.omega_rad_s:>10.4f}{p.torque_Nm:>10.3f}"
        )
    return "\n".join(L)


def run_cli(args: argparse.Namespace) -> int:
    """Run ``beltdrive analytic``; returns the exit status (0 ok, 2 unusable drive, 3 gross slip)."""
    from beltdrive.geometry import GeometryError
    from beltdrive.model import DriveFileError, load_drive
    from beltdrive import layout_steady as lsm

    closure = getattr(args, "closure", "length")
    drive = None
    try:
        drive = load_drive(args.drive)
        ss = lsm.steady_state_of(drive, closure=closure, constitutive=getattr(args, "constitutive", "ancf"),
                                 centrifugal=not getattr(args, "no_centrifugal", False),
                                 bending=not getattr(args, "no_bending", False))
    except GrossSlip as exc:  # the message names the pulley that slips on its whole wrap
        print(str(exc), file=sys.stderr)
        return 3
    except GeometryError as exc:
        field_ = "belt.route" if drive is not None and drive.belt.route is not None else "pulleys"
        print(f"error: {args.drive}: {field_}: {exc}", file=sys.stderr)
        return 2
    except (DriveFileError, AnalyticError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if isinstance(ss, SteadyState):
        print(format_table(ss, drive.name))
        data = ss.to_json_dict()
        lsm.add_two_pulley_layout_keys(data, drive, ss)
        path = None
    else:
        print(lsm.format_layout_table(ss, drive.name))
        data = ss.to_json_dict()
        path = ss.path
    if getattr(args, "json", None):
        try:
            Path(args.json).write_text(json.dumps(data, indent=2) + "\n")
        except OSError as exc:
            print(f"error: cannot write {args.json} ({exc.strerror})", file=sys.stderr)
            return 2
    if getattr(args, "plot", None):
        from beltdrive.layout_plot import draw_layout

        try:
            draw_layout(drive, args.plot, path=path, spans=data["spans"])
        except OSError as exc:
            print(f"error: cannot write {args.plot} ({exc.strerror})", file=sys.stderr)
            return 2
    return 0
