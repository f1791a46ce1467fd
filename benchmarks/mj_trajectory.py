"""Trajectory check of the Moreau-Jean stepper (issue 10): 0.05 s of
``examples/cepon2009_moreau.toml`` (1000 steps), the state every 50 steps and the last step's
impulses, saved (``--save FILE``) or compared with a saved file (``--compare FILE``): the largest
difference of each group (belt positions, rates, body coordinates, velocities, impulses)
relative to the group's largest magnitude over the run."""

from __future__ import annotations

import argparse
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from beltdrive.engine import build
from beltdrive.engine.moreau_system import with_moreau
from beltdrive.model import parse_drive

EXAMPLE_MJ = Path(__file__).resolve().parent.parent / "examples" / "cepon2009_moreau.toml"


def run(elements: int = 40, steps: int = 1000, every: int = 50) -> dict:
    data = tomllib.loads(EXAMPLE_MJ.read_text())
    data["belt"]["elements"] = elements
    drive = parse_drive(data)
    h = drive.solver.step_s
    sysm = with_moreau(build(drive))
    stepper = sysm.stepper
    nq, nb = sysm.model.layout.nq, sysm.model.layout.nb
    y = sysm.y0.copy()
    ys, PN, PT = [], [], []
    k = 0
    c0 = time.perf_counter()
    while k < steps:
        k1 = min(k + every, steps)
        kk, y, st = stepper(sysm.model, sysm.data, y, 0.0, h, k, k1)
        assert st == 0 and kk == k1, (st, kk)
        k = k1
        ys.append(y.copy())
        PN.append(sysm.par.last_PN.copy())
        PT.append(sysm.par.last_PT.copy())
    print(f"run: {time.perf_counter() - c0:.2f} s (with compilation/loading)", file=sys.stderr)
    Y = np.array(ys)
    return {"q": Y[:, :nq], "v": Y[:, nq:2 * nq], "qb": Y[:, 2 * nq:2 * nq + nb], "ub": Y[:, 2 * nq + nb:],
            "PN": np.array(PN), "PT": np.array(PT), "counters": sysm.data.counters.copy()}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--save")
    ap.add_argument("--compare")
    ap.add_argument("--elements", type=int, default=40)
    a = ap.parse_args()
    res = run(a.elements)
    if a.save:
        np.savez(a.save, **res)
    if a.compare:
        ref = np.load(a.compare)
        worst = 0.0
        for key in ("q", "v", "qb", "ub", "PN", "PT"):
            scale = max(np.abs(ref[key]).max(), 1e-300)
            d = np.abs(res[key] - ref[key]).max() / scale
            worst = max(worst, d)
            print(f"{key:3s} max |diff| / max |ref| = {d:.3e}")
        print(f"worst {worst:.3e}: {'OK' if worst <= 1e-9 else 'FAIL'} (bound 1e-9)")


if __name__ == "__main__":
    main()
