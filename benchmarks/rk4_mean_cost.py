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

import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from stepper_timing import (ISSUE13_STEP_S, first_call_s, machine, spin_up, time_alternating,  # noqa: E402
                            timing_parser, write_json)

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "cepon2009_steady.toml"


def main(argv=None) -> int:
    ap = timing_parser(__doc__, [40, 60])
    ap.add_argument("--step-s", type=float, nargs="*", default=None,
                    help="the step of each element count [s] (default: 5e-6 at 40 elements, 2.5e-6 at 60, "
                         "1.25e-6 at 80, as the issue-13 runs; else the example's)")
    a = ap.parse_args(argv)
    from beltdrive.engine import build
    from beltdrive.engine.integrate import rk4_steps
    from beltdrive.model import parse_drive
    from beltdrive.simulation import integrated_system

    rows = []
    for i, n in enumerate(a.elements):
        data = tomllib.loads(EXAMPLE.read_text())
        data["belt"]["elements"] = n
        data["solver"]["step_s"] = a.step_s[i] if a.step_s else ISSUE13_STEP_S.get(n, data["solver"]["step_s"])
        data.setdefault("output", {})["contact_forces"] = "interval_mean"
        drive = parse_drive(data)
        h = drive.solver.step_s
        mean = integrated_system(drive, build(drive))
        steppers = {"at_sample": rk4_steps, "interval_mean": mean.stepper}
        first = {name: first_call_s(mean, step, h) for name, step in steppers.items()}
        n_spin = int(round(a.spin / h))
        y = spin_up(mean, rk4_steps, h, n_spin)
        per, ends = time_alternating({name: (mean, step, y) for name, step in steppers.items()}, h, n_spin, a.steps,
                                     a.repeats)
        for end in ends:
            assert np.array_equal(end["at_sample"][1], end["interval_mean"][1]), "the steppers' states differ"
        med = {name: float(np.median(v)) for name, v in per.items()}
        row = {"elements": n, "step_s": h, "steps": a.steps, "repeats": a.repeats, "spin_s": a.spin,
               "cpu_us_per_step": per, "median_us_per_step": med,
               "ratio_interval_mean_to_at_sample": med["interval_mean"] / med["at_sample"],
               "first_call_s": first, "machine": machine()}
        rows.append(row)
        print(f"{n} elements: at_sample {med['at_sample']:.1f} us/step, interval_mean {med['interval_mean']:.1f} "
              f"us/step (x{row['ratio_interval_mean_to_at_sample']:.3f}; medians of {a.repeats}, processor time); "
              f"first calls {first['at_sample']:.2f} / {first['interval_mean']:.2f} s")
    write_json(a.json, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
