"""Benchmark of beltdrive's fast path (``make bench``).

One invocation measures, on one core (BLAS and Numba limited to one thread):

1. **Compilation**: the first-run compilation of every Numba kernel (in a subprocess with an empty
   Numba cache), and the load from the cache that every later process pays instead.
2. **Full run**: ``examples/cepon2009_steady.toml`` from 0 to 1.5 s with 40 elements, the median of
   ``--full-runs`` runs (default 3) after a warm-up run; the integrator's wall time (compilation
   and system set-up excluded, the set-up reported apart).  Its steady results are compared with
   ``benchmarks/reference_summary.json``, a full run of the reference NumPy code
   (``beltdrive run``, stored with its provenance; ``--reference-run`` redoes it, about an hour).
   **Step check**: the example integrates the contact model of a 4e-6 s step
   (``contact.model_step_s``) with 5e-6 s; one more full run at 4e-6 s, and the steady results of
   the two steps compared (``--no-step-check`` skips it).
3. **Cost per right-hand side and per step** at steady states of that run, split into element
   forces (incl. the mass solve of Eq. 25), contact detection (kinematics of all points), LCP
   assembly, LCP solution, contact forces (Eq. 40, generalised forces, their mass solve) and the
   rest; each part timed by a compiled loop over the same evaluation, warm-start memory restored
   before every repetition, averaged over 20 states 0.2 ms apart.
4. **Reference**: the plain-NumPy reference (Q2 reduction, dense W^T M^-1 W, Lemke from scratch,
   Python RK4) and the default Python path (constant compliance, warm start) on a short interval
   from a steady state, against the fast path on the same interval; speed-up per step, and the
   agreement of the end states.
5. **Trajectory** (``--trajectory``, on by default): 0 - 0.05 s of the paper's drive by the fast
   path and by the default Python path; the largest difference of the recorded quantities.
6. **Scaling**: the same drive with 20, 40, 80 and 160 elements, each started from the steady
   40-element state interpolated onto the finer mesh; the stable RK4 step measured from the
   linearised system (:func:`beltdrive.stability.stable_step`, with contact; the longest over three
   finite-difference perturbation sizes, see :func:`scaling`) and the step used
   (the stable step times the safety factor of the paper's example, 4e-6 s / stable step at 40);
   cost per right-hand side and per simulated second over a short interval; the exponents fitted
   from 40 to 160 elements.

7. **Moreau-Jean** (issue 10, ``examples/cepon2009_moreau.toml``): the full 1.5 s run (median of
   ``--full-runs``), its steady results against the RK4 full run of the same invocation, the
   speed-up, the cost per step at the steady state, and the scaling rows (20-160 elements: cost
   per step over 400 steps after 0.3 s from rest, past the start-up, cost per simulated second at
   the example's step, exponent fitted from 40 to 160; until 2026-12-24 they timed 200 steps after
   0.05 s, in the start-up, whose Lemke calls at 160 elements made them scatter), one full run with
   ``--moreau-fine-elements`` (default 160) elements and the exponent of the two full runs' cost
   per simulated second (start-up and samples included), and the speed-up with both full runs interleaved in
   ``--interleaved-pieces`` alternating pieces (``benchmarks/interleaved_speedup.py``: on a machine
   whose speed drifts within minutes, the ratio of two runs taken one after the other does not
   measure the methods; 0 skips it).  ``--moreau-only`` runs this part alone (with one RK4 full run
   for the comparison unless ``--full-runs 0``).

Writes ``benchmarks/results.json`` and prints Markdown tables.  ``--quick`` skips the full runs
(steady state then from a 0.4 s run), the interleaved full runs and the trajectory.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from beltdrive.element import shape, shape_dx  # noqa: E402
from beltdrive.engine import SaveAt, build, integrate  # noqa: E402
from beltdrive.engine.belt import gather_elements, mass_solve  # noqa: E402
from beltdrive.engine.contact import contact_apply, contact_kinematics  # noqa: E402
from beltdrive.engine.integrate import rk4_steps  # noqa: E402
from beltdrive.engine.lcp.assemble import lcp_assemble  # noqa: E402
from beltdrive.engine.lcp.solve import solve_lcp  # noqa: E402
from beltdrive.engine.rhs import kinematics, rhs, smooth_forces  # noqa: E402
from beltdrive.model import load_drive, parse_drive  # noqa: E402
from beltdrive.oracle.contact import ContactModel  # noqa: E402
from beltdrive.oracle.integrate import rk4  # noqa: E402
from beltdrive.oracle.system import compile_drive, reduced_state  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402
from beltdrive.stability import stable_step  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "cepon2009_steady.toml"
EXAMPLE_MJ = ROOT / "examples" / "cepon2009_moreau.toml"
REFERENCE = Path(__file__).resolve().parent / "reference_summary.json"
RESULTS = Path(__file__).resolve().parent / "results.json"


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- helpers
def drive_with(elements: int | None = None, step: float | None = None, **contact):
    data = tomllib.loads(EXAMPLE.read_text())
    if elements is not None:
        data["belt"]["elements"] = elements
    if step is not None:
        data["solver"]["step_s"] = step
    data.setdefault("contact", {}).update(contact)
    return parse_drive(data, name=data.get("name", "drive"))


class _Capture:
    """Sampler that keeps (t, y, copy of the run's data) at every output time."""

    def __init__(self, system):
        self.system = system
        self.states = []

    def __call__(self, t, y):
        self.states.append((t, y.copy(), self.system.data.copy()))


def set_data(system, data) -> None:
    """The run's data (warm-start memory, caches, counters) replaced by a copy of ``data``."""
    system.data = data.copy()


def warm_up(system) -> float:
    """Load (or compile, once per machine) what a run executes, on a copy of the data; returns the
    time it took [s]."""
    start = time.perf_counter()
    probe = system.copy()
    probe.rhs(0.0, system.y0)
    rk4_steps(probe.model, probe.data, system.y0.copy(), 0.0, float(system.drive.solver.step_s), 0, 1)
    probe.sample(0.0, system.y0, np.array([0.5]))
    return time.perf_counter() - start


def run_from(system, data, t0, y0, t_end, every=10 ** 9, sample=None):
    """Integrate ``system`` from (t0, y0) with a copy of ``data`` (which becomes its data)."""
    set_data(system, data)
    h = system.drive.solver.step_s
    return integrate(system.model, system.data, y0, t_end, h, SaveAt(every=every),
                     sample if sample is not None else (lambda t, y: None), t0=t0)


def stages(system, t, y, data):
    """The engine's stages up to the LCP at (t, y) (on a copy of ``data``); None when no point is
    closed."""
    model = system.model
    d = data.copy()
    E, Ed, qb, bs = kinematics(model, float(t), y)
    h_belt, h_b = smooth_forces(model, E, Ed, qb, bs)
    kin = contact_kinematics(model.contact, model.pulleys, model.bodies, bs, E, Ed)
    if kin.idx.shape[0] == 0:
        return None
    hE = gather_elements(h_belt, model.belt.conn)
    sets_, prob = lcp_assemble(kin, hE, h_b, model.contact, model.pulleys, model.bodies, bs, d)
    return dict(E=E, Ed=Ed, qb=qb, bs=bs, h_belt=h_belt, h_b=h_b, hE=hE, kin=kin, sets=sets_, prob=prob, data=d)


def interpolate_state(src, y, dst) -> np.ndarray:
    """A nodal state of ``src`` on the mesh of ``dst`` (same belt, other element count): positions,
    slopes and their rates from src's cubic Hermite field at dst's nodes; pulleys unchanged."""
    ms, md = src.mesh, dst.mesh
    assert abs(ms.natural_length - md.natural_length) < 1e-12 * ms.natural_length
    Ls = ms.element.L
    X = np.arange(md.n_nodes) * md.element.L
    j = np.minimum((X / Ls + 1e-12).astype(int), ms.n_elements - 1)
    xi = X / Ls - j
    S, dS = shape(xi, Ls), shape_dx(xi, Ls)
    nqs = src.nq
    out = []
    for part in (y[:nqs], y[nqs:2 * nqs]):
        E = (ms.T @ part).reshape(ms.n_elements, 4, 2)[j]
        nodes = np.concatenate([np.einsum("na,nak->nk", S, E), np.einsum("na,nak->nk", dS, E)], axis=1)
        out.append(nodes.ravel())
    return np.concatenate(out + [y[2 * nqs:]])


def fit_exponent(x, y) -> float:
    return float(np.polyfit(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), 1)[0])


# --------------------------------------------------------------------------- compiled timing loops
@njit(cache=False)  # not cached: a cached loop would keep an inlined copy of an older engine
def _restore(data, saved):
    data.memN[:] = saved.memN
    data.memH[:] = saved.memH
    data.memK[:] = saved.memK


@njit(cache=False)  # not cached: a cached loop would keep an inlined copy of an older engine
def _loop_rhs(N, model, data, t, y, saved):
    for _ in range(N):
        _restore(data, saved)
        rhs(model, data, t, y)


@njit(cache=False)  # not cached: a cached loop would keep an inlined copy of an older engine
def _loop_belt(N, model, t, y):
    for _ in range(N):
        E, Ed, qb, bs = kinematics(model, t, y)
        smooth_forces(model, E, Ed, qb, bs)


@njit(cache=False)  # not cached: a cached loop would keep an inlined copy of an older engine
def _loop_kinematics(N, model, E, Ed, bs):
    for _ in range(N):
        contact_kinematics(model.contact, model.pulleys, model.bodies, bs, E, Ed)


@njit(cache=False)  # not cached: a cached loop would keep an inlined copy of an older engine
def _loop_assemble(N, model, kin, hE, h_b, bs, data):
    for _ in range(N):
        lcp_assemble(kin, hE, h_b, model.contact, model.pulleys, model.bodies, bs, data)


@njit(cache=False)  # not cached: a cached loop would keep an inlined copy of an older engine
def _loop_solve(N, model, prob, sets_, kin, bs, data):
    for _ in range(N):
        sol = solve_lcp(prob, sets_, kin, model.contact, model.bodies, bs, data)
    return sol.size


@njit(cache=False)  # not cached: a cached loop would keep an inlined copy of an older engine
def _loop_apply(N, model, sol, sets_, kin, data, saved):
    nq = model.layout.nq
    for _ in range(N):
        _restore(data, saved)
        f = contact_apply(sol, sets_, kin, model.contact, model.belt, model.bodies, nq, model.layout.nb, data)
        mass_solve(model.belt.Ls, model.belt.first, f.gen)


def _timed(fn, *args, reps=200, batches=5):
    """Cost of one repetition [us]: processor time of this process (single-threaded), the best of
    ``batches`` batches (the machine may be shared: the least disturbed batch is the closest to
    the cost on an idle core)."""
    fn(1, *args)
    best = math.inf
    for _ in range(batches):
        t0 = time.process_time()
        fn(reps, *args)
        best = min(best, time.process_time() - t0)
    return best / reps * 1e6


def split_costs(system, states, reps=100) -> dict:
    """Mean cost [us] of each part of one right-hand side over the given states."""
    model = system.model
    parts = {k: [] for k in ("element_forces", "contact_detection", "lcp_assembly", "lcp_solution",
                             "contact_forces", "total")}
    sizes, nclosed = [], []
    for t, y, saved in states:
        data = saved.copy()
        parts["total"].append(_timed(_loop_rhs, model, data, float(t), y, saved, reps=reps))
        parts["element_forces"].append(_timed(_loop_belt, model, float(t), y, reps=reps))
        st = stages(system, t, y, saved)
        E, Ed, _, bs = kinematics(model, float(t), y)
        parts["contact_detection"].append(_timed(_loop_kinematics, model, E, Ed, bs, reps=reps))
        if st is None:
            for k in ("lcp_assembly", "lcp_solution", "contact_forces"):
                parts[k].append(0.0)
            continue
        parts["lcp_assembly"].append(_timed(_loop_assemble, model, st["kin"], st["hE"], st["h_b"], st["bs"],
                                            saved.copy(), reps=reps))
        parts["lcp_solution"].append(_timed(_loop_solve, model, st["prob"], st["sets"], st["kin"], st["bs"],
                                            saved.copy(), reps=reps))
        sol = solve_lcp(st["prob"], st["sets"], st["kin"], model.contact, model.bodies, st["bs"], saved.copy())
        data = saved.copy()
        parts["contact_forces"].append(_timed(_loop_apply, model, sol, st["sets"], st["kin"], data, saved, reps=reps))
        sizes.append(len(st["prob"].bs))
        nclosed.append(len(st["kin"].idx))
    out = {k: float(np.mean(v)) for k, v in parts.items()}
    out["other"] = out["total"] - sum(out[k] for k in parts if k != "total")
    return out, {"mean_lcp_size": float(np.mean(sizes)) if sizes else 0.0,
                 "mean_closed_points": float(np.mean(nclosed)) if nclosed else 0.0}


# --------------------------------------------------------------------------- sections
def compile_times() -> dict:
    """Cold compilation (empty Numba cache) and cached load, each in a fresh process."""
    code = ("import time; t0 = time.perf_counter();"
            f"import sys; sys.path.insert(0, {str(ROOT / 'benchmarks')!r}); from bench import warm_up;"
            "from beltdrive.engine import build; from beltdrive.model import load_drive;"
            f"s = build(load_drive({str(EXAMPLE)!r})); t1 = time.perf_counter(); w = warm_up(s);"
            "print(w, t1 - t0)")
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for key in ("compile_s", "cache_load_s"):
            r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
            w, setup = map(float, r.stdout.split())
            out[key] = w
            out["import_and_setup_s"] = setup
    return out


def full_runs(n_runs: int, t_end: float | None = None) -> dict:
    drive = load_drive(EXAMPLE)
    t_build = time.perf_counter()
    system = build(drive)
    build_s = time.perf_counter() - t_build
    warm_s = warm_up(system)
    simulate(drive, system=system, progress=False, t_end=0.01)  # warm-up run
    walls, cpus, outcome = [], [], None
    for i in range(n_runs):
        sysm = build(drive)
        c0 = time.process_time()
        out = simulate(drive, system=sysm, progress=False, t_end=t_end)
        cpus.append(time.process_time() - c0)
        walls.append(out.integration.wall_time_s)
        log(f"  full run {i + 1}/{n_runs}: {walls[-1]:.1f} s wall, {cpus[-1]:.1f} s processor, "
            f"status {out.summary['status']}, load {os.getloadavg()[0]:.2f}")
        if outcome is None:
            outcome = out
    s = outcome.summary
    return {
        "elements": drive.belt.elements,
        "t_end_s": s["t_end_s"],
        "step_s": drive.solver.step_s,
        "steps": s["performance"]["steps"],
        "rhs_evaluations": s["performance"]["rhs_evaluations"],
        "median_wall_s": statistics.median(walls),
        "walls_s": walls,
        "median_cpu_s": statistics.median(cpus),
        "cpus_s": cpus,
        "compile_s": warm_s,
        "system_setup_s": build_s,
        "status": s["status"],
        "contact": s["contact"],
        "summary": s,
    }, outcome


def step_check(full: dict) -> dict | None:
    """The step choice: the example integrates the contact model of ``contact.model_step_s`` with
    a larger step; one full run at the model step itself (same model, smaller step), and the
    steady results of the two compared."""
    drive = load_drive(EXAMPLE)
    ms = drive.contact.model_step_s
    if ms is None or ms == drive.solver.step_s:
        return None
    data = tomllib.loads(EXAMPLE.read_text())
    data["solver"]["step_s"] = ms
    data["contact"].pop("model_step_s")
    d2 = parse_drive(data, name=data.get("name", "drive"))
    out = simulate(d2, progress=False)
    a, b = steady_results(full["summary"]), steady_results(out.summary)
    rows = {k: {"example_step": a[k], "model_step": b[k], "rel_diff": abs(a[k] - b[k]) / max(abs(b[k]), 1e-300)}
            for k in b if a.get(k) is not None and b[k] is not None}
    worst = max(v["rel_diff"] for v in rows.values())
    log(f"  step check: {drive.solver.step_s:g} s against {ms:g} s, steady results within {worst:.2e}; "
        f"{out.integration.wall_time_s:.1f} s wall at {ms:g} s")
    return {"step_s": drive.solver.step_s, "model_step_s": ms, "wall_s_at_model_step": out.integration.wall_time_s,
            "steps_at_model_step": out.summary["performance"]["steps"], "contact_at_model_step": out.summary["contact"],
            "quantities": rows, "max_rel_diff": worst, "within_0.1_percent": bool(worst <= 1e-3)}


def steady_results(summary: dict) -> dict:
    out = {}
    for name, p in summary["pulleys"].items():
        out[f"omega_mean_{name}_rad_s"] = p["omega_mean_rad_s"]
        out[f"torque_mean_{name}_Nm"] = p["torque_mean_Nm"]
    for sp in summary.get("spans", []):
        out[f"tension_{sp['from']}_{sp['to']}_N"] = sp["tension_mean_N"]
    if "speed_loss_rad_s" in summary:
        out["speed_loss_rad_s"] = summary["speed_loss_rad_s"]
    return out


def compare_with_reference(summary: dict) -> dict | None:
    if not REFERENCE.exists():
        return None
    ref = json.loads(REFERENCE.read_text())
    a, b = steady_results(summary), steady_results(ref["summary"])
    rows = {}
    for k in b:
        if a.get(k) is None or b[k] is None:
            continue
        rows[k] = {"fast": a[k], "reference": b[k], "rel_diff": abs(a[k] - b[k]) / max(abs(b[k]), 1e-300)}
    worst = max(v["rel_diff"] for v in rows.values()) if rows else None
    return {"reference": {k: ref[k] for k in ref if k != "summary"}, "quantities": rows, "max_rel_diff": worst,
            "within_0.1_percent": bool(worst is not None and worst <= 1e-3)}


def steady_states(system, t0, y0, data0, n_states=20, every=50) -> list:
    cap = _Capture(system)
    h = system.drive.solver.step_s
    run_from(system, data0, t0, y0, t0 + n_states * every * h, every=every, sample=cap)
    return cap.states[1:]


def per_step(system, t0, y0, data0, steps=5000) -> dict:
    h = system.drive.solver.step_s
    d = data0.copy()
    d.counters[:] = 0.0
    c0 = time.process_time()
    res = run_from(system, d, t0, y0, t0 + steps * h)
    cpu = time.process_time() - c0
    n_rhs = system.rhs_evaluations
    cnt = system.contact_counters()
    return {"steps": res.steps, "wall_s": res.wall_time_s, "us_per_step": res.wall_time_s / res.steps * 1e6,
            "us_per_rhs": res.wall_time_s / n_rhs * 1e6, "cpu_us_per_step": cpu / res.steps * 1e6,
            "cpu_us_per_rhs": cpu / n_rhs * 1e6, "lemke_calls": cnt["lemke_calls"], "lcp_solves": cnt["lcp_solves"]}


def reference_comparison(eng, t0, y0, data0, steps_ref: int, steps_py: int) -> dict:
    """The oracle (dense W^T M^-1 W, and the constant compliance; Lemke from scratch, Python RK4)
    against the engine on the same steps from a steady state."""
    drive = eng.drive
    h = drive.solver.step_s
    out = {}
    ref = compile_drive(drive)
    ref.contact = ContactModel(ref, method="dense")
    y_ref0 = reduced_state(ref, eng, y0)
    c0 = time.process_time()
    r = rk4(ref.rhs, y_ref0, t0 + steps_ref * h, h, 10 ** 9, lambda t, y: None, t0=t0)
    out["reference_dense_lemke"] = {"steps": r.steps, "us_per_step": r.wall_time_s / r.steps * 1e6,
                                    "cpu_us_per_step": (time.process_time() - c0) / r.steps * 1e6}
    py = compile_drive(drive)
    c0 = time.process_time()
    r_py = rk4(py.rhs, y_ref0, t0 + steps_py * h, h, 10 ** 9, lambda t, y: None, t0=t0)
    out["oracle_compliance_lemke"] = {"steps": r_py.steps, "us_per_step": r_py.wall_time_s / r_py.steps * 1e6,
                                      "cpu_us_per_step": (time.process_time() - c0) / r_py.steps * 1e6}
    r_f = run_from(eng, data0, t0, y0, t0 + steps_ref * h)
    y_f_ref = reduced_state(ref, eng, r_f.y)
    fs = per_step(eng, t0, y0, data0, steps=max(steps_py, 2000))
    out["engine"] = {"steps": fs["steps"], "us_per_step": fs["us_per_step"], "cpu_us_per_step": fs["cpu_us_per_step"]}
    out["end_state_rel_diff_vs_reference"] = float(np.abs(y_f_ref - r.y).max() / np.abs(r.y).max())
    out["speedup_vs_reference"] = out["reference_dense_lemke"]["us_per_step"] / fs["us_per_step"]
    out["speedup_vs_oracle_compliance"] = out["oracle_compliance_lemke"]["us_per_step"] / fs["us_per_step"]
    out["cpu_speedup_vs_reference"] = out["reference_dense_lemke"]["cpu_us_per_step"] / fs["cpu_us_per_step"]
    set_data(eng, data0)
    return out


def trajectory_check(t_end=0.005) -> dict:
    """0 - t_end of the paper's drive by the engine and by the oracle (constant compliance, Lemke
    from scratch, Python RK4: about 0.3 s per step)."""
    drive = load_drive(EXAMPLE)
    fast = simulate(drive, progress=False, t_end=t_end)
    ref = simulate(drive, progress=False, t_end=t_end, system=compile_drive(drive))
    out = {"t_end_s": t_end, "engine_wall_s": fast.integration.wall_time_s, "oracle_wall_s": ref.integration.wall_time_s}
    diffs = {}
    for key in ("theta_rad", "omega_rad_s", "drive_torque_Nm", "belt_torque_Nm", "span_tension_N", "axial_force_N"):
        a, b = np.stack(fast.recorder.data[key]), np.stack(ref.recorder.data[key])
        diffs[key] = float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))
    out["max_rel_diff"] = diffs
    y = reduced_state(ref.system, fast.system, fast.integration.y)
    out["end_state_rel_diff"] = float(np.abs(y - ref.integration.y).max() / np.abs(ref.integration.y).max())
    out["lcp_failures"] = [fast.summary["contact"]["lcp_failures"], ref.summary["contact"]["lcp_failures"]]
    return out


def scaling(src, y_src, t_src, elements=(20, 40, 80, 160), warm_steps=200, timed_steps=300, rounds=3) -> dict:
    rows = []
    stable = {}
    for n in elements:
        drive = drive_with(elements=n)
        sysm = build(drive)
        y = interpolate_state(src, y_src, sysm)
        # A central difference that straddles a switch of a contact set (a point at the edge of a
        # velocity tolerance) adds a spurious eigenvalue ~ jump / perturbation, which only ever
        # shortens the step; it moves with the perturbation size, the system's eigenvalues do not:
        # the longest of the steps for three sizes is the one without it.
        steps_eps = []
        for eps in (2e-6, 6e-6, 2e-5):
            st = stable_step(sysm, t_src, y, eps=eps)  # on a copy of the data
            steps_eps.append(st["step_s"])
        stable[n] = max(steps_eps)
        log(f"  {n} elements: stable step {stable[n]:.3g} s (perturbations 2e-6, 6e-6, 2e-5: "
            f"{', '.join(f'{v:.3g}' for v in steps_eps)} s)")
    factor = src.drive.solver.step_s / stable[40] if 40 in stable else 0.5
    # the example's contact model refers to its own step (contact.model_step_s): keep that ratio
    ms = src.drive.contact.model_step_s
    ratio = ms / src.drive.solver.step_s if ms is not None else None
    # The machine's speed drifts over minutes (measured: the same work 20-60 % slower for a while),
    # which would bias a fit over rows timed one after the other.  So every row is timed in
    # `rounds` interleaved rounds over the same interval (same start state and warm-start
    # memory, caches emptied: the same arithmetic every round) and the least disturbed round is
    # kept, as the per-part costs keep the best batch.
    runs = {}
    for n in elements:
        h = factor * stable[n]
        drive = drive_with(elements=n, step=h, **({"model_step_s": ratio * h} if ratio else {}))
        sysm = build(drive)
        y = interpolate_state(src, y_src, sysm)
        r0 = run_from(sysm, sysm.data, t_src, y, t_src + warm_steps * h)
        runs[n] = (sysm, h, r0, sysm.data.copy())
    best = {}
    for _ in range(rounds):
        for n in elements:
            sysm, h, r0, mem0 = runs[n]
            d = mem0.copy()  # the same memory and caches every round: the same arithmetic
            d.counters[:] = 0.0
            t1 = t_src + warm_steps * h
            c0 = time.process_time()
            r = run_from(sysm, d, t1, r0.y, t1 + timed_steps * h)
            cpu = time.process_time() - c0
            if n not in best or r.wall_time_s < best[n][0].wall_time_s:
                best[n] = (r, cpu, sysm.rhs_evaluations, sysm.contact_counters()["lemke_calls"])
    typical = {}
    for _ in range(2):
        for n in elements:
            sysm, h, r0, mem0 = runs[n]
            r = best[n][0]
            # typical evaluation: the split at 5 states of the run (warm-start memory as the run had it)
            run_from(sysm, mem0, r0.t, r0.y, r.t)
            states = steady_states(sysm, r.t, r.y, sysm.data, n_states=5, every=20)
            parts, _ = split_costs(sysm, states, reps=max(5, int(2000 / n)))
            if n not in typical or parts["total"] < typical[n]["total"]:
                typical[n] = parts
    for n in elements:
        sysm, h, r0, mem0 = runs[n]
        r, cpu, n_rhs, lemke_calls = best[n]
        st = stages(sysm, r.t, r.y, sysm.data)
        parts = typical[n]
        rows.append({
            "elements": n,
            "stable_step_s": stable[n],
            "step_s": h,
            "us_per_rhs": r.wall_time_s / n_rhs * 1e6,
            "us_per_step": r.wall_time_s / r.steps * 1e6,
            "wall_per_simulated_s": r.wall_time_s / (r.steps * h),
            "cpu_us_per_rhs": cpu / n_rhs * 1e6,
            "cpu_per_simulated_s": cpu / (r.steps * h),
            "status": int(r.status),
            "lcp_size": int(len(st["prob"].bs)) if st else 0,
            "closed_points": int(len(st["kin"].idx)) if st else 0,
            "lemke_calls": lemke_calls,
            "typical_us_per_rhs": parts["total"],
            "parts_us": parts,
            "rounds": rounds,
        })
        log(f"  {n} elements: step {h:.3g} s, {rows[-1]['us_per_rhs']:.1f} us/rhs, "
            f"{rows[-1]['wall_per_simulated_s']:.3g} s per simulated s, LCP size {rows[-1]['lcp_size']}")
    sel = [r for r in rows if r["elements"] >= 40]
    return {
        "rows": rows,
        "safety_factor": factor,
        "rhs_exponent": fit_exponent([r["elements"] for r in sel], [r["us_per_rhs"] for r in sel]),
        "simulated_s_exponent": fit_exponent([r["elements"] for r in sel], [r["wall_per_simulated_s"] for r in sel]),
        "step_exponent": fit_exponent([r["elements"] for r in sel], [r["step_s"] for r in sel]),
        "cpu_rhs_exponent": fit_exponent([r["elements"] for r in sel], [r["cpu_us_per_rhs"] for r in sel]),
        "cpu_simulated_s_exponent": fit_exponent([r["elements"] for r in sel],
                                                 [r["cpu_per_simulated_s"] for r in sel]),
        "typical_rhs_exponent": fit_exponent([r["elements"] for r in sel], [r["typical_us_per_rhs"] for r in sel]),
    }


def reference_run() -> None:
    """The full 1.5 s run of the reference NumPy code (hours on a slow machine): the steady
    results the fast path is compared with."""
    drive = load_drive(EXAMPLE)
    import subprocess as sp

    commit = sp.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    dirty = sp.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True,
                   text=True).stdout.strip()
    if dirty:
        commit += " (modified: " + ", ".join(line.split()[-1] for line in dirty.splitlines()) + ")"
    out = simulate(drive, progress=False, system=compile_drive(drive))
    REFERENCE.write_text(json.dumps({"code": "beltdrive.simulation.simulate with the oracle (beltdrive.oracle)",
                                     "commit": commit, "date": time.strftime("%Y-%m-%d %H:%M"),
                                     "machine": platform.processor() or platform.machine(),
                                     "wall_time_s": out.integration.wall_time_s, "summary": out.summary},
                                    indent=1) + "\n")


# --------------------------------------------------------------------------- report
def _steady(summary: dict) -> dict:
    """Driver torque, span tensions and speed loss of a two-pulley summary."""
    return {"driver_torque_Nm": summary["pulleys"]["driver"]["torque_mean_Nm"],
            **{f"span_{s['from']}_{s['to']}_N": s["tension_mean_N"] for s in summary["spans"]},
            "speed_loss_rad_s": summary["speed_loss_rad_s"]}


def moreau_full_runs(n_runs: int, rk4_full: dict | None, elements: int | None = None) -> dict:
    """Full runs of the Moreau-Jean example (with ``elements`` elements instead of its own mesh);
    steady results against the RK4 full run."""
    from beltdrive.engine.moreau_system import with_moreau
    from beltdrive.kernel_cache import prepare

    data = tomllib.loads(EXAMPLE_MJ.read_text())
    if elements is not None:
        data["belt"]["elements"] = elements
    drive = parse_drive(data, name=data["name"])
    c0 = time.perf_counter()
    prepare(with_moreau(build(drive)), announce=False)
    warm_s = time.perf_counter() - c0
    walls, cpus, outcome = [], [], None
    for i in range(n_runs):
        sysm = with_moreau(build(drive))
        c0 = time.process_time()
        out = simulate(drive, system=sysm, progress=False)
        cpus.append(time.process_time() - c0)
        walls.append(out.integration.wall_time_s)
        log(f"  Moreau-Jean full run {i + 1}/{n_runs}, {drive.belt.elements} elements: {walls[-1]:.1f} s wall, "
            f"{cpus[-1]:.1f} s processor, "
            f"status {out.summary['status']}, load {os.getloadavg()[0]:.2f}")
        outcome = outcome or out
    s = outcome.summary
    res = {"elements": drive.belt.elements, "t_end_s": s["t_end_s"], "step_s": drive.solver.step_s,
           "theta": drive.solver.theta, "steps": s["performance"]["steps"],
           "median_wall_s": statistics.median(walls), "walls_s": walls, "median_cpu_s": statistics.median(cpus),
           "cpus_s": cpus, "us_per_step": statistics.median(walls) / s["performance"]["steps"] * 1e6,
           "load_s": warm_s, "status": s["status"], "contact": s["contact"], "steady": _steady(s),
           "energy_balance": s.get("energy_balance")}
    if rk4_full is not None:
        ref = _steady(rk4_full["summary"])
        res["rk4_steady"] = ref
        res["rel_diff_vs_rk4"] = {k: (res["steady"][k] - v) / abs(v) for k, v in ref.items()}
        res["speedup_vs_rk4"] = rk4_full["median_wall_s"] / res["median_wall_s"]
    return res


def moreau_full(n_runs: int, rk4_full: dict | None, fine_elements: int) -> dict:
    """:func:`moreau_full_runs` of the example, and (``fine_elements`` > 0) one full run with
    ``fine_elements`` elements (issue 10: "160 elements, 1.5 s simulated, in <= 2 minutes") with the
    exponent of the two meshes' full-run cost per simulated second: the whole run, start-up,
    samples and files included (the scaling rows time the steps alone, past the start-up)."""
    out = {"full_run": moreau_full_runs(n_runs, rk4_full)}
    if fine_elements > 0:
        coarse = out["full_run"]
        fine = moreau_full_runs(1, None, fine_elements)
        n = [coarse["elements"], fine_elements]
        fine["full_run_exponent"] = fit_exponent(n, [coarse["median_wall_s"], fine["median_wall_s"]])
        fine["cpu_full_run_exponent"] = fit_exponent(n, [coarse["median_cpu_s"], fine["median_cpu_s"]])
        out["fine_full_run"] = fine
    return out


def moreau_scaling(elements=(20, 40, 80, 160), t_spin=0.3, timed_steps=400, repeats=3) -> dict:
    """Cost per Moreau-Jean step of the example with ``elements`` elements, timed over
    ``timed_steps`` steps after ``t_spin`` s from rest, ``repeats`` times from the same state (a
    copy of the system each time; the median, all repeats recorded: one block of 200 steps
    scatters by up to 40 % on a shared virtual machine), and per simulated second at its step.
    ``t_spin`` 0.3 s: past the start-up (the drive's first 0.1-0.2 s, where points first settle
    on the pulleys and the LCP needs Lemke's algorithm at fine meshes), so that the rows measure
    the steady operation that makes up most of a run."""
    from beltdrive.engine.moreau_system import with_moreau

    rows = []
    for n in elements:
        data = tomllib.loads(EXAMPLE_MJ.read_text())
        data["belt"]["elements"] = n
        drive = parse_drive(data)
        h = drive.solver.step_s
        sysm = with_moreau(build(drive))
        stepper = sysm.stepper
        n_spin = int(round(t_spin / h))
        k, y0, st = stepper(sysm.model, sysm.data, sysm.y0.copy(), 0.0, h, 0, n_spin)
        walls, cpus = [], []
        for _ in range(repeats):
            s2 = sysm.copy()
            c0 = time.process_time()
            w0 = time.perf_counter()
            k, y, st = s2.stepper(s2.model, s2.data, y0.copy(), 0.0, h, n_spin, n_spin + timed_steps)
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
        wall = statistics.median(walls)
        cpu = statistics.median(cpus)
        us = wall / timed_steps * 1e6
        cnt = s2.contact_counters()
        rows.append({"elements": n, "step_s": h, "status": int(st), "us_per_step": us,
                     "cpu_us_per_step": cpu / timed_steps * 1e6, "wall_per_simulated_s": us * 1e-6 / h,
                     "cpu_per_simulated_s": cpu / timed_steps / h, "max_lcp_size": cnt["max_lcp_size"],
                     "lemke_calls": cnt["lemke_calls"], "repeats_us_per_step": [w / timed_steps * 1e6 for w in walls]})
        log(f"  Moreau-Jean {n} elements: {us:.0f} us/step ({rows[-1]['cpu_us_per_step']:.0f} processor), "
            f"{rows[-1]['wall_per_simulated_s']:.3g} s per simulated s, LCP size {cnt['max_lcp_size']}")
    sel = [r for r in rows if r["elements"] >= 40]
    return {"rows": rows,
            "simulated_s_exponent": fit_exponent([r["elements"] for r in sel], [r["wall_per_simulated_s"] for r in sel]),
            "cpu_simulated_s_exponent": fit_exponent([r["elements"] for r in sel],
                                                     [r["cpu_per_simulated_s"] for r in sel])}


def interleaved(mj: dict, pieces: int) -> None:
    """The speed-up with both full runs interleaved into ``mj["interleaved"]`` (none for 0)."""
    if pieces <= 0:
        return
    from interleaved_speedup import measure, summary_line

    log(f"RK4 and Moreau-Jean full runs interleaved in {pieces} pieces ...")
    mj["interleaved"] = measure(pieces)
    log("  " + summary_line(mj["interleaved"]))


def markdown_moreau(mj: dict) -> str:
    L = ["", "Moreau-Jean (issue 10):", "", "| quantity | value |", "|---|---|"]
    fr = mj.get("full_run")
    if fr:
        L.append(f"| full run, {fr['elements']} elements, step {fr['step_s']:g} s, theta {fr['theta']:g}, "
                 f"0-{fr['t_end_s']:g} s ({fr['steps']} steps), median of {len(fr['walls_s'])} | "
                 f"{fr['median_wall_s']:.2f} s wall ({fr['median_cpu_s']:.2f} s processor), "
                 f"{fr['us_per_step']:.0f} us/step |")
        L.append(f"| LCP failures / Lemke calls / max penetration | {fr['contact']['lcp_failures']} / "
                 f"{fr['contact']['lemke_calls']} / {fr['contact']['max_penetration_m']:.3g} m |")
        eb = (fr.get("energy_balance") or {}).get("run")
        if eb:
            L.append(f"| energy balance over the run: residual / work of the drives (method's dissipation) | "
                     f"{100 * eb['relative_residual']:.2f} % ({eb['numerical_dissipation_J']:.3g} J of "
                     f"{eb['drive_work_J']:.4g} J) |")
        if "speedup_vs_rk4" in fr:
            L.append(f"| speed-up vs RK4 (same invocation) | {fr['speedup_vs_rk4']:.1f}x |")
            for k, v in fr["rel_diff_vs_rk4"].items():
                L.append(f"| {k} vs RK4 | {fr['steady'][k]:.5g} vs {fr['rk4_steady'][k]:.5g} ({100 * v:+.2f} %) |")
    il = mj.get("interleaved")
    if il:
        lo, hi = il["piece_speedup_range"]
        L.append(f"| speed-up vs RK4, both full runs interleaved in {il['pieces']} pieces (RK4 / Moreau-Jean wall) | "
                 f"**{il['speedup']:.2f}x** ({il['rk4']['wall_s']:.1f} s / {il['moreau_jean']['wall_s']:.2f} s; "
                 f"per piece {il['piece_speedup_median']:.2f}x, {lo:.2f}-{hi:.2f}x) |")
    ff = mj.get("fine_full_run")
    if ff:
        L.append(f"| full run, {ff['elements']} elements, 0-{ff['t_end_s']:g} s ({ff['steps']} steps), status "
                 f"{ff['status']} | {ff['median_wall_s']:.1f} s wall ({ff['median_cpu_s']:.1f} s processor), "
                 f"{ff['contact']['lemke_calls']} Lemke calls |")
        L.append(f"| exponent of the full runs' cost per simulated second, {fr['elements'] if fr else '?'}-"
                 f"{ff['elements']} elements, wall / processor | {ff['full_run_exponent']:.2f} / "
                 f"{ff['cpu_full_run_exponent']:.2f} |")
    sc = mj.get("scaling")
    if sc:
        L += ["", "| elements | step [s] | us per step (wall / processor) | s per simulated s (wall / processor) | "
              "max LCP size | Lemke calls |", "|---|---|---|---|---|---|"]
        for r in sc["rows"]:
            L.append(f"| {r['elements']} | {r['step_s']:.3g} | {r['us_per_step']:.0f} / {r['cpu_us_per_step']:.0f} | "
                     f"{r['wall_per_simulated_s']:.3g} / {r['cpu_per_simulated_s']:.3g} | {r['max_lcp_size']} | "
                     f"{r['lemke_calls']} |")
        L.append(f"\nExponent of the cost per simulated second (40-160 elements), wall / processor: "
                 f"{sc['simulated_s_exponent']:.2f} / {sc['cpu_simulated_s_exponent']:.2f}.")
    return "\n".join(L)


def markdown(res: dict) -> str:
    L = []
    fr = res.get("full_run")
    L.append("| quantity | value |")
    L.append("|---|---|")
    if fr:
        L.append(f"| full run, {fr['elements']} elements, 0-{fr['t_end_s']:g} s ({fr['steps']} steps), median of "
                 f"{len(fr['walls_s'])} | {fr['median_wall_s']:.1f} s wall ({fr['median_cpu_s']:.1f} s processor) |")
        L.append(f"| LCP failures / Lemke calls in the full run | {fr['contact']['lcp_failures']} / "
                 f"{fr['contact']['lemke_calls']} |")
    c = res["compile"]
    if "compile_s" in c:  # absent with --skip-compile and no earlier results in --out
        L.append(f"| first-run compilation (empty cache) | {c['compile_s']:.1f} s |")
        L.append(f"| load from the cache (every later process) | {c['cache_load_s']:.2f} s |")
    else:
        L.append("| compilation | not measured (--skip-compile) |")
    ps = res["per_step"]
    L.append(f"| cost per step / per right-hand side (steady state, wall) | {ps['us_per_step']:.0f} us / "
             f"{ps['us_per_rhs']:.1f} us |")
    L.append(f"| the same, processor time | {ps['cpu_us_per_step']:.0f} us / {ps['cpu_us_per_rhs']:.1f} us |")
    rc = res["reference"]
    L.append(f"| reference (dense, Lemke, NumPy) per step | {rc['reference_dense_lemke']['us_per_step']:.0f} us |")
    L.append(f"| oracle with the constant compliance per step | {rc['oracle_compliance_lemke']['us_per_step']:.0f} us |")
    L.append(f"| speed-up vs reference / vs the compliance oracle | {res['speedup_vs_reference']:.0f}x / "
             f"{rc['speedup_vs_oracle_compliance']:.0f}x |")
    if res.get("steady_vs_reference"):
        s = res["steady_vs_reference"]
        L.append(f"| steady results vs reference full run, max relative difference | {s['max_rel_diff']:.2e} |")
    if res.get("step_check"):
        sc = res["step_check"]
        L.append(f"| steady results at the example's step {sc['step_s']:g} s vs the model step {sc['model_step_s']:g} s, "
                 f"max relative difference | {sc['max_rel_diff']:.2e} ({sc['wall_s_at_model_step']:.1f} s wall at "
                 f"{sc['model_step_s']:g} s) |")
    if res.get("trajectory"):
        tr = res["trajectory"]
        L.append(f"| 0-{tr['t_end_s']:g} s trajectory vs the oracle, max relative difference | "
                 f"{max(tr['max_rel_diff'].values()):.2e} |")
    L.append("")
    L.append("| part of one right-hand side (steady state, processor time, best of 5) | us |")
    L.append("|---|---|")
    for k, v in res["per_rhs_us"].items():
        L.append(f"| {k.replace('_', ' ')} | {v:.1f} |")
    L.append("")
    L.append("| elements | stable step [s] | step used [s] | LCP size | us per rhs, mean (wall / processor) | "
             "Lemke calls in the interval | us per rhs, typical | s per simulated s (wall / processor) |")
    L.append("|---|---|---|---|---|---|---|---|")
    for r in res["scaling"]:
        L.append(f"| {r['elements']} | {r['stable_step_s']:.3g} | {r['step_s']:.3g} | {r['lcp_size']} | "
                 f"{r['us_per_rhs']:.1f} / {r['cpu_us_per_rhs']:.1f} | {r['lemke_calls']} | "
                 f"{r['typical_us_per_rhs']:.1f} | {r['wall_per_simulated_s']:.3g} / {r['cpu_per_simulated_s']:.3g} |")
    L.append("")
    L.append(f"Exponents (fit over 40, 80, 160 elements), wall / processor time: cost per rhs "
             f"{res['rhs_scaling_exponent']:.2f} / {res['cpu_rhs_scaling_exponent']:.2f}, step "
             f"{res['step_scaling_exponent']:.2f}, cost per simulated second "
             f"{res['simulated_s_scaling_exponent']:.2f} / {res['cpu_simulated_s_scaling_exponent']:.2f}; "
             f"cost of a typical rhs (no Lemke fallback) {res['typical_rhs_scaling_exponent']:.2f}.")
    return "\n".join(L)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--full-runs", type=int, default=3, help="timed full runs (median); 0 skips them")
    ap.add_argument("--quick", action="store_true", help="no full runs and no trajectory check")
    ap.add_argument("--skip-compile", action="store_true",
                    help="do not re-measure the cold compilation (minutes on a loaded machine): keep the entry "
                         "of the previous results file, marked as such")
    ap.add_argument("--no-trajectory", action="store_true", help="skip the 0.05 s trajectory check")
    ap.add_argument("--no-step-check", action="store_true",
                    help="skip the full run at contact.model_step_s that justifies the example's step")
    ap.add_argument("--reference-steps", type=int, default=10, help="steps of the dense-Lemke reference")
    ap.add_argument("--reference-run", action="store_true",
                    help="redo the full reference run into benchmarks/reference_summary.json and stop")
    ap.add_argument("--compare-only", action="store_true",
                    help="recompare the full run in --out with benchmarks/reference_summary.json and reprint")
    ap.add_argument("--moreau-only", action="store_true",
                    help="only the Moreau-Jean part (and one RK4 full run to compare, unless --full-runs 0)")
    ap.add_argument("--moreau-elements", type=int, nargs="*", default=[20, 40, 80, 160],
                    help="element counts of the Moreau-Jean scaling rows")
    ap.add_argument("--moreau-fine-elements", type=int, default=160,
                    help="elements of the Moreau-Jean full run on a fine mesh (0: skip it; needs the full runs)")
    ap.add_argument("--interleaved-pieces", type=int, default=30,
                    help="pieces of the interleaved RK4 / Moreau-Jean full runs (0: skip them)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    if args.moreau_only:
        res = {"machine": {"processor": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
                           "threads": 1, "load_average_at_start": os.getloadavg()[0]},
               "date": time.strftime("%Y-%m-%d %H:%M"), "moreau_jean": {}}
        rk4_full = None
        if args.full_runs > 0:
            log("RK4 full run (for the comparison) ...")
            rk4_full, _ = full_runs(1)
            res["rk4_full_run"] = {k: v for k, v in rk4_full.items() if k != "summary"}
            log("Moreau-Jean full runs ...")
            res["moreau_jean"].update(moreau_full(args.full_runs, rk4_full, args.moreau_fine_elements))
        log("Moreau-Jean scaling ...")
        res["moreau_jean"]["scaling"] = moreau_scaling(tuple(args.moreau_elements))
        interleaved(res["moreau_jean"], args.interleaved_pieces)
        res["machine"]["load_average_at_end"] = os.getloadavg()[0]
        args.out.write_text(json.dumps(res, indent=1, default=float) + "\n")
        print(markdown_moreau(res["moreau_jean"]))
        log(f"written {args.out}")
        return 0
    if args.reference_run:
        reference_run()
        return 0
    if args.compare_only:
        res = json.loads(args.out.read_text())
        res["steady_vs_reference"] = compare_with_reference(res["full_run"]["summary"])
        args.out.write_text(json.dumps(res, indent=1, default=float) + "\n")
        print(markdown(res))
        return 0
    if args.quick:
        args.full_runs = 0
        args.interleaved_pieces = 0  # full runs too
        args.no_trajectory = True
    res = {"machine": {"processor": platform.processor() or platform.machine(), "python": platform.python_version(),
                       "numpy": np.__version__, "cpus": os.cpu_count(), "threads": 1,
                       "load_average_at_start": os.getloadavg()[0]},
           "date": time.strftime("%Y-%m-%d %H:%M")}
    if args.skip_compile:
        prev = json.loads(args.out.read_text()) if args.out.exists() else {}
        res["compile"] = dict(prev.get("compile", {}), not_remeasured="kept from the previous results file "
                              f"({prev.get('date', 'unknown date')}), --skip-compile")
    else:
        log("compilation ...")
        res["compile"] = compile_times()
    drive = load_drive(EXAMPLE)
    if args.full_runs > 0:
        log("full runs ...")
        res["full_run"], outcome = full_runs(args.full_runs)
        res["full_run"]["main_process_load_s"] = res["full_run"]["compile_s"]
        res["full_run"]["compile_s"] = res["compile"]["compile_s"]
        res["full_run"]["cache_load_s"] = res["compile"]["cache_load_s"]
        res["steady_vs_reference"] = compare_with_reference(outcome.summary)
        if not args.no_step_check:
            log("step check (one full run at the contact model's step) ...")
            res["step_check"] = step_check(res["full_run"])
        fast = outcome.system
        t_s, y_s = outcome.integration.t, outcome.integration.y
    else:
        log("run to a steady state (0.4 s) ...")
        fast = build(drive)
        warm_up(fast)
        out = simulate(drive, system=fast, progress=False, t_end=0.4)
        t_s, y_s = out.integration.t, out.integration.y
    mem_s = fast.data.copy()
    # shift the time base: the sampled states continue from the steady state
    log("cost per part ...")
    states = steady_states(fast, t_s, y_s, mem_s)
    res["per_rhs_us"], res["per_rhs_context"] = split_costs(fast, states)
    log("cost per step ...")
    res["per_step"] = per_step(fast, t_s, y_s, mem_s)
    log("reference paths ...")
    res["reference"] = reference_comparison(fast, t_s, y_s, mem_s, args.reference_steps, 100)
    res["speedup_vs_reference"] = res["reference"]["speedup_vs_reference"]
    if not args.no_trajectory:
        log("trajectory 0-0.005 s against the oracle ...")
        res["trajectory"] = trajectory_check()
    log("scaling ...")
    sc = scaling(fast, y_s, t_s)
    res["scaling"] = sc["rows"]
    res["scaling_safety_factor"] = sc["safety_factor"]
    res["rhs_scaling_exponent"] = sc["rhs_exponent"]
    res["simulated_s_scaling_exponent"] = sc["simulated_s_exponent"]
    res["step_scaling_exponent"] = sc["step_exponent"]
    res["cpu_rhs_scaling_exponent"] = sc["cpu_rhs_exponent"]
    res["cpu_simulated_s_scaling_exponent"] = sc["cpu_simulated_s_exponent"]
    res["typical_rhs_scaling_exponent"] = sc["typical_rhs_exponent"]
    log("Moreau-Jean ...")
    res["moreau_jean"] = {"scaling": moreau_scaling(tuple(args.moreau_elements))}
    interleaved(res["moreau_jean"], args.interleaved_pieces)
    if args.full_runs > 0:
        res["moreau_jean"].update(moreau_full(args.full_runs, res["full_run"], args.moreau_fine_elements))
    res["machine"]["load_average_at_end"] = os.getloadavg()[0]
    args.out.write_text(json.dumps(res, indent=1, default=float) + "\n")
    print(markdown(res) + markdown_moreau(res["moreau_jean"]))
    log(f"written {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
