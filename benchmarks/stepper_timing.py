"""Timing of compiled steppers against each other, shared by the cost benchmarks
(``gap_projection_cost.py``, ``rk4_mean_cost.py``; measurement helpers, not a test).

A stepper is called as ``step(model, data, y, t0, h, k0, k1)`` (the engine's
:func:`~beltdrive.engine.integrate.rk4_steps` and the systems' ``stepper``) and returns
``(k, y, status)``.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

#: the RK4 step of each element count in the issue-13 runs [s]
ISSUE13_STEP_S = {40: 5e-6, 60: 2.5e-6, 80: 1.25e-6}


def timing_parser(doc: str, elements: list[int]) -> argparse.ArgumentParser:
    """The options every cost benchmark has: ``--elements``, ``--spin``, ``--steps``, ``--repeats``
    and ``--json``."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--elements", type=int, nargs="*", default=elements)
    ap.add_argument("--spin", type=float, default=0.05, help="simulated seconds from rest before the timing")
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", help="write the rows to this file")
    return ap


def first_call_s(system, step, h: float) -> float:
    """Wall time [s] of one step on a copy of ``system`` from its initial state: the loading (or
    compiling) of the stepper's kernels."""
    s = system.copy()
    c0 = time.perf_counter()
    step(s.model, s.data, s.y0.copy(), 0.0, h, 0, 1)
    return time.perf_counter() - c0


def spin_up(system, step, h: float, n_spin: int):
    """The state after ``n_spin`` steps from ``system``'s initial state (on its own data)."""
    k, y, st = step(system.model, system.data, system.y0.copy(), 0.0, h, 0, n_spin)
    assert st == 0, f"the spin-up failed at step {k} (status {st})"
    return y


def time_alternating(runs: dict, h: float, k0: int, steps: int, repeats: int):
    """Processor time per step [us] of each of ``runs`` (name -> ``(system, step, y_start)``),
    ``steps`` steps from step ``k0``, the runs alternating ``repeats`` times, each on a copy of its
    system: ``(per, ends)``, the times of each run and, for each repeat, every run's
    ``(data, y_end)``."""
    per = {name: [] for name in runs}
    ends = []
    for _ in range(repeats):
        end = {}
        for name, (system, step, y) in runs.items():
            s = system.copy()
            c0 = time.process_time()
            k, y_end, st = step(s.model, s.data, y.copy(), 0.0, h, k0, k0 + steps)
            per[name].append((time.process_time() - c0) / steps * 1e6)
            assert st == 0, f"{name}: failed at step {k} (status {st})"
            end[name] = (s.data, y_end)
        ends.append(end)
    return per, ends


def machine() -> str:
    """The processor the rows were measured on."""
    return platform.processor() or platform.machine()


def write_json(path: str | None, rows: list) -> None:
    """The rows to ``path`` (``--json``) when one is given."""
    if path:
        Path(path).write_text(json.dumps(rows, indent=1) + "\n")
