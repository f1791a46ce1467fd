"""How much stick-zone friction scatter does the entering span's vibration explain? (issue 13)

For finished runs (``beltdrive run`` directories), per pulley: the strongest line (frequency f
[Hz], amplitude A [N]; Hann-windowed FFT over the averaging window) of the axial force at the
middle of the span that runs onto the pulley, the rate f_p [Hz] at which the contact points of
``contact.points`` pass 60 deg of wrap, and the scatter ratio that this line alone leaves in the
stick zone if every belt segment between two neighbouring points locks in the span's tension at
the moment it passes (``benchmarks/span_lockin.py`` tests that assumption passage by passage):
a line sampled at f_p gives steps of 2 A |sin(pi f / f_p)| between neighbouring segments, i.e.

    line_ratio = sqrt(2) A |sin(pi f / f_p)| / ds / f_N,

with ds the stretched point spacing (``point_spacing_deg`` of
:func:`beltdrive.report.stick_friction_scatter` times R) and f_N the zone's mean normal force
per unit length. Printed beside ``core_ratio`` (the zone without its last spacing) and the rest
``sqrt(core_ratio^2 - line_ratio^2)`` where it is real, and the line's ratio in a continuous stick
zone (the limit f_p -> infinity: the frozen tension's gradient 2 pi f A / v, v = f_p ds). The outputs must resolve the line
(``output_interval_s`` of 1 ms resolves up to 500 Hz; the spans' lines lie at 330-380 Hz on the
paper's drive).

    PYTHONPATH=src python benchmarks/span_sampling.py RUN_DIR [RUN_DIR ...] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from span_lockin import entering_spans  # noqa: E402

from beltdrive.engine.build import contact_points  # noqa: E402
from beltdrive.report import stick_friction_scatter, tension_lines  # noqa: E402
from beltdrive.model import parse_drive  # noqa: E402

#: the wrap angle whose passing times give the passing rate [deg]
PASS_DEG = 60.0


def passing_rate(ds, k: int, points: np.ndarray) -> float:
    """Passages per second of the points ``points`` across ``PASS_DEG`` of wrap on pulley ``k``."""
    on = ds["contact_pulley"].values[:, points] == k
    a = np.degrees(ds["contact_wrap_angle_rad"].values[:, points])
    cross = on[:-1] & on[1:] & (a[:-1] < PASS_DEG) & (a[1:] >= PASS_DEG)
    t = ds["time"].values
    return float(cross.sum() / (t[-1] - t[0]))


def run_drive(run: Path):
    """The drive of a finished run (the ``drive_json`` attribute of its ``results.nc``)."""
    import xarray as xr

    with xr.open_dataset(run / "results.nc") as ds:
        return parse_drive(json.loads(ds.attrs["drive_json"]))


def analyse_run(run: Path) -> dict:
    """Per pulley name: the line, the passing rate and the ratios of the module docstring."""
    import xarray as xr

    summary = json.loads((run / "summary.json").read_text())
    window = tuple(summary["window_s"])
    drive = run_drive(run)
    spans = entering_spans(drive)
    _, _, always = contact_points(drive.contact.points, drive.contact.wrap_edge_points, drive.belt.elements)
    out = {}
    with xr.open_dataset(run / "results.nc") as ds:
        w = ds.sel(time=slice(*window)).load()
        t = w["time"].values
        for k, p in enumerate(drive.pulleys):
            sc = stick_friction_scatter(ds, k, window, drive=drive)
            if sc["core_ratio"] is None:
                continue
            f, A = tension_lines(t, w["span_tension_N"].values[:, spans[p.name]], 1)[0]
            fp = passing_rate(w, k, np.flatnonzero(always))
            ds_m = math.radians(sc["point_spacing_deg"]) * p.radius_m
            line = math.sqrt(2.0) * A * abs(math.sin(math.pi * f / fp)) / ds_m / sc["f_N_mean_N_m"]
            # the same line frozen into a continuous stick zone: its tension gradient 2 pi f A / v,
            # v = f_p ds the speed of the stuck belt (the limit of line_ratio as f_p -> infinity)
            line_cont = math.sqrt(2.0) * A * math.pi * f / (fp * ds_m) / sc["f_N_mean_N_m"]
            core = sc["core_ratio"]
            out[p.name] = {"span_line_Hz": f, "span_line_N": A, "passing_rate_Hz": fp, "spacing_m": ds_m,
                           "line_ratio": line, "line_ratio_continuous": line_cont, "ratio": sc["ratio"], "core_ratio": core,
                           "rest": math.sqrt(core * core - line * line) if core > line else None}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    res = {}
    print("| run | elements | pulley | span line | points pass at | line ratio | continuous | core ratio | rest | ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for run in a.runs:
        r = analyse_run(run)
        d = run_drive(run)
        n = d.belt.elements
        res[str(run)] = {"drive": d.name, "elements": n, "integrator": d.solver.integrator, "step_s": d.solver.step_s,
                         "wrap_edge_points": list(d.contact.wrap_edge_points),
                         "window_s": json.loads((run / "summary.json").read_text())["window_s"], "pulleys": r}
        for name, q in r.items():
            rest = f"{q['rest']:.3f}" if q["rest"] is not None else "-"
            print(f"| {run.name} | {n} | {name} | {q['span_line_Hz']:.0f} Hz, {q['span_line_N']:.2f} N | "
                  f"{q['passing_rate_Hz']:.1f} Hz | {q['line_ratio']:.3f} | {q['line_ratio_continuous']:.3f} | {q['core_ratio']:.3f} | {rest} | {q['ratio']:.3f} |")
    if a.json:
        a.json.write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
