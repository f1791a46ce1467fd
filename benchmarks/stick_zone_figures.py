"""Issue 13: figures of f_N, f_T and the relative velocity over the wrap, driver and driven, of a
finished run beside the analytical curves (measurement script, not a test).

Usage: python benchmarks/stick_zone_figures.py OUT_DIR FIG_DIR LABEL [--window T0 T1]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def main() -> None:
    import xarray as xr

    from beltdrive.analytic import compare_with_simulation, plot_comparison
    from beltdrive.model import parse_drive

    ap = argparse.ArgumentParser()
    ap.add_argument("out_dir")
    ap.add_argument("fig_dir")
    ap.add_argument("label")
    ap.add_argument("--window", nargs=2, type=float)
    a = ap.parse_args()
    out = Path(a.out_dir)
    with xr.open_dataset(out / "results.nc") as ds:
        ds = ds.load()
    drive = parse_drive(json.loads(ds.attrs["drive_json"]))
    window = tuple(a.window) if a.window else tuple(json.loads((out / "summary.json").read_text())["window_s"])
    Path(a.fig_dir).mkdir(parents=True, exist_ok=True)
    for p in drive.pulleys:
        cmp = compare_with_simulation(ds, drive, p.name, window)
        path = plot_comparison(cmp, Path(a.fig_dir) / f"{a.label}_{p.name}.png")
        print(path)


if __name__ == "__main__":
    main()
