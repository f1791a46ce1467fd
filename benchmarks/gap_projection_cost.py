"""What RK4's gap projection costs (``solver.gap_projection_m``, :mod:`beltdrive.engine.projection`)
against RK4 without it (measurement script, not a test).

A drive file (default ``examples/cepon2009_stick_zone_rk4.toml``) with ``--elements`` N and the
radii of ``--radii`` (the driven pulley moved to keep the centre distance of ``--centre-m``):
each of the two settings runs ``--spin`` s from rest with its own stepper, then ``--steps`` steps
from there are timed, the two alternating ``--repeats`` times (a copy of the system each time,
processor time); the median per step of each, their ratio and the share of the timed steps that
the projection moved.  The first call of each (loading or compiling its kernels) is timed apart.

    PYTHONPATH=src python benchmarks/gap_projection_cost.py [--elements 60 80] [--radii 0.08125 0.08125]
        [--steps 4000] [--repeats 5] [--json FILE]
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from stepper_timing import (ISSUE13_STEP_S, first_call_s, machine, spin_up, time_alternating,  # noqa: E402
                            timing_parser, write_json)

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "cepon2009_stick_zone_rk4.toml"


def main(argv=None) -> int:
    ap = timing_parser(__doc__, [60, 80])
    ap.add_argument("drive", nargs="?", default=str(EXAMPLE))
    ap.add_argument("--radii", type=float, nargs=2, default=None, help="driver and driven radius [m]")
    ap.add_argument("--centre-m", type=float, default=None, help="centre distance [m] with --radii")
    ap.add_argument("--depth", type=float, default=1e-6, help="solver.gap_projection_m [m]")
    a = ap.parse_args(argv)
    from beltdrive.engine import build
    from beltdrive.engine.constants import C_GAP_PROJECTIONS
    from beltdrive.model import parse_drive
    from beltdrive.simulation import integrated_system, stepper_of

    rows = []
    for n in a.elements:
        systems = {}
        for name, depth in (("without", None), ("gap_projection", a.depth)):
            data = tomllib.loads(Path(a.drive).read_text())
            data["belt"]["elements"] = n
            data["solver"]["step_s"] = ISSUE13_STEP_S.get(n, data["solver"]["step_s"])
            data["solver"].pop("gap_projection_m", None)
            if depth is not None:
                data["solver"]["gap_projection_m"] = depth
            if a.radii:
                for p, r in zip(data["pulleys"], a.radii):
                    p["radius_m"] = r
                if a.centre_m:
                    data["pulleys"][1]["center_m"] = [a.centre_m, 0.0]
            drive = parse_drive(data)
            sysm = integrated_system(drive, build(drive))
            systems[name] = (sysm, stepper_of(drive, sysm))
        h = systems["without"][0].drive.solver.step_s
        n_spin = int(round(a.spin / h))
        first = {name: first_call_s(sysm, step, h) for name, (sysm, step) in systems.items()}
        runs = {name: (sysm, step, spin_up(sysm, step, h, n_spin)) for name, (sysm, step) in systems.items()}
        per, ends = time_alternating(runs, h, n_spin, a.steps, a.repeats)
        moved = {name: float(ends[-1][name][0].counters[C_GAP_PROJECTIONS] - sysm.data.counters[C_GAP_PROJECTIONS])
                 / a.steps for name, (sysm, _) in systems.items()}
        med = {name: float(np.median(v)) for name, v in per.items()}
        row = {"drive": a.drive, "elements": n, "radii_m": a.radii, "step_s": h, "steps": a.steps,
               "repeats": a.repeats, "spin_s": a.spin, "depth_m": a.depth, "cpu_us_per_step": per,
               "median_us_per_step": med, "ratio_projection_to_without": med["gap_projection"] / med["without"],
               "share_of_steps_projected": moved["gap_projection"], "first_call_s": first, "machine": machine()}
        rows.append(row)
        print(f"{n} elements{' R ' + str(a.radii) if a.radii else ''}: without {med['without']:.1f} us/step, "
              f"with the projection {med['gap_projection']:.1f} us/step (x{row['ratio_projection_to_without']:.3f}; "
              f"{100 * moved['gap_projection']:.0f} % of the steps projected; medians of {a.repeats}, processor "
              f"time); first calls {first['without']:.2f} / {first['gap_projection']:.2f} s")
    write_json(a.json, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
