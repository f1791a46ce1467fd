"""How far before the slip zone the sticking points' friction rises to mu f_N (issue 13,
docs/stick_zone_friction.md item 13).

A drive is integrated to ``--settle`` [s] without recording, then recorded every ``--sample-s``
[s] for ``--span`` [s] (:func:`fine_record.fine_window`). On each pulley every slip onset of a
point that stuck for at least two point spacings is traced back along its stuck stretch
(:func:`beltdrive.report.slip_onsets`): where its friction passed 0.1 and 0.5 of mu f_N, in point
spacings before the onset, and the mean of (|f_T| / mu f_N)^2 over the last spacing, I. From these,
``ramp_ratio`` = mu sqrt(I sp / (onset - 30 deg)) is the issue's scatter ratio that the last spacing
alone gives when the stick zone runs from 30 deg to the onset. Beside it, the issue's ratio of the
recorded window with the zone's end found on 1 deg bins (``ratio_1deg``).

    PYTHONPATH=src python benchmarks/stick_rise.py DRIVE.toml [--set KEY=VALUE ...] [--label NAME] \\
        [--settle 1.0] [--span 0.06] [--sample-s 5e-5] [--json FILE]

``--json FILE`` adds one row per pulley to the rows already in FILE; ``--plot JSON PNG`` draws
each row's median rise (|f_T| / mu f_N against the spacings before the onset).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fine_record import append_rows, drive_with, fine_window, window_arguments  # noqa: E402

from beltdrive.report import STICK_ZONE_START_DEG, slip_onsets, stick_friction_scatter  # noqa: E402


def pulley_rows(ds, drive, label: str, settings: list[str]) -> list[dict]:
    """One row per pulley of ``drive``: the medians (and 10-90 % ranges) of :func:`slip_onsets`."""
    window = (float(ds["time"].values[0]), float(ds["time"].values[-1]))
    rows = []
    for p, pulley in enumerate(drive.pulleys):
        ev = slip_onsets(ds, p, pulley.friction, drive=drive)
        row = {"label": label, "set": settings, "integrator": drive.solver.integrator,
               "elements": drive.belt.elements, "pulley": pulley.name, "onsets": len(ev["onset_deg"]),
               "point_spacing_deg": ev["point_spacing_deg"]}
        if ev["onset_deg"]:
            for key in ("onset_deg", "rise_from_0_1", "rise_from_0_5", "r_last", "r2_last_spacing"):
                v = np.asarray(ev[key])
                row[key] = float(np.median(v))
                row[key + "_p10_p90"] = [float(np.percentile(v, 10)), float(np.percentile(v, 90))]
            row["r_profile"] = np.median(np.asarray(ev["r_profile"]), axis=0).round(4).tolist()
            zone = row["onset_deg"] - STICK_ZONE_START_DEG
            row["ramp_ratio"] = pulley.friction * math.sqrt(row["r2_last_spacing"] * ev["point_spacing_deg"] / zone)
        sc = stick_friction_scatter(ds, p, window, drive=drive, bin_deg=1.0)
        row["ratio_1deg"] = sc["ratio"]
        row["zone_1deg"] = sc["zone_deg"]
        rows.append(row)
    return rows


def line(row: dict) -> str:
    """The printed line of one row of :func:`pulley_rows`."""
    head = f"{row['label']:24s} {row['pulley']:8s}"
    if not row["onsets"]:
        return head + " no slip onset found"
    q = lambda k: f"{row[k]:.2f} ({row[k + '_p10_p90'][0]:.2f}-{row[k + '_p10_p90'][1]:.2f})"  # noqa: E731
    r1 = row["ratio_1deg"]
    return (head + f" spacing {row['point_spacing_deg']:5.2f} deg, {row['onsets']:3d} onsets at "
            f"{row['onset_deg']:.1f} deg; rise from 0.1 mu f_N {q('rise_from_0_1')} sp, from 0.5 "
            f"{q('rise_from_0_5')} sp; r at onset {row['r_last']:.2f}; I {row['r2_last_spacing']:.3f}; "
            f"ramp ratio {row['ramp_ratio']:.3f}; 1 deg ratio {'-' if r1 is None else f'{r1:.3f}'}")


def plot(rows: list[dict], png: Path) -> None:
    """Median r = |f_T| / (mu f_N) of the sticking points against the spacings before their slip
    onset, one line per row of ``rows`` (Moreau-Jean solid, RK4 dashed), driver and driven apart."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from beltdrive.report import RISE_GRID

    names = list(dict.fromkeys(r["pulley"] for r in rows))
    fig, axes = plt.subplots(1, len(names), figsize=(6.0 * len(names), 4.6), sharey=True, squeeze=False)
    cmap = plt.get_cmap("viridis")
    for ax, name in zip(axes[0], names):
        sel = [r for r in rows if r["pulley"] == name and r.get("r_profile")]
        for i, r in enumerate(sel):
            ax.plot(RISE_GRID, r["r_profile"], "-" if r["integrator"] == "moreau_jean" else "--",
                    color=cmap(i / max(1, len(sel) - 1)), lw=1.2,
                    label=f"{r['label']} ({r['point_spacing_deg']:.1f} deg)")
        ax.set_xlim(2.0, 0.0)
        ax.set_xlabel("point spacings before the slip onset")
        ax.set_title(f"{name}: sticking points before they slide (median over the onsets)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("|f_T| / (mu f_N)")
    axes[0][-1].legend(fontsize=6.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("drive", type=Path, nargs="?", help="drive file (not with --plot)")
    ap.add_argument("--plot", nargs=2, type=Path, metavar=("JSON", "PNG"), help="draw the rows of JSON into PNG")
    window_arguments(ap, span_s=0.06)
    ap.add_argument("--sample-s", type=float, default=5e-5, help="time between two samples [s] (a whole number of steps)")
    a = ap.parse_args(argv)
    if a.plot:
        plot(json.loads(a.plot[0].read_text())["rows"], a.plot[1])
        return 0
    if a.drive is None:
        ap.error("give a drive file, or --plot JSON PNG")
    drive = drive_with(a.drive, a.set)
    every = max(1, int(round(a.sample_s / drive.solver.step_s)))
    ds, wall1, wall2 = fine_window(drive, a.settle, a.span, every)
    rows = pulley_rows(ds, drive, a.label or a.drive.stem, a.set)
    for row in rows:
        row.update({"drive": str(a.drive), "settle_s": a.settle, "span_s": a.span,
                    "sample_s": every * drive.solver.step_s, "wall_s": [round(wall1, 1), round(wall2, 1)]})
        print(line(row), flush=True)
    return append_rows(a.json, rows)


if __name__ == "__main__":
    sys.exit(main())
