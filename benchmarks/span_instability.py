"""Is the steady state of the paper's drive stable? (issue 13)

The spans of the paper's drive ring at about 336 Hz (slack span) and 375 Hz (tight span), their
first longitudinal modes held at the stick zone they run onto and free at the slip zone they
leave (docs/stick_zone_friction.md, item 6). This script asks whether that ringing
is an instability of the steady state or a response to the start-up:

1. Moreau-Jean at the example's step (``examples/cepon2009_moreau.toml``, 2.5e-4 s), which
   rings least, runs the paper's drive to 1.5 s; its final state is the *quiet* state.
2. From that state, with the loads held constant (speed 60 rad/s, torque -45 N m: the ramps'
   final values), each integrator of ``--runs`` continues for ``--t-end`` seconds with outputs
   every 1e-4 s (or every step, when that is longer).
3. Per span and per ``--window`` seconds: the amplitude [N] of the strongest line within
   +-15 Hz of the span's frequency (1 Hz grid), in the axial force at mid-span.

A line that grows from the quiet state in a run that is converged in its step is an
instability of the model, not of the start-up. About 40 s of RK4 per 0.4 s on one core.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/span_instability.py [--t-end 0.4]
        [--window 0.05] [--runs rk4 mj:2.5e-4 mj:5e-5] [--out /tmp/span_instability] [--json FILE]
        [--plot FILE.png]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from beltdrive.engine.build import build  # noqa: E402
from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RK4_EXAMPLE = ROOT / "examples" / "cepon2009_steady.toml"
MJ_EXAMPLE = ROOT / "examples" / "cepon2009_moreau.toml"
#: the spans' lines [Hz] (span 0: driver -> driven, the slack span; span 1: the tight span)
SPAN_LINES_HZ = (336.0, 375.0)


def quiet_state() -> np.ndarray:
    """The state of the Moreau-Jean example at 1.5 s."""
    data = tomllib.loads(MJ_EXAMPLE.read_text())
    data["solver"]["t_end_s"] = 1.5
    out = simulate(parse_drive(data, name="quiet"), out_dir=None, progress=False)
    if not out.success:
        raise RuntimeError(out.integration.message)
    return out.integration.y.copy()


def continued_drive(kind: str, t_end: float):
    """The paper's drive with constant loads, integrated by ``kind`` (``rk4``, or ``mj:STEP``)."""
    data = tomllib.loads(RK4_EXAMPLE.read_text())
    data["name"] = f"continued_{kind.replace(':', '_')}"
    data["pulleys"][0]["drive"] = {"kind": "speed", "profile": {"type": "constant", "value": 60.0}}
    data["pulleys"][1]["drive"] = {"kind": "torque", "profile": {"type": "constant", "value": -45.0}}
    data["solver"].update({"t_end_s": t_end, "output_interval_s": 1e-4})
    data["output"] = {"window_s": [0.0, t_end]}
    if kind.startswith("mj:"):
        step = float(kind[3:])
        mj = tomllib.loads(MJ_EXAMPLE.read_text())["solver"]
        data["solver"].update({"integrator": "moreau_jean", "theta": mj["theta"],
                               "gap_stabilisation": mj["gap_stabilisation"], "step_s": step,
                               "output_interval_s": max(step, 1e-4)})
    elif kind != "rk4":
        raise ValueError(f"--runs: unknown run {kind!r} (rk4 or mj:STEP)")
    return parse_drive(data, name=data["name"])


def line_amplitudes(t: np.ndarray, T: np.ndarray, f0: float, window: float) -> list[tuple[float, float, float]]:
    """Per window of ``window`` seconds: (start [s], amplitude [N], frequency [Hz]) of the
    strongest line of ``T`` within +-15 Hz of ``f0`` (1 Hz grid)."""
    out = []
    for t0 in np.arange(0.0, t[-1] - window + 1e-9, window):
        b = (t >= t0) & (t < t0 + window)
        x = T[b] - T[b].mean()
        best = (0.0, f0)
        for f in np.arange(f0 - 15.0, f0 + 15.5, 1.0):
            a = 2.0 * abs(np.mean(x * np.exp(-2j * np.pi * f * t[b])))
            best = max(best, (float(a), float(f)))
        out.append((float(t0), best[0], best[1]))
    return out


def plot(res: dict, path: Path) -> None:
    """The lines' amplitude against time, one panel per span, one curve per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharex=True)
    for s, ax in enumerate(axes):
        for kind, r in res.items():
            rows = np.array(r["spans"][str(s)])
            ax.plot(rows[:, 0], rows[:, 1], "o-", ms=3, label=kind)
        ax.set_title(f"{('slack', 'tight')[s]} span: line near {SPAN_LINES_HZ[s]:g} Hz")
        ax.set_xlabel("time from the quiet state [s] (start of each window)")
        ax.set_ylabel("amplitude of the mid-span tension line [N]")
        ax.set_ylim(bottom=0.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("paper's drive continued from Moreau-Jean's quiet steady state, loads held constant")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--t-end", type=float, default=0.4)
    ap.add_argument("--window", type=float, default=0.05)
    ap.add_argument("--runs", nargs="+", default=["rk4", "mj:2.5e-4", "mj:5e-5"])
    ap.add_argument("--out", type=Path, default=Path("/tmp/span_instability"))
    ap.add_argument("--json", type=Path)
    ap.add_argument("--plot", type=Path, help="write the figure (PNG) here")
    a = ap.parse_args(argv)
    import xarray as xr

    y = quiet_state()
    res = {}
    for kind in a.runs:
        drive = continued_drive(kind, a.t_end)
        sysm = dataclasses.replace(build(drive), y0=y)
        out_dir = a.out / kind.replace(":", "_")
        run = simulate(drive, out_dir=out_dir, progress=False, system=sysm)
        with xr.open_dataset(out_dir / "results.nc") as ds:
            t = ds["time"].values
            T = ds["span_tension_N"].values
        res[kind] = {"message": run.integration.message,
                     "spans": {str(s): line_amplitudes(t, T[:, s], f0, a.window) for s, f0 in enumerate(SPAN_LINES_HZ)}}
        for s, rows in res[kind]["spans"].items():
            name = ("slack", "tight")[int(s)]
            print(f"{kind}, {name} span: " + " ".join(f"{t0:.2f} s {A:.2f} N" for t0, A, _ in rows))
    if a.json:
        a.json.write_text(json.dumps({"t_end_s": a.t_end, "window_s": a.window, "runs": res}, indent=1))
    if a.plot:
        plot(res, a.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
