"""The belt's bending stiffness in the analytical steady state of a layout (issue 12, item 5):
the elastica junction of a span and a wrap against a numerical integration of the elastica, the
junctions of a layout (wrap and point contact), the steady state's relations with bending, the
limit EI -> 0, and the simulated rest state of a tensioner against the analytic one.

Each check is independent of the formula it checks: the elastica by ``scipy.integrate.solve_ivp``
of ``EI theta'' = S sin(theta)``; the layout relations by hand; the rest state by the simulator
(ANCF belt with the same EI, released away from equilibrium)."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from beltdrive.analytic import stretch_from_tension
from beltdrive.layout_steady import elastica_tail, hub_loads, junctions, layout_path, layout_steady_state, rest_state
from beltdrive.model import parse_drive
from test_layout_steady import _pulley, _torque


# --------------------------------------------------------------------------- the elastica junction
def _integrated_tail(EI: float, R: float, S: float) -> dict:
    """The tail from far along the span (theta = 1e-9 on its decaying branch) back to where its
    curvature reaches 1/R: EI theta'' = S sin(theta) (the force S along the straight part, theta
    the belt's angle to it), integrated backwards (stable for the decaying mode).  Returns the
    angle there, its distance from the straight line and the extra belt length over the
    projection on the line."""
    lam = math.sqrt(EI / S)

    def f(s, y):  # y = theta, theta', x, y_, length excess
        th, dth = y[0], y[1]
        return [dth, S / EI * math.sin(th), math.cos(th), math.sin(th), 1.0 - math.cos(th)]

    def reach(s, y):
        return abs(y[1]) - 1.0 / R

    reach.terminal = True
    th0 = 1e-9
    y0 = [th0, -th0 / lam, 0.0, 0.0, 0.0]  # theta' = -theta / lam: the decaying branch (s forward)
    sol = solve_ivp(f, (0.0, -60.0 * lam), y0, events=reach, rtol=1e-12, atol=1e-15, max_step=lam / 20)
    assert sol.status == 1, sol.message
    th, _, x, y, ex = sol.y_events[0][0]
    return {"theta_c": th, "offset": abs(y), "excess": abs(ex)}


@pytest.mark.parametrize("EI,R,S", [(0.0208, 0.08125, 300.0), (0.03, 0.030, 430.0), (0.03, 0.0372, 216.0),
                                     (0.2, 0.05, 300.0)])
def test_the_wrap_junction_against_the_integrated_elastica(EI, R, S):
    num = _integrated_tail(EI, R, S)
    th, standoff, free = elastica_tail(EI, R, S)
    assert th == pytest.approx(num["theta_c"], rel=1e-7)
    # the centre's distance from the straight line: R cos(theta_c) + the lift-off point's offset
    assert R + standoff == pytest.approx(R * math.cos(num["theta_c"]) + num["offset"], rel=1e-9)
    assert standoff == pytest.approx(EI / (2 * S * R), rel=1e-12)
    # foot -> lift-off: R sin(theta_c) along the line plus the belt's excess over its projection
    assert free == pytest.approx(R * math.sin(num["theta_c"]) + num["excess"], rel=1e-7)


def test_point_contact_tail_joins_the_wrap_tail_at_the_wrap_angle():
    EI, R, S = 0.03, 0.035, 300.0
    th_c, off_c, free_c = elastica_tail(EI, R, S)
    th, off, free = elastica_tail(EI, R, S, th_c)
    assert (th, off, free) == pytest.approx((th_c, off_c, free_c), rel=1e-12)
    # a smaller turning: the belt stands off less and touches at a point with curvature below 1/R
    th2, off2, _ = elastica_tail(EI, R, S, 0.5 * th_c)
    assert 0.0 < off2 < off_c and 2.0 / math.sqrt(EI / S) * math.sin(th2 / 2) < 1.0 / R
    with pytest.raises(ValueError):
        elastica_tail(EI, 0.004, S)  # sqrt(EI/S) = 0.01 m >= 2 R: no wrap


# --------------------------------------------------------------------------- junctions of a layout
def _drive(pulleys, EI_factor=1.0, T0=600.0, **belt):
    b = {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "area_m2": 1e-4, "inertia_m4": 2.08e-10 * EI_factor,
         "elements": 40, "initial_tension_N": T0}
    b.update(belt)
    return parse_drive({"name": "t", "belt": b, "pulleys": pulleys, "solver": {"step_s": 1e-5, "t_end_s": 0.1}})


_SPEED = {"kind": "speed", "profile": {"type": "constant", "value": 50.0}}


def test_two_equal_pulleys_at_one_tension_lose_theta_c_of_wrap_at_each_junction():
    EI, S = 0.0208, 400.0
    drive = _drive([_pulley("a", (0.0, 0.0), 0.08, _SPEED), _pulley("b", (0.3, 0.0), 0.08, _torque(-1.0))])
    path = layout_path(drive)
    g = junctions(path, EI, np.full(2, S))
    th_c, standoff, free = elastica_tail(EI, 0.08, S)
    np.testing.assert_allclose(g.contact_arc_rad, math.pi - 2 * th_c, rtol=1e-12)
    np.testing.assert_allclose(g.theta_in_rad, th_c, rtol=1e-12)
    # equal radii: the straight parts stay parallel to the centre line, standing off by EI/(2SR)
    np.testing.assert_allclose(np.abs(g.directions[:, 0]), 1.0, rtol=1e-14)
    np.testing.assert_allclose(g.free_length_m, 0.3 + 2 * free, rtol=1e-12)
    F = hub_loads(None, np.full(2, S), g.directions)
    np.testing.assert_allclose(np.abs(F[:, 0]), 2 * S, rtol=1e-12)
    assert standoff == pytest.approx(EI / (2 * S * 0.08))


def test_a_back_idler_with_a_small_turning_is_touched_at_a_point_where_both_tails_meet():
    # the belt turns by about 16 deg over the back idler: less than its two wrap tails' 2 theta_c
    ps = [_pulley("a", (0.0, 0.0), 0.06, _SPEED), _pulley("idl", (0.2, 0.055), 0.03, wrap="back"),
          _pulley("b", (0.4, 0.0), 0.06, _torque(-1.0)), _pulley("c", (0.2, -0.25), 0.06, _torque(-1.0))]
    drive = _drive(ps, route=["a", "c", "b", "idl"])
    path = layout_path(drive)
    EI = 0.03
    S = np.array([300.0, 280.0, 500.0, 450.0])  # span i leaves pulley i (route order)
    g = junctions(path, EI, S)
    i = 3  # the idler: arriving span 2, leaving span 3
    assert g.contact_arc_rad[i] == 0.0 and np.all(g.contact_arc_rad[:3] > 0)
    # turning of the belt over the idler = the angle between its two straight parts
    t_in, t_out = g.directions[2], g.directions[3]
    turn = abs(math.atan2(t_in[0] * t_out[1] - t_in[1] * t_out[0], t_in @ t_out))
    assert g.theta_in_rad[i] + g.theta_out_rad[i] == pytest.approx(turn, rel=1e-10)
    # one curvature at the point: (2/lam) sin(theta/2) on both tails, below 1/R
    k_in = 2 / math.sqrt(EI / S[2]) * math.sin(g.theta_in_rad[i] / 2)
    k_out = 2 / math.sqrt(EI / S[3]) * math.sin(g.theta_out_rad[i] / 2)
    assert k_in == pytest.approx(k_out, rel=1e-10) and k_in < 1 / 0.03
    assert turn < sum(elastica_tail(EI, 0.03, s)[0] for s in S[2:])
    # the hub load of a point contact is the vector sum of the two span tensions
    F = hub_loads(None, S, g.directions)[i]
    assert math.hypot(*F) == pytest.approx(math.hypot(*(S[3] * t_out - S[2] * t_in)), rel=1e-14)


# --------------------------------------------------------------------------- the steady state
def _triangle(EI_factor=1.0, **belt):
    ps = [_pulley("drv", (0.0, 0.0), 0.08, _SPEED), _pulley("l1", (0.35, 0.0), 0.06, _torque(-20.0)),
          _pulley("l2", (0.15, 0.30), 0.05, _torque(-10.0))]
    return _drive(ps, EI_factor, **belt)


def test_steady_state_with_bending_keeps_the_torque_balance_and_takes_the_wrap_force_S_minus_3c():
    drive = _triangle(10.0)  # EI = 0.208 N m^2: c = EI / (2 R^2) = 16-42 N
    ls = layout_steady_state(drive, centrifugal=False)  # S = T
    EI, EA = 0.208, 1e4
    lam = lambda T: float(stretch_from_tension(T, EA))
    for name, p in ls.pulleys.items():
        # the wrap's constitutive force: N = S - 3 lam^3 EI / (2 R^2) (the belt's bending law)
        N = lambda S: S - 3.0 * lam(S) ** 3 * EI / (2 * p.radius_m ** 2)
        # the torque balance does not see it
        if name != "drv":
            assert p.torque_Nm == pytest.approx(p.radius_m * (p.S_in_N - p.S_out_N), rel=1e-9)
        # Euler-Eytelwein on the wrap's force
        assert p.slip_arc_rad == pytest.approx(abs(math.log(N(p.S_in_N) / N(p.S_out_N))) / 0.8, rel=1e-9)
        # creep: the stick arc runs with the belt at the wrap's arriving force
        assert abs(p.omega_rad_s) * p.radius_m / lam(N(p.S_in_N)) == pytest.approx(ls.flux_m_s, rel=1e-9)
    # the wrap each pulley touches is shorter than the straight path's by the two tails' theta_c
    straight = layout_steady_state(drive, centrifugal=False, bending=False)
    for name in ls.pulleys:
        assert ls.pulleys[name].wrap_rad < straight.pulleys[name].wrap_rad - math.radians(5)


def test_bending_steady_state_tends_to_the_straight_one_as_EI_goes_to_zero():
    """The lift-off angle theta_c grows as sqrt(EI): where a wrap ends earlier its stick arc is
    shorter, and the belt there runs free at the span's stretch, so the tensions leave the
    straight-span solution as sqrt(EI) (measured: 100x the EI, 10x the difference)."""
    b = layout_steady_state(_triangle(), bending=False)
    d = []
    for f in (1e-8, 1e-6):
        a = layout_steady_state(_triangle(f))
        d.append(max(abs(sa.tension_N - sb.tension_N) for sa, sb in zip(a.spans, b.spans)))
        for n in a.pulleys:
            assert a.pulleys[n].omega_rad_s == pytest.approx(b.pulleys[n].omega_rad_s, rel=1e-6)
            assert a.pulleys[n].stick_arc_rad == pytest.approx(b.pulleys[n].stick_arc_rad, abs=1e-3)
    assert d[0] < 1e-6 * b.slack_N
    assert 8.0 < d[1] / d[0] < 12.5, d


# --------------------------------------------------------------------------- against the simulator
def test_simulated_rest_angle_of_a_tensioner_arm_is_the_bending_rest_state():
    """The tensioner test drive of tests/test_tensioner_sim.py with the paper's bending stiffness
    (EI = 0.0208 N m^2, a hundred times that test's): frictionless belt, driver held, released
    1.3 deg from its equilibrium (the preload shifted by 2 N m at the start).  Measured: it settles
    at 156.85 deg (36 elements; 156.82 at 54 and 72), 0.07 deg from the analytic rest state with
    bending (156.78; with a Kirchhoff rod's wrap force, BENDING_FORCE_FACTOR 1: 156.63) and
    0.78 deg from the straight-span one (156.06)."""
    from test_tensioner_sim import _arm_index, _test_drive

    from beltdrive.engine import SaveAt, build, integrate
    from beltdrive.results import Recorder

    d = _test_drive(36, 1.5e-5)
    d["belt"]["inertia_m4"] = 2.08e-10
    for p in d["pulleys"]:
        p["friction"] = 0.0
    d["pulleys"][0]["drive"] = {"kind": "speed", "profile": {"type": "constant", "value": 0.0}}
    d["pulleys"][2]["drive"] = {"kind": "free"}
    d["pulleys"][1]["tensioner"]["damping_N_m_s"] = 0.2
    shifted = copy.deepcopy(d)
    shifted["pulleys"][1]["tensioner"]["preload_Nm"] = -11.0
    s = build(parse_drive(shifted))
    model = s.model._replace(arms=s.model.arms._replace(preload=np.array([-9.0])))
    s = dataclasses.replace(s, model=model)
    d_len = copy.deepcopy(d)
    d_len["belt"].pop("initial_tension_N")
    d_len["belt"]["natural_length_m"] = s.mesh.natural_length
    phi_b = rest_state(parse_drive(d_len)).arm_angle_rad
    phi_s = rest_state(parse_drive(d_len), bending=False).arm_angle_rad
    ia, _ = _arm_index(s)
    phi0 = s.y0[2 * s.layout.nq + ia]
    assert abs(phi0 - phi_b) > math.radians(1.0)
    rec = Recorder(s, record_nodes=False)
    res = integrate(s.model, s.data, s.y0, 0.2, 1.5e-5, SaveAt.interval(1e-3, 1.5e-5), rec)
    assert res.success, res.message
    t = np.asarray(rec.times)
    phi = float(np.mean(np.stack(rec.data["arm_angle_rad"])[t >= 0.17, 0]))
    assert abs(phi - phi_b) < math.radians(0.1), (math.degrees(phi), math.degrees(phi_b), math.degrees(phi_s))
    assert abs(phi - phi_s) > math.radians(0.3), (math.degrees(phi), math.degrees(phi_s))
