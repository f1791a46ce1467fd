"""Time integration: fixed-step classical fourth-order Runge-Kutta (as in the paper).

The integrator knows nothing about belts: it advances ``y' = f(t, y)`` and
hands the state to a sampler at every output time.  A state that is no longer
finite, or an exception raised by the right-hand side (for instance a contact
problem that cannot be solved), stops the run cleanly: the caller receives the
status, a message and every sample taken so far.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["IntegrationResult", "SimulationError", "rk4"]


class SimulationError(RuntimeError):
    """Raised by a right-hand side that cannot go on (the run stops, results are kept)."""


@dataclass
class IntegrationResult:
    """Outcome of :func:`rk4`, in the spirit of ``scipy.integrate.solve_ivp``.

    status: 0 reached t_end, -1 failed (see message).
    """

    status: int
    message: str
    t: float
    y: np.ndarray
    steps: int
    wall_time_s: float

    @property
    def success(self) -> bool:
        return self.status == 0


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
    n_steps = max(1, int(round((t_end - t0) / step)))
    h = (t_end - t0) / n_steps
    y = np.array(y0, dtype=float)
    t = t0
    start = time.perf_counter()
    bar = None
    if progress:
        try:
            from tqdm import tqdm

            bar = tqdm(total=n_steps, unit="step", mininterval=1.0, dynamic_ncols=True,
                       bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} steps [{elapsed}<{remaining}] {postfix}")
        except ImportError:  # pragma: no cover - tqdm is a dependency
            bar = None
    status, message = 0, "reached t_end"
    sample(t, y)
    k = 0
    try:
        for k in range(1, n_steps + 1):
            k1 = f(t, y)
            k2 = f(t + 0.5 * h, y + 0.5 * h * k1)
            k3 = f(t + 0.5 * h, y + 0.5 * h * k2)
            k4 = f(t + h, y + h * k3)
            y_new = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if not np.all(np.isfinite(y_new)):
                status, message = -1, f"state is no longer finite at t = {t + h:.6g} s (diverged; try a smaller step)"
                k -= 1
                break
            y = y_new
            t = t0 + k * h
            if k % output_every == 0 or k == n_steps:
                sample(t, y)
            if bar is not None and (k % 200 == 0 or k == n_steps):
                bar.n = k
                el = time.perf_counter() - start
                bar.set_postfix_str(f"t={t:.4f} s, {t / el if el > 0 else math.inf:.3g} sim-s/s", refresh=False)
                bar.refresh()
    except SimulationError as exc:
        status, message = -1, f"stopped at t = {t:.6g} s: {exc}"
        k -= 1
    except KeyboardInterrupt:
        status, message = -1, f"interrupted at t = {t:.6g} s"
        k -= 1
    finally:
        if bar is not None:
            bar.close()
    return IntegrationResult(status=status, message=message, t=t, y=y, steps=max(k, 0),
                             wall_time_s=time.perf_counter() - start)
