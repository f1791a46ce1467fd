"""The tensioner arm as a body of the engine (issue 12, items 2 and 6).

Verified here, each against a computation of its own:

* the start: the static equilibrium of belt and arm (:func:`beltdrive.layout_steady.rest_state`);
* the arm's body Jacobian: the belt's moment on the arm coordinate is the moment of the hub load
  about the pivot;
* the arm's equation of motion on random states: (J_arm + m L^2) phi'' = spring + preload -
  c phi' - dry friction + belt moment + weight of the pulley about the pivot + bearing reaction,
  and J omega' = belt torque - bearing torque for the pulley on it;
* released from a displaced angle (frictionless belt, so that its tension is uniform at rest),
  the arm swings at the small-oscillation frequency sqrt((k + k_belt) / J_eff) of the linearised
  arm (k_belt from the rest equilibrium of the analytic layout, differentiated) and settles at the
  rest equilibrium;
* a running drive (the coarse three-pulley test drive below, the analytic steady state of its
  layout): the checks of :mod:`beltdrive.layout_checks` (torques against span tensions, driven
  speeds against creep, arm balance, spans against ``beltdrive analytic``), then a speed step of
  the driver: the arm swings and settles at the analytic arm angle of the new speed;
* ``beltdrive run`` on a tensioner that balances nowhere in its range: exit 2, field named.

The test drive (not an example): the paper's belt with its material damping lowered to 1000 Pa s
(the damping's axial mode sets the stable step, 2.6e-5 s at 36 elements) and its bending
stiffness lowered a hundredfold (so that these checks do not rest on the analytic bending model,
which tests/test_bending_steady.py checks with the paper's EI), a back-side tensioner
pulley of radius 0.08 m whose wrap (47 deg) spans four of the 54 elements (three of 36 in the
frictionless release).  At 36 elements (step 1.5e-5 s) the steady checks are off by up to 1.1 %
(the driver's torque against its span tensions), at 54 (1e-5 s) by 0.1 % (speed loss 0.7 %):
measured, a discretisation error.  (48 elements at 1.4e-5 s ran with the driven pulley 3 %
slow: a step too long for that mesh's contact, not investigated further.)  The long runs of the
examples are in ``benchmarks/serpentine_steady.py``.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from beltdrive.analytic import tension_from_stretch
from beltdrive.cli import main as beltdrive_main
from beltdrive.engine import SaveAt, build, integrate
from beltdrive.layout_checks import LIMITS, arm_centre, format_checks, steady_checks, window_summary
from beltdrive.layout_steady import hub_loads, layout_path, layout_steady_state, rest_state
from beltdrive.model import parse_drive
from beltdrive.results import Recorder

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = tomllib.loads((ROOT / "examples" / "tensioner_three_pulley.toml").read_text())


def _drive(t_end=0.01, elements=30):
    d = copy.deepcopy(EXAMPLE)
    d["belt"]["elements"] = elements
    d["pulleys"][2]["drive"] = {"kind": "free"}
    d["solver"].update(t_end_s=t_end, output_interval_s=1e-3)
    d["output"] = {"window_s": [0.0, t_end]}
    return parse_drive(d)


def test_the_run_starts_from_the_rest_equilibrium_of_belt_and_arm():
    drive = _drive()
    s = build(drive)
    rs = rest_state(drive)
    b = s.model.bodies
    assert list(b.ndof) == [1, 2, 1] and list(b.arm) == [-1, 0, -1]
    qb, ub = s.split(s.y0)[2:]
    assert qb[b.dof0[1] + 1] == rs.arm_angle_rad and ub[b.dof0[1] + 1] == 0.0
    assert abs(s.mesh.natural_length - rs.natural_length_m) < 1e-12
    c = s.centres0[1]
    arms = s.model.arms
    assert abs(np.hypot(*(c - arms.pivot[0])) - arms.L[0]) < 1e-15


def test_the_belt_moment_on_the_arm_is_the_hub_load_moment_about_the_pivot():
    """G^T lambda on the arm coordinate (the arm column of the body Jacobian) equals
    ((c - pivot) x F)_z with F the hub load summed from the same contact forces."""
    drive = _drive(t_end=0.004)
    s = build(drive)
    rec = Recorder(s)
    res = integrate(s.model, s.data, s.y0, drive.solver.t_end_s, drive.solver.step_s,
                    SaveAt.interval(drive.solver.output_interval_s, drive.solver.step_s), rec)
    assert res.success, res.message
    L = s.model.arms.L[0]
    for i in range(len(rec.times)):
        phi = rec.data["arm_angle_rad"][i][0]
        r = L * np.array([np.cos(phi), np.sin(phi)])
        F = np.array([rec.data["hub_load_x_N"][i][1], rec.data["hub_load_y_N"][i][1]])
        assert abs(np.hypot(*F)) > 50.0
        moment = r[0] * F[1] - r[1] * F[0]
        assert abs(rec.data["arm_belt_moment_Nm"][i][0] - moment) < 1e-9 * abs(moment)
        # the spring torque is the example's: preload - k (phi - phi_n)
        a = s.model.arms
        np.testing.assert_allclose(rec.data["arm_torque_Nm"][i][0],
                                   a.preload[0] - a.k[0] * (phi - a.theta_n[0]) - a.c[0] * rec.data["arm_rate_rad_s"][i][0],
                                   rtol=1e-12)


# --------------------------------------------------------------------------- the test drive
def _test_drive(elements: int = 54, step_s: float = 1.0e-5) -> dict:
    """The coarse three-pulley drive with a back-side tensioner of the module notes (a dict); the
    step well inside the stable step of its linearisation at the start (2.6e-5 s at 36 elements:
    :func:`beltdrive.stability.stable_step`)."""
    L_arm = 0.08
    tc = (0.12, -0.08)
    piv = [tc[0] + L_arm * math.cos(math.radians(-30.0)), tc[1] + L_arm * math.sin(math.radians(-30.0))]
    d = {
        "name": "tensioner_test",
        "belt": dict(density_kg_m3=1036.0, youngs_modulus_Pa=1.0e8, damping_Pa_s=1000.0, area_m2=1.0e-4,
                     inertia_m4=2.08e-12, elements=elements, initial_tension_N=200.0,
                     route=["driver", "tensioner", "driven"]),
        "pulleys": [
            dict(name="driver", center_m=[0.0, 0.0], radius_m=0.05, inertia_kg_m2=0.01, friction=0.8,
                 drive={"kind": "speed", "profile": {"type": "ramp", "value": 60.0, "ramp_time_s": 0.05}}),
            dict(name="tensioner", center_m=list(tc), radius_m=0.08, inertia_kg_m2=1e-3, mass_kg=0.3, friction=0.8,
                 wrap="back", tensioner=dict(pivot_m=piv, arm_inertia_kg_m2=2e-3, spring_stiffness_N_m_rad=20.0,
                                             preload_Nm=-9.0, damping_N_m_s=0.5, angle_range_rad=[2.0, 3.6])),
            dict(name="driven", center_m=[0.24, 0.0], radius_m=0.05, inertia_kg_m2=2e-3, friction=0.8,
                 drive={"kind": "torque", "profile": {"type": "ramp", "value": -5.0, "ramp_time_s": 0.05}}),
        ],
        "solver": dict(step_s=step_s, t_end_s=0.3, output_interval_s=1e-3),
        "output": {"window_s": [0.2, 0.3]},
    }
    return d


def _arm_index(s):
    b = s.model.bodies
    return int(b.dof0[1] + 1), int(b.dof0[1])


# --------------------------------------------------------------------------- equation of motion
def test_the_arm_equation_of_motion_on_random_states():
    """(J_arm + m L^2) phi'' = preload - k (phi - phi_n) - c phi' - T_f tanh(phi'/w) + M_belt
    + m L (g_y cos phi - g_x sin phi) + c_b (omega - phi'), and J omega' = belt torque - c_b (omega -
    phi') on the pulley, at random states near the start (arm angle, rates, pulley speed), with
    gravity, dry friction and bearing damping on; M_belt, the belt torque from the sample's contact
    forces (the hub load's moment, test above); the rest written out here."""
    d = copy.deepcopy(EXAMPLE)
    d["belt"]["elements"] = 30
    d["gravity_m_s2"] = [3.0, -9.81]
    t = d["pulleys"][1]["tensioner"]
    t["friction_torque_Nm"] = 0.7
    d["pulleys"][1]["bearing_damping_N_m_s"] = 2e-3
    d["pulleys"][2]["drive"] = {"kind": "free"}
    drive = parse_drive(d)
    s = build(drive)
    ia, ip = _arm_index(s)
    nq = s.layout.nq
    nb = s.layout.nb
    arms = s.model.arms
    m = drive.pulleys[1].mass_kg
    L = float(arms.L[0])
    J_eff = t["arm_inertia_kg_m2"] + m * L * L
    J_p = drive.pulleys[1].inertia_kg_m2
    cb = 2e-3
    gx, gy = d["gravity_m_s2"]
    rng = np.random.default_rng(12)
    bp = np.array([0.5])
    for _ in range(6):
        y = s.y0.copy()
        y[2 * nq + ia] += rng.uniform(-2e-4, 2e-4)  # the pulley pressed into / lifted off the belt a little
        phid = rng.uniform(-3.0, 3.0)
        om = rng.uniform(-60.0, 60.0)
        y[2 * nq + nb + ia] = phid
        y[2 * nq + nb + ip] = om
        dy = s.copy().rhs(0.0, y)
        rec = s.sample(0.0, y, bp, False)
        phi = y[2 * nq + ia]
        spring = t["preload_Nm"] - t["spring_stiffness_N_m_rad"] * (phi - drive.pulleys[1].arm_angle_nominal_rad)
        friction = t["friction_torque_Nm"] * math.tanh(phid / float(arms.w_eps[0]))
        weight = m * L * (gy * math.cos(phi) - gx * math.sin(phi))
        bearing = -cb * (om - phid)
        Q_arm = spring - t["damping_N_m_s"] * phid - friction + rec["arm_belt_moment_Nm"][0] + weight - bearing
        assert dy[nq * 2 + nb + ia] * J_eff == pytest.approx(Q_arm, rel=1e-9, abs=1e-9)
        assert dy[nq * 2 + nb + ip] * J_p == pytest.approx(rec["belt_torque_Nm"][1] + bearing, rel=1e-9, abs=1e-9)
        # and the phi' column of the wheel's kinematics: the state's angle derivatives are the rates
        assert dy[2 * nq + ia] == phid and dy[2 * nq + ip] == om


# --------------------------------------------------------------------------- release from rest
def _rest_moment(drive, L_nat, phi):
    """Spring torque plus the moment of the uniform-tension hub load about the pivot at arm angle
    phi, the belt's natural length L_nat (the analytic rest layout; no engine)."""
    p = drive.pulleys[1]
    t = p.tensioner
    path = layout_path(drive, {p.name: phi})
    T = float(tension_from_stretch(path.length / L_nat, drive.belt.youngs_modulus_Pa * drive.belt.area_m2))
    F = hub_loads(path, np.full(3, T))[1]
    r = arm_centre(p, phi) - np.array(t.pivot_m)
    return t.preload_Nm - t.spring_stiffness_N_m_rad * (phi - p.arm_angle_nominal_rad) + r[0] * F[1] - r[1] * F[0]


def test_a_released_arm_swings_at_its_linearised_frequency_and_settles_at_the_rest_equilibrium():
    """Frictionless belt (uniform tension at rest), driver held, the driven pulley free.  The run
    starts from the rest state of a preload 2 N m stronger and runs with the drive's own
    preload: the arm is released 1.3 deg away from its equilibrium.  Expected, from the analytic
    rest layout alone: the equilibrium phi_eq (rest_state of the drive with the run's natural
    length) and the small-oscillation frequency sqrt(K / J_eff) sqrt(1 - zeta^2), K = -dM/dphi
    of spring plus hub-load moment at fixed natural length, J_eff = J_arm + m L^2."""
    d = _test_drive(36, 1.5e-5)
    for p in d["pulleys"]:
        p["friction"] = 0.0
    d["pulleys"][0]["drive"] = {"kind": "speed", "profile": {"type": "constant", "value": 0.0}}
    d["pulleys"][2]["drive"] = {"kind": "free"}
    d["pulleys"][1]["tensioner"]["damping_N_m_s"] = 0.2
    drive = parse_drive(d)
    shifted = copy.deepcopy(d)
    shifted["pulleys"][1]["tensioner"]["preload_Nm"] = -11.0
    s = build(parse_drive(shifted))
    model = s.model._replace(arms=s.model.arms._replace(preload=np.array([-9.0])))
    s = dataclasses.replace(s, model=model)
    L_nat = s.mesh.natural_length
    d_len = copy.deepcopy(d)
    d_len["belt"].pop("initial_tension_N")
    d_len["belt"]["natural_length_m"] = L_nat
    phi_eq = rest_state(parse_drive(d_len)).arm_angle_rad
    ia, _ = _arm_index(s)
    phi0 = s.y0[2 * s.layout.nq + ia]
    assert abs(phi0 - phi_eq) > math.radians(1.0)
    h = 1e-4
    K = -(_rest_moment(drive, L_nat, phi_eq + h) - _rest_moment(drive, L_nat, phi_eq - h)) / (2 * h)
    p = drive.pulleys[1]
    J_eff = p.tensioner.arm_inertia_kg_m2 + p.mass_kg * float(s.model.arms.L[0]) ** 2
    zeta = 0.2 / (2.0 * math.sqrt(K * J_eff))
    w_d = math.sqrt(K / J_eff) * math.sqrt(1.0 - zeta**2)

    rec = Recorder(s, record_nodes=False)
    res = integrate(s.model, s.data, s.y0, 0.2, 1.5e-5, SaveAt.interval(4.5e-4, 1.5e-5), rec)
    assert res.success, res.message
    t = np.asarray(rec.times)
    phi = np.stack(rec.data["arm_angle_rad"])[:, 0] - phi_eq
    # the period from the upward zero crossings (linear interpolation) of the first swings
    up = np.flatnonzero((phi[:-1] < 0) & (phi[1:] >= 0))
    tc = t[up] - phi[up] * (t[up + 1] - t[up]) / (phi[up + 1] - phi[up])
    assert len(tc) >= 3
    period = float(np.mean(np.diff(tc[:3])))
    assert 2 * math.pi / period == pytest.approx(w_d, rel=0.02), (2 * math.pi / period, w_d, K)
    # settled at the rest equilibrium (1.3 deg away at the start): measured, the last 30 ms
    # within 0.026 deg of it (the swing's tail), the last 10 ms within 0.001 deg
    late = t >= 0.17
    assert np.max(np.abs(phi[late])) < math.radians(0.03), math.degrees(np.max(np.abs(phi[late])))
    last = t >= 0.19
    assert np.max(np.abs(phi[last])) < math.radians(0.005), math.degrees(np.max(np.abs(phi[last])))


# --------------------------------------------------------------------------- running drive
def test_steady_state_and_speed_step_of_the_tensioner_drive():
    """The test drive from rest: the driver ramps to 120 rad/s in 50 ms (6 m/s: the belt's loop,
    0.79 m, runs round in 0.13 s), stays there to 0.27 s, steps to 160 rad/s in 10 ms and stays
    there.  Over [0.14, 0.27] s, one turn of the belt (RK4-stage-averaged samples every 1 ms,
    :func:`beltdrive.layout_checks.window_summary`), the checks of :mod:`beltdrive.layout_checks`
    hold within the issue's limits (the driver's torque: its median, below).  (The strain the start left in the stick zones goes round
    with the belt and fades at every slip arc: over windows shorter than a turn the driver's
    torque was 2 to 8 % off its span tensions, measured.)  After the step the arm swings (by more
    than ten times the scatter of its steady angle) and is back within 0.05 deg of the analytic
    arm angle at 160 rad/s by 0.35 s."""
    d = _test_drive()
    d["pulleys"][0]["drive"] = {"kind": "speed", "profile": {
        "type": "table", "time_s": [0.0, 0.05, 0.27, 0.28], "value": [0.0, 120.0, 120.0, 160.0]}}
    drive = parse_drive(d)
    before = copy.deepcopy(d)
    before["pulleys"][0]["drive"] = {"kind": "speed", "profile": {"type": "constant", "value": 120.0}}
    drive_lo = parse_drive(before)
    ls_lo = layout_steady_state(drive_lo)
    phi_hi = layout_steady_state(drive).tensioners["tensioner"].arm_angle_rad
    s = build(drive)
    step = drive.solver.step_s
    rec = Recorder(s, record_nodes=False)
    res = integrate(s.model, s.data, s.y0, 0.14, step, SaveAt.interval(1e-2, step), rec)
    assert res.success, res.message
    summ = window_summary(s, res.t, res.y, 0.13, interval_s=1e-3)
    c = steady_checks(drive_lo, summ, ls_lo)
    print(format_checks(c))
    for key in ("speed_loss", "arm_balance", "span"):
        assert c["max_error"][key] <= LIMITS[key], (key, c["max_error"])
    # the torque balance of the pulleys with an applied torque (driven, tensioner pulley)
    for r in c["torques"]:
        if r["pulley"] != "driver":
            assert r["error"] <= LIMITS["torque"], r
    # the speed-driven driver's joint torque comes from its contact forces, whose samples carry
    # rare impact spikes (measured: standard deviation 3.5 N m while 98 % of the samples lie within
    # 4.4-5.4 N m): the mean of 131 samples has a standard error of 0.3 N m (6 %) and came out
    # 6.5 % high here (0.1-2 % in other runs); its median is held to the 1 % instead
    tq = np.stack(summ["recorder"].data["drive_torque_Nm"])[:, 0]
    pred = next(r["tension_torque_Nm"] for r in c["torques"] if r["pulley"] == "driver")
    assert abs(np.median(tq) - pred) <= LIMITS["torque"] * abs(pred), (np.median(tq), pred)
    # the speed step: from the end of the window to 0.38 s
    rec2 = Recorder(s, record_nodes=False)
    res2 = integrate(s.model, s.data, summ["y_end"], 0.38, step, SaveAt.interval(1e-3, step), rec2,
                     t0=summ["t_end_s"])
    assert res2.success, res2.message
    t = np.asarray(rec2.times)
    phi = np.stack(rec2.data["arm_angle_rad"])[:, 0]
    phi_lo = np.asarray(summ["recorder"].data["arm_angle_rad"])[:, 0]
    scatter = float(np.max(np.abs(phi_lo - phi_lo.mean())))
    swing = float(np.max(np.abs(phi - phi_lo.mean())))
    assert swing > 10 * scatter, (swing, scatter)
    late = t >= 0.35
    assert np.max(np.abs(phi[late] - phi_hi)) < math.radians(0.05), math.degrees(np.max(np.abs(phi[late] - phi_hi)))


# --------------------------------------------------------------------------- bad layouts in run
def test_run_rejects_a_tensioner_without_equilibrium_with_the_field_named(tmp_path, capsys):
    from beltdrive.toml_writer import dumps

    d = copy.deepcopy(EXAMPLE)
    d["pulleys"][1]["tensioner"]["preload_Nm"] = +30.0  # pulls the pulley off the belt everywhere
    f = tmp_path / "bad.toml"
    f.write_text(dumps(d))
    assert beltdrive_main(["run", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "pulleys.tensioner.tensioner.angle_range_rad" in err and "no equilibrium" in err
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_run_takes_a_tensioner_and_report_prints_the_layout_checks(tmp_path, capsys):
    """``beltdrive run`` on the three-pulley example (30 elements, 6 ms) writes the arm's
    variables; ``beltdrive report`` prints the steady-state checks against the analytic layout
    (their values after 6 ms are not steady: only that they are there)."""
    from beltdrive.toml_writer import dumps

    d = copy.deepcopy(EXAMPLE)
    d["belt"]["elements"] = 30
    d["solver"].update(step_s=5e-6, t_end_s=0.006, output_interval_s=1e-3)
    d["output"] = {"window_s": [0.003, 0.006]}
    f = tmp_path / "t.toml"
    f.write_text(dumps(d))
    out = tmp_path / "o"
    assert beltdrive_main(["run", str(f), "--out", str(out), "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    p = summary["pulleys"]["tensioner"]
    assert abs(p["tensioner_arm_angle_mean_rad"] - summary["tensioners"]["tensioner"]["arm_angle_mean_rad"]) == 0.0
    assert {"tensioner_arm_torque_mean_Nm", "tensioner_arm_belt_moment_mean_Nm"} <= set(p)
    import xarray as xr

    with xr.open_dataset(out / "results.nc") as ds:
        assert ds["arm_angle_rad"].dims == ("time", "tensioner") and ds["arm_angle_rad"].attrs["units"] == "rad"
        assert list(ds["tensioner"].values) == ["tensioner"]
        # the window's drift: the mean speed over its second half minus that over its first (the
        # window's middle, 4.5 ms, falls between the 1 ms samples: 5-6 ms minus 3-4 ms)
        t = ds["time"].values
        om = ds["omega_rad_s"].values
        first = om[(t >= 0.003 - 1e-12) & (t <= 0.0045)].mean(axis=0)
        second = om[(t > 0.0045) & (t <= 0.006 + 1e-12)].mean(axis=0)
        for k, name in enumerate(ds["pulley"].values):
            assert summary["pulleys"][str(name)]["omega_window_drift_rad_s"] == pytest.approx(
                second[k] - first[k], rel=1e-12, abs=1e-12)
    # the views (animate) draw the tensioner pulley where its arm holds it: the belt's closed
    # contact points on it lie at its radius from that centre (at center_m they would not: the run
    # starts from the rest equilibrium of belt and arm)
    from beltdrive.engine.constants import SET_OPEN
    from beltdrive.rundata import load_run

    run = load_run(out)
    k = list(run.ds["pulley"].values).index("tensioner")
    pt = d["pulleys"][k]
    i = run.ds.sizes["time"] - 1
    phi = float(run.ds["arm_angle_rad"].values[i, 0])
    L = np.hypot(*(np.array(pt["center_m"]) - pt["tensioner"]["pivot_m"]))
    c = run.pulley_centres(i)[k]
    assert c == pytest.approx(np.array(pt["tensioner"]["pivot_m"]) + L * np.array([np.cos(phi), np.sin(phi)]), abs=1e-12)
    R = pt["radius_m"] + 0.5 * d["belt"].get("thickness_m", 0.0)
    dist = []
    for j in range(run.ds.sizes["time"]):
        closed = (run.ds["contact_pulley"].values[j] == k) & (run.ds["contact_set"].values[j] != SET_OPEN)
        dist += list(np.hypot(*(run.contact_points(j)[closed] - run.pulley_centres(j)[k]).T))
    assert len(dist) >= 5
    # within the penetration of the first landings at 30 elements (measured: 0.03-0.3 mm)
    assert np.abs(np.array(dist) - R).max() < 5e-4
    assert np.hypot(*(c - pt["center_m"])) > 5e-4  # not where the drive file put it (measured 0.89 mm off)
    # export writes the arm's angle, rate and torque beside the pulleys' columns
    import csv

    assert beltdrive_main(["export", str(out), "--csv"]) == 0
    rows = list(csv.reader((out / "csv" / "timeseries.csv").open()))
    col = rows[0].index("tensioner arm angle [rad]")
    assert "tensioner arm torque [N m]" in rows[0]
    np.testing.assert_allclose([float(r[col]) for r in rows[1:]], run.ds["arm_angle_rad"].values[:, 0], rtol=1e-9)
    capsys.readouterr()
    assert beltdrive_main(["report", str(out)]) == 0
    text = capsys.readouterr().out
    assert "steady-state checks: tensioner_three_pulley" in text and "tensioner tensioner: arm angle" in text
    # 6 ms after the start the driven pulley is still spinning up: the report says so
    assert summary["pulleys"]["driven"]["omega_window_drift_rad_s"] > 0.0
    assert "the window is not steady: the speed loss of " in text and "driven" in text.split("the window is not steady")[1]


def test_window_steady_holds_the_drift_to_the_speed_loss_checks_tolerance():
    """A drift of the window's speed up to LIMITS["speed_loss"] of the loss is steady, beyond it
    not; where the loss is about zero the floor of 1e-4 of the speed holds instead; no drift
    recorded: None."""
    from beltdrive.layout_checks import STEADY_SPEED_FLOOR, window_steady

    tol = LIMITS["speed_loss"] * 2.0
    assert window_steady(0.99 * tol, 2.0, 100.0) is True
    assert window_steady(-1.01 * tol, -2.0, 100.0) is False
    assert window_steady(0.99 * STEADY_SPEED_FLOOR * 100.0, 0.0, -100.0) is True
    assert window_steady(1.01 * STEADY_SPEED_FLOOR * 100.0, 0.0, -100.0) is False
    assert window_steady(None, 2.0, 100.0) is None
