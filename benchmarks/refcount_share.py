"""The share of reference counting (Numba's ``NRT_incref``/``NRT_decref``) in RK4 steps, per tree.

Numba raises and lowers the reference count of every array a compiled function binds, passes or
receives in a tuple, with an atomic operation, wherever its pruning pass cannot pair the two up.
This script measures how much of a step that costs: each tree (a checkout with its own Numba
cache, as for ``compare_commits.py``) runs ``--steps`` RK4 steps of the paper's drive
(``examples/cepon2009_steady.toml`` of that tree, 40 elements) from the steady state ``--state``
(made by ``compare_commits.py --make-state``) under ``perf record`` (a sampling profiler; Linux
``perf`` must be installed), and the samples inside the timed steps are split into those whose
instruction lies in ``NRT_incref`` or ``NRT_decref`` (their addresses read from Numba's runtime
library in the worker) and the rest.  Samples attribute time to the instruction that waits, so
the share is that of the atomic operations themselves, a lower bound of the whole cost (the calls
around them are not counted).

Usage::

    python benchmarks/refcount_share.py --state /tmp/steady.npz /tmp/base /work/main [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

THREADS = {v: "1" for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}


def worker(tree: Path, state: Path, steps: int, warm_steps: int) -> None:
    """Runs in the tree's Python path: warm up, then the timed steps between two clock readings."""
    import numpy as np
    from numba.core.runtime import nrt

    sys.path.insert(0, str(tree / "benchmarks"))
    import bench  # noqa: PLC0415  (the tree's own)
    from beltdrive.engine import build
    from beltdrive.model import load_drive

    st = np.load(state)
    sysm = build(load_drive(tree / "examples" / "cepon2009_steady.toml"))
    bench.warm_up(sysm)
    h = float(sysm.drive.solver.step_s)
    res = bench.run_from(sysm, sysm.data.copy(), float(st["t"]), st["y"], float(st["t"]) + warm_steps * h)
    lib = nrt.rtsys._library  # the runtime's compiled library: NRT_incref, NRT_decref
    inc = lib.get_pointer_to_function("NRT_incref")
    dec = lib.get_pointer_to_function("NRT_decref")
    w0 = time.clock_gettime(time.CLOCK_MONOTONIC)
    r = bench.per_step(sysm, res.t, res.y.copy(), sysm.data.copy(), steps=steps)
    w1 = time.clock_gettime(time.CLOCK_MONOTONIC)
    print("WINDOW " + json.dumps({"t0": w0, "t1": w1, "incref": inc, "decref": dec,
                                  "cpu_us_per_step": r["cpu_us_per_step"]}), flush=True)


def share(script: str, win: dict, span: int = 32) -> dict:
    """Samples of ``perf script -F time,ip`` output inside the window, and those in NRT_incref or
    NRT_decref (``span`` bytes from each entry: both are a few instructions long)."""
    total = nrt = 0
    for ln in script.splitlines():
        p = ln.split()
        try:
            t = float(p[0].rstrip(":"))
            ip = int(p[1], 16)
        except (IndexError, ValueError):
            continue
        if win["t0"] <= t <= win["t1"]:
            total += 1
            if win["incref"] <= ip < win["incref"] + span or win["decref"] <= ip < win["decref"] + span:
                nrt += 1
    frac = nrt / total if total else float("nan")
    return {"samples": total, "nrt_samples": nrt, "nrt_share": frac, "cpu_us_per_step": win["cpu_us_per_step"],
            "nrt_us_per_step": frac * win["cpu_us_per_step"]}


def measure(tree: Path, state: Path, steps: int, warm_steps: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), **THREADS)
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "perf.data"
        cmd = ["perf", "record", "-q", "-k", "CLOCK_MONOTONIC", "-o", str(data), sys.executable,
               str(Path(__file__).resolve()), "--worker", str(tree), "--state", str(state), "--steps", str(steps),
               "--warm-steps", str(warm_steps)]
        p = subprocess.run(cmd, env=env, capture_output=True, text=True)
        line = [x for x in p.stdout.splitlines() if x.startswith("WINDOW ")]
        if p.returncode or not line:
            raise SystemExit(f"worker failed for {tree}:\n{p.stdout}\n{p.stderr}")
        win = json.loads(line[-1][7:])
        script = subprocess.run(["perf", "script", "-i", str(data), "-F", "time,ip"], capture_output=True,
                                text=True, check=True).stdout
    out = share(script, win)
    out["tree"] = str(tree)
    out["load"] = os.getloadavg()[0]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("trees", nargs="*", type=Path)
    ap.add_argument("--state", type=Path, required=True, help=".npz with t and y (compare_commits.py --make-state)")
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--warm-steps", type=int, default=300)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    if a.worker:
        worker(a.worker, a.state, a.steps, a.warm_steps)
        return 0
    rows = []
    for r in range(a.rounds):
        for tree in a.trees:
            res = measure(tree, a.state, a.steps, a.warm_steps)
            res["round"] = r + 1
            rows.append(res)
            print(f"round {r + 1} {tree}: {res['cpu_us_per_step']:.1f} us/step, NRT_incref/decref "
                  f"{100 * res['nrt_share']:.1f} % of {res['samples']} samples = {res['nrt_us_per_step']:.1f} us/step, "
                  f"load {res['load']:.2f}", flush=True)
    if a.json:
        a.json.write_text(json.dumps({"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "steps": a.steps,
                                      "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
