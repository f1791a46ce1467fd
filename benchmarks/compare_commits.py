"""Cost per step of two or more source trees (commits) back to back, in one invocation.

Each tree is a checkout (``git worktree add --detach /tmp/base <commit>``) with its own Numba
cache.  Every measurement runs in a fresh process with ``PYTHONPATH=<tree>/src`` and one thread
(BLAS, OpenMP, Numba); the trees alternate A, B, ..., A, B, ... for ``--rounds`` rounds, so
that the load of a shared machine disturbs all of them alike, and the median of the rounds is
reported (compilation and loading excluded: each process warms up first).

What a process measures (:func:`worker`): the paper's drive (``examples/cepon2009_steady.toml``
of that tree, 40 elements) started from one steady state (``--state``, a ``.npz`` with ``t`` and
``y`` made by ``--make-state``), ``--warm-steps`` steps to fill the warm-start memory, then
``--steps`` timed RK4 steps with :func:`bench.per_step` of the same tree (wall time of the
compiled integrator and processor time of the process).  ``--split`` adds the tree's own
``bench.split_costs`` (one right-hand side split into its stages) on ``--split-states`` states.

Usage::

    python benchmarks/compare_commits.py --make-state /tmp/steady.npz          # once, this tree
    python benchmarks/compare_commits.py --state /tmp/steady.npz --rounds 5 /work/base /work/new
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

THREADS = {v: "1" for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}


def _tree_bench(tree: Path):
    """The tree's own ``benchmarks/bench.py`` (its stage loops match its engine)."""
    sys.path.insert(0, str(tree / "benchmarks"))
    import bench  # noqa: PLC0415

    return bench


def make_state(path: Path, t_end: float) -> None:
    """A steady state of the paper's drive (this process's beltdrive) saved to ``path``."""
    bench = _tree_bench(Path(__file__).resolve().parent.parent)
    from beltdrive.engine import build
    from beltdrive.model import load_drive
    from beltdrive.simulation import simulate

    drive = load_drive(bench.EXAMPLE)
    sysm = build(drive)
    bench.warm_up(sysm)
    out = simulate(drive, system=sysm, progress=False, t_end=t_end)
    import numpy as np

    np.savez(path, t=out.integration.t, y=out.integration.y)


def worker(tree: Path, state: Path, steps: int, warm_steps: int, split: int) -> dict:
    import numpy as np

    bench = _tree_bench(tree)
    import beltdrive
    from beltdrive.engine import build
    from beltdrive.model import load_drive

    assert Path(beltdrive.__file__).resolve().is_relative_to(tree.resolve()), beltdrive.__file__
    st = np.load(state)
    t0, y0 = float(st["t"]), st["y"]
    sysm = build(load_drive(tree / "examples" / "cepon2009_steady.toml"))
    assert sysm.y0.shape == y0.shape, (sysm.y0.shape, y0.shape)
    bench.warm_up(sysm)
    h = float(sysm.drive.solver.step_s)
    res = bench.run_from(sysm, sysm.data.copy(), t0, y0, t0 + warm_steps * h)
    t1, y1, d1 = res.t, res.y.copy(), sysm.data.copy()
    out = {"tree": str(tree), "load": os.getloadavg()[0]}
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    out["per_step"] = bench.per_step(sysm, t1, y1, d1, steps=steps)
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    # user and system time, page faults and context switches of the timed steps
    out["rusage"] = {"user_us_per_step": (r1.ru_utime - r0.ru_utime) / steps * 1e6,
                     "sys_us_per_step": (r1.ru_stime - r0.ru_stime) / steps * 1e6,
                     "minflt": r1.ru_minflt - r0.ru_minflt, "nivcsw": r1.ru_nivcsw - r0.ru_nivcsw}
    if split:
        states = bench.steady_states(sysm, t1, y1, d1, n_states=split)
        out["per_rhs_us"], _ = bench.split_costs(sysm, states)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("trees", nargs="*", type=Path, help="source trees (repository roots)")
    ap.add_argument("--state", type=Path, help=".npz with t and y (from --make-state)")
    ap.add_argument("--make-state", type=Path, help="write a steady state (0.4 s run) to this file and stop")
    ap.add_argument("--state-t-end", type=float, default=0.4)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--warm-steps", type=int, default=500)
    ap.add_argument("--split", type=int, default=0, help="also split one rhs into stages on this many states")
    ap.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--json", type=Path, help="write all rounds to this file")
    a = ap.parse_args(argv)
    if a.make_state:
        make_state(a.make_state, a.state_t_end)
        return 0
    if a.worker:
        print("RESULT " + json.dumps(worker(a.worker, a.state, a.steps, a.warm_steps, a.split)), flush=True)
        return 0
    rows: dict[str, list] = {str(t): [] for t in a.trees}
    for r in range(a.rounds):
        for tree in a.trees:
            env = dict(os.environ, PYTHONPATH=str(tree / "src"), **THREADS)
            cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(tree), "--state", str(a.state),
                   "--steps", str(a.steps), "--warm-steps", str(a.warm_steps), "--split", str(a.split)]
            p = subprocess.run(cmd, env=env, capture_output=True, text=True)
            line = [x for x in p.stdout.splitlines() if x.startswith("RESULT ")]
            if p.returncode or not line:
                print(p.stdout, p.stderr, file=sys.stderr)
                raise SystemExit(f"worker failed for {tree}")
            res = json.loads(line[-1][7:])
            rows[str(tree)].append(res)
            ps = res["per_step"]
            msg = (f"round {r + 1} {tree}: {ps['us_per_step']:.1f} us/step wall, {ps['cpu_us_per_step']:.1f} "
                   f"processor (user {res['rusage']['user_us_per_step']:.1f}, sys {res['rusage']['sys_us_per_step']:.1f}, "
                   f"{res['rusage']['minflt']} page faults), load {res['load']:.2f} ({time.strftime('%H:%M:%S')})")
            if "per_rhs_us" in res:
                msg += " | " + " ".join(f"{k}={v:.1f}" for k, v in res["per_rhs_us"].items())
            print(msg, flush=True)
    print("\n| tree | wall us/step (median) | processor us/step (median) | all processor |")
    print("|---|---|---|---|")
    base = None
    for tree, rs in rows.items():
        w = statistics.median(x["per_step"]["us_per_step"] for x in rs)
        c = statistics.median(x["per_step"]["cpu_us_per_step"] for x in rs)
        base = base or (w, c)
        allc = ", ".join(f"{x['per_step']['cpu_us_per_step']:.0f}" for x in rs)
        print(f"| {tree} | {w:.1f} ({w / base[0] - 1:+.1%}) | {c:.1f} ({c / base[1] - 1:+.1%}) | {allc} |")
        if rs and "per_rhs_us" in rs[0]:
            med = {k: statistics.median(x["per_rhs_us"][k] for x in rs) for k in rs[0]["per_rhs_us"]}
            print("|  stages (median us) | " + ", ".join(f"{k} {v:.1f}" for k, v in med.items()) + " | | |")
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
