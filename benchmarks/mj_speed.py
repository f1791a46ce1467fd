"""Cost per Moreau-Jean step (issue 10), as ``bench.py``'s ``moreau_scaling`` but with more
steps and repeats: ``examples/cepon2009_moreau.toml`` with N elements, ``--spin`` s from rest,
then ``--steps`` steps timed (processor and wall), repeated ``--repeats`` times from the same
state (a copy of the system each time); the least of the repeats, and the exponent of the
processor time per simulated second fitted over the element counts (least squares in log-log).
The first call of the stepper (loading or compiling the kernels) is timed apart."""

from __future__ import annotations

import argparse
import json
import os
import time
import tomllib
from pathlib import Path

import numpy as np

EXAMPLE_MJ = Path(__file__).resolve().parent.parent / "examples" / "cepon2009_moreau.toml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--elements", type=int, nargs="*", default=[40, 80, 160])
    ap.add_argument("--spin", type=float, default=0.05)
    ap.add_argument("--steps", type=int, nargs="*", default=None)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    a = ap.parse_args()
    t0 = time.perf_counter()
    from beltdrive.engine import build
    from beltdrive.engine.moreau_system import with_moreau
    from beltdrive.model import parse_drive
    rows = []
    first_call = None
    for i, n in enumerate(a.elements):
        data = tomllib.loads(EXAMPLE_MJ.read_text())
        data["belt"]["elements"] = n
        drive = parse_drive(data)
        h = drive.solver.step_s
        sysm = with_moreau(build(drive))
        if first_call is None:
            c0 = time.perf_counter()
            s1 = sysm.copy()
            s1.stepper(s1.model, s1.data, s1.y0.copy(), 0.0, h, 0, 1)
            first_call = time.perf_counter() - c0
        n_spin = int(round(a.spin / h))
        k, y, st = sysm.stepper(sysm.model, sysm.data, sysm.y0.copy(), 0.0, h, 0, n_spin)
        steps = a.steps[i] if a.steps else max(100, int(3000 * (40 / n) ** 2))
        cpus, walls = [], []
        for _ in range(a.repeats):
            s2 = sysm.copy()
            c0 = time.process_time()
            w0 = time.perf_counter()
            k2, y2, st2 = s2.stepper(s2.model, s2.data, y.copy(), 0.0, h, n_spin, n_spin + steps)
            walls.append((time.perf_counter() - w0) / steps * 1e6)
            cpus.append((time.process_time() - c0) / steps * 1e6)
            assert st2 == 0
        cnt = s2.contact_counters()
        rows.append({"elements": n, "steps": steps, "cpu_us_per_step": min(cpus), "wall_us_per_step": min(walls),
                     "cpus": cpus, "walls": walls, "max_lcp_size": cnt["max_lcp_size"],
                     "lemke_calls": cnt["lemke_calls"], "load": os.getloadavg()[0]})
        print(f"{n:4d} elements: {min(cpus):8.1f} us/step processor, {min(walls):8.1f} wall "
              f"(repeats {', '.join(f'{c:.0f}' for c in cpus)}), LCP size {cnt['max_lcp_size']}, "
              f"load {os.getloadavg()[0]:.2f}", flush=True)
    x = np.log([r["elements"] for r in rows])
    yv = np.log([r["cpu_us_per_step"] for r in rows])
    expo = float(np.polyfit(x, yv, 1)[0]) if len(rows) > 1 else float("nan")
    yw = np.log([r["wall_us_per_step"] for r in rows])
    expw = float(np.polyfit(x, yw, 1)[0]) if len(rows) > 1 else float("nan")
    print(f"exponent (processor) {expo:.2f}, (wall) {expw:.2f}; first stepper call {first_call:.1f} s, "
          f"script total {time.perf_counter() - t0:.1f} s")
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "exponent_cpu": expo, "exponent_wall": expw,
                                            "first_call_s": first_call}, indent=1))


if __name__ == "__main__":
    main()
