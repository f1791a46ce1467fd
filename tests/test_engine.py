"""The engine (:mod:`beltdrive.engine`) against the oracle (:mod:`beltdrive.oracle`, plain NumPy:
the paper's Q2 reduction, the dense Delassus matrix W^T M^-1 W, Lemke's algorithm from scratch).

Every stage of the engine's right-hand side is compared with the oracle on states of running
drives and on random perturbations of them: element forces and the mass solve, contact
kinematics, the LCP matrices, their solutions (warm start, structured basis solve, Lemke), the
whole right-hand side and what a sample records; then short trajectories.  The drives cover two
and three pulleys, an eccentric pulley, a free pulley and gravity, and a test runs the engine
uncompiled (``NUMBA_DISABLE_JIT=1``) under a line tracer to show that the branches those cases
exist for were taken.

Tolerances, and why
-------------------
* ``1e-12`` relative for quantities computed by the same formulas in another order (forces,
  kinematics, LCP matrices): a few ulps of the largest term.
* ``1e-9`` relative for quantities that pass through a linear solve (accelerations, LCP
  solutions): the LCP basis matrices of these states have condition numbers of ~1e4, the mass
  matrix ~1e5 (measured), so round-off of ~1e-16 * cond (* a few) is <~1e-11; 1e-9 leaves margin
  and is far below any modelling difference (a missing term is >~1e-4 relative).
* Trajectories of 100 RK4 steps: the two take the same decisions (contact sets), so the states
  differ by accumulated round-off only (~1e-12 relative measured); the test allows 1e-8.
No timing is asserted here: speed lives in ``benchmarks/bench.py``.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.engine.belt import belt_forces, gather_elements, mass_solve
from beltdrive.engine.bodies import gravity_torque, inverse_inertia, pulley_centres
from beltdrive.engine.constants import LEMKE_SOLVED, SET_STICKING
from beltdrive.engine.contact import contact_kinematics
from beltdrive.engine.lcp.assemble import full_scaled, lcp_assemble, scaled_matvec
from beltdrive.engine.lcp.lemke import check_solution as engine_check
from beltdrive.engine.lcp.lemke import lemke as engine_lemke
from beltdrive.engine.lcp.structured import BasisGeometry, structured_basis_solve
from beltdrive.engine.lcp.warm import _basis_solution, lcp_warm, repair_basis
from beltdrive.engine.rhs import evaluate, kinematics, smooth_forces
from beltdrive.model import load_drive, parse_drive
from beltdrive.oracle import contact as oracle_contact
from beltdrive.oracle.contact import ContactModel
from beltdrive.oracle.lcp import check_solution, lemke
from beltdrive.oracle.system import compile_drive, nodal_state, reduced_state
from beltdrive.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = str(ROOT / "examples" / "cepon2009_steady.toml")
BELT = {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
        "inertia_m4": 2.08e-10}


def _rel(a, b):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)) if b.size else 0.0


def _pulley(name, centre, radius, inertia, drive=None, **kw):
    p = {"name": name, "center_m": centre, "radius_m": radius, "inertia_kg_m2": inertia, **kw}
    if drive is not None:
        p["drive"] = drive
    return p


SPEED = {"kind": "speed", "profile": {"type": "ramp", "value": 30.0, "ramp_time_s": 0.002}}
LOAD = {"kind": "torque", "profile": {"type": "constant", "value": -10.0}}


def _case(name: str, t_end: float = 6e-4):
    """The drives the engine is held to the oracle on."""
    pulleys = [_pulley("a", [0.0, 0.0], 0.08, 0.02, SPEED), _pulley("b", [0.25, 0.0], 0.08, 0.02, LOAD)]
    extra: dict = {}
    n_el = 16
    if name == "three-pulley":
        n_el = 24
        pulleys = [_pulley("a", [0.0, 0.0], 0.06, 0.01, SPEED),
                   _pulley("b", [0.25, 0.0], 0.07, 0.02, LOAD),
                   _pulley("c", [0.12, 0.2], 0.04, 0.002, friction=0.5)]
    elif name == "eccentric":
        pulleys[1].update({"mass_kg": 2.0, "eccentricity_m": [0.004, 0.001], "initial_angle_rad": 0.3})
    elif name == "free-pulley":
        pulleys[1] = _pulley("b", [0.25, 0.0], 0.06, 0.004)  # no drive: free
    elif name == "gravity":
        extra["gravity_m_s2"] = [0.0, -9.81]
        pulleys[1].update({"mass_kg": 1.5, "eccentricity_m": [0.003, 0.0]})
    elif name == "surface-reference":  # the stick condition of the paper's kinematics (issue 13)
        extra["contact"] = {"tangential_reference": "surface"}
    return parse_drive({
        "name": name.replace("-", "_"), **extra,
        "belt": {**BELT, "elements": n_el, "initial_tension_N": 300.0},
        "pulleys": pulleys,
        "solver": {"step_s": 4e-6, "t_end_s": t_end, "output_interval_s": 2e-4, "progress": False},
    })


CASES = ["two-pulley", "three-pulley", "eccentric", "free-pulley", "gravity", "surface-reference"]


def _perturbed(system, y, rng, dx=2e-6, dv=2e-3):
    """y with random perturbations of positions, slopes and velocities (small enough to keep the
    belt on the pulleys, large enough to change every number)."""
    nq = system.nq
    z = y.copy()
    z[:nq] += dx * rng.standard_normal(nq)
    z[nq:2 * nq] += dv * rng.standard_normal(nq)
    return z


def _moving(drive, t_end):
    """A state in motion: ``t_end`` of the engine from rest (contact closed on every pulley)."""
    out = simulate(drive, progress=False, t_end=t_end)
    assert out.success and out.summary["contact"]["lcp_failures"] == 0
    return out.system, out.integration.t, out.integration.y.copy()


@pytest.fixture(scope="module")
def paper():
    """The paper's drive and a state of it in motion: 0.004 s of the engine from rest (contact
    closed on both pulleys, sliding and possibly sticking points, impacts)."""
    drive = load_drive(EXAMPLE)
    eng, t, y = _moving(drive, 0.004)
    return drive, eng, compile_drive(drive), t, y


@pytest.fixture(scope="module", params=CASES)
def case(request):
    drive = _case(request.param)
    eng, t, y = _moving(drive, drive.solver.t_end_s)
    return request.param, drive, eng, t, y


def _stages(eng, t, y):
    """The engine's stages up to the LCP at (t, y), on a copy of its data."""
    model = eng.model
    data = eng.data.copy()
    E, Ed, qb, bs = kinematics(model, t, y)
    h_belt, h_b = smooth_forces(model, E, Ed, qb, bs)
    kin = contact_kinematics(model.contact, model.pulleys, model.bodies, bs, E, Ed)
    sets_, prob = lcp_assemble(kin, gather_elements(h_belt, model.belt.conn), h_b, model.contact,
                               model.pulleys, model.bodies, bs, data)
    return dict(E=E, Ed=Ed, theta=qb, bs=bs, h_belt=h_belt, h_b=h_b, kin=kin, sets=sets_, prob=prob,
                data=data, As=full_scaled(prob.Am, prob.dsc, prob.ks))


def _geometry(eng, st):
    k, s, p, d = st["kin"], st["sets"], st["prob"], st["data"]
    bodies = eng.model.bodies
    nb, nd = bodies.free.shape
    Phi = np.zeros((nb, nd, nd))
    for b in range(nb):
        inverse_inertia(bodies, st["bs"], b, Phi[b])
    return BasisGeometry(p.Am, p.dsc, p.b, s.iN, s.iH, k.idx, k.body, k.m, k.t, k.GN, k.GT, s.mu, s.mu0,
                         s.stick, s.sgn, eng.model.contact.cc, bodies.free, Phi, d.ckey, d.cbuf)


# --------------------------------------------------------------------------- belt
def test_nodal_coordinates_map_to_the_oracle_and_back(paper):
    drive, eng, ref, t, y = paper
    yr = reduced_state(ref, eng, y)
    np.testing.assert_allclose(nodal_state(ref, yr), y, rtol=0, atol=1e-13 * np.abs(y).max())


def test_belt_forces_and_mass_solve_match_the_oracle(paper):
    drive, eng, ref, t, y = paper
    rng = np.random.default_rng(0)
    mesh = eng.mesh
    belt = eng.model.belt
    nq = eng.nq
    for _ in range(3):
        z = _perturbed(eng, y, rng, dx=1e-4, dv=1.0)
        E = gather_elements(z[:nq], belt.conn)
        Ed = gather_elements(z[nq:2 * nq], belt.conn)
        np.testing.assert_array_equal(E, mesh.element_coords(z[:nq]))
        np.testing.assert_array_equal(Ed, mesh.element_rates(z[nq:2 * nq]))
        f = belt_forces(belt, E, Ed, nq)
        f_ref = mesh.reduce_force(belt.grav - mesh.internal_forces(E, Ed))
        assert _rel(f, f_ref) < 1e-12
        h = mass_solve(belt.Ls, belt.first, f)
        assert _rel(h, mesh.solve_mass(f)) < 1e-9
        # the same accelerations as the paper's Q2 reduction (Eq. 13)
        h_ref = ref.mesh.solve_mass(ref.mesh.reduce_force(ref.belt_gravity - ref.mesh.internal_forces(E, Ed)))
        assert _rel(ref.mesh.T @ h_ref, mesh.T @ h) < 1e-9


def test_belt_without_contact_matches_the_oracle():
    drive = load_drive(EXAMPLE)
    drive = drive.model_copy(update={"contact": drive.contact.model_copy(update={"enabled": False})})
    eng = build(drive)
    ref = compile_drive(drive)
    assert not eng.has_contact and ref.contact is None
    y = _perturbed(eng, eng.y0, np.random.default_rng(1), dx=1e-4, dv=1.0)
    for t in (0.0, 0.1, 0.5):
        assert _rel(reduced_state(ref, eng, eng.rhs(t, y)), ref.rhs(t, reduced_state(ref, eng, y))) < 1e-9


# --------------------------------------------------------------------------- contact
def test_contact_kinematics_match_the_oracle(paper):
    """Against the oracle's contact on the engine's (nodal) coordinates: the same formulas in
    another order, 1e-12."""
    drive, eng, ref, t, y = paper
    ref = compile_drive(drive, reduction="nodal", contact=False)
    c = ContactModel(ref)
    rng = np.random.default_rng(2)
    for k in range(4):
        z = y if k == 0 else _perturbed(eng, y, rng)
        st = _stages(eng, t, z)
        kin = st["kin"]
        q, qd, th, om = ref.split(z)
        omp, _, _ = ref.pulleys.prescribed(t, th, om)
        ost, g_all, k_all, active = c.kinematics(ref.mesh.element_coords(q), ref.mesh.element_rates(qd), th, omp)
        assert len(ost.idx) > 20
        np.testing.assert_array_equal(kin.idx, ost.idx)
        np.testing.assert_array_equal(kin.pulley, ost.pulley)
        np.testing.assert_array_equal(kin.active, active)
        np.testing.assert_array_equal(kin.k_all, k_all)
        assert _rel(kin.g_all, g_all) < 1e-12
        for key in ("gN", "gN_dot", "gT_dot", "m", "t", "wN", "wT"):
            assert _rel(getattr(kin, key), getattr(ost, key)) < 1e-12, key
        # the body-Jacobian rows of a pulley (one coordinate) are the oracle's pulley entries of W
        assert kin.GN.shape == (len(ost.idx), 1)
        assert _rel(kin.GN[:, 0], ost.armN) < 1e-12 and _rel(kin.GT[:, 0], ost.armT) < 1e-12
        np.testing.assert_array_equal(kin.body, eng.model.bodies.wheel_body[kin.pulley])


def _oracle_lcp(ref, t, y, monkeypatch, method="compliance"):
    """The scaled LCP (A_s, b_s) the oracle builds at (t, y): captured from its call of Lemke."""
    seen = []

    def spy(A, b, **kw):
        seen.append((np.array(A), np.array(b)))
        return lemke(A, b, **kw)

    ref.contact = ContactModel(ref, method=method)
    monkeypatch.setattr(oracle_contact, "lemke", spy)
    try:
        ref.rhs(t, y)
    finally:
        monkeypatch.undo()
    assert len(seen) == 1
    return seen[0]


def test_lcp_matrices_match_the_oracle(paper, monkeypatch):
    """The scaled LCP against the oracle's (compliance, and dense W^T M^-1 W) on the engine's
    nodal coordinates: 1e-12 for the compliance, 1e-10 for the dense matrix (through a mass
    solve)."""
    drive, eng, ref, t, y = paper
    ref = compile_drive(drive, reduction="nodal", contact=False)
    rng = np.random.default_rng(3)
    for k in range(3):
        z = y if k == 0 else _perturbed(eng, y, rng)
        As, bs = _oracle_lcp(ref, t, z, monkeypatch, method="dense" if k else "compliance")
        tol = 1e-10 if k else 1e-12
        st = _stages(eng, t, z)
        p = st["prob"]
        assert st["As"].shape == As.shape and As.shape[0] > 20
        assert _rel(st["As"], As) < tol
        assert _rel(p.bs, bs) < tol
        assert p.maxabs_As == np.abs(st["As"]).max()
        mv = st["As"] @ p.bs + p.bs
        assert _rel(scaled_matvec(p.Am, p.bs, p.bs, p.dsc, p.ks), mv) < 1e-13
        # the scaling: unit diagonal of the normal and tangential blocks
        nr = len(st["sets"].iN) + len(st["sets"].iH)
        assert np.abs(np.diag(st["As"])[:nr] - 1.0).max() < 1e-14


def test_lcp_solutions_match_the_oracle_lemke(paper):
    """The warm start (dense and structured basis solves) and the engine's Lemke give the
    oracle's Lemke solution; all pass the oracle's check."""
    drive, eng, ref, t, y = paper
    rng = np.random.default_rng(4)
    tol = eng.model.contact.check_tol
    methods = set()
    for k in range(3):
        z = y if k == 0 else _perturbed(eng, y, rng)
        st = _stages(eng, t, z)
        As, p = st["As"], st["prob"]
        res = lemke(As, p.bs, check_tol=tol)
        assert res.ok
        scale = 1.0 + np.abs(res.x).max()
        status, x, yv, _ = engine_lemke(As, p.bs, np.ones(len(p.bs)), 50 * (len(p.bs) + 1), 1e-12, tol)
        assert status == LEMKE_SOLVED
        assert np.abs(x - res.x).max() / scale < 1e-9
        for structured in (False, True):
            for flips in (0, 2):
                guess = p.guess.copy()
                if flips:
                    guess[rng.choice(len(guess), size=flips, replace=False)] ^= True
                method, xw, yw, basis, _, _ = lcp_warm(p.Am, p.bs, guess, p.maxabs_As, p.ks, tol, 8, 40, p.dsc,
                                                       _geometry(eng, st), structured)
                methods.add(method)
                if method < 0:  # the warm start may legitimately give up; then Lemke is used
                    continue
                assert np.abs(xw - res.x).max() / scale < 1e-9
                assert check_solution(As, p.bs, xw, yw, tol)[0]
        ok, *_ = engine_check(As, p.bs, res.x, res.y, tol)
        assert ok == check_solution(As, p.bs, res.x, res.y, tol)[0]
    assert 0 in methods  # the guessed basis (the memory of the run) was right


def test_structured_basis_solve_matches_dense_solve(paper):
    """The basis system solved through the mechanics equals the dense solve, on the guessed
    basis, on Lemke's and on random ones; the cache of c_FF^-1 does not change the result."""
    drive, eng, ref, t, y = paper
    st = _stages(eng, t, y)
    As, p = st["As"], st["prob"]
    nN, nH = len(st["sets"].iN), len(st["sets"].iH)
    geo = _geometry(eng, st)
    rng = np.random.default_rng(5)
    res = lemke(As, p.bs, check_tol=eng.model.contact.check_tol)
    bases = [repair_basis(p.guess, nN, nH), repair_basis(res.x > 0, nN, nH)]
    for _ in range(20):
        bases.append(repair_basis(p.guess ^ (rng.random(len(p.guess)) < 0.15), nN, nH))
    used = 0
    for basis in bases:
        ok_d, x_d, _, _ = _basis_solution(p.Am, p.bs, basis, p.dsc, p.ks, geo, False)
        ok_s, x_s = structured_basis_solve(basis, geo)
        if not (ok_d and ok_s):
            continue
        used += 1
        F = np.flatnonzero(basis)
        assert np.linalg.cond(As[np.ix_(F, F)]) < 1e7
        assert _rel(x_s / p.dsc, x_d) < 1e-9
    assert used >= 15
    first = [structured_basis_solve(basis, geo) for basis in bases[:8]]
    for _ in range(2):  # more sets than cache slots go through the cache
        for basis, (ok1, x1) in zip(bases[:8], first):
            ok2, x2 = structured_basis_solve(basis, geo)
            assert ok1 == ok2
            np.testing.assert_array_equal(x1, x2)


# --------------------------------------------------------------------------- whole rhs, every case
def _assert_rhs_matches_dense_oracle(eng, ref, t, y, rng):
    """The engine's rhs against the oracle with the dense W^T M^-1 W and Lemke from scratch, at y
    and two random perturbations of it: accelerations to 1e-9."""
    ref.contact = ContactModel(ref, method="dense")
    for k in range(3):
        z = y if k == 0 else _perturbed(eng, y, rng)
        d = eng.copy().rhs(t, z)
        d_ref = ref.rhs(t, reduced_state(ref, eng, z))
        assert _rel(reduced_state(ref, eng, d), d_ref) < 1e-9


def test_rhs_matches_the_dense_oracle(case):
    name, drive, eng, t, y = case
    ref = compile_drive(drive)
    st = _stages(eng, t, y)
    assert len(st["kin"].idx) > 10
    # the case is what it says
    pul = eng.model.pulleys
    closed_on = set(st["kin"].pulley.tolist())
    assert closed_on == set(range(len(drive.pulleys)))
    if name == "eccentric":
        assert np.abs(pulley_centres(st["theta"], pul.P, pul.ecc) - pul.P).max() > 1e-3
    if name == "gravity":
        assert np.abs(eng.model.belt.grav).max() > 0
        assert np.abs(gravity_torque(st["theta"], pul.ecc, pul.mass, pul.g)).max() > 1e-3
    if name == "free-pulley":
        assert not pul.free[0] and pul.free[1] and drive.pulleys[1].drive.kind == "free"
    assert eng.model.contact.coincident == (name != "surface-reference")
    _assert_rhs_matches_dense_oracle(eng, ref, t, y, np.random.default_rng(7))


def test_sample_records_what_the_oracle_records(case):
    """A sample of the engine gives every recorded quantity of the oracle's sample (torques,
    speeds, per-point contact forces, sets, gaps, span tensions) and leaves the run's warm-start
    memory and counters as they were."""
    name, drive, eng, t, y = case
    ref = compile_drive(drive)
    rng = np.random.default_rng(8)
    bp = np.array([0.5])
    for k in range(2):
        z = y if k == 0 else _perturbed(eng, y, rng)
        before = eng.data.copy()
        rf = eng.sample(t, z, bp)
        for key in ("memN", "memH", "memK", "counters"):  # the caches never change a result
            np.testing.assert_array_equal(getattr(before, key), getattr(eng.data, key))
        rp = ref.sample(t, reduced_state(ref, eng, z), bp)
        assert set(rf) == set(rp)
        for key in ("contact_pulley", "contact_set"):
            np.testing.assert_array_equal(rf[key], rp[key])
        # relative to the largest value, or to a floor where the quantity is of round-off size at
        # sticking points (relative velocity, 1 m/s: the belt speed's order) or at rest
        floor = {"gT_dot_m_s": 1.0, "gN_m": 1e-3, "lambda_T_N": 1.0, "f_T_N_m": 1.0, "belt_torque_Nm": 1.0,
                 "drive_torque_Nm": 1.0}
        for key in rp:
            a, b = np.asarray(rf[key], dtype=float), np.asarray(rp[key], dtype=float)
            np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
            fin = np.isfinite(b)
            if fin.any():
                scale = max(np.abs(b[fin]).max(), floor.get(key, 0.0))
                assert np.abs(a[fin] - b[fin]).max() <= 1e-9 * scale, key


def test_a_sample_is_the_first_stage_of_the_next_step(paper):
    """The evaluation a sample takes on a probe of the data is, bit for bit, the one RK4's next
    step evaluates first at the saved state (same state, same warm-start memory), and the probe
    leaves the run's memory and counters as they were."""
    drive, eng, ref, t, y = paper
    run = eng.copy()
    before = run.data.copy()
    ev_sample = evaluate(run.model, run.data.probe(), t, y)
    for key in ("memN", "memH", "memK", "counters"):
        np.testing.assert_array_equal(getattr(before, key), getattr(run.data, key))
    ev_step = evaluate(run.model, run.data, t, y)  # stage 1 of the step from (t, y)
    assert ev_sample.status == ev_step.status == 0
    np.testing.assert_array_equal(ev_sample.dy, ev_step.dy)
    np.testing.assert_array_equal(ev_sample.Q_belt, ev_step.Q_belt)
    for key in ("lamN", "lamT", "sets"):
        np.testing.assert_array_equal(getattr(ev_sample.forces, key), getattr(ev_step.forces, key))
    assert len(ev_step.forces.lamN) > 20


def test_paper_state_has_sticking_points(paper):
    drive, eng, ref, t, y = paper
    rec = eng.sample(t, y, np.array([0.5]))
    assert (rec["contact_set"] == SET_STICKING).sum() > 5


# --------------------------------------------------------------------------- trajectories
@pytest.mark.parametrize("name", ["two-pulley", "three-pulley"])
def test_trajectory_matches_the_oracle(name):
    """100 steps of a running drive, engine against the oracle (Python RK4, Q2 reduction, Lemke
    from scratch): same decisions, so the states differ by round-off; same samples."""
    drive = _case(name, t_end=4e-4)
    eng, t0, y0 = _moving(drive, 4e-4)
    ref = compile_drive(drive)
    from beltdrive.oracle.integrate import rk4

    t_end = t0 + 100 * drive.solver.step_s
    y_ref = rk4(ref.rhs, reduced_state(ref, eng, y0), t_end, drive.solver.step_s, 50, lambda t, y: None, t0=t0).y
    from beltdrive.engine.integrate import SaveAt, integrate

    samples = []
    res = integrate(eng.model, eng.data, y0, t_end, drive.solver.step_s, SaveAt(every=50),
                    lambda t, y: samples.append(t), t0=t0)
    assert res.success and res.steps == 100 and len(samples) == 3
    assert _rel(reduced_state(ref, eng, res.y), y_ref) < 1e-8


def _oracle_takes(drive) -> bool:
    """Whether the oracle models ``drive``: inner wraps of a centreline belt around pulleys on fixed
    joints with time profiles (no back wraps, thickness, transverse damping, tensioner,
    speed-dependent torque, bearing damping, groove)."""
    return drive.belt.thickness_m == 0.0 and drive.belt.transverse_damping_N_s_m2 == 0.0 and all(
        p.wrap == "inner" and p.tensioner is None and p.drive.kind != "speed_torque" and p.bearing_damping_N_m_s == 0.0
        and p.groove_angle_rad is None for p in drive.pulleys)


def test_examples_match_the_oracle():
    """A short run of every example: the engine's samples against the oracle's."""
    for path in sorted((ROOT / "examples").glob("*.toml")):
        drive = load_drive(path)
        if not _oracle_takes(drive):  # serpentine examples: the oracle has pulleys on fixed joints only
            continue
        if drive.solver.integrator != "rk4":  # the oracle integrates RK4; Moreau-Jean: test_moreau.py
            continue
        t_end = 40 * drive.solver.step_s
        drive = drive.model_copy(update={"solver": drive.solver.model_copy(update={"output_interval_s": t_end / 2})})
        eng = simulate(drive, progress=False, t_end=t_end)
        # the oracle records RK4's forces at the sample only (the quantities compared do not depend on it)
        drive = drive.model_copy(update={"output": drive.output.model_copy(update={"contact_forces": None})})
        ref = simulate(drive, progress=False, t_end=t_end, system=compile_drive(drive))
        assert eng.success and ref.success, path.name
        assert eng.recorder.times == ref.recorder.times
        for key in ("theta_rad", "omega_rad_s", "belt_torque_Nm", "axial_force_N", "nodes"):
            a = np.stack(eng.recorder.data[key])
            b = np.stack(ref.recorder.data[key])
            assert a.shape == b.shape
            if b.size:
                assert np.abs(a - b).max() <= 1e-8 * (1.0 + np.abs(b).max()), (path.name, key)
        assert eng.summary["performance"]["rhs_evaluations"] == ref.summary["performance"]["rhs_evaluations"]


def test_lemke_setting_skips_the_warm_start():
    """``lcp_solver = "lemke"``: every LCP by Lemke's algorithm; the same trajectory."""
    drive = _case("two-pulley", t_end=2e-4)
    lem = drive.model_copy(update={"contact": drive.contact.model_copy(update={"lcp_solver": "lemke"})})
    a = simulate(drive, progress=False)
    b = simulate(lem, progress=False)
    assert a.success and b.success
    assert b.summary["contact"]["lemke_calls"] == b.summary["contact"]["lcp_solves"] > 0
    assert a.summary["contact"]["lemke_calls"] < a.summary["contact"]["lcp_solves"]
    assert _rel(b.integration.y, a.integration.y) < 1e-8


# --------------------------------------------------------------------------- branches that ran
_TRACE = r"""
import json, sys
import numpy as np
from pathlib import Path
import beltdrive.engine as engine_pkg
from beltdrive.engine import build
from beltdrive.model import parse_drive

root = str(Path(engine_pkg.__file__).parent)
hit = set()

def tracer(frame, event, arg):
    f = frame.f_code.co_filename
    if not f.startswith(root):
        return None
    if event == "line":
        hit.add((f, frame.f_lineno))
    return tracer

out = {}
for name, spec in json.loads(sys.stdin.read()).items():
    eng = build(parse_drive(spec["drive"]))
    y = np.array(spec["y"])
    hit.clear()
    sys.settrace(tracer)
    eng.rhs(spec["t"], y)
    sys.settrace(None)
    out[name] = sorted(hit)
print(json.dumps(out))
"""


def _branch_lines() -> dict[str, tuple[str, int]]:
    import beltdrive.engine as engine_pkg

    root = Path(engine_pkg.__file__).parent
    lines = {}
    for f in root.rglob("*.py"):
        for i, line in enumerate(f.read_text().splitlines(), start=1):
            m = re.search(r"# branch: ([\w-]+)", line)
            if m:
                lines[m.group(1)] = (str(f), i)
    return lines


def test_each_case_runs_its_branches_of_the_engine(paper):
    """The engine uncompiled (NUMBA_DISABLE_JIT=1) under a line tracer, one right-hand side on a
    state in motion of each case: the lines marked ``# branch: NAME`` in the engine that the case
    exists for were executed."""
    want = {
        "two-pulley": {"speed-driven", "torque-driven", "sticking"},
        "three-pulley": {"speed-driven", "torque-driven", "free-body-delassus", "free-body-force",
                         "free-body-woodbury"},
        "eccentric": {"torque-driven", "free-body-delassus", "free-body-force"},
        "free-pulley": {"free-body-delassus", "free-body-force", "free-body-woodbury"},
        "gravity": {"torque-driven", "free-body-delassus"},
    }
    spec = {}
    for name in want:
        drive = _case(name)
        eng, t, y = _moving(drive, drive.solver.t_end_s)
        spec[name] = {"drive": json.loads(drive.model_dump_json()), "t": t, "y": y.tolist()}
    # and the paper's drive in motion (impacts, sliding and sticking points)
    drive, eng, ref, t, y = paper
    spec["paper"] = {"drive": json.loads(drive.model_dump_json()), "t": t, "y": y.tolist()}
    want["paper"] = {"speed-driven", "torque-driven", "impact", "sticking"}
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.run([sys.executable, "-c", _TRACE], input=json.dumps(spec), capture_output=True, text=True,
                          env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    hit = {k: {tuple(x) for x in v} for k, v in json.loads(proc.stdout.splitlines()[-1]).items()}
    marks = _branch_lines()
    assert set().union(*want.values()) <= set(marks)
    for name, branches in want.items():
        missing = [b for b in branches if marks[b] not in hit[name]]
        assert not missing, (name, missing)
