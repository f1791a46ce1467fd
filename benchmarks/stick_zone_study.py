"""Issue 13: where a stick-zone point's friction value is set (measurement script, not a test).

For a finished run (``beltdrive run DRIVE --out DIR``), per pulley:

* the issue's scatter ratio (:func:`beltdrive.report.stick_friction_scatter`);
* the passages of the material points through the wrap (runs of consecutive samples on the
  pulley), and for each passage the mean friction of its sticking samples inside the stick zone
  (its "held" value);
* the decomposition of the stick-zone friction variance into the spread between passages (of
  their held values) and the spread along one passage;
* for wrap-angle bins of the entry, the standard deviation of (friction at that angle - held
  value) over the passages: where it falls to the along-passage spread, the value is set;
* correlations of the held value with the point's gap in the zone, its gap at entry, the
  number of impact <-> continuous switches during the entry, its material position in the
  element and its smallest normal force during the entry.

Usage::

    python benchmarks/stick_zone_study.py OUT_DIR [--window T0 T1] [--entry-deg 30]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

SET_IMPACT, SET_SLIDING, SET_STICKING = 1, 2, 3


def passages(on: np.ndarray) -> list[tuple[int, int, int]]:
    """(point, first sample, end sample) of every run of consecutive True samples of ``on``
    (time, point)."""
    out = []
    nt, npnt = on.shape
    for p in range(npnt):
        col = on[:, p].astype(np.int8)
        d = np.diff(np.concatenate([[0], col, [0]]))
        starts = np.flatnonzero(d == 1)
        ends = np.flatnonzero(d == -1)
        for a, b in zip(starts, ends):
            out.append((p, int(a), int(b)))
    return out


def study(out_dir: str | Path, window: tuple[float, float] | None = None, entry_deg: float = 30.0) -> dict:
    import xarray as xr

    from beltdrive.report import stick_friction_scatter

    out_dir = Path(out_dir)
    summary = json.loads((out_dir / "summary.json").read_text())
    with xr.open_dataset(out_dir / "results.nc") as ds:
        ds = ds.load()
    if window is None:
        window = tuple(summary["window_s"])
    names = [str(n) for n in ds["pulley"].values]
    drive = json.loads(ds.attrs["drive_json"])
    sel = ds.sel(time=slice(window[0], window[1]))
    pul = sel["contact_pulley"].values
    ang = np.degrees(sel["contact_wrap_angle_rad"].values)
    cset = sel["contact_set"].values
    fT = sel["f_T_N_m"].values
    fN = sel["f_N_N_m"].values
    gN = sel["gN_m"].values
    rep: dict = {"dir": str(out_dir), "window_s": list(window)}
    for k, name in enumerate(names):
        sc = stick_friction_scatter(ds, k, window)
        r = {"ratio": sc["ratio"], "std_N_m": sc["std_N_m"], "f_N_mean_N_m": sc["f_N_mean_N_m"],
             "p05_N_m": sc["f_T_p05_N_m"], "p95_N_m": sc["f_T_p95_N_m"], "zone_deg": sc["zone_deg"]}
        if sc["zone_deg"] is None or sc["samples"] == 0:
            rep[name] = r
            continue
        z0, z1 = sc["zone_deg"]
        held, gz, g_entry, switches, fNmin, pts, within, first_stick_deg, held_late = [], [], [], [], [], [], [], [], []
        dev = {}  # entry angle bin -> list of (fT - held)
        bins = np.arange(0.0, z1, 5.0)
        for p, a, b in passages(pul == k):
            if a == 0 or b == pul.shape[0]:
                continue  # passage cut by the window
            aa = ang[a:b, p]
            st = cset[a:b, p] == SET_STICKING
            inz = st & (aa >= z0) & (aa < z1)
            if inz.sum() < 3:
                continue
            hv = float(np.mean(fT[a:b, p][inz]))
            held.append(hv)
            within.extend(list(fT[a:b, p][inz] - hv))
            mid = st & (aa >= z0 + 0.5 * (z1 - z0)) & (aa < z1)
            held_late.append(float(np.mean(fT[a:b, p][mid])) if mid.any() else np.nan)
            gz.append(float(np.mean(gN[a:b, p][inz])))
            ent = aa < entry_deg
            g_entry.append(float(gN[a:b, p][ent][-1]) if ent.any() else np.nan)
            s_ent = cset[a:b, p][ent]
            imp = s_ent == SET_IMPACT
            switches.append(int(np.sum(imp[1:] != imp[:-1])) if imp.size > 1 else 0)
            fNmin.append(float(fN[a:b, p][ent].min()) if ent.any() else np.nan)
            first_stick_deg.append(float(aa[st][0]) if st.any() else np.nan)
            pts.append(p)
            for j, lo in enumerate(bins):
                m = (aa >= lo) & (aa < lo + 5.0)
                if m.any():
                    dev.setdefault(float(lo), []).extend(list(fT[a:b, p][m] - hv))
        held = np.asarray(held)
        within = np.asarray(within)

        def corr(x):
            x = np.asarray(x, dtype=float)
            ok = np.isfinite(x) & np.isfinite(held)
            if ok.sum() < 3 or np.std(x[ok]) == 0:
                return None
            return float(np.corrcoef(x[ok], held[ok])[0, 1])

        r.update({
            "passages": int(held.size),
            "between_points_std_N_m": float(np.std(held)) if held.size else None,
            "along_passage_std_N_m": float(np.std(within)) if within.size else None,
            "held_mean_N_m": float(np.mean(held)) if held.size else None,
            "corr_held_vs_gap_in_zone": corr(gz),
            "corr_held_vs_gap_at_entry": corr(g_entry),
            "corr_held_vs_entry_switches": corr(switches),
            "corr_held_vs_entry_min_fN": corr(fNmin),
            "corr_held_vs_first_stick_deg": corr(first_stick_deg),
            "corr_held_early_late_half": corr(held_late),
            "gap_in_zone_std_m": float(np.std(gz)) if gz else None,
            "gap_in_zone_mean_m": float(np.mean(gz)) if gz else None,
            "entry_switches_mean": float(np.mean(switches)) if switches else None,
            "deviation_from_held_by_entry_bin_N_m": {f"{lo:.0f}": float(np.std(v)) for lo, v in sorted(dev.items())},
        })
        # Where the variance comes from: shares of the zone's f_T variance by distance from the zone
        # end, the ratio of the middle alone (30 deg to 15 deg before the end), and the ratio that
        # remains when f_T is set to zero everywhere but in the last 5 deg (a perfect stick zone
        # with the discrete stick -> slip ramp kept).
        take = (pul == k) & (cset == SET_STICKING) & (ang >= z0) & (ang < z1)
        mu_ = fT[take].mean()
        tot = ((fT[take] - mu_) ** 2).sum()
        shares = {}
        for lo_, hi_ in ((z0, z1 - 15.0), (z1 - 15.0, z1 - 10.0), (z1 - 10.0, z1 - 5.0), (z1 - 5.0, z1)):
            m = take & (ang >= lo_) & (ang < hi_)
            shares[f"{lo_:.0f}-{hi_:.0f}"] = float(((fT[m] - mu_) ** 2).sum() / tot)
        mid = take & (ang < z1 - 15.0)
        f0 = fT.copy()
        f0[take & (ang < z1 - 5.0)] = 0.0
        r["variance_share_by_angle"] = shares
        r["middle_ratio"] = float(fT[mid].std() / fN[mid].mean())
        r["middle_std_N_m"] = float(fT[mid].std())
        r["ratio_with_only_last_5deg"] = float(f0[take].std() / fN[take].mean())
        # the middle's friction per kind of point (its x/L in the element; the engine stores the
        # points element by element, each element's in increasing x/L: contact_points)
        xis = sorted({x % 1.0 for x in drive["contact"]["points"] + drive["contact"]["wrap_edge_points"]})
        q = np.arange(pul.shape[1]) % len(xis)
        by = {}
        for g, xg in enumerate(xis):
            m = mid & (q[None, :] == g)
            if m.any():
                by[f"{xg:.3f}"] = {"mean_N_m": float(fT[m].mean()), "std_N_m": float(fT[m].std()),
                                   "samples": int(m.sum())}
        r["middle_by_point_kind"] = by
        rep[name] = r
    return rep


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out_dir")
    ap.add_argument("--window", nargs=2, type=float)
    ap.add_argument("--entry-deg", type=float, default=30.0)
    a = ap.parse_args()
    rep = study(a.out_dir, tuple(a.window) if a.window else None, a.entry_deg)
    print(json.dumps(rep, indent=1))


if __name__ == "__main__":
    main()
