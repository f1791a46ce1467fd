"""The issue-13 scatter ratio of an ideal point contact: creep theory lumped at the contact points.

Issue 13 asks for a stick-zone friction scatter ratio of at most 0.05 at 32 and 40 elements.  The
ratio (``beltdrive.report.stick_friction_scatter``) counts the sticking samples from 30 deg of
wrap to the first 5 deg bin where fewer than 90 % of the samples stick.  A contact point stands
for the belt of its tributary arc (one point spacing, L/2 with two points per element).  Where
that arc holds the stick/slip boundary, a point that carries exactly the friction of its arc
carries the slip zone's friction on the part of the arc beyond the boundary: its friction rises
from 0 to mu f_N while its centre moves one spacing, and it sticks until the whole arc slides.
This script measures the ratio of that ideal model on the report's own bins, with nothing but
the discretisation (:func:`beltdrive.report.ideal_stick_friction_scatter`, which ``beltdrive
report`` prints beside a run's ratio):

* the creep-theory distributions of the drive (:func:`beltdrive.analytic.steady_state_from_drive`,
  the length closure), on each pulley;
* contact points one spacing apart (the belt's unstretched length over ``elements``, over the
  number of ``contact.points``, stretched as the arriving belt, as a wrap angle on the pulley),
  their phase swept uniformly over one spacing (``--phases`` samples);
* each point's f_N and f_T the mean of the distributions over its tributary arc
  (:meth:`beltdrive.analytic.PulleyState.arc_means`, exact); it sticks while
  |f_T| < ``release`` mu f_N (1: exact Coulomb friction holds the point to its cone; Moreau-Jean's
  step lets the last point go at about 0.66, docs/stick_zone_friction.md item 9);
* the report's ratio on those samples, on the report's bins and on bins shifted by 1-4 deg
  (``bin_offset_deg``, docs/stick_zone_friction.md item 11; ``--offset-step 0.5``: by 0.5-4.5 deg,
  item 20);
* with ``--average-s``, the samples as the means of each point's forces over that time before
  the sample (Moreau-Jean's interval means: 1e-3 s in the paper's example), its set that at
  the sample.

    PYTHONPATH=src python benchmarks/ideal_zone_end.py [DRIVE.toml] [--elements 32,40,60,80,120]
        [--release 1.0,0.66] [--average-s 1e-3] [--set KEY=VALUE ...] [--json FILE]
    PYTHONPATH=src python benchmarks/ideal_zone_end.py --compare RUN_DIR [--release 1.0] [--average-s ...]

``--compare``: a finished run against the ideal contact on its mesh, along the wrap (:func:`compare`).

The unequal-radii drive of the README's issue-13 tables: ``--set pulleys.driver.radius_m=0.06
--set pulleys.driven.radius_m=0.1 --set 'pulleys.driven.center_m=[0.3, 0.0]' --set
pulleys.driver.drive.profile.value=80.0 --set pulleys.driven.drive.profile.value=-50.0``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fine_record import append_rows, drive_with  # noqa: E402

from beltdrive.engine.constants import SET_STICKING  # noqa: E402
from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.report import ideal_contact_of, ideal_stick_friction_scatter  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def rows_for(path: str, settings: list[str], elements: int, release: float, phases: int, average_s: float = 0.0,
             offsets=(0.0, 1.0, 2.0, 3.0, 4.0)) -> list[dict]:
    """One row per pulley of the drive file ``path`` with each ``KEY=VALUE`` of ``settings`` set,
    at ``elements``: the ratio and core ratio on the report's bins, and the range of the ratio on
    5 deg bins at the offsets ``offsets`` [deg]."""
    drive = drive_with(Path(path), [*settings, f"belt.elements={elements}"])
    base = ideal_stick_friction_scatter(drive, release, phases, average_s)
    if base is None:
        raise SystemExit(f"{path}: creep theory has no steady state for this drive")
    shifted = [ideal_stick_friction_scatter(drive, release, phases, average_s, bin_deg=5.0, bin_offset_deg=o)
               for o in offsets]
    rows = []
    for name, sc in base.items():
        ratios = [sh[name]["ratio"] for sh in shifted]
        rows.append({"kind": "ideal_point_contact", "drive": drive.name, "set": settings, "pulley": name,
                     "elements": elements, "release": release, "average_s": average_s,
                     "spacing_deg": sc["spacing_deg"],
                     "stick_arc_deg": sc["stick_arc_deg"], "zone_deg": sc["zone_deg"], "ratio": sc["ratio"],
                     "core_ratio": sc["core_ratio"], "ratio_over_bin_offsets": [offsets[0], offsets[-1]],
                     "bin_offsets_deg": list(offsets), "ratio_by_bin_offset": ratios,
                     "ratio_min": min(ratios), "ratio_max": max(ratios)})
    return rows


def along_wrap(ds, pulley_index: int, window, mu: float, edges_deg: np.ndarray) -> dict:
    """Per angular bin of ``edges_deg``: the fraction of the samples of pulley ``pulley_index``
    over ``window`` that stick, and the friction utilisation |mean f_T| / (mu mean f_N) of all of
    them (``stick_fraction``, ``utilisation``; NaN in an empty bin)."""
    sel = ds.sel(time=slice(*window))
    on = sel["contact_pulley"].values == pulley_index
    ang = np.degrees(sel["contact_wrap_angle_rad"].values[on])
    st = sel["contact_set"].values[on] == SET_STICKING
    fT, fN = sel["f_T_N_m"].values[on], sel["f_N_N_m"].values[on]
    k = np.digitize(ang, edges_deg) - 1
    frac, util = [], []
    for i in range(len(edges_deg) - 1):
        m = k == i
        frac.append(float(st[m].mean()) if m.any() else np.nan)
        util.append(float(abs(fT[m].mean()) / (mu * fN[m].mean())) if m.any() else np.nan)
    return {"stick_fraction": np.array(frac), "utilisation": np.array(util)}


def compare(run_dir: Path, release: float, phases: int, average_s: float, width_deg: float = 1.0) -> list[dict]:
    """The run in ``run_dir`` (``beltdrive run`` output) against the ideal point contact on its
    mesh, along the wrap of each pulley: per ``width_deg`` bin from 60 deg to 15 deg beyond the
    analytic stick arc, the sticking fraction and the friction utilisation of both, over the
    run's summary window; printed, and one row per pulley with the RMS differences."""
    import json

    import xarray as xr

    summary = json.loads((run_dir / "summary.json").read_text())
    window = tuple(summary["window_s"])
    with xr.open_dataset(run_dir / "results.nc") as f:
        ds = f.load()
    drive = parse_drive(json.loads(ds.attrs["drive_json"]))
    ideal = ideal_contact_of(drive, release, phases, average_s)
    if ideal is None:
        raise SystemExit(f"{run_dir}: creep theory has no steady state for this drive")
    rows = []
    for k, p in enumerate(drive.pulleys):
        i = ideal[p.name]
        edges = np.arange(60.0, i["stick_arc_deg"] + 15.0 + 1e-9, width_deg)
        run = along_wrap(ds, k, window, p.mu_sliding, edges)
        ref = along_wrap(i["samples"], k, (0.0, float(phases)), p.mu_sliding, edges)
        print(f"{p.name}: {drive.belt.elements} elements, spacing {i['spacing_deg']:.2f} deg, stick arc "
              f"{i['stick_arc_deg']:.1f} deg; per {width_deg:g} deg bin: sticking fraction run / ideal, "
              f"utilisation |f_T| / (mu f_N) run / ideal")
        for a, fr, fi, ur, ui in zip(edges[:-1], run["stick_fraction"], ref["stick_fraction"], run["utilisation"],
                                     ref["utilisation"]):
            if a >= i["stick_arc_deg"] - 3 * i["spacing_deg"]:
                print(f"  {a:6.1f} deg  {fr:5.2f} / {fi:5.2f}   {ur:5.2f} / {ui:5.2f}")
        ok = np.isfinite(run["utilisation"]) & np.isfinite(ref["utilisation"])
        rows.append({"kind": "along_wrap", "run": str(run_dir), "drive": drive.name, "pulley": p.name,
                     "elements": drive.belt.elements, "release": release, "average_s": average_s,
                     "bin_deg": width_deg, "edges_deg": edges.tolist(),
                     "stick_fraction_run": run["stick_fraction"].tolist(),
                     "stick_fraction_ideal": ref["stick_fraction"].tolist(),
                     "utilisation_run": run["utilisation"].tolist(), "utilisation_ideal": ref["utilisation"].tolist(),
                     "utilisation_rms_difference": float(np.sqrt(np.mean((run["utilisation"][ok]
                                                                         - ref["utilisation"][ok]) ** 2)))})
        print(f"  RMS difference of the utilisation over {int(ok.sum())} bins: {rows[-1]['utilisation_rms_difference']:.3f}")
    return rows


def _summary(r: dict) -> str:
    core = r["core_ratio"] if r["core_ratio"] is None else round(r["core_ratio"], 3)
    return (f"{r['pulley']:8s} {r['elements']:4d} el, release {r['release']:.2f}, means over {r['average_s']:g} s: "
            f"spacing {r['spacing_deg']:5.2f} "
            f"deg, zone {r['zone_deg'][0]:.0f}-{r['zone_deg'][1]:.0f} deg (stick arc {r['stick_arc_deg']:.1f}), ratio "
            f"{r['ratio']:.3f} (5 deg bins shifted {r['ratio_over_bin_offsets'][0]:g}-{r['ratio_over_bin_offsets'][1]:g} deg: "
            f"{r['ratio_min']:.3f}-{r['ratio_max']:.3f}), core {core}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("drive", nargs="?", default=str(ROOT / "examples" / "cepon2009_steady.toml"))
    ap.add_argument("--elements", default="32,40,60,80,120")
    ap.add_argument("--release", default="1.0,0.66", help="fractions of mu f_N at which a point lets go")
    ap.add_argument("--phases", type=int, default=400)
    ap.add_argument("--average-s", type=float, default=0.0,
                    help="samples as the means over this time (Moreau-Jean's interval means) [s]")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="change one key of the drive (dotted path, TOML value, as beltdrive sweep --set)")
    ap.add_argument("--compare", type=Path, metavar="RUN_DIR", default=None,
                    help="a run's output: its sticking fraction and friction utilisation along the wrap against "
                         "the ideal contact's on its mesh (the drive is the run's; --elements is not used)")
    ap.add_argument("--offset-step", type=float, default=1.0,
                    help="step of the bin offsets, from 0 to below 5 deg (the report's bins are 5 deg wide) [deg]")
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    offsets = tuple(float(o) for o in np.arange(0.0, 5.0 - 1e-9, a.offset_step))
    if a.compare is not None:
        rows = []
        for rel in (float(v) for v in a.release.split(",")):
            rows += compare(a.compare, rel, a.phases, a.average_s)
        return append_rows(a.json, rows)
    rows = []
    for rel in (float(v) for v in a.release.split(",")):
        for n in (int(v) for v in a.elements.split(",")):
            new = rows_for(a.drive, a.set, n, rel, a.phases, a.average_s, offsets)
            rows += new
            print("\n".join(_summary(r) for r in new), flush=True)
    return append_rows(a.json, rows)


if __name__ == "__main__":
    raise SystemExit(main())
