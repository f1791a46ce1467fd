"""Does the stick zone freeze the arriving span's tension oscillation? (issue 13)

``benchmarks/stick_lockin.py`` shows that a contact point's stick-zone friction is the tension
step across it at its lock-in. This script asks where that step comes from. For every passage
that ``stick_lockin.analyse`` follows on a pulley, the belt segment ahead of the point is held
at both ends from the point's own lock-in on, the segment behind it from its neighbour's behind.
If the tension those segments lock in is the tension the entering span carries at that moment,
the frozen friction is

    predicted = -(T_span(t_lock,self) - T_span(t_lock,behind)) / ds,

with ``T_span`` the axial force at the middle of the span that runs onto the pulley
(``span_tension_N``) and ds the stretched spacing of the two segments' middles. The script
prints, per pulley, the span's strongest tension lines over the analysed time (frequency [Hz],
amplitude [N], Hann-windowed FFT), the rate f_p at which contact points pass (from the lock
times), and the correlation r and the least-squares slope of the frozen friction on
``predicted``. A standing quarter-wave mode of the span (held at the stick zone, free at the
slip zone it comes from) carries 1/cos(pi/4) = 1.41 times its mid-span amplitude at the held
end, with one phase along the span: a slope near 1.4 and r near 1 say that the stick zone keeps
the oscillation of the span, sampled at the lock-in times.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/span_lockin.py [stick_lockin options]

takes the options of ``stick_lockin.py`` (``--reuse`` analyses its results in ``--out``
without running again). About 40 s of RK4 on one core for the default drive.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from stick_lockin import EXAMPLE, add_run_options, analyse, dense_results  # noqa: E402

from beltdrive.geometry import stretch_from_tension  # noqa: E402
from beltdrive.report import tension_lines  # noqa: E402


def entering_spans(drive) -> dict[str, int]:
    """Per pulley name, the index of the span (running order) that runs onto it."""
    route = drive.belt.route or [p.name for p in drive.pulleys]
    return {route[(i + 1) % len(route)]: i for i in range(len(route))}


def passing_time(t, cpul, ang, k: int, p: int, i0: int, angle_deg: float) -> float:
    """The time [s] at which point ``p`` passes ``angle_deg`` of wrap on pulley ``k`` after sample
    ``i0`` (linear interpolation between samples; NaN when it does not within 4000 samples)."""
    for i in range(i0, min(i0 + 4000, t.size - 1)):
        if cpul[i, p] == k and cpul[i + 1, p] == k and ang[i, p] < angle_deg <= ang[i + 1, p]:
            return float(t[i] + (angle_deg - ang[i, p]) / (ang[i + 1, p] - ang[i, p]) * (t[i + 1] - t[i]))
    return float("nan")


def predict(ds, drive, res: dict, angle_deg: float = 25.0, delays_s=np.arange(-1.5e-3, 1.5001e-3, 1e-4)) -> dict:
    """Per pulley: the entering span's lines, the passing rate of the contact points, and the
    correlation r and slope of the frozen friction on the span's tension step between the times
    at which the point and its neighbour behind pass ``angle_deg`` of wrap, each shifted back by
    a delay; the delay of the largest r among ``delays_s`` (module docstring)."""
    t = ds["time"].values
    Tsp = ds["span_tension_N"].values
    cpul = ds["contact_pulley"].values
    ang = np.degrees(ds["contact_wrap_angle_rad"].values)
    spans = entering_spans(drive)
    L0 = float((ds["bp_x_m"].values[1] - ds["bp_x_m"].values[0]) * 8.0)
    EA = drive.belt.youngs_modulus_Pa * drive.belt.area_m2
    names = [str(n) for n in ds["pulley"].values]
    out = {}
    for name, r in res.items():
        recs = r.get("_records", [])
        if not recs:
            continue
        k = names.index(name)
        s = spans[name]
        fr = np.array([q["frozen"] for q in recs])
        ts = np.array([passing_time(t, cpul, ang, k, q["point"], q["i_landing"], angle_deg) for q in recs])
        tb = np.array([passing_time(t, cpul, ang, k, q["behind"], q["i_landing"], angle_deg) for q in recs])
        ok = np.isfinite(ts) & np.isfinite(tb)
        sel = (t >= np.nanmin(ts) - 5e-3) & (t <= np.nanmax(tb))
        T_mean = float(Tsp[sel, s].mean())
        ds_m = L0 / len(drive.contact.points) * stretch_from_tension(EA, T_mean)
        best = None
        for d in delays_s:
            pred = -(np.interp(ts[ok] - d, t, Tsp[:, s]) - np.interp(tb[ok] - d, t, Tsp[:, s])) / ds_m
            rr = float(np.corrcoef(fr[ok], pred)[0, 1])
            if best is None or rr > best[0]:
                best = (rr, float(d), float(np.polyfit(pred, fr[ok], 1)[0]), float(pred.std()))
        rr, d, slope, _ = best
        pred = -(np.interp(ts[ok] - d, t, Tsp[:, s]) - np.interp(tb[ok] - d, t, Tsp[:, s])) / ds_m
        xs = np.array([q["xi"] for q in recs])[ok]
        by_pos = {}
        for x in sorted(set(xs.tolist())):
            m = xs == x
            if m.sum() > 3 and pred[m].std() > 0:
                by_pos[str(x)] = {"n": int(m.sum()), "frozen_mean_N_m": float(fr[ok][m].mean()),
                                  "predicted_mean_N_m": float(pred[m].mean()),
                                  "r": float(np.corrcoef(fr[ok][m], pred[m])[0, 1])}
        out[name] = {"by_position": by_pos, "span": s, "span_tension_mean_N": T_mean, "span_lines_Hz_N": tension_lines(t[sel], Tsp[sel, s], 3),
                     "passing_rate_Hz": float(1.0 / np.median(tb[ok] - ts[ok])), "spacing_m": ds_m,
                     "angle_deg": angle_deg, "passages": int(ok.sum()), "frozen_std_N_m": float(fr[ok].std()),
                     "predicted_std_N_m": best[3], "r": best[0], "delay_s": best[1], "slope": best[2]}
    return out


def _shown(path: Path) -> str:
    """``path`` relative to the repository where it lies in it."""
    p = path.resolve()
    root = EXAMPLE.parents[1]
    return str(p.relative_to(root)) if p.is_relative_to(root) else str(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_run_options(ap)
    ap.add_argument("--angle", type=float, default=25.0, help="wrap angle whose passing times sample the span [deg]")
    a = ap.parse_args(argv)
    drive, ds = dense_results(a)
    pr = predict(ds, drive, analyse(ds, drive, a.t_from), a.angle)
    for name, q in pr.items():
        lines = ", ".join(f"{f:.0f} Hz {A:.2f} N" for f, A in q["span_lines_Hz_N"])
        print(f"{name}: entering span {q['span']} ({q['span_tension_mean_N']:.1f} N): {lines}; points pass at "
              f"{q['passing_rate_Hz']:.1f} Hz; {q['passages']} passages: frozen std {q['frozen_std_N_m']:.0f} N/m, "
              f"span step between the passing times at {q['angle_deg']:g} deg std {q['predicted_std_N_m']:.0f} N/m; "
              f"largest r {q['r']:+.2f} at a delay of {1e3 * q['delay_s']:+.1f} ms (slope {q['slope']:+.2f}); per point "
              + ", ".join(f"{x}: mean {v['frozen_mean_N_m']:+.0f} (span {v['predicted_mean_N_m']:+.0f}) N/m, r {v['r']:+.2f}"
                          for x, v in q["by_position"].items()))
    if a.json:
        a.json.write_text(json.dumps({"drive": _shown(a.drive), "elements": drive.belt.elements, "step_s": drive.solver.step_s, "t_end_s": a.t_end,
                                      "from_s": a.t_from, "output_interval_s": a.output_interval, "pulleys": pr},
                                     indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
