"""CSV files of a run for spreadsheet users (``beltdrive export DIR --csv``).

Comma-separated, one header line whose column names carry the unit in brackets, one row per
sample, numbers with 10 significant digits:

* ``timeseries.csv``: ``time [s]``, then for every pulley ``<pulley> angle [rad]``,
  ``<pulley> angular velocity [rad/s]``, ``<pulley> drive torque [N m]`` (applied, or joint
  torque of a speed drive), ``<pulley> belt torque [N m]``, with contact ``<pulley> hub load
  [N]`` and its components ``hub load x [N]``, ``hub load y [N]``; for every tensioner
  ``<pulley> arm angle [rad]``, ``arm angular velocity [rad/s]``, ``arm torque [N m]``; for every span
  ``span <from> -> <to> tension [N]``; ``belt kinetic energy [J]``, ``belt strain energy [J]``;
* ``axial_force.csv``: ``time [s]``, then the axial force at every recorded belt point,
  ``X=<material coordinate> m [N]``;
* ``wrap_<pulley>.csv`` (drives with contact): the averaging-window distributions along the
  wrap, one row per angular bin: ``wrap angle from [deg]``, ``wrap angle to [deg]``,
  ``normal force [N/m]``, ``friction force [N/m]``, ``relative velocity [m/s]`` (bin means),
  ``stick fraction [-]``, ``zone`` (stick or slip, as ``beltdrive report`` prints them).

The contact-point arrays (several hundred columns) stay in ``results.nc``.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from .rundata import Run, unit_label

__all__ = ["export_csv", "safe_name"]

_PULLEY_COLUMNS = (
    ("theta_rad", "angle"),
    ("omega_rad_s", "angular velocity"),
    ("drive_torque_Nm", "drive torque"),
    ("belt_torque_Nm", "belt torque"),
    ("hub_load_N", "hub load"),
    ("hub_load_x_N", "hub load x"),
    ("hub_load_y_N", "hub load y"),
)

#: per tensioner arm: results.nc variable and column name
_ARM_COLUMNS = (
    ("arm_angle_rad", "arm angle"),
    ("arm_rate_rad_s", "arm angular velocity"),
    ("arm_torque_Nm", "arm torque"),
)


def safe_name(name: str) -> str:
    """A pulley name as part of a file name."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "pulley"


def _fmt(x: float) -> str:
    return "" if not np.isfinite(x) else f"{x:.10g}"


def _write(path: Path, header: list[str], columns: list[np.ndarray]) -> Path:
    rows = np.column_stack(columns) if columns else np.zeros((0, 0))
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow([_fmt(v) for v in row])
    return path


def export_csv(run: Run, out_dir: str | Path) -> list[Path]:
    """Write the CSV files of ``run`` into ``out_dir``; returns their paths."""
    ds = run.ds
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = ds["time"].values
    header, cols = ["time [s]"], [t]
    for k, name in enumerate(run.pulley_names):
        for var, label in _PULLEY_COLUMNS:
            if var in ds.variables:
                header.append(f"{name} {label} [{unit_label(ds[var].attrs['units'])}]")
                cols.append(ds[var].values[:, k])
    if "tensioner" in ds.coords:
        for a, arm in enumerate(str(x) for x in ds["tensioner"].values):
            for var, label in _ARM_COLUMNS:
                if var in ds.variables:
                    header.append(f"{arm} {label} [{unit_label(ds[var].attrs['units'])}]")
                    cols.append(ds[var].values[:, a])
    if "span_tension_N" in ds.variables:
        for j, lab in enumerate(run.span_labels()):
            header.append(f"span {lab} tension [N]" if not lab.startswith("span ") else f"{lab} tension [N]")
            cols.append(ds["span_tension_N"].values[:, j])
    for var, label in (("kinetic_energy_J", "belt kinetic energy"), ("strain_energy_J", "belt strain energy")):
        if var in ds.variables:
            header.append(f"{label} [{unit_label(ds[var].attrs['units'])}]")
            cols.append(ds[var].values)
    written = [_write(out / "timeseries.csv", header, cols)]
    if "axial_force_N" in ds.variables:
        x = ds["bp_x_m"].values
        header = ["time [s]"] + [f"X={xi:.6g} m [N]" for xi in x]
        written.append(_write(out / "axial_force.csv", header, [t] + list(ds["axial_force_N"].values.T)))
    if run.has_contact:
        from .report import in_running_direction, runs_against_route, zones_along_wrap

        # a belt run against its route: wrap angles from where it arrives, as report and plot
        wrap_ds = in_running_direction(ds, run.drive, runs_against_route(run.drive, run.summary))
        for k, name in enumerate(run.pulley_names):
            z = zones_along_wrap(wrap_ds, k, run.window)
            edges = np.asarray(z["edges_deg"])
            path = out / f"wrap_{safe_name(name)}.csv"
            with path.open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["wrap angle from [deg]", "wrap angle to [deg]", "normal force [N/m]",
                            "friction force [N/m]", "relative velocity [m/s]", "stick fraction [-]", "zone"])
                zones = z["zones"]
                for i in range(max(edges.size - 1, 0)):
                    c = 0.5 * (edges[i] + edges[i + 1])
                    zone = next((lab for lab, a, b in zones if a - 1e-9 <= c <= b + 1e-9), "")
                    w.writerow([_fmt(edges[i]), _fmt(edges[i + 1]), _fmt(z["f_N_mean_N_m"][i]),
                                _fmt(z["f_T_mean_N_m"][i]), _fmt(z["gT_dot_mean_m_s"][i]),
                                _fmt(z["stick_fraction"][i]), zone])
            written.append(path)
    return written
