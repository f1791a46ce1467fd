"""Moreau-Jean time stepping (issue 10): the compiled step (:mod:`beltdrive.engine.moreau`)
against its dense NumPy prototype (:mod:`beltdrive.oracle.moreau`), the impulse-level LCP
solutions (complementarity, friction interval, sticking exactly), a belt wrapped at rest
(penetration bounded, no creep) and the drive-file keys.  The stick/slip ring test with this
method is in ``test_contact_friction.py``; the tangents in ``test_tangent.py``.  No timing is
asserted: speed lives in ``benchmarks/bench.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.engine.belt import gather_elements
from beltdrive.engine.bodies import body_kinematics, wheel_torques
from beltdrive.engine.constants import SET_STICKING
from beltdrive.engine.contact import contact_kinematics
from beltdrive.engine.moreau import moreau_steps
from beltdrive.engine.moreau_system import with_moreau
from beltdrive.model import load_drive, parse_drive
from beltdrive.oracle.moreau import MoreauJeanPrototype

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
H = 1e-4  # the tests' step (shorter than the example's 2.5e-4 s)


def _drive(n_el=12, **solver):
    d = load_drive(EXAMPLES / "cepon2009_moreau.toml")
    return d.model_copy(update={"belt": d.belt.model_copy(update={"elements": n_el}),
                                "solver": d.solver.model_copy(update=solver)})


def test_example_selects_moreau_jean():
    d = load_drive(EXAMPLES / "cepon2009_moreau.toml")
    assert d.solver.integrator == "moreau_jean" and d.solver.theta == 0.503 and d.solver.step_s == 2.5e-4
    assert d.solver.gap_stabilisation == 0.5
    assert load_drive(EXAMPLES / "cepon2009_steady.toml").solver.integrator == "rk4"


def test_simulate_runs_the_example_with_moreau_jean():
    """``simulate`` of the example (its first 200 steps, a sample every 20): integrated by
    Moreau-Jean (one contact LCP per step), and a sample's belt torque is the mean of the
    torque impulses of the steps since the previous sample."""
    from beltdrive.simulation import simulate

    d = load_drive(EXAMPLES / "cepon2009_moreau.toml")
    d = d.model_copy(update={"solver": d.solver.model_copy(update={"output_interval_s": 20 * d.solver.step_s})})
    out = simulate(d, progress=False, t_end=200 * d.solver.step_s)
    assert out.success, out.integration.message
    assert type(out.system).__name__ == "MoreauSystem"
    assert out.summary["contact"]["lcp_solves"] == 200 and out.summary["contact"]["lcp_failures"] == 0
    # the same 200 steps by hand, summing the torque impulses of the last 20
    sysm = with_moreau(build(d))
    h = d.solver.step_s
    k, y, st = moreau_steps(sysm.model, sysm.data, sysm.y0.copy(), 0.0, h, 0, 180, sysm.par)
    imp = np.zeros(2)
    for k0 in range(180, 200):
        k, y, st = moreau_steps(sysm.model, sysm.data, y, 0.0, h, k0, k0 + 1, sysm.par)
        imp += wheel_torques(sysm.model, sysm.par.last_Q)  # the generalised impulse on the wheels
    np.testing.assert_allclose(out.recorder.data["belt_torque_Nm"][-1], imp / (20 * h), rtol=1e-9)
    np.testing.assert_allclose(out.integration.y, y, rtol=0, atol=1e-12 * np.abs(y).max())
    assert np.any(out.recorder.data["contact_set"][-1] == SET_STICKING)


def test_sample_takes_torques_and_arm_moment_from_the_impulses():
    """A Moreau-Jean sample of a drive with a tensioner arm (24 elements, 200 steps, a sample
    every 20): the belt torques and the arm's belt moment are the means of the step impulses
    since the previous sample, not an acceleration-level LCP at the sampled state."""
    from beltdrive.simulation import simulate

    d = load_drive(EXAMPLES / "tensioner_three_pulley.toml")
    h = 5e-5
    d = d.model_copy(update={"belt": d.belt.model_copy(update={"elements": 24}),
                             "solver": d.solver.model_copy(update={"integrator": "moreau_jean", "step_s": h,
                                                                   "output_interval_s": 20 * h})})
    out = simulate(d, progress=False, t_end=200 * h)
    assert out.success, out.integration.message
    sysm = with_moreau(build(d))
    k, y, st = moreau_steps(sysm.model, sysm.data, sysm.y0.copy(), 0.0, h, 0, 180, sysm.par)
    Q = np.zeros(sysm.model.layout.nb)
    for k0 in range(180, 200):
        k, y, st = moreau_steps(sysm.model, sysm.data, y, 0.0, h, k0, k0 + 1, sysm.par)
        Q += sysm.par.last_Q
    Q /= 20 * h
    bodies = sysm.model.bodies
    arms = np.flatnonzero(bodies.arm >= 0)
    assert arms.size == 1
    rec = out.recorder.data
    np.testing.assert_allclose(rec["arm_belt_moment_Nm"][-1], Q[bodies.dof0[arms] + 1], rtol=1e-9)
    np.testing.assert_allclose(rec["belt_torque_Nm"][-1], wheel_torques(sysm.model, Q), rtol=1e-9)
    assert np.all(np.isfinite(rec["span_tension_N"][-1])) and np.all(np.isfinite(rec["gN_m"][-1]))
    # the recorded gaps are those to the pulleys themselves (the sample takes them from the
    # kinematics with the look-ahead radii and adds the look-ahead back)
    model = sysm.model
    nq, nb = model.layout.nq, model.layout.nb
    yf = out.integration.y
    bs = body_kinematics(model, 200 * h, yf[2 * nq:2 * nq + nb].copy(), yf[2 * nq + nb:].copy())
    conn = model.belt.conn
    kin = contact_kinematics(model.contact, model.pulleys, model.bodies, bs, gather_elements(yf[:nq], conn),
                             gather_elements(yf[nq:2 * nq], conn))
    assert np.min(kin.g_all) < 0.0 < np.max(kin.g_all)
    np.testing.assert_allclose(rec["gN_m"][-1], kin.g_all, rtol=0, atol=1e-15)


def test_contact_forces_of_the_samples_are_interval_means_or_the_last_step():
    """``output.contact_forces``: a Moreau-Jean sample every 20 steps holds the mean of the 20
    steps' contact impulses over their time ("interval_mean", the default), or the last step's
    impulses over its step ("last_step"); the latter are the samples of a run that records every
    step, at the same times, to the last digit (the trajectory does not depend on the output)."""
    from beltdrive.simulation import simulate

    d = load_drive(EXAMPLES / "tensioner_three_pulley.toml")
    h, n = 5e-5, 200

    def run(every, forces):
        dd = d.model_copy(update={
            "belt": d.belt.model_copy(update={"elements": 24}),
            "solver": d.solver.model_copy(update={"integrator": "moreau_jean", "step_s": h,
                                                  "output_interval_s": every * h}),
            "output": d.output.model_copy(update={"contact_forces": forces})})
        out = simulate(dd, progress=False, t_end=n * h)
        assert out.success, out.integration.message
        rec = out.recorder
        return np.asarray(rec.times), {"summary": out.summary, **{k: np.stack(rec.data[k]) for k in
                                       ("lambda_N_N", "lambda_T_N", "f_T_N_m", "f_N_N_m", "hub_load_N",
                                        "hub_load_x_N", "hub_load_y_N", "belt_torque_Nm", "contact_set",
                                        "arm_angle_rad", "arm_belt_moment_Nm")}}

    t1, every_step = run(1, "interval_mean")
    t20, last = run(20, "last_step")
    _, mean = run(20, "interval_mean")
    at = np.searchsorted(t1, t20 - 1e-12)
    np.testing.assert_allclose(t1[at], t20, rtol=0, atol=1e-12)
    for key in ("lambda_N_N", "lambda_T_N", "f_T_N_m", "f_N_N_m", "hub_load_N", "contact_set"):
        np.testing.assert_allclose(last[key], every_step[key][at], rtol=1e-12, atol=1e-9, err_msg=key)
    # the belt torques stay interval means
    np.testing.assert_allclose(mean["belt_torque_Nm"], last["belt_torque_Nm"], rtol=1e-12)
    # the default: each sample's impulses are the mean of the 20 steps before it, for the points
    # that were in contact at every one of them
    for j in range(1, len(t20)):
        window = every_step["lambda_N_N"][at[j] - 19:at[j] + 1]
        closed = np.all(window > 0.0, axis=0)
        assert closed.sum() > 20
        for key in ("lambda_N_N", "lambda_T_N"):
            np.testing.assert_allclose(mean[key][j, closed], every_step[key][at[j] - 19:at[j] + 1, closed].mean(0),
                                       rtol=1e-9, atol=1e-9, err_msg=key)
    # the hub loads are the mean of the 20 steps' hub loads, of every point that touched the pulley
    # in the interval, each along its own step's directions (the sample's directions would turn
    # them with the belt, and the points that left the contact would be missing)
    for j in range(1, len(t20)):
        for key in ("hub_load_x_N", "hub_load_y_N"):
            np.testing.assert_allclose(mean[key][j], every_step[key][at[j] - 19:at[j] + 1].mean(0), rtol=1e-9,
                                       atol=1e-9, err_msg=key)
    # so the arm's belt moment is the moment of its pulley's hub load about the pivot, on the means
    # too (measured before: 5 % apart on this drive's full run, 63 % on the FEAD)
    from beltdrive.layout_checks import arm_centre

    p = next(q for q in d.pulleys if q.name == "tensioner")
    k = [q.name for q in d.pulleys].index("tensioner")
    for j in range(1, len(t20)):
        r = arm_centre(p, mean["arm_angle_rad"][j, 0]) - np.asarray(p.tensioner.pivot_m)
        moment = r[0] * mean["hub_load_y_N"][j, k] - r[1] * mean["hub_load_x_N"][j, k]
        assert moment == pytest.approx(mean["arm_belt_moment_Nm"][j, 0], rel=1e-3, abs=1e-3)
    # and they differ from the last step's where the forces change within the interval
    assert np.max(np.abs(mean["lambda_T_N"] - last["lambda_T_N"])) > 1e-3
    # summary.json says which (beltdrive.report.contact_force_samples)
    assert last["summary"]["contact_force_samples"] == {"kind": "last_step", "step_s": h}
    assert mean["summary"]["contact_force_samples"] == {"kind": "interval_mean", "interval_s": pytest.approx(20 * h),
                                                        "steps": 20}


@pytest.mark.parametrize("bad, field", [({"integrator": "euler"}, "integrator"), ({"theta": 0.4}, "theta"),
                                        ({"theta": 1.5}, "theta"), ({"gap_stabilisation": 0.0}, "gap_stabilisation"),
                                        ({"gap_stabilisation": 1.5}, "gap_stabilisation")])
def test_bad_solver_keys_are_refused(bad, field):
    base = {"belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "area_m2": 1e-4, "inertia_m4": 2e-10,
                     "elements": 8, "natural_length_m": 1.0, "ring": {"center_m": [0, 0], "radius_m": 0.16}},
            "solver": {"step_s": 1e-4, "t_end_s": 0.01, **bad}}
    with pytest.raises(Exception) as e:
        parse_drive(base)
    assert field in str(e.value)


@pytest.fixture(scope="module")
def running():
    """The 12-element paper drive after 0.05 s of Moreau-Jean (driver at 10 rad/s, load ramping):
    the compiled system and its state."""
    sysm = with_moreau(build(_drive()))
    k, y, st = moreau_steps(sysm.model, sysm.data, sysm.y0.copy(), 0.0, H, 0, 500, sysm.par)
    assert st == 0 and k == 500
    return sysm, y


def test_compiled_step_matches_the_prototype(running):
    """Same model, data and state: 20 steps of both agree to round-off (they take the same
    decisions; the factorisations differ, envelope LU against LAPACK, so ~1e-12 relative per
    step; 1e-9 allows for growth over the steps and is far below any modelling difference)."""
    sysm, y0 = running
    a = sysm.copy()
    b = sysm.copy()
    proto = MoreauJeanPrototype(b, theta=a.par.theta, gamma=a.par.gamma, lookahead_m=a.par.lookahead)
    k, ya, st = moreau_steps(a.model, a.data, y0.copy(), 500 * H, H, 0, 20, a.par)
    yb = y0.copy()
    for i in range(20):
        yb, info = proto.step(500 * H + i * H, yb, H)
        assert info.status == 0
    scale = np.abs(y0).max()
    assert np.abs(ya - yb).max() <= 1e-9 * scale
    np.testing.assert_array_equal(a.data.memN, b.data.memN)
    np.testing.assert_array_equal(a.data.memK, b.data.memK)


def test_impulse_lcp_solutions(running):
    """Every step's impulses: P_N >= 0, U_N+ + gamma g / (h theta) >= 0 and complementary; |P_T| <= mu P_N;
    sticking points end the step with U_T+ = 0 (solver precision, no tolerance band), sliding
    points carry P_T = -mu P_N sign(U_T+)."""
    sysm, y0 = running
    s = sysm.copy()
    proto = MoreauJeanPrototype(s, theta=s.par.theta, gamma=s.par.gamma)
    y = y0.copy()
    n_stick = n_slide = 0
    for i in range(15):
        y, info = proto.step(500 * H + i * H, y, H)
        assert info.status == 0
        PN, PT, UN, UT, mu = info.PN, info.PT, info.UN, info.UT, info.mu
        yN = UN + proto.gamma * info.gN / (H * proto.theta)
        vs = np.abs(UN).max() + np.abs(yN - UN).max()  # velocity scale
        ps = PN.max()  # impulse scale
        assert PN.min() >= -1e-9 * ps
        assert yN.min() >= -1e-8 * vs
        assert np.abs(PN * yN).max() <= 1e-8 * ps * vs
        assert np.all(np.abs(PT) <= mu * PN * (1 + 1e-9) + 1e-12 * ps)
        stick = info.sets == SET_STICKING
        on = PN > 1e-9 * ps
        assert np.abs(UT[stick & on]).max(initial=0.0) <= 1e-8 * vs
        slide = on & ~stick & (np.abs(UT) > 1e-8 * vs)
        np.testing.assert_allclose(PT[slide], -mu[slide] * PN[slide] * np.sign(UT[slide]), rtol=1e-9,
                                   atol=1e-12 * ps)
        n_stick += int(np.sum(stick & on))
        n_slide += int(np.sum(slide))
    assert n_stick > 0 and n_slide > 0  # both kinds were checked


def _at_rest(n_el=12):
    data = _drive(n_el).model_dump(mode="json", exclude_none=True)
    for p in data["pulleys"]:
        p["drive"]["profile"] = {"type": "constant", "value": 0.0}
    return parse_drive(data)


def _angles_on_pulleys(sysm, y, nodes_on):
    """Angle of each node about its pulley's joint, relative to the pulley's angle [rad]."""
    nq = sysm.nq
    pul = sysm.model.pulleys
    xy = y[:nq].reshape(-1, 4)[:, :2]
    out = np.empty(len(nodes_on))
    for i, (node, k) in enumerate(nodes_on):
        d = xy[node] - pul.P[k]
        out[i] = np.arctan2(d[1], d[0]) - y[2 * nq + k]
    return out


def test_belt_wrapped_at_rest_neither_penetrates_nor_creeps():
    """The pre-tensioned belt on two pulleys at rest (driver held at 0 rad/s, no load): the
    penetration stays bounded far below 1e-4 m, every sticking contact ends each step with
    U_T+ = 0 to solver precision, and nothing creeps: the wrapped nodes keep their angle
    relative to their pulley (the free pulley and the spans still vibrate; the wrapped belt
    turns with its pulley; nodes three or more nodes away from a wrap edge, where the spans'
    vibration changes the strain).  With the example's theta 0.503 that vibration moves the
    nodes next to the edges by up to 1.4e-8 m and back (measured: -1.4e-8 m at 0.1 s, +3e-9 m at
    0.27 s; 6e-9 m at theta 0.6), so the drift is taken over 0.24 s: a creep of 1e-7 m/s, a
    hundredth of RK4's tolerance band, would move a node by 2.4e-8 m; the test allows 2e-8 m."""
    sysm = with_moreau(build(_at_rest(40)))
    par = sysm.par
    nq = sysm.nq
    pul = sysm.model.pulleys
    y = sysm.y0.copy()
    k, y, st = moreau_steps(sysm.model, sysm.data, y, 0.0, H, 0, 300, par)  # 0.03 s: settle
    assert st == 0
    xy = y[:nq].reshape(-1, 4)[:, :2]
    gaps = np.array([np.hypot(*(xy - pul.P[k]).T) - pul.radius[k] for k in range(2)])
    on = np.abs(gaps.min(axis=0)) < 1e-4
    inner = on.copy()
    for sh in (1, 2, 3):  # three nodes away from a wrap edge (elastic strain changes there)
        inner &= np.roll(on, sh) & np.roll(on, -sh)
    nodes_on = [(i, int(np.argmin(gaps[:, i]))) for i in np.flatnonzero(inner)]
    assert len(nodes_on) >= 8
    a0 = _angles_on_pulleys(sysm, y, nodes_on)
    worst_UT = 0.0
    n_stick = 0
    for k0 in range(300, 2700):
        k, y, st = moreau_steps(sysm.model, sysm.data, y, 0.0, H, k0, k0 + 1, par)
        assert st == 0
        on = (par.last_pulley >= 0) & (par.last_PN > 0)
        stick = on & (np.abs(par.last_PT) < par.last_mu * par.last_PN * (1 - 1e-9))
        n_stick += int(stick.sum())
        worst_UT = max(worst_UT, np.abs(par.last_UT[stick]).max(initial=0.0))
    assert n_stick > 0
    assert worst_UT <= 1e-9  # m/s: solver precision (the belt speed scale is 0)
    assert sysm.contact_counters()["max_penetration_m"] < 1e-4
    assert sysm.contact_counters()["lcp_failures"] == 0
    creep = np.abs(_angles_on_pulleys(sysm, y, nodes_on) - a0) * pul.radius[[k for _, k in nodes_on]]
    assert creep.max() < 2e-8  # m (measured: 2.7e-9 three nodes from a wrap edge)


def test_half_gap_stabilisation_keeps_wrap_edge_points_from_flapping():
    """The example (40 elements, theta 0.503, 2.5e-4 s) for 0.1 s from rest.  The node points of
    elements entering or leaving a pulley join the contact problem already ~4e-5 m deep (inside
    the wrap they are not candidates and sag between the 1/4- and 3/4-points); closing the whole
    gap in one step (gamma = 1) sends them off at g / (h theta) and they flap from step to step,
    3.45e-4 m deep at worst (measured); closing half of it (gamma = 1/2, the default) keeps the
    largest penetration of the run's active points below 1e-4 m (measured 6.6e-5 m)."""
    d = load_drive(EXAMPLES / "cepon2009_moreau.toml")
    h = d.solver.step_s
    pen = {}
    for gamma in (0.5, 1.0):
        sysm = with_moreau(build(d), gamma=gamma)
        assert sysm.par.gamma == gamma
        k, y, st = moreau_steps(sysm.model, sysm.data, sysm.y0.copy(), 0.0, h, 0, int(round(0.1 / h)), sysm.par)
        assert st == 0 and sysm.contact_counters()["lcp_failures"] == 0
        pen[gamma] = sysm.contact_counters()["max_penetration_m"]
    assert with_moreau(build(d)).par.gamma == 0.5  # the example's (and the drive files' default)
    assert pen[0.5] < 1e-4
    assert pen[1.0] > 2.0 * pen[0.5]


def test_spinning_ring_keeps_its_hoop_tension_at_theta_one_half():
    """The smooth part without contact: the free ring of ``examples/spinning_ring.toml`` (30 m/s)
    settles at the hoop tension of a rotating string, T + 0.84 N = m v^2, 90.0 N (see the
    example).  With theta = 1/2 (no numerical damping of the rotation) at 1e-4 s, five times
    the stable RK4 step, Moreau-Jean holds it within 1 % (measured 90.5 N; theta > 1/2 damps the
    rotation: docs/moreau_jean.md, *Not done*)."""
    from beltdrive.simulation import simulate

    d = load_drive(EXAMPLES / "spinning_ring.toml")
    d = d.model_copy(update={"solver": d.solver.model_copy(update={"integrator": "moreau_jean", "theta": 0.5,
                                                                   "step_s": 1e-4})})
    out = simulate(d, progress=False)
    assert out.success
    np.testing.assert_allclose(out.summary["belt"]["axial_force_mean_N"], 90.0, rtol=1e-2)
