"""Tests of beltdrive.analytic: creep-theory steady state of a two-pulley drive."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from beltdrive import analytic as an
from beltdrive.model import Constant, Ramp, RampHarmonic, Sum, Table, load_drive

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "cepon2009_steady.toml"

R = 0.08125
D = 0.253
EA = 1.0e4
RHOA = 0.1036


def paper(**kw) -> an.SteadyState:
    base = dict(R1=R, R2=R, center_distance=D, EA=EA, rho_A=RHOA, mu1=0.8, mu2=0.8,
                omega1=60.0, load_torque=-45.0, T0=550.0)
    base.update(kw)
    return an.steady_state(**base)


def trapz(y, x):
    y, x = np.asarray(y), np.asarray(x)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


# --------------------------------------------------------------------------- helpers
def test_final_value_of_every_profile():
    assert an.final_value(Constant(type="constant", value=3.0)) == 3.0
    assert an.final_value(Ramp(type="ramp", value=60.0, ramp_time_s=0.3)) == 60.0
    rh = RampHarmonic(type="ramp_harmonic", value=60.0, ramp_time_s=0.3, amplitude=5.0, frequency_hz=10.0)
    assert an.final_value(rh) == 60.0
    assert an.final_value(Table(type="table", time_s=[0.0, 1.0, 2.0], value=[0.0, 4.0, -2.0])) == -2.0
    s = Sum(type="sum", terms=[Constant(type="constant", value=1.0), Ramp(type="ramp", value=-45.0, ramp_time_s=1.0)])
    assert an.final_value(s) == -44.0


@pytest.mark.parametrize("law", ["ancf", "linear"])
def test_constitutive_laws_and_inverse(law):
    lam = np.linspace(1.0, 1.3, 31)
    T = an.tension_from_stretch(lam, EA, law)
    np.testing.assert_allclose(an.stretch_from_tension(T, EA, law), lam, rtol=0, atol=1e-14)
    expected = EA * 1.1 * (1.1 ** 2 - 1) / 2 if law == "ancf" else EA * 0.1
    assert float(an.tension_from_stretch(1.1, EA, law)) == pytest.approx(expected, rel=1e-14)


# --------------------------------------------------------------------------- limits
@pytest.mark.parametrize("closure", ["classical", "length"])
@pytest.mark.parametrize("law", ["ancf", "linear"])
def test_zero_torque_no_slip_equal_spans(closure, law):
    s = paper(load_torque=0.0, closure=closure, constitutive=law)
    assert s.tight_N == pytest.approx(550.0, rel=1e-10)
    assert s.slack_N == pytest.approx(550.0, rel=1e-10)
    assert s.speed_loss_rad_s == pytest.approx(0.0, abs=1e-10)
    assert s.driver_torque_Nm == pytest.approx(0.0, abs=1e-10)
    for p in s.pulleys.values():
        assert p.slip_arc_rad == 0.0
        assert p.stick_arc_rad == pytest.approx(math.pi)
        assert p.zones == ("stick",)
        g = p.grid(101)
        assert np.all(g["friction_force_N_m"] == 0.0)
        assert np.all(g["rel_velocity_m_s"] == 0.0)
        lam = float(an.stretch_from_tension(550.0, EA, law))
        centrifugal = RHOA * lam * s.flux_m_s ** 2  # m v^2, m = rhoA/lam, v = lam Phi
        np.testing.assert_allclose(g["normal_force_N_m"], (550.0 - centrifugal) / R, rtol=1e-12)


@pytest.mark.parametrize("closure", ["classical", "length"])
def test_large_friction_slip_arc_shrinks_to_zero(closure):
    arcs = [paper(mu1=mu, mu2=mu, closure=closure).driver.slip_arc_rad for mu in (0.8, 8.0, 80.0, 800.0)]
    assert all(b < a for a, b in zip(arcs, arcs[1:]))
    assert math.degrees(arcs[-1]) < 0.2
    # ~1/mu once the tension level no longer depends on mu
    assert arcs[2] / arcs[3] == pytest.approx(10.0, rel=2e-3)


def test_stiff_belt_speed_loss_vanishes_and_closures():
    """EA -> infinity: the speed loss vanishes like 1/EA; the closures agree
    wherever the wraps carry the mean span tension (no slip arcs); with slip
    arcs the length closure tends to int T ds = T0 L_path (hand-derived below)."""
    dT = 45.0 / R
    for closure in ("classical", "length"):
        losses = [paper(EA=e, closure=closure, rho_A=0.0).speed_loss_rad_s for e in (1e6, 1e8, 1e10)]
        assert losses[-1] < 1e-5
        # loss -> omega1 (T_t - T_s)/EA
        assert losses[-1] * 1e10 == pytest.approx(60.0 * dT, rel=1e-6)

    # closures agree for a stiff belt without slip: zero torque, and mu -> infinity
    for kw in (dict(load_torque=0.0), dict(mu1=1e5, mu2=1e5)):
        a = paper(EA=1e10, closure="classical", rho_A=0.0, **kw)
        b = paper(EA=1e10, closure="length", rho_A=0.0, **kw)
        assert b.tight_N == pytest.approx(a.tight_N, abs=0.01)
        assert b.slack_N == pytest.approx(a.slack_N, abs=0.01)
        assert b.speed_loss_rad_s == pytest.approx(0.0, abs=1e-5)

    # with slip arcs (mu = 0.8): rigid-belt length closure by hand.  Each slip arc
    # carries int T ds = R (T_t - T_s)/mu; stick arcs carry the arrival tension.
    L_span = D
    L_path = 2 * D + 2 * math.pi * R

    def hand(Ts):
        Tt = Ts + dT
        alpha = math.log(Tt / Ts) / 0.8
        return (L_span * (Tt + Ts) + R * (math.pi - alpha) * (Tt + Ts) + 2 * R * dT / 0.8
                - 550.0 * L_path)

    Ts = brentq(hand, 1.0, 550.0, xtol=1e-12)
    b = paper(EA=1e10, closure="length", rho_A=0.0)
    assert b.slack_N == pytest.approx(Ts, abs=1e-3)
    assert b.tight_N == pytest.approx(Ts + dT, abs=1e-3)
    a = paper(EA=1e10, closure="classical", rho_A=0.0)
    assert b.tension_sum_N - a.tension_sum_N == pytest.approx(2 * Ts + dT - 1100.0, abs=1e-3)
    assert b.tension_sum_N - a.tension_sum_N > 10.0  # a real difference, not round-off


# --------------------------------------------------------------------------- balance laws
@pytest.mark.parametrize("closure", ["classical", "length"])
@pytest.mark.parametrize("law", ["ancf", "linear"])
def test_slip_arc_follows_euler_eytelwein(closure, law):
    s = paper(closure=closure, constitutive=law)
    for p in s.pulleys.values():
        g = p.grid(801)
        phi = g["phi_rad"]
        slip = phi > p.stick_arc_rad
        T = g["tension_N"]
        lam = an.stretch_from_tension(T, EA, law)
        v = g["rel_velocity_m_s"] + p.omega_rad_s * p.radius_m  # belt speed
        S = T - (RHOA / lam) * v ** 2  # T - m v^2
        sign = -1.0 if p.role == "driver" else 1.0  # tension falls on the driver
        S_in = p.T_in_N - RHOA * float(an.stretch_from_tension(p.T_in_N, EA, law)) * s.flux_m_s ** 2
        np.testing.assert_allclose(S[slip], S_in * np.exp(sign * p.mu * (phi[slip] - p.stick_arc_rad)), rtol=1e-10)
        np.testing.assert_allclose(S[~slip], S_in, rtol=1e-12)
        # the slip arc ends at the leaving span's tension
        assert T[-1] == pytest.approx(p.T_out_N, rel=1e-10)
        # |f| = mu p on the slip arc, 0 on the stick arc
        np.testing.assert_allclose(np.abs(g["friction_force_N_m"][slip]), p.mu * g["normal_force_N_m"][slip], rtol=1e-12)
        assert np.all(g["friction_force_N_m"][~slip][:-1] == 0.0)


def test_without_mass_tension_ratio_is_exp_mu_alpha():
    s = paper(rho_A=0.0, closure="classical", constitutive="linear")
    for p in s.pulleys.values():
        assert s.tight_N / s.slack_N == pytest.approx(math.exp(p.mu * p.slip_arc_rad), rel=1e-12)
    # classical closure by hand: T0 +- dT/2
    assert s.tight_N == pytest.approx(550.0 + 45.0 / (2 * R), rel=1e-12)
    assert s.slack_N == pytest.approx(550.0 - 45.0 / (2 * R), rel=1e-12)
    # creep by hand: omega2 = omega1 (1 + T_s/EA)/(1 + T_t/EA)
    assert s.driven_omega_rad_s == pytest.approx(60.0 * (1 + s.slack_N / EA) / (1 + s.tight_N / EA), rel=1e-12)


@pytest.mark.parametrize("closure", ["classical", "length"])
def test_friction_times_radius_equals_torque(closure):
    s = paper(closure=closure, R2=0.12, load_torque=-40.0)
    for p in s.pulleys.values():
        g = p.grid(4001)
        torque = p.radius_m * trapz(g["friction_force_N_m"], p.radius_m * g["phi_rad"])
        assert torque == pytest.approx(p.torque_Nm, rel=1e-6)
    assert s.driven.torque_Nm == -40.0
    assert s.driver_torque_Nm == pytest.approx(40.0 * R / 0.12, rel=1e-12)


def test_arc_means_are_the_means_of_the_distributions():
    """:meth:`PulleyState.arc_means` against the mean of :meth:`PulleyState.evaluate` sampled
    finely over each arc: arcs inside the stick arc (no friction), across the stick/slip boundary
    (the friction rises with the arc's share beyond it), inside the slip arc (the cone) and over
    the wrap's ends (clipped), on both pulleys of an unequal drive."""
    s = paper(R2=0.12, load_torque=-40.0)
    for p in s.pulleys.values():
        b = p.stick_arc_rad
        a = np.array([0.3, b - 0.2, b - 0.05, b + 0.1, p.wrap_rad - 0.05, -0.05])
        w = 0.15
        m = p.arc_means(a, a + w)
        for i, ai in enumerate(a):
            lo, hi = max(ai, 0.0), min(ai + w, p.wrap_rad)
            x = lo + (hi - lo) * (np.arange(20000) + 0.5) / 20000
            ev = p.evaluate(x)
            assert m["normal_force_N_m"][i] == pytest.approx(ev["normal_force_N_m"].mean(), rel=1e-6)
            # the sampled mean of an arc across the jump errs by up to one sample's share of it
            jump = p.mu * p.S_in_N / p.radius_m
            assert m["friction_force_N_m"][i] == pytest.approx(ev["friction_force_N_m"].mean(), rel=1e-6,
                                                               abs=2.0 * jump / x.size)
        assert m["friction_force_N_m"][0] == 0.0  # inside the stick arc
        share = (a[2] + w - b) / w  # a third of the arc beyond the boundary
        assert abs(m["friction_force_N_m"][2]) == pytest.approx(share * p.mu * p.S_in_N / p.radius_m, rel=0.05)
        assert abs(m["friction_force_N_m"][3]) == pytest.approx(p.mu * m["normal_force_N_m"][3], rel=1e-12)


@pytest.mark.parametrize("law", ["ancf", "linear"])
def test_length_closure_conserves_unstretched_length(law):
    s = paper(closure="length", constitutive=law, R2=0.1, center_distance=0.3)
    L = 0.0
    for p in s.pulleys.values():
        g = p.grid(4001)
        lam = an.stretch_from_tension(g["tension_N"], EA, law)
        L += trapz(1.0 / lam, p.radius_m * g["phi_rad"])
    L += s.span_length_m * sum(1.0 / float(an.stretch_from_tension(T, EA, law)) for T in (s.tight_N, s.slack_N))
    assert L == pytest.approx(s.natural_length_m, rel=1e-8)
    # and the natural length is that of the stationary belt at T0
    assert s.natural_length_m * float(an.stretch_from_tension(550.0, EA, law)) == pytest.approx(s.path_length_m, rel=1e-14)


def test_natural_length_and_T0_are_equivalent():
    a = paper(closure="length")
    b = paper(closure="length", T0=None, natural_length=a.natural_length_m)
    assert b.T0_N == pytest.approx(550.0, rel=1e-12)
    assert b.tight_N == pytest.approx(a.tight_N, rel=1e-10)
    c = paper(closure="classical", T0=None, natural_length=a.natural_length_m)
    assert c.tension_sum_N == pytest.approx(1100.0, rel=1e-10)
    with pytest.raises(an.AnalyticError):
        paper(T0=None, natural_length=1.1)  # longer than the path: no tension


# --------------------------------------------------------------------------- geometry
def test_unequal_radii_geometry_and_speed_ratio_by_hand():
    R1, R2, Dc = 0.05, 0.10, 0.30
    beta = math.asin(0.05 / 0.30)
    assert beta == pytest.approx(0.16744807921968934, rel=1e-14)
    s = an.steady_state(R1, R2, Dc, EA, 0.0, 0.8, 0.8, 100.0, -10.0, T0=300.0, closure="classical",
                        constitutive="linear", names=("small", "big"))
    small, big = s.pulleys["small"], s.pulleys["big"]
    assert small.wrap_rad == pytest.approx(math.pi - 2 * beta, rel=1e-14)
    assert big.wrap_rad == pytest.approx(math.pi + 2 * beta, rel=1e-14)
    assert s.span_length_m == pytest.approx(math.sqrt(0.0875), rel=1e-14)
    assert s.path_length_m == pytest.approx(2 * math.sqrt(0.0875) + R1 * (math.pi - 2 * beta) + R2 * (math.pi + 2 * beta))
    # tensions 300 +- 50 (dT = 10 N m / 0.1 m); creep by hand
    assert s.tight_N == pytest.approx(350.0, rel=1e-12) and s.slack_N == pytest.approx(250.0, rel=1e-12)
    assert s.driven_omega_rad_s == pytest.approx(100.0 * 0.5 * 1.025 / 1.035, rel=1e-12)
    assert s.speed_loss_rad_s == pytest.approx(50.0 - 50.0 * 1.025 / 1.035, rel=1e-10)
    assert s.driver_torque_Nm == pytest.approx(5.0, rel=1e-12)
    assert small.slip_arc_rad == pytest.approx(math.log(1.4) / 0.8, rel=1e-12)
    # stiff belt: speed ratio -> R1/R2
    st = an.steady_state(R1, R2, Dc, 1e12, 0.0, 0.8, 0.8, 100.0, -10.0, T0=300.0)
    assert st.driven_omega_rad_s == pytest.approx(50.0, rel=1e-9)


def test_gross_slip_reported_with_capacity():
    # classical, no mass: capacity where T_t/T_s = exp(mu * smallest wrap)
    R1, R2, Dc = 0.05, 0.10, 0.30
    th = math.pi - 2 * math.asin(0.05 / 0.30)
    q = math.exp(0.8 * th)
    cap = R2 * 2 * 300.0 * (q - 1) / (q + 1)
    with pytest.raises(an.GrossSlip) as ei:
        an.steady_state(R1, R2, Dc, EA, 0.0, 0.8, 0.8, 100.0, -1.2 * cap, T0=300.0, closure="classical",
                        names=("small", "big"))
    assert ei.value.capacity_Nm == pytest.approx(cap, rel=1e-8)
    assert ei.value.required_Nm == pytest.approx(1.2 * cap)
    assert ei.value.pulley == "small"
    assert isinstance(ei.value, ValueError)
    assert "gross slip" in str(ei.value)
    ok = an.steady_state(R1, R2, Dc, EA, 0.0, 0.8, 0.8, 100.0, -0.99 * cap, T0=300.0, closure="classical")
    assert ok.capacity_Nm == pytest.approx(cap, rel=1e-8)
    # the length closure too, and a torque far beyond (slack span would lose contact)
    with pytest.raises(an.GrossSlip):
        paper(load_torque=-500.0, closure="length")
    with pytest.raises(an.GrossSlip):
        paper(load_torque=-500.0, closure="classical")


def test_reversed_torque_and_reversed_running():
    base = paper(closure="length")
    assert base.tight_span == "driven->driver"
    assert base.driver_torque_Nm == pytest.approx(45.0, rel=1e-12)
    # the driven pulley drives: roles swap, speed loss changes sign
    rev = paper(closure="length", load_torque=20.0)
    assert rev.tight_span == "driver->driven"
    assert rev.driver_torque_Nm == pytest.approx(-20.0, rel=1e-12)
    assert rev.speed_loss_rad_s < 0
    assert rev.driver.T_in_N == pytest.approx(rev.slack_N)
    # running backwards: the mirror image
    mir = paper(closure="length", omega1=-60.0, load_torque=45.0)
    assert mir.tight_N == pytest.approx(base.tight_N, rel=1e-12)
    assert mir.driven_omega_rad_s == pytest.approx(-base.driven_omega_rad_s, rel=1e-12)
    assert mir.speed_loss_rad_s == pytest.approx(-base.speed_loss_rad_s, rel=1e-12)
    assert mir.driver_torque_Nm == pytest.approx(-45.0, rel=1e-12)


# --------------------------------------------------------------------------- drive files
def test_from_drive_example():
    d = load_drive(EXAMPLE)
    s = an.steady_state_from_drive(d, closure="classical")
    assert set(s.pulleys) == {"driver", "driven"}
    assert s.pulleys["driver"].role == "driver"
    assert s.pulleys["driver"].wrap_rad == pytest.approx(math.pi)
    assert s.driven_torque_Nm == -45.0 and s.driver_omega_rad_s == 60.0
    assert s.EA_N == pytest.approx(1e4) and s.rho_A_kg_m == pytest.approx(0.1036)
    assert s.tension_sum_N == pytest.approx(1100.0, rel=1e-12)
    assert s.tight_N - s.slack_N == pytest.approx(45.0 / R, abs=0.2)  # + centrifugal correction
    j = s.to_json_dict()
    for key in ("closure", "tight_N", "slack_N", "driver_omega_rad_s", "driven_omega_rad_s",
                "speed_loss_rad_s", "driver_torque_Nm", "pulleys"):
        assert key in j
    for p in j["pulleys"].values():
        assert {"wrap_deg", "stick_arc_deg", "slip_arc_deg"} <= set(p)
        assert p["stick_arc_deg"] + p["slip_arc_deg"] == pytest.approx(p["wrap_deg"])
    json.dumps(j)


def _write(tmp_path, text, name="d.toml"):
    f = tmp_path / name
    f.write_text(text)
    return f


THIRD = """
[[pulleys]]
name = "idler"
center_m = [0.126, 0.3]
radius_m = 0.03
inertia_kg_m2 = 0.001
"""


def test_from_drive_rejects_other_layouts(tmp_path):
    text = EXAMPLE.read_text()
    three = text.replace("[contact]", THIRD + "\n[contact]")
    with pytest.raises(an.AnalyticError, match="exactly two pulleys"):
        an.steady_state_from_drive(load_drive(_write(tmp_path, three)))
    two_speed = text.replace('kind = "torque", profile = { type = "ramp", value = -45.0, ramp_time_s = 0.3 }',
                             'kind = "speed", profile = { type = "constant", value = 50.0 }')
    with pytest.raises(an.AnalyticError, match="'speed'"):
        an.steady_state_from_drive(load_drive(_write(tmp_path, two_speed, "e.toml")))


# --------------------------------------------------------------------------- CLI
def cli(argv) -> int:
    parser = argparse.ArgumentParser(prog="beltdrive")
    sub = parser.add_subparsers(dest="command")
    an.add_parser(sub)
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_table_and_json(tmp_path, capsys):
    out = tmp_path / "a.json"
    assert cli(["analytic", str(EXAMPLE), "--closure", "classical", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "tight span tension" in text and "speed loss" in text and "driver" in text and "stick/slip" in text
    j = json.loads(out.read_text())
    assert j["closure"] == "classical" and j["constitutive"] == "ancf"
    assert j["tight_N"] + j["slack_N"] == pytest.approx(1100.0)
    assert j["speed_loss_rad_s"] == pytest.approx(
        j["driver_omega_rad_s"] * j["pulleys"]["driver"]["radius_m"] / j["pulleys"]["driven"]["radius_m"]
        - j["driven_omega_rad_s"])
    assert j["pulleys"]["driven"]["wrap_deg"] == pytest.approx(180.0)
    assert cli(["analytic", str(EXAMPLE), "--constitutive", "linear", "--json", str(out)]) == 0
    j2 = json.loads(out.read_text())
    assert j2["closure"] == "length" and j2["constitutive"] == "linear"


def test_cli_errors_and_gross_slip(tmp_path, capsys):
    assert cli(["analytic", str(tmp_path / "missing.toml")]) == 2
    assert capsys.readouterr().err.startswith("error: ")
    # issue 12: a three-pulley layout is no longer rejected; `analytic` solves any layout
    three = EXAMPLE.read_text().replace("[contact]", THIRD + "\n[contact]")
    assert cli(["analytic", str(_write(tmp_path, three))]) == 0
    assert "idler -> driver" in capsys.readouterr().out
    assert cli(["analytic", str(_write(tmp_path, three)), "--closure", "classical"]) == 2
    assert "two-pulley rule" in capsys.readouterr().err
    heavy = EXAMPLE.read_text().replace("value = -45.0", "value = -500.0")
    assert cli(["analytic", str(_write(tmp_path, heavy, "h.toml"))]) == 3
    err = capsys.readouterr().err
    assert err.startswith("gross slip: required torque 500 N m exceeds capacity ")
    assert "slips on its whole wrap)" in err  # the pulley named, as for any layout
    assert "Traceback" not in err


# --------------------------------------------------------------------------- comparison with a simulation
def _synthetic_results():
    import xarray as xr

    time = np.round(np.arange(0.0, 1.51, 0.1), 10)
    ncp = 4
    pul = np.tile(np.array([0, 1, -1, 1]), (time.size, 1))
    ang = np.tile(np.radians([30.0, 100.0, np.nan, 170.0]), (time.size, 1))
    fN = np.tile(np.array([1.0, 2.0, 0.0, 3.0]), (time.size, 1)) * 1e3
    fT = np.tile(np.array([0.0, -500.0, 0.0, -800.0]), (time.size, 1))
    gT = np.tile(np.array([0.0, 0.0, 0.0, 0.05]), (time.size, 1))
    cs = np.tile(np.array([3, 3, 0, 2]), (time.size, 1))
    dims = ("time", "cp")
    return xr.Dataset(
        {
            "contact_pulley": (dims, pul),
            "contact_wrap_angle_rad": (dims, ang),
            "contact_set": (dims, cs),
            "f_N_N_m": (dims, fN),
            "f_T_N_m": (dims, fT),
            "gT_dot_m_s": (dims, gT),
        },
        coords={"time": time, "cp": np.arange(ncp)},
    )


def test_compare_with_simulation_synthetic(tmp_path):
    ds = _synthetic_results()
    d = load_drive(EXAMPLE)
    cmp = an.compare_with_simulation(ds, d, "driven")
    sim = cmp["simulation"]
    assert cmp["window_s"] == (1.0, 1.5)
    nt = 6  # t = 1.0, 1.1, ..., 1.5
    assert sim["angle_deg"].size == 2 * nt
    np.testing.assert_allclose(np.sort(np.unique(np.round(sim["angle_deg"], 9))), [100.0, 170.0])
    assert set(np.unique(sim["f_T_N_m"])) == {-500.0, -800.0}
    assert np.all((sim["time_s"] >= 1.0) & (sim["time_s"] <= 1.5))
    ana = cmp["analytic"]
    assert ana["angle_deg"][0] == 0.0 and ana["angle_deg"][-1] == pytest.approx(180.0)
    for key in ("normal_force_N_m", "friction_force_N_m", "rel_velocity_m_s"):
        assert ana[key].shape == ana["angle_deg"].shape
    assert np.all(ana["friction_force_N_m"] <= 0.0)  # driven: friction on the belt backwards
    assert np.all(ana["rel_velocity_m_s"] >= 0.0)  # driven: belt faster than pulley on the slip arc
    assert cmp["stick_arc_deg"] + cmp["slip_arc_deg"] == pytest.approx(180.0)

    # from a file, another window and pulley
    path = tmp_path / "results.nc"
    ds.to_netcdf(path)
    cmp2 = an.compare_with_simulation(path, d, "driver", window=(0.0, 0.35))
    assert cmp2["simulation"]["angle_deg"].size == 4
    np.testing.assert_allclose(cmp2["simulation"]["angle_deg"], 30.0)
    assert np.all(cmp2["analytic"]["friction_force_N_m"] >= 0.0)
    with pytest.raises(an.AnalyticError):
        an.compare_with_simulation(ds, d, "nope")


def test_plot_comparison(tmp_path):
    pytest.importorskip("matplotlib")
    cmp = an.compare_with_simulation(_synthetic_results(), load_drive(EXAMPLE), "driven")
    out = an.plot_comparison(cmp, tmp_path / "cmp.png")
    assert out.exists() and out.stat().st_size > 0


@pytest.mark.parametrize("settings", [
    {"belt.thickness_m": 0.005},
    {"belt.thickness_m": 0.004, "pulleys.driver.groove_angle_rad": 0.698, "pulleys.driven.groove_angle_rad": 0.698},
])
def test_two_pulley_theory_of_a_drive_takes_its_thickness_and_grooves(settings):
    """``steady_state_from_drive`` (what ``compare_with_simulation`` and the report's ideal contact
    use) runs the belt at the centreline radius and takes the groove's wedge factor, as the
    simulation's contact does: on a two-pulley drive with unequal radii it is the layout theory
    without bending stiffness."""
    import tomllib

    from beltdrive.layout_steady import layout_steady_state
    from beltdrive.model import parse_drive
    from beltdrive.sweep import apply_setting

    data = tomllib.loads(EXAMPLE.read_text())
    for k, v in {"pulleys.driven.radius_m": 0.12, "pulleys.driven.center_m": [0.35, 0.0], **settings}.items():
        apply_setting(data, k, v)
    drive = parse_drive(data)
    two = an.steady_state_from_drive(drive).to_json_dict()
    lay = layout_steady_state(drive, bending=False).to_json_dict()
    for key in ("tight_N", "slack_N", "natural_length_m", "path_length_m", "driver_torque_Nm"):
        assert two[key] == pytest.approx(lay[key], rel=1e-9), key
    R = drive.pulleys[0].radius_m + 0.5 * settings["belt.thickness_m"]
    assert two["pulleys"]["driver"]["radius_m"] == pytest.approx(R, rel=1e-12)
