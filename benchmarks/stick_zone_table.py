"""One line per finished run of the numbers issue 13 judges (measurement script, not a test).

For each ``beltdrive run`` directory: the stick-zone friction scatter ratio and its core ratio
(driver / driven, :func:`beltdrive.report.stick_friction_scatter`), the driver torque, the
tension difference, the speed loss against creep kinematics (in percent), the stick/slip
boundary of each pulley, the largest penetration and the mid-span tension's standard
deviation of each span, from :func:`beltdrive.report.steady_report`; in the JSON rows also the
settings the studies change (integrator, elements, step, transverse damping, edge points, radii).

    PYTHONPATH=src python benchmarks/stick_zone_table.py RUN_DIR [RUN_DIR ...] [--json FILE]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from beltdrive.report import steady_report

sys.path.insert(0, str(Path(__file__).resolve().parent))
from span_transverse import run_dir_arguments  # noqa: E402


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
            "transverse_damping_N_s_m2": d["belt"].get("transverse_damping_N_s_m2", 0.0),
            "wrap_edge_points": d["contact"].get("wrap_edge_points"),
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
            "driver_torque_Nm": r["driver_torque_mean_Nm"],
            "tension_difference_N": r["tension_difference_N"],
            "speed_loss_rad_s": r["speed_loss_rad_s"],
            "speed_loss_creep_kinematics_rad_s": r["speed_loss_creep_kinematics_rad_s"],
            "slip_starts_deg": [slip_start_deg(r["zones"][n]) for n in names],
            "max_penetration_m": r["max_penetration_m"],
            "span_tension_std_N": [s["std_N"] for s in r.get("span_vibration", [])]}


def main(argv=None) -> int:
    args = run_dir_arguments(__doc__, argv)
    rows = [row(r) for r in args.runs]
    for x in rows:
        dev = 100.0 * (x["speed_loss_rad_s"] / x["speed_loss_creep_kinematics_rad_s"] - 1.0)
        spans = " / ".join(f"{s:.2f}" for s in x["span_tension_std_N"])
        print(f"{x['run']}: ratio {x['ratio'][0]:.3f} / {x['ratio'][1]:.3f}, core {x['core_ratio'][0]:.3f} / "
              f"{x['core_ratio'][1]:.3f}; torque {x['driver_torque_Nm']:.3f} N m, Tt-Ts {x['tension_difference_N']:.2f} N, "
              f"speed loss {x['speed_loss_rad_s']:.3f} rad/s ({dev:+.1f} % from creep kinematics), slip from "
              f"{x['slip_starts_deg'][0]:.0f} / {x['slip_starts_deg'][1]:.0f} deg, penetration "
              f"{x['max_penetration_m'] * 1e6:.1f} um, span tension std {spans} N")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
