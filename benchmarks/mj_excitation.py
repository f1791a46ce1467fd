"""The 10 Hz response of the span tensions under the driver speed of Eq. (43) with Moreau-Jean
(issue 10, *Accuracy*: "the 10 Hz component of the tight-span tension over t in [1, 1.5] s within
3 % in amplitude and 10 degrees in phase" of the RK4 run).

Runs ``examples/cepon2009_moreau.toml`` with the driver's profile replaced by Eq. (43)
(60 + 10 sin(20 pi t) rad/s after the 0.3 s ramp, :data:`beltdrive.reproduce.EXCITATION_PROFILE`)
for each ``THETA:STEP`` of ``--cases``, fits ``T(t) = c + a cos(20 pi t) + b sin(20 pi t)`` by least
squares to each span's ``span_tension_N`` over the window 1.0-1.5 s, and prints the amplitude
``A = hypot(a, b)`` and the phase ``phi = atan2(-b, a)`` [deg] of ``T = c + A cos(20 pi t + phi)``
(the README's convention) beside the RK4 values of docs/moreau_jean.md (5e-6 s, the paper's method).  Too long for the test
suite (about 15-40 s per case).

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/mj_excitation.py --cases 0.6:5e-5,0.503:5e-5
        [--out /tmp/mj_excitation] [--json FILE]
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

from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.reproduce import EXCITATION_PROFILE  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "cepon2009_moreau.toml"
WINDOW = (1.0, 1.5)
FREQ_HZ = 10.0
#: RK4 at 5e-6 s (docs/moreau_jean.md, *Excitation of Eq. (43)*): amplitude [N], phase [deg] per span
RK4 = {"tight": (106.22, -0.72), "slack": (70.03, 176.40)}


def harmonic(t: np.ndarray, x: np.ndarray, f: float = FREQ_HZ) -> tuple[float, float]:
    """Amplitude A and phase phi [deg] of the least-squares fit ``c + A cos(2 pi f t + phi)``
    (= ``c + a cos(2 pi f t) + b sin(2 pi f t)``) of x(t)."""
    w = 2 * math.pi * f
    A = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    c, a, b = np.linalg.lstsq(A, x, rcond=None)[0]
    return float(math.hypot(a, b)), float(math.degrees(math.atan2(-b, a)))


def run_case(theta: float, h: float, out: Path, gamma: float | None = None) -> dict:
    import xarray as xr

    data = tomllib.loads(EXAMPLE.read_text())
    data["solver"]["theta"] = theta
    data["solver"]["step_s"] = h
    if gamma is not None:  # else the example's gap stabilisation
        data["solver"]["gap_stabilisation"] = gamma
    gamma = data["solver"].get("gap_stabilisation")
    data["name"] = "cepon2009_moreau_excitation"
    for p in data["pulleys"]:
        if p["name"] == "driver":
            p["drive"] = {"kind": "speed", "profile": dict(EXCITATION_PROFILE)}
    drive = parse_drive(data, name=data["name"])
    d = out / f"theta{theta:g}_h{h:g}_gamma{gamma}"
    t0 = time.perf_counter()
    res = simulate(drive, out_dir=d, progress=False)
    wall = time.perf_counter() - t0
    with xr.open_dataset(d / "results.nc") as ds:
        sel = ds.sel(time=slice(*WINDOW))
        t = sel["time"].values
        T = sel["span_tension_N"].values
    # spans in running order: 0 driver -> driven (slack), 1 driven -> driver (tight)
    row = {"theta": theta, "step_s": h, "gap_stabilisation": gamma, "status": res.summary["status"], "wall_time_s": wall,
           "lcp_failures": res.summary["contact"]["lcp_failures"]}
    for name, s in (("slack", 0), ("tight", 1)):
        amp, ph = harmonic(t, T[:, s])
        ra, rp = RK4[name]
        row[name] = {"amplitude_N": amp, "phase_deg": ph, "amplitude_vs_rk4": amp / ra - 1.0,
                     "phase_vs_rk4_deg": (ph - rp + 180.0) % 360.0 - 180.0}
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", default="0.503:2e-4", help="THETA:STEP[:GAMMA],... (GAMMA: solver.gap_stabilisation, "
                    "default the example's)")
    ap.add_argument("--out", type=Path, default=Path("/tmp/mj_excitation"))
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    rows = []
    for c in a.cases.split(","):
        v = [float(x) for x in c.split(":")]
        rows.append(run_case(v[0], v[1], a.out, *v[2:]))
    print("| theta | step [s] | gamma | tight: amplitude [N], phase [deg] (vs RK4) | slack: amplitude, phase (vs RK4) |")
    print("|---|---|---|---|---|")
    for r in rows:
        cells = [f"{r[s]['amplitude_N']:.2f} N, {r[s]['phase_deg']:.2f} deg ({100 * r[s]['amplitude_vs_rk4']:+.2f} %, "
                 f"{r[s]['phase_vs_rk4_deg']:+.2f} deg)" for s in ("tight", "slack")]
        print(f"| {r['theta']:g} | {r['step_s']:g} | {r['gap_stabilisation']} | {cells[0]} | {cells[1]} |")
    if a.json:
        a.json.write_text(json.dumps({"rk4": RK4, "window_s": WINDOW, "runs": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
