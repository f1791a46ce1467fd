"""One line per finished run of the numbers issue 13 judges (measurement script, not a test).

For each ``beltdrive run`` directory: the stick-zone friction scatter ratio and its core ratio
(driver / driven, :func:`beltdrive.report.stick_friction_scatter`), the driver torque, the
tension difference, the speed loss against creep kinematics (in percent), the stick/slip
boundary of each pulley, the largest penetration (of the run, and the deepest and the median
closed point of each pulley in the window) and the mid-span tension's standard
deviation of each span, what the sampled contact forces are (interval means, Moreau-Jean's
last step, RK4's forces at the sample) and the ideal point contact's ratio on the run's mesh with
samples of that kind, from :func:`beltdrive.report.steady_report`; in the JSON rows also the
settings the studies change (integrator, elements, step, transverse damping, contact points, edge
points, radii); runs that did not finish are skipped with a line that says so.

    PYTHONPATH=src python benchmarks/stick_zone_table.py RUN_DIR [RUN_DIR ...] [--json FILE] [--plot PNG]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from beltdrive.report import steady_report

sys.path.insert(0, str(Path(__file__).resolve().parent))
from span_transverse import fmt3, run_dir_arguments, write_rows  # noqa: E402


def slip_start_deg(zones: list) -> float:
    """The wrap angle [deg] where the last slip zone of a pulley's zone list starts."""
    slips = [z for z in zones if str(z[0]) == "slip"]
    return float(slips[-1][1]) if slips else float("nan")


def settings(run: Path) -> dict:
    """The run's settings that the issue-13 studies change (from the drive in its ``results.nc``)."""
    import xarray as xr

    with xr.open_dataset(run / "results.nc") as ds:
        d = json.loads(ds.attrs["drive_json"])
    return {"integrator": d["solver"].get("integrator", "rk4"), "elements": d["belt"]["elements"],
            "step_s": d["solver"]["step_s"], "theta": d["solver"].get("theta"),
            "gap_projection_m": d["solver"].get("gap_projection_m"),
            "transverse_damping_N_s_m2": d["belt"].get("transverse_damping_N_s_m2", 0.0),
            "points": d["contact"].get("points"),
            "wrap_edge_points": d["contact"].get("wrap_edge_points"),
            "model_step_s": d["contact"].get("model_step_s"),
            "tangential_velocity_tol_m_s": d["contact"].get("tangential_velocity_tol_m_s"),
            "radii_m": [p["radius_m"] for p in d["pulleys"]],
            "driver_profile": d["pulleys"][0]["drive"]["profile"]["type"],
            "youngs_modulus_Pa": d["belt"]["youngs_modulus_Pa"]}


def row(run: Path) -> dict:
    r = steady_report(run)
    sc = r["stick_friction_scatter"]
    names = (r["driver"], r["driven"])
    return {"run": str(run), "settings": settings(run),
            "ratio": [sc[n]["ratio"] for n in names],
            "core_ratio": [sc[n].get("core_ratio") for n in names],
            "ideal_ratio": [sc[n].get("ideal_ratio") for n in names],
            "driver_torque_Nm": r["driver_torque_mean_Nm"],
            "tension_difference_N": r["tension_difference_N"],
            "speed_loss_rad_s": r["speed_loss_rad_s"],
            "speed_loss_creep_kinematics_rad_s": r["speed_loss_creep_kinematics_rad_s"],
            "slip_starts_deg": [slip_start_deg(r["zones"][n]) for n in names],
            "max_penetration_m": r["max_penetration_m"],
            # the steady state's (the run's counter above includes the laid belt at t = 0)
            "window_max_penetration_m": [r["window_penetration"][n]["max_m"] for n in names],
            "window_median_penetration_m": [r["window_penetration"][n]["median_m"] for n in names],
            "span_tension_std_N": [s["std_N"] for s in r.get("span_vibration", [])],
            "contact_force_samples": r.get("contact_force_samples")}


def plot_ratios(rows: list[dict], path: Path) -> None:
    """The issue's ratio of each pulley against the element count, one line per group of runs of
    the paper's drive (equal radii, Eq. (41) driver) that share integrator, step, transverse
    damping and edge points; the target 0.05 dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups: dict = {}
    for x in rows:
        st = x["settings"]
        if (len(set(st["radii_m"])) != 1 or st["driver_profile"] != "ramp" or st["youngs_modulus_Pa"] != 1e8
                or st["transverse_damping_N_s_m2"] not in (0.0, 24.0)):
            continue
        edge = "edge points" if st["wrap_edge_points"] else "no edge points"
        # RK4 takes the step each mesh needs (one group per contact setting); Moreau-Jean one per step
        h = st["step_s"] if st["integrator"] == "moreau_jean" else None
        if st["integrator"] == "rk4" and st["step_s"] < 1.2e-6 and st["elements"] == 40:
            continue  # the five-times-smaller model step, a single point
        key = (st["integrator"], h, st["transverse_damping_N_s_m2"], edge)
        groups.setdefault(key, {})[st["elements"]] = x["ratio"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 6), sharey=True)
    colors = plt.get_cmap("tab20").colors
    for i, (key, pts) in enumerate(sorted(groups.items(), key=lambda kv: str(kv[0]))):
        if len(pts) < 2:
            continue
        n = sorted(pts)
        integ, h, c, edge = key
        label = (f"Moreau-Jean {h:g} s" if integ == "moreau_jean" else "RK4") + f", c = {c:g}, {edge}"
        style = "-" if c > 0 else ":"
        for k, ax in enumerate(axes):
            ax.plot(n, [pts[e][k] for e in n], style, marker="o", ms=3, color=colors[i % 20], label=label)
    for k, ax in enumerate(axes):
        ax.axhline(0.05, color="k", ls="--", lw=0.8)
        ax.set_xlabel("elements")
        ax.set_title(["driver", "driven"][k])
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("stick-zone friction scatter ratio (issue 13)")
    fig.legend(*axes[0].get_legend_handles_labels(), fontsize=7, loc="lower center", ncol=3)
    fig.suptitle("paper's drive: scatter ratio against the mesh; solid: transverse damping 24 N s/m^2, "
                 "dotted: none; dashed: the target", fontsize=9)
    fig.tight_layout(rect=(0, 0.16, 1, 0.96))
    fig.savefig(path, dpi=130)


def forces_text(x: dict) -> str:
    """What the run's sampled contact forces are (:func:`beltdrive.report.contact_force_samples`):
    "1 ms means of 20 steps", "last step" or "at the sample"."""
    cfs = x.get("contact_force_samples") or {}
    if cfs.get("kind") == "interval_mean":
        return f"{1e3 * cfs['interval_s']:.3g} ms means of {cfs['steps']} steps"
    return {"last_step": "last step", "at_sample": "at the sample"}.get(cfs.get("kind"), "-")


def um(pair: list) -> str:
    """Two depths [m] of the driver and the driven pulley in um, "driver / driven"."""
    return " / ".join("-" if v is None else f"{1e6 * v:.1f}" for v in pair)


def finished(run: Path) -> bool:
    """Whether the run's ``summary.json`` says it reached its end; prints why not otherwise."""
    status = json.loads((run / "summary.json").read_text()).get("status")
    if status != "ok":
        print(f"{run}: skipped, the run's status is {status!r} (see its summary.json)")
    return status == "ok"


def main(argv=None) -> int:
    args = run_dir_arguments(__doc__, argv, extra=[("--plot", "plot the ratios against the element count into this file")])
    rows = [row(r) for r in args.runs if finished(r)]
    if args.plot:
        plot_ratios(rows, args.plot)
    for x in rows:
        dev = 100.0 * (x["speed_loss_rad_s"] / x["speed_loss_creep_kinematics_rad_s"] - 1.0)
        spans = " / ".join(f"{s:.2f}" for s in x["span_tension_std_N"])
        print(f"{x['run']}: ratio {fmt3(x['ratio'][0])} / {fmt3(x['ratio'][1])}, core {fmt3(x['core_ratio'][0])} / "
              f"{fmt3(x['core_ratio'][1])}; torque {x['driver_torque_Nm']:.3f} N m, Tt-Ts {x['tension_difference_N']:.2f} N, "
              f"speed loss {x['speed_loss_rad_s']:.3f} rad/s ({dev:+.1f} % from creep kinematics), slip from "
              f"{x['slip_starts_deg'][0]:.0f} / {x['slip_starts_deg'][1]:.0f} deg, penetration "
              f"{x['max_penetration_m'] * 1e6:.1f} um (window: deepest {um(x['window_max_penetration_m'])}, median "
              f"{um(x['window_median_penetration_m'])} um), span tension std {spans} N; forces {forces_text(x)}; ideal "
              f"contact {fmt3(x['ideal_ratio'][0])} / {fmt3(x['ideal_ratio'][1])}")
    return write_rows(args.json, rows)


if __name__ == "__main__":
    sys.exit(main())
