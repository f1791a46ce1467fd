"""Energy balance of a run (issue 10, *Accuracy*: the work of the drives against the change of
kinetic and strain energy plus the energy dissipated).

A Moreau-Jean run records, at every sample, the energy flows summed step by step since the start
(:data:`beltdrive.engine.output.ENERGY_VARIABLES`; how each is computed: the module notes
*Energy* of :mod:`beltdrive.engine.moreau`) beside the belt's kinetic and strain energy and the
bodies' kinetic energy.  Over an interval [t0, t1] of samples, :func:`energy_balance` forms

* ``drive_work_J``: the work of the drives (applied torques, speed-dependent loads and the joints
  of speed-driven pulleys);
* ``kinetic_energy_change_J`` (belt and bodies), ``strain_energy_change_J``;
* the dissipation: ``damping_dissipation_J`` (Kelvin), ``friction_dissipation_J`` (minus the
  friction impulses' work), ``normal_contact_dissipation_J`` (minus the normal impulses' work: the
  inelastic impacts of restitution 0 less what the gap stabilisation puts back), and
  ``body_dissipation_J`` (minus the work of the bodies' bearing damping, arm spring, damper and
  friction and weight: zero on the paper's drive);
* ``residual_J`` = work of the drives - (change of kinetic and strain energy + dissipation), and
  ``relative_residual`` = residual / |work of the drives| (the issue's check: within
  :data:`BALANCE_LIMIT`);
* what the residual is made of: ``numerical_dissipation_J``, the energy the theta-method removes,
  (theta - 1/2) |v+ - v|_M^2 per step (zero for theta = 1/2), and ``quadrature_error_J``, the work
  of the belt's smooth forces beside minus the strain energy change and the damping
  (``W_belt + dU + D_damp``: the error of the step's one-point rule for the work, of the
  method's order); ``residual_J = numerical_dissipation_J - quadrature_error_J`` up to
  round-off, and ``bookkeeping_residual_J`` is that identity's own residual (round-off only:
  the exact energy identity of the discrete step).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["BALANCE_LIMIT", "energy_balance", "format_energy_balance"]

#: the issue's tolerance on the balance, relative to the work of the drives
BALANCE_LIMIT = 0.01

_NEEDED = ("drive_work_J", "body_force_work_J", "belt_force_work_J", "damping_dissipation_J",
           "normal_contact_work_J", "friction_work_J", "numerical_dissipation_J", "body_kinetic_energy_J",
           "kinetic_energy_J", "strain_energy_J")


def energy_balance(ds, window: tuple[float, float] | None = None, resumed_at: float | None = None) -> dict | None:
    """The energy balance of the samples of ``ds`` (a results Dataset, or a mapping of 1-D arrays
    with ``time``) from the first sample at or after ``window[0]`` to the last at or before
    ``window[1]`` (default: the whole run).  ``resumed_at`` [s]: the run was resumed from a
    checkpoint at that time, where the sums restarted from zero (they are not checkpointed), so
    only the samples after it are used.  None where the samples carry no energy flows (an RK4
    run) or the interval has fewer than two samples."""
    if any(k not in ds for k in _NEEDED):
        return None
    t = np.asarray(ds["time"], dtype=float)
    lo, hi = (-math.inf, math.inf) if window is None else window
    keep = (t >= lo - 1e-12) & (t <= hi + 1e-12)
    if resumed_at is not None:
        keep &= t > resumed_at + 1e-12
    sel = np.flatnonzero(keep)
    if sel.size < 2:
        return None
    i0, i1 = int(sel[0]), int(sel[-1])
    d = {k: float(np.asarray(ds[k], dtype=float)[i1] - np.asarray(ds[k], dtype=float)[i0]) for k in _NEEDED}
    dke = d["kinetic_energy_J"] + d["body_kinetic_energy_J"]
    du = d["strain_energy_J"]
    out = {"t0_s": float(t[i0]), "t1_s": float(t[i1]),
           "drive_work_J": d["drive_work_J"],
           "kinetic_energy_change_J": dke, "strain_energy_change_J": du,
           "damping_dissipation_J": d["damping_dissipation_J"],
           "friction_dissipation_J": -d["friction_work_J"],
           "normal_contact_dissipation_J": -d["normal_contact_work_J"],
           "body_dissipation_J": -d["body_force_work_J"]}
    dissipated = (out["damping_dissipation_J"] + out["friction_dissipation_J"] + out["normal_contact_dissipation_J"]
                  + out["body_dissipation_J"])
    out["residual_J"] = out["drive_work_J"] - (dke + du + dissipated)
    scale = abs(out["drive_work_J"])
    out["relative_residual"] = abs(out["residual_J"]) / scale if scale > 0 else math.inf
    out["numerical_dissipation_J"] = d["numerical_dissipation_J"]
    out["quadrature_error_J"] = d["belt_force_work_J"] + du + d["damping_dissipation_J"]
    # the discrete step's exact identity: W_drive + W_body + W_belt + W_N + W_T = dKE + D_num
    out["bookkeeping_residual_J"] = (d["drive_work_J"] + d["body_force_work_J"] + d["belt_force_work_J"]
                                     + d["normal_contact_work_J"] + d["friction_work_J"]
                                     - dke - d["numerical_dissipation_J"])
    out["within_limit"] = bool(out["relative_residual"] <= BALANCE_LIMIT)
    return out


def format_energy_balance(b: dict, label: str = "") -> str:
    """A few lines of :func:`energy_balance`'s result."""
    rows = [("work of the drives", "drive_work_J"), ("kinetic energy change", "kinetic_energy_change_J"),
            ("strain energy change", "strain_energy_change_J"), ("damping dissipation", "damping_dissipation_J"),
            ("friction dissipation", "friction_dissipation_J"), ("normal-contact dissipation", "normal_contact_dissipation_J"),
            ("bodies' bearing/arm dissipation", "body_dissipation_J"), ("residual", "residual_J"),
            ("  numerical dissipation", "numerical_dissipation_J"), ("  quadrature error", "quadrature_error_J")]
    L = [f"energy balance{(' ' + label) if label else ''}, {b['t0_s']:.4g}-{b['t1_s']:.4g} s:"]
    for name, key in rows:
        L.append(f"  {name:<34s}{b[key]:>14.6g} J")
    L.append(f"  residual / work of the drives     {100 * b['relative_residual']:>12.3f} %   (limit "
             f"{100 * BALANCE_LIMIT:g} %: {'yes' if b['within_limit'] else 'NO'})")
    return "\n".join(L)
