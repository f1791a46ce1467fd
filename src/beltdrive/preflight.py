"""What ``beltdrive run`` warns of before it starts: the run would go ahead, but its results may
not be what the drive file meant.

* the mesh on each pulley's wrap (:func:`beltdrive.mesh_check.mesh_warnings`);
* an output interval that is not a whole number of steps, off by more than
  :data:`MAX_INTERVAL_ROUNDING` (the samples are taken every ``round(output_interval_s /
  step_s)`` steps, :meth:`beltdrive.engine.integrate.SaveAt.interval`: 1 ms at 3e-6 s is 333
  steps, 0.999 ms, and passes; 1.5e-5 s at 1e-5 s is 2 steps and warns);
* a belt mounted at a stretch beyond :data:`MAX_MOUNTED_STRAIN` (a tension or a modulus in the
  wrong unit: the paper's belt is mounted at 5 %).
"""

from __future__ import annotations

from .mesh_check import mesh_warnings

__all__ = ["run_warnings", "MAX_MOUNTED_STRAIN", "MAX_INTERVAL_ROUNDING"]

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


def run_warnings(drive) -> list[str]:
    """The warnings of this module for ``drive``, one line each (empty: none)."""
    out = mesh_warnings(drive)
    out += [w for w in (_interval_warning(drive), _strain_warning(drive)) if w]
    return out
