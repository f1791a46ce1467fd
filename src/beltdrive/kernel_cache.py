"""The compiled engine's kernels: is Numba's cache warm, and how long did loading them take.

The Numba kernels of :mod:`beltdrive.engine` are compiled on their first call and cached next
to the package (``cache=True``): the first run on a machine (or after the kernels changed)
compiles them, a few minutes; later runs load them in about a second.  So that this time is
neither silent nor counted as integration time:

* :func:`announce_if_cold` prints ``compiling kernels, first run on this machine ...`` to
  standard error when the cache holds no valid entry for one of the kernels the engine calls
  (:data:`ENTRY_POINTS`), once per process;
* :func:`prepare` loads (or compiles) every kernel before the integration starts and returns
  ``compile_time_s`` (the time it took, s) and ``kernels_compiled`` (whether anything was
  compiled rather than loaded), which :func:`beltdrive.simulation.simulate` puts into
  ``summary.json`` under ``performance``.
"""

from __future__ import annotations

import hashlib
import sys
import time

__all__ = ["ENTRY_POINTS", "COMPILE_MESSAGE", "cold_kernels", "announce_if_cold", "prepare"]

#: the kernels the compiled engine calls from Python (the others are compiled into these)
ENTRY_POINTS = ("engine.belt.skyline_envelope", "engine.belt.skyline_cholesky", "engine.rhs.rhs",
                "engine.rhs.evaluate", "engine.integrate.rk4_steps", "engine.output.body_record")

COMPILE_MESSAGE = ("compiling kernels, first run on this machine (a few minutes; they are cached "
                   "for later runs) ...")

_announced = False


def _dispatchers():
    import importlib

    out = []
    for path in ENTRY_POINTS:
        module, name = path.rsplit(".", 1)
        out.append(getattr(importlib.import_module(f"beltdrive.{module}"), name))
    return out


def _is_cached(disp) -> bool:
    """Whether Numba's on-disk cache holds a valid entry for ``disp`` on this machine: an index
    whose source stamp matches the module and an entry compiled for this CPU from this bytecode."""
    cache = getattr(disp, "_cache", None)
    cache_file = getattr(cache, "_cache_file", None)
    if cache_file is None:
        return False
    index = cache_file._load_index()  # {} when missing or stale (source changed)
    magic = disp.targetctx.codegen().magic_tuple()
    code = hashlib.sha256(disp.py_func.__code__.co_code).hexdigest()
    return any(key[1] == magic and key[2][0] == code for key in index)


def cold_kernels() -> list[str]:
    """Names of the entry-point kernels that are neither loaded in this process nor cached."""
    cold = []
    for name, disp in zip(ENTRY_POINTS, _dispatchers()):
        try:
            ok = bool(disp.overloads) or _is_cached(disp)
        except Exception:  # noqa: BLE001 - a Numba internals change: assume it must compile
            ok = False
        if not ok:
            cold.append(name)
    return cold


def announce_if_cold(stream=None) -> bool:
    """Print :data:`COMPILE_MESSAGE` (once per process) when a kernel must be compiled; returns
    whether it did."""
    global _announced
    if _announced or not cold_kernels():
        return False
    _announced = True
    print(COMPILE_MESSAGE, file=stream if stream is not None else sys.stderr, flush=True)
    return True


def _misses() -> int:
    """Cache misses (= compilations) of the entry points so far in this process."""
    total = 0
    for d in _dispatchers():
        stats = getattr(d, "stats", None)  # absent when a test replaced the kernel
        total += sum(stats.cache_misses.values()) if stats is not None else 0
    return total


def prepare(system, announce: bool = True) -> dict:
    """Load or compile every kernel ``system`` runs, before its integration starts.

    Returns ``{"compile_time_s": s, "kernels_compiled": bool}``; an oracle system runs no
    kernels (0.0, False).  The kernels run on a copy of the system's data, so that its counters
    and warm-start memory stay as they were.
    """
    if getattr(system, "engine", "python") != "compiled":
        return {"compile_time_s": 0.0, "kernels_compiled": False}
    import numpy as np

    from .engine.integrate import SimulationError, rk4_steps

    if announce:
        announce_if_cold()
    before = _misses()
    start = time.perf_counter()
    probe = system.copy()
    try:
        probe.rhs(0.0, system.y0)
        rk4_steps(probe.model, probe.data, system.y0.copy(), 0.0, float(system.drive.solver.step_s), 0, 1)
        stepper = getattr(probe, "stepper", None)  # another integrator (Moreau-Jean)
        if stepper is not None:
            stepper(probe.model, probe.data, system.y0.copy(), 0.0, float(system.drive.solver.step_s), 0, 1)
        probe.sample(0.0, system.y0, np.array([0.5]))
    except SimulationError:
        pass  # compiled all the same; the run itself meets the failure and reports it
    elapsed = time.perf_counter() - start
    return {"compile_time_s": elapsed, "kernels_compiled": _misses() > before}


def warm(integrators: tuple[str, ...] = ("rk4", "moreau_jean", "rk4_interval_mean")) -> float:
    """Load or compile the kernels of both integrators once, on the paper's drive with a coarse
    mesh (:data:`beltdrive.reproduce.PAPER_DRIVE` at 8 elements: Numba specialises on types, not
    sizes; in the package, so that this works where it is installed without the repository's
    examples; the Moreau-Jean one as ``examples/cepon2009_moreau.toml``; ``"rk4_interval_mean"``:
    RK4 with ``output.contact_forces = "interval_mean"``); returns the time taken [s].

    ``make test`` calls this (``python -m beltdrive.kernel_cache``) before it spreads the suite
    over several processes, so that they load the kernels instead of all compiling them at once.
    """
    import copy

    from .engine.build import build
    from .model import parse_drive
    from .reproduce import PAPER_DRIVE
    from .simulation import integrated_system

    start = time.perf_counter()
    for integrator in integrators:
        data = copy.deepcopy(PAPER_DRIVE)
        data["belt"]["elements"] = 8
        if integrator == "moreau_jean":  # as examples/cepon2009_moreau.toml
            data.pop("contact")
            data["solver"].update(integrator=integrator, theta=0.6, step_s=5.0e-5)
        elif integrator == "rk4_interval_mean":
            data.setdefault("output", {})["contact_forces"] = "interval_mean"
        drive = parse_drive(data)
        prepare(integrated_system(drive, build(drive)))
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"kernels ready in {warm():.1f} s")
