"""``beltdrive reproduce``: the paper's Section 4 (Figs. 6-14) and a mesh-convergence study.

Every study is a set of independent runs of the paper's drive (Table 1, Eqs. 41-43) or of a
second drive with a small driver.  All runs of all requested studies go to Dask at once through
:func:`beltdrive.sweep.run_jobs` (the machinery of ``beltdrive sweep``), into
``DIR/runs/<run>/``; a run that completed before with the same resolved drive file is skipped,
so an interrupted report resumes.  The same drive is run once even where several studies use it
(the 40-element drive is the verification mesh, the first penalty set and the μ = 0.8 run).

Studies (``--only``): ``verification`` (Figs. 6-9), ``penalty`` (Fig. 10), ``friction``
(Fig. 11), ``excitation`` (Figs. 12-14), ``convergence`` (beyond the paper).  Outputs in DIR:
one PNG per figure, the data behind it (NetCDF, ``figNN_*.nc``), ``report.md``.

Integration step per mesh: the stable RK4 step of every drive is measured on its initial
state (:func:`beltdrive.stability.stable_step`), and the step is the largest divisor of the
output interval that is at most ``step_fraction`` (0.6) of it.  The contact model is that of a
4e-6 s step for every mesh (``contact.model_step_s``), so that only the discretisation changes.
The engine is the compiled RK4 fast path (the only integrator validated on these drives).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .model import Drive, DriveFileError, parse_drive
from .sweep import Job, RunResult, apply_setting, run_jobs, run_name

__all__ = ["Config", "FULL", "QUICK", "STUDIES", "PAPER_DRIVE", "SMALL_DRIVE", "PAPER_NUMBERS",
           "choose_step", "reproduce", "add_parser", "run_cli"]

STUDIES = ("verification", "penalty", "friction", "excitation", "convergence")

# Table 1 with Eqs. (41)-(42): the paper's drive, as examples/cepon2009_steady.toml.
PAPER_DRIVE: dict = {
    "name": "cepon2009",
    "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1.0e8, "damping_Pa_s": 5000.0, "area_m2": 1.0e-4,
             "inertia_m4": 2.08e-10, "elements": 40, "initial_tension_N": 550.0},
    "pulleys": [
        {"name": "driver", "center_m": [0.0, 0.0], "radius_m": 0.08125, "inertia_kg_m2": 0.02, "friction": 0.8,
         "drive": {"kind": "speed", "profile": {"type": "ramp", "value": 60.0, "ramp_time_s": 0.3}}},
        {"name": "driven", "center_m": [0.253, 0.0], "radius_m": 0.08125, "inertia_kg_m2": 0.02, "friction": 0.8,
         "drive": {"kind": "torque", "profile": {"type": "ramp", "value": -45.0, "ramp_time_s": 0.3}}},
    ],
    "contact": {"penalty_stiffness_N_m": 5.0e6, "penalty_damping_N_s_m": 3.0e2, "model_step_s": 4.0e-6},
    "solver": {"step_s": 5.0e-6, "t_end_s": 1.5, "output_interval_s": 1.0e-3},
    "output": {"window_s": [1.0, 1.5]},
}

# Eq. (43): the driver speed of Section 4.2.
EXCITATION_PROFILE = {"type": "ramp_harmonic", "value": 60.0, "ramp_time_s": 0.3, "amplitude": 10.0,
                      "frequency_hz": 10.0}

# A drive beyond the paper: the same belt on a small driver (R = 0.04 m, wrap 149 deg) and a big
# driven pulley, the paper's belt speed (120 rad/s x 0.04 m = 4.8 m/s) and its tension
# difference (66 N m / 0.12 m = 550 N).
SMALL_DRIVE: dict = json.loads(json.dumps(PAPER_DRIVE))
SMALL_DRIVE["name"] = "small_driver"
SMALL_DRIVE["pulleys"][0].update({"radius_m": 0.04, "inertia_kg_m2": 0.005})
SMALL_DRIVE["pulleys"][0]["drive"]["profile"]["value"] = 120.0
SMALL_DRIVE["pulleys"][1].update({"center_m": [0.30, 0.0], "radius_m": 0.12, "inertia_kg_m2": 0.05})
SMALL_DRIVE["pulleys"][1]["drive"]["profile"]["value"] = -66.0

# What the paper prints (Section 4).
PAPER_NUMBERS = {"speed_loss_rad_s": 0.82, "slack_N": 265.9, "tight_N": 820.1, "stick_friction_scatter_N_m": 2000.0,
                 "snapshot_s": 1.191}


@dataclass(frozen=True)
class Config:
    """What ``reproduce`` runs.  Times in s; element counts of the belt."""

    label: str = "full"
    t_end_s: float = 1.5
    window_s: tuple[float, float] = (1.0, 1.5)
    output_interval_s: float = 1.0e-3
    verification_elements: tuple[int, ...] = (32, 40, 60)
    base_elements: int = 40  # penalty, friction, excitation, Fig. 9
    penalty_sets: tuple[tuple[float, float], ...] = ((5.0e6, 3.0e2), (1.0e5, 3.0e2))
    friction_values: tuple[float, ...] = (0.4, 0.6, 0.8, 1.0, 1.2)
    excitation_t_end_s: float = 1.5
    excitation_window_s: tuple[float, float] = (1.0, 1.5)
    snapshot_s: float = 1.191
    convergence_elements: tuple[int, ...] = (20, 32, 40, 60, 80)
    small_elements: tuple[int, ...] = (20, 32, 40, 60, 80)
    step_fraction: float = 0.6
    fixed_step_s: float | None = None  # tests: skip the stable-step measurement


FULL = Config()
# --quick: the steady studies end at 0.8 s (window 0.6-0.8 s: the ramp ends at 0.3 s and the
# span tensions have settled by 0.6 s), the meshes are 20/32/40 for the verification, 32 for the
# penalty, friction and excitation studies (the paper shows 32 converged), the excitation runs to
# 1.2 s (window 1.0-1.2 s, with the t = 1.191 s snapshot), the convergence stops at 40 elements.
QUICK = Config(label="quick", t_end_s=0.8, window_s=(0.6, 0.8), verification_elements=(20, 32, 40),
               base_elements=32, excitation_t_end_s=1.2, excitation_window_s=(1.0, 1.2),
               convergence_elements=(12, 20, 32, 40), small_elements=(20, 32, 40))


# --------------------------------------------------------------------------- drives and steps
_STABLE_CACHE: dict[str, float] = {}


def stable_step_of(drive: Drive) -> float:
    """The stable RK4 step [s] of ``drive`` linearised at its initial state (compiled engine)."""
    from .stability import stable_step
    from .sweep import _compile
    from .toml_writer import drive_dict

    d = drive_dict(drive)
    d["solver"] = {}
    key = json.dumps(d, sort_keys=True)
    if key not in _STABLE_CACHE:
        _STABLE_CACHE[key] = float(stable_step(_compile(drive))["step_s"])
    return _STABLE_CACHE[key]


def choose_step(stable_s: float, output_interval_s: float, fraction: float) -> float:
    """The largest divisor of ``output_interval_s`` that is at most ``fraction`` of the stable step."""
    k = math.ceil(output_interval_s / (fraction * stable_s) - 1e-9)
    return output_interval_s / max(k, 1)


@dataclass
class _Spec:
    job: Job
    kind: str
    elements: int
    settings: dict
    stable_s: float | None


def _make(kind: str, n: int, cfg: Config, settings: dict | None = None) -> _Spec:
    base = SMALL_DRIVE if kind == "small" else PAPER_DRIVE
    data = json.loads(json.dumps(base))
    t_end, window = cfg.t_end_s, cfg.window_s
    if kind == "excitation":
        data["name"] = "cepon2009_excitation"
        data["pulleys"][0]["drive"]["profile"] = dict(EXCITATION_PROFILE)
        t_end, window = cfg.excitation_t_end_s, cfg.excitation_window_s
    data["belt"]["elements"] = int(n)
    data["solver"] = {"step_s": min(1e-6, cfg.output_interval_s), "t_end_s": t_end,
                      "output_interval_s": cfg.output_interval_s, "progress": False}
    data["output"] = {"window_s": list(window)}
    settings = dict(settings or {})
    for k, v in settings.items():
        apply_setting(data, k, v)
    drive = parse_drive(data, name=data["name"])
    stable = None
    if cfg.fixed_step_s is not None:
        step = cfg.fixed_step_s
    else:
        stable = stable_step_of(drive)
        step = choose_step(stable, cfg.output_interval_s, cfg.step_fraction)
    data["solver"]["step_s"] = step
    drive = parse_drive(data, name=data["name"])
    short = {"contact.penalty_stiffness_N_m": "Kp", "contact.penalty_damping_N_s_m": "Cp"}
    suffix = run_name({short.get(k, k.split(".")[-1]): v for k, v in settings.items()}) if settings else ""
    name = f"{kind}_n{n}" + (f"_{suffix}" if suffix else "")
    return _Spec(Job(name=name, drive=drive, point={"elements": n, **settings}), kind, n, settings, stable)


def _friction_settings(mu: float) -> dict:
    return {"pulleys.driver.friction": float(mu), "pulleys.driven.friction": float(mu)}


def plan(cfg: Config, studies: Sequence[str]) -> dict[str, list[_Spec]]:
    """The runs of every study (shared runs appear in several studies under the same name)."""
    out: dict[str, list[_Spec]] = {}
    nb = cfg.base_elements
    if "verification" in studies:
        out["verification"] = [_make("paper", n, cfg) for n in cfg.verification_elements]
        if nb not in cfg.verification_elements:
            out["verification"].append(_make("paper", nb, cfg))
    if "penalty" in studies:
        out["penalty"] = [_make("paper", nb, cfg, {} if (K, C) == (5.0e6, 3.0e2) else
                                {"contact.penalty_stiffness_N_m": K, "contact.penalty_damping_N_s_m": C})
                          for K, C in cfg.penalty_sets]
    if "friction" in studies:
        out["friction"] = [_make("paper", nb, cfg, {} if mu == 0.8 else _friction_settings(mu))
                           for mu in cfg.friction_values]
    if "excitation" in studies:
        out["excitation"] = [_make("excitation", nb, cfg)]
    if "convergence" in studies:
        out["convergence"] = ([_make("paper", n, cfg) for n in cfg.convergence_elements]
                              + [_make("small", n, cfg) for n in cfg.small_elements])
    return out


# --------------------------------------------------------------------------- reading runs
def _load(run_dir: Path):
    import xarray as xr

    return xr.load_dataset(run_dir / "results.nc")


def _roles(drive: Drive) -> tuple[int, int]:
    kinds = [p.drive.kind for p in drive.pulleys]
    a = kinds.index("speed")
    return a, 1 - a


def _span_index(summary: dict, drive: Drive) -> tuple[int, int]:
    """(slack, tight) indices of the span dimension: the span arriving at the driven / driver."""
    a, b = _roles(drive)
    names = [p.name for p in drive.pulleys]
    to = [s["to"] for s in summary["spans"]]
    return to.index(names[b]), to.index(names[a])


def contact_samples(ds, pulley: int, window: tuple[float, float]) -> dict[str, np.ndarray]:
    """Contact samples of one pulley over ``window`` as 1-D arrays: angle_deg, f_N_N_m, f_T_N_m,
    gT_dot_m_s, gN_dot_m_s, contact_set, time_s.

    ``gN_dot_m_s`` is the recorded normal relative velocity where the results hold it, else the
    central difference of the gap ``gN_m`` of the same material point over the neighbouring
    output samples (NaN where the point was not on this pulley in both)."""
    t = ds["time"].values
    sel = np.nonzero((t >= window[0] - 1e-9) & (t <= window[1] + 1e-9))[0]
    cpul = ds["contact_pulley"].values
    on = cpul[sel] == pulley
    out = {
        "angle_deg": np.degrees(ds["contact_wrap_angle_rad"].values[sel][on]),
        "f_N_N_m": ds["f_N_N_m"].values[sel][on],
        "f_T_N_m": ds["f_T_N_m"].values[sel][on],
        "gT_dot_m_s": ds["gT_dot_m_s"].values[sel][on],
        "contact_set": ds["contact_set"].values[sel][on],
        "time_s": np.broadcast_to(t[sel][:, None], on.shape)[on],
    }
    if "gN_dot_m_s" in ds:
        out["gN_dot_m_s"] = ds["gN_dot_m_s"].values[sel][on]
    else:
        g = ds["gN_m"].values
        gd = np.full(g.shape, np.nan)
        both = (cpul[2:] == pulley) & (cpul[:-2] == pulley)
        dt = (t[2:] - t[:-2])[:, None]
        gd[1:-1] = np.where(both, (g[2:] - g[:-2]) / dt, np.nan)
        out["gN_dot_m_s"] = gd[sel][on]
    return out


def snapshot_samples(ds, pulley: int, t_snap: float) -> dict[str, Any]:
    """The contact samples of one pulley at the output time nearest ``t_snap``."""
    t = ds["time"].values
    k = int(np.argmin(np.abs(t - t_snap)))
    s = contact_samples(ds, pulley, (t[k], t[k]))
    s["time_s"] = float(t[k])
    return s


def binned(angle_deg: np.ndarray, values: np.ndarray, width_deg: float = 2.5) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``values`` per angular bin ``[k w, (k+1) w)`` of width ``w = width_deg`` (the same
    bins for every run; empty bins left out).  Returns the bin centres and the means."""
    if angle_deg.size == 0:
        return np.zeros(0), np.zeros(0)
    k = np.floor(np.asarray(angle_deg) / width_deg).astype(int)
    k0 = int(k.min())
    idx = k - k0
    cnt = np.bincount(idx)
    mean = np.bincount(idx, weights=values) / np.maximum(cnt, 1)
    centre = (np.arange(cnt.size) + k0 + 0.5) * width_deg
    ok = cnt > 0
    return centre[ok], mean[ok]


def _analytic(drive: Drive) -> dict:
    """closure -> SteadyState or None (gross slip / not applicable)."""
    from .analytic import AnalyticError, steady_state_from_drive

    out = {}
    for closure in ("length", "classical"):
        try:
            out[closure] = steady_state_from_drive(drive, closure=closure)
        except AnalyticError:
            out[closure] = None
    return out


def _ana_curves(ss, role: str) -> dict | None:
    if ss is None:
        return None
    ps = ss.driver if role == "driver" else ss.driven
    g = ps.grid(721)
    return {"angle_deg": np.degrees(g["phi_rad"]), "normal_force_N_m": g["normal_force_N_m"],
            "friction_force_N_m": g["friction_force_N_m"], "rel_velocity_m_s": g["rel_velocity_m_s"]}


def _write_data(path: Path, series: dict[str, np.ndarray], attrs: dict) -> Path:
    """The data behind a figure: every series a variable on its own dimension (NetCDF)."""
    import xarray as xr

    ds = xr.Dataset({k: (f"{k}_i", np.asarray(v, dtype=float)) for k, v in series.items()})
    ds.attrs.update({k: (json.dumps(v) if not isinstance(v, (str, int, float)) else v) for k, v in attrs.items()})
    ds.to_netcdf(path)
    return path


def _rel(x: float | None, ref: float | None) -> str:
    if x is None or ref is None or ref == 0 or not np.isfinite(x):
        return "–"
    return f"{100.0 * (x - ref) / abs(ref):+.1f} %"


def _deg(x: float) -> str:
    """An angle in whole degrees (no "-0")."""
    return f"{int(round(x))}"


def _fmt(x: float | None, nd: int = 4) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "–"
    return f"{x:.{nd}g}"


# --------------------------------------------------------------------------- the studies
@dataclass
class _Ctx:
    cfg: Config
    out: Path
    root: Path
    results: dict[str, RunResult]
    figures: list[str] = field(default_factory=list)
    table: list[dict] = field(default_factory=list)
    sections: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    cpu0: float = 0.0
    specs: dict = field(default_factory=dict)  # every run, by name
    steady: dict = field(default_factory=dict)

    def ok(self, spec: _Spec) -> bool:
        r = self.results.get(spec.job.name)
        return r is not None and r.ok

    def rdir(self, spec: _Spec) -> Path:
        return self.root / spec.job.name


def _steady(ctx: _Ctx, spec: _Spec) -> dict | None:
    """``beltdrive report``'s numbers of a completed run (cached)."""
    from .report import steady_report

    if not ctx.ok(spec):
        return None
    if spec.job.name not in ctx.steady:
        ctx.steady[spec.job.name] = steady_report(ctx.rdir(spec))
    return ctx.steady[spec.job.name]


def _label(spec: _Spec) -> str:
    return f"{spec.elements} elements"


def _study_verification(ctx: _Ctx, specs: list[_Spec]) -> None:
    cfg = ctx.cfg
    meshes = [s for s in specs if s.elements in cfg.verification_elements]
    done = [s for s in meshes if ctx.ok(s)]
    base = next((s for s in specs if s.elements == cfg.base_elements), None)
    if not done:
        ctx.sections.append("## Verification (Figs. 6–9)\n\nNo verification run completed.\n")
        return
    from . import paper_figures as pf

    drive = done[0].job.drive
    ia, ib = _roles(drive)
    ana = _analytic(drive)
    w0 = drive.pulleys[ia].drive.profile.value
    speeds, series, runs = [], {}, []
    for s in done:
        ds = _load(ctx.rdir(s))
        t = ds["time"].values
        om = ds["omega_rad_s"].values
        speeds.append({"label": _label(s), "time_s": t, "driver_rad_s": om[:, ia], "driven_rad_s": om[:, ib]})
        series[f"time_s_n{s.elements}"] = t
        series[f"driver_omega_rad_s_n{s.elements}"] = om[:, ia]
        series[f"driven_omega_rad_s_n{s.elements}"] = om[:, ib]
        r = {"label": _label(s), "elements": s.elements}
        for role, k in (("driver", ia), ("driven", ib)):
            r[role] = contact_samples(ds, k, cfg.window_s)
        runs.append(r)
    p = pf.fig06_speeds(ctx.out / "fig06_angular_velocity.png", speeds,
                        {c: (ss.driven_omega_rad_s if ss else None) for c, ss in ana.items()},
                        PAPER_NUMBERS["speed_loss_rad_s"], w0, cfg.window_s)
    _write_data(ctx.out / "fig06_angular_velocity.nc", series, {"figure": "Fig. 6", "units": "s, rad/s"})
    ctx.figures.append(p.name)
    ana_c = {role: {c: _ana_curves(ss, role) for c, ss in ana.items()} for role in ("driver", "driven")}
    p7 = pf.fig07_contact_forces(ctx.out / "fig07_contact_forces.png", runs, ana_c, cfg.window_s)
    p8 = pf.fig08_rel_velocity(ctx.out / "fig08_rel_tangential_velocity.png", runs, ana_c, cfg.window_s)
    ser7: dict[str, np.ndarray] = {}
    for r in runs:
        for role in ("driver", "driven"):
            for key in ("angle_deg", "f_N_N_m", "f_T_N_m", "gT_dot_m_s", "time_s"):
                ser7[f"{role}_{key}_n{r['elements']}"] = r[role][key]
    for role in ("driver", "driven"):
        for c, d in ana_c[role].items():
            if d is not None:
                for key, v in d.items():
                    ser7[f"{role}_analytic_{c}_{key}"] = v
    _write_data(ctx.out / "fig07_08_contact.nc", ser7, {"figure": "Figs. 7 and 8", "window_s": list(cfg.window_s),
                                                         "units": "deg, N/m, m/s, s"})
    ctx.figures += [p7.name, p8.name]
    # the table: every completed run of the paper's drive with the paper's parameters (any study)
    paper_runs = sorted((s for s in ctx.specs.values() if s.kind == "paper" and not s.settings), key=lambda s: s.elements)
    rep = {s.elements: _steady(ctx, s) for s in paper_runs}
    b = base if base is not None and ctx.ok(base) else done[-1]
    ds = _load(ctx.rdir(b))
    summ = json.loads((ctx.rdir(b) / "summary.json").read_text())
    isl, iti = _span_index(summ, drive)
    T = ds["span_tension_N"].values
    ana_T = {c: ((ss.slack_N, ss.tight_N) if ss else None) for c, ss in ana.items()}
    p9 = pf.fig09_span_tensions(ctx.out / "fig09_span_tension.png", ds["time"].values, T[:, isl], T[:, iti], ana_T,
                                (PAPER_NUMBERS["slack_N"], PAPER_NUMBERS["tight_N"]), _label(b))
    _write_data(ctx.out / "fig09_span_tension.nc", {"time_s": ds["time"].values, "slack_N": T[:, isl],
                                                    "tight_N": T[:, iti]}, {"figure": "Fig. 9", "units": "s, N"})
    ctx.figures.append(p9.name)

    # --- table rows
    L, C = ana.get("length"), ana.get("classical")
    EA = drive.belt.youngs_modulus_Pa * drive.belt.area_m2
    sims = {n: r for n, r in rep.items() if r is not None}

    def simcell(key, ref):
        return "; ".join(f"{n}: {_fmt(r.get(key))} ({_rel(r.get(key), ref)})" for n, r in sorted(sims.items()))

    pl = PAPER_NUMBERS["speed_loss_rad_s"]
    loss40 = sims.get(cfg.base_elements, next(iter(sims.values()), {})).get("speed_loss_rad_s") if sims else None
    dT = (PAPER_NUMBERS["tight_N"] - PAPER_NUMBERS["slack_N"])
    ea_needed = w0 * dT / pl
    ctx.table.append({
        "quantity": "speed loss ω₁R₁/R₂ − ω₂ [rad/s] (Fig. 6)", "paper": pl,
        "length": L.speed_loss_rad_s if L else None, "classical": C.speed_loss_rad_s if C else None,
        "sim": simcell("speed_loss_rad_s", pl),
        "why": (f"Creep kinematics fixes the loss from the span tensions and EA: with Table 1's EA = {EA:.3g} N the "
                f"simulation's own tensions give {_fmt(sims[max(sims)]['speed_loss_creep_kinematics_rad_s'])} rad/s "
                f"and the simulation {_fmt(loss40)} rad/s. The printed 0.82 rad/s would need EA ≈ ω₁(T_t − T_s)/0.82 "
                f"= {ea_needed:.3g} N (small strain), {ea_needed / EA:.1f}× Table 1's: it does not follow from Table 1."
                if sims else "no run")})
    for key, paper_v, label in (("slack_N", PAPER_NUMBERS["slack_N"], "slack span tension [N] (Fig. 9)"),
                                ("tight_N", PAPER_NUMBERS["tight_N"], "tight span tension [N] (Fig. 9)")):
        ctx.table.append({
            "quantity": label, "paper": paper_v,
            "length": getattr(L, key) if L else None, "classical": getattr(C, key) if C else None,
            "sim": simcell(key, paper_v),
            "why": (f"The paper's pair has the difference {dT:.1f} N = 45 N m / 0.0812 m (Table 1 says R = 0.08125 m: "
                    f"{45 / 0.08125:.1f} N) and the sum {PAPER_NUMBERS['tight_N'] + PAPER_NUMBERS['slack_N']:.1f} N, "
                    f"below 2T₀ = 1100 N. The classical closure keeps the sum at 2T₀ "
                    f"({_fmt(C.tension_sum_N if C else None)} N); the conserved belt length (length closure, and the "
                    f"simulation, which conserves it) gives a larger sum ({_fmt(L.tension_sum_N if L else None)} N) "
                    f"because the slip arcs carry the logarithmic, not the arithmetic, mean of the span tensions. "
                    f"The paper pre-tensions by moving the pulleys apart, which fixes neither closure exactly.")})
    # stick / slip observations
    zl = []
    agree = [n for n, r in sorted(sims.items()) if all([x[0] for x in zs] == ["stick", "slip"] for zs in r["zones"].values())]
    for n, r in sorted(sims.items()):
        z = r["zones"]
        zl.append(f"{n}: " + ", ".join(f"{name} " + " + ".join(f"{a} {_deg(b0)}–{_deg(b1)}°" for a, b0, b1 in zs)
                                       for name, zs in z.items()))
    ctx.table.append({
        "quantity": "zones on each pulley (Fig. 8): one stick zone (ġ_T = 0) at the entry, one slip zone at the exit",
        "paper": "one stick, one slip zone per pulley",
        "length": (f"stick {math.degrees(L.driver.stick_arc_rad):.1f}° / slip {math.degrees(L.driver.slip_arc_rad):.1f}°"
                   if L else None),
        "classical": (f"stick {math.degrees(C.driver.stick_arc_rad):.1f}° / slip "
                      f"{math.degrees(C.driver.slip_arc_rad):.1f}°" if C else None),
        "sim": "; ".join(zl),
        "why": (f"One stick zone followed by one slip zone on both pulleys with {', '.join(map(str, agree)) or 'no'} "
                f"elements{'' if len(agree) == len(sims) else ' (the other meshes break the zones up)'}, the boundary "
                "within a few degrees of the analytical one. The simulated zone edges are bins of the wrap (36 over "
                "the wrap), and the analytical arcs neglect bending stiffness and the belt's normal motion.")})
    # friction in the stick zone, and at the entry
    fr, widths = [], []
    stick_end = math.degrees(L.driver.stick_arc_rad) if L else 90.0
    for r in runs:
        s = r["driver"]
        a = s["angle_deg"]
        inner = (a > 10.0) & (a < stick_end - 10.0)
        entry = a <= 10.0
        if np.any(inner):
            fT = s["f_T_N_m"]
            widths.append((r["elements"], float(np.percentile(fT[inner], 95) - np.percentile(fT[inner], 5))))
            fr.append(f"{r['elements']}: over 10–{stick_end - 10:.0f}° mean f_T {np.mean(fT[inner]):.0f} N/m, mean "
                      f"magnitude {np.mean(np.abs(fT[inner])):.0f} N/m, 5–95 % {np.percentile(fT[inner], 5):.0f} … "
                      f"{np.percentile(fT[inner], 95):.0f} N/m; first 10°: mean magnitude "
                      f"{np.mean(np.abs(fT[entry])) if np.any(entry) else float('nan'):.0f} N/m; μ f_N ≈ "
                      f"{drive.pulleys[ia].friction * np.mean(s['f_N_N_m'][inner]):.0f} N/m")
    # the stick-zone friction scatter of issue 13 (summary.json: std of f_T over the sticking points of
    # the stick zone / their mean f_N), per mesh
    names = [p.name for p in drive.pulleys]
    scat = []
    for sp_ in done:
        summ = json.loads((ctx.rdir(sp_) / "summary.json").read_text())
        rr = [summ["pulleys"][names[k]].get("stick_friction_scatter_ratio") for k in (ia, ib)]
        if all(v is not None for v in rr):
            scat.append(f"{sp_.elements}: {rr[0]:.3f} / {rr[1]:.3f}")
    if scat:
        fr.append("stick-zone scatter ratio (driver / driven; std of f_T over the sticking points from 30° of wrap to "
                  "the 90 %-sticking boundary, over their mean f_N) " + ", ".join(scat))
    osc = []
    for sp in speeds:
        sel = (sp["time_s"] >= cfg.window_s[0]) & (sp["time_s"] <= cfg.window_s[1])
        osc.append(f"{sp['label'].split()[0]}: ±{(np.max(sp['driven_rad_s'][sel]) - np.min(sp['driven_rad_s'][sel])) / 2:.2f}")
    ctx.table.append({
        "quantity": "friction in the stick zone (Fig. 7c, d): practically zero, slightly above zero where the belt enters",
        "paper": "≈ 0, > 0 at the entry", "length": "0", "classical": "0", "sim": "; ".join(fr),
        "why": "At the entry the belt is bent onto the pulley by the penalty forces and its stretch changes there, "
               "as the paper says. Along the stick zone the window mean of f_T is near zero, and single samples "
               "scatter by a few hundred N/m, evenly along the arc: each material point keeps, within a few tens of "
               "N/m through its whole passage, the friction it took on in the first 20–30° of wrap, where its element "
               "is bent onto the pulley and the normal forces swing between the impact and continuous sets (measured "
               "per material point on the 40-element run, 2026-12-16: the spread between points is 10–20 times the "
               "spread along one point's passage). A sticking belt cannot shed it: exact Coulomb friction holds any "
               "force inside the cone. Before the slip zone each point, still sticking, takes up 0.7–0.9 of "
               "μ₀ f_N over its last 7–10° (about one point spacing at 40 elements): point forces represent the "
               "jump from zero to full friction at the boundary as a ramp, and at 32 and 40 elements that ramp, in "
               "the last 5° bin of the zone, holds 56–76 % of the variance of the scatter ratio "
               "(benchmarks/stick_zone_study.md, 2026-12-21); while a point ramps up its upstream neighbour dips "
               "to the opposite sign. The drive also still oscillates in "
               f"the window (driven speed {', '.join(osc)} rad/s about its mean). The steady theory has none of it."
               + (" The scatter does not shrink on finer meshes (5–95 % width " + ", ".join(f"{n}: {w:.0f}" for n, w in widths)
                  + " N/m), so it is no discretisation error that goes away with the mesh; the paper's Fig. 7 shows "
                  "none." if len(widths) >= 2 and widths[-1][1] >= widths[0][1] else "")})
    ctx.sections.append(_verification_text(ctx, sims, ana, drive))


def _verification_text(ctx: _Ctx, sims: dict, ana: dict, drive: Drive) -> str:
    L, C = ana.get("length"), ana.get("classical")
    lines = ["## Verification (Figs. 6–9)", "",
             f"Paper's drive (Table 1, Eqs. 41–42), t_end = {ctx.cfg.t_end_s:g} s, averaging window "
             f"{ctx.cfg.window_s[0]:g}–{ctx.cfg.window_s[1]:g} s.", "",
             "![Fig. 6](fig06_angular_velocity.png)", "", "![Fig. 7](fig07_contact_forces.png)", "",
             "![Fig. 8](fig08_rel_tangential_velocity.png)", "", "![Fig. 9](fig09_span_tension.png)", "",
             "| elements | tight [N] | slack [N] | tight − slack [N] | driver torque [N m] | speed loss [rad/s] | "
             "creep kinematics [rad/s] | max penetration [m] |", "|---|---|---|---|---|---|---|---|"]
    for n, r in sorted(sims.items()):
        lines.append(f"| {n} | {_fmt(r['tight_N'], 5)} | {_fmt(r['slack_N'], 5)} | {_fmt(r['tension_difference_N'], 5)} | "
                     f"{_fmt(r['driver_torque_mean_Nm'], 5)} | {_fmt(r['speed_loss_rad_s'])} | "
                     f"{_fmt(r['speed_loss_creep_kinematics_rad_s'])} | {_fmt(r['max_penetration_m'], 3)} |")
    for name, ss in (("length", L), ("classical", C)):
        if ss:
            lines.append(f"| analytical, {name} closure | {_fmt(ss.tight_N, 5)} | {_fmt(ss.slack_N, 5)} | "
                         f"{_fmt(ss.tight_N - ss.slack_N, 5)} | {_fmt(ss.driver_torque_Nm, 5)} | "
                         f"{_fmt(ss.speed_loss_rad_s)} | | |")
    lines.append("")
    return "\n".join(lines)


def _study_penalty(ctx: _Ctx, specs: list[_Spec]) -> None:
    from . import paper_figures as pf

    cfg = ctx.cfg
    runs, series, means = [], {}, []
    for (K, C), s in zip(cfg.penalty_sets, specs):
        if not ctx.ok(s):
            continue
        ds = _load(ctx.rdir(s))
        ia, _ = _roles(s.job.drive)
        smp = contact_samples(ds, ia, cfg.window_s)
        src = "recorded" if "gN_dot_m_s" in ds else "central difference of the gap g_N over the output interval"
        runs.append({"label": f"K_p = {K:.3g} N/m, C_p = {C:.3g} N s/m", "driver": smp})
        for k, v in smp.items():
            series[f"{k}_Kp{K:g}_Cp{C:g}"] = v
        means.append(((K, C), binned(smp["angle_deg"], smp["f_N_N_m"]), smp))
    if not runs:
        ctx.sections.append("## Penalty parameters (Fig. 10)\n\nNo penalty run completed.\n")
        return
    p = pf.fig10_penalty(ctx.out / "fig10_penalty.png", runs, cfg.window_s, src)
    _write_data(ctx.out / "fig10_penalty.nc", series, {"figure": "Fig. 10", "gN_dot": src,
                                                       "units": "deg, N/m, m/s, s"})
    ctx.figures.append(p.name)
    diff_txt = "–"
    if len(means) == 2:
        (a_ang, a_f), (b_ang, b_f) = means[0][1], means[1][1]
        fa = dict(zip(np.round(a_ang, 6), a_f))
        fb = dict(zip(np.round(b_ang, 6), b_f))
        common = sorted(set(fa) & set(fb))
        entry = [x for x in common if x <= 30.0]
        inner = [x for x in common if 30.0 < x <= 150.0]

        def rel(xs):
            return max(abs(fa[x] - fb[x]) / max(abs(fa[x]), 1e-9) for x in xs) if xs else float("nan")

        parts = []
        for (K, C), s in zip(cfg.penalty_sets, specs):
            rep = _steady(ctx, s)
            if rep:
                parts.append(f"K_p = {K:.3g} N/m: tight/slack {rep['tight_N']:.1f}/{rep['slack_N']:.1f} N, speed loss "
                             f"{rep['speed_loss_rad_s']:.3f} rad/s, max penetration {rep['max_penetration_m']:.2g} m, "
                             f"{int(np.sum(means[[m[0] for m in means].index((K, C))][2]['contact_set'] == 1))} impact "
                             "samples (I_S)")
        diff_txt = (f"largest difference of the 2.5°-bin mean f_N: {100 * rel(entry):.0f} % in the first 30° "
                    f"(entry), {100 * rel(inner):.1f} % over 30–150°; " + "; ".join(parts))
    ctx.table.append({
        "quantity": "penalty parameters (Fig. 10): differences only where the belt enters, none in the LCP region",
        "paper": "practically no difference in the LCP region", "length": "–", "classical": "–", "sim": diff_txt,
        "why": "The LCP fixes the continuous-contact forces whatever K_p and C_p, and only the impact set uses them; "
               "but a contact keeps the penetration it had when it joined the continuous set (the LCP holds "
               "g̈_N + ġ_N/τ = 0, not g_N = 0). A soft penalty lets the belt sink deeper at the entry, the belt then "
               "runs on a smaller radius along the wrap, its path is shorter and the span tensions drop: that, "
               "and the normal-force scatter it brings along the wrap, is the influence seen here."})
    ctx.sections.append("\n".join([
        "## Penalty parameters (Fig. 10)", "",
        f"{cfg.base_elements} elements. The caption's second set reads \"K_p = 1E5 Ns/m\": read as "
        "K_p = 1·10⁵ N/m with C_p = 3·10² N s/m unchanged. The symbol is K_p, a stiffness (N/m), and the caption "
        "names no C_p; a damping of 10⁵ N s/m at a contact point of mass ~10⁻³ kg would give an eigenvalue near "
        "−10⁸ s⁻¹ and an explicit step of ~10⁻⁸ s, which the paper's RK4 could not have run.", "",
        f"The normal relative velocity is the {src}.", "", "![Fig. 10](fig10_penalty.png)", "", diff_txt, ""]))


def _study_friction(ctx: _Ctx, specs: list[_Spec]) -> None:
    from . import paper_figures as pf

    cfg = ctx.cfg
    curves, series, rows, sim_arcs, ana_arcs = [], {}, [], [], []
    for mu, s in zip(cfg.friction_values, specs):
        if not ctx.ok(s):
            rows.append(f"| {mu:g} | run {ctx.results.get(s.job.name).status if ctx.results.get(s.job.name) else 'missing'} | | | |")
            continue
        ds = _load(ctx.rdir(s))
        ia, _ = _roles(s.job.drive)
        smp = contact_samples(ds, ia, cfg.window_s)
        ang, fN = binned(smp["angle_deg"], smp["f_N_N_m"])
        _, fT = binned(smp["angle_deg"], smp["f_T_N_m"])
        ana = _analytic(s.job.drive)
        curves.append({"mu": mu, "angle_deg": ang, "f_N_N_m": fN, "f_T_N_m": fT,
                       "ana": _ana_curves(ana.get("length"), "driver")})
        series.update({f"angle_deg_mu{mu:g}": ang, f"f_N_N_m_mu{mu:g}": fN, f"f_T_N_m_mu{mu:g}": fT})
        rep = _steady(ctx, s)
        zones = rep["zones"][s.job.drive.pulleys[ia].name] if rep else []
        stick = [z for z in zones if z[0] == "stick"]
        L = ana.get("length")
        sim_arcs.append(f"μ = {mu:g}: {' + '.join(f'{_deg(z[1])}–{_deg(z[2])}°' for z in stick) or '–'}")
        ana_arcs.append(f"μ = {mu:g}: {math.degrees(L.driver.stick_arc_rad):.1f}°" if L else f"μ = {mu:g}: gross slip")
        rows.append(f"| {mu:g} | {', '.join(f'{_deg(z[1])}–{_deg(z[2])}°' for z in stick) or '–'} | "
                    f"{math.degrees(L.driver.stick_arc_rad):.1f}° | "
                    f"{math.degrees(L.driver.slip_arc_rad):.1f}° |" if L else f"| {mu:g} | – | gross slip | |")
    if not curves:
        ctx.sections.append("## Friction coefficient (Fig. 11)\n\nNo friction run completed.\n")
        return
    p = pf.fig11_friction(ctx.out / "fig11_friction.png", curves, cfg.window_s)
    _write_data(ctx.out / "fig11_friction.nc", series, {"figure": "Fig. 11", "units": "deg, N/m"})
    ctx.figures.append(p.name)
    ctx.table.append({
        "quantity": "friction coefficient (Fig. 11): the stick arc grows and the slip arc shrinks with μ",
        "paper": "stick arc grows with μ", "length": "driver stick arc: " + "; ".join(ana_arcs), "classical": "–",
        "sim": "driver stick zone: " + "; ".join(sim_arcs),
        "why": "Euler–Eytelwein: the slip arc ln(T_t/T_s)/μ shrinks as 1/μ."})
    ctx.sections.append("\n".join([
        "## Friction coefficient (Fig. 11)", "",
        f"{cfg.base_elements} elements, the same μ on both pulleys; the curves are the driver's.", "",
        "![Fig. 11](fig11_friction.png)", "",
        "| μ | simulated stick zone (driver) | analytical stick arc (length) | analytical slip arc |",
        "|---|---|---|---|", *rows, ""]))


def _study_excitation(ctx: _Ctx, specs: list[_Spec]) -> None:
    from . import paper_figures as pf
    from .profiles import evaluate

    cfg = ctx.cfg
    s = specs[0]
    if not ctx.ok(s):
        r = ctx.results.get(s.job.name)
        ctx.sections.append(f"## Driver-pulley excitation (Figs. 12–14)\n\nThe run failed: {r.message if r else 'missing'}\n")
        return
    ds = _load(ctx.rdir(s))
    drive = s.job.drive
    ia, ib = _roles(drive)
    summ = json.loads((ctx.rdir(s) / "summary.json").read_text())
    isl, iti = _span_index(summ, drive)
    t = ds["time"].values
    om = ds["omega_rad_s"].values[:, ia]
    eq43 = np.array([evaluate(drive.pulleys[ia].drive.profile, float(x))[0] for x in t])
    T = ds["span_tension_N"].values
    p12 = pf.fig12_excitation_tensions(ctx.out / "fig12_excitation_tension.png", t, om, eq43, T[:, isl], T[:, iti],
                                       _label(s))
    w = cfg.excitation_window_s
    smp = contact_samples(ds, ia, w)
    snap = snapshot_samples(ds, ia, cfg.snapshot_s)
    p13 = pf.fig13_excitation_forces(ctx.out / "fig13_excitation_forces.png", smp, snap, w, stick_band=(-2000.0, 2000.0))
    p14 = pf.fig14_excitation_rel_velocity(ctx.out / "fig14_excitation_rel_velocity.png", smp, snap, w)
    series = {"time_s": t, "driver_omega_rad_s": om, "driver_omega_eq43_rad_s": eq43, "slack_N": T[:, isl],
              "tight_N": T[:, iti]}
    for k, v in smp.items():
        series[f"window_{k}"] = v
    for k, v in snap.items():
        if k != "time_s":
            series[f"snapshot_{k}"] = v
    _write_data(ctx.out / "fig12_14_excitation.nc", series, {"figure": "Figs. 12-14", "snapshot_s": snap["time_s"],
                                                             "window_s": list(w), "units": "s, rad/s, N, deg, N/m, m/s"})
    ctx.figures += [p12.name, p13.name, p14.name]
    prof = drive.pulleys[ia].drive.profile
    acc = prof.amplitude * 2.0 * math.pi * prof.frequency_hz
    st = smp["contact_set"] == 3
    fT = smp["f_T_N_m"][st]
    q = np.percentile(fT, [1, 99]) if fT.size else [np.nan, np.nan]
    fTi = smp["f_T_N_m"][st & (smp["angle_deg"] > 30.0)]
    qi = np.percentile(fTi, [5, 95]) if fTi.size else [np.nan, np.nan]
    # stick arc per sample: the largest angle of a sticking point
    arcs = []
    for tk in np.unique(smp["time_s"]):
        m = (smp["time_s"] == tk) & st
        if np.any(m):
            arcs.append(float(np.max(smp["angle_deg"][m])))
    arc_txt = f"{min(arcs):.0f}–{max(arcs):.0f}°" if arcs else "–"
    ctx.table.append({
        "quantity": "friction in the stick zone under excitation (Fig. 13b) [N/m]", "paper": "scattered in ±2000",
        "length": "0 (steady theory)", "classical": "0",
        "sim": (f"{cfg.base_elements}: sticking samples beyond 30° (past the entry peaks): 5–95 % {qi[0]:.0f} … "
                f"{qi[1]:.0f}; all sticking samples: 1–99 % {q[0]:.0f} … {q[1]:.0f}, min/max "
                f"{np.min(fT):.0f} / {np.max(fT):.0f} ({fT.size} samples)" if fT.size else "no sticking samples"),
        "why": "The stick-zone friction is whatever keeps the belt on the accelerating pulley surface: the harmonic "
               f"driver speed (±{prof.amplitude:g} rad/s at {prof.frequency_hz:g} Hz, ±{acc:.0f} rad/s²) drives tension "
               "waves through the spans and the wraps, and in a stick zone the friction carries their gradient. The "
               "steady theory has none; the scatter's size depends on the belt's inertia and stiffness and on the "
               "mesh, so an agreement in magnitude with the paper's ±2 kN/m is all one can ask."})
    ctx.table.append({
        "quantity": "stick and slip zones under excitation (Fig. 14): one of each, the stick arc changing in time",
        "paper": "one stick, one slip zone; their arcs change with time", "length": "–", "classical": "–",
        "sim": f"largest sticking angle on the driver per sample: {arc_txt}",
        "why": "Agrees qualitatively; the paper gives no numbers."})
    ctx.sections.append("\n".join([
        "## Driver-pulley excitation (Figs. 12–14)", "",
        f"Eq. (43) on the driver, {cfg.base_elements} elements, t_end = {cfg.excitation_t_end_s:g} s, window "
        f"{w[0]:g}–{w[1]:g} s, snapshot at the output time {snap['time_s']:.4g} s.", "",
        "![Fig. 12](fig12_excitation_tension.png)", "", "![Fig. 13](fig13_excitation_forces.png)", "",
        "![Fig. 14](fig14_excitation_rel_velocity.png)", "",
        f"Span tensions over the window: slack {np.min(T[(t >= w[0]), isl]):.0f}–{np.max(T[(t >= w[0]), isl]):.0f} N, "
        f"tight {np.min(T[(t >= w[0]), iti]):.0f}–{np.max(T[(t >= w[0]), iti]):.0f} N. Stick-zone friction beyond 30°: "
        f"5–95 % range {qi[0]:.0f} … {qi[1]:.0f} N/m (all sticking samples, 1–99 %: {q[0]:.0f} … {q[1]:.0f} N/m); "
        f"largest sticking angle {arc_txt}.", ""]))


def _one_percent(good: list[dict], ref: dict | None) -> str:
    """How many elements per driver wrap give the speed loss within 1 %: (a) of the creep kinematics
    evaluated with the run's own span tensions (the value a converged steady run must reach), and
    (b) of the finest mesh, each for this and every finer mesh."""

    def first(ok) -> dict | None:
        for i, r in enumerate(good):
            if all(ok(g) for g in good[i:]):
                return r
        return None

    kin = first(lambda g: g.get("speed_loss_creep_kinematics_rad_s") is not None and abs(
        g["speed_loss_rad_s"] - g["speed_loss_creep_kinematics_rad_s"]) <= 0.01 * abs(g["speed_loss_creep_kinematics_rad_s"]))
    fin = first(lambda g: abs(g["speed_loss_rad_s"] - ref["speed_loss_rad_s"]) <= 0.01 * abs(ref["speed_loss_rad_s"])) \
        if ref is not None and len(good) >= 2 else None
    out = ["**1 % on the speed loss.**"]
    if kin is not None:
        out.append(f"Against the creep kinematics with the run's own span tensions: from {kin['elements']} elements "
                   f"on, {kin['per_wrap']:.1f} elements per driver wrap.")
    else:
        out.append(f"Against the creep kinematics with the run's own span tensions: not reached up to "
                   f"{good[-1]['elements']} elements ({good[-1]['per_wrap']:.1f} per driver wrap; there "
                   f"{_rel(good[-1]['speed_loss_rad_s'], good[-1].get('speed_loss_creep_kinematics_rad_s'))}).")
    if fin is not None and fin is not ref:
        out.append(f"Against the finest mesh ({ref['elements']} elements): from {fin['elements']} elements on, "
                   f"{fin['per_wrap']:.1f} per driver wrap.")
    elif ref is not None and len(good) >= 2:
        out.append(f"No coarser mesh is within 1 % of the finest ({ref['elements']} elements).")
    return " ".join(out)


def _study_convergence(ctx: _Ctx, specs: list[_Spec]) -> None:
    from . import paper_figures as pf
    from .analytic import open_belt_geometry

    text = ["## Mesh convergence (beyond the paper)", "",
            "Span tensions, driver torque and speed loss against the element count, beside the creep kinematics "
            "evaluated with each run's own span tensions and `beltdrive analytic` (both closures). The reference "
            "for the relative differences is the finest mesh.", ""]
    for kind, title in (("paper", "paper's drive (R = 0.08125 m, wrap 180°)"),
                        ("small", "small driver (R₁ = 0.04 m, wrap 149°; R₂ = 0.12 m, centre distance 0.30 m)")):
        ss = [s for s in specs if s.kind == kind]
        if not ss:
            continue
        drive = ss[0].job.drive
        ia, ib = _roles(drive)
        p1, p2 = drive.pulleys[ia], drive.pulleys[ib]
        geo = open_belt_geometry(p1.radius_m, p2.radius_m,
                                 math.hypot(p2.center_m[0] - p1.center_m[0], p2.center_m[1] - p1.center_m[1]))
        wrap_frac = p1.radius_m * geo["wrap1_rad"] / geo["path_m"]
        ana = _analytic(drive)
        rows = []
        for s in sorted(ss, key=lambda x: x.elements):
            rep = _steady(ctx, s)
            res = ctx.results.get(s.job.name)
            row = {"elements": s.elements, "per_wrap": s.elements * wrap_frac, "step_s": s.job.drive.solver.step_s,
                   "stable_s": s.stable_s, "status": res.status if res else "missing",
                   "wall_s": (res.info or {}).get("wall_s") if res else None}
            if rep:
                row.update({k: rep.get(k) for k in ("tight_N", "slack_N", "driver_torque_mean_Nm", "speed_loss_rad_s",
                                                    "speed_loss_creep_kinematics_rad_s")})
                row["driver_torque_Nm"] = rep.get("driver_torque_mean_Nm")
            rows.append(row)
        good = [r for r in rows if r.get("speed_loss_rad_s") is not None]
        load = abs(p2.drive.profile.value) * p1.radius_m / p2.radius_m
        stem = f"convergence_{kind}"
        if good:
            p = pf.fig_convergence(ctx.out / f"{stem}.png", f"Mesh convergence, {title}", good,
                                   {c: (v.to_json_dict() if v else None) for c, v in ana.items()}, load)
            ctx.figures.append(p.name)
            _write_data(ctx.out / f"{stem}.nc",
                        {k: [np.nan if r.get(k) is None else r[k] for r in good]
                         for k in ("elements", "per_wrap", "step_s", "tight_N", "slack_N", "driver_torque_Nm",
                                   "speed_loss_rad_s", "speed_loss_creep_kinematics_rad_s")},
                        {"drive": kind, "analytic": {c: (v.to_json_dict() if v else None) for c, v in ana.items()}})
        ref = good[-1] if good else None
        text += [f"### {title}", "", f"![convergence]({stem}.png)", "",
                 "| elements | per driver wrap | step [s] (stable) | tight [N] | slack [N] | driver torque [N m] | "
                 "speed loss [rad/s] | Δ to finest | creep kinematics [rad/s] | Δ to kinematics | CPU [s] |",
                 "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            d = _rel(r.get("speed_loss_rad_s"), ref["speed_loss_rad_s"]) if ref else "–"
            dk = _rel(r.get("speed_loss_rad_s"), r.get("speed_loss_creep_kinematics_rad_s"))
            res = ctx.results.get(next(s.job.name for s in ss if s.elements == r["elements"]))
            text.append(f"| {r['elements']} | {r['per_wrap']:.1f} | {r['step_s']:.3g} ({_fmt(r['stable_s'], 3)}) | "
                        f"{_fmt(r.get('tight_N'), 5)} | {_fmt(r.get('slack_N'), 5)} | {_fmt(r.get('driver_torque_Nm'), 5)} | "
                        f"{_fmt(r.get('speed_loss_rad_s'))} | {d} | {_fmt(r.get('speed_loss_creep_kinematics_rad_s'))} | "
                        f"{dk} | {_fmt((res.info or {}).get('cpu_s') if res else None, 3)} |"
                        + ("" if r["status"] == "ok" else f" run {r['status']}"))
        for c, v in ana.items():
            if v:
                text.append(f"| analytical ({c}) | | | {_fmt(v.tight_N, 5)} | {_fmt(v.slack_N, 5)} | "
                            f"{_fmt(v.driver_torque_Nm, 5)} | {_fmt(v.speed_loss_rad_s)} | | | | |")
        text.append("")
        if good:
            text.append(_one_percent(good, ref))
            text.append("")
        ctx.notes.append(f"convergence {kind}: " + ", ".join(f"{r['elements']}:{_fmt(r.get('speed_loss_rad_s'))}"
                                                               for r in rows))
    ctx.sections.append("\n".join(text))


# --------------------------------------------------------------------------- driver
def _table_md(rows: list[dict], cfg: Config) -> str:
    out = ["## The paper's numbers beside beltdrive", "",
           "Relative differences in brackets are against the paper's value. Simulated values per mesh "
           "(`elements: value`).", "",
           "| quantity | paper | analytical, length closure | analytical, classical closure | simulated | explanation |",
           "|---|---|---|---|---|---|"]
    for r in rows:
        paper = r["paper"]

        def cell(v):
            if isinstance(v, (int, float)) and isinstance(paper, (int, float)):
                return f"{_fmt(v, 5)} ({_rel(v, paper)})"
            return "–" if v is None else str(v)

        out.append(f"| {r['quantity']} | {paper} | {cell(r['length'])} | {cell(r['classical'])} | {r['sim']} | "
                   f"{r['why']} |")
    out.append("")
    return "\n".join(out)


def reproduce(out: str | Path, cfg: Config = FULL, only: Sequence[str] | None = None, scheduler: str | None = None,
              workers: int | None = None, progress: bool = True, client=None) -> dict:
    """Run the studies and write the figures, their data and ``report.md`` into ``out``.

    Returns a dict with the paths written, the run results and the wall time.
    """
    t0 = time.perf_counter()
    c0 = time.process_time()
    studies = list(only) if only else list(STUDIES)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    root = out / "runs"
    specs = plan(cfg, studies)
    unique: dict[str, _Spec] = {}
    for ss in specs.values():
        for s in ss:
            unique.setdefault(s.job.name, s)
    t_plan = time.perf_counter() - t0
    results = run_jobs([s.job for s in unique.values()], root, scheduler=scheduler, workers=workers,
                       progress=progress, header="resolved drive file of beltdrive reproduce", client=client)
    t_runs = time.perf_counter() - t0 - t_plan
    ctx = _Ctx(cfg=cfg, out=out, root=root, results=results, cpu0=c0, specs=unique)
    for study in STUDIES:
        if study in specs:
            {"verification": _study_verification, "penalty": _study_penalty, "friction": _study_friction,
             "excitation": _study_excitation, "convergence": _study_convergence}[study](ctx, specs[study])
    wall = time.perf_counter() - t0
    _write_report(ctx, unique, studies, wall, t_plan, t_runs)
    return {"report": out / "report.md", "figures": ctx.figures, "results": results, "wall_s": wall}


def _write_report(ctx: _Ctx, unique: dict[str, _Spec], studies, wall, t_plan, t_runs) -> None:
    cfg = ctx.cfg
    engines = sorted({(r.info or {}).get("engine") or (r.summary or {}).get("performance", {}).get("engine", "?")
                      for r in ctx.results.values()})
    bad = [r for r in ctx.results.values() if not r.ok]
    skipped = sum(r.skipped for r in ctx.results.values())
    cpu = sum((r.info or {}).get("wall_s") or 0.0 for r in ctx.results.values())
    cpu_all = sum((r.info or {}).get("cpu_s") or 0.0 for r in ctx.results.values())
    misses = [((r.info or {}).get("numba_after_run") or {}).get("cache_misses", 0)
              - ((r.info or {}).get("numba_before_run") or {}).get("cache_misses", 0) for r in ctx.results.values()]
    head = [f"# beltdrive reproduce: Čepon & Boltežar (2009), Section 4 ({cfg.label})", "",
            f"Command: `beltdrive reproduce{' --quick' if cfg.label == 'quick' else ''}"
            f"{' --only ' + ','.join(studies) if len(studies) < len(STUDIES) else ''} --out {ctx.out}`. "
            f"Studies: {', '.join(studies)}.", "",
            f"- Wall time {wall:.0f} s ({t_plan:.0f} s for the stable steps, {t_runs:.0f} s for the runs, the rest for "
            f"figures and report); {len(ctx.results)} runs, {skipped} skipped as complete; the runs' own wall times, as they "
            f"were measured when they ran, sum to {cpu:.0f} s; {os.cpu_count()} cores. CPU time of all runs (skipped ones included, as they were "
            f"measured): {cpu_all:.0f} s, of this process {time.process_time() - ctx.cpu0:.0f} s: on otherwise idle "
            f"cores the wall time would be about their sum over the number of workers.",
            f"- Engine: {', '.join(engines)} (the Numba fast path with fixed-step RK4, the only integrator "
            "validated on these drives). Kernels compiled inside a run: "
            f"{sum(m > 0 for m in misses)} of {len(misses)} runs (a run in a fresh worker process loads them from "
            "Numba's cache on disk).",
            f"- Step per mesh: the largest divisor of the output interval ({cfg.output_interval_s:g} s) that is at "
            f"most {cfg.step_fraction:g} of the stable RK4 step measured on the drive's initial state; the contact "
            "model is that of a 4·10⁻⁶ s step for every mesh (`contact.model_step_s`).",
            "- Resolved drive files, results.nc and summary.json of every run: `runs/<run>/`.", ""]
    if bad:
        head += ["**Runs that did not complete:**", ""] + [f"- `{r.name}`: {r.status}: {r.message}" for r in bad] + [""]
    runs_tab = ["## Runs", "", "| run | elements | step [s] | stable step [s] | status | wall [s] | CPU [s] |",
                "|---|---|---|---|---|---|---|"]
    for name, s in unique.items():
        r = ctx.results.get(name)
        runs_tab.append(f"| `{name}` | {s.elements} | {s.job.drive.solver.step_s:.4g} | {_fmt(s.stable_s, 3)} | "
                        f"{r.status if r else 'missing'}{' (skipped)' if r and r.skipped else ''} | "
                        f"{_fmt((r.info or {}).get('wall_s') if r else None, 3)} | "
                        f"{_fmt((r.info or {}).get('cpu_s') if r else None, 3)} |")
    body = head + ([_table_md(ctx.table, cfg)] if ctx.table else []) + ctx.sections + ["\n".join(runs_tab), ""]
    (ctx.out / "report.md").write_text("\n".join(body) + "\n")


# --------------------------------------------------------------------------- CLI
def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "reproduce",
        help="run the paper's Section 4 (Figs. 6-14) and a mesh-convergence study; write DIR/report.md",
        description="Run the studies of the paper's Section 4 through the machinery of `beltdrive sweep` (a local "
        "Dask cluster by default) and write one PNG per figure (Figs. 6-14), the data behind each (NetCDF), "
        "convergence figures and DIR/report.md with the table of the paper's numbers beside beltdrive's. Runs "
        "that completed before (DIR/runs/) with the same drive are skipped. On 2 idle cores the full report "
        "takes about 40 minutes (about 4700 s of CPU over 2 workers, README), --quick 2-5 (both much longer on a "
        "loaded machine).",
    )
    p.add_argument("--quick", action="store_true",
                   help="coarser meshes and shorter runs (steady runs to 0.8 s, 20/32/40 elements, excitation to 1.2 s)")
    p.add_argument("--only", metavar="STUDY", default=None,
                   help=f"only these studies (comma-separated): {', '.join(STUDIES)}")
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None, help="address of an existing Dask scheduler")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--no-progress", action="store_true", help="do not show the progress bar")
    p.set_defaults(func=run_cli)
    return p


def run_cli(args: argparse.Namespace) -> int:
    only = None
    if args.only:
        only = [s.strip() for s in args.only.split(",") if s.strip()]
        bad = [s for s in only if s not in STUDIES]
        if bad or not only:
            print(f"error: --only: unknown study {', '.join(bad) or repr(args.only)} (one of {', '.join(STUDIES)})",
                  file=sys.stderr)
            return 2
    if args.workers is not None and args.workers < 1:
        print("error: --workers: must be at least 1", file=sys.stderr)
        return 2
    cfg = QUICK if args.quick else FULL
    try:
        res = reproduce(args.out, cfg, only=only, scheduler=args.scheduler, workers=args.workers,
                        progress=not args.no_progress)
    except DriveFileError as exc:  # pragma: no cover - the built-in drives are valid
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"reproduce: interrupted; the completed runs are kept in {args.out}/runs/, the same command resumes",
              file=sys.stderr)
        return 130
    bad = [r for r in res["results"].values() if not r.ok]
    n = len(res['figures'])
    print(f"reproduce: {n} figure{'' if n == 1 else 's'} and {res['report']} in {res['wall_s']:.0f} s"
          + (f"; {len(bad)} runs did not complete" if bad else ""), file=sys.stderr)
    return 1 if bad else 0
