"""The standard figures of a run (``beltdrive plot DIR``).

Over time, with the averaging window shaded:

* ``speeds.png``: angular velocity of every pulley [rad/s];
* ``torques.png``: the torque on every pulley from outside the belt [N m]: the applied torque of
  a torque-driven pulley, the joint torque that realises the speed of a speed-driven one;
* ``span_tensions.png``: the axial force at the middle of every free span [N];
* ``belt_energy.png``: the belt's kinetic and strain energy [J].

Over the wrap of each pulley, from the samples in the averaging window (``wrap_<pulley>.png``):
normal and friction force per unit length [N/m] and the belt's velocity relative to the pulley
surface [m/s] against the wrap angle [deg] (every sample as a dot, the mean of each angular bin
as a line, the friction limits ``+-mu f_N`` dashed), with the stick and slip zones of
:func:`beltdrive.report.zones_along_wrap` (the zones ``beltdrive report`` prints) shaded.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .export import safe_name
from .rundata import Run, unit_label

__all__ = ["plot_run", "FIGURES"]

#: the figures over time: file stem, variable, title, y label
FIGURES = (
    ("speeds", "omega_rad_s", "Pulley angular velocity (positive counterclockwise)", "angular velocity"),
    ("torques", "drive_torque_Nm", "Torque on the pulleys from outside the belt (positive counterclockwise)",
     "torque"),
    ("span_tensions", "span_tension_N", "Span tensions (axial force at mid-span)", "span tension"),
    ("belt_energy", ("kinetic_energy_J", "strain_energy_J"), "Belt energies", "energy"),
)

STICK_COLOUR = "tab:green"
SLIP_COLOUR = "tab:red"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _pulley_label(run: Run, k: int, var: str) -> str:
    kind = run.drive.pulleys[k].drive.kind
    if var == "drive_torque_Nm":
        what = {"speed": "speed-driven: joint torque", "torque": "torque-driven: applied torque",
                "free": "free: no torque"}[kind]
    else:
        what = {"speed": "speed-driven", "torque": "torque-driven", "free": "free"}[kind]
    return f"{run.pulley_names[k]} ({what})"


def _time_figure(run: Run, var: str, title: str, ylabel: str):
    plt = _pyplot()
    ds = run.ds
    t = ds["time"].values
    w0, w1 = run.window
    if isinstance(var, tuple):  # several variables over time only
        data = np.stack([ds[v].values for v in var], axis=1)
        labels = [ds[v].attrs.get("long_name", v) for v in var]
        var = var[0]
    else:
        data = ds[var].values
        labels = None
    units = unit_label(ds[var].attrs.get("units", ""))
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    if labels is not None:
        pass
    elif var == "span_tension_N":
        labels = [lab.replace(" -> ", " \u2192 ") for lab in run.span_labels()]
    else:
        labels = [_pulley_label(run, k, var) for k in range(len(run.pulley_names))]
    inside = (t >= w0 - 1e-12) & (t <= w1 + 1e-12)
    for j, lab in enumerate(labels):
        if np.any(inside):
            lab = f"{lab}; window mean {np.mean(data[inside, j]):.4g} {units}"
        ax.plot(t, data[:, j], label=lab, lw=1.4)
    ax.axvspan(w0, w1, color="0.9", zorder=0, label=f"averaging window {w0:g}-{w1:g} s")
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{ylabel} [{units}]")
    ax.set_title(f"{run.drive.name}: {title}", fontsize=10)
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(loc="best", fontsize=8)
    return fig


def _wrap_figure(run: Run, k: int):
    """Contact quantities over the wrap of pulley ``k`` in the averaging window."""
    from matplotlib.patches import Patch

    from .report import angle_range, in_running_direction, runs_against_route, zones_along_wrap

    plt = _pyplot()
    # a belt run against its route: wrap angles from where it arrives, friction in its running direction
    ds = in_running_direction(run.ds, run.drive, runs_against_route(run.drive, run.summary))
    w0, w1 = run.window
    name = run.pulley_names[k]
    z = zones_along_wrap(ds, k, (w0, w1))
    sel = ds.sel(time=slice(w0, w1))
    on = sel["contact_pulley"].values == k
    ang = np.degrees(sel["contact_wrap_angle_rad"].values[on])
    edges = np.asarray(z["edges_deg"])
    mid = 0.5 * (edges[1:] + edges[:-1]) if edges.size else edges
    if edges.size:  # bins without samples (coarse meshes, short windows) are gaps, not zeros
        nb = edges.size - 1
        count = np.bincount(np.clip(np.digitize(ang, edges) - 1, 0, nb - 1), minlength=nb)
        empty = count == 0
    mu = run.drive.pulleys[k].mu_sliding
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True, constrained_layout=True)
    rows = (
        ("f_N_N_m", "f_N_mean_N_m", "normal force per unit length"),
        ("f_T_N_m", "f_T_mean_N_m", "friction force per unit length"),
        ("gT_dot_m_s", "gT_dot_mean_m_s", "relative tangential velocity"),
    )
    for ax, (var, mean_key, label) in zip(axes, rows):
        ax.plot(ang, sel[var].values[on], ".", ms=2.5, color="0.55", alpha=0.5, label="samples in window")
        if mid.size:
            ax.plot(mid, np.where(empty, np.nan, z[mean_key]), "-", color="k", lw=1.6, label="bin mean")
        if var == "f_T_N_m" and mid.size:
            fN = np.where(empty, np.nan, z["f_N_mean_N_m"])
            ax.plot(mid, mu * fN, "--", color="tab:blue", lw=1.0, label=f"+-mu f_N (mu = {mu:g})")
            ax.plot(mid, -mu * fN, "--", color="tab:blue", lw=1.0)
        ax.axhline(0.0, color="0.3", lw=0.6)
        ax.set_ylabel(f"{label}\n[{unit_label(ds[var].attrs.get('units', ''))}]")
        ax.grid(True, lw=0.4, alpha=0.6)
        for lab, a, b in z["zones"]:
            ax.axvspan(a, b, color=STICK_COLOUR if lab == "stick" else SLIP_COLOUR, alpha=0.13, lw=0, zorder=0)
    handles, labels = axes[1].get_legend_handles_labels()
    handles += [Patch(color=STICK_COLOUR, alpha=0.3, label="stick zone"),
                Patch(color=SLIP_COLOUR, alpha=0.3, label="slip zone")]
    axes[0].legend(handles=handles, loc="best", fontsize=8, ncol=2)
    axes[-1].set_xlabel("wrap angle from the belt's arrival point, in the running direction [deg]")
    zones = ", ".join(f"{lab} {angle_range(a, b)}" for lab, a, b in z["zones"]) or "no contact in the window"
    axes[0].set_title(f"{run.drive.name}: contact on pulley '{name}', window {w0:g}-{w1:g} s\n{zones}",
                      fontsize=10)
    return fig


def plot_run(run: Run, out_dir: str | Path, fmt: str = "png", dpi: int = 120) -> list[Path]:
    """Write the standard figures of ``run`` into ``out_dir``; returns their paths.

    Figures whose data the run does not hold (no pulleys, no contact) are left out.
    """
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for stem, var, title, ylabel in FIGURES:
        names = var if isinstance(var, tuple) else (var,)
        if any(v not in run.ds.variables for v in names) or (len(names) == 1 and run.ds[var].shape[-1] == 0):
            continue
        fig = _time_figure(run, var, title, ylabel)
        p = out / f"{stem}.{fmt}"
        fig.savefig(p, dpi=dpi)
        plt.close(fig)
        written.append(p)
    if run.has_contact:
        for k, name in enumerate(run.pulley_names):
            fig = _wrap_figure(run, k)
            p = out / f"wrap_{safe_name(name)}.{fmt}"
            fig.savefig(p, dpi=dpi)
            plt.close(fig)
            written.append(p)
    return written
