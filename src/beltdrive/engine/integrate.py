"""Time integration, apart from the physics: the classical fixed-step RK4 over (model, data),
and the output specification (:class:`SaveAt`) that says when the state is handed to a sampler.

A state that is no longer finite, or an LCP that not even Lemke's algorithm solves, stops the
run cleanly: the caller receives the :class:`~beltdrive.engine.constants.Status`, a message and
every sample taken so far.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit

from .constants import (C_FAILED_SIZE, C_FAILED_STATUS, JIT, LEMKE_STATUS_NAMES, STATUS_DIVERGED, STATUS_OK,
                        Status)
from .projection import project_gaps
from .rhs import rhs

__all__ = ["SaveAt", "IntegrationResult", "SimulationError", "step_count", "rk4_step", "rk4_update", "rk4_finish", "RK4_WEIGHTS",
           "rk4_steps", "integrate", "ProgressBar"]


class SimulationError(RuntimeError):
    """Raised where a run cannot go on (the run stops, results are kept)."""


@dataclass(frozen=True)


class SaveAt:
    """What is saved and when: the state at t0, after every ``every`` steps, and at the last step
    (as diffrax's ``SaveAt``)."""

    every: int = 1

    @classmethod
    def interval(cls, output_interval_s: float, step_s: float) -> "SaveAt":
        """Every ``output_interval_s`` [s] of simulated time (rounded to whole steps of ``step_s``)."""
        return cls(every=max(1, int(round(output_interval_s / step_s))))

    def next_save(self, k: int, n_steps: int) -> int:
        """The first step after step k at which the state is saved."""
        return min(n_steps, (k // self.every + 1) * self.every)


@dataclass


class IntegrationResult:
    """Outcome of :func:`integrate`, in the spirit of ``scipy.integrate.solve_ivp``."""

    status: Status
    message: str
    t: float
    y: np.ndarray
    steps: int
    wall_time_s: float
    #: false when a KeyboardInterrupt cut into a step or a sample: (t, y) and the data may then
    #: disagree, and the samples in memory may be incomplete
    clean: bool = True

    @property
    def success(self) -> bool:
        return self.status == Status.OK


def step_count(t0: float, t_end: float, step: float) -> tuple[int, float]:
    """Number of steps ``round((t_end - t0)/step)`` (at least one) and the step that ends the run
    exactly at t_end (adjusted by at most half a step)."""
    n_steps = max(1, int(round((t_end - t0) / step)))
    return n_steps, (t_end - t0) / n_steps


@njit(inline="always", **JIT)
def rk4_step(model, data, t, y, h):
    """One classical RK4 step of size h from (t, y): ``(status, y_new)``; the stages' derivatives
    are summed as ((d1 + 2 d2) + 2 d3) + d4."""
    hh = 0.5 * h
    st, d1 = rhs(model, data, t, y)
    if st != STATUS_OK:
        return st, y
    st, d2 = rhs(model, data, t + hh, y + hh * d1)
    if st != STATUS_OK:
        return st, y
    st, d3 = rhs(model, data, t + hh, y + hh * d2)
    if st != STATUS_OK:
        return st, y
    st, d4 = rhs(model, data, t + h, y + h * d3)
    if st != STATUS_OK:
        return st, y
    return rk4_update(y, h, d1, d2, d3, d4)


#: RK4's weights b of its four stages: the new state is y + h sum(b_i d_i) (:func:`rk4_update`);
#: a stage's force, weighted so, is its share of the step's impulse / h
RK4_WEIGHTS = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)


@njit(inline="always", **JIT)
def rk4_update(y, h, d1, d2, d3, d4):
    """``(status, y + h/6 (d1 + 2 d2 + 2 d3 + d4))`` of the stages' derivatives, summed as
    ((d1 + 2 d2) + 2 d3) + d4; STATUS_DIVERGED (and y) where the new state is not finite."""
    acc = d1
    acc = acc + 2.0 * d2
    acc = acc + 2.0 * d3
    acc = acc + d4
    y_new = y + (h / 6.0) * acc
    if not np.all(np.isfinite(y_new)):
        return STATUS_DIVERGED, y
    return STATUS_OK, y_new


@njit(inline="always", **JIT)
def rk4_finish(model, data, t, y):
    """The state that ends an RK4 step at (t, y): ``y``, or with ``solver.gap_projection_m`` the
    belt projected onto the pulleys' surfaces (:func:`~beltdrive.engine.projection.project_gaps`)."""
    if model.contact.proj_depth > 0.0:
        return project_gaps(model, data, t, y)
    return y


@njit(**JIT)
def rk4_steps(model, data, y, t0, h, k0, k1):
    """Steps k0+1 .. k1 (times t0 + k h).  Returns ``(k, y, status)`` with k the last step
    completed and y its state."""
    for k in range(k0 + 1, k1 + 1):
        st, y_new = rk4_step(model, data, t0 + (k - 1) * h, y, h)
        if st != STATUS_OK:
            return k - 1, y, st
        y = rk4_finish(model, data, t0 + k * h, y_new)
    return k1, y, STATUS_OK


def diverged_message(t: float) -> str:
    return f"state is no longer finite at t = {t:.6g} s (diverged; try a smaller step)"


def _failure_message(system, data, status: int, t: float) -> str:
    if status == Status.DIVERGED:
        return diverged_message(t)
    size = int(data.counters[C_FAILED_SIZE])
    name = LEMKE_STATUS_NAMES[int(data.counters[C_FAILED_STATUS])]
    return f"stopped at t = {t:.6g} s: LCP of size {size} not solved by Lemke's algorithm ({name})"


class ProgressBar:
    """The run's progress bar (tqdm): simulated time against wall time, simulated seconds per wall
    second and the remaining wall time; does nothing when not wanted.

    ``t_span`` = (t0, t_end) of the run [s]; without it the bar counts steps.
    """

    def __init__(self, n_steps: int, enabled: bool, start: float,
                 t_span: tuple[float, float] | None = None) -> None:
        self.bar = None
        self.start = start
        self.n_steps = n_steps
        self.t_span = t_span
        if enabled:
            try:
                from tqdm import tqdm

                if t_span is not None:
                    span = max(t_span[1] - t_span[0], 1e-300)
                    d = max(3, 3 - math.floor(math.log10(span)))
                    fmt = (f"{{l_bar}}{{bar}}| t = {{n:.{d}f}}/{{total:.{d}f}} s simulated "
                           "[wall {elapsed}<{remaining}{postfix}]")
                    self.bar = tqdm(total=t_span[1], initial=t_span[0], mininterval=1.0, dynamic_ncols=True,
                                    bar_format=fmt)
                else:
                    self.bar = tqdm(total=n_steps, unit="step", mininterval=1.0, dynamic_ncols=True,
                                    bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} steps [{elapsed}<{remaining}] {postfix}")
            except ImportError:  # pragma: no cover - tqdm is a dependency
                self.bar = None

    def update(self, k: int, t: float) -> None:
        if self.bar is None:
            return
        el = time.perf_counter() - self.start
        if el - getattr(self, "_shown", -1.0) < 0.5 and k < self.n_steps:
            return  # at most two refreshes a second (and always the last)
        self._shown = el
        if self.t_span is not None:
            self.bar.n = min(t, self.bar.total)
            self.bar.set_postfix_str(f"{(t - self.t_span[0]) / el if el > 0 else math.inf:.3g} sim-s/s",
                                     refresh=False)
        else:
            self.bar.n = k
            self.bar.set_postfix_str(f"t={t:.4f} s, {t / el if el > 0 else math.inf:.3g} sim-s/s", refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def integrate(model, data, y0: np.ndarray, t_end: float, step: float, saveat: SaveAt,
              sample: Callable[[float, np.ndarray], None], t0: float = 0.0, progress: bool = False,
              stepper: Callable = rk4_steps, k_start: int = 0,
              monitor: Callable[[int, float, np.ndarray], tuple[Status, str] | None] | None = None,
              ) -> IntegrationResult:
    """Integrate at a fixed ``step`` [s] from t0 to t_end; ``sample(t, y)`` at the times of
    ``saveat``.  The number of steps is ``round((t_end - t0)/step)``; the step is adjusted by at
    most half a step so that the run ends exactly at t_end.  The steps between two samples are
    taken by one call of ``stepper`` (default :func:`rk4_steps`, classical RK4; any compiled
    stepper with its signature ``stepper(model, data, y, t0, h, k0, k1) -> (k, y, status)`` fits).

    ``k_start``: continue a run at step ``k_start`` with ``y0`` its state (a resumed run: the
    sample at step k_start is not taken again, the step times are those of the whole run).
    ``monitor(k, t, y)``: called after every sample; a ``(status, message)`` it returns stops the
    run there (interruption, failure checks).  A KeyboardInterrupt stops the run cleanly too.
    """
    n_steps, h = step_count(t0, t_end, step)
    y = np.array(y0, dtype=float)
    k = int(k_start)
    t = t0 + k * h
    start = time.perf_counter()
    bar = ProgressBar(n_steps, progress, start, t_span=(t, t0 + n_steps * h))
    status, message = Status.OK, "reached t_end"
    try:
        if k == 0:
            sample(t, y)
        while k < n_steps:
            k_next = saveat.next_save(k, n_steps)
            k_done, y, st = stepper(model, data, y, float(t0), float(h), k, k_next)
            k = k_done
            t = t0 + k * h
            if st != STATUS_OK:
                status = Status(st)
                message = _failure_message(None, data, st, t + h)
                break
            sample(t, y)
            bar.update(k, t)
            if monitor is not None:
                stop = monitor(k, t, y)
                if stop is not None:
                    status, message = stop
                    break
    except KeyboardInterrupt:
        status, message, clean = Status.INTERRUPTED, f"interrupted at t = {t:.6g} s", False
    except SystemError as exc:  # a KeyboardInterrupt raised while a compiled call returned
        if not isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise
        status, message, clean = Status.INTERRUPTED, f"interrupted at t = {t:.6g} s", False
    else:
        clean = True
    finally:
        bar.close()
    return IntegrationResult(status=status, message=message, t=t, y=y, steps=k,
                             wall_time_s=time.perf_counter() - start, clean=clean)
