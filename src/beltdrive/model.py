"""The drive model: what the user describes, validated on load.

A drive file is TOML.  Every quantity is in SI units and the unit is part of
the key name (``radius_m``, ``step_s``, ...).  Unknown keys are errors.  The
model holds no arrays a solver needs; :mod:`beltdrive.engine.build` compiles it.

Sign conventions
----------------
* The plane is (x, y); angles and angular velocities are positive
  counterclockwise, seen from +z.
* The belt runs along ``belt.route`` (default: the order of ``[[pulleys]]``)
  and wraps every pulley on its inner side, counterclockwise (``wrap =
  "inner"``, the default).  A positive pulley speed therefore moves the belt
  forward along the route.  The route must go counterclockwise around the
  layout.
* A pulley with ``wrap = "back"`` carries the belt on its back (outer) side:
  the belt turns clockwise around it and a *negative* pulley speed moves the
  belt forward.  With back pulleys the route need not be convex; it must still
  go counterclockwise around the region the belt encloses.

Features the simulator does not support yet
-------------------------------------------
:func:`simulator_unsupported` lists the drive-file features ``beltdrive
analytic`` takes and ``beltdrive run`` does not, so that ``run`` can reject such
a drive with a message naming the field; at present none.  Back wraps, a belt
thickness, speed-dependent torques, bearing damping, groove angles and
tensioner arms (``[pulleys.tensioner]``, validated in
``tests/test_tensioner_sim.py``; the arm's stops ``angle_range_rad`` bound its
equilibrium, the simulated arm has no stops) are simulated (issue 12).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

__all__ = [
    "DriveFileError",
    "Drive",
    "Belt",
    "Ring",
    "Pulley",
    "Drive_",
    "Solver",
    "Output",
    "Contact",
    "Tensioner",
    "load_drive",
    "parse_drive",
    "simulator_unsupported",
]


class DriveFileError(ValueError):
    """A drive file that cannot be used; the message names the field and the reason."""


class _Strict(BaseModel):
    # unknown keys refused; inf and nan refused in every float ("Input should be a finite number");
    # strict types: a number written as a string or a boolean ("0.8", true) is refused, not
    # converted ("Input should be a valid number"), and an integer key takes integers only
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


def _as_tuple(v):
    """A TOML array (a list) for a fixed-length field; strict types take tuples only."""
    return tuple(v) if isinstance(v, list) else v


#: a pair of numbers, written as a TOML array [x, y]
Vec2 = Annotated[tuple[float, float], BeforeValidator(_as_tuple)]
PosFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]


# --------------------------------------------------------------------------- profiles
class Constant(_Strict):
    """``value`` for all t."""

    type: Literal["constant"]
    value: float


class Ramp(_Strict):
    """Linear rise from ``start`` at t = 0 to ``value`` at ``ramp_time_s``, then constant (Eqs. 41-42)."""

    type: Literal["ramp"]
    value: float
    ramp_time_s: PosFloat
    start: float = 0.0


class RampHarmonic(_Strict):
    """Ramp as :class:`Ramp`; after ``ramp_time_s`` adds ``amplitude*sin(2*pi*frequency_hz*t + phase_rad)`` (Eq. 43).

    The sine uses absolute time t, as Eq. (43) does.
    """

    type: Literal["ramp_harmonic"]
    value: float
    ramp_time_s: PosFloat
    amplitude: float
    frequency_hz: PosFloat
    phase_rad: float = 0.0
    start: float = 0.0


class Table(_Strict):
    """Piecewise-linear interpolation of (time_s, value); constant outside the table."""

    type: Literal["table"]
    time_s: list[float] = Field(min_length=2)
    value: list[float] = Field(min_length=2)

    @model_validator(mode="after")
    def _check(self) -> "Table":
        if len(self.time_s) != len(self.value):
            raise ValueError("time_s and value must have the same length")
        if any(b <= a for a, b in zip(self.time_s, self.time_s[1:])):
            raise ValueError("time_s must be strictly increasing")
        return self


class Sum(_Strict):
    """Sum of other profiles."""

    type: Literal["sum"]
    terms: list["Profile"] = Field(min_length=1)


Profile = Annotated[Union[Constant, Ramp, RampHarmonic, Table, Sum], Field(discriminator="type")]
Sum.model_rebuild()


class Drive_(_Strict):
    """How a pulley is driven.

    kind = "speed": angular velocity prescribed by ``profile`` [rad/s]; the joint
    reaction torque is an output.  kind = "torque": external torque ``profile``
    [N m] applied (positive counterclockwise).  kind = "free": no external torque.
    kind = "speed_torque": an external torque that depends on the pulley's own
    angular velocity omega [rad/s] (an accessory's load curve), either linear,
    ``torque_Nm + torque_per_speed_N_m_s * omega``, or a table
    (``table_speed_rad_s``, ``table_torque_Nm``), interpolated linearly and
    constant outside; signed counterclockwise like every torque (a load on a
    pulley turning counterclockwise is negative).
    """

    kind: Literal["speed", "torque", "free", "speed_torque"]
    profile: Profile | None = None
    torque_Nm: float | None = None
    torque_per_speed_N_m_s: float | None = None
    table_speed_rad_s: list[float] | None = None
    table_torque_Nm: list[float] | None = None

    @model_validator(mode="after")
    def _check(self) -> "Drive_":
        linear = self.torque_Nm is not None or self.torque_per_speed_N_m_s is not None
        table = self.table_speed_rad_s is not None or self.table_torque_Nm is not None
        if self.kind != "speed_torque" and (linear or table):
            raise ValueError("torque_Nm, torque_per_speed_N_m_s, table_speed_rad_s and table_torque_Nm "
                             "belong to kind = 'speed_torque'")
        if self.kind == "speed_torque":
            if self.profile is not None:
                raise ValueError("a 'speed_torque' drive takes no profile (its torque depends on the speed, "
                                 "not on time)")
            if linear == table:
                raise ValueError("a 'speed_torque' drive needs either torque_Nm (and optionally "
                                 "torque_per_speed_N_m_s) or table_speed_rad_s with table_torque_Nm")
            if linear and self.torque_Nm is None:
                raise ValueError("torque_per_speed_N_m_s needs torque_Nm (the torque at zero speed)")
            if table:
                sp, tq = self.table_speed_rad_s, self.table_torque_Nm
                if sp is None or tq is None:
                    raise ValueError("table_speed_rad_s and table_torque_Nm go together")
                if len(sp) < 2 or len(sp) != len(tq):
                    raise ValueError("table_speed_rad_s and table_torque_Nm need the same length, at least 2")
                if any(b <= a for a, b in zip(sp, sp[1:])):
                    raise ValueError("table_speed_rad_s must be strictly increasing")
            return self
        if self.kind != "free" and self.profile is None:
            raise ValueError(f"a '{self.kind}' drive needs a profile")
        if self.kind == "free" and self.profile is not None:
            raise ValueError("a 'free' pulley takes no profile")
        return self

    def speed_torque(self, omega: float) -> float:
        """External torque [N m] of a ``speed_torque`` drive at angular velocity ``omega`` [rad/s]."""
        if self.kind != "speed_torque":
            raise ValueError(f"drive kind '{self.kind}' has no speed-dependent torque")
        if self.table_speed_rad_s is not None:
            import numpy as np

            return float(np.interp(omega, self.table_speed_rad_s, self.table_torque_Nm))
        return float(self.torque_Nm) + float(self.torque_per_speed_N_m_s or 0.0) * float(omega)


# --------------------------------------------------------------------------- parts
class Tensioner(_Strict):
    """An automatic tensioner: the pulley is mounted on an arm pivoting about ``pivot_m``.

    The arm angle ``theta`` is the polar angle [rad] of the pulley centre about
    the pivot, counterclockwise from +x.  The pulley's ``center_m`` is its
    position at installation (the *nominal* arm angle ``theta_n``); the arm
    length is ``|center_m - pivot_m|`` (``arm_length_m``, if given, must agree).
    The torsion spring acts on the arm with the torque (counterclockwise
    positive) ``preload_Nm - spring_stiffness_N_m_rad * (theta - theta_n)``;
    ``damping_N_m_s`` gives ``-c theta_dot`` and ``friction_torque_Nm`` a dry
    friction torque of that magnitude opposing the arm's motion.
    ``arm_inertia_kg_m2`` is the arm's inertia about the pivot (the pulley's
    mass adds ``mass_kg * L**2``).  ``angle_range_rad`` = [min, max] are the
    arm's stops (absolute arm angles, containing ``theta_n``).
    """

    pivot_m: Vec2
    arm_length_m: PosFloat | None = None
    arm_inertia_kg_m2: PosFloat
    spring_stiffness_N_m_rad: PosFloat
    preload_Nm: float
    damping_N_m_s: NonNegFloat = 0.0
    friction_torque_Nm: NonNegFloat = 0.0
    angle_range_rad: Vec2

    @field_validator("angle_range_rad")
    @classmethod
    def _range(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not (v[0] < v[1] and v[1] - v[0] < 2 * math.pi):
            raise ValueError("angle_range_rad must be [min, max] with min < max < min + 2 pi")
        return v


class Pulley(_Strict):
    """A rigid pulley, revolute joint to ground at ``center_m`` (point P, Fig. 1).

    ``eccentricity_m`` is the vector from P to the geometric centre in the
    pulley frame (at theta = 0 it is also the global offset).  ``inertia_kg_m2``
    is about the geometric centre (= centre of mass); the inertia about P adds
    mass_kg * |e|^2.
    """

    name: str = Field(min_length=1)
    center_m: Vec2
    radius_m: PosFloat
    inertia_kg_m2: PosFloat
    mass_kg: PosFloat = 1.0
    eccentricity_m: Vec2 = (0.0, 0.0)
    initial_angle_rad: float = 0.0
    friction: NonNegFloat = 0.8
    static_friction: NonNegFloat | None = None
    drive: Drive_ = Drive_(kind="free")
    wrap: Literal["inner", "back"] = "inner"
    bearing_damping_N_m_s: NonNegFloat = 0.0
    groove_angle_rad: Annotated[float, Field(gt=0, lt=math.pi)] | None = None
    tensioner: Tensioner | None = None

    @property
    def side(self) -> int:
        """+1 for an inner wrap (belt turns counterclockwise), -1 for a back wrap (clockwise)."""
        return -1 if self.wrap == "back" else 1

    @property
    def wedge_factor(self) -> float:
        """1 / sin(beta/2) for a groove angle beta (V and ribbed belts), 1 for a flat pulley."""
        return 1.0 if self.groove_angle_rad is None else 1.0 / math.sin(0.5 * self.groove_angle_rad)

    @property
    def arm_angle_nominal_rad(self) -> float:
        """Arm angle of ``center_m`` about the tensioner pivot [rad], in (-pi, pi] shifted into
        ``angle_range_rad`` where possible."""
        if self.tensioner is None:
            raise ValueError(f"pulley '{self.name}' has no tensioner")
        px, py = self.tensioner.pivot_m
        th = math.atan2(self.center_m[1] - py, self.center_m[0] - px)
        lo, hi = self.tensioner.angle_range_rad
        mid = 0.5 * (lo + hi)
        return th + 2 * math.pi * round((mid - th) / (2 * math.pi))

    @property
    def mu_sliding(self) -> float:
        return self.friction

    @property
    def mu_static(self) -> float:
        return self.friction if self.static_friction is None else self.static_friction

    @model_validator(mode="after")
    def _check(self) -> "Pulley":
        e = math.hypot(*self.eccentricity_m)
        if e >= self.radius_m:
            raise ValueError("eccentricity_m must be smaller than radius_m")
        if self.static_friction is not None and self.static_friction < self.friction:
            raise ValueError("static_friction must not be smaller than friction")
        if self.tensioner is not None:
            t = self.tensioner
            L = math.hypot(self.center_m[0] - t.pivot_m[0], self.center_m[1] - t.pivot_m[1])
            if L <= 0:
                raise ValueError("tensioner.pivot_m must differ from center_m (the arm needs a length)")
            if t.arm_length_m is not None and abs(t.arm_length_m - L) > 1e-6 * max(L, 1e-3):
                raise ValueError(f"tensioner.arm_length_m = {t.arm_length_m:g} m disagrees with "
                                 f"|center_m - pivot_m| = {L:.9g} m (center_m is the pulley at installation)")
            th = self.arm_angle_nominal_rad
            lo, hi = t.angle_range_rad
            if not (lo <= th <= hi):
                raise ValueError(f"tensioner.angle_range_rad [{lo:g}, {hi:g}] does not contain the arm angle "
                                 f"{th:.6g} rad of center_m about pivot_m")
            if self.drive.kind != "free":
                raise ValueError("a tensioner pulley must be drive.kind = 'free' (its bearing sits on the arm)")
            if any(v != 0.0 for v in self.eccentricity_m):
                raise ValueError("a tensioner pulley takes no eccentricity_m")
        return self


class Ring(_Strict):
    """Initial shape of a belt with no pulleys: a circle."""

    center_m: Vec2 = (0.0, 0.0)
    radius_m: PosFloat


class Belt(_Strict):
    """The belt: material, cross-section, mesh and initial state (Table 1 symbols in brackets)."""

    density_kg_m3: PosFloat  # rho
    youngs_modulus_Pa: PosFloat  # E
    damping_Pa_s: NonNegFloat = 0.0  # eta, Kelvin model Eq. (1)
    area_m2: PosFloat  # A
    inertia_m4: PosFloat  # I
    elements: Annotated[int, Field(ge=3)]
    natural_length_m: PosFloat | None = None
    initial_tension_N: float | None = None
    initial_speed_m_s: float = 0.0
    route: list[str] | None = None
    ring: Ring | None = None
    thickness_m: NonNegFloat = 0.0
    reduced_axial_integration: bool = False
    # viscous force -c (n . r_dot) n per unit length normal to the belt [N s/m^2] (not in the
    # paper): damps the free spans' transverse vibration, leaves a belt moving along its path alone
    transverse_damping_N_s_m2: NonNegFloat = 0.0

    @field_validator("initial_tension_N")
    @classmethod
    def _tension(cls, v: float | None) -> float | None:
        if v is not None and not v > 0:
            raise ValueError(f"{v:g} N: must be positive (a belt is mounted under tension; give "
                             "natural_length_m instead for a belt that is slack or compressed)")
        return v

    @model_validator(mode="after")
    def _check(self) -> "Belt":
        if (self.natural_length_m is None) == (self.initial_tension_N is None):
            raise ValueError("give exactly one of natural_length_m and initial_tension_N")
        return self


class Contact(_Strict):
    """Belt-pulley contact parameters (Section 3).

    Velocity tolerances decide set membership, Eq. (28): |gN_dot| below
    ``normal_velocity_tol_m_s`` counts as zero (continuous contact), |gT_dot|
    below ``tangential_velocity_tol_m_s`` as zero (possibly sticking).
    Defaults: the normal one 1e-3 times the reference belt speed (the largest
    surface speed of a speed-driven pulley's final value, at least 1 m/s); the
    tangential one the larger of that and the relative-velocity change that
    the friction cone can produce in one step, ``mu0 * p * h / (rho A)`` with
    ``p = 2 T0 / R_min`` (so that a sliding point cannot jump over the band).

    ``velocity_relaxation_steps`` (k): continuous and possibly sticking
    contacts enforce ``gN_ddot + gN_dot/tau >= 0`` and ``gT_ddot + gT_dot/tau
    = 0`` with ``tau = k * step_s`` instead of the paper's ``g_ddot = 0``: the
    relative velocity they carry when they join the set decays within a few
    steps instead of persisting (a drift of penetration and a spurious creep in
    the stick zone).  ``0`` gives the paper's acceleration-level law exactly.

    ``tangential_reference`` (issue 13): "coincident" (default) measures the
    relative tangential velocity, and so decides sticking, against the
    pulley's material point at the belt point; "surface" against the point of
    the pulley surface under it (the belt point's radius is R + gN, gN < 0
    inside the pulley).  A point sticking at a gap gN turns with the pulley in
    the first case, at omega R/(R + gN) in the second: neighbours at different
    gaps then stretch the belt steadily along the stick zone.

    ``model_step_s``: the step those step-scaled parameters (the default
    tangential tolerance and ``tau``) refer to; default ``solver.step_s``.  Set
    it to change the integration step without changing the contact model (the
    paper's example: the model of a 4e-6 s step, integrated with 5e-6 s).

    ``lcp_solver``: "warm" starts from the basis of the previous solution
    (one factorisation when the sets did not change; Lemke's algorithm when
    that fails), "lemke" runs Lemke's algorithm from scratch every time.
    """

    enabled: bool = True
    penalty_stiffness_N_m: PosFloat = 5e6  # K_p
    penalty_damping_N_s_m: NonNegFloat = 3e2  # C_p
    points: Annotated[list[Annotated[float, Field(ge=0, le=1)]], Field(min_length=1)] = [0.25, 0.75]
    wrap_edge_points: list[Annotated[float, Field(ge=0, le=1)]] = [0.0, 0.5, 1.0]
    normal_velocity_tol_m_s: PosFloat | None = None
    tangential_velocity_tol_m_s: PosFloat | None = None
    lcp_solver: Literal["warm", "lemke"] = "warm"
    velocity_relaxation_steps: NonNegFloat = 2.0
    tangential_reference: Literal["coincident", "surface"] = "coincident"
    model_step_s: PosFloat | None = None


class Solver(_Strict):
    """Time integration at the fixed step ``step_s``: ``integrator = "rk4"``, classical RK4 on the
    acceleration-level LCP (Section 3.2, the paper's method, the default), or ``"moreau_jean"``,
    a theta-method with an impulse-level contact LCP per step
    (:mod:`beltdrive.engine.moreau`, issue 10); ``theta`` is its theta (1/2:
    trapezoidal smooth forces, 1: backward Euler; default 0.6; exactly 1/2 leaves the stiff modes
    of the Kelvin damping ringing), and ``gap_stabilisation`` the fraction gamma of a contact
    point's gap that a step closes (the Signorini condition ``U_N+ + gamma g / (h theta) >= 0``;
    1 closes it in one step and leaves the point moving away at g / (h theta), which makes the
    edge points of a wrap flap at long steps; default 0.5, docs/moreau_jean.md, *What held the step*),
    both unused by RK4.  ``gap_projection_m`` (RK4 only; None, the default: off, the paper's
    method): an RK4 step after which a contact point of the continuous set lies deeper than
    twice this below its pulley's surface [m] ends with the belt's positions projected so that
    none lies deeper than this, the points that may stick keeping their tangential positions (:mod:`beltdrive.engine.projection`; issue 13,
    docs/stick_zone_friction.md, item 18); 1e-6 m is the value measured there."""

    integrator: Literal["rk4", "moreau_jean"] = "rk4"
    theta: Annotated[float, Field(ge=0.5, le=1.0)] = 0.6
    gap_stabilisation: Annotated[float, Field(gt=0.0, le=1.0)] = 0.5
    gap_projection_m: PosFloat | None = None
    step_s: PosFloat
    t_end_s: PosFloat
    output_interval_s: PosFloat | None = None
    progress: bool = True
    #: the run stops when a contact point penetrates a pulley deeper than this [m]
    #: (default: min(5e-3 m, 0.1 x the smallest pulley radius); see README, *When a run fails*)
    max_penetration_m: PosFloat | None = None
    #: the run stops when the belt's energy exceeds this factor times its reference (initial
    #: energy + positive work of the pulleys on the belt + gravity allowance; README)
    max_energy_growth: PosFloat = 10.0

    @model_validator(mode="after")
    def _check(self) -> "Solver":
        if self.step_s > self.t_end_s:
            raise ValueError("step_s must not be larger than t_end_s")
        if self.output_interval_s is not None:
            if self.output_interval_s < self.step_s:
                raise ValueError("output_interval_s must not be smaller than step_s")
            if self.output_interval_s > self.t_end_s:
                raise ValueError("output_interval_s must not be larger than t_end_s")
        return self


class Output(_Strict):
    """What to record.  ``window_s`` = [start, end] of the steady-state averaging window."""

    window_s: Vec2 | None = None
    nodes: bool = True
    belt_points_per_element: Annotated[int, Field(ge=1, le=8)] = 1
    #: samples held in memory before they are appended to results.nc
    chunk_samples: Annotated[int, Field(ge=1)] = 200
    #: wall-clock seconds between two checkpoints (DIR/checkpoint.npz); 0: at every chunk
    checkpoint_interval_s: NonNegFloat = 60.0
    #: the contact forces (and hub loads) a sample records: their mean over the output interval
    #: ("interval_mean"; Moreau-Jean: its impulses summed over the steps / their time; RK4: its
    #: stages' forces with the method's weights b = 1/6, 1/3, 1/3, 1/6, summed over the steps),
    #: Moreau-Jean's impulses of its last step over that step ("last_step"), or RK4's forces of
    #: the sampled state ("at_sample").  Default (None): "interval_mean" for Moreau-Jean,
    #: "at_sample" for RK4 (:attr:`Drive.contact_force_kind`).  Moreau-Jean's belt torques are
    #: interval means either way; RK4's are those of the sampled state.
    contact_forces: Literal["interval_mean", "last_step", "at_sample"] | None = None

    @field_validator("window_s")
    @classmethod
    def _win(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and not (0 <= v[0] < v[1]):
            raise ValueError("window_s must be [start, end] with 0 <= start < end")
        return v


class Drive(_Strict):
    """A whole belt drive as described in a drive file."""

    name: str = "drive"
    gravity_m_s2: Vec2 = (0.0, 0.0)
    belt: Belt
    pulleys: list[Pulley] = []
    contact: Contact = Contact()
    solver: Solver
    output: Output = Output()

    @model_validator(mode="after")
    def _check(self) -> "Drive":
        names = [p.name for p in self.pulleys]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"pulleys: the names must be unique ({sorted(dup)} used more than once)")
        if not self.pulleys and self.belt.ring is None:
            raise ValueError("belt.ring: a belt with no pulleys needs it (its initial circle)")
        if self.pulleys and self.belt.ring is not None:
            raise ValueError("belt.ring: only for a belt with no pulleys")
        if self.pulleys and len(self.pulleys) < 2:
            raise ValueError("pulleys: a closed belt needs at least two pulleys (or none, with belt.ring)")
        if self.belt.route is not None:
            unknown = [r for r in self.belt.route if r not in names]
            if unknown:
                raise ValueError(f"belt.route: names unknown pulleys {unknown}")
            if sorted(self.belt.route) != sorted(names):
                raise ValueError("belt.route: must list every pulley exactly once")
        for i, a in enumerate(self.pulleys):
            for b in self.pulleys[i + 1:]:
                ca = _geom_centre(a)
                cb = _geom_centre(b)
                d = math.hypot(ca[0] - cb[0], ca[1] - cb[1])
                if d <= a.radius_m + b.radius_m:
                    raise ValueError(f"pulleys: '{a.name}' and '{b.name}' overlap (centre distance "
                                     f"{d:.6g} m <= sum of radii {a.radius_m + b.radius_m:.6g} m)")
        if self.pulleys and self.belt.thickness_m >= 2 * min(p.radius_m for p in self.pulleys):
            raise ValueError("belt.thickness_m must be smaller than the smallest pulley diameter")
        if self.output.window_s is not None and self.output.window_s[1] > self.solver.t_end_s * (1 + 1e-12):
            raise ValueError("output.window_s ends after solver.t_end_s")
        kind = self.output.contact_forces
        if kind == "last_step" and self.solver.integrator != "moreau_jean":
            raise ValueError('output.contact_forces: "last_step" is for solver.integrator = "moreau_jean" '
                             '(RK4 records "at_sample" or "interval_mean")')
        if self.solver.gap_projection_m is not None:
            if self.solver.integrator != "rk4":
                raise ValueError("solver.gap_projection_m is for solver.integrator = \"rk4\" (Moreau-Jean closes "
                                 "the gaps by solver.gap_stabilisation)")
            if self.pulleys and self.solver.gap_projection_m >= 0.01 * min(p.radius_m for p in self.pulleys):
                raise ValueError("solver.gap_projection_m must be below 1 % of the smallest pulley radius (a "
                                 "penetration depth: 1e-6 m is the measured value)")
        if kind == "at_sample" and self.solver.integrator == "moreau_jean":
            raise ValueError('output.contact_forces: "at_sample" is for solver.integrator = "rk4" '
                             '(Moreau-Jean has impulses, no force at an instant: "interval_mean" or "last_step")')
        return self

    @property
    def contact_force_kind(self) -> str:
        """What a sample's contact forces are: ``output.contact_forces``, or where it is None
        ``"interval_mean"`` for Moreau-Jean and ``"at_sample"`` for RK4."""
        if self.output.contact_forces is not None:
            return self.output.contact_forces
        return "interval_mean" if self.solver.integrator == "moreau_jean" else "at_sample"

    @property
    def route(self) -> list[Pulley]:
        """Pulleys in the belt's running order."""
        if self.belt.route is None:
            return list(self.pulleys)
        by = {p.name: p for p in self.pulleys}
        return [by[n] for n in self.belt.route]

    def centreline_radius_m(self, pulley: "Pulley") -> float:
        """The radius the belt's centreline runs at on ``pulley`` [m]: ``radius_m +
        belt.thickness_m / 2`` on inner and back wraps alike (README, *Contact model for the
        thickness*); the engine's contact radius, torque arm and stick-arc speed."""
        return pulley.radius_m + 0.5 * self.belt.thickness_m

    @property
    def window(self) -> tuple[float, float]:
        """Averaging window; default: the last third of the run."""
        if self.output.window_s is not None:
            return self.output.window_s
        return (2.0 * self.solver.t_end_s / 3.0, self.solver.t_end_s)


def simulator_unsupported(drive: Drive) -> list[str]:
    """The drive-file features the simulator does not support yet, one ``field: reason`` line each.

    ``beltdrive run`` rejects a drive for which this list is not empty;
    ``beltdrive analytic`` takes them.
    """
    return []


def _geom_centre(p: Pulley) -> tuple[float, float]:
    c, s = math.cos(p.initial_angle_rad), math.sin(p.initial_angle_rad)
    ex, ey = p.eccentricity_m
    return (p.center_m[0] + c * ex - s * ey, p.center_m[1] + s * ex + c * ey)


def _format_errors(err: ValidationError) -> str:
    lines = []
    for e in err.errors():
        loc = ".".join(str(x) for x in e["loc"] if not _is_union_tag(x))
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif e["type"] == "missing":
            msg = "missing required field"
        msg = msg.removeprefix("Value error, ")
        lines.append(f"{loc}: {msg}" if loc else msg)
    return "\n".join(lines)


def _is_union_tag(x: object) -> bool:
    return isinstance(x, str) and x in {"constant", "ramp", "ramp_harmonic", "table", "sum"}


def parse_drive(data: dict, name: str = "drive") -> Drive:
    """Validate a drive description given as a dict (the parsed TOML)."""
    data = dict(data)
    data.setdefault("name", name)
    try:
        return Drive.model_validate(data)
    except ValidationError as err:
        raise DriveFileError(_format_errors(err)) from None


def load_drive(path: str | Path) -> Drive:
    """Read and validate a TOML drive file.

    Raises
    ------
    DriveFileError
        With one line per problem, ``field.path: reason``.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise DriveFileError(f"{path}: cannot read file ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DriveFileError(f"{path}: not valid TOML ({exc})") from None
    return parse_drive(data, name=path.stem)
