"""The stick-zone scatter of one drive recorded at several output intervals (issue 13,
docs/stick_zone_friction.md item 13).

Moreau-Jean's samples hold the mean of its contact impulses over the output interval (README,
*Moreau-Jean time stepping*, Output); RK4's hold the forces at the sampled state. The stick zone's
last point spacing, where a sticking point's friction rises to mu f_N within a fraction of a
millisecond, is therefore smoothed in Moreau-Jean's 1 ms output and not in RK4's. For each output
interval of ``--sample-s`` the drive is integrated to ``--settle`` [s] without recording, then
recorded for ``--span`` [s] (:func:`fine_record.fine_window`); per pulley, the issue's ratio on the
report's bins and on 1 deg bins and the core ratio (:func:`beltdrive.report.stick_friction_scatter`).

    PYTHONPATH=src python benchmarks/scatter_sampling.py DRIVE.toml [--set KEY=VALUE ...] \\
        [--sample-s 5e-5,2e-4,1e-3] [--settle 1.0] [--span 0.5] [--label NAME] [--json FILE]

``--json FILE`` adds the rows to the rows already in FILE.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fine_record import append_rows, drive_with, fine_window, window_arguments  # noqa: E402

from beltdrive.report import stick_friction_scatter  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("drive", type=Path)
    window_arguments(ap, span_s=0.5)
    ap.add_argument("--sample-s", default="5e-5,2e-4,1e-3", help="output intervals [s], comma-separated")
    a = ap.parse_args(argv)
    drive = drive_with(a.drive, a.set)
    h = drive.solver.step_s
    window = (a.settle, a.settle + a.span)
    rows = []
    for text in a.sample_s.split(","):
        every = max(1, int(round(float(text) / h)))
        ds, wall1, wall2 = fine_window(drive, a.settle, a.span, every)
        row = {"label": a.label or a.drive.stem, "drive": str(a.drive), "set": a.set,
               "integrator": drive.solver.integrator, "elements": drive.belt.elements, "step_s": h,
               "sample_s": every * h, "steps_per_sample": every, "window_s": list(window),
               "wall_s": [round(wall1, 1), round(wall2, 1)]}
        parts = []
        for p, pulley in enumerate(drive.pulleys):
            sc = stick_friction_scatter(ds, p, window, drive=drive)
            fine = stick_friction_scatter(ds, p, window, drive=drive, bin_deg=1.0)
            row[pulley.name] = {"ratio": sc["ratio"], "zone_deg": sc["zone_deg"], "core_ratio": sc["core_ratio"],
                                "ratio_1deg_bins": fine["ratio"], "zone_1deg_bins": fine["zone_deg"]}
            f = lambda x: "-" if x is None else f"{x:.3f}"  # noqa: E731
            parts.append(f"{pulley.name} {f(sc['ratio'])} (1 deg {f(fine['ratio'])}, core {f(sc['core_ratio'])})")
        rows.append(row)
        print(f"{row['label']:24s} every {every:3d} steps ({1e3 * every * h:.3g} ms): " + "; ".join(parts), flush=True)
    return append_rows(a.json, rows)


if __name__ == "__main__":
    sys.exit(main())
