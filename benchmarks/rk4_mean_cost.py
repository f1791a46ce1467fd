"""What RK4's interval-mean contact forces cost (``output.contact_forces = "interval_mean"``,
:mod:`beltdrive.engine.rk4_mean`) against RK4's forces at the sample (measurement script, not a
test).

``examples/cepon2009_steady.toml`` with ``--elements`` N (and the step of ``--step-s``): ``--spin`` s from rest with the plain
stepper, then ``--steps`` steps from that state timed with each stepper, the two alternating
``--repeats`` times (a copy of the system each time, processor time); the median per step of
each and their ratio.  The first call of each stepper (loading or compiling its kernels) is
timed apart.  Both steppers give the same state to the last bit (checked here at every repeat).

    PYTHONPATH=src python benchmarks/rk4_mean_cost.py [--elements 40 60] [--steps 4000] [--repeats 5] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import platform
import time
import tomllib
from pathlib import Path

import numpy as np

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "cepon2009_steady.toml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, nargs="*", default=[40, 60])
    ap.add_argument("--spin", type=float, default=0.05, help="simulated seconds from rest before the timing")
    ap.add_argument("--step-s", type=float, nargs="*", default=None,
                    help="the step of each element count [s] (default: 5e-6 at 40 elements, 2.5e-6 at 60, "
                         "1.25e-6 at 80, as the issue-13 runs; else the example's)")
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", help="write the rows to this file")
    a = ap.parse_args(argv)
    from beltdrive.engine import build
    from beltdrive.engine.integrate import rk4_steps
    from beltdrive.model import parse_drive
    from beltdrive.simulation import integrated_system

    rows = []
    default_step = {40: 5e-6, 60: 2.5e-6, 80: 1.25e-6}
    for i, n in enumerate(a.elements):
        data = tomllib.loads(EXAMPLE.read_text())
        data["belt"]["elements"] = n
        data["solver"]["step_s"] = a.step_s[i] if a.step_s else default_step.get(n, data["solver"]["step_s"])
        data.setdefault("output", {})["contact_forces"] = "interval_mean"
        drive = parse_drive(data)
        h = drive.solver.step_s
        mean = integrated_system(drive, build(drive))
        first = {}
        for name, step in (("at_sample", lambda s, y, k0, k1: rk4_steps(s.model, s.data, y, 0.0, h, k0, k1)),
                           ("interval_mean", lambda s, y, k0, k1: s.stepper(s.model, s.data, y, 0.0, h, k0, k1))):
            s1 = mean.copy()
            c0 = time.perf_counter()
            step(s1, s1.y0.copy(), 0, 1)
            first[name] = time.perf_counter() - c0
        n_spin = int(round(a.spin / h))
        k, y, st = rk4_steps(mean.model, mean.data, mean.y0.copy(), 0.0, h, 0, n_spin)
        assert st == 0, f"the spin-up failed at step {k} (status {st})"
        per = {"at_sample": [], "interval_mean": []}
        for _ in range(a.repeats):
            ends = {}
            for name in per:
                s2 = mean.copy()
                c0 = time.process_time()
                if name == "at_sample":
                    k2, y2, st2 = rk4_steps(s2.model, s2.data, y.copy(), 0.0, h, n_spin, n_spin + a.steps)
                else:
                    k2, y2, st2 = s2.stepper(s2.model, s2.data, y.copy(), 0.0, h, n_spin, n_spin + a.steps)
                per[name].append((time.process_time() - c0) / a.steps * 1e6)
                assert st2 == 0
                ends[name] = y2
            assert np.array_equal(ends["at_sample"], ends["interval_mean"]), "the steppers' states differ"
        med = {name: float(np.median(v)) for name, v in per.items()}
        row = {"elements": n, "step_s": h, "steps": a.steps, "repeats": a.repeats, "spin_s": a.spin,
               "cpu_us_per_step": per, "median_us_per_step": med,
               "ratio_interval_mean_to_at_sample": med["interval_mean"] / med["at_sample"],
               "first_call_s": first, "machine": platform.processor() or platform.machine()}
        rows.append(row)
        print(f"{n} elements: at_sample {med['at_sample']:.1f} us/step, interval_mean {med['interval_mean']:.1f} "
              f"us/step (x{row['ratio_interval_mean_to_at_sample']:.3f}; medians of {a.repeats}, processor time); "
              f"first calls {first['at_sample']:.2f} / {first['interval_mean']:.2f} s")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
