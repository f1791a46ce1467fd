"""Steady state of any layout by creep theory (issue 12): hand values, the two-pulley solution as a
special case, tensioner equilibrium, speed-dependent loads, wedge friction, thickness, bad drives,
the CLI and the drive-file keys.

The hand values of creep theory (straight spans tangent to the pulleys) are checked with
``bending=False``; the belt's bending stiffness (the solver's default) is checked in
tests/test_bending_steady.py."""

from __future__ import annotations

import argparse
import copy
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import beltdrive.analytic as an
from beltdrive.layout_steady import (
    GrossSlip,
    NoTensionerEquilibrium,
    layout_path,
    layout_steady_state,
)
from beltdrive.model import DriveFileError, parse_drive, simulator_unsupported

ROOT = Path(__file__).resolve().parents[1]
CEPON = ROOT / "examples" / "cepon2009_steady.toml"
FEAD = ROOT / "examples" / "fead_serpentine.toml"

EA = 1.0e4  # the paper's belt: E A = 1e8 * 1e-4


def _pulley(name, c, R, drive=None, **kw):
    p = {"name": name, "center_m": list(c), "radius_m": R, "inertia_kg_m2": 0.01, "friction": 0.8}
    if drive is not None:
        p["drive"] = drive
    p.update(kw)
    return p


def _speed(w):
    return {"kind": "speed", "profile": {"type": "constant", "value": w}}


def _torque(t):
    return {"kind": "torque", "profile": {"type": "constant", "value": t}}


def _drive(pulleys, T0=600.0, natural_length=None, route=None, **belt):
    b = {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "area_m2": 1e-4, "inertia_m4": 2.08e-10,
         "elements": 40}
    if natural_length is None:
        b["initial_tension_N"] = T0
    else:
        b["natural_length_m"] = natural_length
    if route is not None:
        b["route"] = route
    b.update(belt)
    return parse_drive({"name": "t", "belt": b, "pulleys": pulleys,
                        "solver": {"step_s": 1e-5, "t_end_s": 0.1}})


def _triangle(t1=-20.0, t2=-10.0, idler=None, **belt):
    ps = [_pulley("drv", (0.0, 0.0), 0.08, _speed(50.0)),
          _pulley("l1", (0.35, 0.0), 0.06, _torque(t1)),
          _pulley("l2", (0.15, 0.30), 0.05, _torque(t2) if idler is None else idler)]
    return _drive(ps, **belt)


# --------------------------------------------------------------------------- two pulleys as a special case
@pytest.mark.parametrize("constitutive,centrifugal", [("ancf", True), ("linear", False)])
def test_two_pulley_drive_through_the_layout_solver_equals_the_two_pulley_solution(constitutive, centrifugal):
    from beltdrive.model import load_drive

    drive = load_drive(CEPON)
    ss = an.steady_state_from_drive(drive, constitutive=constitutive, centrifugal=centrifugal)
    # the two-pulley solver has no bending stiffness
    ls = layout_steady_state(drive, constitutive=constitutive, centrifugal=centrifugal, bending=False)
    assert ls.spans[0].tension_N == pytest.approx(ss.slack_N, rel=1e-10)
    assert ls.spans[1].tension_N == pytest.approx(ss.tight_N, rel=1e-10)
    assert ls.pulleys["driven"].omega_rad_s == pytest.approx(ss.driven_omega_rad_s, rel=1e-12)
    assert ls.pulleys["driver"].torque_Nm == pytest.approx(ss.driver_torque_Nm, rel=1e-10)
    assert ls.natural_length_m == pytest.approx(ss.natural_length_m, rel=1e-13)
    for n in ("driver", "driven"):
        assert ls.pulleys[n].stick_arc_rad == pytest.approx(ss.pulleys[n].stick_arc_rad, rel=1e-9)


# --------------------------------------------------------------------------- hand values
def test_three_pulleys_tensions_from_the_torque_balance_and_hub_loads_from_span_tensions():
    drive = _triangle(-20.0, -10.0)
    ls = layout_steady_state(drive, centrifugal=False, bending=False)  # then S = T
    T = {(s.from_pulley, s.to_pulley): s.tension_N for s in ls.spans}
    # every load: leaving - arriving tension = |load| / R (the belt is pulled into the load)
    assert T[("l1", "l2")] - T[("drv", "l1")] == pytest.approx(20.0 / 0.06, rel=1e-12)
    assert T[("l2", "drv")] - T[("l1", "l2")] == pytest.approx(10.0 / 0.05, rel=1e-12)
    # the driver supplies the sum, through its own radius
    assert ls.pulleys["drv"].torque_Nm == pytest.approx(0.08 * (20.0 / 0.06 + 10.0 / 0.05), rel=1e-12)
    # hub load of l1 = vector sum of its two span tensions, each pulling along the span away from it
    path = layout_path(drive)
    t_in, t_out = path.spans[0].direction, path.spans[1].direction
    F = T[("l1", "l2")] * t_out - T[("drv", "l1")] * t_in
    np.testing.assert_allclose(ls.hub_load_N["l1"], F, rtol=1e-12)
    # creep: every pulley's stick arc moves with the belt arriving on it, flux Phi = omega R / lam(T_in)
    lam = lambda t: float(an.stretch_from_tension(t, EA))
    for name, p in ls.pulleys.items():
        assert abs(p.omega_rad_s) * p.radius_m / lam(p.T_in_N) == pytest.approx(ls.flux_m_s, rel=1e-12)
    # sliding arcs from Euler-Eytelwein on every pulley
    for name, p in ls.pulleys.items():
        assert p.slip_arc_rad == pytest.approx(abs(math.log(p.T_in_N / p.T_out_N)) / 0.8, rel=1e-12)


def test_a_free_idler_carries_equal_tensions_and_the_hub_load_2T_sin_half_wrap():
    drive = _triangle(-20.0, idler={"kind": "free"})
    ls = layout_steady_state(drive, bending=False)
    p = ls.pulleys["l2"]
    assert p.role == "idler" and p.torque_Nm == 0.0 and p.slip_arc_rad == 0.0
    assert p.T_in_N == pytest.approx(p.T_out_N, rel=1e-14)
    assert math.hypot(*ls.hub_load_N["l2"]) == pytest.approx(2 * p.S_in_N * math.sin(p.wrap_rad / 2), rel=1e-12)


def test_length_closure_without_slip_against_a_direct_sum():
    # small loads: slip arcs exist but are short; evaluate the closure independently with the arcs
    drive = _triangle(-0.5, -0.2, natural_length=1.0)
    ls = layout_steady_state(drive, centrifugal=False, bending=False)
    path = layout_path(drive)
    L = sum(s.length_m / s.stretch for s in ls.spans)
    for name, p in ls.pulleys.items():
        # stick arc at the arriving stretch, slip arc by a fine midpoint rule of 1/lam(T(phi))
        g = p.evaluate(p.stick_arc_rad + (np.arange(4000) + 0.5) / 4000 * p.slip_arc_rad)
        L += p.radius_m * (p.stick_arc_rad / float(an.stretch_from_tension(p.T_in_N, EA))
                           + p.slip_arc_rad * float(np.mean(1.0 / g["stretch"])))
    assert L == pytest.approx(1.0, rel=1e-9)
    assert ls.path_length_m == pytest.approx(path.length)


# --------------------------------------------------------------------------- tensioner
def _tensioner_drive(preload=-8.0, k=30.0, T0=300.0, natural_length=None, rng=(2.0, 3.2), load=-5.0,
                     friction=0.0, inertia_m4=2.08e-10):
    ps = [_pulley("crank", (0.0, 0.0), 0.08, _speed(60.0)),
          _pulley("tens", (0.14, -0.052), 0.035, wrap="back",
                  tensioner={"pivot_m": [0.205, -0.090], "arm_inertia_kg_m2": 1e-3,
                             "spring_stiffness_N_m_rad": k, "preload_Nm": preload,
                             "friction_torque_Nm": friction, "angle_range_rad": list(rng)}),
          _pulley("acc", (0.25, 0.10), 0.06, _torque(load))]
    return _drive(ps, T0=T0, natural_length=natural_length, youngs_modulus_Pa=1e9, inertia_m4=inertia_m4)


def test_tensioner_spring_torque_balances_the_moment_of_the_hub_load():
    drive = _tensioner_drive()
    ls = layout_steady_state(drive, bending=False)
    t = ls.tensioners["tens"]
    pv = np.array([0.205, -0.090])
    r = np.array(t.center_m) - pv
    F = ls.hub_load_N["tens"]
    moment = r[0] * F[1] - r[1] * F[0]
    assert t.spring_torque_Nm == pytest.approx(-moment, rel=1e-9)
    # spring law: preload - k (theta - theta_nominal)
    th_n = math.atan2(-0.052 + 0.090, 0.14 - 0.205)
    assert t.spring_torque_Nm == pytest.approx(-8.0 - 30.0 * (t.arm_angle_rad - th_n), rel=1e-12)
    assert np.hypot(*r) == pytest.approx(math.hypot(0.14 - 0.205, -0.052 + 0.090), rel=1e-12)
    # at rest under T0 the arm balances the hub load of T0 on both spans
    rest = layout_path(drive, {"tens": t.rest_arm_angle_rad})
    t_in, t_out = rest.spans[0].direction, rest.spans[1].direction
    F0 = 300.0 * (t_out - t_in)
    c0 = rest.arcs[1].center - pv
    assert -8.0 - 30.0 * (t.rest_arm_angle_rad - th_n) == pytest.approx(-(c0[0] * F0[1] - c0[1] * F0[0]), rel=1e-9)
    # the pulley sits on the arm: the layout's arc centre is the arm's end
    np.testing.assert_allclose(ls.path.arcs[1].center, t.center_m, atol=1e-15)


def test_a_softer_tensioner_spring_holds_the_slack_span_tension_better():
    # the tensioner rides on the span leaving the driver; raising the load lowers that span's tension
    # least with the softest spring (Beikmann et al.'s tensioner constant), most with a fixed pulley
    def drop(**kw):
        a = layout_steady_state(_tensioner_drive(load=-2.0, **kw), bending=False)
        b = layout_steady_state(_tensioner_drive(load=-8.0, **kw), bending=False)
        assert b.spans[-1].tension_N > a.spans[-1].tension_N  # the tight span carries the load
        return a.spans[0].tension_N - b.spans[0].tension_N

    ps = [_pulley("crank", (0.0, 0.0), 0.08, _speed(60.0)), _pulley("tens", (0.14, -0.052), 0.035, wrap="back")]
    fixed = [layout_steady_state(_drive(ps + [_pulley("acc", (0.25, 0.10), 0.06, _torque(t))], T0=300.0,
                                        youngs_modulus_Pa=1e9), bending=False).spans[0].tension_N
             for t in (-2.0, -8.0)]
    d_fixed = fixed[0] - fixed[1]
    d_stiff = drop(k=30.0, preload=-8.0)
    d_soft = drop(k=0.5, preload=-1.7)
    assert 0 < d_soft < 0.5 * d_stiff and d_stiff < d_fixed


@pytest.mark.parametrize("bending", [False, True])
def test_rest_state_with_a_natural_length_balances_belt_and_arm(bending):
    from beltdrive.layout_steady import rest_state

    I = 2.08e-11  # EI = 0.0208 N m^2
    a = rest_state(_tensioner_drive(inertia_m4=I), bending=bending)  # T0 = 300 N given
    b = rest_state(_tensioner_drive(natural_length=a.natural_length_m, inertia_m4=I), bending=bending)  # by its length
    if not bending:  # T0 is the rest tension of the straight-span model; with bending it fixes the length
        assert b.tension_N == pytest.approx(300.0, rel=1e-9)
    assert b.tension_N == pytest.approx(a.tension_N, rel=1e-9)
    assert b.arm_angle_rad == pytest.approx(a.arm_angle_rad, abs=1e-10)
    # and the running state is the same whichever way the belt was given
    ra = layout_steady_state(_tensioner_drive(inertia_m4=I), bending=bending)
    rb = layout_steady_state(_tensioner_drive(natural_length=a.natural_length_m, inertia_m4=I), bending=bending)
    assert [s.tension_N for s in rb.spans] == pytest.approx([s.tension_N for s in ra.spans], rel=1e-8)
    assert rb.tensioners["tens"].arm_angle_rad == pytest.approx(ra.tensioners["tens"].arm_angle_rad, abs=1e-9)


def test_dry_friction_band_of_the_arm_is_the_equilibrium_with_the_preload_shifted_by_the_friction():
    # the balance off by +-F at the band's ends is the balance of a spring whose preload is shifted by -+F
    F = 0.5  # (the straight-span model: the friction band's mechanics do not depend on the bending)
    ls = layout_steady_state(_tensioner_drive(friction=F, T0=300.0), bending=False)
    lo, hi = ls.tensioners["tens"].friction_band_rad
    theta = ls.tensioners["tens"].arm_angle_rad
    assert lo < theta < hi
    # the rest state (which fixes the natural length) must not move: give the belt by its length
    L = ls.natural_length_m
    a = layout_steady_state(_tensioner_drive(preload=-8.0 - F, natural_length=L), bending=False)
    b = layout_steady_state(_tensioner_drive(preload=-8.0 + F, natural_length=L), bending=False)
    assert a.tensioners["tens"].arm_angle_rad == pytest.approx(lo, abs=1e-9)
    assert b.tensioners["tens"].arm_angle_rad == pytest.approx(hi, abs=1e-9)
    assert layout_steady_state(_tensioner_drive(), bending=False).tensioners["tens"].friction_band_rad is None


def test_tensioner_with_no_equilibrium_in_its_range_is_rejected():
    with pytest.raises(NoTensionerEquilibrium, match=r"pulleys\.tens\.tensioner\.angle_range_rad"):
        layout_steady_state(_tensioner_drive(preload=-200.0))


def test_natural_length_that_does_not_fit_is_rejected():
    with pytest.raises(an.AnalyticError, match=r"belt\.natural_length_m"):
        layout_steady_state(_triangle(natural_length=5.0))
    with pytest.raises(an.AnalyticError, match=r"belt\.natural_length_m.*tensioner"):
        layout_steady_state(_tensioner_drive(natural_length=5.0))


# --------------------------------------------------------------------------- loads, wedge, thickness
def test_speed_dependent_torque_and_bearing_damping_enter_at_the_solved_speed():
    st = {"kind": "speed_torque", "torque_Nm": -5.0, "torque_per_speed_N_m_s": -0.05}
    drive = _triangle(idler=st)
    pl = drive.pulleys[2].model_dump()
    pl["bearing_damping_N_m_s"] = 0.01
    d2 = _drive([drive.pulleys[0].model_dump(), drive.pulleys[1].model_dump(), pl])
    ls = layout_steady_state(d2)
    p = ls.pulleys["l2"]
    assert p.torque_Nm == pytest.approx(-5.0 - 0.05 * p.omega_rad_s - 0.01 * p.omega_rad_s, rel=1e-10)
    # table form: interpolated linearly
    tab = {"kind": "speed_torque", "table_speed_rad_s": [0.0, 100.0], "table_torque_Nm": [0.0, -10.0]}
    ls2 = layout_steady_state(_triangle(idler=tab))
    q = ls2.pulleys["l2"]
    assert q.torque_Nm == pytest.approx(-0.1 * q.omega_rad_s, rel=1e-10)


def test_groove_angle_scales_the_friction_coefficient():
    beta = math.radians(40.0)
    ps = [_pulley("drv", (0.0, 0.0), 0.08, _speed(50.0), groove_angle_rad=beta),
          _pulley("l1", (0.35, 0.0), 0.06, _torque(-20.0), groove_angle_rad=beta)]
    ls = layout_steady_state(_drive(ps), bending=False)
    p = ls.pulleys["l1"]
    assert p.mu == pytest.approx(0.8 / math.sin(beta / 2), rel=1e-14)
    assert p.slip_arc_rad == pytest.approx(abs(math.log(p.S_in_N / p.S_out_N)) / p.mu, rel=1e-12)


def test_belt_thickness_moves_the_centreline_out_by_half_the_thickness():
    t = 0.004
    a = layout_steady_state(_triangle(), centrifugal=False)
    b = layout_steady_state(_triangle(thickness_m=t), centrifugal=False)
    # convex inner layout: spans unchanged, arcs longer by (t/2) x total turning 2 pi
    assert b.path_length_m - a.path_length_m == pytest.approx(math.pi * t, rel=1e-12)
    assert b.pulleys["l1"].radius_m == pytest.approx(0.06 + t / 2)
    T = {(s.from_pulley, s.to_pulley): s.tension_N for s in b.spans}
    assert T[("l1", "l2")] - T[("drv", "l1")] == pytest.approx(20.0 / (0.06 + t / 2), rel=1e-12)


def test_back_pulleys_turn_the_other_way():
    from beltdrive.model import load_drive

    ls = layout_steady_state(load_drive(FEAD))
    for name, p in ls.pulleys.items():
        assert math.copysign(1.0, p.omega_rad_s) == (-1.0 if ls.sides[name] == "back" else 1.0)
        # torque balance of every pulley: tau = sigma R (S_in - S_out)
        sg = -1.0 if ls.sides[name] == "back" else 1.0
        assert p.torque_Nm == pytest.approx(sg * p.radius_m * (p.S_in_N - p.S_out_N), rel=1e-9, abs=1e-12)


def test_gross_slip_on_a_layout_names_the_pulley():
    ps = [_pulley("drv", (0.0, 0.0), 0.08, _speed(50.0)),
          _pulley("l1", (0.35, 0.0), 0.06, _torque(-20.0), friction=0.1),
          _pulley("l2", (0.15, 0.30), 0.05, _torque(-1.0))]
    with pytest.raises(GrossSlip, match="pulley 'l1'"):
        layout_steady_state(_drive(ps, T0=600.0))
    # a load the belt's tension cannot carry at all: the span into the load goes slack
    with pytest.raises(GrossSlip, match="span 'drv' -> 'l1' goes slack"):
        layout_steady_state(_triangle(-120.0, -1.0, T0=300.0))


# --------------------------------------------------------------------------- CLI and drive file
def _cli(argv) -> int:
    parser = argparse.ArgumentParser(prog="beltdrive")
    sub = parser.add_subparsers(dest="command")
    an.add_parser(sub)
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_on_the_fead_example_json_and_plot(tmp_path, capsys):
    js, png = tmp_path / "f.json", tmp_path / "f.png"
    assert _cli(["analytic", str(FEAD), "--json", str(js), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "tensioner 'tensioner': arm angle" in out
    j = json.loads(js.read_text())
    names = [s["from"] for s in j["spans"]]
    assert names == tomllib.loads(FEAD.read_text())["belt"]["route"]
    for p in j["pulleys"].values():
        for key in ("omega_rad_s", "torque_Nm", "hub_load_N", "stick_arc_deg", "slip_arc_deg"):
            assert key in p
        assert p["hub_load_N"] == pytest.approx(math.hypot(*p["hub_load_vector_N"]))
    assert j["tensioners"]["tensioner"]["spring_torque_Nm"] < 0
    assert png.stat().st_size > 10_000


def test_cli_two_pulley_json_gains_the_layout_keys_and_keeps_its_own(tmp_path):
    js = tmp_path / "c.json"
    assert _cli(["analytic", str(CEPON), "--json", str(js)]) == 0
    j = json.loads(js.read_text())
    assert j["spans"] == [{"from": "driver", "to": "driven", "tension_N": j["slack_N"]},
                          {"from": "driven", "to": "driver", "tension_N": j["tight_N"]}]
    # equal pulleys side by side: both hub loads along the centre line, tight + slack (less m v^2 each)
    k = j["rho_A_kg_m"] * j["flux_m_s"] ** 2  # m v^2 = k lam
    for n, sign in (("driver", 1.0), ("driven", -1.0)):
        vx, vy = j["pulleys"][n]["hub_load_vector_N"]
        assert vy == pytest.approx(0.0, abs=1e-9) and math.copysign(1.0, vx) == sign
        assert j["pulleys"][n]["hub_load_N"] < j["tight_N"] + j["slack_N"]
        assert j["pulleys"][n]["hub_load_N"] > j["tight_N"] + j["slack_N"] - 3 * k
    for key in ("tight_N", "slack_N", "driver_omega_rad_s", "driven_omega_rad_s", "speed_loss_rad_s",
                "capacity_Nm", "tight_span"):
        assert key in j


def test_cli_layout_errors_exit_2_and_gross_slip_exit_3(tmp_path, capsys):
    data = tomllib.loads(FEAD.read_text())
    bad = copy.deepcopy(data)
    bad["pulleys"][4]["center_m"] = [0.10, 0.45]  # the back idler lifted off the belt
    f = tmp_path / "bad.toml"
    f.write_text(_toml(bad))
    assert _cli(["analytic", str(f)]) == 2
    err = capsys.readouterr().err
    assert "belt.route" in err and "would not touch back pulley 'idler'" in err and "Traceback" not in err
    heavy = copy.deepcopy(data)
    heavy["pulleys"][3]["friction"] = 0.04  # the alternator slips on its whole wrap
    f.write_text(_toml(heavy))
    assert _cli(["analytic", str(f)]) == 3
    err = capsys.readouterr().err
    assert err.startswith("gross slip") and "pulley 'alternator'" in err


def test_run_takes_every_feature_analytic_takes():
    """Since the tensioner arm's dynamics are validated (tests/test_tensioner_sim.py) the
    simulator rejects nothing that ``beltdrive analytic`` takes; a bad tensioner is rejected by
    ``run`` with its field named there."""
    from beltdrive.model import load_drive

    assert simulator_unsupported(load_drive(FEAD)) == []
    assert simulator_unsupported(load_drive(CEPON)) == []


@pytest.mark.parametrize("change,match", [
    (lambda d: d["pulleys"][4].update(wrap="side"), "pulleys.4.wrap"),
    (lambda d: d["belt"].update(thickness_m=-1e-3), "belt.thickness_m"),
    (lambda d: d["pulleys"][1]["tensioner"].update(angle_range_rad=[3.0, 2.0]), "angle_range_rad"),
    (lambda d: d["pulleys"][1]["tensioner"].update(angle_range_rad=[2.7, 3.2]), "does not contain the arm angle"),
    (lambda d: d["pulleys"][1]["tensioner"].update(arm_length_m=0.2), "arm_length_m"),
    (lambda d: d["pulleys"][1]["tensioner"].pop("spring_stiffness_N_m_rad"), "spring_stiffness_N_m_rad: missing"),
    (lambda d: d["pulleys"][1]["tensioner"].update(spring_stiffness_N_m_rad=0.0), "spring_stiffness_N_m_rad"),
    (lambda d: d["pulleys"][1].update(drive={"kind": "torque", "profile": {"type": "constant", "value": 1.0}}),
     "tensioner pulley must be drive.kind = 'free'"),
    (lambda d: d["pulleys"][3]["drive"].update(table_speed_rad_s=[0.0, 1.0], table_torque_Nm=[0.0, 1.0]),
     "either torque_Nm"),
    (lambda d: d["pulleys"][6]["drive"].update(table_speed_rad_s=[0.0, 50.0, 40.0, 150.0]), "strictly increasing"),
    (lambda d: d["pulleys"][6]["drive"].update(table_torque_Nm=[0.0, 1.0]), "same length"),
    (lambda d: d["pulleys"][2].update(drive={"kind": "torque", "torque_Nm": 1.0}), "belong to kind = 'speed_torque'"),
    (lambda d: d["pulleys"][2].update(bearing_damping_N_m_s=-1.0), "pulleys.2.bearing_damping_N_m_s"),
    (lambda d: d["pulleys"][2].update(groove_angle_rad=3.5), "pulleys.2.groove_angle_rad"),
])
def test_drive_file_validation_names_the_field(tmp_path, capsys, change, match):
    data = tomllib.loads(FEAD.read_text())
    change(data)
    with pytest.raises(DriveFileError, match=match.replace(".", r"\.").replace("(", r"\(")):
        parse_drive(data)
    f = tmp_path / "x.toml"
    f.write_text(_toml(data))
    assert _cli(["analytic", str(f)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def _toml(d, prefix="") -> str:
    """Minimal TOML writer for the drive dicts of these tests."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items()) + " }"
        raise TypeError(v)

    lines = [f"{k} = {val(v)}" for k, v in d.items()
             if not isinstance(v, dict) and not (isinstance(v, list) and v and isinstance(v[0], dict))]
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            lines += [f"{kk} = {val(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                lines.append(f"[[{k}]]")
                lines += [f"{kk} = {val(vv)}" for kk, vv in item.items()]
    return "\n".join(lines) + "\n"


def _crossed(d):
    d["pulleys"] = [_pulley("a", (0.0, 0.0), 0.05, _speed(50.0)),
                    _pulley("b", (0.3, 0.0), 0.05, _torque(-1.0), wrap="back")]
    d["belt"].pop("route")


def _idler_off(d):
    d["pulleys"][4]["center_m"] = [0.10, 0.45]


def _no_equilibrium(d):
    d["pulleys"][1]["tensioner"]["preload_Nm"] = -200.0


def _too_long(d):
    d["belt"].pop("initial_tension_N")
    d["belt"]["natural_length_m"] = 2.0


@pytest.mark.parametrize("change,message", [
    (_crossed, "belt path crosses itself"),
    (_idler_off, "would not touch back pulley 'idler'"),
    (_no_equilibrium, "pulleys.tensioner.tensioner.angle_range_rad: the tensioner arm has no equilibrium"),
    (_too_long, "belt.natural_length_m: 2 m is not shorter than the longest belt path"),
])
def test_each_bad_layout_exits_2_with_its_message(tmp_path, capsys, change, message):
    data = tomllib.loads(FEAD.read_text())
    change(data)
    f = tmp_path / "bad.toml"
    f.write_text(_toml(data))
    assert _cli(["analytic", str(f)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_the_three_pulley_tensioner_example_balances_its_arm_and_every_pulley(tmp_path):
    js = tmp_path / "t.json"
    assert _cli(["analytic", str(ROOT / "examples" / "tensioner_three_pulley.toml"), "--json", str(js)]) == 0
    j = json.loads(js.read_text())
    t = j["tensioners"]["tensioner"]
    assert t["spring_torque_Nm"] == pytest.approx(-t["hub_moment_Nm"], rel=1e-9)
    # T0 = 400 N fixes the belt's natural length (straight-span model); with the belt's bending
    # stiffness the rest tension comes out slightly lower
    assert 2.0 < t["arm_angle_rad"] < 3.3 and 390.0 < t["rest_tension_N"] < 400.0
    sp = j["spans"]
    assert [s["from"] for s in sp] == ["driver", "tensioner", "driven"]
    # free tensioner pulley: equal tensions; driven: (arriving - leaving) x R = -load, up to m v^2 terms
    assert sp[0]["tension_N"] == pytest.approx(sp[1]["tension_N"], rel=1e-12)
    assert (sp[1]["tension_N"] - sp[2]["tension_N"]) * 0.07 == pytest.approx(-20.0, rel=1e-3)
