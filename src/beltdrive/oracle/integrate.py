"""The oracle's time integration: classical RK4 as a Python loop over any ``f(t, y)``
(the engine's is :mod:`beltdrive.engine.integrate`).

The integrator knows nothing about belts: it advances ``y' = f(t, y)`` and
hands the state to a sampler at every output time.  A state that is no longer
finite, or an exception raised by the right-hand side (for instance a contact
problem that cannot be solved), stops the run cleanly: the caller receives the
status, a message and every sample taken so far.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from ..engine.constants import Status
from ..engine.integrate import IntegrationResult, ProgressBar, SimulationError, diverged_message, step_count

__all__ = ["rk4", "rk4_step"]


def rk4_step(f: Callable[[float, np.ndarray], np.ndarray], t: float, y: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of size h from (t, y) (the arithmetic the compiled steps mirror)."""
    k1 = f(t, y)
    k2 = f(t + 0.5 * h, y + 0.5 * h * k1)
    k3 = f(t + 0.5 * h, y + 0.5 * h * k2)
    k4 = f(t + h, y + h * k3)
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4(
    f: Callable[[float, np.ndarray], np.ndarray],
    y0: np.ndarray,
    t_end: float,
    step: float,
    output_every: int,
    sample: Callable[[float, np.ndarray], None],
    t0: float = 0.0,
    progress: bool = False,
) -> IntegrationResult:
    """Integrate with classical RK4 at a fixed ``step`` [s] from t0 to t_end.

    ``sample(t, y)`` is called at t0 and after every ``output_every`` steps (and at
    the last step).  The number of steps is ``round((t_end - t0)/step)``; the step
    is adjusted by at most half a step so that the run ends exactly at t_end.
    """
    n_steps, h = step_count(t0, t_end, step)
    y = np.array(y0, dtype=float)
    t = t0
    start = time.perf_counter()
    bar = ProgressBar(n_steps, progress, start)
    status, message = Status.OK, "reached t_end"
    sample(t, y)
    k = 0
    try:
        for k in range(1, n_steps + 1):
            y_new = rk4_step(f, t, y, h)
            if not np.all(np.isfinite(y_new)):
                status, message = Status.DIVERGED, diverged_message(t + h)
                k -= 1
                break
            y = y_new
            t = t0 + k * h
            if k % output_every == 0 or k == n_steps:
                sample(t, y)
            if k % 200 == 0 or k == n_steps:
                bar.update(k, t)
    except SimulationError as exc:
        status, message = Status.LCP_FAILED, f"stopped at t = {t:.6g} s: {exc}"
        k -= 1
    except KeyboardInterrupt:
        status, message = Status.INTERRUPTED, f"interrupted at t = {t:.6g} s"
        k -= 1
    finally:
        bar.close()
    return IntegrationResult(status=status, message=message, t=t, y=y, steps=max(k, 0),
                             wall_time_s=time.perf_counter() - start)
