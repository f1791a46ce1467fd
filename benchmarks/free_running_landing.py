"""Moreau-Jean's stick zone on a free-running belt: the friction couple left by the landing (issue 13).

The drive of ``tests/test_stick_zone.py`` (two pulleys of R 0.08 m, 0.25 m apart, both turning at
a prescribed 60 rad/s, belt tension 300 N, EA 1e4 N, EI 0.0208 N m^2; creep theory: no friction
anywhere), integrated by Moreau-Jean (1e-4 s unless ``--set solver.step_s=...``) for 0.15 s.
For each element count of ``--elements`` and each theta of ``--theta``, over 0.1-0.15 s on the
driver: the issue's scatter ratio and its core ratio (:func:`beltdrive.report.stick_friction_scatter`),
and the mean friction per unit length of the sticking points at x = 1/4 and x = 3/4 of their
element between 30 and 150 deg of wrap (``couple_N_m``: a couple of opposite signs is a strain
difference frozen between the belt inside an element and the belt across a node). Beside them
the same means at 3 ms over the points wrapped from the start and not yet past the entry
(``initial_couple_N_m``): what the start's geometry carries, before any point has landed.

    PYTHONPATH=src python benchmarks/free_running_landing.py [--elements 20,40,80] [--theta 0.6] \\
        [--set KEY=VALUE ...] [--label NAME] [--json FILE]

``--set belt.inertia_m4=2.08e-12`` changes one key of the drive (dotted path, TOML value, as
``beltdrive sweep --set``); ``--json FILE`` adds the rows to the rows already in FILE.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fine_record import append_rows  # noqa: E402

from beltdrive.engine.build import contact_points  # noqa: E402
from beltdrive.engine.constants import SET_STICKING  # noqa: E402
from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.report import stick_friction_scatter  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402
from beltdrive.sweep import apply_setting, parse_set  # noqa: E402

OMEGA = 60.0  # rad/s
R = 0.08  # m
WINDOW = (0.1, 0.15)  # s

#: the free-running drive of tests/test_stick_zone.py with Moreau-Jean at 1e-4 s
DRIVE = {
    "name": "free_running",
    "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
             "inertia_m4": 2.08e-10, "elements": 20, "initial_tension_N": 300.0, "initial_speed_m_s": OMEGA * R},
    "pulleys": [
        {"name": "driver", "center_m": [0.0, 0.0], "radius_m": R, "inertia_kg_m2": 0.02, "friction": 0.8,
         "drive": {"kind": "speed", "profile": {"type": "constant", "value": OMEGA}}},
        {"name": "driven", "center_m": [0.25, 0.0], "radius_m": R, "inertia_kg_m2": 0.02, "friction": 0.8,
         "drive": {"kind": "speed", "profile": {"type": "constant", "value": OMEGA}}},
    ],
    "solver": {"integrator": "moreau_jean", "step_s": 1e-4, "t_end_s": WINDOW[1], "output_interval_s": 5e-4,
               "progress": False},
    "output": {"window_s": list(WINDOW)},
}


def _couple(fT, on, xi):
    """Mean f_T [N/m] of the samples ``on`` at x = 1/4 and at x = 3/4 of their element (None: none)."""
    out = []
    for x in (0.25, 0.75):
        m = on & (xi == x)[None, :]
        out.append(float(np.mean(fT[m])) if m.any() else None)
    return out


def case(elements: int, theta: float, settings: list[str]) -> dict:
    """One run of the free-running drive and its row."""
    data = copy.deepcopy(DRIVE)
    data["belt"]["elements"] = elements
    data["solver"]["theta"] = theta
    for item in settings:
        key, values = parse_set(item)
        if len(values) != 1:
            raise SystemExit(f"--set {item}: give one value")
        apply_setting(data, key, values[0])
    drive = parse_drive(data)
    t0 = time.perf_counter()
    out = simulate(drive)
    wall = time.perf_counter() - t0
    ds = out.dataset()
    sc = stick_friction_scatter(ds, 0, WINDOW, drive=drive)
    _, xi, _ = contact_points(drive.contact.points, drive.contact.wrap_edge_points, drive.belt.elements)
    t = ds.time.values

    def sticking(sel, lo, hi):
        ang = np.degrees(sel["contact_wrap_angle_rad"].values)
        return (sel["contact_pulley"].values == 0) & (sel["contact_set"].values == SET_STICKING) & (ang > lo) & (ang < hi)

    win = ds.sel(time=slice(*WINDOW))
    # the entry's concentrated force: the normal force of the points between the entry and 30 deg
    # of wrap beyond the wrap's pressure (mean f_N at 60-150 deg), each point standing for L / 2
    # of belt (unstretched length: the difference of a few percent is below what this compares),
    # summed per sample and averaged; the elastica's: S sin(theta_c) = sqrt(EI S) / R
    ang = np.degrees(win["contact_wrap_angle_rad"].values)
    on0 = win["contact_pulley"].values == 0
    fN = win["f_N_N_m"].values
    p_wrap = float(np.mean(fN[on0 & (ang > 60) & (ang < 150)]))
    entry = on0 & (ang < 30)
    dX = out.system.mesh.element.L / len(drive.contact.points)
    F_entry = float(np.mean(np.sum(np.where(entry, fN - p_wrap, 0.0), axis=1))) * dX
    S = p_wrap * R
    EI = drive.belt.youngs_modulus_Pa * drive.belt.inertia_m4
    start = ds.isel(time=[int(np.argmin(np.abs(t - 3e-3)))])
    travelled = np.degrees(OMEGA * float(start.time.values[0]))
    return {"elements": elements, "theta": theta, "set": settings, "step_s": drive.solver.step_s,
            "element_length_m": out.system.mesh.element.L, "success": bool(out.success), "window_s": list(WINDOW),
            "ratio": sc["ratio"], "core_ratio": sc["core_ratio"], "zone_deg": sc["zone_deg"],
            "f_N_mean_N_m": sc["f_N_mean_N_m"], "couple_N_m": _couple(win["f_T_N_m"].values, sticking(win, 30, 150), xi),
            "initial_couple_N_m": _couple(start["f_T_N_m"].values, sticking(start, 30 + travelled + 5, 170), xi),
            "entry_force_N": F_entry, "elastica_entry_force_N": float(np.sqrt(EI * S) / R),
            "message": "" if out.success else out.integration.message, "wall_s": round(wall, 2)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elements", default="20,40,60,80,100,120,140,160", help="element counts, comma-separated")
    ap.add_argument("--theta", default="0.6", help="Moreau-Jean's theta values, comma-separated")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="change a key of the drive")
    ap.add_argument("--label", default="free running", help="name of the case")
    ap.add_argument("--json", type=Path, help="add the rows to the rows of this file")
    a = ap.parse_args(argv)
    rows = []
    f = lambda x: "   -  " if x is None else f"{x:6.1f}"  # noqa: E731
    for theta in (float(x) for x in a.theta.split(",")):
        for n in (int(x) for x in a.elements.split(",")):
            row = {"label": a.label, **case(n, theta, a.set)}
            rows.append(row)
            r, c = row["ratio"], row["core_ratio"]
            if not row["success"] or row["f_N_mean_N_m"] is None:
                print(f"{a.label:16s} theta {theta:.2f} {n:4d} el: {row['message'] or 'no sticking sample'}", flush=True)
                continue
            print(f"{a.label:16s} theta {theta:.2f} {n:4d} el: ratio {r if r is None else round(r, 3)}, core "
                  f"{c if c is None else round(c, 3)}, couple at 1/4, 3/4 {f(row['couple_N_m'][0])} "
                  f"{f(row['couple_N_m'][1])} N/m (from the start, 3 ms: {f(row['initial_couple_N_m'][0])} "
                  f"{f(row['initial_couple_N_m'][1])}), f_N {row['f_N_mean_N_m']:.0f} N/m, entry force "
                  f"{row['entry_force_N']:.1f} N (elastica {row['elastica_entry_force_N']:.1f}), {row['wall_s']} s",
                  flush=True)
    return append_rows(a.json, rows)


if __name__ == "__main__":
    raise SystemExit(main())
