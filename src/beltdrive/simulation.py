"""Running a drive: compile, integrate, record, summarise.

:func:`simulate` is the one entry point used by the CLI and by scripts.  A run that fails
(divergence, an unsolvable contact problem) still returns every sample taken so far with a
failed status and a message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .engine.build import build
from .engine.integrate import IntegrationResult, SaveAt, integrate
from .engine.output import contact_summary
from .kernel_cache import prepare as prepare_kernels
from .model import Drive
from .results import Recorder, write_results

__all__ = ["RunOutcome", "simulate", "make_summary"]


@dataclass
class RunOutcome:
    system: Any
    recorder: Recorder
    integration: IntegrationResult
    summary: dict

    @property
    def success(self) -> bool:
        return self.integration.success

    def dataset(self):
        return self.recorder.dataset(attrs=_attrs(self.system.drive, self.integration))


def _attrs(drive: Drive, res: IntegrationResult) -> dict:
    return {
        "title": f"beltdrive results for {drive.name}",
        "drive": drive.name,
        "status": int(res.status),
        "message": res.message,
        "Conventions": "CF-1.8",
        "source": "beltdrive",
        "drive_json": drive.model_dump_json(),
    }


def simulate(drive: Drive, out_dir: str | Path | None = None, progress: bool | None = None,
             system: Any = None, t_end: float | None = None) -> RunOutcome:
    """Run ``drive`` and (optionally) write ``results.nc`` and ``summary.json`` to ``out_dir``.

    ``system``: the compiled drive (default: :func:`beltdrive.engine.build.build`); the tests
    may pass the oracle's :class:`~beltdrive.oracle.system.CompiledSystem` instead, which is
    integrated by the oracle's Python RK4 loop.
    """
    sysm = system if system is not None else build(drive)
    sol = drive.solver
    t_end = sol.t_end_s if t_end is None else t_end
    step = sol.step_s
    out_dt = sol.output_interval_s if sol.output_interval_s is not None else max(step, t_end / 500.0)
    saveat = SaveAt.interval(out_dt, step)
    rec = Recorder(sysm, points_per_element=drive.output.belt_points_per_element,
                   record_nodes=drive.output.nodes)
    show = sol.progress if progress is None else progress
    # Kernels loaded (or compiled, announced) before the clock of the integration starts.
    compile_info = prepare_kernels(sysm)
    if hasattr(sysm, "model"):
        res = integrate(sysm.model, sysm.data, sysm.y0, t_end, step, saveat, rec, progress=show)
    else:
        from .oracle.integrate import rk4

        sysm.counters["rhs"] = 0
        if sysm.contact is not None:
            sysm.contact.reset_counters()
        res = rk4(sysm.rhs, sysm.y0, t_end, step, saveat.every, rec, progress=show)
    summary = make_summary(sysm, rec, res, t_end)
    summary["performance"].update(compile_info)
    outcome = RunOutcome(system=sysm, recorder=rec, integration=res, summary=summary)
    has_contact = sysm.has_contact if hasattr(sysm, "model") else sysm.contact is not None
    if has_contact or out_dir is not None:
        ds = outcome.dataset()
        if has_contact:
            add_stick_friction_scatter(summary, ds)
        if out_dir is not None:
            write_results(out_dir, ds, summary)
    return outcome


def add_stick_friction_scatter(summary: dict, ds) -> None:
    """``pulleys.NAME.stick_friction_scatter_ratio`` of ``summary.json``: the stick-zone friction
    scatter of :func:`beltdrive.report.stick_friction_scatter` over the summary's window (None
    where the window holds no sticking sample of that pulley's stick zone)."""
    from .report import stick_friction_scatter

    if ds.sizes.get("time", 0) == 0 or "contact_set" not in ds:
        return
    window = tuple(summary["window_s"])
    for k, name in enumerate(summary["pulleys"]):
        summary["pulleys"][name]["stick_friction_scatter_ratio"] = _f(stick_friction_scatter(ds, k, window)["ratio"])


def _f(x) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def make_summary(sysm, rec: Recorder, res: IntegrationResult, t_end: float) -> dict:
    """The ``summary.json`` content: means over the averaging window."""
    drive = sysm.drive
    w0, w1 = drive.window
    if t_end < drive.solver.t_end_s:  # shortened run (demo, tests): keep the window's length
        span = w1 - w0
        w1 = t_end
        w0 = max(0.0, t_end - span)
    window = (w0, w1)
    om = rec.window_mean("omega_rad_s", window)
    tq = rec.window_mean("drive_torque_Nm", window)
    pulleys = {}
    for k, name in enumerate(sysm.names):
        pulleys[name] = {
            "omega_mean_rad_s": _f(om[k]) if om is not None else None,
            "torque_mean_Nm": _f(tq[k]) if tq is not None else None,
        }
    ax = rec.window_mean("axial_force_N", window)
    summary = {
        "drive": drive.name,
        "status": "ok" if res.success else "failed",
        "message": res.message,
        "t_end_s": _f(res.t),
        "window_s": [w0, w1],
        "pulleys": pulleys,
        "belt": {"axial_force_mean_N": _f(np.mean(ax)) if ax is not None else None},
        "performance": {
            "wall_time_s": _f(res.wall_time_s),
            "steps": int(res.steps),
            "rhs_evaluations": int(sysm.rhs_evaluations),
            "engine": getattr(sysm, "engine", "oracle"),
        },
    }
    if sysm.has_contact:
        if hasattr(sysm, "model"):
            extra = contact_summary(sysm, rec, window)
            for name, vals in extra.pop("pulleys").items():
                summary["pulleys"][name].update(vals)
            summary.update(extra)
        else:
            summary.update(sysm.contact.summary(rec, window))
    return summary
