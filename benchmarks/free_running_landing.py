"""Moreau-Jean's stick zone on a free-running belt: the friction couple left by the landing (issue 13).

The drive of ``tests/test_stick_zone.py`` (two pulleys of R 0.08 m, 0.25 m apart, both turning at
a prescribed 60 rad/s, belt tension 300 N, EA 1e4 N, EI 0.0208 N m^2; creep theory: no friction
anywhere), integrated by Moreau-Jean (1e-4 s unless ``--set solver.step_s=...``) for 0.15 s.
For each element count of ``--elements`` and each theta of ``--theta``, over 0.1-0.15 s on the
driver:

* the issue's scatter ratio and its core ratio (:func:`beltdrive.report.stick_friction_scatter`);
* the mean friction per unit length of the sticking points at each of the element's two contact
  points (x = 1/4 and 3/4 by default) between 30 and 150 deg of wrap (``couple_N_m``: a couple of
  opposite signs is a strain difference frozen between the belt inside an element and the belt
  across a node), and the same means at 3 ms over the points wrapped from the start and not yet
  past the entry (``initial_couple_N_m``: what the start's geometry carries, before any landing);
* that strain difference itself (:func:`arc_mismatch`, from the recorded nodes: the strain of the
  belt between an element's two points less the strain across its node to the next point), with the slope and correlation of the couple on it, also at 3 ms
  (``initial_arc_mismatch``);
* the standard deviation of those sticking points' friction split in three (``scatter_parts_N_m``,
  :func:`beltdrive.report.friction_scatter_parts`): the couple (by place in the element), each point's own friction frozen
  at its landing (its mean over the window less its place's), and what changes in time;
  the strongest line of the frozen part, read at the points' passing rate (:func:`frozen_line`);
* the normal force of the points between the entry and 30 deg beyond the wrap's pressure
  (``entry_force_N``), beside the elastica's concentrated force sqrt(EI S)/R at the start of a
  wrap (``elastica_entry_force_N``; compare differences between runs with other EI: the measure
  also holds a shortfall at the entry that does not come from bending).

    PYTHONPATH=src python benchmarks/free_running_landing.py [--elements 20,40,80] [--theta 0.6] \\
        [--set KEY=VALUE ...] [--label NAME] [--json FILE]
    PYTHONPATH=src python benchmarks/free_running_landing.py --trace --elements 120
    PYTHONPATH=src python benchmarks/free_running_landing.py --slips [--elements ...] [--json FILE]
    PYTHONPATH=src python benchmarks/free_running_landing.py --rest [--elements ...] [--json FILE]

``--trace``: one element's landing, every step (:func:`trace`); ``--slips``: how often the points
slide just after the entry (:func:`entry_slips`, rows with ``"kind": "entry_slips"``); ``--rest``:
the normal forces behind the contact's start of the belt at rest (:func:`rest_reactions`, rows
with ``"kind": "rest_reactions"``).

``--set belt.inertia_m4=2.08e-12`` changes one key of the drive (dotted path, TOML value, as
``beltdrive sweep --set``); ``--json FILE`` adds the rows to the rows already in FILE.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fine_record import append_rows  # noqa: E402

from beltdrive.engine.build import contact_points  # noqa: E402
from beltdrive.element import shape, shape_dx  # noqa: E402
from beltdrive.engine.constants import SET_SLIDING, SET_STICKING  # noqa: E402
from beltdrive.model import parse_drive  # noqa: E402
from beltdrive.report import contact_places, friction_by_place, friction_scatter_parts, stick_friction_scatter  # noqa: E402
from beltdrive.simulation import simulate  # noqa: E402
from beltdrive.sweep import apply_setting, parse_set  # noqa: E402

OMEGA = 60.0  # rad/s
R = 0.08  # m
WINDOW = (0.1, 0.15)  # s

#: the free-running drive of tests/test_stick_zone.py with Moreau-Jean at 1e-4 s
DRIVE = {
    "name": "free_running",
    "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
             "inertia_m4": 2.08e-10, "elements": 20, "initial_tension_N": 300.0, "initial_speed_m_s": OMEGA * R},
    "pulleys": [
        {"name": "driver", "center_m": [0.0, 0.0], "radius_m": R, "inertia_kg_m2": 0.02, "friction": 0.8,
         "drive": {"kind": "speed", "profile": {"type": "constant", "value": OMEGA}}},
        {"name": "driven", "center_m": [0.25, 0.0], "radius_m": R, "inertia_kg_m2": 0.02, "friction": 0.8,
         "drive": {"kind": "speed", "profile": {"type": "constant", "value": OMEGA}}},
    ],
    "solver": {"integrator": "moreau_jean", "step_s": 1e-4, "t_end_s": WINDOW[1], "output_interval_s": 5e-4,
               "progress": False},
    "output": {"window_s": list(WINDOW)},
}


def _arc(E: np.ndarray, a: float, b: float, L: float) -> float:
    """Centre-line length [m] of an element with coordinates E (8,) from x/L = a to b (8 Gauss points)."""
    g, w = np.polynomial.legendre.leggauss(8)
    D = shape_dx(0.5 * (b - a) * g + 0.5 * (b + a), L)
    return float(np.sum(0.5 * (b - a) * w * np.hypot(D @ E[0::2], D @ E[1::2])) * L)


def arc_mismatch(win, elem, xi, L: float, pts, lo_deg: float = 40.0, hi_deg: float = 150.0) -> dict:
    """Over the samples of ``win`` (with its ``nodes``) and the elements j whose two points ``pts``
    (x/L; the default 1/4 and 3/4) and the next element's first point stick on pulley 0 between
    ``lo_deg`` and ``hi_deg``: the strain of the belt between the element's two points (its length
    over its material length) less the strain from its second point across the node to the next
    element's first point (``mismatch``), against half the difference of the friction at the second and at
    the first point (the couple, N/m); their means, the least-squares slope of the couple on the
    mismatch [N/m] and their correlation."""
    nodes = win["nodes"].values
    n = nodes.shape[1]
    pul, st = win["contact_pulley"].values, win["contact_set"].values
    ang, fT = np.degrees(win["contact_wrap_angle_rad"].values), win["f_T_N_m"].values
    a, b = pts
    p25 = [int(np.nonzero((elem == j) & (xi == a))[0][0]) for j in range(n)]
    p75 = [int(np.nonzero((elem == j) & (xi == b))[0][0]) for j in range(n)]
    X, Y = [], []
    for k in range(nodes.shape[0]):
        for j in range(n):
            jn = (j + 1) % n
            pts = (p25[j], p75[j], p25[jn])
            if not all(pul[k, p] == 0 and st[k, p] == SET_STICKING and lo_deg < ang[k, p] < hi_deg for p in pts):
                continue
            Ej = np.r_[nodes[k, j], nodes[k, jn]]
            En = np.r_[nodes[k, jn], nodes[k, (jn + 1) % n]]
            X.append(_arc(Ej, a, b, L) / ((b - a) * L) - (_arc(Ej, b, 1.0, L) + _arc(En, 0.0, a, L)) / ((1.0 - b + a) * L))
            Y.append(0.5 * (fT[k, p75[j]] - fT[k, p25[j]]))
    if len(X) < 3:
        return {"pairs": len(X), "mismatch": None, "couple_N_m": None, "slope_N_m": None, "correlation": None}
    X, Y = np.asarray(X), np.asarray(Y)
    slope = float(np.polyfit(X, Y, 1)[0])
    return {"pairs": int(X.size), "mismatch": float(np.mean(X)), "couple_N_m": float(np.mean(Y)),
            "slope_N_m": slope, "correlation": float(np.corrcoef(X, Y)[0, 1])}


def frozen_line(fT: np.ndarray, take: np.ndarray, xi: np.ndarray, places, passing_rate_Hz: float) -> dict:
    """The strongest line of the friction each contact point froze at its landing (its mean over
    the samples ``take`` less its place's mean: ``per_point`` of
    :func:`beltdrive.report.friction_scatter_parts`), read in the belt's order of the points,
    that is at their passing rate ``passing_rate_Hz`` (lines above half of it are folded):
    ``frozen_line_Hz`` and its share of that part's variance (``frozen_line_share``)."""
    cp = np.broadcast_to(np.arange(fT.shape[1]), fT.shape)[take]
    v = fT[take]
    pts = np.unique(cp)
    if pts.size < 8:
        return {"frozen_line_Hz": None, "frozen_line_share": None}
    mean = np.array([v[cp == p].mean() for p in pts])
    for x in places:
        at = xi[pts] == x
        mean[at] -= mean[at].mean()
    Q = np.abs(np.fft.rfft(mean - mean.mean())) ** 2
    k = int(np.argmax(Q[1:])) + 1
    return {"frozen_line_Hz": float(np.fft.rfftfreq(pts.size)[k] * passing_rate_Hz),
            "frozen_line_share": float(Q[k] / np.sum(Q[1:]))}


def drive_of(elements: int, theta: float, settings: list[str], every_step: bool = False):
    """The free-running drive with ``elements``, Moreau-Jean's ``theta`` and each ``KEY=VALUE`` of
    ``settings`` set (one value each), recorded every step with ``every_step``."""
    data = copy.deepcopy(DRIVE)
    data["belt"]["elements"] = elements
    data["solver"]["theta"] = theta
    for item in settings:
        key, values = parse_set(item)
        if len(values) != 1:
            raise SystemExit(f"--set {item}: give one value")
        apply_setting(data, key, values[0])
    if every_step:
        data["solver"]["output_interval_s"] = data["solver"]["step_s"]
    return parse_drive(data)


def case(elements: int, theta: float, settings: list[str]) -> dict:
    """One run of the free-running drive and its row."""
    drive = drive_of(elements, theta, settings)
    t0 = time.perf_counter()
    out = simulate(drive)
    wall = time.perf_counter() - t0
    ds = out.dataset()
    sc = stick_friction_scatter(ds, 0, WINDOW, drive=drive)
    elem, _, _ = contact_points(drive.contact.points, drive.contact.wrap_edge_points, drive.belt.elements)
    xi, pts = contact_places(drive)
    if len(pts) != 2:
        raise SystemExit("contact.points: this benchmark reads two points per element")
    t = ds.time.values

    def sticking(sel, lo, hi):
        ang = np.degrees(sel["contact_wrap_angle_rad"].values)
        return (sel["contact_pulley"].values == 0) & (sel["contact_set"].values == SET_STICKING) & (ang > lo) & (ang < hi)

    win = ds.sel(time=slice(*WINDOW))
    # the entry's concentrated force: the normal force of the points between the entry and 30 deg
    # of wrap beyond the wrap's pressure (mean f_N at 60-150 deg), each point standing for L / 2
    # of belt (unstretched length: the difference of a few percent is below what this compares),
    # summed per sample and averaged; the elastica's: S sin(theta_c) = sqrt(EI S) / R
    ang = np.degrees(win["contact_wrap_angle_rad"].values)
    on0 = win["contact_pulley"].values == 0
    fN = win["f_N_N_m"].values
    p_wrap = float(np.mean(fN[on0 & (ang > 60) & (ang < 150)]))
    entry = on0 & (ang < 30)
    dX = out.system.mesh.element.L / len(drive.contact.points)
    F_entry = float(np.mean(np.sum(np.where(entry, fN - p_wrap, 0.0), axis=1))) * dX
    S = p_wrap * R
    EI = drive.belt.youngs_modulus_Pa * drive.belt.inertia_m4
    start = ds.isel(time=[int(np.argmin(np.abs(t - 3e-3)))])
    travelled = np.degrees(OMEGA * float(start.time.values[0]))
    return {"elements": elements, "theta": theta, "set": settings, "step_s": drive.solver.step_s,
            "element_length_m": out.system.mesh.element.L, "success": bool(out.success), "window_s": list(WINDOW),
            "ratio": sc["ratio"], "core_ratio": sc["core_ratio"], "zone_deg": sc["zone_deg"],
            "f_N_mean_N_m": sc["f_N_mean_N_m"], "couple_N_m": friction_by_place(win["f_T_N_m"].values, sticking(win, 30, 150), xi, pts)[0],
            "initial_couple_N_m": friction_by_place(start["f_T_N_m"].values, sticking(start, 30 + travelled + 5, 170), xi,
                                                   pts)[0],
            "scatter_parts_N_m": friction_scatter_parts(win["f_T_N_m"].values, sticking(win, 30, 150), xi, pts),
            **frozen_line(win["f_T_N_m"].values, sticking(win, 30, 150), xi, pts,
                          OMEGA * R / (out.system.mesh.element.L / len(pts))),
            "entry_force_N": F_entry, "arc_mismatch": arc_mismatch(win, elem, xi, out.system.mesh.element.L, pts),
            "initial_arc_mismatch": arc_mismatch(start, elem, xi, out.system.mesh.element.L, pts, 30 + travelled + 5, 170)["mismatch"],
            "EA_over_half_L_N_m": drive.belt.youngs_modulus_Pa * drive.belt.area_m2 / (0.5 * out.system.mesh.element.L), "elastica_entry_force_N": float(np.sqrt(EI * S) / R),
            "message": "" if out.success else out.integration.message, "wall_s": round(wall, 2)}


def _mm(row: dict) -> str:
    m = row["arc_mismatch"]
    if m["mismatch"] is None:
        return "no arc mismatch"
    m0 = row["initial_arc_mismatch"]
    return (f"arc mismatch {m['mismatch']:.2e} (3 ms: {'-' if m0 is None else f'{m0:.1e}'}), couple on it {m['slope_N_m'] / row['EA_over_half_L_N_m']:.2f} "
            f"EA/(L/2) (r {m['correlation']:.2f})")


def _parts(p: dict) -> str:
    if p["total"] is None:
        return "-"
    return (f"{p['total']:.0f} N/m (couple {p['by_place']:.0f}, frozen per point {p['per_point']:.0f}, "
            f"in time {p['in_time']:.0f})")


def _line(row: dict) -> str:
    if row["frozen_line_Hz"] is None:
        return ""
    return f", its line {row['frozen_line_Hz']:.0f} Hz ({100 * row['frozen_line_share']:.0f} %)"


def entry_slips(elements: int, theta: float, settings: list[str]) -> dict:
    """One run sampled every step over the window: on the driver, how often a contact point between
    the entry and 30 deg of wrap slides (samples in the sliding set per point that comes into
    contact, ``slip_samples_per_arrival``; a point that lifts off and lands again arrives twice),
    where (10/50/90 % of those samples' wrap angles, ``slip_deg_p10_p50_p90``), and the smallest
    normal force there between 5 and 30 deg over the wrap's pressure (mean f_N at 60-150 deg,
    ``min_f_N_over_pressure``)."""
    drive = drive_of(elements, theta, settings, every_step=True)
    out = simulate(drive)
    ds = out.dataset().sel(time=slice(*WINDOW))
    ang = np.degrees(ds["contact_wrap_angle_rad"].values)
    pul, st, fN = ds["contact_pulley"].values, ds["contact_set"].values, ds["f_N_N_m"].values
    entry = (pul == 0) & (ang >= 0.0) & (ang < 30.0)
    slip = entry & (st == SET_SLIDING)
    arrivals = int(np.sum((pul[1:] == 0) & (pul[:-1] == -1)))
    p_wrap = float(np.mean(fN[(pul == 0) & (ang > 60) & (ang < 150)]))
    sc = stick_friction_scatter(out.dataset(), 0, WINDOW, drive=drive)
    return {"kind": "entry_slips", "elements": elements, "theta": theta, "set": settings, "success": bool(out.success),
            "ratio": sc["ratio"], "arrivals": arrivals, "slip_samples_per_arrival": float(slip.sum()) / max(arrivals, 1),
            "slip_deg_p10_p50_p90": np.percentile(ang[slip], [10, 50, 90]).tolist() if slip.any() else None,
            "min_f_N_over_pressure": float(np.min(fN[entry & (ang > 5.0)])) / p_wrap}


#: the free-running drive at rest: pulleys held, belt still, Kelvin damping raised to settle it in 0.15 s
AT_REST = ["pulleys.driver.drive.profile.value=0.0", "pulleys.driven.drive.profile.value=0.0",
           "belt.initial_speed_m_s=0.0", "belt.damping_Pa_s=50000.0"]


def rest_reactions(elements: int, theta: float, settings: list[str], n_points: int = 8) -> dict:
    """The belt at rest on the held pulleys (:data:`AT_REST`, then ``settings``) at 0.15 s: the
    normal force of the driver's first ``n_points`` contact points from where the contact starts,
    over the wrap's pressure (the median f_N of the wrap), and their wrap angles [deg]."""
    drive = drive_of(elements, theta, AT_REST + settings)
    out = simulate(drive)
    ds = out.dataset().isel(time=-1)
    on = ds["contact_pulley"].values == 0
    ang = np.degrees(ds["contact_wrap_angle_rad"].values[on])
    fN = ds["f_N_N_m"].values[on]
    order = np.argsort(ang)[:n_points]
    return {"kind": "rest_reactions", "elements": elements, "theta": theta, "set": settings,
            "success": bool(out.success), "wrap_deg": ang[order].tolist(),
            "f_N_over_pressure": (fN[order] / float(np.median(fN))).tolist()}


def trace(elements: int, theta: float, settings: list[str], after_s: float = 0.1, every: int = 5) -> None:
    """Print the landing of one element: the first whose first contact point lands on the driver
    after ``after_s``, sampled every step. Per sample: the wrap angle of its first point, the
    contact sets of its two points (3 sticking), the strain of the belt between them and of the
    belt from its second point across the front node to the next element's first point (each:
    centre-line length over material length, less 1), the chords between those points [m], and
    the two points' normal force and friction [N/m] and their gaps [um] (to the nearest pulley)."""
    drive = drive_of(elements, theta, settings, every_step=True)
    out = simulate(drive)
    ds = out.dataset().sel(time=slice(after_s - 0.01, WINDOW[1]))
    L = out.system.mesh.element.L
    elem, _, _ = contact_points(drive.contact.points, drive.contact.wrap_edge_points, elements)
    xi, (a, b) = contact_places(drive)
    t, nodes = ds.time.values, ds["nodes"].values
    pul, st = ds["contact_pulley"].values, ds["contact_set"].values
    fN, fT, gN = ds["f_N_N_m"].values, ds["f_T_N_m"].values, ds["gN_m"].values
    ang = np.degrees(ds["contact_wrap_angle_rad"].values)
    first = [int(np.nonzero((elem == j) & (xi == a))[0][0]) for j in range(elements)]
    second = [int(np.nonzero((elem == j) & (xi == b))[0][0]) for j in range(elements)]
    land = [(k, j) for j in range(elements) for k in range(1, len(t))
            if t[k] > after_s and pul[k, first[j]] == 0 and pul[k - 1, first[j]] == -1]
    if not land:
        raise SystemExit("no element lands on the driver in the run")
    k0, j = min(land)
    jn = (j + 1) % elements
    print(f"element {j} of {elements}: its point at x/L = {a:g} lands on the driver at t = {t[k0]:.4f} s")
    print("  t [s]   wrap [deg]  sets  strain inside   across node   chords inside / across [m]   f_N [N/m]"
          "   f_T [N/m]   gaps [um]")
    for k in range(max(0, k0 - 25), min(len(t), k0 + 130), every):
        Ej = np.r_[nodes[k, j], nodes[k, jn]]
        En = np.r_[nodes[k, jn], nodes[k, (jn + 1) % elements]]
        s_in = _arc(Ej, a, b, L) / ((b - a) * L) - 1.0
        s_out = (_arc(Ej, b, 1.0, L) + _arc(En, 0.0, a, L)) / ((1.0 - b + a) * L) - 1.0
        r = lambda E, x: shape(np.array([x]), L)[0] @ np.stack([E[0::2], E[1::2]], axis=1)  # noqa: E731
        c_in = float(np.linalg.norm(r(Ej, b) - r(Ej, a)))
        c_out = float(np.linalg.norm(r(En, a) - r(Ej, b)))
        p, q = first[j], second[j]
        print(f"  {t[k]:.4f}  {ang[k, p]:8.1f}     {st[k, p]} {st[k, q]}   {s_in:.7f}     {s_out:.7f}     "
              f"{c_in:.8f} / {c_out:.8f}   {fN[k, p]:5.0f} {fN[k, q]:5.0f}   {fT[k, p]:5.0f} {fT[k, q]:5.0f}   "
              f"{1e6 * gN[k, p]:6.2f} {1e6 * gN[k, q]:6.2f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elements", default="20,40,60,80,100,120,140,160", help="element counts, comma-separated")
    ap.add_argument("--theta", default="0.6", help="Moreau-Jean's theta values, comma-separated")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="change a key of the drive")
    ap.add_argument("--label", default="free running", help="name of the case")
    ap.add_argument("--json", type=Path, help="add the rows to the rows of this file")
    ap.add_argument("--slips", action="store_true",
                    help="sample every step and count the slides between the entry and 30 deg (entry_slips)")
    ap.add_argument("--rest", action="store_true",
                    help="the belt at rest: the first contact points' normal forces (rest_reactions)")
    ap.add_argument("--trace", action="store_true",
                    help="print the landing of one element, every step, for the first --elements and --theta")
    a = ap.parse_args(argv)
    if a.trace:
        trace(int(a.elements.split(",")[0]), float(a.theta.split(",")[0]), a.set)
        return 0
    rows = []
    f = lambda x: "   -  " if x is None else f"{x:6.1f}"  # noqa: E731
    for theta in (float(x) for x in a.theta.split(",")):
        for n in (int(x) for x in a.elements.split(",")):
            if a.rest:
                row = {"label": a.label, **rest_reactions(n, theta, a.set)}
                rows.append(row)
                print(f"{a.label:16s} theta {theta:.2f} {n:4d} el, at rest: f_N over the pressure from the contact's "
                      f"start {np.round(row['f_N_over_pressure'], 2)} at {np.round(row['wrap_deg'], 1)} deg", flush=True)
                continue
            if a.slips:
                row = {"label": a.label, **entry_slips(n, theta, a.set)}
                rows.append(row)
                d = row["slip_deg_p10_p50_p90"]
                print(f"{a.label:16s} theta {theta:.2f} {n:4d} el: ratio {row['ratio']:.3f}, slides at 0-30 deg per "
                      f"arrival {row['slip_samples_per_arrival']:.2f} (at {'-' if d is None else np.round(d, 1)} deg), "
                      f"least f_N at 5-30 deg {row['min_f_N_over_pressure']:.2f} of the pressure", flush=True)
                continue
            row = {"label": a.label, **case(n, theta, a.set)}
            rows.append(row)
            r, c = row["ratio"], row["core_ratio"]
            if not row["success"] or row["f_N_mean_N_m"] is None:
                print(f"{a.label:16s} theta {theta:.2f} {n:4d} el: {row['message'] or 'no sticking sample'}", flush=True)
                continue
            print(f"{a.label:16s} theta {theta:.2f} {n:4d} el: ratio {r if r is None else round(r, 3)}, core "
                  f"{c if c is None else round(c, 3)}, couple at the points {f(row['couple_N_m'][0])} "
                  f"{f(row['couple_N_m'][1])} N/m (from the start, 3 ms: {f(row['initial_couple_N_m'][0])} "
                  f"{f(row['initial_couple_N_m'][1])}), f_N {row['f_N_mean_N_m']:.0f} N/m, std at 30-150 deg "
                  f"{_parts(row['scatter_parts_N_m'])}{_line(row)}, entry force "
                  f"{row['entry_force_N']:.1f} N (elastica {row['elastica_entry_force_N']:.1f}); {_mm(row)}; {row['wall_s']} s",
                  flush=True)
    return append_rows(a.json, rows)


if __name__ == "__main__":
    raise SystemExit(main())
