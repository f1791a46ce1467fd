"""Steady-state checks of a finished run: the numbers a verification study reports.

:func:`steady_report` reads a run's ``results.nc`` and ``summary.json`` and
computes, over the averaging window:

* the driver torque and the torque balance ``(T_tight - T_slack) R`` of each pulley;
* the speed loss against the creep kinematics evaluated with the run's own span
  tensions: steady belt flux gives ``omega_2 R_2 / lambda(T_arriving at 2) =
  omega_1 R_1 / lambda(T_arriving at 1)``, with lambda from the belt's force law
  ``T = EA lambda (lambda^2 - 1)/2`` and, for comparison, the small-strain form
  ``(1 + T_s/EA)/(1 + T_t/EA)``;
* the stick and slip zones along each wrap (fraction of samples in the sticking
  set per angular bin), their order and the angle where slip starts;
* the stick-zone friction scatter of each pulley (:func:`stick_friction_scatter`): the
  standard deviation of the friction force per unit length of the sticking points of the
  stick zone, and its ratio to their mean normal force (zero in the steady state of
  creep theory);
* the maximum penetration and the LCP counters.

``beltdrive report DIR`` prints them.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .analytic import AnalyticError, GrossSlip, steady_state_from_drive
from .engine.constants import SET_OPEN, SET_SLIDING, SET_STICKING
from .geometry import stretch_from_tension
from .layout_checks import LIMITS, steady_checks, window_steady
from .layout_steady import needs_layout_solver, steady_state_of
from .model import Drive, parse_drive
from .mesh_check import mesh_warnings
from .profiles import final_value

if TYPE_CHECKING:
    from .analytic import PulleyState

__all__ = ["steady_report", "zones_along_wrap", "stick_friction_scatter", "span_tension_lines", "tension_lines",
           "span_transverse_lines", "span_transverse_or_none", "strongest_transverse_line", "span_displacements",
           "slip_onsets", "contact_force_samples", "contact_places", "friction_by_place", "friction_scatter_parts",
           "ideal_contact_samples", "ideal_contact_of", "ideal_average_s", "largest_point_gap",
           "ideal_stick_friction_scatter", "window_penetration", "string_modes", "folded_frequency",
           "folded_string_modes", "format_report"]

#: stations along each free span where :func:`span_transverse_lines` measures, fractions of its length
SPAN_STATIONS = (0.25, 0.5, 0.75)

#: the stick zone of :func:`stick_friction_scatter` starts at this wrap angle [deg] (the entry
#: transient of bending and penalty contact lies before it)
STICK_ZONE_START_DEG = 30.0
#: ... and ends at the first angular bin where fewer than this fraction of the samples stick
STICK_ZONE_MIN_FRACTION = 0.9


def angle_range(a_deg: float, b_deg: float) -> str:
    """``"a to b deg"``, rounded to whole degrees, without a "-0": a zone that starts just before
    the arrival point reads "-2 to 181 deg", not "-2-181"."""
    a, b = (round(v) + 0 for v in (a_deg, b_deg))
    return f"{a} to {b} deg"


def zones_along_wrap(ds, pulley_index: int, window: tuple[float, float], n_bins: int = 36) -> dict:
    """Sticking fraction per angular bin along the wrap of one pulley over ``window``."""
    sel = ds.sel(time=slice(window[0], window[1]))
    on = sel["contact_pulley"].values == pulley_index
    ang = sel["contact_wrap_angle_rad"].values[on]
    stick = sel["contact_set"].values[on] == SET_STICKING
    fN = sel["f_N_N_m"].values[on]
    fT = sel["f_T_N_m"].values[on]
    gT = sel["gT_dot_m_s"].values[on]
    if ang.size == 0:
        return {"edges_deg": [], "stick_fraction": [], "zones": []}
    edges = np.linspace(float(np.min(ang)), float(np.max(ang)) + 1e-9, n_bins + 1)
    k, count = _bin_index(ang, edges)
    frac = np.bincount(k, weights=stick, minlength=n_bins) / np.maximum(count, 1)
    mean = lambda v: (np.bincount(k, weights=v, minlength=n_bins) / np.maximum(count, 1))  # noqa: E731
    # Friction utilisation |f_T| / (mu f_N) of the bin means: ~0 in a stick zone, ~1 in a slip
    # zone.  A bin sticks when most of its samples are in the sticking set and its mean friction
    # uses less than half the cone (saturated bins whose points flicker in and out of the sticking
    # set at step scale are slipping).
    mu = np.array([p.mu_sliding for p in _drive_of(ds).pulleys])[pulley_index] if "drive_json" in ds.attrs else None
    util = np.abs(mean(fT)) / np.maximum(mu * np.abs(mean(fN)), 1e-300) if mu else np.zeros(n_bins)
    label = np.where(count == 0, "", np.where((frac >= 0.5) & (util < 0.5), "stick", "slip"))
    zones: list[list] = []
    for i, lab in enumerate(label):
        if not lab:
            continue
        if zones and zones[-1][0] == lab:
            zones[-1][2] = float(np.degrees(edges[i + 1]))
        else:
            zones.append([lab, float(np.degrees(edges[i])), float(np.degrees(edges[i + 1]))])
    return {
        "edges_deg": np.degrees(edges).tolist(),
        "stick_fraction": frac.tolist(),
        "f_N_mean_N_m": mean(fN).tolist(),
        "f_T_mean_N_m": mean(fT).tolist(),
        "gT_dot_mean_m_s": mean(gT).tolist(),
        "friction_utilisation": util.tolist(),
        "zones": zones,
    }


def window_penetration(ds, pulley_index: int, window: tuple[float, float]) -> dict:
    """How deep the closed contact points of one pulley lie over ``window``: over the samples of
    the points in the contact problem (``contact_set`` not open) on that pulley, the depth
    ``-g_N`` [m] (positive = penetration) of the deepest sample (``max_m``), the depth that 1 % of
    the samples exceed (``p99_m``) and the median depth (``median_m``), with the number of samples.

    The run's ``contact.max_penetration_m`` of ``summary.json`` is the deepest of every evaluation
    since the start, the laid belt at t = 0 and the run-up included (a belt laid on the path
    penetrates where an element straddles a tangent point: up to 78 um on
    ``examples/tensioner_three_pulley.toml``); this is the steady state's (RK4's continuous set
    keeps each point at the depth its landing left; with ``solver.gap_projection_m`` the median
    is that depth, docs/stick_zone_friction.md, item 18).  Every value is None when the window
    holds no closed sample of the pulley."""
    sel = ds.sel(time=slice(window[0], window[1]))
    on = (sel["contact_pulley"].values == pulley_index) & (sel["contact_set"].values != SET_OPEN)
    depth = -sel["gN_m"].values[on]
    depth = depth[np.isfinite(depth)]
    if depth.size == 0:
        return {"max_m": None, "p99_m": None, "median_m": None, "samples": 0}
    return {"max_m": float(depth.max()), "p99_m": float(np.percentile(depth, 99.0)),
            "median_m": float(np.median(depth)), "samples": int(depth.size)}


def _bin_index(values: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bin of each of ``values`` between ``edges`` (the outer bins take what lies beyond) and
    the count of each bin."""
    n = edges.size - 1
    k = np.clip(np.digitize(values, edges) - 1, 0, n - 1)
    return k, np.bincount(k, minlength=n)


def stick_friction_scatter(ds, pulley_index: int, window: tuple[float, float],
                           start_deg: float = STICK_ZONE_START_DEG,
                           min_fraction: float = STICK_ZONE_MIN_FRACTION, drive: Drive | None = None,
                           bin_deg: float | None = None, bin_offset_deg: float = 0.0) -> dict:
    """Scatter of the friction force of the sticking points in the stick zone of one pulley.

    The stick zone runs from ``start_deg`` of wrap to the lower edge of the first angular bin
    of :func:`zones_along_wrap` (beyond ``start_deg``) where fewer than ``min_fraction`` of the
    samples stick; with ``bin_deg`` [deg], of the first bin of that width on the grid through
    ``bin_offset_deg`` (a diagnostic of how the result depends on the bins: docs/stick_zone_friction.md,
    item 11).  Over the samples of ``window`` whose points stick (``contact_set`` 3) in
    that zone: the standard deviation of the friction force per unit length ``f_T``
    (``std_N_m``), the mean normal force per unit length (``f_N_mean_N_m``) and their ratio
    (``ratio``); also the mean, the 5 % and 95 % quantiles of ``f_T`` and the number of samples.
    In the steady state of creep theory the stick zone carries no friction: ratio 0.  Every
    value is None when the zone holds no sticking sample.

    A diagnostic beside it (README, *Stick-zone friction*): the same standard deviation and
    ratio over the zone without its last contact-point spacing (``core_zone_deg``,
    ``core_std_N_m``, ``core_ratio``; ``point_spacing_deg`` the largest wrap angle between two
    neighbouring points of ``contact.points`` on the stretched belt, L x gap x lambda / R, with
    lambda the stretch at the tension f_N R).  The last sticking point before the slip zone
    stands for a belt length that straddles the stick/slip boundary: its friction per unit
    length rises from about 0 to mu f_N while it still sticks (the discrete form of creep
    theory's jump), and ``ratio`` counts it.  None where the zone is shorter than a spacing, or
    without the drive (``drive``, or the results file's ``drive_json``) or the belt points.

    Also over the core zone, with the drive: the mean friction of the sticking samples at each
    place of ``contact.points`` in its element (``point_x`` the places x/L, sorted;
    ``point_f_T_mean_N_m`` the means, None where a place has no sample). Two points per element
    that carry opposite means hold a strain difference between the belt inside an element and
    the belt across its nodes, frozen where the points landed (docs/stick_zone_friction.md,
    item 14).
    """
    if bin_deg is None:
        z = zones_along_wrap(ds, pulley_index, window)
        edges, frac = np.asarray(z["edges_deg"]), np.asarray(z["stick_fraction"])
    else:
        edges, frac = _stick_fraction_on_grid(ds, pulley_index, window, bin_deg, bin_offset_deg)
    out = {"zone_deg": None, "samples": 0, "std_N_m": None, "ratio": None, "f_T_mean_N_m": None,
           "f_T_p05_N_m": None, "f_T_p95_N_m": None, "f_N_mean_N_m": None, "point_spacing_deg": None,
           "core_zone_deg": None, "core_std_N_m": None, "core_ratio": None, "point_x": None,
           "point_f_T_mean_N_m": None}
    if edges.size == 0:
        return out
    end = None
    for i in range(len(frac)):
        if edges[i + 1] <= start_deg:
            continue
        if frac[i] < min_fraction:
            end = max(float(edges[i]), start_deg)
            break
    if end is None:
        end = float(edges[-1])
    sel = ds.sel(time=slice(window[0], window[1]))
    on = sel["contact_pulley"].values == pulley_index
    ang = np.degrees(sel["contact_wrap_angle_rad"].values)
    take = on & (sel["contact_set"].values == SET_STICKING) & (ang >= start_deg) & (ang < end)
    fT = sel["f_T_N_m"].values[take]
    fN = sel["f_N_N_m"].values[take]
    out["zone_deg"] = [start_deg, end]
    out["samples"] = int(fT.size)
    if fT.size == 0:
        return out
    std = float(np.std(fT))
    mean_N = float(np.mean(fN))
    out.update({"std_N_m": std, "ratio": std / mean_N if mean_N > 0 else None,
                "f_T_mean_N_m": float(np.mean(fT)), "f_T_p05_N_m": float(np.quantile(fT, 0.05)),
                "f_T_p95_N_m": float(np.quantile(fT, 0.95)), "f_N_mean_N_m": mean_N})
    if drive is None and "drive_json" in ds.attrs:
        drive = _drive_of(ds)
    spacing = _point_spacing_deg(ds, pulley_index, mean_N, drive)
    if spacing is not None:
        out["point_spacing_deg"] = spacing
        core = take & (ang < end - spacing)
        if end - spacing > start_deg and core.any():
            c_std = float(np.std(sel["f_T_N_m"].values[core]))
            c_N = float(np.mean(sel["f_N_N_m"].values[core]))
            out.update({"core_zone_deg": [start_deg, end - spacing], "core_std_N_m": c_std,
                        "core_ratio": c_std / c_N if c_N > 0 else None})
            out.update(_point_means(sel, core, drive))
    return out


def contact_places(drive: Drive) -> tuple[np.ndarray, list[float]]:
    """The place x/L in its element of every contact point of the results (``cp``, the order of
    :func:`beltdrive.engine.build.contact_points`, edge points included) and the sorted places
    of ``contact.points``."""
    from .engine.build import contact_points

    _, xi, _ = contact_points(drive.contact.points, drive.contact.wrap_edge_points, drive.belt.elements)
    return xi, sorted({x % 1.0 for x in drive.contact.points})


def friction_by_place(fT: np.ndarray, take: np.ndarray, xi: np.ndarray, places) -> tuple[list, list]:
    """The mean and standard deviation of the friction ``fT`` (time, cp) [N/m] over the samples
    ``take`` (time, cp) at each of ``places`` (x/L; ``xi`` the place of each point, from
    :func:`contact_places`); None where a place has no sample."""
    means, stds = [], []
    for x in places:
        v = fT[take & (xi == x)[None, :]]
        means.append(float(np.mean(v)) if v.size else None)
        stds.append(float(np.std(v)) if v.size else None)
    return means, stds


def _point_means(sel, take: np.ndarray, drive: Drive) -> dict:
    """``point_x`` and ``point_f_T_mean_N_m`` of :func:`stick_friction_scatter` over the samples
    ``take`` of ``sel`` (empty where the results' contact points are not the drive's)."""
    xi, places = contact_places(drive)
    if xi.size != sel.sizes.get("cp", -1):
        return {}
    means, _ = friction_by_place(sel["f_T_N_m"].values, take, xi, places)
    return {"point_x": places, "point_f_T_mean_N_m": means}


def friction_scatter_parts(fT: np.ndarray, take: np.ndarray, xi: np.ndarray, places) -> dict:
    """The standard deviation of the friction ``fT`` (time, cp) [N/m] over the samples ``take``
    split in three orthogonal parts (their squares add up to the total's): ``by_place``, the
    mean of each place of ``places`` in the element (the couple of docs/stick_zone_friction.md,
    item 14); ``per_point``, each contact point's mean over its samples less its
    place's mean (what it froze at its landing, where the belt passes the zone once in the
    samples); ``in_time``, each sample less its point's mean.  ``xi``: the place of each point
    (:func:`contact_places`).  Every value is None without samples."""
    cp = np.broadcast_to(np.arange(fT.shape[1]), fT.shape)[take]
    v = fT[take]
    if v.size == 0:
        return {"total": None, "by_place": None, "per_point": None, "in_time": None}
    place_mean = np.zeros(fT.shape[1])
    for x, mean in zip(places, friction_by_place(fT, take, xi, places)[0]):
        if mean is not None:
            place_mean[xi == x] = mean
    point_mean = np.bincount(cp, weights=v, minlength=fT.shape[1]) / np.maximum(np.bincount(cp, minlength=fT.shape[1]), 1)
    return {"total": float(np.std(v)), "by_place": float(np.std(place_mean[cp])),
            "per_point": float(np.std(point_mean[cp] - place_mean[cp])), "in_time": float(np.std(v - point_mean[cp]))}


def ideal_contact_samples(pulley: PulleyState, spacing_rad: float, release: float = 1.0, phases: int = 400,
                          element_m: float | None = None, elements: int | None = None, average_rad: float = 0.0,
                          pulley_index: int = 0):
    """Contact samples, in the layout of ``results.nc``, of an ideal point contact on one pulley:
    creep theory (:class:`beltdrive.analytic.PulleyState` ``pulley``) lumped at contact points
    ``spacing_rad`` apart, each carrying the exact mean of the theory's f_N and f_T over its
    tributary arc of one spacing (:meth:`~beltdrive.analytic.PulleyState.arc_means`), at
    ``phases`` phases over one spacing (one sample time each; the points on ``pulley_index``,
    those off the wrap on none).  A point sticks while |f_T| < ``release`` mu f_N (1: exact Coulomb
    friction holds it to the cone, until all of its arc slides).  ``element_m`` and ``elements``
    add the belt points that :func:`stick_friction_scatter` needs for its core ratio.
    ``average_rad`` > 0: each sample's forces are their mean over the last ``average_rad`` of
    wrap the point travelled (Moreau-Jean's interval means, ``average_rad`` the wrap angle of one
    output interval), its set that at the sample.  docs/stick_zone_friction.md,
    item 16."""
    import xarray as xr

    wrap = pulley.wrap_rad
    n_pts = int(np.ceil(wrap / spacing_rad)) + 1
    phi = (np.arange(phases) / phases * spacing_rad)[:, None] + spacing_rad * np.arange(n_pts)[None, :]
    m = pulley.arc_means(phi - 0.5 * spacing_rad, phi + 0.5 * spacing_rad)
    fN, fT = m["normal_force_N_m"], m["friction_force_N_m"]
    on = (phi >= 0.0) & (phi <= wrap)
    stick = np.abs(fT) < release * pulley.mu * fN * (1.0 - 1e-9)
    if average_rad > 0.0:
        back = average_rad * (np.arange(32) + 0.5) / 32  # the positions the point passed
        at = [pulley.arc_means(phi - d - 0.5 * spacing_rad, phi - d + 0.5 * spacing_rad) for d in back]
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # points before the wrap: no mean
            fN = np.nanmean([a["normal_force_N_m"] for a in at], axis=0)
            fT = np.nanmean([a["friction_force_N_m"] for a in at], axis=0)
    data = {
        "contact_pulley": (("time", "cp"), np.where(on, pulley_index, -1)),
        "contact_wrap_angle_rad": (("time", "cp"), phi),
        "contact_set": (("time", "cp"), np.where(stick, SET_STICKING, SET_SLIDING)),
        "f_N_N_m": (("time", "cp"), fN),
        "f_T_N_m": (("time", "cp"), fT),
        "gT_dot_m_s": (("time", "cp"), np.zeros(phi.shape)),
    }
    if element_m is not None and elements:
        data["bp_x_m"] = (("bp",), np.arange(elements) * element_m)
    return xr.Dataset(data, coords={"time": np.arange(phases, dtype=float)})


def ideal_contact_of(drive: Drive, release: float = 1.0, phases: int = 400,
                     average_s: float = 0.0) -> dict[str, dict] | None:
    """The ideal point contact of :func:`ideal_contact_samples` on each pulley of ``drive``, with
    the drive's mesh: points one spacing of ``contact.points`` apart (the largest, where they are
    not evenly spaced; the belt's natural length over ``belt.elements``), stretched as the
    arriving belt; ``average_s`` > 0: the samples are the
    means over that time at the pulley's steady speed.  Keyed by pulley name: ``samples`` (the
    Dataset), ``steady`` (its :class:`~beltdrive.analytic.PulleyState`), ``spacing_deg`` and
    ``stick_arc_deg``.  None for a drive :func:`beltdrive.analytic.steady_state_from_drive` has no
    steady state for (not an open two-pulley drive with one speed and one torque, or gross
    slip)."""

    if needs_layout_solver(drive):  # grooves, a thickness, bearing damping: not the two-pulley theory's drive
        return None
    try:
        ss = steady_state_from_drive(drive)
    except (AnalyticError, KeyError, ValueError):
        return None
    length = drive.belt.natural_length_m or ss.natural_length_m
    n = drive.belt.elements
    gap = largest_point_gap(drive)
    out = {}
    for k, p in enumerate(drive.pulleys):
        ps = ss.pulleys[p.name]
        stretch = float(ps.evaluate(np.array([0.0]))["stretch"][0])
        spacing = gap * length / n * stretch / ps.radius_m
        out[p.name] = {"samples": ideal_contact_samples(ps, spacing, release, phases, length / n, n,
                                                        abs(ps.omega_rad_s) * average_s, pulley_index=k),
                       "steady": ps, "spacing_deg": float(np.degrees(spacing)),
                       "stick_arc_deg": float(np.degrees(ps.stick_arc_rad))}
    return out


def ideal_average_s(samples: dict) -> float:
    """The averaging time [s] of an ideal contact's samples of the kind ``samples``
    (:func:`contact_force_samples`): the output interval for interval means over more than one
    step, else 0 (forces at the sample)."""
    return samples["interval_s"] if samples["kind"] == "interval_mean" and samples["steps"] > 1 else 0.0


def ideal_stick_friction_scatter(drive: Drive, release: float = 1.0, phases: int = 400, average_s: float = 0.0,
                                 **kwargs) -> dict[str, dict] | None:
    """:func:`stick_friction_scatter` (``kwargs``: its bin options) of the ideal point contact of
    :func:`ideal_contact_of` on each pulley of ``drive``: what the issue-13 measure gives when the
    contact carries creep theory's forces exactly, so that only the discretisation of the
    stick/slip boundary is left (docs/stick_zone_friction.md, item 16).  Keyed by pulley name; each also
    with ``spacing_deg`` and ``stick_arc_deg``.  None where :func:`ideal_contact_of` is."""
    ideal = ideal_contact_of(drive, release, phases, average_s)
    if ideal is None:
        return None
    out = {}
    for k, p in enumerate(drive.pulleys):
        sc = stick_friction_scatter(ideal[p.name]["samples"], k, (0.0, float(phases)), drive=drive, **kwargs)
        sc.update({"spacing_deg": ideal[p.name]["spacing_deg"], "stick_arc_deg": ideal[p.name]["stick_arc_deg"]})
        out[p.name] = sc
    return out


#: spacings before a slip onset at which :func:`slip_onsets` gives r (``r_profile``)
RISE_GRID = np.round(np.arange(0.0, 2.0 + 1e-9, 0.05), 2)


def slip_onsets(ds, pulley_index: int, friction: float, lo_deg: float = STICK_ZONE_START_DEG,
                hi_deg: float = 360.0, min_stick_spacings: float = 2.0, drive: Drive | None = None) -> dict:
    """How the sticking points' friction rises before they start to slide on one pulley.

    An onset is a sample where a contact point that stuck (``contact_set`` 3) at the sample
    before, on the same pulley, no longer sticks, with its wrap angle in ``[lo_deg, hi_deg)``
    and after a stuck stretch of at least ``min_stick_spacings`` point spacings (shorter
    stretches are the re-sticking of the slip zone).  Along the stretch, r = |f_T| / (mu f_N)
    (``friction`` mu) is the share of the friction cone the point uses.  Per onset: the wrap
    angle of its last sticking sample (``onset_deg``), r there (``r_last``), the wrap angle
    over which r stayed at or above 0.1 and 0.5 before the onset, in point spacings
    (``rise_from_0_1``, ``rise_from_0_5``), the mean of r squared over the last point
    spacing (``r2_last_spacing``, 1/3 for a linear rise from 0 to mu f_N), and r at
    ``RISE_GRID`` spacings before the onset (``r_profile``, linear between samples).
    ``point_spacing_deg`` as :func:`stick_friction_scatter` gives it, at the mean f_N of the last
    sticking samples.

    Where the contact is exact Coulomb friction, a point only starts to slide once its friction
    reaches mu f_N; the rise takes about one point spacing of travel (docs/stick_zone_friction.md,
    item 13).  The output must be sampled finely against the spacing (the
    1 ms of the paper's runs is 3.4 deg of wrap at 60 rad/s): see ``benchmarks/stick_rise.py``.
    Empty lists (and ``point_spacing_deg`` None) where no onset is found.
    """
    ang = np.degrees(ds["contact_wrap_angle_rad"].values)
    on = ds["contact_pulley"].values == pulley_index
    stick = (ds["contact_set"].values == SET_STICKING) & on
    fT, fN = ds["f_T_N_m"].values, ds["f_N_N_m"].values
    r = np.abs(fT) / (friction * np.where(fN > 0, fN, np.inf))
    stretches = []
    for i, j in zip(*np.nonzero(stick[:-1] & on[1:] & ~stick[1:])):
        if not lo_deg <= ang[i + 1, j] < hi_deg:
            continue
        k = i
        while k > 0 and stick[k - 1, j]:
            k -= 1
        stretches.append((j, k, i))
    out = {"point_spacing_deg": None, "onset_deg": [], "r_last": [], "rise_from_0_1": [],
           "rise_from_0_5": [], "r2_last_spacing": [], "r_profile": []}
    if not stretches:
        return out
    f_end = float(np.mean([fN[i, j] for j, _, i in stretches]))
    spacing = _point_spacing_deg(ds, pulley_index, f_end, drive)
    if spacing is None:
        return out
    out["point_spacing_deg"] = spacing
    for j, k, i in stretches:
        a, rr = ang[k:i + 1, j], r[k:i + 1, j]
        if a[-1] - a[0] < min_stick_spacings * spacing:
            continue
        s = (a[-1] - a) / spacing  # spacings before the onset
        out["onset_deg"].append(float(a[-1]))
        out["r_last"].append(float(rr[-1]))
        for level, key in ((0.1, "rise_from_0_1"), (0.5, "rise_from_0_5")):
            below = np.nonzero(rr < level)[0]
            first = below[-1] + 1 if below.size else 0
            out[key].append(float(s[first]) if first < s.size else 0.0)
        out["r_profile"].append(np.interp(RISE_GRID, s[::-1], rr[::-1]).tolist())
        last = s <= 1.0
        x, y = s[last][::-1], rr[last][::-1] ** 2
        # the samples cover [s_min, s_max] of the last spacing; r^2 is held at the ends
        out["r2_last_spacing"].append(float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)) + y[0] * x[0]
                                              + y[-1] * (1.0 - x[-1])))
    return out


def _stick_fraction_on_grid(ds, pulley_index: int, window: tuple[float, float], width_deg: float,
                            offset_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Bin edges [deg] of width ``width_deg`` on the grid through ``offset_deg``, covering the
    pulley's contact samples of ``window``, and the sticking fraction of each bin (0 where empty)."""
    sel = ds.sel(time=slice(window[0], window[1]))
    on = sel["contact_pulley"].values == pulley_index
    ang = np.degrees(sel["contact_wrap_angle_rad"].values[on])
    if ang.size == 0:
        return np.zeros(0), np.zeros(0)
    stick = sel["contact_set"].values[on] == SET_STICKING
    lo = offset_deg + width_deg * np.floor((ang.min() - offset_deg) / width_deg)
    n = int(np.ceil((ang.max() - lo) / width_deg + 1e-12)) or 1
    edges = lo + width_deg * np.arange(n + 1)
    k, count = _bin_index(ang, edges)
    return edges, np.bincount(k, weights=stick, minlength=n) / np.maximum(count, 1)


def _point_spacing_deg(ds, pulley_index: int, f_N: float, drive: Drive | None = None) -> float | None:
    """Largest wrap angle [deg] between two neighbouring points of ``contact.points`` of a belt
    wrapped at the tension ``f_N R`` (``f_N`` [N/m]) around pulley ``pulley_index``; None
    without the drive or the recorded belt points."""
    if drive is None and "drive_json" in ds.attrs:
        drive = _drive_of(ds)
    if drive is None or "bp_x_m" not in ds.variables or ds["bp_x_m"].size < 2 or f_N <= 0:
        return None
    R = drive.centreline_radius_m(drive.pulleys[pulley_index])
    EA = drive.belt.youngs_modulus_Pa * drive.belt.area_m2
    x = np.asarray(ds["bp_x_m"].values, dtype=float)
    L = float(x[1] - x[0]) * x.size / drive.belt.elements  # natural element length (uniform points)
    return float(np.degrees(largest_point_gap(drive) * L * stretch_from_tension(EA, f_N * R) / R))


def largest_point_gap(drive: Drive) -> float:
    """The largest distance between two neighbouring points of ``contact.points`` along the
    belt, as a fraction of the element length (1/2 for the paper's 1/4, 3/4)."""
    pts = np.sort(np.mod(np.asarray(drive.contact.points, dtype=float), 1.0))
    return float(np.max(np.diff(np.r_[pts, pts[0] + 1.0]))) if pts.size else 1.0


def span_tension_lines(ds, window: tuple[float, float], n_lines: int = 1) -> list[dict]:
    """The vibration of each free span (running order) over ``window`` [s]: the standard deviation
    of the axial force at its middle (``span_tension_N``) [N] and its ``n_lines`` strongest lines,
    ``(frequency [Hz], amplitude [N])``, from a Hann-windowed FFT with the amplitude corrected for
    the window (local maxima of the spectrum, strongest first); ``nyquist_Hz``, half the sampling
    rate: a line above it shows at an aliased frequency.  An empty list without spans or with
    fewer than 8 samples in the window.

    On the paper's drive the lines are the spans' transverse modes (the slack span's third at
    336 Hz, the tight span's second at 374 Hz with RK4 at 40 elements: the moving string's
    frequencies, independent of the axial stiffness), which move the mid-span axial force at
    their own frequency; the stick zones keep part of that ringing (docs/stick_zone_friction.md,
    item 6; ``benchmarks/span_transverse.py`` measures the transverse motion).
    """
    if "span_tension_N" not in ds:
        return []
    sel = ds.sel(time=slice(window[0], window[1]))
    t = sel["time"].values
    if t.size < 8:
        return []
    T = sel["span_tension_N"].values
    nyquist = 0.5 / float(np.median(np.diff(t)))
    return [{"std_N": float(T[:, s].std()), "nyquist_Hz": nyquist, "lines": tension_lines(t, T[:, s], n_lines)}
            for s in range(T.shape[1])]


def tension_lines(t: np.ndarray, T: np.ndarray, n_lines: int = 1) -> list[tuple[float, float]]:
    """The ``n_lines`` strongest lines ``(frequency [Hz], amplitude [N])`` of the signal ``T`` [N]
    sampled at the (uniform) times ``t`` [s]: Hann-windowed FFT of ``T`` minus its mean, the
    amplitude corrected for the window, local maxima of the spectrum only, strongest first."""
    x = np.asarray(T, dtype=float) - np.mean(T)
    w = np.hanning(x.size)
    A = 2.0 * np.abs(np.fft.rfft(x * w)) / w.sum()
    f = np.fft.rfftfreq(x.size, float(np.median(np.diff(t))))
    peaks = [i for i in range(1, A.size - 1) if A[i] >= A[i - 1] and A[i] >= A[i + 1]]
    peaks.sort(key=lambda i: -A[i])
    return [(float(f[i]), float(A[i])) for i in peaks[:n_lines]]


def string_modes(T: float, lam: float, rhoA: float, EI: float, l: float, v: float, n_max: int = 4) -> list[float]:
    """Natural frequencies [Hz] of the first ``n_max`` transverse modes of a moving string with
    bending stiffness, pinned at both ends:
    ``f_n = n (c^2 - v^2) / (2 l c) sqrt(1 + EI (n pi / l)^2 / T)``, ``c = sqrt(T lam / rhoA)``
    (tension T [N], stretch lam, mass per unstretched length rhoA [kg/m], bending stiffness EI
    [N m^2], length l [m], belt speed v [m/s])."""
    c = math.sqrt(T * lam / rhoA)
    return [n * (c * c - v * v) / (2.0 * l * c) * math.sqrt(1.0 + EI * (n * math.pi / l) ** 2 / T)
            for n in range(1, n_max + 1)]


def folded_frequency(f_Hz: float, sampling_Hz: float) -> float:
    """The frequency [Hz] at which a line at ``f_Hz`` shows in samples taken at ``sampling_Hz``:
    ``f_Hz`` folded into [0, sampling_Hz / 2] (aliasing)."""
    r = math.fmod(abs(f_Hz), sampling_Hz)
    return min(r, sampling_Hz - r)


def folded_string_modes(line_Hz: float, modes_Hz, nyquist_Hz: float, rel_tol: float = 0.03) -> list[tuple[int, float, float]]:
    """The string modes above the Nyquist frequency ``nyquist_Hz`` of the output whose folded
    frequency (:func:`folded_frequency`) lies within ``rel_tol`` of a measured ``line_Hz``:
    ``(n, mode [Hz], folded [Hz])`` for each, n counted from 1.  A line that matches one may be
    that mode seen through too coarse a sampling (a shorter ``solver.output_interval_s`` tells)."""
    fs = 2.0 * nyquist_Hz
    out = []
    for n, f in enumerate(modes_Hz, start=1):
        if f > nyquist_Hz:
            g = folded_frequency(f, fs)
            if abs(g - line_Hz) <= rel_tol * max(line_Hz, 1e-12):
                out.append((n, float(f), g))
    return out


def span_displacements(nodes: np.ndarray, mesh, start, end, stations=SPAN_STATIONS,
                       per_element: int = 40) -> np.ndarray:
    """Transverse displacement [m] of the belt at ``stations`` (fractions) of the straight line
    ``start``-``end`` [m], normal to it (positive to its left), for each time of ``nodes`` (time,
    node, [x, y, dx/dX, dy/dX]) of the belt ``mesh`` (``nodes_to_elements``, ``element.L``): its
    centre line (:func:`beltdrive.element.centre_line`, ``per_element`` steps per element)
    interpolated along the line; NaN where the belt does not pass."""
    from .element import centre_line

    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    l = float(np.linalg.norm(end - start))
    e = (end - start) / l
    nrm = np.array([-e[1], e[0]])
    at = np.asarray(stations, dtype=float) * l
    out = np.full((nodes.shape[0], at.size), np.nan)
    for k in range(nodes.shape[0]):
        d = centre_line(mesh.nodes_to_elements(nodes[k]), mesh.element.L, per_element).reshape(-1, 2) - start
        u = d @ e
        w = d @ nrm
        m = (u > -0.05 * l) & (u < 1.05 * l) & (np.abs(w) < 0.1 * l)
        if np.count_nonzero(m) < 2:
            continue
        o = np.argsort(u[m])
        out[k] = np.interp(at, u[m][o], w[m][o], left=np.nan, right=np.nan)
    return out


def span_transverse_lines(ds, drive: Drive, window: tuple[float, float], n_lines: int = 1,
                          system=None) -> list[dict]:
    """The transverse vibration of each free span (running order) over ``window`` [s], from the
    output nodes (``nodes``): at each of ``SPAN_STATIONS`` the standard deviation [m] of the
    displacement normal to the span's initial tangent line (:func:`span_displacements`) and its
    ``n_lines`` strongest lines ``(frequency [Hz], amplitude [m])`` (:func:`tension_lines`);
    ``string_modes_Hz``, the first four modes of the moving string at the span's mean mid-span
    tension and the surface speed of the pulley it runs onto (:func:`string_modes`). The spans and
    the mesh are the compiled drive's (``system``, default :func:`beltdrive.engine.build.build` of
    ``drive``); moving or eccentric pulley centres are not followed. An empty list without nodes,
    spans or 8 samples.

    On the paper's drive the spans' lines are these modes (docs/stick_zone_friction.md,
    item 8)."""
    if "nodes" not in ds or "span_tension_N" not in ds:
        return []
    sel = ds.sel(time=slice(window[0], window[1]))
    t = sel["time"].values
    if t.size < 8:
        return []
    if system is None:
        from .engine.build import build

        system = build(drive)
    if not system.path.spans:
        return []
    b = drive.belt
    EA = b.youngs_modulus_Pa * b.area_m2
    route = b.route or [p.name for p in drive.pulleys]
    by_name = {p.name: p for p in drive.pulleys}
    pulley_names = [str(x) for x in sel["pulley"].values]
    nodes = sel["nodes"].values
    T_all = sel["span_tension_N"].values
    out = []
    for i, sp in enumerate(system.path.spans):
        T = float(np.mean(T_all[:, i]))
        to = by_name[route[sp.to_pulley]]
        v = float(np.mean(np.abs(sel["omega_rad_s"].values[:, pulley_names.index(to.name)]))) \
            * drive.centreline_radius_m(to)
        modes = (string_modes(T, stretch_from_tension(EA, T), b.density_kg_m3 * b.area_m2,
                              b.youngs_modulus_Pa * b.inertia_m4, float(sp.length), v) if T > 0 else [])
        w = span_displacements(nodes, system.mesh, sp.start, sp.end)
        stations = []
        for k, frac in enumerate(SPAN_STATIONS):
            ws = w[:, k]
            if np.isnan(ws).any():
                stations.append({"fraction": frac, "std_m": float("nan"), "lines": []})
                continue
            ws = ws - ws.mean()
            stations.append({"fraction": frac, "std_m": float(ws.std()), "lines": tension_lines(t, ws, n_lines)})
        out.append({"stations": stations, "string_modes_Hz": modes})
    return out


def span_transverse_or_none(ds, drive: Drive, window: tuple[float, float], n_spans: int, system=None) -> list:
    """:func:`span_transverse_lines` for ``n_spans`` spans, None for each where the run has no
    nodes, too few samples or a layout the measure does not cover (the callers, ``report`` and
    the summary of a finished run, must not fail on it)."""
    try:
        found = span_transverse_lines(ds, drive, window, system=system)
    except (ValueError, KeyError, IndexError):
        found = []
    return found if len(found) == n_spans else [None] * n_spans


def strongest_transverse_line(tr: dict | None):
    """``(station, (frequency [Hz], amplitude [m]))`` of the strongest line of any station of one
    span's :func:`span_transverse_lines` entry; None without lines."""
    st = [x for x in tr["stations"] if x["lines"]] if tr else []
    if not st:
        return None
    big = max(st, key=lambda x: x["lines"][0][1])
    return big, big["lines"][0]


def contact_force_samples(ds, drive: Drive) -> dict:
    """What a sample's contact forces are (:attr:`beltdrive.model.Drive.contact_force_kind`):
    ``{"kind": "interval_mean", "interval_s", "steps"}``, their mean over the output interval
    (Moreau-Jean's default: its impulses; RK4 with ``output.contact_forces = "interval_mean"``:
    its weighted stage forces; ``interval_s`` the median time between samples, ``steps`` of the
    integrator), ``{"kind": "last_step", "step_s"}`` (Moreau-Jean's last step) or ``{"kind":
    "at_sample"}`` (RK4's default: the forces of the sampled state).  The results file says
    which (attribute ``contact_force_kind``); a file written before it had the attribute holds
    RK4's forces at the sample and Moreau-Jean's of its ``output.contact_forces``.  The stick
    zone's last point spacing, where a sticking point's friction rises to mu f_N within a
    fraction of a millisecond, is smoothed by the interval mean (docs/stick_zone_friction.md,
    item 13)."""
    kind = ds.attrs.get("contact_force_kind")
    if kind is None:  # a file of before 2026-12-24: its RK4 drive_json says "interval_mean", the old default
        kind = drive.contact_force_kind if drive.solver.integrator == "moreau_jean" else "at_sample"
    if kind == "at_sample":
        return {"kind": "at_sample"}
    if kind == "last_step":
        return {"kind": "last_step", "step_s": drive.solver.step_s}
    t = np.asarray(ds["time"].values, dtype=float)
    dt = float(f"{np.median(np.diff(t)):.12g}") if t.size > 1 else drive.solver.output_interval_s  # no round-off digits
    return {"kind": "interval_mean", "interval_s": dt, "steps": max(1, int(round(dt / drive.solver.step_s)))}


def _drive_of(ds):
    return parse_drive(json.loads(ds.attrs["drive_json"]))


def runs_against_route(drive: Drive, summary: dict) -> dict | None:
    """``{"pulley", "omega_rad_s"}`` of the speed-driven pulley where it turns the belt against its
    route over the window (clockwise on an inner wrap, counterclockwise on a back wrap; the route
    goes counterclockwise around the layout), else None.  The contact's wrap angles and f_T of
    ``results.nc`` are along the route: such a run has them from where the belt leaves each
    pulley (:func:`in_running_direction` turns them into the running direction)."""
    for p in drive.pulleys:
        if p.drive.kind == "speed":
            om = (summary.get("pulleys", {}).get(p.name) or {}).get("omega_mean_rad_s") or 0.0
            return {"pulley": p.name, "omega_rad_s": om} if om * p.side < 0.0 else None
    return None


def in_running_direction(ds, drive: Drive, against: dict | None):
    """``ds`` itself where the belt runs along its route (``against`` None, as
    :func:`runs_against_route` gives it); else a copy whose contact variables are measured in the
    running direction, as those of a run along its route are: each point's wrap angle from where
    the belt arrives (the pulley's wrap angle on the initial path less its angle along the route)
    and the tangential quantities ``f_T_N_m``, ``lambda_T_N`` and ``gT_dot_m_s`` with their signs
    turned.  The zones, the stick-zone friction and the figures over the wrap then read the same
    whichever way the belt runs."""
    if against is None or "contact_wrap_angle_rad" not in ds:
        return ds
    from .engine.build import belt_path_of

    path = belt_path_of(drive)
    by_name = dict(zip(path.names, (a.wrap for a in path.arcs)))
    wrap = np.array([by_name.get(p.name, np.nan) for p in drive.pulleys], dtype=float)
    pulley = ds["contact_pulley"].values
    own = np.where(pulley >= 0, wrap[np.clip(pulley, 0, None)], np.nan)
    out = ds.copy()
    out["contact_wrap_angle_rad"] = ds["contact_wrap_angle_rad"].copy(data=own - ds["contact_wrap_angle_rad"].values)
    for var in ("f_T_N_m", "lambda_T_N", "gT_dot_m_s"):
        if var in ds:
            out[var] = -ds[var]
    return out


def steady_report(out_dir: str | Path, drive_file: str | Path | None = None) -> dict:
    """Verification numbers of a run written by ``beltdrive run``: a two-pulley drive's tensions
    and speed loss against creep theory; any other layout (or a drive with a tensioner), the
    checks of :func:`beltdrive.layout_checks.steady_checks` from ``summary.json`` (``layout_checks``).

    The drive is read from the results file (``drive_json`` attribute) unless
    ``drive_file`` is given.
    """
    import xarray as xr

    out = Path(out_dir)
    summary = json.loads((out / "summary.json").read_text())
    with xr.open_dataset(out / "results.nc") as ds:
        ds = ds.load()
    run_drive = parse_drive(json.loads(ds.attrs["drive_json"]))
    if drive_file is not None:
        from .model import load_drive

        drive = load_drive(drive_file)
    else:
        drive = run_drive
    window = tuple(summary["window_s"])
    pul = drive.pulleys
    names = [p.name for p in pul]
    EA = drive.belt.youngs_modulus_Pa * drive.belt.area_m2
    rep: dict = {"drive": drive.name, "window_s": list(window), "status": summary["status"],
                 "contact": summary.get("contact"), "performance": summary["performance"]}
    # a drive file given instead of the run's own that describes another drive (name aside)
    rep["drive_file_differs"] = (drive.model_dump(exclude={"name"}) != run_drive.model_dump(exclude={"name"}))
    spans = summary.get("spans", [])
    speed = [i for i, p in enumerate(pul) if p.drive.kind == "speed"]
    against = runs_against_route(drive, summary)
    rep["runs_against_route"] = against
    ds = in_running_direction(ds, drive, against)
    if len(pul) == 2 and len(speed) == 1 and len(spans) == 2:
        a = speed[0]
        b = 1 - a
        om = {n: summary["pulleys"][n]["omega_mean_rad_s"] for n in names}
        tq = {n: summary["pulleys"][n]["torque_mean_Nm"] for n in names}
        # span arriving at each pulley (in the running direction: the route's other span where the
        # belt runs against it)
        arriving = {(s["from"] if against else s["to"]): s["tension_mean_N"] for s in spans}
        T_arr_a, T_arr_b = arriving[names[a]], arriving[names[b]]
        tight, slack = max(T_arr_a, T_arr_b), min(T_arr_a, T_arr_b)
        # the centreline's radii (radius_m + thickness_m / 2): the run's speed loss uses them too
        Ra, Rb = drive.centreline_radius_m(pul[a]), drive.centreline_radius_m(pul[b])
        lam_a, lam_b = stretch_from_tension(EA, T_arr_a), stretch_from_tension(EA, T_arr_b)
        om_b_kin = om[names[a]] * Ra / Rb * lam_b / lam_a
        om_b_lin = om[names[a]] * Ra / Rb * (1 + T_arr_b / EA) / (1 + T_arr_a / EA)
        loss = summary.get("speed_loss_rad_s")
        loss_kin = om[names[a]] * Ra / Rb - om_b_kin
        loss_lin = om[names[a]] * Ra / Rb - om_b_lin
        prof = drive.pulleys[b].drive.profile  # None: a free driven pulley (no load)
        load = abs(final_value(prof)) if prof is not None else 0.0
        # the drift of the speed loss over the window (second half's mean minus the first's)
        da, db = (summary["pulleys"][n].get("omega_window_drift_rad_s") for n in (names[a], names[b]))
        loss_drift = da * Ra / Rb - db if da is not None and db is not None else None
        # the same kinematics with the belt's bending stiffness (the layout theory's wrap force
        # N = S - 3 lam^3 EI / (2 R^2) on each stick arc; beltdrive.layout_checks), which the
        # two-pulley theory leaves out: it matters where the radii differ and the belt is stiff
        try:
            loss_bend = steady_checks(drive, summary)["speeds"][0]["speed_loss_creep_rad_s"] \
                if drive.belt.inertia_m4 > 0.0 and not against else None
        except (AnalyticError, KeyError, ValueError):  # no steady state of the layout theory
            loss_bend = None
        # creep theory's word on the load: beyond the belt's torque capacity the drive slips grossly
        # (beltdrive analytic's theory: the layout theory where the two-pulley one leaves something
        # out, groove angles, a thickness, bearing damping)
        try:
            steady_state_of(drive)
        except GrossSlip as exc:
            rep["gross_slip"] = {"required_Nm": exc.required_Nm, "capacity_Nm": exc.capacity_Nm, "pulley": exc.pulley,
                                 "slack_span": getattr(exc, "span", None)}
        except (AnalyticError, KeyError, ValueError):
            pass
        rep.update({
            "speed_loss_creep_bending_rad_s": loss_bend,
            "speed_loss_window_drift_rad_s": loss_drift,
            "window_steady": window_steady(loss_drift, loss_kin, om[names[b]]),
            "driver": names[a], "driven": names[b],
            "driver_torque_mean_Nm": tq[names[a]],
            # the speed-driven pulley absorbs power: a motor on the torque-driven one drives the belt
            "driver_brakes": bool(tq[names[a]] * om[names[a]] < 0.0),
            "driven_load_Nm": load,
            "tight_N": tight, "slack_N": slack,
            "tension_difference_N": tight - slack,
            "expected_difference_N": load / Rb if load else None,
            # the belt's momentum flux: its mass flow (rho A om_a R_a / lam_a, the arriving belt
            # sticking to the driver) times the speed change between the spans (om_a R_a - om_b R_b);
            # the pulleys' torque balance is R [(T_t - mdot v_t) - (T_s - mdot v_s)]
            "momentum_flux_difference_N": (drive.belt.density_kg_m3 * drive.belt.area_m2 * om[names[a]] * Ra / lam_a
                                           * (om[names[a]] * Ra - om[names[b]] * Rb)),
            "speed_loss_rad_s": loss,
            "speed_loss_creep_kinematics_rad_s": loss_kin,
            "speed_loss_creep_small_strain_rad_s": loss_lin,
        })
    rep["max_penetration_m"] = (summary.get("contact") or {}).get("max_penetration_m")
    # every pulley's and span's window means (printed where no check above prints them)
    rep["pulley_means"] = {n: {k: (summary["pulleys"].get(n) or {}).get(k) for k in ("omega_mean_rad_s", "torque_mean_Nm")}
                           for n in names}
    rep["span_means"] = [{"from": sp["from"], "to": sp["to"], "tension_mean_N": sp.get("tension_mean_N")} for sp in spans]
    layout = spans and (len(pul) != 2 or summary.get("tensioners")) and len(speed) == 1 and summary["status"] == "ok"
    if layout and against:
        rep["layout_checks_error"] = ("the belt runs against its route, which the layout theory's spans follow; "
                                      "mirror the layout to check it")
    elif layout:
        # any other layout: the steady-state checks against creep theory (beltdrive analytic)
        try:
            rep["layout_checks"] = steady_checks(drive, summary)
        except (AnalyticError, KeyError, ValueError) as exc:  # no analytic steady state for it
            rep["layout_checks_error"] = str(exc)
    # what the mesh leaves unresolved on each wrap (beltdrive.mesh_check; printed by run as well)
    rep["mesh_warnings"] = mesh_warnings(drive)
    zones = {}
    scatter = {}
    rep["window_penetration"] = {}
    rep["has_contact"] = "contact_pulley" in ds  # contact.enabled = false: no contact variables
    for k, name in enumerate(names if rep["has_contact"] else []):
        z = zones_along_wrap(ds, k, window)
        zones[name] = z["zones"]
        rep["window_penetration"][name] = window_penetration(ds, k, window)
        scatter[name] = stick_friction_scatter(ds, k, window)
        # the same on 1 deg bins: how much of the stick->slip rise the report's bins keep (item 11)
        scatter[name]["ratio_1deg_bins"] = stick_friction_scatter(ds, k, window, bin_deg=1.0)["ratio"]
    # the same measure of an ideal point contact on this mesh, its samples of the run's kind
    # (Moreau-Jean's interval means: the mean over the interval): the floor the discretisation of
    # the stick/slip boundary leaves (item 16); only where creep theory has the drive's steady state
    cfs = contact_force_samples(ds, drive) if rep["has_contact"] else None
    average = ideal_average_s(cfs) if cfs is not None else 0.0
    ideal = ideal_stick_friction_scatter(drive, average_s=average) if "driver" in rep and cfs is not None else None
    for name in scatter:
        scatter[name]["ideal_ratio"] = ideal[name]["ratio"] if ideal else None
        scatter[name]["ideal_average_s"] = average
    rep["zones"] = zones
    # the pulleys whose wrap held no sticking sample in the window: the belt slides over all of it
    rep["sliding_whole_wrap"] = [n for n, zs in zones.items() if zs and not any(z[0] == "stick" for z in zs)]
    rep["stick_friction_scatter"] = scatter
    rep["contact_force_samples"] = cfs
    rep["integrator"] = drive.solver.integrator
    vib = span_tension_lines(ds, window)
    if vib and len(vib) == len(spans):
        rep["span_vibration"] = [{"from": sp["from"], "to": sp["to"], **ln} for sp, ln in zip(spans, vib)]
        for sv, tr in zip(rep["span_vibration"], span_transverse_or_none(ds, drive, window, len(vib))):
            if tr is not None:
                sv["transverse"] = tr
    from .energy import energy_balance

    r = max(summary.get("resumed_from_t_s") or [], default=None)  # the energy sums restart at each resume
    eb = {"run": energy_balance(ds, resumed_at=r), "window": energy_balance(ds, window, resumed_at=r)}
    if eb["run"] is not None:  # a run whose samples carry the energy flows (Moreau-Jean)
        rep["energy_balance"] = eb
    return rep


def place_means_line(places, means) -> str:
    """The report's line of the core zone's mean friction by place in the element (``places``
    x/L, ``means`` [N/m], None where a place has no sample); with two places it splits them into
    the couple, half their difference, and their mean (docs/stick_zone_friction.md, item 14)."""
    fmt = lambda v: "-" if v is None else f"{v:+.4g}"  # noqa: E731
    why = "the places' differences: a couple frozen where the points landed"
    if len(means) == 2 and None not in means:
        why = (f"a couple of +-{abs(means[0] - means[1]) / 2:.3g} N/m about {(means[0] + means[1]) / 2:+.3g} N/m, "
               "frozen where the points landed")
    return ("    mean f_T there by place in the element (x/L " + " / ".join(f"{x:g}" for x in places) + "): "
            + " / ".join(fmt(v) for v in means) + f" N/m ({why}; docs/stick_zone_friction.md, item 14)")


def format_report(rep: dict) -> str:
    """Human-readable text of :func:`steady_report`."""
    lines = [f"steady-state report: {rep['drive']}  (window {rep['window_s'][0]:g}-{rep['window_s'][1]:g} s, "
             f"status {rep['status']})"]

    def row(label, value, unit="", fmt="{:.6g}"):
        lines.append(f"  {label:<44} {fmt.format(value) if value is not None else '-':>14} {unit}")

    if rep.get("drive_file_differs"):
        lines.append("  warning: the drive file given with --drive is not the drive this run simulated (results.nc "
                     "holds that one): the checks below compare the run with another drive")
    if rep.get("runs_against_route"):
        ag = rep["runs_against_route"]
        lines.append(f"  the belt runs against its route ({ag['pulley']} turns at {ag['omega_rad_s']:.6g} rad/s): the wrap "
                     "angles, zones and stick-zone numbers below are measured in the running direction, from where "
                     "the belt arrives on each pulley; creep kinematics takes the spans in the running direction")
    if "tight_N" in rep:
        if rep.get("driver_brakes"):
            lines.append(f"  note: the speed-driven pulley '{rep['driver']}' takes power out of the belt (a brake): the "
                         f"report calls it the driver and '{rep['driven']}' the driven pulley, so its torque and the "
                         "speed loss are negative (the belt runs from the torque-driven pulley)")
        row("driver torque (mean)", rep["driver_torque_mean_Nm"], "N m")
        row("tight span tension", rep["tight_N"], "N")
        row("slack span tension", rep["slack_N"], "N")
        row("tight - slack", rep["tension_difference_N"], "N")
        row("load torque / R_driven", rep["expected_difference_N"], "N")
        flux = rep.get("momentum_flux_difference_N")
        if rep["expected_difference_N"] is not None and flux is not None and abs(flux) > 1e-3 * rep["expected_difference_N"]:
            row("  + belt momentum flux mdot (v_tight - v_slack)", rep["expected_difference_N"] + flux, "N")
        row("speed loss (simulated)", rep["speed_loss_rad_s"], "rad/s")
        row("speed loss, creep kinematics, own tensions", rep["speed_loss_creep_kinematics_rad_s"], "rad/s")
        row("  same, small-strain (1+eps_s)/(1+eps_t)", rep["speed_loss_creep_small_strain_rad_s"], "rad/s")
        if rep.get("speed_loss_creep_bending_rad_s") is not None:
            row("  same, with bending stiffness (layout theory)", rep["speed_loss_creep_bending_rad_s"], "rad/s")
        if rep.get("speed_loss_window_drift_rad_s") is not None:
            row("speed loss drift (2nd - 1st half of window)", rep["speed_loss_window_drift_rad_s"], "rad/s")
            if rep.get("window_steady") is False:
                lines.append(f"  the window is not steady: the speed loss drifts between its halves by more than "
                             f"{100 * LIMITS['speed_loss']:g} % of creep kinematics' (summary.json: "
                             "omega_window_drift_rad_s); a longer run or a later output.window_s gives its steady value")
    row("max penetration (whole run, t = 0 included)", rep["max_penetration_m"], "m")
    c = rep.get("contact") or {}
    for key in ("lcp_solves", "lcp_failures", "lcp_retries", "lcp_regularised", "lemke_calls", "max_lcp_size",
                "max_lcp_residual"):
        if key in c:
            row(key, c[key])
    if c.get("gap_projections"):  # RK4 with solver.gap_projection_m
        row("gap_projections (RK4 steps projected)", c["gap_projections"])
        row("max_gap_projected_m (largest lift)", c.get("max_gap_projected_m"), "m")
    if c.get("gap_projections_refused"):
        row("gap_projections_refused (would move too far)", c["gap_projections_refused"])
    perf = rep["performance"]
    row("wall time", perf["wall_time_s"], "s")
    row("steps", perf["steps"])
    if "layout_checks" in rep:
        from .layout_checks import format_checks

        lines.extend("  " + ln for ln in format_checks(rep["layout_checks"]).splitlines())
    elif "layout_checks_error" in rep:
        lines.append(f"  steady-state checks: no analytic steady state ({rep['layout_checks_error']})")
    if "tight_N" not in rep and "layout_checks" not in rep:  # no check above printed them: the run's own means
        for name, m in (rep.get("pulley_means") or {}).items():
            row(f"{name}: speed (mean)", m["omega_mean_rad_s"], "rad/s")
            row(f"{name}: torque from outside (mean)", m["torque_mean_Nm"], "N m")
        for sp in rep.get("span_means") or []:
            row(f"span {sp['from']} -> {sp['to']} tension (mean)", sp["tension_mean_N"], "N")
    for ln in rep.get("mesh_warnings") or []:
        lines.append(f"  warning: {ln}")
    if rep.get("has_contact") is False:
        lines.append("  no contact (contact.enabled = false): no zones, penetration or contact forces")
    for name, zs in rep["zones"].items():
        txt = ", ".join(f"{z[0]} {angle_range(z[1], z[2])}" for z in zs) or "-"
        lines.append(f"  zones on {name:<35} {txt}")
    if rep.get("sliding_whole_wrap") or rep.get("gross_slip"):
        gs = rep.get("gross_slip")
        why = ""
        if gs and gs.get("slack_span"):
            why = f"the span {gs['slack_span']} goes slack under the loads (layout theory, beltdrive analytic)"
        elif gs:
            why = (f"the load {gs['required_Nm']:.4g} N m exceeds the belt's torque capacity {gs['capacity_Nm']:.4g} "
                   "N m (creep theory, beltdrive analytic)")
        where = (f"the belt slides over the whole wrap of {', '.join(rep['sliding_whole_wrap'])} in the window"
                 if rep.get("sliding_whole_wrap") else "")
        lines.append("  gross slip: " + "; ".join(x for x in (why, where) if x))
    # a depth below zero is a closed point above the surface (Moreau-Jean's points sit a fraction
    # of a micrometre above it)
    depth = lambda d: f"{1e6 * d:.3g} um" if d >= 0.0 else f"{-1e6 * d:.3g} um above the surface"  # noqa: E731
    for name, wp in rep.get("window_penetration", {}).items():
        if wp["samples"]:
            lines.append(f"  penetration on {name:<29} in the window, closed points: deepest {depth(wp['max_m'])}, "
                         f"1 % deeper than {depth(wp['p99_m'])}, median {depth(wp['median_m'])} "
                         f"({wp['samples']} samples)")
    cfs = rep.get("contact_force_samples")
    if cfs and cfs["kind"] == "interval_mean" and cfs["steps"] > 1:
        mj = rep.get("integrator") == "moreau_jean"
        other = "\"last_step\" records the last step's" if mj else "\"at_sample\" records the sampled state's"
        lines.append(f"  contact forces of the samples: means over each {1e3 * cfs['interval_s']:.4g} ms output interval "
                     f"({cfs['steps']} {'Moreau-Jean' if mj else 'RK4'} steps), which smooth the stick zone's end "
                     f"(docs/stick_zone_friction.md, item 13; output.contact_forces = {other})")
    for name, sc in rep.get("stick_friction_scatter", {}).items():
        if sc["samples"]:
            lines.append(f"  stick-zone friction on {name:<22} {sc['zone_deg'][0]:.0f}-{sc['zone_deg'][1]:.0f} deg: "
                         f"std {sc['std_N_m']:.4g} N/m, ratio to f_N {sc['ratio']:.4g} "
                         f"(mean f_N {sc['f_N_mean_N_m']:.4g} N/m, 5-95 % f_T "
                         f"[{sc['f_T_p05_N_m']:.4g}, {sc['f_T_p95_N_m']:.4g}] N/m, {sc['samples']} samples)")
            if sc.get("core_ratio") is not None:
                lines.append(f"    without the last point spacing ({sc['point_spacing_deg']:.1f} deg), "
                             f"{sc['core_zone_deg'][0]:.0f}-{sc['core_zone_deg'][1]:.0f} deg: std "
                             f"{sc['core_std_N_m']:.4g} N/m, ratio {sc['core_ratio']:.4g}")
            if sc.get("point_f_T_mean_N_m") and len(sc["point_x"]) > 1:
                lines.append(place_means_line(sc["point_x"], sc["point_f_T_mean_N_m"]))
            if sc.get("ratio_1deg_bins") is not None:
                lines.append(f"    with the zone's end found on 1 deg bins instead of 36 along the wrap: ratio "
                             f"{sc['ratio_1deg_bins']:.4g} (the bins decide how much of the stick->slip rise "
                             f"the zone keeps)")
        else:
            lines.append(f"  stick-zone friction on {name:<22} -")
        if sc.get("ideal_ratio") is not None:
            means = (f", its samples means over {1e3 * sc['ideal_average_s']:.4g} ms as the run's"
                     if sc.get("ideal_average_s") else "")
            lines.append(f"    an ideal point contact on this mesh (creep theory's steady forces at the contact points"
                         f"{means}): ratio {sc['ideal_ratio']:.4g} (the stick->slip boundary's discretisation; "
                         f"docs/stick_zone_friction.md, item 16)")
    for sv in rep.get("span_vibration", []):
        top = ", ".join(f"{fr:.4g} Hz {a:.3g} N" for fr, a in sv["lines"]) or "-"
        lines.append(f"  span {sv['from'] + ' -> ' + sv['to']:<24} tension std {sv['std_N']:.3g} N, strongest line "
                     f"{top} (resolved below {sv['nyquist_Hz']:.4g} Hz)")
        top = strongest_transverse_line(sv.get("transverse"))
        if top is not None:
            (big, (f, a)), tr = top, sv["transverse"]
            modes = ", ".join(f"{m:.4g}" for m in tr["string_modes_Hz"])
            stds = " / ".join(f"{x['std_m'] * 1e6:.0f}" for x in tr["stations"])
            lines.append(f"    transverse: std {stds} um at 1/4, 1/2, 3/4 of the span, strongest line {f:.4g} Hz "
                         f"{a * 1e6:.0f} um at {big['fraction']:g} of it; string modes {modes} Hz")
            for n, fm, g in folded_string_modes(f, tr["string_modes_Hz"], sv["nyquist_Hz"]):
                lines.append(f"    the {f:.4g} Hz line may be string mode {n} ({fm:.4g} Hz) folded to {g:.4g} Hz by "
                             f"the output's sampling (resolved below {sv['nyquist_Hz']:.4g} Hz; a shorter "
                             f"solver.output_interval_s tells)")
    if "energy_balance" in rep:
        from .energy import format_energy_balance

        for label, b in rep["energy_balance"].items():
            if b is not None:
                lines.extend("  " + ln for ln in format_energy_balance(b, f"({label})").splitlines())
    return "\n".join(lines)
