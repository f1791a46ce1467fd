"""How much the stick-zone friction scatter ratio of issue 13 depends on the angular bins (issue 13).

The issue's ratio ends the stick zone "where fewer than 90 % of the samples stick"; the report
finds that place on a grid of 36 bins along the observed wrap (about 5 deg on the paper's
drive). For finished runs (``beltdrive run`` directories), per pulley: the ratio and the core
ratio (the zone without its last contact-point spacing) of
:func:`beltdrive.report.stick_friction_scatter` on the report's grid, on 5 deg grids shifted by
0, 1, 2, 3 and 4 deg, and on a 1 deg grid (the nearest reading of the issue's words); the spread
(max - min) of each over the six 5 deg / report grids.

    PYTHONPATH=src python benchmarks/scatter_bins.py RUN_DIR [RUN_DIR ...] [--json FILE]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import xarray as xr

from beltdrive.report import stick_friction_scatter

sys.path.insert(0, str(Path(__file__).resolve().parent))
from span_transverse import fmt3, run_dir_arguments, write_rows  # noqa: E402

OFFSETS_DEG = (0.0, 1.0, 2.0, 3.0, 4.0)


def grids(ds, k: int, window) -> dict:
    """The ratio, core ratio and zone end of pulley ``k`` on each grid."""
    def one(**kw):
        sc = stick_friction_scatter(ds, k, window, **kw)
        return {"ratio": sc["ratio"], "core_ratio": sc["core_ratio"],
                "zone_end_deg": None if sc["zone_deg"] is None else sc["zone_deg"][1]}

    out = {"report": one()}
    for o in OFFSETS_DEG:
        out[f"5deg+{o:g}"] = one(bin_deg=5.0, bin_offset_deg=o)
    out["1deg"] = one(bin_deg=1.0)
    coarse = [v for key, v in out.items() if key != "1deg"]
    for q in ("ratio", "core_ratio"):
        vals = [v[q] for v in coarse if v[q] is not None]
        out[f"{q}_spread"] = (max(vals) - min(vals)) if vals else None
    return out


def analyse(run: Path) -> dict:
    summary = json.loads((run / "summary.json").read_text())
    window = tuple(summary["window_s"])
    with xr.open_dataset(run / "results.nc") as ds:
        ds = ds.load()
    names = list(summary["pulleys"])
    return {"run": str(run), "window_s": list(window),
            "pulleys": {n: grids(ds, k, window) for k, n in enumerate(names)}}


def main(argv=None) -> int:
    args = run_dir_arguments(__doc__, argv)
    rows = [analyse(r) for r in args.runs]
    for x in rows:
        print(x["run"])
        for name, g in x["pulleys"].items():
            five = " ".join(fmt3(g[f"5deg+{o:g}"]["ratio"]) for o in OFFSETS_DEG)
            core5 = " ".join(fmt3(g[f"5deg+{o:g}"]["core_ratio"]) for o in OFFSETS_DEG)
            print(f"  {name:<10} ratio: report {fmt3(g['report']['ratio'])}, 5 deg +0..4 {five}, 1 deg "
                  f"{fmt3(g['1deg']['ratio'])} (spread {fmt3(g['ratio_spread'])})")
            print(f"  {'':<10} core:  report {fmt3(g['report']['core_ratio'])}, 5 deg +0..4 {core5}, 1 deg "
                  f"{fmt3(g['1deg']['core_ratio'])} (spread {fmt3(g['core_ratio_spread'])})")
    return write_rows(args.json, rows)


if __name__ == "__main__":
    sys.exit(main())
