"""A short window of a run recorded at a fine interval, and one contact point's passage (issue 13).

A drive is integrated to ``--settle`` [s] without recording, then recorded every ``--every``
steps for ``--span`` [s] (the whole output, in memory, written to ``--nc``). The runs of
``beltdrive run`` record at ``solver.output_interval_s`` (1 ms on the paper's drive), which
is too coarse for what a contact point does within a few degrees of wrap (it moves 3.4° per
millisecond) and folds the spans' modes above 500 Hz. Then the passage of the contact point
that spends the most samples between ``--from-deg`` and ``--to-deg`` of wrap on pulley
``--pulley``: per sample its wrap angle, contact set (2 sliding, 3 sticking), relative
tangential velocity and friction over normal force; and, over the window, the strongest lines
of each span's mid-span axial force.

    PYTHONPATH=src python benchmarks/fine_record.py DRIVE.toml --settle 1.0 --span 0.01 --every 4 \\
        --pulley 1 --from-deg 105 --to-deg 140 [--set KEY=VALUE ...] [--nc FILE] [--json FILE]

``--set belt.elements=60`` changes one key of the drive file (dotted path, TOML value, as
``beltdrive sweep --set`` with one value).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import tomllib

import numpy as np

from beltdrive.engine.build import build
from beltdrive.engine.integrate import SaveAt, integrate
from beltdrive.engine.moreau_system import with_moreau
from beltdrive.kernel_cache import prepare
from beltdrive.model import parse_drive
from beltdrive.report import tension_lines
from beltdrive.results import Recorder
from beltdrive.simulation import stepper_of
from beltdrive.sweep import apply_setting, parse_set


def drive_with(drive_file: Path, settings: list[str]):
    """The drive of ``drive_file`` with each ``KEY=VALUE`` of ``settings`` set, as ``beltdrive
    sweep --set`` reads them (:func:`beltdrive.sweep.parse_set`, one value each)."""
    data = tomllib.loads(drive_file.read_text())
    for item in settings:
        key, values = parse_set(item)
        if len(values) != 1:
            raise SystemExit(f"--set {item}: give one value")
        apply_setting(data, key, values[0])
    return parse_drive(data, drive_file.stem)


def window_arguments(ap, span_s: float) -> None:
    """The options of the scripts that record a window of a drive file and add rows to a table:
    ``--set KEY=VALUE`` (:func:`drive_with`), ``--settle`` and ``--span`` [s] (:func:`fine_window`,
    ``span_s`` the default span), ``--label`` and ``--json`` (:func:`append_rows`)."""
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="change a key of the drive file")
    ap.add_argument("--settle", type=float, default=1.0, help="time integrated before recording [s]")
    ap.add_argument("--span", type=float, default=span_s, help="recorded time [s]")
    ap.add_argument("--label", help="name of the case (default: the file's stem)")
    ap.add_argument("--json", type=Path, help="add the rows to the rows of this file")


def append_rows(path: Path | None, rows: list[dict]) -> int:
    """Add ``rows`` to the ``rows`` of the JSON file ``path`` (the scripts' ``--json``; made if
    missing, its other keys kept) when one is given; exit status 0."""
    if path:
        data = json.loads(path.read_text()) if path.exists() else {}
        data["rows"] = data.get("rows", []) + rows
        path.write_text(json.dumps(data, indent=1) + "\n")
    return 0


def fine_window(drive, settle_s: float, span_s: float, every: int):
    """The output dataset of ``drive`` over [settle_s, settle_s + span_s], every ``every``
    steps (the run from 0 to ``settle_s`` is not recorded), and the wall times of both parts."""
    sysm = build(drive)
    if drive.solver.integrator == "moreau_jean":
        sysm = with_moreau(sysm)
    prepare(sysm)
    h = drive.solver.step_s
    stepper = stepper_of(drive, sysm)
    n_settle = int(round(settle_s / h))
    first = integrate(sysm.model, sysm.data, sysm.y0, settle_s, h, SaveAt(every=n_settle),
                      lambda t, y: None, stepper=stepper)
    if first.status != 0:
        raise SystemExit(f"the run stopped at t = {first.t:.6g} s: {first.message}")
    rec = Recorder(sysm, record_nodes=True)
    second = integrate(sysm.model, sysm.data, first.y, settle_s + span_s, h, SaveAt(every=every), rec,
                       t0=settle_s, stepper=stepper)
    ds = rec.memory_dataset({"drive_json": drive.model_dump_json()})
    return ds, first.wall_time_s, second.wall_time_s


def passage(ds, pulley: int, lo_deg: float, hi_deg: float) -> dict:
    """The contact point with the most samples in [lo_deg, hi_deg) of wrap on ``pulley``, and
    its samples there (time [s], wrap angle [deg], set, relative tangential velocity [m/s],
    f_T / f_N)."""
    ang = np.degrees(ds["contact_wrap_angle_rad"].values)
    inside = (ds["contact_pulley"].values == pulley) & (ang >= lo_deg) & (ang < hi_deg)
    q = int(np.argmax(inside.sum(axis=0)))
    k = np.where(inside[:, q])[0]
    fN = ds["f_N_N_m"].values[k, q]
    return {"point": q, "time_s": ds["time"].values[k].tolist(), "wrap_deg": ang[k, q].tolist(),
            "set": ds["contact_set"].values[k, q].astype(int).tolist(),
            "gT_dot_m_s": ds["gT_dot_m_s"].values[k, q].tolist(),
            "fT_over_fN": (ds["f_T_N_m"].values[k, q] / np.where(fN > 0, fN, np.nan)).tolist()}


def stick_runs(p: dict) -> list[tuple[float, float]]:
    """The wrap-angle intervals [deg] over which the point of :func:`passage` sticks."""
    out, start = [], None
    for a, s in zip(p["wrap_deg"], p["set"]):
        if s == 3 and start is None:
            start = a
        elif s != 3 and start is not None:
            out.append((start, a))
            start = None
    if start is not None:
        out.append((start, p["wrap_deg"][-1]))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("drive", type=Path)
    ap.add_argument("--settle", type=float, default=1.0, help="time integrated before recording [s]")
    ap.add_argument("--span", type=float, default=0.01, help="recorded time [s]")
    ap.add_argument("--every", type=int, default=4, help="steps between two samples")
    ap.add_argument("--pulley", type=int, default=1)
    ap.add_argument("--from-deg", type=float, default=105.0)
    ap.add_argument("--to-deg", type=float, default=140.0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="change a key of the drive file")
    ap.add_argument("--nc", type=Path, help="write the recorded window here (NetCDF)")
    ap.add_argument("--json", type=Path, help="write the passage and the lines here")
    a = ap.parse_args(argv)
    ds, wall1, wall2 = fine_window(drive_with(a.drive, a.set), a.settle, a.span, a.every)
    if a.nc:
        ds.to_netcdf(a.nc)
    p = passage(ds, a.pulley, a.from_deg, a.to_deg)
    t = ds["time"].values
    lines = [tension_lines(t, ds["span_tension_N"].values[:, s], 3) for s in range(ds.sizes["span"])]
    print(f"{a.drive}: settled to {a.settle} s in {wall1:.1f} s, recorded {a.span} s every {a.every} steps "
          f"({1e6 * (t[1] - t[0]):.3g} us) in {wall2:.1f} s")
    for s, ln in enumerate(lines):
        print(f"  span {s}: mid-span axial force lines " + ", ".join(f"{f:.0f} Hz {x:.2f} N" for f, x in ln)
              + f" (resolution {1.0 / (t[-1] - t[0]):.0f} Hz)")
    print(f"  contact point {p['point']} on pulley {a.pulley}, {a.from_deg}-{a.to_deg} deg: sticks over "
          + ", ".join(f"{x:.1f}-{y:.1f}" for x, y in stick_runs(p)) + " deg")
    slide = [(w, v, f) for w, s, v, f in zip(p["wrap_deg"], p["set"], p["gT_dot_m_s"], p["fT_over_fN"]) if s == 2]
    if slide:
        w, v, f = max(slide, key=lambda x: abs(x[1]))
        print(f"  fastest sliding sample: {v:+.4f} m/s at {w:.1f} deg (f_T / f_N {f:+.3f})")
    if a.json:
        a.json.write_text(json.dumps({"drive": str(a.drive), "set": a.set, "settle_s": a.settle, "span_s": a.span,
                                      "every_steps": a.every, "span_lines": lines, "passage": p,
                                      "stick_runs_deg": stick_runs(p)}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
