"""The contact model on belt drives: a belt at rest, the LCP solution against the contact laws,
the compliance kernel against the dense reference, and a short run of the paper's drive."""

import numpy as np
import pytest

from beltdrive.engine.constants import SET_IMPACT, SET_SLIDING, SET_STICKING
from beltdrive.model import load_drive, parse_drive
from beltdrive.simulation import simulate
from beltdrive.oracle.system import compile_drive, reduced_state

from _foundation_util import BELT_MATERIAL_TOML

EXAMPLE = "examples/cepon2009_steady.toml"


def _two_pulley(n_el=16, speed=0.0, torque=0.0, T0=300.0, t_end=0.004, step=4e-6):
    return parse_drive({
        "name": "two",
        "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
                 "inertia_m4": 2.08e-10, "elements": n_el, "initial_tension_N": T0},
        "pulleys": [
            {"name": "a", "center_m": [0.0, 0.0], "radius_m": 0.08, "inertia_kg_m2": 0.02,
             "drive": {"kind": "speed", "profile": {"type": "constant", "value": speed}}},
            {"name": "b", "center_m": [0.25, 0.0], "radius_m": 0.08, "inertia_kg_m2": 0.02,
             "drive": {"kind": "torque", "profile": {"type": "constant", "value": torque}}},
        ],
        "solver": {"step_s": step, "t_end_s": t_end, "output_interval_s": 2e-4},
    })


def test_belt_at_rest_keeps_its_configuration():
    """A pre-tensioned belt wrapped on pulleys that do not turn stays where it is: no creep.

    The initial tangent-arc path has a curvature jump at each tangent point that the bending
    stiffness smooths out; the spans then vibrate transversally (107 Hz, lightly damped: the Kelvin
    damping acts on the axial strain only) by up to ~0.7 mm.  What must not happen is creep: the
    wrapped nodes keep their place on the pulleys (tangential displacement < 1e-5 m, the order of
    the penalty deformation) and the free pulley does not turn (|theta| < 1e-4 rad, i.e. 8 um at
    its rim).  Penetration bound: 2 p L_e / K_p with p = T0/R (an entry peak of twice the mean
    contact force per point) = 9.4e-5 m.
    """
    T0, R, n_el = 300.0, 0.08, 16
    out = simulate(_two_pulley(n_el=n_el, T0=T0, t_end=0.006), progress=False)
    assert out.success, out.integration.message
    assert out.summary["contact"]["lcp_failures"] == 0
    nodes = np.stack(out.recorder.data["nodes"])[:, :, :2]
    L_e = out.system.mesh.element.L
    assert out.summary["contact"]["max_penetration_m"] < 2 * (T0 / R) * L_e / 5e6
    for centre in (np.zeros(2), np.array([0.25, 0.0])):
        on = np.abs(np.linalg.norm(nodes[0] - centre, axis=1) - R) < 1e-6
        assert on.sum() >= 4
        a0 = np.arctan2(*(nodes[0, on] - centre).T[::-1])
        a1 = np.arctan2(*(nodes[-1, on] - centre).T[::-1])
        assert np.abs((a1 - a0) * R).max() < 1e-5
    theta = np.stack(out.recorder.data["theta_rad"])
    assert np.abs(theta).max() < 1e-4


def _moving_state():
    """A state of a running drive with impact, sliding and sticking contacts."""
    drive = _two_pulley(speed=30.0, torque=-10.0, t_end=0.003)
    out = simulate(drive, progress=False)
    assert out.success
    # the contact laws are checked on the oracle, at the engine's state (reduced coordinates)
    ref = compile_drive(drive)
    return ref, reduced_state(ref, out.system, out.integration.y)


@pytest.fixture(scope="module")
def moving():
    return _moving_state()


def test_lcp_solution_satisfies_the_contact_laws(moving):
    """Recompute the relative accelerations from the accelerations the rhs returns, Eq. (22):
    continuous contacts have gN_ddot + gN_dot/tau >= 0 complementary to lambda_N, sticking
    contacts gT_ddot + gT_dot/tau = 0, all friction inside the cone; sliding ones carry mu lambda_N.
    g_T is measured against the pulley's material point at the belt point (the default
    contact.tangential_reference, issue 13); the kinematics test checks its derivatives."""
    sysm, y = moving
    info = {}
    dy = sysm.rhs(0.003, y, info)
    nq = sysm.nq
    q, qd, th, om = sysm.split(y)
    qdd = dy[nq:2 * nq]
    al = dy[2 * nq + sysm.pulleys.n:]
    cm = sysm.contact
    E = sysm.mesh.element_coords(q)
    Ed = sysm.mesh.element_rates(qd)
    omp, _, _ = sysm.pulleys.prescribed(0.003, th, om)
    st, _, _, _ = cm.kinematics(E, Ed, th, omp)
    acc = np.einsum("piq,q->pi", cm.Phi[st.idx], qdd)
    # The contact law holds for g_ddot + g_dot/tau (velocity relaxation; tau = 2 steps).
    gNdd = np.einsum("pi,pi->p", st.m, acc) + st.armN * al[st.pulley] + st.wN + cm.inv_tau * st.gN_dot
    gTdd = np.einsum("pi,pi->p", st.t, acc) + st.armT * al[st.pulley] + st.wT + cm.inv_tau * st.gT_dot
    rec = info["record"]
    sets = rec["contact_set"][st.idx]
    lN = rec["lambda_N_N"][st.idx]
    lT = rec["lambda_T_N"][st.idx]
    mu = sysm.pulleys.mu[st.pulley]
    cont = sets >= SET_SLIDING
    assert cont.sum() > 10 and (sets == SET_STICKING).sum() > 3
    scale = np.abs(acc).max() + np.abs(st.wN).max()  # size of the terms of Eq. (22)
    # Tolerance: 1e-7 relative, the LCP acceptance tolerance (round-off of an ill-conditioned A).
    assert np.all(gNdd[cont] > -1e-7 * scale)
    assert np.all(lN[cont] >= 0)
    assert np.all(np.minimum(np.abs(gNdd[cont]) / scale, lN[cont] / lN.max()) < 1e-6)
    stick = sets == SET_STICKING
    np.testing.assert_allclose(gTdd[stick], 0.0, atol=1e-7 * scale)
    assert np.all(np.abs(lT) <= mu * lN * (1 + 1e-9) + 1e-9)
    slide = (sets == SET_SLIDING) | (sets == SET_IMPACT)
    sliding_T = slide & (np.abs(st.gT_dot) > cm.tol_T)
    np.testing.assert_allclose(lT[sliding_T], -mu[sliding_T] * np.sign(st.gT_dot[sliding_T]) * lN[sliding_T],
                               rtol=1e-12, atol=1e-12)


def test_compliance_kernel_matches_dense_reference(moving):
    """The constant point-to-point compliance blocks give the same contact forces as the dense
    W^T M^-1 W reference (round-off: 1e-9 relative)."""
    sysm, y = moving
    from beltdrive.oracle.contact import ContactModel

    fast = sysm.contact
    ref = ContactModel(sysm, method="dense")
    ref._memN[:], ref._memH[:], ref._memK[:] = fast._memN, fast._memH, fast._memK
    sysm.contact = ref
    try:
        d_ref = sysm.rhs(0.003, y)
    finally:
        sysm.contact = fast
    d_fast = sysm.rhs(0.003, y)
    np.testing.assert_allclose(d_fast, d_ref, rtol=1e-9, atol=1e-9 * np.abs(d_ref).max())


def test_short_run_of_the_paper_drive_has_no_lcp_failure():
    """0.02 s of examples/cepon2009_steady.toml (start of the speed ramp)."""
    drive = load_drive(EXAMPLE)
    out = simulate(drive, progress=False, t_end=0.02)
    assert out.success, out.integration.message
    c = out.summary["contact"]
    assert c["lcp_failures"] == 0
    assert c["lcp_solves"] > 0
    assert c["max_penetration_m"] < 1e-4
    assert set(out.summary) >= {"spans", "contact", "speed_loss_rad_s"}


def test_unsolvable_lcp_stops_the_run_and_keeps_results(tmp_path, monkeypatch, capsys):
    """An LCP that Lemke cannot solve (here: every solution rejected by a negative acceptance
    tolerance) stops the run with a clear message; the samples up to then are written and the CLI
    exits with 1."""
    import importlib

    from beltdrive.cli import main
    from beltdrive.engine import Status

    monkeypatch.setattr(importlib.import_module("beltdrive.engine.build"), "CHECK_TOL", -1.0)
    drive_file = tmp_path / "two.toml"

    drive_file.write_text("""
name = "two"
[belt]
""" + BELT_MATERIAL_TOML + """elements = 16
initial_tension_N = 300.0
[[pulleys]]
name = "a"
center_m = [0.0, 0.0]
radius_m = 0.08
inertia_kg_m2 = 0.02
drive = { kind = "speed", profile = { type = "constant", value = 10.0 } }
[[pulleys]]
name = "b"
center_m = [0.25, 0.0]
radius_m = 0.08
inertia_kg_m2 = 0.02
[solver]
step_s = 4e-6
t_end_s = 0.001
output_interval_s = 8e-6
""")
    out = tmp_path / "out"
    status = main(["run", str(drive_file), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert status == 1
    assert "LCP" in err and "Lemke" in err and "Traceback" not in err
    import json

    import xarray as xr

    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert summary["performance"]["engine"] == "compiled"
    assert summary["contact"]["lcp_failures"] == 1
    with xr.open_dataset(out / "results.nc") as ds:
        assert ds.attrs["status"] == Status.LCP_FAILED
        assert 1 <= ds.sizes["time"] < 126  # stopped early, samples so far kept
