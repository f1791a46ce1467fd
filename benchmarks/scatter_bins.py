"""How much the stick-zone friction scatter ratio of issue 13 depends on the angular bins (issue 13).

The issue's ratio ends the stick zone "where fewer than 90 % of the samples stick"; the report
finds that place on a grid of 36 bins along the observed wrap (about 5 deg on the paper's
drive). For finished runs (``beltdrive run`` directories), per pulley: the ratio and the core
ratio (the zone without its last contact-point spacing) of
:func:`beltdrive.report.stick_friction_scatter` on the report's grid, on 5 deg grids shifted by
0, 1, 2, 3 and 4 deg, and on a 1 deg grid (the nearest reading of the issue's words); the spread
(max - min) of each over the six 5 deg / report grids.

``--plot PNG`` draws, per run and pulley, the mean |f_T| / f_N of the sticking samples and the
sticking fraction in 1 deg bins over 80-115 deg of wrap, with the zone's end on each grid.

    PYTHONPATH=src python benchmarks/scatter_bins.py RUN_DIR [RUN_DIR ...] [--json FILE] [--plot PNG]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from beltdrive.engine.constants import SET_STICKING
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


def end_profile(run: Path, window, lo_deg: float = 80.0, hi_deg: float = 115.0) -> dict:
    """Per pulley, 1 deg bins over [lo_deg, hi_deg) of wrap: the sticking fraction of the samples
    and the mean |f_T| / f_N of the sticking ones (NaN where none sticks)."""
    with xr.open_dataset(run / "results.nc") as ds:
        sel = ds.sel(time=slice(*window)).load()
    ang = np.degrees(sel["contact_wrap_angle_rad"].values)
    stick = sel["contact_set"].values == SET_STICKING
    util = np.abs(sel["f_T_N_m"].values) / np.maximum(sel["f_N_N_m"].values, 1e-300)
    edges = np.arange(lo_deg, hi_deg + 0.5)
    out = {}
    for k in range(sel.sizes["pulley"]):
        on = sel["contact_pulley"].values == k
        frac, mean = [], []
        for a, b in zip(edges[:-1], edges[1:]):
            m = on & (ang >= a) & (ang < b)
            st = m & stick
            frac.append(st.sum() / m.sum() if m.any() else np.nan)
            mean.append(util[st].mean() if st.any() else np.nan)
        out[k] = (edges[:-1] + 0.5, np.array(frac), np.array(mean))
    return out


def plot_ends(rows: list[dict], path: Path) -> None:
    """The figure of ``--plot`` (module docstring)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(rows), 2, figsize=(12, 3.2 * len(rows)), squeeze=False, sharex=True)
    for i, x in enumerate(rows):
        prof = end_profile(Path(x["run"]), tuple(x["window_s"]))
        for k, (name, g) in enumerate(x["pulleys"].items()):
            ax = axes[i][k]
            a, frac, mean = prof[k]
            ax.plot(a, mean, "o-", ms=3, label="mean |f_T| / f_N of the sticking samples")
            ax.plot(a, frac, "s:", ms=3, color="0.4", label="sticking fraction")
            for key, style in (("report", "k-"), ("1deg", "r--")):
                if g[key]["zone_end_deg"] is not None:
                    ax.axvline(g[key]["zone_end_deg"], color=style[0], ls=style[1:], lw=1.2,
                               label="zone end: " + {"report": "report's 36 bins", "1deg": "1 deg bins"}[key])
            for o in OFFSETS_DEG:
                e = g[f"5deg+{o:g}"]["zone_end_deg"]
                if e is not None:
                    ax.axvline(e, color="tab:green", ls=":", lw=0.8)
            ax.set_title(f"{Path(x['run']).name}, {name}: ratio {fmt3(g['report']['ratio'])} (5 deg grids "
                         f"{fmt3(min(v['ratio'] for kk, v in g.items() if kk.startswith('5deg')))}-"
                         f"{fmt3(max(v['ratio'] for kk, v in g.items() if kk.startswith('5deg')))}), core "
                         f"{fmt3(g['report']['core_ratio'])}", fontsize=8)
            ax.set_ylim(0, 1.05)
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("wrap angle [deg] (green dotted: zone end on the 5 deg grids)")
    axes[0][0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None) -> int:
    args = run_dir_arguments(__doc__, argv, extra=[("--plot", "draw the zone ends over the wrap into this file")])
    rows = [analyse(r) for r in args.runs]
    if args.plot:
        plot_ends(rows, args.plot)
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
