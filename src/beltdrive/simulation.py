"""Running a drive: compile, integrate, record, summarise.

:func:`simulate` is the one entry point used by the CLI and by scripts.  A run that fails
(divergence, an unsolvable contact problem) still returns every sample taken so far with a
failed status and a message.
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .checkpoint import CHECKPOINT, FAILURE_STATE, Checkpoint, ResumeError, check_resumable, drive_hash, run_hash
from .checkpoint import save as ckpt_save
from .diagnose import Failure, Limits, Monitor, add_stable_step_hint, diverged_failure, lcp_failure
from .engine.build import build
from .engine.constants import Status
from .engine.integrate import IntegrationResult, SaveAt, integrate, step_count
from .engine.output import contact_summary
from .kernel_cache import prepare as prepare_kernels
from .mesh_check import wrap_resolution_or_empty
from .model import Drive
from .outdir import RUN_FILES, remove_derived
from .results import STATUS_RUNNING, Recorder, ResultsFile, write_results, write_summary

__all__ = ["RunOutcome", "ResumeError", "simulate", "make_summary"]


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


def _attrs(drive: Drive, res: IntegrationResult | None) -> dict:
    return {
        "title": f"beltdrive results for {drive.name}",
        "drive": drive.name,
        "status": int(res.status) if res is not None else -1,
        "message": res.message if res is not None else "",
        "Conventions": "CF-1.8",
        "source": "beltdrive",
        "drive_json": drive.model_dump_json(),
        # what the sampled contact forces are (report.contact_force_samples; absent before 2026-12-24)
        "contact_force_kind": drive.contact_force_kind,
    }


class _StopSignals:
    """SIGINT and SIGTERM set a flag the run checks after every sample (a clean stop); a second
    SIGINT raises KeyboardInterrupt.  Installed only in the main thread (a Dask worker's thread
    keeps its process's handlers)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.old: dict = {}

    def __enter__(self) -> "_StopSignals":
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                try:
                    self.old[sig] = signal.signal(sig, self._handle)
                except (ValueError, OSError):  # pragma: no cover
                    pass
        return self

    def _handle(self, signum, frame) -> None:
        if self.signum is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self.signum = signum

    def __exit__(self, *exc) -> None:
        for sig, old in self.old.items():
            signal.signal(sig, old)

    @property
    def name(self) -> str:
        return {signal.SIGINT: "SIGINT (Ctrl-C)", signal.SIGTERM: "SIGTERM"}.get(self.signum, str(self.signum))


def simulate(drive: Drive, out_dir: str | Path | None = None, progress: bool | None = None,
             system: Any = None, t_end: float | None = None, resume: bool = False) -> RunOutcome:
    """Run ``drive`` and (optionally) write ``results.nc`` and ``summary.json`` to ``out_dir``.

    With ``out_dir`` the run writes results.nc while it proceeds (chunks of
    ``output.chunk_samples``), a ``summary.json`` saying it is running, and a checkpoint
    (``checkpoint.npz``) every ``output.checkpoint_interval_s`` of wall time; a stop of any
    kind (end, failure, SIGINT/SIGTERM) writes the final summary.  ``resume``: continue the run
    of ``out_dir`` from its checkpoint (:func:`beltdrive.checkpoint.check_resumable` raises
    :class:`~beltdrive.checkpoint.ResumeError` when it cannot).  Without ``resume`` the run
    files already in ``out_dir`` are replaced (``beltdrive run`` refuses a folder holding
    results unless ``--force``).

    ``system``: the compiled drive (default: :func:`beltdrive.engine.build.build`); the tests
    may pass the oracle's :class:`~beltdrive.oracle.system.CompiledSystem` instead, which is
    integrated by the oracle's Python RK4 loop (in memory, no checks or checkpoints).
    """
    sysm = integrated_system(drive, system if system is not None else build(drive))
    sol = drive.solver
    t_end = sol.t_end_s if t_end is None else t_end
    step = sol.step_s
    out_dt = sol.output_interval_s if sol.output_interval_s is not None else max(step, t_end / 500.0)
    saveat = SaveAt.interval(out_dt, step)
    show = sol.progress if progress is None else progress
    if not hasattr(sysm, "model"):
        return _simulate_oracle(drive, sysm, out_dir, show, t_end, saveat)
    if resume and out_dir is None:
        raise ResumeError("resume: needs the folder of the run (out_dir)")
    ck = check_resumable(out_dir, drive, t_end) if resume else None
    # Kernels loaded (or compiled, announced) before the clock of the integration starts.
    compile_info = prepare_kernels(sysm)
    run = _Run(drive, sysm, out_dir, t_end, step, saveat, ck)
    with _StopSignals() as stop:
        run.stop = stop
        run.start()
        res = integrate(sysm.model, sysm.data, run.y_start, t_end, step, saveat, run.rec, progress=show,
                        k_start=run.k_start, monitor=run.monitor, stepper=stepper_of(drive, sysm))
        return run.finish(res, compile_info)  # a first signal while finishing changes nothing


def integrated_system(drive: Drive, system):
    """``system`` as its integrator runs it: a compiled system without a stepper of its own
    becomes a :class:`~beltdrive.engine.moreau_system.MoreauSystem` for ``"moreau_jean"``, and an
    :class:`~beltdrive.engine.rk4_mean.Rk4MeanSystem` for RK4 with ``output.contact_forces =
    "interval_mean"``.  The oracle's system (no ``model``) records RK4's forces at the sample
    only."""
    if not hasattr(system, "model"):
        if drive.solver.gap_projection_m is not None:
            raise ValueError("solver.gap_projection_m: the oracle has no gap projection (the compiled engine has)")
        if drive.contact_force_kind != "at_sample":
            raise ValueError(f"output.contact_forces: the oracle records the forces at the sample, "
                             f"not {drive.contact_force_kind!r}")
        return system
    if hasattr(system, "stepper"):
        return system
    if drive.solver.integrator == "moreau_jean":
        from .engine.moreau_system import with_moreau

        return with_moreau(system)
    if drive.contact_force_kind == "interval_mean":
        from .engine.rk4_mean import with_rk4_mean

        return with_rk4_mean(system)
    return system


def stepper_of(drive: Drive, system=None):
    """The compiled stepper of ``solver.integrator``: ``stepper(model, data, y, t0, h, k0, k1) ->
    (k, y, status)`` (:func:`beltdrive.engine.integrate.rk4_steps` for ``"rk4"``; the stepper
    of ``system`` where it has one (:func:`integrated_system`): Moreau-Jean's, which holds the
    method's settings, or RK4's that sums the interval-mean contact forces)."""
    from .engine.integrate import rk4_steps

    if hasattr(system, "stepper"):
        return system.stepper
    return {"rk4": rk4_steps}[drive.solver.integrator]


class _Run:
    """One run of the engine into (optionally) a folder: the recorder and its file, the checks,
    the checkpoints and the final summary."""

    def __init__(self, drive: Drive, sysm, out_dir, t_end: float, step: float, saveat: SaveAt, ck) -> None:
        self.drive, self.sysm, self.t_end, self.saveat, self.ck = drive, sysm, t_end, saveat, ck
        self.out = Path(out_dir) if out_dir is not None else None
        self.n_steps, self.h = step_count(0.0, t_end, step)
        self.limits = Limits.of(drive)
        self.checks = Monitor(sysm, self.limits)
        self.failure: Failure | None = None
        self.stop: _StopSignals | None = None
        self.drive_sha = drive_hash(drive)
        self.run_sha = run_hash(drive, t_end)
        self.interval = float(drive.output.checkpoint_interval_s)
        self.k_start, self.y_start = 0, sysm.y0
        self.wall_before = 0.0
        self.resumed_from: list = []
        sink = None
        if self.out is not None:
            attrs = _attrs(drive, None)
            attrs.update(drive_sha256=self.drive_sha, run_sha256=self.run_sha, t_end_s=float(t_end))
            sink = ResultsFile(self.out / "results.nc", attrs, exists=ck is not None)
        self.rec = Recorder(sysm, points_per_element=drive.output.belt_points_per_element,
                            record_nodes=drive.output.nodes, sink=sink, chunk_samples=drive.output.chunk_samples)
        if ck is not None:
            sysm.data = ck.restore_data(sysm.data)
            self.k_start, self.y_start = ck.k, ck.y
            self.rec.n_flushed = ck.n_samples
            self.checks.restore(ck.monitor)
            self.wall_before = ck.wall_time_s
            self.resumed_from = ck.resumed_from_t_s + [ck.t]

    # ------------------------------------------------------------ during the run
    def start(self) -> None:
        self.t_wall = time.perf_counter()
        self.last_ckpt = self.last_flush = self.t_wall
        self.flushed_seen = self.rec.n_flushed
        if self.out is None:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        if self.ck is None:  # a new run: the folder's earlier run files go (beltdrive run checked --force)
            for name in RUN_FILES:
                (self.out / name).unlink(missing_ok=True)
            remove_derived(self.out)
        else:  # a resumed run: results.nc is running again
            self.rec.sink.finish(STATUS_RUNNING, "running: the run has not finished (or was killed)", False)
        write_summary(self.out, {"drive": self.drive.name, "status": "running", "complete": False,
                                 "message": "the run has not finished (if no process is running it, it was "
                                            "killed: resume with --resume from the last checkpoint)",
                                 "resumed_from_t_s": self.resumed_from, "drive_sha256": self.drive_sha,
                                 "run_sha256": self.run_sha})

    def monitor(self, k: int, t: float, y: np.ndarray):
        """After every sample: the failure checks, a signal, the checkpoint when it is due."""
        rec = self.rec.last
        if rec is not None:
            f = self.checks.check(t, y, rec)
            if f is not None:
                self.failure = f
                self.fail_state = (k, t, y.copy())
                return f.status, f.message
        if self.out is not None:
            now = time.perf_counter()
            if self.rec.n_flushed != self.flushed_seen:
                self.flushed_seen = self.rec.n_flushed
                self.last_flush = now
                if now - self.last_ckpt >= self.interval:
                    self.checkpoint(k, t, y)
            elif self.interval > 0 and now - self.last_flush >= self.interval:
                self.checkpoint(k, t, y)
        if self.stop is not None and self.stop.signum is not None:
            return Status.INTERRUPTED, f"interrupted by {self.stop.name} at t = {t:.6g} s"
        return None

    def _ck(self, k: int, t: float, y: np.ndarray, **extra) -> Checkpoint:
        d = self.sysm.data
        return Checkpoint(k=int(k), t=float(t), y=np.array(y, dtype=float), data=dict(zip(d._fields, d)),
                          n_samples=self.rec.n_samples, h=self.h, n_steps=self.n_steps, t_end_s=float(self.t_end),
                          drive_sha256=self.drive_sha, run_sha256=self.run_sha, monitor=self.checks.state(),
                          wall_time_s=self.wall_before + time.perf_counter() - self.t_wall,
                          resumed_from_t_s=self.resumed_from, **extra)

    def checkpoint(self, k: int, t: float, y: np.ndarray) -> None:
        """Flush the samples, then write the checkpoint at step k (results.nc holds its samples)."""
        self.rec.flush()
        self.flushed_seen = self.rec.n_flushed
        now = time.perf_counter()
        self.last_flush = now
        ckpt_save(self.out / CHECKPOINT, self._ck(k, t, y))
        self.last_ckpt = time.perf_counter()

    # ------------------------------------------------------------ at the stop
    def finish(self, res: IntegrationResult, compile_info: dict) -> RunOutcome:
        sysm = self.sysm
        if res.status in (Status.DIVERGED, Status.LCP_FAILED):
            t_fail = res.t + self.h
            self.failure = (diverged_failure(sysm, res.t, res.y, self.h, t_fail) if res.status == Status.DIVERGED
                            else lcp_failure(sysm, res.t, res.y, t_fail))
            self.fail_state = (res.steps, res.t, res.y.copy())
        if self.failure is not None:
            add_stable_step_hint(self.failure, self.drive, self.h)
            res.message = self.failure.message
        wall = self.wall_before + res.wall_time_s
        state_file = None
        if self.out is not None and not res.clean:
            # cut by a KeyboardInterrupt (a second Ctrl-C): the state and the samples in memory may
            # be inconsistent; results.nc keeps its chunks and the last checkpoint stays
            self.rec.times, self.rec.data = [], {}
            res.message += (" (a second interrupt: the samples after the last chunk written are lost; --resume "
                            "continues from the last checkpoint)")
        elif self.out is not None:
            self.rec.flush()
            if self.failure is not None:
                k, t, y = self.fail_state
                ckpt_save(self.out / FAILURE_STATE, self._ck(k, t, y, failure_kind=self.failure.kind,
                                                            failure_message=self.failure.message))
                state_file = FAILURE_STATE
            elif res.status == Status.INTERRUPTED:
                self.checkpoint(res.steps, res.t, res.y)
        summary = make_summary(sysm, self.rec, res, self.t_end)
        summary["performance"]["wall_time_s"] = _f(wall)
        summary["performance"].update(compile_info)
        summary["complete"] = res.success
        summary["drive_sha256"] = self.drive_sha
        summary["run_sha256"] = self.run_sha
        summary["resumed_from_t_s"] = self.resumed_from
        summary["limits"] = {"max_penetration_m": self.limits.max_penetration_m,
                             "max_energy_growth": self.limits.max_energy_growth}
        if self.failure is not None:
            summary["failure"] = self.failure.summary(state_file)
        if self.out is not None and res.status == Status.INTERRUPTED and (self.out / CHECKPOINT).exists():
            summary["checkpoint"] = CHECKPOINT
        outcome = RunOutcome(system=sysm, recorder=self.rec, integration=res, summary=summary)
        if sysm.has_contact:
            with self._window_dataset(summary) as ds:
                add_stick_friction_scatter(summary, ds, self.drive)
                add_span_vibration(summary, ds, self.drive, sysm)
        if getattr(sysm, "records_energy", False):
            with self._window_dataset(summary, whole=True) as ds:
                add_energy_balance(summary, ds)
        if self.out is not None:
            self.rec.sink.finish(int(res.status), res.message, res.success)
            if res.success:
                (self.out / CHECKPOINT).unlink(missing_ok=True)
            write_summary(self.out, summary)
        return outcome

    @contextlib.contextmanager
    def _window_dataset(self, summary: dict, whole: bool = False):
        """The samples of the summary's window (``whole``: of the run) as a Dataset (read back from
        results.nc)."""
        attrs = {"contact_force_kind": self.drive.contact_force_kind}
        if self.rec.sink is None:
            yield self.rec.memory_dataset(attrs)
            return
        import xarray as xr

        w0, w1 = summary["window_s"]
        if not self.rec.sink.exists:
            yield self.rec.memory_dataset(attrs)
            return
        with xr.open_dataset(self.rec.sink.path) as ds:  # lazy: only the variables used are read
            yield ds if whole else ds.sel(time=slice(w0 - 1e-12, w1 + 1e-12))


def _simulate_oracle(drive, sysm, out_dir, show, t_end, saveat) -> RunOutcome:
    """The oracle's Python RK4 loop (tests only), in memory."""
    from .oracle.integrate import rk4

    rec = Recorder(sysm, points_per_element=drive.output.belt_points_per_element, record_nodes=drive.output.nodes)
    sysm.counters["rhs"] = 0
    if sysm.contact is not None:
        sysm.contact.reset_counters()
    res = rk4(sysm.rhs, sysm.y0, t_end, drive.solver.step_s, saveat.every, rec, progress=show)
    summary = make_summary(sysm, rec, res, t_end)
    summary["performance"].update(prepare_kernels(sysm))
    summary["complete"] = res.success
    outcome = RunOutcome(system=sysm, recorder=rec, integration=res, summary=summary)
    ds = outcome.dataset()
    if sysm.contact is not None:
        add_stick_friction_scatter(summary, ds, drive)
        add_span_vibration(summary, ds, drive)
    if out_dir is not None:
        write_results(out_dir, ds, summary)
    return outcome


def add_stick_friction_scatter(summary: dict, ds, drive: Drive | None = None) -> None:
    """``pulleys.NAME.stick_friction_scatter_ratio`` of ``summary.json``: the stick-zone friction
    scatter of :func:`beltdrive.report.stick_friction_scatter` over the summary's window (None
    where the window holds no sticking sample of that pulley's stick zone), and beside it
    ``stick_friction_scatter_core_ratio``, the same without the zone's last contact-point
    spacing (its ``core_ratio``), and ``stick_friction_point_means_N_m``, the mean friction there
    at each place of ``contact.points`` in its element (its ``point_f_T_mean_N_m``); with the
    ``drive``, ``contact_force_samples``: what the sampled contact forces the ratios are
    computed from are (:func:`beltdrive.report.contact_force_samples`: Moreau-Jean's interval
    means, its last step, or RK4's forces at the sample), and
    ``pulleys.NAME.stick_friction_scatter_ideal_ratio``, the ratio of an ideal point contact on
    the drive's mesh with samples of that kind (:func:`beltdrive.report.ideal_stick_friction_scatter`:
    creep theory's steady forces at the contact points, the floor the discretisation of the
    stick/slip boundary leaves; None where creep theory has no steady state for the drive).
    Also ``pulleys.NAME.window_max_penetration_m`` and ``window_median_penetration_m``, the
    deepest and the median depth of the pulley's closed points over the window
    (:func:`beltdrive.report.window_penetration`; None without a closed sample)."""
    from .report import (contact_force_samples, ideal_average_s, ideal_stick_friction_scatter, in_running_direction,
                         runs_against_route, stick_friction_scatter, window_penetration)

    if ds.sizes.get("time", 0) == 0 or "contact_set" not in ds:
        return
    window = tuple(summary["window_s"])
    ideal = None
    if drive is not None:
        # a belt run against its route: its wrap angles from where it arrives, as the report's
        ds = in_running_direction(ds, drive, runs_against_route(drive, summary))
        cfs = contact_force_samples(ds, drive)
        summary["contact_force_samples"] = cfs
        ideal = ideal_stick_friction_scatter(drive, average_s=ideal_average_s(cfs))
    for k, name in enumerate(summary["pulleys"]):
        sc = stick_friction_scatter(ds, k, window, drive=drive)
        summary["pulleys"][name]["stick_friction_scatter_ratio"] = _f(sc["ratio"])
        summary["pulleys"][name]["stick_friction_scatter_core_ratio"] = _f(sc["core_ratio"])
        summary["pulleys"][name]["stick_friction_scatter_ideal_ratio"] = (
            _f(ideal[name]["ratio"]) if ideal and name in ideal else None)
        means = sc["point_f_T_mean_N_m"]
        summary["pulleys"][name]["stick_friction_point_means_N_m"] = (
            None if means is None else [_f(v) for v in means])
        wp = window_penetration(ds, k, window)
        summary["pulleys"][name]["window_max_penetration_m"] = _f(wp["max_m"])
        summary["pulleys"][name]["window_median_penetration_m"] = _f(wp["median_m"])


def add_span_vibration(summary: dict, ds, drive: Drive | None = None, system=None) -> None:
    """``spans[i].tension_std_N``, ``tension_line_Hz`` and ``tension_line_amplitude_N`` of
    ``summary.json``: each free span's vibration over the summary's window, the standard
    deviation of the axial force at its middle and its strongest line
    (:func:`beltdrive.report.span_tension_lines`; None where the window holds fewer than 8
    samples). With the ``drive`` and recorded nodes also its transverse vibration
    (:func:`beltdrive.report.span_transverse_lines`): ``transverse_std_m``, the largest standard
    deviation of the displacement over the span's stations, and ``transverse_line_Hz``,
    ``transverse_line_amplitude_m``, the strongest line of any station (None without nodes);
    ``system``: the run's compiled engine system, whose spans and mesh it uses (built from the
    drive when None)."""
    from .report import span_tension_lines, span_transverse_or_none, strongest_transverse_line

    spans = summary.get("spans") or []
    if not spans or ds.sizes.get("time", 0) == 0:
        return
    found = span_tension_lines(ds, tuple(summary["window_s"]))
    if len(found) != len(spans):  # too few samples in the window
        found = [None] * len(spans)
    for sp, ln in zip(spans, found):
        f, a = ln["lines"][0] if ln and ln["lines"] else (None, None)
        sp["tension_std_N"] = _f(ln["std_N"]) if ln else None
        sp["tension_line_Hz"] = _f(f)
        sp["tension_line_amplitude_N"] = _f(a)
    trans = (span_transverse_or_none(ds, drive, tuple(summary["window_s"]), len(spans), system)
             if drive is not None else [None] * len(spans))
    for sp, tr in zip(spans, trans):
        top = strongest_transverse_line(tr)
        sp["transverse_std_m"] = _f(max(x["std_m"] for x in tr["stations"] if x["lines"])) if top else None
        sp["transverse_line_Hz"] = _f(top[1][0]) if top else None
        sp["transverse_line_amplitude_m"] = _f(top[1][1]) if top else None


def add_energy_balance(summary: dict, ds) -> None:
    """``energy_balance`` of ``summary.json`` (a run whose samples carry the energy flows:
    Moreau-Jean): :func:`beltdrive.energy.energy_balance` over the whole run (``run``; a resumed
    run: from its resume on) and over the summary's window (``window``)."""
    from .energy import energy_balance

    if ds.sizes.get("time", 0) < 2:
        return
    r = max(summary.get("resumed_from_t_s") or [], default=None)  # the sums restart at each resume
    summary["energy_balance"] = {"run": energy_balance(ds, resumed_at=r),
                                 "window": energy_balance(ds, tuple(summary["window_s"]), resumed_at=r)}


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
    # the window's steadiness: the mean speed over its second half minus that over its first half
    # (a sample at the middle counts in the first)
    mid = 0.5 * (w0 + w1)
    om1 = rec.window_mean("omega_rad_s", (w0, mid))
    om2 = rec.window_mean("omega_rad_s", (mid + 1e-9, w1))
    drift = om2 - om1 if om1 is not None and om2 is not None else None
    pulleys = {}
    for k, name in enumerate(sysm.names):
        pulleys[name] = {
            "omega_mean_rad_s": _f(om[k]) if om is not None else None,
            "omega_window_drift_rad_s": _f(drift[k]) if drift is not None else None,
            "torque_mean_Nm": _f(tq[k]) if tq is not None else None,
        }
    # how finely the mesh resolves each wrap (beltdrive.mesh_check)
    for w in wrap_resolution_or_empty(drive):
        if w.pulley in pulleys:
            pulleys[w.pulley]["mesh"] = w.as_dict()
    ax = rec.window_mean("axial_force_N", window)
    summary = {
        "drive": drive.name,
        "status": "ok" if res.success else ("interrupted" if res.status == Status.INTERRUPTED else "failed"),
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
            # a tensioner's arm beside its pulley's other means
            for name, vals in (extra.get("tensioners") or {}).items():
                summary["pulleys"][name].update({
                    "tensioner_arm_angle_mean_rad": vals["arm_angle_mean_rad"],
                    "tensioner_arm_torque_mean_Nm": vals["arm_torque_mean_Nm"],
                    "tensioner_arm_belt_moment_mean_Nm": vals["arm_belt_moment_mean_Nm"]})
        else:
            summary.update(sysm.contact.summary(rec, window))
    return summary
