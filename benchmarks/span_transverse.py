"""The free spans' transverse vibration in finished runs, against the moving string's modes (issue 13).

For each ``beltdrive run`` directory and each free span, the belt's lab-frame transverse
displacement w [m] (normal to the span's initial tangent line) at 1/4, 1/2 and 3/4 of the span,
from the output nodes with the element's Hermite (ANCF) interpolation, and its strongest lines
over the averaging window (Hann-windowed FFT, :func:`beltdrive.report.tension_lines`). Beside
them, the natural frequencies of a moving string with bending stiffness, pinned at the tangent
points,

    f_n = n (c^2 - v^2) / (2 l c) * sqrt(1 + EI (n pi / l)^2 / T),   c = sqrt(T lambda / (rho A)),

with the span's mean mid-span tension T, its stretch lambda (the belt's force law), the span
length l and the belt speed v (the surface speed of the pulley the span runs onto: its stick
zone carries the span's tension), and the lines of the span's mid-span axial force
(``span_tension_N``). The outputs must resolve the lines (an ``output_interval_s`` of 1 ms
resolves up to 500 Hz).

    PYTHONPATH=src python benchmarks/span_transverse.py RUN_DIR [RUN_DIR ...] [--json FILE]

Pulley centres are taken where the drive puts them (eccentric or moving pulleys are not
followed). The measurement is :func:`beltdrive.report.span_transverse_lines`, which `beltdrive
report` prints too; this script prints three lines per station and writes them as JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from beltdrive.engine.build import belt_path_of
from beltdrive.model import parse_drive
from beltdrive.report import span_transverse_lines, tension_lines

def analyse(run: Path, n_lines: int = 3) -> dict:
    """Per free span of the run: length, mean mid-span tension, the belt speed there, the string
    modes, the transverse lines at the stations (:func:`beltdrive.report.span_transverse_lines`,
    in um) and the mid-span tension's lines."""
    import xarray as xr

    with xr.open_dataset(run / "results.nc") as ds:
        drive = parse_drive(json.loads(ds.attrs["drive_json"]))
        summary = json.loads((run / "summary.json").read_text())
        w0, w1 = summary.get("window_s") or drive.output.window_s
        sel = ds.sel(time=slice(w0, w1)).load()
    t = sel["time"].values
    route = drive.belt.route or [p.name for p in drive.pulleys]
    trans = span_transverse_lines(sel, drive, (w0, w1), n_lines)
    spans = []
    for i, (sp, tr) in enumerate(zip(belt_path_of(drive).spans, trans)):
        stations = [{"fraction": x["fraction"], "std_um": x["std_m"] * 1e6,
                     "lines_Hz_um": [(f, a * 1e6) for f, a in x["lines"]]} for x in tr["stations"]]
        spans.append({"from": route[sp.from_pulley], "to": route[sp.to_pulley], "length_m": float(sp.length),
                      "tension_N": float(np.mean(sel["span_tension_N"].values[:, i])),
                      "string_modes_Hz": tr["string_modes_Hz"], "transverse": stations,
                      "tension_lines_Hz_N": tension_lines(t, sel["span_tension_N"].values[:, i], n_lines)})
    return {"run": str(run), "window_s": [w0, w1], "nyquist_Hz": 0.5 / float(np.median(np.diff(t))), "spans": spans}


def run_dir_arguments(doc: str, argv=None, extra=()) -> argparse.Namespace:
    """The command line of a script that reads finished runs: ``RUN_DIR [RUN_DIR ...]
    [--json FILE]`` (``args.runs``, ``args.json``) and the ``extra`` (option, help) file options,
    described by the first paragraph of ``doc``."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="beltdrive run directories")
    ap.add_argument("--json", type=Path, help="write the results to this file")
    for opt, text in extra:
        ap.add_argument(opt, type=Path, help=text)
    return ap.parse_args(argv)


def write_rows(path: Path | None, rows) -> int:
    """Write ``rows`` as JSON to ``path`` (the scripts' ``--json``) when one is given; exit status 0."""
    if path:
        path.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


def fmt3(v) -> str:
    """A ratio with three decimals, or "-" where there is none."""
    return "-" if v is None else f"{v:.3f}"


def main(argv=None) -> int:
    args = run_dir_arguments(__doc__, argv)
    res = [analyse(r) for r in args.runs]
    for r in res:
        print(f"{r['run']} (window {r['window_s'][0]}-{r['window_s'][1]} s, lines resolved below {r['nyquist_Hz']:.0f} Hz)")
        for sp in r["spans"]:
            modes = ", ".join(f"{f:.0f}" for f in sp["string_modes_Hz"])
            print(f"  span {sp['from']} -> {sp['to']}: T {sp['tension_N']:.0f} N, string modes {modes} Hz")
            for st in sp["transverse"]:
                lines = ", ".join(f"{f:.0f} Hz {a:.0f} um" for f, a in st["lines_Hz_um"])
                print(f"    w at {st['fraction']:.2f} l: std {st['std_um']:.0f} um; {lines}")
            lines = ", ".join(f"{f:.0f} Hz {a:.2f} N" for f, a in sp["tension_lines_Hz_N"])
            print(f"    mid-span tension: {lines}")
    return write_rows(args.json, res)


if __name__ == "__main__":
    sys.exit(main())
