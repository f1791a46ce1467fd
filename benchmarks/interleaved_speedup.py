"""Moreau-Jean's speed-up over RK4 on the paper's drive (issue 10) with the two full runs
interleaved, so that both see the same machine.

The shared 2-core machines change speed by tens of percent within minutes (the same full run of
`examples/cepon2009_moreau.toml` took 9.5 to 16 s within half an hour on 2026-12-23), so the
ratio of one RK4 run (~100 s) and one Moreau-Jean run (~10 s) measured one after the other
carries that noise.  Here both full 1.5 s runs (`examples/cepon2009_steady.toml` with RK4,
`examples/cepon2009_moreau.toml` with Moreau-Jean, samples included) advance in ``--pieces``
alternating pieces of equal simulated time through the engine's own
:func:`~beltdrive.engine.integrate.integrate`: a piece is stopped by the monitor at its last
sample and the next continues from there (``k_start``; the step and the sample times are those
of one run), and each method's wall time is the sum of its pieces.  The kernels are loaded
before the clock starts (compilation excluded); what a complete ``beltdrive run`` adds after the
integration (summary, window means) is not counted for either method.

    python benchmarks/interleaved_speedup.py [--pieces 30] [--json FILE]

Prints the two sums, their ratio, the median and range of the per-piece ratios, and both runs'
final driver torque as a check that they ran to the end.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = {"rk4": ROOT / "examples" / "cepon2009_steady.toml", "moreau_jean": ROOT / "examples" / "cepon2009_moreau.toml"}


class _Run:
    """One full run advanced piece by piece."""

    def __init__(self, path: Path) -> None:
        from beltdrive.engine import build
        from beltdrive.engine.integrate import SaveAt, step_count
        from beltdrive.kernel_cache import prepare
        from beltdrive.model import load_drive
        from beltdrive.results import Recorder
        from beltdrive.simulation import stepper_of

        self.drive = drive = load_drive(path)
        sysm = build(drive)
        if drive.solver.integrator == "moreau_jean":
            from beltdrive.engine.moreau_system import with_moreau

            sysm = with_moreau(sysm)
        prepare(sysm, announce=False)
        sol = drive.solver
        self.sysm, self.t_end, self.step = sysm, sol.t_end_s, sol.step_s
        self.saveat = SaveAt.interval(sol.output_interval_s, sol.step_s)
        self.n_steps, _ = step_count(0.0, self.t_end, self.step)
        self.rec = Recorder(sysm, points_per_element=drive.output.belt_points_per_element,
                            record_nodes=drive.output.nodes)
        self.stepper = stepper_of(drive, sysm)
        self.k, self.y = 0, sysm.y0.copy()
        self.walls: list[float] = []

    def advance(self, k_stop: int) -> None:
        """Integrate up to the first sample at or after step ``k_stop``; its wall time is kept."""
        from beltdrive.engine.constants import Status
        from beltdrive.engine.integrate import integrate

        def stop_at(k, t, y):
            return (Status.INTERRUPTED, "piece done") if k >= k_stop else None

        sysm = self.sysm
        w = time.perf_counter()
        res = integrate(sysm.model, sysm.data, self.y, self.t_end, self.step, self.saveat, self.rec,
                        stepper=self.stepper, k_start=self.k, monitor=stop_at)
        self.walls.append(time.perf_counter() - w)
        if res.status not in (Status.OK, Status.INTERRUPTED):
            raise SystemExit(f"{self.drive.name}: {res.message}")
        self.k, self.y = res.steps, res.y


def measure(pieces: int = 30) -> dict:
    """Both full runs in ``pieces`` alternating pieces: the two wall times, their ratio and the
    per-piece ratios."""
    runs = {name: _Run(path) for name, path in EXAMPLES.items()}
    load0 = os.getloadavg()[0]
    for j in range(1, pieces + 1):
        for run in runs.values():
            run.advance(round(j * run.n_steps / pieces))
    for name, run in runs.items():
        assert run.k == run.n_steps, f"{name} stopped at step {run.k} of {run.n_steps}"
    rk4, mj = runs["rk4"], runs["moreau_jean"]
    ratios = [r / m for r, m in zip(rk4.walls, mj.walls)]
    out = {"date": time.strftime("%Y-%m-%d %H:%M"), "pieces": pieces, "load_average_at_start": load0,
           "load_average_at_end": os.getloadavg()[0], "cpus": os.cpu_count(),
           "rk4": {"example": str(EXAMPLES["rk4"].relative_to(ROOT)), "steps": rk4.n_steps, "wall_s": sum(rk4.walls),
                   "piece_walls_s": rk4.walls},
           "moreau_jean": {"example": str(EXAMPLES["moreau_jean"].relative_to(ROOT)), "steps": mj.n_steps,
                           "wall_s": sum(mj.walls), "piece_walls_s": mj.walls},
           "speedup": sum(rk4.walls) / sum(mj.walls), "piece_speedup_median": statistics.median(ratios),
           "piece_speedup_range": [min(ratios), max(ratios)]}
    for name, run in runs.items():  # the last sample's torque of the driver: both ran to the end
        out[name]["final_driver_torque_Nm"] = float(run.rec.data["drive_torque_Nm"][-1][0])
    return out


def summary_line(out: dict) -> str:
    lo, hi = out["piece_speedup_range"]
    return (f"RK4 {out['rk4']['wall_s']:.1f} s ({out['rk4']['steps']} steps), Moreau-Jean "
            f"{out['moreau_jean']['wall_s']:.2f} s ({out['moreau_jean']['steps']} steps), speed-up "
            f"{out['speedup']:.2f}x; per piece median {out['piece_speedup_median']:.2f}x, range {lo:.2f}-{hi:.2f}x "
            f"({out['pieces']} pieces, load {out['load_average_at_start']:.2f} -> {out['load_average_at_end']:.2f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pieces", type=int, default=30)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    out = measure(a.pieces)
    print(summary_line(out))
    if a.json:
        a.json.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
