"""What ``beltdrive run`` warns of before it starts: the run would go ahead, but its results may
not be what the drive file meant.

* the mesh on each pulley's wrap (:func:`beltdrive.mesh_check.mesh_warnings`);
* an output interval that is not a whole number of steps, off by more than
  :data:`MAX_INTERVAL_ROUNDING` (the samples are taken every ``round(output_interval_s /
  step_s)`` steps, :meth:`beltdrive.engine.integrate.SaveAt.interval`: 1 ms at 3e-6 s is 333
  steps, 0.999 ms, and passes; 1.5e-5 s at 1e-5 s is 2 steps and warns);
* a belt mounted at a stretch beyond :data:`MAX_MOUNTED_STRAIN` (a tension or a modulus in the
  wrong unit: the paper's belt is mounted at 5 %);
* Moreau-Jean with theta > 1/2 at a belt speed where the method's own damping of the belt's
  transport round the wraps takes more than :data:`MAX_TRANSPORT_DAMPING` of the power the loads
  take (:func:`transport_damping_W`).
"""

from __future__ import annotations

from .mesh_check import mesh_warnings

__all__ = ["run_warnings", "transport_damping_W", "MAX_MOUNTED_STRAIN", "MAX_INTERVAL_ROUNDING",
           "MAX_TRANSPORT_DAMPING"]

#: the relative change of the output interval by its rounding to whole steps above which the run warns
MAX_INTERVAL_ROUNDING = 0.01

#: the mounted stretch lambda - 1 above which the run warns
MAX_MOUNTED_STRAIN = 0.3


def _interval_warning(drive) -> str | None:
    from .engine.integrate import SaveAt

    sol = drive.solver
    if sol.output_interval_s is None:
        return None
    k = SaveAt.interval(sol.output_interval_s, sol.step_s).every
    if abs(k * sol.step_s - sol.output_interval_s) <= MAX_INTERVAL_ROUNDING * sol.output_interval_s:
        return None
    return (f"solver.output_interval_s = {sol.output_interval_s:g} s is not a whole number of steps of "
            f"{sol.step_s:g} s: the run samples every {k} steps ({k * sol.step_s:g} s)")


def _strain_warning(drive) -> str | None:
    from .geometry import stretch_from_tension

    b = drive.belt
    if b.initial_tension_N is None:
        return None
    EA = b.youngs_modulus_Pa * b.area_m2
    strain = stretch_from_tension(EA, b.initial_tension_N) - 1.0
    if strain <= MAX_MOUNTED_STRAIN:
        return None
    return (f"belt.initial_tension_N = {b.initial_tension_N:g} N stretches the belt by {100 * strain:.0f} % "
            f"(EA = {EA:g} N from youngs_modulus_Pa and area_m2): check their units")


#: the share of the loads' power above which the run warns of Moreau-Jean's transport damping
MAX_TRANSPORT_DAMPING = 0.005


def transport_damping_W(drive) -> tuple[float, float, float] | None:
    """Moreau-Jean's estimated damping of the belt's transport round the wraps [W], the belt speed
    v [m/s] and the power the loads take [W]; None for RK4, theta = 1/2, or a drive without a
    speed-driven pulley or a load.

    The theta-method dissipates ``(theta - 1/2) dv^T M dv`` per step.  A belt point that runs
    round a wrap of radius R at speed v turns its velocity by v h / R in a step of h, so
    ``|dv| = v^2 h / R``; over the belt on the wraps (``rho A`` per unit length, wrap angles
    ``phi_i``) that is ``P = (theta - 1/2) rho A v^4 h sum phi_i / R_i``.  The drive supplies it,
    and the span tensions carry it (README, *Moreau-Jean time stepping*): on the paper's belt at
    40 m/s with 10 N m (2 x 0.08125 m, theta 0.6, 5e-5 s) the estimate is 2.1 % of the load's
    power and T_t - T_s comes out 4.0 N (3.2 %) above the balance of load and momentum flux, the
    excess halving with the step and with theta - 1/2 (2.0 N at 2.5e-5 s or at theta 0.55; 0.05 N
    at theta 0.503).  The loads' power: each torque-driven or speed-dependent pulley's final
    torque at the belt speed over its radius."""
    from .engine.build import belt_path_of
    from .profiles import final_value

    sol = drive.solver
    if sol.integrator != "moreau_jean" or sol.theta <= 0.5 or not drive.pulleys:
        return None
    speed = [abs(final_value(p.drive.profile)) * drive.centreline_radius_m(p) for p in drive.pulleys
             if p.drive.kind == "speed" and p.drive.profile is not None]
    if not speed or max(speed) <= 0.0:
        return None
    v = max(speed)
    load = sum(abs(final_value(p.drive.profile)) * v / drive.centreline_radius_m(p) for p in drive.pulleys
               if p.drive.kind == "torque" and p.drive.profile is not None)
    if load <= 0.0:
        return None
    arcs = belt_path_of(drive).arcs
    rhoA = drive.belt.density_kg_m3 * drive.belt.area_m2
    damping = (sol.theta - 0.5) * rhoA * v**4 * sol.step_s * sum(a.wrap / a.radius for a in arcs)
    return damping, v, load


def _transport_warning(drive) -> str | None:
    est = transport_damping_W(drive)
    if est is None or est[0] <= MAX_TRANSPORT_DAMPING * est[2]:
        return None
    damping, v, load = est
    sol = drive.solver
    return (f"solver.theta = {sol.theta:g} with solver.step_s = {sol.step_s:g} s damps the belt's transport round "
            f"the wraps at about {damping:.3g} W at {v:.3g} m/s, {100 * damping / load:.1f} % of the {load:.4g} W the "
            f"loads take; the driver torque and the span tensions carry it (+3.2 % on T_t - T_s at 40 m/s, theta "
            f"0.6, 5e-5 s): it falls in proportion to theta - 1/2 and the step (theta 0.503 in "
            f"examples/cepon2009_moreau.toml)")


def run_warnings(drive) -> list[str]:
    """The warnings of this module for ``drive``, one line each (empty: none)."""
    out = mesh_warnings(drive)
    out += [w for w in (_interval_warning(drive), _strain_warning(drive), _transport_warning(drive)) if w]
    return out
