"""The friction couple of a drive's stick zones: what each contact point of an element carries (issue 13).

A drive file is integrated to ``--settle`` [s] without recording, then recorded for ``--span`` [s]
every ``--every`` steps (:func:`fine_record.fine_window`). Per pulley, over the recorded window:
the issue's scatter ratio and the core ratio (:func:`beltdrive.report.stick_friction_scatter`),
and, over the sticking samples of the core zone, the mean and standard deviation of the friction
per unit length at each position of ``contact.points`` in its element (``couple_N_m``,
``std_N_m``). Two points per element carrying opposite means hold a strain difference between
the belt inside an element and the belt across a node, frozen where the points landed (docs/stick_zone_friction.md,
item 14; ``benchmarks/free_running_landing.py``). With
Moreau-Jean give ``--set 'output.contact_forces="last_step"'`` for per-step forces.

    PYTHONPATH=src python benchmarks/stick_couple.py DRIVE.toml [--set KEY=VALUE ...] \\
        [--settle 1.0] [--span 0.3] [--every 20] [--label NAME] [--json FILE]

``--json FILE`` adds the rows to the rows already in FILE.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fine_record import append_rows, drive_with, fine_window, window_arguments  # noqa: E402

from beltdrive.engine.constants import SET_STICKING  # noqa: E402
from beltdrive.report import contact_places, friction_by_place, stick_friction_scatter  # noqa: E402


def point_means(ds, drive, pulley: int, lo_deg: float, hi_deg: float, window) -> tuple[list, list, list]:
    """The places x/L of ``contact.points`` and, over the samples of ``window`` sticking on
    ``pulley`` between ``lo_deg`` and ``hi_deg``, the mean and standard deviation of f_T [N/m] of
    the points at each place (:func:`beltdrive.report.friction_by_place`; None where none)."""
    xi, places = contact_places(drive)
    sel = ds.sel(time=slice(*window))
    ang = np.degrees(sel["contact_wrap_angle_rad"].values)
    on = ((sel["contact_pulley"].values == pulley) & (sel["contact_set"].values == SET_STICKING)
          & (ang >= lo_deg) & (ang < hi_deg))
    means, stds = friction_by_place(sel["f_T_N_m"].values, on, xi, places)
    return places, means, stds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("drive", type=Path)
    window_arguments(ap, span_s=0.3)
    ap.add_argument("--every", type=int, default=20, help="steps between samples")
    a = ap.parse_args(argv)
    drive = drive_with(a.drive, a.set)
    window = (a.settle, a.settle + a.span)
    ds, wall1, wall2 = fine_window(drive, a.settle, a.span, a.every)
    row = {"label": a.label or a.drive.stem, "drive": str(a.drive), "set": a.set,
           "integrator": drive.solver.integrator, "elements": drive.belt.elements, "step_s": drive.solver.step_s,
           "sample_s": a.every * drive.solver.step_s, "window_s": list(window),
           "contact_forces": drive.output.contact_forces, "wall_s": [round(wall1, 1), round(wall2, 1)]}
    parts = []
    for p, pulley in enumerate(drive.pulleys):
        sc = stick_friction_scatter(ds, p, window, drive=drive)
        zone = sc["core_zone_deg"] or sc["zone_deg"]
        if zone is None:
            row[pulley.name] = None
            parts.append(f"{pulley.name}: no stick zone")
            continue
        pts, means, stds = point_means(ds, drive, p, zone[0], zone[1], window)
        row[pulley.name] = {"ratio": sc["ratio"], "core_ratio": sc["core_ratio"], "core_zone_deg": zone,
                            "f_N_mean_N_m": sc["f_N_mean_N_m"], "points": pts, "couple_N_m": means, "std_N_m": stds}
        f = lambda x: "-" if x is None else f"{x:.0f}"  # noqa: E731
        g = lambda x: "-" if x is None else f"{x:.3f}"  # noqa: E731
        parts.append(f"{pulley.name} ratio {g(sc['ratio'])}, core {g(sc['core_ratio'])}, mean f_T "
                     + " / ".join(f(m) for m in means) + " (std " + " / ".join(f(s) for s in stds)
                     + f") N/m at f_N {sc['f_N_mean_N_m']:.0f} N/m")
    print(f"{row['label']:28s} " + "; ".join(parts) + f"; {row['wall_s'][0]} + {row['wall_s'][1]} s", flush=True)
    return append_rows(a.json, [row])


if __name__ == "__main__":
    raise SystemExit(main())
