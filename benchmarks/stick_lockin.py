"""When is the stick-zone friction of a contact point set? (issue 13)

Runs a drive (default ``examples/cepon2009_steady.toml``, RK4) with outputs every
``--output-interval`` seconds and 8 recorded belt points per element, then follows every
passage of every contact point of ``contact.points`` over each pulley that starts after
``--from`` and reaches 80 deg of wrap:

* its *frozen* friction: the mean of f_T [N/m] over its samples at 40-80 deg of wrap (kept only
  when it sticks in at least 95 % of them);
* its *lock-in*: the first sample from which the point and its two neighbouring points of
  ``contact.points`` stick without a break until 40 deg of wrap (the latest of the three);
* the tension step across it, ``-(T_ahead - T_behind) / ds``: the axial force of the belt
  half-way to its neighbour ahead minus half-way to its neighbour behind (linear
  interpolation between the recorded belt points), over the stretched distance ds between
  those two places. A sticking point carries, in a quasi-static belt, exactly this friction.

It prints, per pulley, the correlation r and the least-squares slope of the frozen friction on
the tension step evaluated at the point's landing and at times around its lock-in, for each
position of ``contact.points`` on the element. r near 1 at lock-in and near 0 at landing says
that the stick zone keeps the tension steps of the landing stretch at the moment it locks,
not those the span brings. (``benchmarks/stick_zone_study.py`` looks at a finished run from the
friction side: where along the entry a passage's held value is set, and its correlations with
gaps and set switches.) Too long for the test suite (a 1.35 s run: about 40 s of RK4 on one
core, and 0.3 GB of results).

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/stick_lockin.py [--drive FILE]
        [--elements N] [--step S] [--t-end 1.35] [--from 0.9] [--out /tmp/stick_lockin] [--json FILE]
        [--reuse] [--plot FILE.png]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from beltdrive.engine.build import contact_points  # noqa: E402
from beltdrive.engine.constants import SET_STICKING  # noqa: E402
from beltdrive.geometry import stretch_from_tension  # noqa: E402
from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "cepon2009_steady.toml"
#: the frozen friction is the mean over this wrap-angle range [deg]
FROZEN_DEG = (40.0, 80.0)
#: times relative to the lock-in at which the tension step is evaluated [s]
LOCKIN_OFFSETS_S = (-1e-3, -5e-4, -2e-4, 0.0, 5e-4, 2e-3, 5e-3)


def dense_drive(path: Path, elements: int | None, t_end: float, dt_out: float, step: float | None = None):
    """The drive file at ``path`` with outputs every ``dt_out`` [s] and 8 belt points per element
    up to ``t_end`` [s] (window: its last quarter, from 1 s at the latest), optionally re-meshed
    and with another step [s]."""
    data = tomllib.loads(path.read_text())
    if elements is not None:
        data["belt"]["elements"] = elements
    if step is not None:
        data["solver"]["step_s"] = step
    data["solver"]["t_end_s"] = t_end
    data["solver"]["output_interval_s"] = dt_out
    data.setdefault("output", {})
    data["output"]["belt_points_per_element"] = 8
    data["output"]["window_s"] = [min(1.0, 0.75 * t_end), t_end]
    return parse_drive(data, name=data.get("name", path.stem))


def _passes(rows: np.ndarray, max_gap: int) -> list[np.ndarray]:
    """Runs of sample indices with gaps of at most ``max_gap`` samples."""
    if rows.size == 0:
        return []
    return np.split(rows, np.flatnonzero(np.diff(rows) > max_gap) + 1)


def analyse(ds, drive, t_from: float) -> dict:
    """Per pulley name: the passages after ``t_from`` [s] of the points of ``contact.points`` in
    the results ``ds`` of ``drive`` (:func:`dense_drive`), their frozen friction's spread, their
    lock-in angles, and per point position the correlation and slope of the frozen friction on
    the tension step at landing and around lock-in (``by_position``); ``_records`` the passages."""
    t = ds["time"].values
    dt = float(np.median(np.diff(t)))
    cpul = ds["contact_pulley"].values
    ang = np.degrees(ds["contact_wrap_angle_rad"].values)
    cset = ds["contact_set"].values
    fT = ds["f_T_N_m"].values
    fN = ds["f_N_N_m"].values
    bpx = ds["bp_x_m"].values
    N = ds["axial_force_N"].values
    n_el = drive.belt.elements
    elem, xi, always = contact_points(drive.contact.points, drive.contact.wrap_edge_points, n_el)
    L0 = (bpx[1] - bpx[0]) * 8.0  # natural element length: 8 recorded points per element
    Ltot = n_el * L0
    X = (elem + xi) * L0
    EA = drive.belt.youngs_modulus_Pa * drive.belt.area_m2
    order = np.flatnonzero(always)[np.argsort(X[always])]  # the points of contact.points by X
    nxt = {int(order[i]): int(order[(i + 1) % order.size]) for i in range(order.size)}
    prv = {int(order[i]): int(order[i - 1]) for i in range(order.size)}
    xp = np.concatenate([bpx - Ltot, bpx, bpx + Ltot])
    gap = max(2, int(round(3e-3 / dt)))  # a lift-off of up to 3 ms belongs to the same passage

    def tension(i: int, x: float) -> float:
        return float(np.interp(x % Ltot, xp, np.tile(N[i], 3)))

    def step(i: int, p: int, ahead_sign: float) -> float:
        """-(T_ahead - T_behind) / ds across point p at sample i (ahead in the running direction)."""
        half_next = 0.5 * ((X[nxt[p]] - X[p]) % Ltot)
        half_prev = 0.5 * ((X[p] - X[prv[p]]) % Ltot)
        xa, xb = (X[p] + half_next, X[p] - half_prev) if ahead_sign > 0 else (X[p] - half_prev, X[p] + half_next)
        Ta, Tb = tension(i, xa), tension(i, xb)
        lam = stretch_from_tension(EA, 0.5 * (Ta + Tb))
        return -(Ta - Tb) / ((half_next + half_prev) * lam)

    def locked_from(q: int, k: int, lo: int, hi: int) -> int | None:
        """First sample from which q sticks on pulley k without a break until 40 deg (its pass in lo..hi)."""
        rows = np.flatnonzero(cpul[lo:hi, q] == k) + lo
        for s in _passes(rows, gap):
            a = ang[s, q]
            if a.max() < FROZEN_DEG[0]:
                continue
            upto = s[a <= FROZEN_DEG[0]]
            if upto.size == 0:
                return None
            bad = np.flatnonzero(cset[upto, q] != SET_STICKING)
            return int(upto[bad[-1] + 1]) if bad.size else int(upto[0])
        return None

    out = {}
    names = [str(n) for n in ds["pulley"].values]
    i_from = int(np.searchsorted(t, t_from))
    for k, name in enumerate(names):
        # running direction along X: + when the point ahead in X has the larger wrap angle
        both = (cpul[:, order[0]] == k) & (cpul[:, order[1]] == k)
        sgn = float(np.sign(np.nanmean(ang[both, order[1]] - ang[both, order[0]]))) if both.any() else 1.0
        ahead = nxt if sgn > 0 else prv
        behind = prv if sgn > 0 else nxt
        recs = []
        for p in order:
            p = int(p)
            for s in _passes(np.flatnonzero(cpul[:, p] == k), gap):
                a = ang[s, p]
                if s[0] < i_from or a.min() > 10.0 or a.max() < FROZEN_DEG[1]:
                    continue
                mid = s[(a >= FROZEN_DEG[0]) & (a <= FROZEN_DEG[1])]
                if mid.size == 0 or np.mean(cset[mid, p] == SET_STICKING) < 0.95:
                    continue
                lo, hi = max(0, s[0] - int(0.02 / dt)), s[-1]
                locks = [locked_from(q, k, lo, hi) for q in (behind[p], p, ahead[p])]
                if any(v is None for v in locks):
                    continue
                li = max(locks)
                rec = {"xi": float(xi[p]), "point": p, "behind": int(behind[p]), "i_landing": int(s[0]), "frozen": float(fT[mid, p].mean()), "fN": float(fN[mid, p].mean()),
                       "lock_deg": float(ang[li, p]), "landing": step(s[0], p, sgn), "t_landing": float(t[s[0]]),
                       "t_lock": {"behind": float(t[locks[0]]), "self": float(t[locks[1]]), "ahead": float(t[locks[2]])}}
                for o in LOCKIN_OFFSETS_S:
                    j = li + int(round(o / dt))
                    rec[o] = step(j, p, sgn) if 0 <= j < t.size else np.nan
                recs.append(rec)
        if not recs:
            out[name] = {"passages": 0}
            continue
        fr = np.array([r["frozen"] for r in recs])
        res = {"passages": len(recs), "frozen_std_N_m": float(fr.std()), "mean_fN_N_m": float(np.mean([r["fN"] for r in recs])),
               "lock_deg_mean": float(np.mean([r["lock_deg"] for r in recs])),
               "lock_deg_range": [float(min(r["lock_deg"] for r in recs)), float(max(r["lock_deg"] for r in recs))],
               "by_position": {}}
        for x in sorted({r["xi"] for r in recs}):
            sel = [r for r in recs if r["xi"] == x]
            f = np.array([r["frozen"] for r in sel])
            row = {"n": len(sel), "frozen_mean_N_m": float(f.mean()), "frozen_std_N_m": float(f.std())}
            for key in ["landing", *LOCKIN_OFFSETS_S]:
                g = np.array([r[key] for r in sel])
                ok = np.isfinite(g)
                if ok.sum() > 3 and g[ok].std() > 0:
                    row[str(key)] = {"r": float(np.corrcoef(f[ok], g[ok])[0, 1]), "slope": float(np.polyfit(g[ok], f[ok], 1)[0])}
            res["by_position"][str(x)] = row
        res["_records"] = recs  # for --plot, not written to --json
        out[name] = res
    return out


def plot(ds, res: dict, t_from: float, path: Path, title: str) -> None:
    """Per pulley: the sticking samples' f_T along the wrap with the lock-in range, and the frozen
    friction against the tension step at landing and at lock-in."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [str(n) for n in ds["pulley"].values]
    sel = ds.sel(time=slice(t_from, None))
    fig, axes = plt.subplots(len(names), 2, figsize=(11, 3.6 * len(names)), squeeze=False)
    for k, name in enumerate(names):
        r = res.get(name, {})
        on = (sel["contact_pulley"].values == k) & (sel["contact_set"].values == SET_STICKING)
        a = np.degrees(sel["contact_wrap_angle_rad"].values[on])
        f = sel["f_T_N_m"].values[on]
        ax = axes[k, 0]
        ax.plot(a, f, ",", color="tab:green", alpha=0.5)
        if r.get("passages"):
            lo, hi = r["lock_deg_range"]
            ax.axvspan(lo, hi, color="0.85", zorder=0, label=f"lock-in {lo:.0f}-{hi:.0f} deg")
            ax.axvline(r["lock_deg_mean"], color="0.4", lw=1, label=f"mean lock-in {r['lock_deg_mean']:.1f} deg")
        ax.axvspan(*FROZEN_DEG, color="tab:blue", alpha=0.08, label="frozen value: mean over 40-80 deg")
        ax.set_xlabel("wrap angle [deg]")
        ax.set_ylabel("friction f_T of sticking points [N/m]")
        ax.set_title(f"{name}: sticking samples, t >= {t_from:g} s")
        ax.legend(loc="upper left", fontsize=8)
        ax = axes[k, 1]
        recs = r.get("_records", [])
        if recs:
            lim = 0.0
            for x, c_land, c_lock in zip(sorted({q["xi"] for q in recs}), ("0.45", "0.75"), ("tab:red", "tab:orange")):
                qs = [q for q in recs if q["xi"] == x]
                fr = np.array([q["frozen"] for q in qs])
                land = np.array([q["landing"] for q in qs])
                lock = np.array([q[0.0] for q in qs])
                ax.plot(land, fr, "o", ms=3, color=c_land, label=f"x = {x:g} L at landing (r {np.corrcoef(land, fr)[0, 1]:+.2f})")
                ax.plot(lock, fr, "o", ms=3, color=c_lock, label=f"x = {x:g} L at lock-in (r {np.corrcoef(lock, fr)[0, 1]:+.2f})")
                lim = max(lim, float(np.nanmax(np.abs(np.concatenate([fr, lock])))))
            ax.plot([-lim, lim], [-lim, lim], "k--", lw=0.8, label="frozen = step")
        ax.set_xlabel("tension step -(T_ahead - T_behind)/ds [N/m]")
        ax.set_ylabel("frozen friction [N/m]")
        ax.set_title(f"{name}: frozen friction of each passage")
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def add_run_options(ap: argparse.ArgumentParser) -> None:
    """The options of the dense run and of the passages analysed (also ``span_lockin.py``'s)."""
    ap.add_argument("--drive", type=Path, default=EXAMPLE)
    ap.add_argument("--elements", type=int)
    ap.add_argument("--step", type=float, help="solver step [s] (default: the drive file's)")
    ap.add_argument("--t-end", type=float, default=1.35)
    ap.add_argument("--from", dest="t_from", type=float, default=0.9, help="first landing time analysed [s]")
    ap.add_argument("--output-interval", type=float, default=5e-5)
    ap.add_argument("--out", type=Path, default=Path("/tmp/stick_lockin"))
    ap.add_argument("--reuse", action="store_true", help="analyse the results already in --out")
    ap.add_argument("--json", type=Path)


def dense_results(a: argparse.Namespace):
    """``(drive, ds)``: the dense run of the options ``a`` (:func:`add_run_options`), run into
    ``--out`` unless ``--reuse``, and its results, loaded."""
    import xarray as xr

    drive = dense_drive(a.drive, a.elements, a.t_end, a.output_interval, a.step)
    if not a.reuse:
        simulate(drive, out_dir=a.out, progress=False)
    with xr.open_dataset(a.out / "results.nc") as ds:
        return drive, ds.load()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_run_options(ap)
    ap.add_argument("--plot", type=Path, help="write the figure (PNG) here")
    a = ap.parse_args(argv)
    drive, ds = dense_results(a)
    res = analyse(ds, drive, a.t_from)
    if a.plot:
        plot(ds, res, a.t_from, a.plot, f"{a.drive.name}, {drive.belt.elements} elements, {drive.solver.integrator}")
    keys = ["landing", *LOCKIN_OFFSETS_S]
    head = ["landing"] + [f"lock-in {1e3 * o:+g} ms" for o in LOCKIN_OFFSETS_S]
    for name, r in res.items():
        if not r["passages"]:
            print(f"{name}: no passage to analyse")
            continue
        print(f"\n{name}: {r['passages']} passages, frozen f_T std {r['frozen_std_N_m']:.0f} N/m "
              f"(/ mean f_N {r['mean_fN_N_m']:.0f} N/m = {r['frozen_std_N_m'] / r['mean_fN_N_m']:.3f}); "
              f"lock-in at {r['lock_deg_mean']:.1f} deg of wrap ({r['lock_deg_range'][0]:.1f}-{r['lock_deg_range'][1]:.1f})")
        print("| point | n | frozen mean, std [N/m] | " + " | ".join(head) + " |")
        print("|---" * (3 + len(head)) + "|")
        for x, row in r["by_position"].items():
            cells = [f"r {row[str(k)]['r']:+.2f}, slope {row[str(k)]['slope']:+.2f}" if str(k) in row else "-" for k in keys]
            print(f"| {x} | {row['n']} | {row['frozen_mean_N_m']:+.0f}, {row['frozen_std_N_m']:.0f} | " + " | ".join(cells) + " |")
    if a.json:
        pulleys = {n: {k: v for k, v in r.items() if k != "_records"} for n, r in res.items()}
        a.json.write_text(json.dumps({"drive": str(a.drive), "elements": drive.belt.elements, "t_end_s": a.t_end,
                                      "from_s": a.t_from, "pulleys": pulleys}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
