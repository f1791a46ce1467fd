"""Steady states of the serpentine examples against creep theory, and the tensioner's response to a
speed step (issue 12, items 2 and 6; too long for the test suite).

Runs (one at a time, RK4, the examples' own mesh, step and window):

* ``three_pulley``: ``examples/tensioner_three_pulley.toml``;
* ``fead``: ``examples/fead_serpentine.toml``;
* ``fead_rest`` (not in the default set): the FEAD at rest with its belt's bending stiffness and
  with a hundredth of it, against the analytic rest state (the bending stiffness's offset);
* ``speed_step``: the three-pulley example with the driver's speed stepped from 60 to 80 rad/s
  (a 10 ms ramp at 0.45 s, run to 1.2 s), the arm angle against time drawn to
  ``benchmarks/tensioner_speed_step.png``, the swing and the settling measured against the
  analytic arm angles before and after.

Each steady run is written by :func:`beltdrive.simulation.simulate` to ``--out/NAME``
(``results.nc``, ``summary.json``; ``beltdrive report --out/NAME`` prints its report) and
checked by :func:`beltdrive.layout_checks.steady_checks` against
:func:`beltdrive.layout_steady.layout_steady_state` (``beltdrive analytic``): once from its
``summary.json`` (window means of samples 1 ms apart), once from a window of ``CHECK_WINDOW_S``
continuing the run with RK4-stage-averaged samples and speeds from the angles
(:func:`beltdrive.layout_checks.window_summary`; the required numbers).  Writes
``benchmarks/serpentine_steady.json`` (the checks and the wall times) and prints the tables.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/serpentine_steady.py [--only fead] \\
        [--out out/serpentine]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from beltdrive.layout_checks import format_checks, steady_checks, window_summary  # noqa: E402
from beltdrive.layout_steady import layout_steady_state, rest_state  # noqa: E402
from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: the check window continuing a steady run [s], and its sampling interval [s]
CHECK_WINDOW_S = 0.1
CHECK_INTERVAL_S = 5e-4
EXAMPLES = {"three_pulley": ROOT / "examples" / "tensioner_three_pulley.toml",
            "fead": ROOT / "examples" / "fead_serpentine.toml"}


def steady_run(name: str, out: Path, elements: int | None = None, step_s: float | None = None,
               window_s: float = CHECK_WINDOW_S, penalty_N_m: float | None = None) -> dict:
    """Run one example to its t_end (optionally on another mesh and step), check its window
    (``window_s`` [s] continuing the run) against the analytic steady state."""
    data = tomllib.loads(EXAMPLES[name].read_text())
    if elements is not None:
        data["belt"]["elements"] = elements
    if step_s is not None:
        data["solver"]["step_s"] = step_s
    if penalty_N_m is not None:
        data.setdefault("contact", {})["penalty_stiffness_N_m"] = penalty_N_m
    drive = parse_drive(data, name=data.get("name", name))
    t0 = time.perf_counter()
    res = simulate(drive, out_dir=out / name, progress=False)
    wall = time.perf_counter() - t0
    s = res.summary
    row = {"example": str(EXAMPLES[name].relative_to(ROOT)), "elements": drive.belt.elements,
           "step_s": drive.solver.step_s, "penalty_stiffness_N_m": drive.contact.penalty_stiffness_N_m, "t_end_s": s["t_end_s"], "window_s": s["window_s"],
           "status": s["status"], "wall_time_s": wall, "integration_wall_time_s": s["performance"]["wall_time_s"],
           "steps": s["performance"]["steps"], "out": str(out / name)}
    if s["status"] == "ok":
        ls = layout_steady_state(drive)
        # the run's own summary (samples 1 ms apart, RK4's first stage)
        row["checks_summary"] = steady_checks(drive, s, ls)
        # and a window continuing the run, sampled with RK4's stage averages every
        # CHECK_INTERVAL_S, speeds from the angles (layout_checks.window_summary)
        t1 = time.perf_counter()
        w = window_summary(res.system, res.integration.t, res.integration.y, window_s, CHECK_INTERVAL_S)
        w.pop("recorder")
        w.pop("y_end")
        row["check_window_wall_time_s"] = time.perf_counter() - t1
        row["check_window_s"] = window_s
        row["checks"] = steady_checks(drive, w, ls)
        row["check_window_summary"] = json.loads(json.dumps(w, default=float))
    return row


def speed_step_run(out: Path, step_at: float = 0.45, t_end: float = 1.2, ramp_s: float = 0.3) -> dict:
    """The three-pulley example, the driver's speed 60 -> 80 rad/s in 10 ms at ``step_at``: the arm's
    swing and its settling against the analytic arm angles at both speeds."""
    data = tomllib.loads(EXAMPLES["three_pulley"].read_text())
    w0, w1 = 60.0, 80.0
    data["pulleys"][0]["drive"] = {"kind": "speed", "profile": {
        "type": "table", "time_s": [0.0, ramp_s, step_at, step_at + 0.01], "value": [0.0, w0, w0, w1]}}
    data["solver"]["t_end_s"] = t_end
    tail = min(0.1, 0.5 * (t_end - step_at))
    data["output"] = {"window_s": [t_end - tail, t_end]}
    drive = parse_drive(data, name="tensioner_speed_step")
    before = json.loads(json.dumps(data))
    before["pulleys"][0]["drive"] = {"kind": "speed", "profile": {"type": "constant", "value": w0}}
    phi_0 = layout_steady_state(parse_drive(before)).tensioners["tensioner"].arm_angle_rad
    phi_1 = layout_steady_state(drive).tensioners["tensioner"].arm_angle_rad
    t0 = time.perf_counter()
    res = simulate(drive, out_dir=out / "speed_step", progress=False)
    wall = time.perf_counter() - t0
    ds = res.recorder.dataset()  # the whole run, read back from results.nc
    t = np.asarray(ds["time"].values, dtype=float)
    phi = np.asarray(ds["arm_angle_rad"].values, dtype=float)[:, 0]
    pre = (t >= step_at - min(0.1, 0.5 * step_at)) & (t < step_at)
    post = t >= step_at
    swing = float(np.max(np.abs(phi[post] - phi[pre].mean())))
    end = t >= t_end - tail
    dev = np.abs(phi - phi[end].mean())
    band = 0.05 * swing  # settled: within 5 % of the swing of the final angle for good
    outside = np.flatnonzero(post & (dev > band))
    settle = float(t[outside[-1]] - step_at) if len(outside) else 0.0
    _plot_step(t, phi, step_at, phi_0, phi_1, ROOT / "benchmarks" / "tensioner_speed_step.png")
    return {"step_at_s": step_at, "omega_before_rad_s": w0, "omega_after_rad_s": w1, "wall_time_s": wall,
            "status": res.summary["status"], "arm_angle_before_rad": float(phi[pre].mean()),
            "arm_angle_before_analytic_rad": phi_0, "arm_angle_end_rad": float(phi[end].mean()),
            "arm_angle_end_analytic_rad": phi_1, "swing_rad": swing, "settling_time_s": settle,
            "settling_band_rad": band, "rest_arm_angle_rad": rest_state(drive).arm_angle_rad,
            "plot": "benchmarks/tensioner_speed_step.png"}


def fead_rest(ei_factor: float, t_end: float = 0.06) -> dict:
    """``examples/fead_serpentine.toml`` at rest (crankshaft held at 0, loads off, the arm's dry
    friction off) from its rest state, the belt's bending stiffness times ``ei_factor``: where the
    arm and the spans settle against :func:`beltdrive.layout_steady.rest_state` (with the belt's
    bending stiffness, and without it: ``rest_arm_angle_straight_deg``)."""
    from beltdrive.engine import SaveAt, build, integrate
    from beltdrive.results import Recorder

    d = tomllib.loads(EXAMPLES["fead"].read_text())
    d["belt"]["inertia_m4"] *= ei_factor
    d["pulleys"][1]["tensioner"]["friction_torque_Nm"] = 0.0
    for p in d["pulleys"]:
        if p["name"] == "crank":
            p["drive"] = {"kind": "speed", "profile": {"type": "constant", "value": 0.0}}
        elif "drive" in p:
            p["drive"] = {"kind": "free"}
    drive = parse_drive(d)
    rs = rest_state(drive)
    rs0 = rest_state(drive, bending=False)
    s = build(drive)
    rec = Recorder(s, record_nodes=False)
    t0 = time.perf_counter()
    res = integrate(s.model, s.data, s.y0, t_end, drive.solver.step_s, SaveAt.interval(1e-3, drive.solver.step_s), rec)
    t = np.asarray(rec.times)
    late = t >= t_end - 0.02
    phi = np.stack(rec.data["arm_angle_rad"])[late, 0]
    sp = np.stack(rec.data["span_tension_N"])[late]
    return {"ei_factor": ei_factor, "status": res.message, "wall_time_s": time.perf_counter() - t0,
            "rest_arm_angle_deg": math.degrees(rs.arm_angle_rad), "rest_tension_N": rs.tension_N,
            "rest_arm_angle_straight_deg": math.degrees(rs0.arm_angle_rad), "rest_tension_straight_N": rs0.tension_N,
            "arm_angle_deg": math.degrees(float(phi.mean())), "span_tension_N": [float(x) for x in sp.mean(axis=0)]}


def _plot_step(t, phi, step_at, phi_0, phi_1, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, np.degrees(phi), lw=1.0, label="simulated arm angle")
    ax.axhline(math.degrees(phi_0), color="C1", ls="--", lw=0.8, label="analytic, 60 rad/s")
    ax.axhline(math.degrees(phi_1), color="C2", ls=":", lw=0.8, label="analytic, 80 rad/s")
    ax.axvline(step_at, color="k", lw=0.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("arm angle [deg]")
    ax.set_title("tensioner_three_pulley: driver speed 60 -> 80 rad/s at %.2f s" % step_at)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", choices=["three_pulley", "fead", "speed_step", "fead_rest"], action="append")
    ap.add_argument("--out", default="out/serpentine")
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "serpentine_steady.json"))
    ap.add_argument("--elements", type=int, help="a steady run on this mesh instead of the example's "
                    "(its entry is named NAME_<elements>el)")
    ap.add_argument("--step", type=float, help="with --elements: the RK4 step [s]")
    ap.add_argument("--penalty", type=float, help="a steady run with this contact.penalty_stiffness_N_m "
                    "(its entry is named NAME_kp<value>)")
    ap.add_argument("--window", type=float, default=CHECK_WINDOW_S,
                    help=f"the check window continuing each steady run [s] (default {CHECK_WINDOW_S:g})")
    args = ap.parse_args(argv)
    out = Path(args.out)
    jpath = Path(args.json)
    results = json.loads(jpath.read_text()) if jpath.is_file() else {}
    for name in args.only or ["three_pulley", "fead", "speed_step"]:  # fead_rest: --only
        if name == "fead_rest":
            row = {"status": "ok", "runs": [fead_rest(1.0), fead_rest(0.01)]}
            row["wall_time_s"] = sum(r["wall_time_s"] for r in row["runs"])
        else:
            row = speed_step_run(out) if name == "speed_step" else steady_run(name, out, args.elements, args.step, args.window, args.penalty)
        if args.elements is not None and name in ("three_pulley", "fead"):
            name = f"{name}_{args.elements}el"
        if args.penalty is not None and name.split("_")[0] in ("three", "fead"):
            name = f"{name}_kp{args.penalty:g}"
        results[name] = row
        results.setdefault("machine", {})[name] = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                                                   "load_average": os.getloadavg()[0], "cpus": os.cpu_count()}
        jpath.write_text(json.dumps(results, indent=1) + "\n")
        print(f"== {name}: {row['status']}, wall {row['wall_time_s']:.0f} s")
        if "checks" in row:
            print("-- from the run's summary.json (samples 1 ms apart):")
            print(format_checks(row["checks_summary"]))
            print(f"-- from a {args.window:g} s window continuing the run (RK4-stage averages every "
                  f"{CHECK_INTERVAL_S:g} s, speeds from the angles):")
            print(format_checks(row["checks"]))
        elif name in ("speed_step", "fead_rest"):
            print(json.dumps(row, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
