"""Stick zone of a belt on a turning pulley (issue 13).

A belt runs at constant speed around two pulleys turning at the same prescribed speed, with no
load: in the steady state the belt's strain is the same everywhere on the wraps, and creep theory
puts no friction anywhere.  The points wrapped on the pulley must stick, carry (almost) no
friction and stay on the pulley surface up to the penalty deformation.

With the stick condition referred to the pulley's surface point (``tangential_reference =
"surface"``, the law before issue 13) a point sticking at the gap g_N < 0 it brought from the
impact set turned at omega R/(R + g_N): neighbours at different gaps stretched the belt between
them steadily, and the friction of the stick zone fanned out along the wrap.  On this drive that
law gives a scatter ratio of 0.20 over 0.03-0.055 s (the new law 0.056), and its LCP fails at
0.058 s.  What remains with the new law (ratio 0.040 over 0.05-0.1 s) is the ringing of the start
from rest of the normal forces, frozen into the stick zone as the belt arrives.
"""

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine.constants import SET_STICKING
from beltdrive.simulation import simulate
from beltdrive.model import parse_drive
from beltdrive.report import contact_force_samples, friction_scatter_parts, ideal_stick_friction_scatter, slip_onsets, span_tension_lines, span_transverse_lines, stick_friction_scatter

OMEGA = 60.0  # rad/s
R = 0.08  # m


def _drive(contact=None):
    return parse_drive({
        "name": "free_running",
        "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
                 "inertia_m4": 2.08e-10, "elements": 20, "initial_tension_N": 300.0,
                 "initial_speed_m_s": OMEGA * R},
        "pulleys": [
            {"name": "driver", "center_m": [0.0, 0.0], "radius_m": R, "inertia_kg_m2": 0.02, "friction": 0.8,
             "drive": {"kind": "speed", "profile": {"type": "constant", "value": OMEGA}}},
            # the same prescribed speed: the belt transmits nothing (a free pulley would start at rest)
            {"name": "driven", "center_m": [0.25, 0.0], "radius_m": R, "inertia_kg_m2": 0.02, "friction": 0.8,
             "drive": {"kind": "speed", "profile": {"type": "constant", "value": OMEGA}}},
        ],
        "contact": {"model_step_s": 4e-6, **(contact or {})},
        "solver": {"step_s": 8e-6, "t_end_s": 0.1, "output_interval_s": 5e-4, "progress": False},
        "output": {"window_s": [0.05, 0.1]},
    })


@pytest.fixture(scope="module")
def run():
    out = simulate(_drive())
    assert out.success
    return out


def test_stick_zone_of_a_free_running_belt_carries_no_friction(run):
    ds = run.dataset()
    window = (0.05, 0.1)
    sc = stick_friction_scatter(ds, 0, window)
    # the stick zone reaches far along the wrap (no load: no slip zone is needed)
    assert sc["zone_deg"][1] > 150.0 and sc["samples"] > 200
    # friction within a few percent of the normal force: scatter within 5 %, mean within 1 %
    assert sc["ratio"] < 0.05
    assert abs(sc["f_T_mean_N_m"]) < 0.01 * sc["f_N_mean_N_m"]


def test_wrapped_points_lie_on_the_pulley_surface(run):
    """Every wrapped point past 30 deg sticks and lies on the surface within a few penalty depths:
    p dX / K_p is the static penalty deformation under the point's share dX of the belt at the
    contact pressure p = T/R; the impacts of the arrival add up to about 3 times that."""
    ds = run.dataset().sel(time=slice(0.05, 0.1))
    ang = np.degrees(ds["contact_wrap_angle_rad"].values)
    on = (ds["contact_pulley"].values == 0) & (ang >= 30.0)
    assert np.mean(ds["contact_set"].values[on] == SET_STICKING) > 0.95
    drive = run.system.drive
    p = float(np.mean(ds["f_N_N_m"].values[on]))
    dX = run.system.mesh.element.L / len(drive.contact.points)
    depth = p * dX / drive.contact.penalty_stiffness_N_m
    g = ds["gN_m"].values[on]
    assert np.all(g < 4.0 * depth) and np.all(g > -4.0 * depth)


def test_summary_carries_the_scatter_ratio(run):
    ratio = run.summary["pulleys"]["driver"]["stick_friction_scatter_ratio"]
    sc = stick_friction_scatter(run.dataset(), 0, (0.05, 0.1))
    assert ratio == pytest.approx(sc["ratio"], rel=1e-12)
    core = run.summary["pulleys"]["driver"]["stick_friction_scatter_core_ratio"]
    assert core == pytest.approx(sc["core_ratio"], rel=1e-12) and core <= ratio
    assert run.summary["pulleys"]["driven"]["stick_friction_scatter_ratio"] is not None
    assert run.summary["contact_force_samples"] == {"kind": "at_sample"}  # RK4: the forces at the sample
    means = run.summary["pulleys"]["driver"]["stick_friction_point_means_N_m"]
    assert means == pytest.approx(sc["point_f_T_mean_N_m"], rel=1e-12) and len(means) == 2
    # no ideal contact for two speed-driven pulleys: creep theory has no steady state for them
    assert run.summary["pulleys"]["driver"]["stick_friction_scatter_ideal_ratio"] is None
    # beside it, each span's vibration over the window (beltdrive.report.span_tension_lines)
    sv = span_tension_lines(run.dataset(), (0.05, 0.1))
    for sp, ln in zip(run.summary["spans"], sv, strict=True):
        assert sp["tension_std_N"] == pytest.approx(ln["std_N"], rel=1e-12)
        assert (sp["tension_line_Hz"], sp["tension_line_amplitude_N"]) == pytest.approx(ln["lines"][0], rel=1e-12)
    # and its transverse vibration (beltdrive.report.span_transverse_lines): the largest station
    # standard deviation and the strongest line of any station
    tr = span_transverse_lines(run.dataset(), _drive(), (0.05, 0.1))
    for sp, t in zip(run.summary["spans"], tr, strict=True):
        assert sp["transverse_std_m"] == pytest.approx(max(x["std_m"] for x in t["stations"]), rel=1e-12)
        top = max((x["lines"][0] for x in t["stations"]), key=lambda fa: fa[1])
        assert (sp["transverse_line_Hz"], sp["transverse_line_amplitude_m"]) == pytest.approx(top, rel=1e-12)
        assert 0 < sp["transverse_std_m"] < 1e-2  # a real, small vibration (m)


def _wrap_samples(time, ang_deg, sets, fN, fT):
    """Contact samples of one pulley (index 0) at fixed wrap angles [deg], as results.nc holds them."""
    import xarray as xr

    n_t = len(time)
    return xr.Dataset({
        "contact_pulley": (("time", "cp"), np.zeros((n_t, ang_deg.size), dtype=int)),
        "contact_wrap_angle_rad": (("time", "cp"), np.radians(ang_deg)[None, :].repeat(n_t, 0)),
        "contact_set": (("time", "cp"), sets),
        "f_N_N_m": (("time", "cp"), fN),
        "f_T_N_m": (("time", "cp"), fT),
        "gT_dot_m_s": (("time", "cp"), np.zeros((n_t, ang_deg.size))),
    }, coords={"time": time})


def test_scatter_metric_on_synthetic_samples():
    """Stick zone from 30 deg to the first bin where fewer than 90 % of the samples stick; only
    sticking samples of the window count; ratio = std(f_T) / mean(f_N) over them."""
    ang = np.arange(0.0, 180.5, 0.5)  # 361 points, 36 bins of 5 deg
    n_t = 5
    time = np.linspace(0.0, 0.4, n_t)
    sets = np.where(ang < 100.25, SET_STICKING, 2)[None, :].repeat(n_t, 0)
    sets[2, ang == 60.0] = 2  # one sliding sample inside the zone: not counted
    rng = np.random.default_rng(3)
    fT = rng.normal(0.0, 40.0, (n_t, ang.size))
    fT[:, ang < 30.0] = 5e3  # entry: outside the zone
    fT[:, ang > 100.25] = 8e3  # slip zone
    fT[2, ang == 60.0] = -9e3
    fN = np.full((n_t, ang.size), 1000.0)
    fN[:, ang < 40.0] = 2000.0
    fT[0] = 1e6  # outside the window
    ds = _wrap_samples(time, ang, sets, fN, fT)
    sc = stick_friction_scatter(ds, 0, (0.1, 0.4))
    assert sc["zone_deg"][0] == 30.0 and sc["zone_deg"][1] == pytest.approx(100.0, abs=1e-6)
    a = np.degrees(np.radians(ang))  # the angles as the results file holds them (radians)
    take = (a >= 30.0) & (a < sc["zone_deg"][1])
    assert take.sum() == 140  # 30.5 ... 100 (30.0 is 29.999... in radians and back)
    sel = np.zeros((n_t, ang.size), dtype=bool)
    sel[1:, take] = True
    sel[2, ang == 60.0] = False
    assert sc["samples"] == sel.sum()
    assert sc["std_N_m"] == pytest.approx(np.std(fT[sel]), rel=1e-12)
    assert sc["ratio"] == pytest.approx(np.std(fT[sel]) / np.mean(fN[sel]), rel=1e-12)
    assert sc["f_T_p05_N_m"] < 0.0 < sc["f_T_p95_N_m"]
    # no sticking sample: None
    assert stick_friction_scatter(ds.assign(contact_set=ds["contact_set"] * 0 + 2), 0, (0.1, 0.4))["ratio"] is None


def test_scatter_metric_on_an_explicit_bin_grid():
    """``bin_deg`` / ``bin_offset_deg`` end the zone on a grid of their own: at the lower edge of
    the first bin there where fewer than 90 % of the samples stick. A stick zone that ends at
    102 deg with the discrete stick->slip rise (friction 0 -> 0.8 f_N over its last 6 deg): a
    1 deg grid ends it at 102 deg and keeps the whole rise; 5 deg grids end it at 100, 101, 102,
    98 or 99 deg (offsets 0-4), and the ratio follows how much of the rise they keep."""
    ang = np.arange(0.0, 180.0, 0.25) + 0.125  # bin edges never fall on a sample
    n_t = 3
    time = np.linspace(0.0, 0.2, n_t)
    sets = np.where(ang < 102.0, SET_STICKING, 2)[None, :].repeat(n_t, 0)
    fN = np.full((n_t, ang.size), 1000.0)
    fT = np.where(ang < 96.0, 0.0, np.clip((ang - 96.0) / 6.0, 0.0, 1.0) * 800.0)[None, :].repeat(n_t, 0)
    ds = _wrap_samples(time, ang, sets, fN, fT)

    def direct(end):
        m = (ang >= 30.0) & (ang < end)
        return np.std(fT[:, m]) / 1000.0

    fine = stick_friction_scatter(ds, 0, (0.0, 0.2), bin_deg=1.0)
    assert fine["zone_deg"][1] == pytest.approx(102.0)
    assert fine["ratio"] == pytest.approx(direct(102.0), rel=1e-9)
    ends = {0.0: 100.0, 1.0: 101.0, 2.0: 102.0, 3.0: 98.0, 4.0: 99.0}
    for off, end in ends.items():
        sc = stick_friction_scatter(ds, 0, (0.0, 0.2), bin_deg=5.0, bin_offset_deg=off)
        assert sc["zone_deg"][1] == pytest.approx(end), off
        assert sc["ratio"] == pytest.approx(direct(end), rel=1e-9)
    # the rise's share: the whole rise (102) against its first third (98)
    assert direct(102.0) > 2.5 * direct(98.0)


def test_span_tension_lines_on_a_synthetic_signal():
    """The spans' vibration that ``beltdrive report`` prints: the strongest lines of the mid-span
    axial force over the window (Hann-windowed FFT, amplitude corrected for the window), its
    standard deviation and the Nyquist frequency of the samples."""
    import xarray as xr

    t = np.arange(0.0, 1.5, 1e-3)
    rng = np.random.default_rng(5)
    T0 = 300.0 + 5.0 * np.sin(2 * np.pi * 336.0 * t + 0.3) + 2.0 * np.sin(2 * np.pi * 188.0 * t) + rng.normal(0, 0.05, t.size)
    T1 = 850.0 + 7.0 * np.cos(2 * np.pi * 374.0 * t)
    T1[t < 1.0] += 50.0 * np.sin(2 * np.pi * 50.0 * t[t < 1.0])  # outside the window
    ds = xr.Dataset({"span_tension_N": (("time", "span"), np.stack([T0, T1], axis=1))}, coords={"time": t})
    sv = span_tension_lines(ds, (1.0, 1.5), n_lines=2)
    assert len(sv) == 2 and sv[0]["nyquist_Hz"] == pytest.approx(500.0)
    # whole periods on the 2 Hz bins of the 0.5 s window: exact but for the 0.05 N noise, whose
    # share of a Hann-windowed line amplitude is about 0.05 (3 / 500)^0.5 = 0.004 N
    (f1, a1), (f2, a2) = sv[0]["lines"]
    assert f1 == pytest.approx(336.0) and a1 == pytest.approx(5.0, abs=0.02)
    assert f2 == pytest.approx(188.0) and a2 == pytest.approx(2.0, abs=0.02)
    assert sv[0]["std_N"] == pytest.approx(np.sqrt((5.0**2 + 2.0**2) / 2), rel=0.005)
    assert sv[1]["lines"][0][0] == pytest.approx(374.0) and sv[1]["lines"][0][1] == pytest.approx(7.0, rel=1e-6)
    assert sv[1]["std_N"] == pytest.approx(7.0 / np.sqrt(2), rel=1e-9)  # the 50 Hz before the window left out
    assert span_tension_lines(ds, (1.0, 1.004)) == []  # too few samples
    assert span_tension_lines(ds.drop_vars("span_tension_N"), (1.0, 1.5)) == []


def test_core_scatter_leaves_out_the_last_point_spacing():
    """The diagnostic beside the ratio: the zone without its last contact-point spacing, where the
    friction of the last sticking points rises towards mu f_N.  The spacing is L/2 of the
    stretched belt (points 1/4, 3/4) over R: here a 1 m belt of 20 elements at the tension
    f_N R = 80 N (EA = 1e4 N), computed below from the force law T = EA lam (lam^2 - 1)/2."""
    drive = _drive()
    ang = np.arange(0.0, 180.5, 0.5)
    n_t = 4
    time = np.linspace(0.0, 0.3, n_t)
    R, EA, L = 0.08, 1e4, 0.05
    lam = max(r.real for r in np.roots([EA / 2, 0.0, -EA / 2, -1000.0 * R]) if abs(r.imag) < 1e-12)
    spacing = np.degrees(0.5 * L * lam / R)
    assert 17.5 < spacing < 18.5
    sets = np.where(ang < 100.25, SET_STICKING, 2)[None, :].repeat(n_t, 0)
    rng = np.random.default_rng(5)
    fT = rng.normal(0.0, 30.0, (n_t, ang.size))
    ramp = (ang >= 100.0 - spacing) & (ang < 100.25)
    fT[:, ramp] += 8e3 * (ang[ramp] - (100.0 - spacing)) / spacing  # the last point's rise
    fT[:, ang > 100.25] = 8e3
    fN = np.full((n_t, ang.size), 1000.0)
    ds = _wrap_samples(time, ang, sets, fN, fT).assign(bp_x_m=(("bp",), np.arange(20) * L))
    ds.attrs["drive_json"] = drive.model_dump_json()
    sc = stick_friction_scatter(ds, 0, (0.0, 0.3))
    assert sc["zone_deg"][1] == pytest.approx(100.0, abs=1e-6)
    assert sc["point_spacing_deg"] == pytest.approx(spacing, rel=1e-9)
    assert sc["core_zone_deg"] == pytest.approx([30.0, 100.0 - spacing], rel=1e-9)
    core = (np.degrees(np.radians(ang)) >= 30.0) & (np.degrees(np.radians(ang)) < 100.0 - spacing)
    assert sc["core_std_N_m"] == pytest.approx(np.std(fT[:, core]), rel=1e-12)
    assert sc["core_ratio"] == pytest.approx(np.std(fT[:, core]) / 1000.0, rel=1e-12)
    assert sc["core_ratio"] < 0.04 < 0.5 < sc["ratio"]  # the rise dominates the ratio, not the core
    # without the drive (or its belt points) the diagnostic is absent
    bare = stick_friction_scatter(ds.drop_vars("bp_x_m"), 0, (0.0, 0.3))
    assert bare["core_ratio"] is None and bare["ratio"] == pytest.approx(sc["ratio"])


def test_point_means_find_the_couple_of_an_element():
    """The mean friction of the core zone by place in the element: the drive's 20 elements carry
    the points 0, 1/4, 1/2, 3/4 (the edge points 0 and 1/2 open here) in that order; the points
    at 1/4 carry -200 N/m and those at 3/4 +250 N/m, plus noise, all sticking from 0 to 120 deg
    (the edge points on no pulley)."""
    drive = _drive()
    n_t, L = 6, 0.05
    xi = np.tile([0.0, 0.25, 0.5, 0.75], 20)
    ang = np.linspace(0.0, 120.0, xi.size)
    rng = np.random.default_rng(3)
    fT = np.where(xi == 0.25, -200.0, 250.0)[None, :] + rng.normal(0.0, 10.0, (n_t, xi.size))
    sets = np.where(np.isin(xi, (0.25, 0.75)), SET_STICKING, 0)[None, :].repeat(n_t, 0)
    fN = np.full((n_t, xi.size), 1000.0)
    ds = _wrap_samples(np.linspace(0.0, 0.3, n_t), ang, sets, fN, fT).assign(bp_x_m=(("bp",), np.arange(20) * L))
    off = np.where(np.isin(xi, (0.25, 0.75)), 0, -1)[None, :].repeat(n_t, 0)  # the edge points: on no pulley
    ds = ds.assign(contact_pulley=(("time", "cp"), off))
    ds.attrs["drive_json"] = drive.model_dump_json()
    sc = stick_friction_scatter(ds, 0, (0.0, 0.3))
    assert sc["zone_deg"][1] > 115.0
    core = (ang >= 30.0) & (ang < sc["core_zone_deg"][1])
    assert sc["point_x"] == [0.25, 0.75]
    assert sc["point_f_T_mean_N_m"][0] == pytest.approx(np.mean(fT[:, core & (xi == 0.25)]), rel=1e-12)
    assert sc["point_f_T_mean_N_m"][1] == pytest.approx(np.mean(fT[:, core & (xi == 0.75)]), rel=1e-12)
    assert sc["point_f_T_mean_N_m"] == pytest.approx([-200.0, 250.0], abs=5.0)
    # results whose points are not the drive's: no means
    assert stick_friction_scatter(ds.isel(cp=slice(0, 79)), 0, (0.0, 0.3))["point_f_T_mean_N_m"] is None


def test_scatter_parts_split_couple_frozen_and_time():
    """:func:`friction_scatter_parts` on synthetic samples built from a couple (-200 / +250 N/m
    at the places 1/4 and 3/4), a value frozen per point (std 80 N/m) and noise in time (std 10
    N/m): each part is found, and the squares of the parts add up to the total's."""
    rng = np.random.default_rng(5)
    n_t, n_el = 400, 200
    xi = np.tile([0.25, 0.75], n_el)
    frozen = rng.normal(0.0, 80.0, xi.size)
    frozen -= np.where(xi == 0.25, frozen[xi == 0.25].mean(), frozen[xi == 0.75].mean())  # zero mean per place
    fT = np.where(xi == 0.25, -200.0, 250.0)[None, :] + frozen[None, :] + rng.normal(0.0, 10.0, (n_t, xi.size))
    take = np.ones(fT.shape, dtype=bool)
    take[:, :10] = False  # points outside the zone do not count
    p = friction_scatter_parts(fT, take, xi, [0.25, 0.75])
    assert p["by_place"] == pytest.approx(225.0, rel=0.01)
    assert p["per_point"] == pytest.approx(np.std(frozen[10:]), rel=0.01)
    assert p["in_time"] == pytest.approx(10.0, rel=0.02)
    assert p["total"] ** 2 == pytest.approx(p["by_place"] ** 2 + p["per_point"] ** 2 + p["in_time"] ** 2, rel=1e-9)
    assert friction_scatter_parts(fT, np.zeros_like(take), xi, [0.25, 0.75])["total"] is None


def _paper_drive(elements: int, **solver):
    """The paper's example drive at ``elements`` with ``solver`` keys set (and a window over the
    second half of a shortened run)."""
    data = tomllib.loads((Path(__file__).resolve().parents[1] / "examples" / "cepon2009_steady.toml").read_text())
    data["belt"]["elements"] = elements
    data["solver"].update(solver)
    if solver:
        data["output"] = {"window_s": [0.5 * solver["t_end_s"], solver["t_end_s"]]}
    return parse_drive(data, name="paper")


def _run_turned(tmp_path, sign: float, **solver) -> Path:
    """``beltdrive run`` of the paper's drive at 20 elements (``solver`` keys set) with every
    pulley's speed and torque times ``sign`` (-1: the belt runs against its route); its folder."""
    from beltdrive.cli import main
    from beltdrive.toml_writer import drive_toml

    d = _paper_drive(20, **solver).model_dump(mode="json", exclude_none=True)
    for p in d["pulleys"]:
        p["drive"]["profile"]["value"] *= sign
    path = tmp_path / f"d{sign:+.0f}.toml"
    path.write_text(drive_toml(parse_drive(d, name="paper")))
    out = tmp_path / f"out{sign:+.0f}"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 0
    return out


def test_ideal_point_contact_keeps_the_stick_slip_boundary_in_the_ratio():
    """The issue's measure on an ideal point contact (creep theory's forces lumped exactly at the
    contact points, :func:`ideal_stick_friction_scatter`; docs/stick_zone_friction.md, item 16): its core
    zone carries no friction, but the last sticking point's rise to mu f_N over one spacing keeps
    the ratio above 0.05 at 32 and 40 elements on the paper's drive, more with exact Coulomb
    release than when the point lets go at 0.66 mu f_N, and shorter spacings lower it; means over
    a 1 ms output interval bring it under 0.05 at 40 elements; creep theory has no steady state
    for two speed-driven pulleys: None."""
    at = {n: ideal_stick_friction_scatter(_paper_drive(n)) for n in (32, 40)}
    for n, ideal in at.items():
        assert set(ideal) == {"driver", "driven"}
        for sc in ideal.values():
            assert sc["core_ratio"] < 0.005
            assert sc["ratio"] > 0.05
            assert sc["stick_arc_deg"] == pytest.approx(104.2, abs=0.1)
    assert at[32]["driver"]["spacing_deg"] == pytest.approx(11.47, abs=0.01)  # L/2 on R, stretched
    assert at[32]["driver"]["ratio"] > 0.1 > at[40]["driver"]["ratio"]
    early = ideal_stick_friction_scatter(_paper_drive(32), release=0.66)
    assert early["driver"]["ratio"] < 0.6 * at[32]["driver"]["ratio"]
    # samples that hold the mean over a 1 ms output interval smear the rise back along the wrap
    # (Moreau-Jean's interval means): less of it is left in the zone
    means = ideal_stick_friction_scatter(_paper_drive(40), average_s=1e-3)
    for name in ("driver", "driven"):
        assert means[name]["ratio"] < 0.05 < at[40][name]["ratio"]
        assert means[name]["core_ratio"] < 0.005
    assert ideal_stick_friction_scatter(_drive()) is None


def test_ideal_point_contact_misses_the_target_at_32_elements_on_every_bin_grid():
    """Where issue 13 stands (docs/stick_zone_friction.md, item 20): at 32 elements on the paper's
    drive, creep theory's forces lumped exactly at the two contact points per element, each
    point sticking until its friction reaches the Coulomb cone, give a ratio above 0.05 on every
    grid of 5 deg bins (shifted 0-4.5 deg), on per-step samples and on 1 ms means alike; at 40
    elements the 1 ms means fall below 0.05 on some grids, per-step samples on none."""
    drive = {n: _paper_drive(n) for n in (32, 40)}
    offsets = np.arange(0.0, 5.0, 0.5)
    for n, average_s, above in ((32, 0.0, True), (32, 1e-3, True), (40, 0.0, True), (40, 1e-3, False)):
        ratios = np.array([[sc["ratio"] for sc in ideal_stick_friction_scatter(
            drive[n], average_s=average_s, bin_deg=5.0, bin_offset_deg=o).values()] for o in offsets])
        assert ratios.shape == (10, 2)
        assert (ratios.min() > 0.05) == above, (n, average_s, ratios.min())


@pytest.mark.parametrize("integrator", ["rk4", "moreau_jean"])
def test_report_prints_the_ideal_point_contact_beside_the_ratio(tmp_path, capsys, integrator):
    """``beltdrive report`` of a short run of the paper's drive prints the ideal point contact's
    ratio on the run's mesh under each pulley's stick-zone friction, its samples of the run's
    kind: RK4's forces at the sample, Moreau-Jean's means over the 1 ms output interval."""
    from beltdrive.cli import main
    from beltdrive.toml_writer import drive_toml

    solver = {"t_end_s": 0.02, "output_interval_s": 1e-3}
    if integrator == "moreau_jean":
        solver.update({"integrator": integrator, "step_s": 1e-4})
    path = tmp_path / "paper.toml"
    path.write_text(drive_toml(_paper_drive(20, **solver)))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["report", str(tmp_path / "out")]) == 0
    text = capsys.readouterr().out
    average = 1e-3 if integrator == "moreau_jean" else 0.0
    ideal = ideal_stick_friction_scatter(_paper_drive(20), average_s=average)
    means = ", its samples means over 1 ms as the run's" if average else ""
    for name in ("driver", "driven"):
        assert (f"ideal point contact on this mesh (creep theory's steady forces at the contact points{means}): "
                f"ratio {ideal[name]['ratio']:.4g}") in text
    if average:  # the interval means change the ideal contact's samples
        assert ideal["driver"]["ratio"] != ideal_stick_friction_scatter(_paper_drive(20))["driver"]["ratio"]
    # summary.json carries the same number
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    # the friction by place in the element, split into the couple and the mean of the two places
    for name in ("driver", "driven"):
        assert summary["pulleys"][name]["stick_friction_scatter_ideal_ratio"] == pytest.approx(ideal[name]["ratio"],
                                                                                               rel=1e-9)
    # and the window's penetration of each pulley, which the report prints from the samples
    assert "max penetration (whole run, t = 0 included)" in text
    # (a closed point above the surface, as Moreau-Jean's lie, has a negative depth: said so)
    depth = lambda d: f"{1e6 * d:.3g} um" if d >= 0.0 else f"{-1e6 * d:.3g} um above the surface"  # noqa: E731
    for name in ("driver", "driven"):
        pul = summary["pulleys"][name]
        assert (f"penetration on {name:<29} in the window, closed points: deepest "
                f"{depth(pul['window_max_penetration_m'])},") in text
        assert f"median {depth(pul['window_median_penetration_m'])} (" in text
    if integrator == "moreau_jean":  # measured: even its driver's deepest closed point lies 1.5 nm above the surface
        assert summary["pulleys"]["driver"]["window_max_penetration_m"] < 0.0 and "um above the surface" in text
    assert "gross slip" not in text  # the paper's load is within the belt's capacity
    # the speed loss's drift between the window's halves, from the pulleys' (equal radii)
    pd = summary["pulleys"]
    drift = pd["driver"]["omega_window_drift_rad_s"] - pd["driven"]["omega_window_drift_rad_s"]
    line = next(ln for ln in text.splitlines() if "speed loss drift (2nd - 1st half of window)" in ln)
    assert f"{drift:.6g} rad/s" in line
    # creep kinematics with the belt's bending stiffness: the layout theory's number
    from beltdrive.layout_checks import steady_checks

    bend = steady_checks(_paper_drive(20, **solver), summary)["speeds"][0]["speed_loss_creep_rad_s"]
    line = next(ln for ln in text.splitlines() if "same, with bending stiffness (layout theory)" in ln)
    assert f"{bend:.6g} rad/s" in line


def test_report_says_gross_slip_when_the_load_exceeds_the_capacity(tmp_path, capsys):
    """The paper's drive (20 elements) with a load of 150 N m, beyond the 98 N m creep theory
    gives the belt: the report says so with the capacity of ``beltdrive analytic``, and names the
    pulleys whose wrap held no sticking sample in the window (the load ramps up in 5 ms; the
    window is 10-20 ms)."""
    from beltdrive.analytic import GrossSlip, steady_state_from_drive
    from beltdrive.cli import main
    from beltdrive.toml_writer import drive_toml

    drive = _paper_drive(20, t_end_s=0.02, output_interval_s=1e-3)
    d = drive.model_dump(mode="json", exclude_none=True)
    d["pulleys"][1]["drive"]["profile"].update(value=-150.0, ramp_time_s=0.005)
    drive = parse_drive(d, name="overload")
    with pytest.raises(GrossSlip) as exc:
        steady_state_from_drive(drive)
    path = tmp_path / "overload.toml"
    path.write_text(drive_toml(drive))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["report", str(tmp_path / "out")]) == 0
    text = capsys.readouterr().out
    line = next(ln for ln in text.splitlines() if ln.startswith("  gross slip: "))
    assert f"the load 150 N m exceeds the belt's torque capacity {exc.value.capacity_Nm:.4g} N m" in line
    assert "the belt slides over the whole wrap of" in line and "driven" in line.split("whole wrap of")[1]


def test_report_of_a_belt_running_against_its_route_mirrors_the_forward_run(tmp_path, capsys):
    """The paper's drive (20 elements, 20 ms) turned the other way (driver -60 rad/s, load
    +45 N m): the belt runs against its route; the report says so and takes the spans in the
    running direction, so that its creep kinematics are the forward run's with the sign turned."""
    from beltdrive.cli import main
    from beltdrive.report import steady_report

    reps = {}
    for sign in (1.0, -1.0):
        out = _run_turned(tmp_path, sign, t_end_s=0.02, output_interval_s=1e-3)
        capsys.readouterr()
        assert main(["report", str(out)]) == 0
        reps[sign] = (steady_report(out), capsys.readouterr().out)
    fwd, rev = reps[1.0][0], reps[-1.0][0]
    assert fwd["runs_against_route"] is None and "runs against its route" not in reps[1.0][1]
    assert rev["runs_against_route"]["pulley"] == "driver" and rev["runs_against_route"]["omega_rad_s"] < 0.0
    assert "the belt runs against its route (driver turns at" in reps[-1.0][1]
    # creep kinematics from the span arriving at each pulley in the running direction: in the
    # reversed run the span that leaves it along the route
    from beltdrive.geometry import stretch_from_tension

    EA = 1.0e8 * 1.0e-4
    for sign, (rep, _) in reps.items():
        spans = json.loads((tmp_path / f"out{sign:+.0f}" / "summary.json").read_text())["spans"]
        T = {(sp["to"] if sign > 0 else sp["from"]): sp["tension_mean_N"] for sp in spans}
        om = json.loads((tmp_path / f"out{sign:+.0f}" / "summary.json").read_text())["pulleys"]["driver"][
            "omega_mean_rad_s"]
        loss = om * (1.0 - stretch_from_tension(EA, T["driven"]) / stretch_from_tension(EA, T["driver"]))
        assert rep["speed_loss_creep_kinematics_rad_s"] == pytest.approx(loss, rel=1e-12)
    # and the two runs mirror each other: 0.0268 and -0.0264 rad/s after 20 ms of spin-up
    # (measured; the spans taken the route's way round would give the reversed run a positive one)
    assert rev["speed_loss_creep_kinematics_rad_s"] == pytest.approx(-fwd["speed_loss_creep_kinematics_rad_s"], rel=0.05)


def test_a_belt_running_against_its_route_has_its_contact_measured_from_where_it_arrives(tmp_path):
    """The paper's drive (a layout symmetric about the line of centres) turned backwards is its
    forward run mirrored: with the contact measured in the running direction, from where the belt
    arrives (``report.in_running_direction``), the reversed run's zones, stick-zone friction
    (``summary.json`` and the report) and wrap figures read as the forward run's. Along the
    route its stick zone would start where the belt leaves the pulley."""
    from beltdrive.cli import main
    from beltdrive.report import steady_report

    reps, sums = {}, {}
    for sign in (1.0, -1.0):
        out = _run_turned(tmp_path, sign, integrator="moreau_jean", step_s=1e-4, t_end_s=0.5, output_interval_s=1e-3)
        reps[sign] = steady_report(out)
        sums[sign] = json.loads((out / "summary.json").read_text())
    fwd, rev = reps[1.0], reps[-1.0]
    assert rev["runs_against_route"] is not None
    for name in ("driver", "driven"):
        # measured: stick to 105.1 / 105.2 deg on the driver, 107.3 / 107.6 deg on the driven
        # pulley, then slip to the exit (along the route the reversed run would slip first)
        zf, zr = fwd["zones"][name], rev["zones"][name]
        assert [z[0] for z in zr] == [z[0] for z in zf] == ["stick", "slip"]
        assert np.allclose([z[1:] for z in zr], [z[1:] for z in zf], atol=1.5)
        f, r = fwd["stick_friction_scatter"][name], rev["stick_friction_scatter"][name]
        assert r["samples"] > 1000 and f["samples"] > 1000
        assert r["f_N_mean_N_m"] == pytest.approx(f["f_N_mean_N_m"], rel=0.01)  # 10.46 / 10.49 kN/m on the driver
        assert np.sign(r["f_T_mean_N_m"]) == np.sign(f["f_T_mean_N_m"])  # friction in the running direction
        # summary.json carries the report's ratio (0.19 / 0.16 and 0.20 / 0.19 at 20 elements)
        assert sums[-1.0]["pulleys"][name]["stick_friction_scatter_ratio"] == pytest.approx(r["ratio"], rel=1e-12)
    assert main(["plot", str(tmp_path / "out-1")]) == 0
    assert (tmp_path / "out-1" / "plots" / "wrap_driver.png").exists()
    # export's wrap tables too: the reversed run's first bins stick, as the forward run's
    import csv

    for sign in ("+1", "-1"):
        assert main(["export", str(tmp_path / f"out{sign}"), "--csv"]) == 0
    rows = {sign: list(csv.DictReader((tmp_path / f"out{sign}" / "csv" / "wrap_driver.csv").open()))
            for sign in ("+1", "-1")}
    assert [r["zone"] for r in rows["-1"][:20]] == [r["zone"] for r in rows["+1"][:20]] == ["stick"] * 20


def test_the_place_means_line_splits_couple_and_mean():
    """Two places of one sign are a mean friction with a smaller couple, not a couple alone."""
    from beltdrive.report import place_means_line

    line = place_means_line([0.25, 0.75], [354.4, 1.6])
    assert "+354.4 / +1.6 N/m (a couple of +-176 N/m about +178 N/m" in line
    assert "a couple of +-120 N/m about +0 N/m" in place_means_line([0.25, 0.75], [-120.0, 120.0])
    assert "+5 / - N/m (the places' differences" in place_means_line([0.25, 0.75], [5.0, None])


def test_slip_onsets_trace_the_rise_before_each_onset():
    """:func:`slip_onsets` follows each contact point back from where it stops sticking: points
    that stick up to 100 deg with r = |f_T| / (mu f_N) rising linearly from 0 to 1 over the last
    half spacing before it (r >= 0.1 over the last 0.45 spacing, >= 0.5 over the last 0.25, mean
    r^2 over the last spacing 1/6), then slide; a short re-stick in the slip zone (half a
    spacing) and a point on the other pulley are not onsets.  The spacing is the one of
    :func:`stick_friction_scatter` at f_N = 1 kN/m (test above)."""
    drive = _drive()
    mu, R, EA, L = 0.8, 0.08, 1e4, 0.05
    n_t, n_p = 2000, 8
    lam = max(r.real for r in np.roots([EA / 2, 0.0, -EA / 2, -1000.0 * R]) if abs(r.imag) < 1e-12)
    sp = np.degrees(0.5 * L * lam / R)
    step = 0.01 * sp  # deg of travel per sample
    ang = -25.0 * np.arange(n_p)[None, :] + step * np.arange(n_t)[:, None]
    pulley = np.where((ang >= 0.0) & (ang < 180.0), 0, -1)
    pulley[:, 5] = np.where(pulley[:, 5] == 0, 1, -1)  # on the other pulley
    sets = np.where(ang < 100.0, SET_STICKING, 2)
    restick = (ang >= 120.0) & (ang < 120.0 + 0.5 * sp)
    sets[:, 3] = np.where(restick[:, 3], SET_STICKING, sets[:, 3])
    r = np.clip(1.0 - 2.0 * (100.0 - ang) / sp, 0.0, 1.0)
    fN = np.full(ang.shape, 1000.0)
    fT = mu * fN * r * np.where(np.arange(n_p) % 2, -1.0, 1.0)[None, :]  # the sign does not matter
    ds = _wrap_samples(np.arange(n_t) * 1e-5, np.zeros(n_p), sets, fN, fT)
    ds = ds.assign(contact_pulley=(("time", "cp"), pulley), contact_wrap_angle_rad=(("time", "cp"), np.radians(ang)),
                   bp_x_m=(("bp",), np.arange(20) * L))
    ds.attrs["drive_json"] = drive.model_dump_json()
    ev = slip_onsets(ds, 0, mu)
    assert ev["point_spacing_deg"] == pytest.approx(sp, rel=1e-9)
    assert len(ev["onset_deg"]) == n_p - 1  # point 5 is on pulley 1; point 3 re-sticks too briefly to count twice
    assert np.allclose(ev["onset_deg"], 100.0, atol=step)
    assert np.allclose(ev["r_last"], 1.0, atol=0.03)
    assert np.allclose(ev["rise_from_0_1"], 0.45, atol=0.011)
    assert np.allclose(ev["rise_from_0_5"], 0.25, atol=0.011)
    # the last sticking sample lies up to one sample before 100 deg, where r = r_last < 1: the
    # mean of r^2 over the spacing before it is r_last^3 / 6
    assert np.allclose(ev["r2_last_spacing"], np.asarray(ev["r_last"]) ** 3 / 6.0, rtol=0.01)
    prof = np.asarray(ev["r_profile"])  # r at 0, 0.05, ... 2 spacings before the onset
    assert prof.shape == (n_p - 1, 41)
    assert np.allclose(prof[:, 10:], 0.0) and np.allclose(prof[:, 5], 0.5, atol=0.03)
    other = slip_onsets(ds, 1, mu)
    assert len(other["onset_deg"]) == 1 and other["onset_deg"][0] == pytest.approx(100.0, abs=step)
    # no onset inside [lo_deg, hi_deg): empty
    assert slip_onsets(ds, 0, mu, lo_deg=110.0, hi_deg=115.0)["onset_deg"] == []


def test_contact_force_samples_say_what_a_sample_holds():
    """Moreau-Jean's samples hold the mean of its impulses over the output interval (the median
    time between samples, in steps of the integrator); RK4's the forces at the sampled state."""
    import xarray as xr

    ds = xr.Dataset(coords={"time": np.arange(0.0, 0.05, 1e-3)})
    assert contact_force_samples(ds, _moreau_drive()) == {"kind": "interval_mean", "interval_s": pytest.approx(1e-3),
                                                          "steps": 10}
    assert contact_force_samples(ds.isel(time=slice(0, 50, 5)), _moreau_drive())["steps"] == 50
    assert contact_force_samples(ds, _drive()) == {"kind": "at_sample"}


def _moreau_drive():
    """The free-running drive integrated by Moreau-Jean at 1e-4 s (at 2.5e-5 s the impulse LCP of
    the fully sticking wraps fails at 0.048 s: Lemke's iteration limit, size 72;
    ``benchmarks/free_running_landing.py``, 2026-12-24)."""
    d = _drive().model_dump()
    d["solver"].update({"integrator": "moreau_jean", "step_s": 1e-4})
    d["contact"] = {}
    return parse_drive(d)


def test_free_running_stick_zone_with_moreau_jean_at_80_elements():
    """Moreau-Jean meets the stick-zone target on the free-running belt at 60-100 elements (README
    issue 13, item 14; not at the 20 of the strict xfail below): guarded at 80. At 3 ms the points
    wrapped from the start, not yet past the entry, carry under 1 % of f_N (the start's geometry
    is frictionless to that level): the couple of the window (about 3 % of f_N here) comes in
    where the points land."""
    d = _moreau_drive().model_dump()
    d["belt"]["elements"] = 80
    out = simulate(parse_drive(d))
    assert out.success
    ds = out.dataset()
    sc = stick_friction_scatter(ds, 0, (0.05, 0.1))
    assert sc["zone_deg"][1] > 150.0 and sc["samples"] > 1000
    assert sc["ratio"] < 0.05
    assert abs(sc["f_T_mean_N_m"]) < 0.01 * sc["f_N_mean_N_m"]
    start = ds.sel(time=3e-3, method="nearest")
    ang = np.degrees(start["contact_wrap_angle_rad"].values)
    wrapped = ((start["contact_pulley"].values == 0) & (start["contact_set"].values == SET_STICKING)
               & (ang > 30.0 + np.degrees(OMEGA * float(start.time)) + 5.0) & (ang < 150.0))
    assert wrapped.sum() > 20
    assert np.max(np.abs(start["f_T_N_m"].values[wrapped])) < 0.01 * sc["f_N_mean_N_m"]


@pytest.mark.xfail(strict=True, reason="issue 13, open: Moreau-Jean freezes an antisymmetric friction couple "
                                       "into the stick zone (the x = L/4 and 3L/4 points of each element "
                                       "-750 / +790 N/m at f_N 3.8 kN/m: ratio 0.21 at these 20 elements), made "
                                       "where the points land; ratio 0.037-0.046 at 60-100 elements, "
                                       "0.08-0.10 at 120-160 (docs/stick_zone_friction.md, item 14; "
                                       "benchmarks/free_running_landing.py)")
def test_stick_zone_of_a_free_running_belt_carries_no_friction_with_moreau_jean():
    """Every integrator must meet the stick-zone target (issue 13); Moreau-Jean does not yet.
    Strict: the day it does, this test fails and the mark must go."""
    out = simulate(_moreau_drive())
    assert out.success
    sc = stick_friction_scatter(out.dataset(), 0, (0.05, 0.1))
    assert sc["zone_deg"][1] > 150.0 and sc["samples"] > 100
    assert sc["ratio"] < 0.05
    assert abs(sc["f_T_mean_N_m"]) < 0.01 * sc["f_N_mean_N_m"]


def test_window_penetration_counts_the_closed_points_of_the_window():
    """Depths -g_N of one pulley's closed points in the window: open points, other pulleys and
    samples outside the window do not count."""
    import xarray as xr

    from beltdrive.engine.constants import SET_IMPACT, SET_OPEN, SET_SLIDING
    from beltdrive.report import window_penetration

    time = np.array([0.0, 0.1, 0.2, 0.3])
    gN = np.array([[-9e-3, -1e-6, -2e-6, -5e-3],   # t = 0 (outside the window): the laid belt
                   [-1e-6, -3e-6, -4e-5, -7e-3],
                   [2e-6, -2e-6, -1e-6, -8e-3],
                   [-6e-6, -1e-6, -3e-6, -9e-3]])
    sets = np.array([[SET_STICKING, SET_STICKING, SET_STICKING, SET_STICKING],
                     [SET_STICKING, SET_SLIDING, SET_OPEN, SET_STICKING],
                     [SET_IMPACT, SET_STICKING, SET_STICKING, SET_STICKING],
                     [SET_STICKING, SET_STICKING, SET_STICKING, SET_STICKING]])
    pulley = np.array([0, 0, 0, 1])[None, :].repeat(4, 0)
    ds = xr.Dataset({"gN_m": (("time", "cp"), gN), "contact_set": (("time", "cp"), sets),
                     "contact_pulley": (("time", "cp"), pulley)}, coords={"time": time})
    wp = window_penetration(ds, 0, (0.05, 0.35))
    depths = np.array([1e-6, 3e-6, -2e-6, 2e-6, 1e-6, 6e-6, 1e-6, 3e-6])  # the open -4e-5 left out
    assert wp["samples"] == depths.size
    assert wp["max_m"] == pytest.approx(6e-6, rel=1e-12)
    assert wp["median_m"] == pytest.approx(np.median(depths), rel=1e-12)
    assert wp["p99_m"] == pytest.approx(np.percentile(depths, 99.0), rel=1e-12)
    assert window_penetration(ds, 1, (0.05, 0.35))["max_m"] == pytest.approx(9e-3, rel=1e-12)
    assert window_penetration(ds, 2, (0.05, 0.35)) == {"max_m": None, "p99_m": None, "median_m": None,
                                                       "samples": 0}


def test_summary_carries_the_window_penetration(run):
    """summary.json's per-pulley window penetration: the deepest and the median depth of the
    closed points over the window, computed here from the samples; the stuck points of the
    free-running belt lie within the bound of test_wrapped_points_lie_on_the_pulley_surface."""
    ds = run.dataset().sel(time=slice(0.05, 0.1))
    for k, name in enumerate(("driver", "driven")):
        on = (ds["contact_pulley"].values == k) & (ds["contact_set"].values > 0)
        depth = -ds["gN_m"].values[on]
        pul = run.summary["pulleys"][name]
        assert pul["window_max_penetration_m"] == pytest.approx(depth.max(), rel=1e-12)
        assert pul["window_median_penetration_m"] == pytest.approx(np.median(depth), rel=1e-12)
        assert 0 < pul["window_median_penetration_m"] <= pul["window_max_penetration_m"]
        assert pul["window_max_penetration_m"] <= run.summary["contact"]["max_penetration_m"] * (1 + 1e-12)


def test_report_of_a_thick_belt_uses_the_centreline_radii(tmp_path, capsys):
    """A belt 4 mm thick on pulleys of 0.05 and 0.10 m (20 elements, 20 ms): its centreline runs at
    R + 2 mm, where the run's speed loss (summary.json) and its torque arms are; the report's
    creep kinematics and load / R_driven take the same radii (they took radius_m before
    2026-12-25: 1.9 % and 2 % off on this drive)."""
    from beltdrive.cli import main
    from beltdrive.geometry import stretch_from_tension
    from beltdrive.report import steady_report
    from beltdrive.toml_writer import drive_toml

    drive = _paper_drive(20, t_end_s=0.02, output_interval_s=1e-3)
    d = drive.model_dump(mode="json", exclude_none=True)
    d["belt"]["thickness_m"] = 0.004
    d["pulleys"][0]["radius_m"] = 0.05
    d["pulleys"][1]["radius_m"] = 0.10
    d["pulleys"][1]["center_m"] = [0.3, 0.0]
    d["pulleys"][1]["drive"]["profile"]["value"] = -15.0
    path = tmp_path / "thick.toml"
    path.write_text(drive_toml(parse_drive(d, name="thick")))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    rep = steady_report(out)
    s = json.loads((out / "summary.json").read_text())
    Ra, Rb = 0.052, 0.102
    om_a, om_b = (s["pulleys"][n]["omega_mean_rad_s"] for n in ("driver", "driven"))
    assert s["speed_loss_rad_s"] == pytest.approx(om_a * Ra / Rb - om_b, rel=1e-9)
    T = {sp["to"]: sp["tension_mean_N"] for sp in s["spans"]}
    EA = 1.0e8 * 1.0e-4
    kin = om_a * Ra / Rb * (1.0 - stretch_from_tension(EA, T["driven"]) / stretch_from_tension(EA, T["driver"]))
    assert rep["speed_loss_creep_kinematics_rad_s"] == pytest.approx(kin, rel=1e-12)
    assert rep["expected_difference_N"] == pytest.approx(15.0 / Rb, rel=1e-12)


def test_report_of_a_v_belt_takes_the_wedge_friction_of_the_layout_theory(tmp_path, capsys):
    """The paper's drive with 40 deg grooves (20 elements, 20 ms) and a load of 120 N m: beyond
    the 98 N m of flat friction, within the wedge's (mu / sin 20 deg). The report asks the
    layout theory, as `beltdrive analytic` does, and says no gross slip (it said "the load
    120 N m exceeds the belt's torque capacity 98.13 N m" before 2026-12-25); its ideal contact,
    the two-pulley theory's, is left out."""
    from beltdrive.analytic import GrossSlip, steady_state_from_drive
    from beltdrive.cli import main
    from beltdrive.layout_steady import layout_steady_state
    from beltdrive.report import steady_report
    from beltdrive.toml_writer import drive_toml

    drive = _paper_drive(20, t_end_s=0.02, output_interval_s=1e-3)
    d = drive.model_dump(mode="json", exclude_none=True)
    d["pulleys"][1]["drive"]["profile"].update(value=-120.0, ramp_time_s=0.005)
    for p in d["pulleys"]:
        p["groove_angle_rad"] = 0.6981
    drive = parse_drive(d, name="vbelt")
    layout_steady_state(drive)  # a steady state: no GrossSlip
    flat = parse_drive({**d, "pulleys": [{k: v for k, v in p.items() if k != "groove_angle_rad"}
                                         for p in d["pulleys"]]}, name="flat")
    with pytest.raises(GrossSlip):
        steady_state_from_drive(flat)
    path = tmp_path / "vbelt.toml"
    path.write_text(drive_toml(drive))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    capsys.readouterr()
    rep = steady_report(tmp_path / "out")
    assert "gross_slip" not in rep
    assert all(sc["ideal_ratio"] is None for sc in rep["stick_friction_scatter"].values())


def test_report_adds_the_belt_momentum_flux_to_the_load_at_high_speed(tmp_path, capsys):
    """At 40 m/s (the paper's belt, 300 N mounted, 10 N m) the spans' tension difference exceeds
    load / R by the belt's momentum flux, its mass flow times the speed change between the spans
    (the pulley's torque balance R [(T_t - mdot v_t) - (T_s - mdot v_s)] = load): ~1.8 N here.
    The report's sum closes the balance to a tenth of that; the flux is the one computed from
    the run's own speeds and tensions."""
    from beltdrive.cli import main
    from beltdrive.geometry import stretch_from_tension
    from beltdrive.report import steady_report
    from beltdrive.toml_writer import drive_toml

    drive = _paper_drive(40, integrator="moreau_jean", theta=0.503, step_s=5e-5, t_end_s=0.6, output_interval_s=1e-3)
    d = drive.model_dump(mode="json", exclude_none=True)
    d["belt"]["initial_tension_N"] = 300.0
    d["pulleys"][0]["drive"]["profile"] = {"type": "ramp", "value": 492.3, "ramp_time_s": 0.3}
    d["pulleys"][1]["drive"]["profile"] = {"type": "ramp", "value": -10.0, "ramp_time_s": 0.3}
    d["output"] = {"window_s": [0.45, 0.6]}
    path = tmp_path / "fast.toml"
    path.write_text(drive_toml(parse_drive(d, name="fast")))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 0
    assert main(["report", str(out)]) == 0
    text = capsys.readouterr().out
    rep = steady_report(out)
    s = json.loads((out / "summary.json").read_text())
    R = 0.08125
    om = {n: s["pulleys"][n]["omega_mean_rad_s"] for n in ("driver", "driven")}
    T = {sp["to"]: sp["tension_mean_N"] for sp in s["spans"]}  # the tight span arrives at the driver
    lam = stretch_from_tension(1.0e8 * 1.0e-4, T["driver"])
    flux = 1036.0 * 1.0e-4 * om["driver"] * R / lam * (om["driver"] - om["driven"]) * R
    assert rep["momentum_flux_difference_N"] == pytest.approx(flux, rel=1e-12)
    assert flux > 1.0
    gap = rep["tension_difference_N"] - rep["expected_difference_N"]
    assert abs(gap - flux) < 0.1 * flux
    assert "+ belt momentum flux mdot (v_tight - v_slack)" in text


def test_report_prints_the_window_means_where_no_check_does(tmp_path, capsys):
    """Two speed-driven pulleys: neither the two-pulley check nor the layout theory applies, so
    the report prints the run's own window means, each pulley's speed and torque and each span's
    tension, as summary.json holds them."""
    from beltdrive.cli import main
    from beltdrive.report import steady_report
    from beltdrive.toml_writer import drive_toml

    d = _paper_drive(20, t_end_s=0.004, output_interval_s=1e-3).model_dump(mode="json", exclude_none=True)
    d["pulleys"][1]["drive"] = {"kind": "speed", "profile": {"type": "constant", "value": 0.0}}
    path = tmp_path / "two_speed.toml"
    path.write_text(drive_toml(parse_drive(d, name="two_speed")))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["report", str(out)]) == 0
    text = capsys.readouterr().out
    rep = steady_report(out)
    s = json.loads((out / "summary.json").read_text())
    assert "tight_N" not in rep and "layout_checks" not in rep
    for name in ("driver", "driven"):
        assert rep["pulley_means"][name]["torque_mean_Nm"] == s["pulleys"][name]["torque_mean_Nm"]
        assert f"{name}: torque from outside (mean)" in text
    for sp in s["spans"]:
        assert f"span {sp['from']} -> {sp['to']} tension (mean)" in text
    assert [sp["tension_mean_N"] for sp in rep["span_means"]] == [sp["tension_mean_N"] for sp in s["spans"]]


def test_report_says_when_the_speed_driven_pulley_brakes(tmp_path, capsys):
    """A motor (+45 N m on the torque-driven pulley) against a speed-held brake: the report keeps
    calling the speed-driven pulley the driver, says that it takes power out of the belt, and
    its torque and the speed loss are negative; the paper's drive has no such note."""
    from beltdrive.cli import main
    from beltdrive.report import steady_report
    from beltdrive.toml_writer import drive_toml

    for sign in (1.0, -1.0):
        d = _paper_drive(20, integrator="moreau_jean", step_s=1e-4, t_end_s=0.4,
                         output_interval_s=1e-3).model_dump(mode="json", exclude_none=True)
        d["pulleys"][1]["drive"]["profile"]["value"] *= sign
        path = tmp_path / f"d{sign:+.0f}.toml"
        path.write_text(drive_toml(parse_drive(d, name="brake")))
        out = tmp_path / f"out{sign:+.0f}"
        assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 0
        capsys.readouterr()
        assert main(["report", str(out)]) == 0
        text = capsys.readouterr().out
        rep = steady_report(out)
        brakes = sign < 0
        assert rep["driver_brakes"] is brakes
        assert ("takes power out of the belt (a brake)" in text) is brakes
        assert (rep["driver_torque_mean_Nm"] < 0) is brakes and (rep["speed_loss_rad_s"] < 0) is brakes


def test_report_warns_when_the_drive_file_is_not_the_runs(tmp_path, capsys):
    """``beltdrive report DIR --drive FILE`` with the run's own drive says nothing more; with
    another drive (here 20 N m more load) it warns that the checks compare the run with it."""
    from beltdrive.cli import main
    from beltdrive.toml_writer import drive_toml

    drive = _paper_drive(20, t_end_s=0.004, output_interval_s=1e-3)
    own = tmp_path / "own.toml"
    own.write_text(drive_toml(drive))
    d = drive.model_dump(mode="json", exclude_none=True)
    d["pulleys"][1]["drive"]["profile"]["value"] -= 20.0
    other = tmp_path / "other.toml"
    other.write_text(drive_toml(parse_drive(d, name="other")))
    out = tmp_path / "out"
    assert main(["run", str(own), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    for f, warns in ((own, False), (other, True)):
        assert main(["report", str(out), "--drive", str(f)]) == 0
        assert ("is not the drive this run simulated" in capsys.readouterr().out) is warns
