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
followed).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from beltdrive.element import shape
from beltdrive.engine.build import belt_path_of, natural_length_of
from beltdrive.geometry import stretch_from_tension
from beltdrive.model import parse_drive
from beltdrive.report import tension_lines

#: stations along each span, fractions of its length
STATIONS = (0.25, 0.5, 0.75)
#: Hermite sample points per element
SAMPLES = 41


def string_modes(T: float, lam: float, rhoA: float, EI: float, l: float, v: float, n_max: int = 4) -> list[float]:
    """Natural frequencies [Hz] of the first ``n_max`` transverse modes of a moving string (module
    docstring): tension T [N], stretch lam, mass per unstretched length rhoA [kg/m], bending
    stiffness EI [N m^2], length l [m], speed v [m/s]."""
    c = math.sqrt(T * lam / rhoA)
    return [n * (c * c - v * v) / (2.0 * l * c) * math.sqrt(1.0 + EI * (n * math.pi / l) ** 2 / T)
            for n in range(1, n_max + 1)]


def span_displacements(nodes: np.ndarray, L: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Transverse displacement [m] at the ``STATIONS`` of the span ``start``-``end`` for each output
    time of ``nodes`` (time, node, [x, y, dx/dX, dy/dX]) of a closed belt of elements of length L."""
    e = (end - start) / np.linalg.norm(end - start)
    nrm = np.array([-e[1], e[0]])
    l = float(np.linalg.norm(end - start))
    S = shape(np.linspace(0.0, 1.0, SAMPLES), L)
    out = np.full((nodes.shape[0], len(STATIONS)), np.nan)
    for k in range(nodes.shape[0]):
        ri = nodes[k]
        rj = np.roll(ri, -1, axis=0)
        X = S[:, 0, None] * ri[None, :, 0] + S[:, 1, None] * ri[None, :, 2] + S[:, 2, None] * rj[None, :, 0] + S[:, 3, None] * rj[None, :, 2]
        Y = S[:, 0, None] * ri[None, :, 1] + S[:, 1, None] * ri[None, :, 3] + S[:, 2, None] * rj[None, :, 1] + S[:, 3, None] * rj[None, :, 3]
        d = np.stack([X.ravel() - start[0], Y.ravel() - start[1]], axis=1)
        u = d @ e
        w = d @ nrm
        m = (u > -0.05 * l) & (u < 1.05 * l) & (np.abs(w) < 0.1 * l)
        o = np.argsort(u[m])
        out[k] = np.interp(np.array(STATIONS) * l, u[m][o], w[m][o])
    return out


def analyse(run: Path, n_lines: int = 3) -> dict:
    import xarray as xr

    with xr.open_dataset(run / "results.nc") as ds:
        drive = parse_drive(json.loads(ds.attrs["drive_json"]))
        summary = json.loads((run / "summary.json").read_text())
        w0, w1 = summary.get("window_s") or drive.output.window_s
        sel = ds.sel(time=slice(w0, w1)).load()
    t = sel["time"].values
    b = drive.belt
    path = belt_path_of(drive)
    L = natural_length_of(drive, path) / b.elements
    rhoA = b.density_kg_m3 * b.area_m2
    EA = b.youngs_modulus_Pa * b.area_m2
    EI = b.youngs_modulus_Pa * b.inertia_m4
    route = b.route or [p.name for p in drive.pulleys]
    pulleys = {p.name: p for p in drive.pulleys}
    spans = []
    for i, sp in enumerate(path.spans):
        T = float(np.mean(sel["span_tension_N"].values[:, i]))
        lam = float(stretch_from_tension(EA, T))
        to = pulleys[route[sp.to_pulley]]
        omega = float(np.mean(np.abs(sel["omega_rad_s"].values[:, drive.pulleys.index(to)])))
        v = omega * to.radius_m
        w = span_displacements(sel["nodes"].values, L, np.asarray(sp.start), np.asarray(sp.end))
        stations = []
        for s, frac in enumerate(STATIONS):
            ws = w[:, s] - np.mean(w[:, s])
            stations.append({"fraction": frac, "std_um": float(np.std(ws) * 1e6),
                             "lines_Hz_um": [(f, a * 1e6) for f, a in tension_lines(t, ws, n_lines)]})
        spans.append({"from": route[sp.from_pulley], "to": route[sp.to_pulley], "length_m": float(sp.length),
                      "tension_N": T, "speed_m_s": v,
                      "string_modes_Hz": string_modes(T, lam, rhoA, EI, float(sp.length), v),
                      "transverse": stations,
                      "tension_lines_Hz_N": tension_lines(t, sel["span_tension_N"].values[:, i], n_lines)})
    return {"run": str(run), "window_s": [w0, w1], "nyquist_Hz": 0.5 / float(np.median(np.diff(t))), "spans": spans}


def run_dir_arguments(doc: str, argv=None) -> argparse.Namespace:
    """The command line of a script that reads finished runs: ``RUN_DIR [RUN_DIR ...]
    [--json FILE]`` (``args.runs``, ``args.json``), described by the first paragraph of ``doc``."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="beltdrive run directories")
    ap.add_argument("--json", type=Path, help="write the results to this file")
    return ap.parse_args(argv)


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
    if args.json:
        args.json.write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
