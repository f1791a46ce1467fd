"""Coulomb friction through the full contact code (sets, LCP, Lemke, penalty), on a minimal system.

A closed belt ring is stretched around a single speed-driven pulley (natural length shorter than
the circumference, tension T).  The ring is a rigid rotor held by friction: its total normal force
is N = 2 pi (T - m' v^2) (m' mass per deformed length, v belt speed), so it follows the pulley
while the required tangential force m_b R alpha_p stays below mu0 N and slides with the
kinetic friction mu N (angular acceleration mu N / (m_b R)) above it.  The pulley's speed is a
table: acceleration 0.5 alpha_crit, then 3 alpha_crit, then constant speed; the belt must stick,
slip, then catch up and stick again at the predicted time.  The test runs with RK4 and with
Moreau-Jean (issue 10).
"""

from dataclasses import replace

import numpy as np
import pytest

from beltdrive.engine import SaveAt, build, integrate
from beltdrive.engine.build import bodies_of, contact_model
from beltdrive.engine.constants import KIND_SPEED, SET_SLIDING, SET_STICKING
from beltdrive.engine.integrate import rk4_steps
from beltdrive.engine.model import Layout, PulleyModel, new_data
from beltdrive.engine.moreau_system import with_moreau
from beltdrive.engine.profiles import encode
from beltdrive.model import Table, parse_drive
from beltdrive.results import Recorder

R = 0.08
T_TARGET = 20.0
MU = 0.1


def _ring_on_pulley(omega_profile, mu=MU, mu0=MU, n_el=24):
    EA = 1e8 * 1e-4
    # natural length giving tension T on the circumference 2 pi R: T = EA lam (lam^2 - 1)/2
    from beltdrive.geometry import stretch_from_tension

    lam = stretch_from_tension(EA, T_TARGET)
    L0 = 2 * np.pi * R / lam
    drive = parse_drive({
        "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
                 "inertia_m4": 2.08e-10, "elements": n_el, "natural_length_m": L0,
                 "ring": {"center_m": [0.0, 0.0], "radius_m": R}},
        "contact": {"tangential_velocity_tol_m_s": 1e-3, "normal_velocity_tol_m_s": 1e-3},
        "solver": {"step_s": 1e-5, "t_end_s": 0.01},
    })
    ring = build(drive)  # the belt alone; the pulley is added to its model by hand
    pul = PulleyModel(P=np.zeros((1, 2)), ecc=np.zeros((1, 2)), radius=np.array([R]), mass=np.array([1.0]),
                      J_P=np.array([0.02]), kind=np.array([KIND_SPEED]), free=np.array([False]),
                      mu=np.array([mu]), mu0=np.array([mu0]), g=np.zeros(2), damping=np.zeros(1), st_a=np.zeros(1),
                      st_b=np.zeros(1), st_table=np.zeros(1, dtype=np.bool_), side=np.ones(1, dtype=np.int64))
    contact, points = contact_model(drive, ring.mesh, ring.path, pul)
    model = ring.model._replace(layout=Layout(nq=ring.nq, nb=1), pulleys=pul, bodies=bodies_of(pul),
                                contact=contact, profiles=encode([omega_profile]))
    nq = ring.nq
    sysm = replace(ring, model=model, data=new_data(points.n), points=points, route=[0], names=["p"],
                   theta0=np.zeros(1), y0=np.concatenate([ring.y0[:2 * nq], [0.0], [0.0]]))
    return sysm, L0, lam


def _belt_omega(sysm, y):
    nodes = sysm.mesh.nodes(y[:sysm.nq])
    vel = sysm.mesh.nodes(y[sysm.nq:2 * sysm.nq])
    # angular velocity of the ring: mean of (r x v)/|r|^2 over nodes
    r = nodes[:, :2]
    v = vel[:, :2]
    return float(np.mean((r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]) / np.sum(r**2, axis=1)))


#: (integrator, step [s], steps between samples, time scale): RK4 at the step of this test,
#: Moreau-Jean (issue 10) at 5e-5 s (ten RK4 steps; at 1e-4 s its first slip step still carries
#: the static cone mu0, see engine/moreau.py, and the slip check of t1 + 1e-4 s fails), both
#: sampling every 5e-5 s; and Moreau-Jean at the step of examples/cepon2009_moreau.toml, 2.5e-4 s,
#: on the same scenario stretched in time by 5: both friction coefficients, and so the pulley's
#: accelerations, divided by 5, its speeds the same, every time and time tolerance of the checks
#: multiplied by 5 (the same number of steps per phase as at 5e-5 s), with the example's theta
#: 0.503 (the others: the default 0.6; at 0.6 and 2e-4 s the predictor's lag, (theta - 1/2) h,
#: tilts the normal forces by enough to add 1.1 % to the friction of the stick phase)
METHODS = [("rk4", 5e-6, 10, 1.0, None), ("moreau_jean", 5e-5, 1, 1.0, None), ("moreau_jean", 2.5e-4, 1, 5.0, 0.503)]


@pytest.mark.parametrize("method, step, every, scale, theta", METHODS,
                         ids=["rk4", "moreau_jean", "moreau_jean_example_step"])
def test_ring_sticks_slips_and_sticks_again(method, step, every, scale, theta):
    mu, mu0 = 0.10 / scale, 0.12 / scale
    rhoA = 1036.0 * 1e-4
    from beltdrive.geometry import stretch_from_tension

    lam = stretch_from_tension(1e4, T_TARGET)
    m_b = rhoA * 2 * np.pi * R / lam  # belt mass [kg]
    # Approximate capacity to size the profile (the test itself uses the computed normal forces).
    alpha_crit = mu0 * 2 * np.pi * T_TARGET / (m_b * R)
    t1, t2, t_end = 0.002 * scale, 0.004 * scale, 0.010 * scale
    w1 = 0.5 * alpha_crit * t1
    w2 = w1 + 3.0 * alpha_crit * (t2 - t1)
    prof = Table(type="table", time_s=[0.0, t1, t2, 1.0], value=[0.0, w1, w2, w2])
    sysm, _, _ = _ring_on_pulley(prof, mu=mu, mu0=mu0)
    stepper = rk4_steps
    if method == "moreau_jean":
        sysm = with_moreau(sysm, theta=theta)
        stepper = sysm.stepper
    rec = Recorder(sysm, record_nodes=False)
    ts, om_b, stick_frac, slide_frac, sumN, sumT = [], [], [], [], [], []

    def sample(t, y):
        rec(t, y)
        on = rec.data["contact_pulley"][-1] >= 0
        s = rec.data["contact_set"][-1][on]
        ts.append(t)
        om_b.append(_belt_omega(sysm, y))
        # (no point in contact: not a fraction; the Moreau-Jean start has none before its first step)
        stick_frac.append(np.mean(s == SET_STICKING) if s.size else np.nan)
        slide_frac.append(np.mean(s == SET_SLIDING) if s.size else np.nan)
        sumN.append(rec.data["lambda_N_N"][-1].sum())
        sumT.append(rec.data["lambda_T_N"][-1].sum())

    res = integrate(sysm.model, sysm.data, sysm.y0, t_end, step, SaveAt(every=every), sample, stepper=stepper)
    assert res.success, res.message
    assert sysm.contact_counters()["lcp_failures"] == 0
    ts, om_b, stick_frac, slide_frac, sumN, sumT = map(np.array, (ts, om_b, stick_frac, slide_frac, sumN, sumT))
    a1 = w1 / t1
    # Phase 1 (0.2 ms after the start-up transient to just before t1): every point sticks, and the
    # friction is exactly what the rigid ring needs, m_b R alpha_p (1 %: the ring also stretches
    # slightly), strictly inside the cone mu0 N.
    ph1 = (ts > 2e-4 * scale) & (ts < t1 - 1e-5 * scale)
    assert np.all(stick_frac[ph1] == 1.0)
    np.testing.assert_allclose(sumT[ph1], m_b * R * a1, rtol=1e-2)
    assert np.all(np.abs(sumT[ph1]) < mu0 * sumN[ph1])
    np.testing.assert_allclose(om_b[ph1], a1 * ts[ph1], rtol=1e-2)
    # Stick -> slip at t1, when the required force 3 m_b R alpha_crit exceeds mu0 N: the first
    # sample after t1 slides everywhere, with the kinetic friction mu N (round-off level).
    after1 = np.flatnonzero(ts > t1 + 1e-9)[0]
    assert slide_frac[after1 + 1] == 1.0
    # Slip phase: friction = mu N and the ring accelerates at mu N /(m_b R) (1 %: nodal mean
    # speed vs rigid rotation of the 12-element ring).
    slip = (ts > t1 + 1e-4 * scale) & (om_b < w2 - 0.05 * w2)
    assert np.all(slide_frac[slip] == 1.0)
    np.testing.assert_allclose(sumT[slip], mu * sumN[slip], rtol=1e-6)
    # Expected slip -> stick time: integrate mu N(t)/(m_b R) with the recorded normal forces.
    acc = mu * sumN / (m_b * R)
    t_s = ts[after1:]
    w_pred = om_b[after1] + np.concatenate([[0.0], np.cumsum(0.5 * (acc[after1:][1:] + acc[after1:][:-1]) * np.diff(t_s))])
    t_stick_pred = np.interp(w2, w_pred, t_s)
    stuck = np.flatnonzero((ts > t2) & (stick_frac == 1.0))
    assert stuck.size
    assert abs(ts[stuck[0]] - t_stick_pred) < 1e-4 * scale, (ts[stuck[0]], t_stick_pred)
    # Afterwards the ring turns with the pulley.
    late = ts > t_stick_pred + 3e-4 * scale
    np.testing.assert_allclose(om_b[late], w2, rtol=1e-3)
    assert np.all(np.abs(sumT[late]) < 1e-3 * sumN[late])
