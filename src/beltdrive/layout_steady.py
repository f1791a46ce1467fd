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

Bending stiffness
-----------------
With ``bending=True`` (the default) the belt's bending stiffness
``EI = youngs_modulus_Pa * inertia_m4`` enters through the exact planar
elastica of the free belt where a span meets a pulley (:func:`elastica_tail`,
:func:`junctions`).  With ``S`` the span's tension (``T - m v^2`` when moving)
and ``lam_b = sqrt(EI / S)``, the tail obeys ``EI theta'^2 / 2 = S (1 - cos
theta)`` (``theta`` the belt's angle to the straight part of the span):

* on a wrap the curvature is ``1/R`` up to the lift-off point, which lies
  ``theta_c = 2 asin(lam_b / (2 R))`` past the foot of the span's straight
  part; that straight part is the common tangent of circles of radius
  ``R + EI / (2 S R)`` (exact), so span directions, hub loads and the
  tensioner's moment follow the stand-off; the belt touches the pulley over the
  turning between the feet less ``theta_c`` at each end, and each junction
  adds ``R sin(theta_c) + 2 lam_b (1 - cos(theta_c / 2))`` of free belt;
* where the belt turns over a pulley by less than its two tails' ``theta_c``
  it touches it at a point (``contact_arc`` 0, zones ``("point",)``): the two
  tails meet there with one curvature, below ``1/R``; friction at the point
  carries up to ``mu |F_hub| R`` of torque, more is gross slip;
* the belt's constitutive force where it touches the pulley, which sets its
  stretch there, is ``N = S - 3 lam^3 S (1 - cos theta)`` (``S - 3 lam^3 EI /
  (2 R^2)`` on a wrap; :func:`wrap_force`): the belt's own bending law (the
  paper's element, bending energy ``EI/2 |r_xx|^2`` per unit unstretched
  length) makes the force vector of a curved belt carry ``EI lam^3 kappa^2``
  beside ``N``; a Kirchhoff rod would have ``S - EI / (2 R^2)``.  The
  stick-arc stretch, the slip arcs (Euler-Eytelwein on ``N``), the creep speeds
  and the wraps' unstretched length use it; the torque balance
  ``tau_i = sigma_i R_i (S_in - S_out)`` is unchanged (the offsets cancel).

Each junction is that of a semi-infinite span (the tails decay as
``exp(-x / lam_b)``; spans much longer than ``lam_b`` are assumed), and the
tail's shape is the Kirchhoff rod's (the two laws differ in it by the strain,
0.2-5 %).  A level of tension at which the belt cannot wrap every pulley
(compressive ``N``, or ``lam_b >= 2 R``) is treated as slack.  The natural
length given by ``belt.initial_tension_N`` is that of the straight-span model
(as the simulator builds the belt), so the rest tension with bending differs
from ``T0`` slightly.  ``bending=False`` gives the straight-span model (spans
tangent to the pulleys, the paper's analytical model).  The two-pulley solver
(:mod:`beltdrive.analytic`) has no bending stiffness.

Not modelled: transverse span motion, gravity, eccentricity, material
damping, and the arm's dry friction (see above).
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
    steady_state_from_drive,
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
    "steady_state_of",
    "hub_loads",
    "layout_path",
    "format_layout_table",
    "SlackSpan",
    "add_two_pulley_layout_keys",
    "RestState",
    "rest_state",
    "elastica_tail",
    "junctions",
    "Junctions",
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
    EI_N_m2: float = 0.0  # the bending stiffness the solution used (0: straight spans)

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
            "bending_EI_N_m2": self.EI_N_m2,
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
    return belt_path(centres, [drive.centreline_radius_m(p) for p in route], names=[p.name for p in route],
                     sides=[p.side for p in route])


def hub_loads(path: BeltPath | None, S: np.ndarray, directions: np.ndarray | None = None) -> np.ndarray:
    """Force of the belt on every pulley (route order), ``S_i t_i - S_{i-1} t_{i-1}`` [N], shape (n, 2);
    ``t_i`` the running direction of span ``i``: ``directions`` (n, 2) when given (the spans of the
    bending model, :class:`Junctions`), else those of ``path``."""
    t = np.array([sp.direction for sp in path.spans]) if directions is None else np.asarray(directions)
    S = np.asarray(S, dtype=float)
    return S[:, None] * t - np.roll(S, 1)[:, None] * np.roll(t, 1, axis=0)


def elastica_tail(EI: float, R: float, S: float, theta: float | None = None) -> tuple[float, float, float]:
    """The free belt of bending stiffness ``EI`` [N m^2] between a span under tension ``S`` [N]
    and its contact with a pulley of (centreline) radius ``R`` [m]: the exact planar elastica of
    a semi-infinite tail (module notes, *Bending stiffness*).

    With ``lam_b = sqrt(EI / S)`` and ``theta`` the tail's angle to its straight part:
    ``EI theta'^2 / 2 = S (1 - cos theta)``.  The tail leaves the pulley turned by ``theta_t``
    from its straight part, with curvature ``(2 / lam_b) sin(theta_t / 2)`` there: on a wrap
    (arc contact) that curvature is ``1/R``, so ``sin(theta_c / 2) = lam_b / (2 R)`` (``theta=None``);
    a belt that only touches the pulley at a point (its turning over the pulley less than the two
    tails' ``theta_c``) gives ``theta_t = theta`` (:func:`junctions`).  The contact point lies
    ``2 lam_b sin(theta_t / 2)`` off the straight line, ``R sin(theta_t)`` past the line's foot.

    Returns
    -------
    theta_t_rad
        The tail's turning from its straight part to the contact point; also the polar angle
        from the foot of the straight line (the point nearest the centre's) to the contact point.
    standoff_m
        How much farther from the centre than ``R`` the straight part runs,
        ``R (cos(theta_t) - 1) + 2 lam_b sin(theta_t / 2)`` (``EI / (2 S R)`` on a wrap).
    free_m
        Belt length from the foot to the contact point, ``R sin(theta_t) + 2 lam_b (1 - cos(theta_t/2))``.

    Raises
    ------
    ValueError
        If ``S <= 0`` or, on a wrap, ``lam_b >= 2 R`` (no wrapped solution).
    """
    if EI == 0.0:
        return 0.0, 0.0, 0.0
    if not S > 0.0:
        raise ValueError(f"span tension must be positive for the elastica junction, got {S!r}")
    lam = math.sqrt(EI / S)
    if theta is None:
        sh = lam / (2.0 * R)
        if sh >= 1.0:
            raise ValueError(f"the belt is too stiff to wrap a pulley of radius {R:g} m at {S:g} N "
                             f"(sqrt(EI/S) = {lam:g} m >= 2 R)")
        th = 2.0 * math.asin(sh)
        off = EI / (2.0 * S * R)
    else:
        th = float(theta)
        off = R * (math.cos(th) - 1.0) + 2.0 * lam * math.sin(0.5 * th)
    return th, off, R * math.sin(th) + 2.0 * lam * (1.0 - math.cos(0.5 * th))


#: the factor of ``EI kappa^2 / 2`` in the drop of the belt's constitutive axial force from a span
#: to where it touches a pulley, at zero strain (:func:`wrap_force`): 3 for the belt's own bending
#: law (the paper's element, bending energy EI/2 |r_xx|^2 per unit unstretched length), where a
#: Kirchhoff rod (bending energy independent of the stretch) has 1
BENDING_FORCE_FACTOR = 3.0


def wrap_force(S, theta, lam=1.0):
    """The belt's constitutive axial force ``N`` (the one that sets its stretch) where it touches a
    pulley, from the span tension ``S`` [N], the span's stretch ``lam`` and the tail's turning
    ``theta`` [rad] (:func:`elastica_tail`; ``EI kappa^2 / 2 = S (1 - cos theta)``, ``kappa`` the
    curvature at the contact, ``1/R`` on a wrap).

    The belt's bending energy is ``EI/2 |r_xx|^2`` per unit unstretched length ``x`` (the paper's
    element with its constant bending matrix; ``|r_xx| = lam^2 kappa`` on a uniform arc), so it
    depends on the stretch: the force vector ``n = N t - EI r_xxx`` of a curved belt carries
    ``EI lam^3 kappa^2`` beside ``N``, and the first integral of the free belt (Noether,
    translation along the belt), ``r_x . n + EI |r_xx|^2 / 2 - W(lam)`` constant (``W`` the axial
    strain energy), gives ``S - N = 3/2 EI lam^3 kappa^2`` to first order in the strain
    difference, i.e. ``N = S - 3 lam^3 S (1 - cos theta)``.  A Kirchhoff rod, whose bending energy
    does not depend on the stretch, has ``N = S - EI kappa^2 / 2``.  Measured on the simulator: the
    paper's belt wrapped at rest on its two pulleys (80 elements, frictionless): spans 552.92 N,
    wraps 547.35-547.39 N; this formula gives 547.44 N, the Kirchhoff rod's 551.35 N."""
    return S * (1.0 - BENDING_FORCE_FACTOR * np.asarray(lam, dtype=float) ** 3 * (1.0 - np.cos(theta)))


@dataclass(frozen=True)
class Junctions:
    """The belt's path with bending stiffness at given span tensions (module notes): per span
    ``i`` (pulley i -> i+1) its running direction and free length (contact to contact), per
    pulley the arc the belt touches (0: a point contact) and the tails' turning angles at its
    arrival and departure (the belt force there is ``S cos(theta)``).  With ``EI = 0`` these are
    the straight path's, with zero tail angles."""

    directions: np.ndarray  # (n, 2)
    free_length_m: np.ndarray  # (n,)
    contact_arc_rad: np.ndarray  # (n,)
    theta_in_rad: np.ndarray  # (n,)
    theta_out_rad: np.ndarray  # (n,)


def junctions(path: BeltPath, EI: float, S: np.ndarray) -> Junctions:
    """:class:`Junctions` of ``path`` (the straight path: centres, centreline radii, sides) at span
    tensions ``S`` (``S[i]`` of span i), by :func:`elastica_tail` at both ends of every span.

    A pulley whose belt turns by less than its two tails' wrap angles ``theta_c`` is touched at a
    point: the tails then turn by ``theta_in + theta_out`` = the belt's turning over the pulley,
    with equal curvature at the point, ``sin(theta_in/2) / lam_in = sin(theta_out/2) / lam_out``.
    The span lines depend on those angles and the angles on the lines: a fixed point, iterated.

    Raises _Slack where a span's tension does not let it wrap a pulley."""
    n = len(path.arcs)
    if EI == 0.0:
        z = np.zeros(n)
        return Junctions(np.array([sp.direction for sp in path.spans]),
                         np.array([sp.length for sp in path.spans]), np.array([a.wrap for a in path.arcs]), z, z)
    # plain floats: a layout has a handful of pulleys, and this runs inside the solvers' loops
    c = [(float(a.center[0]), float(a.center[1])) for a in path.arcs]
    R = [float(a.radius) for a in path.arcs]
    sg = [float(a.side) for a in path.arcs]
    wrap0 = [float(a.wrap) for a in path.arcs]
    S = [float(x) for x in np.asarray(S, dtype=float)]
    if not all(x > 0.0 for x in S):
        raise _Slack()
    S_in = [S[i - 1] for i in range(n)]
    lam_out = [math.sqrt(EI / x) for x in S]
    lam_in = [lam_out[i - 1] for i in range(n)]
    two_pi = 2.0 * math.pi

    def tail(i: int, Sv: float, th: float | None) -> tuple[float, float, float]:
        try:
            return elastica_tail(EI, R[i], Sv, th)
        except ValueError:
            raise _Slack() from None

    t_out = [tail(i, S[i], None) for i in range(n)]  # span i leaving pulley i
    t_in = [tail(i, S_in[i], None) for i in range(n)]  # span i-1 arriving on pulley i
    th_c_out = [x[0] for x in t_out]
    th_c_in = [x[0] for x in t_in]
    point = [False] * n
    m: list[tuple[float, float]] = [(0.0, 0.0)] * n
    turn = [0.0] * n
    for _ in range(200):
        for i in range(n):  # the common tangent of span i (geometry._tangent's construction)
            j = (i + 1) % n
            rho_i, rho_j = sg[i] * (R[i] + t_out[i][1]), sg[j] * (R[j] + t_in[j][1])
            dx, dy = c[j][0] - c[i][0], c[j][1] - c[i][1]
            D = math.hypot(dx, dy)
            if D <= abs(rho_i - rho_j):
                raise _Slack()
            ux, uy = dx / D, dy / D
            a = (rho_i - rho_j) / D
            b = math.sqrt(max(0.0, 1.0 - a * a))
            m[i] = (a * ux + b * uy, a * uy - b * ux)
        change, changed_kind = 0.0, False
        for i in range(n):
            mo, mi = m[i], m[i - 1]
            a_out = math.atan2(sg[i] * mo[1], sg[i] * mo[0])
            a_in = math.atan2(sg[i] * mi[1], sg[i] * mi[0])
            tr = (a_out - a_in) % two_pi if sg[i] > 0 else (a_in - a_out) % two_pi
            tr += two_pi * round((wrap0[i] - tr) / two_pi)  # the straight path's branch
            if tr <= 0.0:
                raise _Slack()
            turn[i] = tr
            pt = tr < th_c_in[i] + th_c_out[i]
            if pt:  # point contact: one curvature on both tails, turning = theta_in + theta_out
                ai, bo = 1.0 / lam_in[i], 1.0 / lam_out[i]
                x = 2.0 * math.atan2(bo * math.sin(0.5 * tr), ai + bo * math.cos(0.5 * tr))
                new_in, new_out = tail(i, S_in[i], x), tail(i, S[i], tr - x)
            elif point[i]:
                new_in, new_out = tail(i, S_in[i], None), tail(i, S[i], None)
            else:
                continue
            change = max(change, abs(new_in[1] - t_in[i][1]), abs(new_out[1] - t_out[i][1]))
            t_in[i], t_out[i] = new_in, new_out
            changed_kind = changed_kind or pt != point[i]
            point[i] = pt
        if not changed_kind and change <= 1e-14 * max(R):
            break
    t = np.empty((n, 2))
    free = np.empty(n)
    arc = np.empty(n)
    for i in range(n):
        j = (i + 1) % n
        rho_i, rho_j = sg[i] * (R[i] + t_out[i][1]), sg[j] * (R[j] + t_in[j][1])
        p0 = (c[i][0] + rho_i * m[i][0], c[i][1] + rho_i * m[i][1])
        p1 = (c[j][0] + rho_j * m[i][0], c[j][1] + rho_j * m[i][1])
        L = math.hypot(p1[0] - p0[0], p1[1] - p0[1])
        t[i] = ((p1[0] - p0[0]) / L, (p1[1] - p0[1]) / L)
        free[i] = L + t_out[i][2] + t_in[j][2]
        arc[i] = 0.0 if point[i] else turn[i] - t_in[i][0] - t_out[i][0]
    return Junctions(t, free, arc, np.array([x[0] for x in t_in]), np.array([x[0] for x in t_out]))


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


# --------------------------------------------------------------------------- the solver
class _Layout:
    """Everything of the drive that does not change while solving."""

    def __init__(self, drive, constitutive: str, centrifugal: bool, need_driver: bool = True,
                 bending: bool = True):
        b = drive.belt
        self.drive = drive
        self.route = drive.route
        self.n = len(self.route)
        self.names = [p.name for p in self.route]
        self.EA = b.youngs_modulus_Pa * b.area_m2
        self.rhoA = b.density_kg_m3 * b.area_m2
        self.law = constitutive
        self.centrifugal = centrifugal
        self.R = np.array([drive.centreline_radius_m(p) for p in self.route])
        # bending stiffness EI [N m^2] and the wraps' force offsets c_i = EI / (2 R_i^2) [N]
        self.EI = float(b.youngs_modulus_Pa * b.inertia_m4) if bending else 0.0
        self.cb = BENDING_FORCE_FACTOR * self.EI / (2.0 * self.R ** 2)
        self._x_hint: float | None = None  # the last level solved with bending (a start)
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
                f"forward along the route ({'positive for an inner' if self.sg[self.d] > 0 else 'negative for a back'} "
                f"wrap); the layout solver does not mirror a backwards-running drive")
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

    def state(self, x: float, off: np.ndarray, path: BeltPath, geo: Junctions | None = None) -> dict:
        """Tensions, stretches, flux and slip arcs at level x (with the junctions ``geo`` when given,
        else those at these tensions); _Slack where the belt cannot wrap."""
        n, d = self.n, self.d
        S = x + off
        if geo is None:
            geo = junctions(path, self.EI, S)
        # the belt force at the two ends of every wrap, S cos(theta_tail) (S - EI/(2R^2) on a wrap)
        lam0 = np.asarray(_stretch_from_S(np.maximum(S, 0.0), self.EA, 0.0, self.law), dtype=float) \
            if self.EI > 0.0 else 1.0  # the spans' stretch, wrap_force's factor lam^3
        Sw_in = wrap_force(np.roll(S, 1), geo.theta_in_rad, np.roll(lam0, 1) if self.EI > 0.0 else 1.0)
        Sw_out = wrap_force(S, geo.theta_out_rad, lam0)
        if self.EI > 0.0 and (np.any(Sw_in <= 0.0) or np.any(Sw_out <= 0.0)):
            raise _Slack()
        k_arr = (d - 1) % n
        C = self.C
        xa = Sw_in[d]  # S on the driver's stick arc (module notes, bending)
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
        if self.EI == 0.0:
            lam[k_arr] = lam_a
            lam_w = np.roll(lam, 1)
        else:
            lam_w = np.array(_stretch_from_S(np.maximum(Sw_in, 0.0), self.EA, k, self.law), dtype=float)
            lam_w[d] = lam_a
        T = np.asarray(tension_from_stretch(lam, self.EA, self.law), dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(np.log(Sw_in / Sw_out))
            alpha = np.where(ratio == 0.0, 0.0, ratio / np.where(self.mu > 0, self.mu, np.nan))
        alpha = np.where(np.isnan(alpha), math.inf, alpha)
        return {"S": S, "lam": lam, "T": T, "flux": flux, "k": k, "alpha": alpha, "lam_w": lam_w,
                "Sw_in": Sw_in, "Sw_out": Sw_out, "geo": geo}

    def unstretched(self, st: dict) -> float:
        """Unstretched length of spans and wraps (stick arc at the arriving stretch, slip arc by
        64-point Gauss-Legendre over its exponential S distribution), all pulleys in one call."""
        lam, k, alpha, geo = st["lam"], st["k"], st["alpha"], st["geo"]
        L = float(np.sum(geo.free_length_m / lam))
        th = geo.contact_arc_rad
        a = np.minimum(alpha, th)
        lam_in = st["lam_w"]
        S_in = st["Sw_in"]
        sgn = np.sign(st["Sw_out"] - S_in)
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
        # every span's S above zero and, with bending, above c of both its pulleys (module notes)
        x_min = float(np.max(np.maximum(self.cb, np.roll(self.cb, -1)) - off))
        scale = max(float(np.max(np.abs(off))), 1e-3 * self.EA, 1.0)
        x_lo = x_min + 1e-10 * scale

        def res(x: float, geo: Junctions | None = None) -> float:
            try:
                st = self.state(x, off, path, geo)
            except _Slack:
                return -1.0  # too little tension for the belt to wrap: as slack
            return L_nat - self.unstretched(st)

        # low tension: the belt laid on the path needs more unstretched length than it has (res < 0)
        def bracket(geo: Junctions | None) -> float:
            x_hi = x_min + scale
            for _ in range(200):
                if res(x_hi, geo) > 0:
                    return x_hi
                x_hi = x_min + 2.0 * (x_hi - x_min)
            raise AnalyticError("could not bracket the span tensions")  # pragma: no cover

        if self.EI == 0.0:
            if res(x_lo) >= 0:
                raise _Slack()
            x = brentq(res, x_lo, bracket(None), xtol=1e-13 * scale, rtol=1e-15, maxiter=300)
            return x, self.state(x, off, path)
        # with bending the junctions follow the tensions: the closure solved with the junctions held
        # (cheap), the junctions updated at the solution, until the level stops moving (a fast
        # fixed point: the junctions change the length by parts in 1e5 per N); the last solution's
        # level (or the bracket's top) starts it
        geo = None
        for x0 in ((self._x_hint,) if self._x_hint is not None else ()) + (x_min + scale,):
            try:
                geo = junctions(path, self.EI, max(x0, x_min + 0.5 * scale) + off)
                break
            except _Slack:
                pass
        x = None
        for _ in range(60):
            try:
                if geo is None or res(x_lo, geo) >= 0:
                    raise ValueError("no bracket")
                x_new = brentq(res, x_lo, bracket(geo), args=(geo,), xtol=1e-13 * scale, rtol=1e-15, maxiter=300)
                geo = junctions(path, self.EI, x_new + off)
            except (ValueError, _Slack):  # no bracket with these junctions: the exact closure, slowly
                if res(x_lo) >= 0:
                    raise _Slack() from None
                x = brentq(res, x_lo, bracket(None), xtol=1e-13 * scale, rtol=1e-15, maxiter=300)
                # below some level the belt cannot wrap every pulley (res = -1 there): a "root" at
                # that edge, where res jumps to > 0, is a belt too long for the layout
                if not abs(res(x)) <= 1e-9 * L_nat:
                    raise _Slack() from None
                geo = junctions(path, self.EI, x + off)
                break
            if x is not None and abs(x_new - x) <= 1e-11 * scale:
                x = x_new
                break
            x = x_new
        self._x_hint = x
        return x, self.state(x, off, path, geo)

    def speeds(self, st: dict) -> np.ndarray:
        """Creep: every stick arc moves with the belt arriving on it (at its wrap force S - c)."""
        w = self.sg * st["lam_w"] * st["flux"] / self.R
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

    def arm_residual(self, theta: float, S: np.ndarray, geo: Junctions, omega_t: float) -> tuple[float, float]:
        p = self.route[self.t]
        F = hub_loads(None, S, geo.directions)[self.t]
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
         f"  closure {ls.closure}, constitutive {ls.constitutive}, centrifugal {'on' if ls.centrifugal else 'off'}, "
         + (f"bending stiffness EI = {ls.EI_N_m2:.4g} N m^2 (elastica junctions)" if ls.EI_N_m2 > 0
            else "no bending stiffness (straight spans)")]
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
    """The belt at rest on the layout: the spans' tension, the tensioner arm (if any) in equilibrium."""

    tension_N: float  # every span's tension (the wraps carry tension_N - EI / (2 R^2) with bending)
    natural_length_m: float
    path: BeltPath  # the straight path at the arm angle (where the simulator lays the belt)
    arm_angle_rad: float | None  # None without a tensioner


def rest_state(drive, constitutive: str = "ancf", *, bending: bool = True) -> RestState:
    """The static equilibrium of belt and tensioner arm at rest (no speed, no loads, no centrifugal
    term): one tension ``T`` in every span, the length closure and the arm balanced,
    ``M_spring(theta) + ((C - P) x T (t_out - t_in))_z = 0``.

    The natural length: ``belt.natural_length_m``, or with ``belt.initial_tension_N = T0`` that of
    the straight-span model with the uniform tension T0 (``L_path(theta0) / lam(T0)``, the arm at
    ``theta0`` where the spring balances T0 on straight spans) -- as the simulator builds the belt.
    Without bending stiffness (``bending=False`` or ``EI = 0``) and with T0 given, the rest state
    is exactly that (``T = T0``); with bending, ``T`` and the arm angle follow from the closure with
    the wraps' force ``T - EI / (2 R^2)`` and the elastica junctions (module notes).

    Raises AnalyticError (field named) for a natural length that does not fit the layout and
    NoTensionerEquilibrium for an arm that balances nowhere in its range.
    """
    return _rest_state(_Layout(drive, constitutive, False, need_driver=False, bending=bending))


def _rest_tension(lay: "_Layout", path: BeltPath, L_nat: float) -> tuple[float, Junctions]:
    """The span tension of the belt at rest on ``path`` with natural length ``L_nat`` (one tension
    in all spans, the wraps at T - c), and its junctions; _Slack if the belt does not fit tight."""
    n = lay.n
    lam_of = lambda T: float(stretch_from_tension(T, lay.EA, lay.law))
    if lay.EI == 0.0:
        lam = path.length / L_nat
        if lam <= 1.0:
            raise _Slack()
        T = float(tension_from_stretch(lam, lay.EA, lay.law))
        return T, junctions(path, 0.0, np.full(n, T))
    c_max = float(np.max(lay.cb))

    def res(T: float, geo: Junctions | None = None) -> float:
        try:
            if geo is None:
                geo = junctions(path, lay.EI, np.full(n, T))
            Sw = wrap_force(T, geo.theta_in_rad, lam_of(T))  # the wraps' force
            if np.any(Sw <= 0.0):
                return -1.0
        except _Slack:
            return -1.0
        Lu = float(np.sum(geo.free_length_m)) / lam_of(T) + float(
            np.sum(lay.R * geo.contact_arc_rad / np.array([lam_of(x) for x in Sw])))
        return L_nat - Lu

    lo = c_max * (1.0 + 1e-9) + 1e-9
    if res(lo) >= 0.0:
        raise _Slack()
    hi = max(2.0 * lo, 1e-3 * lay.EA)
    for _ in range(200):
        if res(hi) > 0.0:
            break
        hi *= 2.0
    # the junctions held while the closure is solved, then updated, to a fixed point (as in
    # _Layout.solve_level); the exact closure where that does not bracket
    T = None
    try:
        geo = junctions(path, lay.EI, np.full(n, hi))
        for _ in range(60):
            if res(lo, geo) >= 0.0 or res(hi, geo) <= 0.0:
                raise ValueError("no bracket")
            T_new = brentq(res, lo, hi, args=(geo,), xtol=1e-12 * hi, rtol=1e-15, maxiter=300)
            geo = junctions(path, lay.EI, np.full(n, T_new))
            if T is not None and abs(T_new - T) <= 1e-11 * hi:
                T = T_new
                break
            T = T_new
    except (ValueError, _Slack):
        T = brentq(res, lo, hi, xtol=1e-12 * hi, rtol=1e-15, maxiter=300)
    if not abs(res(T)) <= 1e-9 * L_nat:  # the edge below which the belt cannot wrap: too long a belt
        raise _Slack()
    return float(T), junctions(path, lay.EI, np.full(n, T))


def _rest_state(lay: "_Layout") -> RestState:
    drive = lay.drive
    b = drive.belt
    n = lay.n
    T0 = b.initial_tension_N
    if T0 is not None and T0 <= 0:
        raise AnalyticError("belt.initial_tension_N: must be positive for a belt in contact")
    lam_of = lambda T: float(stretch_from_tension(T, lay.EA, lay.law))
    straight = lambda S, pa: junctions(pa, 0.0, S)
    if lay.t is None:
        path = layout_path(drive)
        if T0 is not None:
            L_nat = path.length / lam_of(T0)
        else:
            L_nat = float(b.natural_length_m)
            if L_nat >= path.length:
                raise AnalyticError(
                    f"belt.natural_length_m: {L_nat:.6g} m is not shorter than the belt path "
                    f"{path.length:.6g} m: the belt does not fit the layout tight (no tension)")
        if T0 is not None and lay.EI == 0.0:
            return RestState(float(T0), L_nat, path, None)
        try:
            T, _ = _rest_tension(lay, path, L_nat)
        except _Slack:
            raise AnalyticError(
                f"belt: the belt of natural length {L_nat:.6g} m is too loose to wrap every pulley with "
                f"its bending stiffness (EI = {lay.EI:g} N m^2)") from None
        return RestState(T, L_nat, path, None)
    pt = lay.route[lay.t]
    if T0 is not None:
        def g_rest(theta: float) -> float:
            pa = layout_path(drive, {pt.name: theta})
            return lay.arm_residual(theta, np.full(n, float(T0)), straight(np.full(n, float(T0)), pa), 0.0)[0]

        th = lay.find_arm(g_rest, f"at rest with belt.initial_tension_N = {T0:g} N")
        path = layout_path(drive, {pt.name: th})
        L_nat = path.length / lam_of(T0)
        if lay.EI == 0.0:
            return RestState(float(T0), L_nat, path, th)
        what = (f"at rest with the natural length {L_nat:.6g} m of belt.initial_tension_N = {T0:g} N and "
                f"the belt's bending stiffness")
    else:
        L_nat = float(b.natural_length_m)
        what = f"at rest with belt.natural_length_m = {L_nat:g} m"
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

    def g_rest_L(theta: float) -> float:
        pa = layout_path(drive, {pt.name: theta})
        T, geo = _rest_tension(lay, pa, L_nat)
        return lay.arm_residual(theta, np.full(n, T), geo, 0.0)[0]

    th = lay.find_arm(g_rest_L, what)
    path = layout_path(drive, {pt.name: th})
    T, _ = _rest_tension(lay, path, L_nat)
    return RestState(T, L_nat, path, th)


def steady_state_of(drive, closure: str = "length", constitutive: str = "ancf", *, centrifugal: bool = True,
                    bending: bool = True):
    """The steady state ``beltdrive analytic`` gives ``drive``: :func:`layout_steady_state` where
    :func:`needs_layout_solver`, else the two-pulley theory
    (:func:`beltdrive.analytic.steady_state_from_drive`, which has no bending stiffness).  Raises
    what they raise (:class:`GrossSlip` beyond the belt's capacity)."""
    if needs_layout_solver(drive):
        return layout_steady_state(drive, closure=closure, constitutive=constitutive, centrifugal=centrifugal,
                                   bending=bending)
    return steady_state_from_drive(drive, closure=closure, constitutive=constitutive, centrifugal=centrifugal)


def layout_steady_state(drive, closure: str = "length", constitutive: str = "ancf", *,
                        centrifugal: bool = True, bending: bool = True) -> LayoutState:
    """Steady state of any layout by creep theory (module notes); ``bending=False`` leaves the
    belt's bending stiffness out (straight spans tangent to the pulleys).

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
    lay = _Layout(drive, constitutive, centrifugal, bending=bending)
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
            return lay.arm_residual(theta, st_["S"], st_["geo"], w_[lay.t])[0]

        theta = lay.find_arm(g_run, "running")
        path = layout_path(drive, {pt.name: theta})
        w, tau, st = solve_at(path)
        res, hub_m = lay.arm_residual(theta, st["S"], st["geo"], w[lay.t])
        c = _arm_centre(pt, theta)
        band = _friction_band(lay, g_run, theta, pt.tensioner.friction_torque_Nm)
        tens_state = TensionerState(pulley=pt.name, arm_angle_rad=theta, spring_torque_Nm=lay.spring(theta),
                                    hub_moment_Nm=hub_m, center_m=(float(c[0]), float(c[1])),
                                    rest_arm_angle_rad=rest_theta, rest_tension_N=rest.tension_N,
                                    friction_band_rad=band)

    S, T, lam, alpha, geo = st["S"], st["T"], st["lam"], st["alpha"], st["geo"]

    # gross slip ------------------------------------------------------------
    F = hub_loads(None, S, geo.directions)
    for i in range(n):
        th = float(geo.contact_arc_rad[i])
        if th == 0.0 and lay.EI > 0.0:  # a point contact (bending): friction at the point, mu |F_hub|
            cap = lay.R[i] * lay.mu[i] * math.hypot(*F[i])
            if abs(tau[i]) > cap:
                raise GrossSlip(abs(tau[i]), cap, lay.names[i])
            continue
        if alpha[i] > th:
            S_in, S_out = st["Sw_in"][i], st["Sw_out"][i]  # the wrap's force at its ends
            R, mu = lay.R[i], lay.mu[i]
            cap = R * S_in * ((1.0 - math.exp(-mu * th)) if S_in > S_out else (math.exp(mu * th) - 1.0))
            raise GrossSlip(abs(tau[i]), cap, lay.names[i])

    pulleys: dict[str, PulleyState] = {}
    for i, p in enumerate(lay.route):
        th = float(geo.contact_arc_rad[i])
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
            slip_arc_rad=a, zones=("point",) if th == 0.0 else ("stick", "slip") if a > 0 else ("stick",),
            T_in_N=float(T[(i - 1) % n]), T_out_N=float(T[i]), S_in_N=float(S[(i - 1) % n]),
            S_out_N=float(S[i]), flux_m_s=float(st["flux"]), centrifugal_k_N=float(st["k"]),
            EA_N=lay.EA, constitutive=constitutive,
        )
    spans = tuple(
        SpanState(from_pulley=lay.names[i], to_pulley=lay.names[(i + 1) % n], tension_N=float(T[i]),
                  S_N=float(S[i]), stretch=float(lam[i]), length_m=float(geo.free_length_m[i]),
                  direction=(float(geo.directions[i, 0]), float(geo.directions[i, 1])))
        for i in range(n)
    )
    return LayoutState(
        closure=closure, constitutive=constitutive, centrifugal=bool(centrifugal),
        T0_N=None if T0 is None else float(T0), natural_length_m=float(L_nat), rest_tension_N=rest.tension_N,
        path_length_m=path.length, flux_m_s=float(st["flux"]), EA_N=lay.EA, rho_A_kg_m=lay.rhoA,
        thickness_m=b.thickness_m, driver=lay.names[lay.d], spans=spans, pulleys=pulleys,
        sides={p.name: p.wrap for p in lay.route},
        hub_load_N={lay.names[i]: (float(F[i, 0]), float(F[i, 1])) for i in range(n)},
        tensioners={} if tens_state is None else {tens_state.pulley: tens_state},
        path=path, EI_N_m2=lay.EI,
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
