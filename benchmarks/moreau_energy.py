"""Energy balance of the Moreau-Jean example against theta and the step (issue 10, *Accuracy*:
"over a run, the work of the drives equals the change of kinetic and strain energy plus the
energy dissipated by damping and friction within 1 %"); too long for the test suite.

Runs ``examples/cepon2009_moreau.toml`` (the paper's drive, 40 elements, 1.5 s) with each
(theta, step) of ``CASES`` by :func:`beltdrive.simulation.simulate` into ``--out/theta_h``, and
records per run: the energy balance of :func:`beltdrive.energy.energy_balance` over the whole
run and over the summary's window (1.0-1.5 s), with the method's own dissipation and the
quadrature error that make up the residual; and the steady numbers of ``beltdrive report``
(driver torque, spans, speed loss against creep kinematics, stick/slip zones, penetration, LCP
failures) to hold against the RK4 reference.  Writes ``benchmarks/moreau_energy.json`` and
prints a table.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/moreau_energy.py [--out /tmp/mj_energy]
        [--cases THETA:STEP[:GAMMA],... --json OTHER.json]   (GAMMA: solver.gap_stabilisation,
        default the example's)
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.report import steady_report  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "cepon2009_moreau.toml"
#: (theta, step [s][, gap stabilisation]) of the runs: the step study of the example's theta and
#: gap stabilisation (0.503, 1/2; the example's step 2.5e-4 s first), its gap stabilisation of 1,
#: and the example's settings until 2026-12-23 (0.6, 5e-5 s, 1) with 1/2
CASES = [(0.503, 2.5e-4), (0.503, 4e-4), (0.503, 3.125e-4), (0.503, 2e-4), (0.503, 1e-4), (0.503, 5e-5),
         (0.503, 2.5e-5), (0.503, 2.5e-4, 1.0), (0.6, 5e-5, 1.0), (0.6, 5e-5)]


def run_case(theta: float, h: float, out: Path, gamma: float | None = None) -> dict:
    data = tomllib.loads(EXAMPLE.read_text())
    data["solver"]["theta"] = theta
    data["solver"]["step_s"] = h
    if gamma is not None:  # else the example's gap stabilisation
        data["solver"]["gap_stabilisation"] = gamma
    gamma = data["solver"].get("gap_stabilisation")
    drive = parse_drive(data, name=data["name"])
    d = out / f"theta{theta:g}_h{h:g}_gamma{gamma}"
    t0 = time.perf_counter()
    res = simulate(drive, out_dir=d, progress=False)
    wall = time.perf_counter() - t0
    rep = steady_report(d)
    keep = ("driver_torque_mean_Nm", "tight_N", "slack_N", "speed_loss_rad_s", "speed_loss_creep_kinematics_rad_s",
            "max_penetration_m", "zones")
    return {"theta": theta, "step_s": h, "gap_stabilisation": gamma, "status": res.summary["status"], "wall_time_s": wall,
            "lcp_failures": res.summary["contact"]["lcp_failures"],
            "energy_balance": res.summary.get("energy_balance"), **{k: rep.get(k) for k in keep}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="/tmp/mj_energy")
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "moreau_energy.json"))
    ap.add_argument("--cases", help="theta:step[:gamma] instead of CASES, e.g. 0.505:2.5e-5,0.51:2.5e-5:1")
    args = ap.parse_args(argv)
    cases = ([tuple(float(v) for v in c.split(":")) for c in args.cases.split(",")] if args.cases else CASES)
    rows = [run_case(c[0], c[1], Path(args.out), *c[2:]) for c in cases]
    doc = {"example": str(EXAMPLE.relative_to(ROOT)), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
           "load_average": os.getloadavg()[0], "cpus": os.cpu_count(), "runs": rows}
    Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
    print("| theta | step [s] | gamma | residual, run / window | method's dissipation, quadrature error (run) [J] | "
          "driver torque [N m] | tight / slack [N] | speed loss run / creep [rad/s] | stick -> slip driver / "
          "driven [deg] | max penetration [m] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        eb = r["energy_balance"]
        ends = []
        for z in r["zones"].values():
            ends.append(next((f"{s[1]:.0f}" for s in z if s[0] == "slip"), "-"))
        print(f"| {r['theta']:g} | {r['step_s']:g} | {r['gap_stabilisation']} | "
              f"{100 * eb['run']['relative_residual']:.2f} % / "
              f"{100 * eb['window']['relative_residual']:.2f} % | {eb['run']['numerical_dissipation_J']:.3g}, "
              f"{eb['run']['quadrature_error_J']:.3g} | {r['driver_torque_mean_Nm']:.4f} | {r['tight_N']:.2f} / "
              f"{r['slack_N']:.2f} | {r['speed_loss_rad_s']:.4f} / {r['speed_loss_creep_kinematics_rad_s']:.4f} | "
              f"{' / '.join(ends)} | {r['max_penetration_m']:.3g} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
