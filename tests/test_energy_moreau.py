"""Energy flows of Moreau-Jean runs (issue 10, *Accuracy*: the energy balance) and their balance
(:mod:`beltdrive.energy`; how each flow is computed: the module notes *Energy* of
:mod:`beltdrive.engine.moreau`).

* the step's exact energy identity holds to round-off over a run (the bookkeeping);
* the drives' work equals, on a drive with a constant driver speed and a constant load, the
  driver's speed times the time integral of its sampled joint torque plus the load torque times
  the driven pulley's angle change (the angles the step integrates);
* one step's damping dissipation equals h times the Python element's dissipated power
  (``element.dissipation``, an independent implementation of eta A eps_dot^2) at the step's
  theta-weighted rates;
* with theta = 1/2 the physical balance (drives = kinetic + strain energy change + damping,
  friction and impact dissipation) closes to the method's quadrature error; with theta > 1/2
  the method's own dissipation is what the balance misses.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from beltdrive.energy import energy_balance, format_energy_balance
from beltdrive.engine import build
from beltdrive.engine.belt import gather_elements
from beltdrive.engine.moreau import ENERGY_TERMS, moreau_steps
from beltdrive.engine.moreau_system import with_moreau
from beltdrive.model import load_drive, parse_drive
from beltdrive.simulation import simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
H = 1e-4
N_STEPS = 400


def _drive(theta=0.6, constant=False, n_el=12):
    d = load_drive(EXAMPLES / "cepon2009_moreau.toml")
    upd = {"belt": d.belt.model_copy(update={"elements": n_el}),
           "solver": d.solver.model_copy(update={"theta": theta, "step_s": H, "output_interval_s": 10 * H})}
    d = d.model_copy(update=upd)
    if constant:  # the driver at a constant 10 rad/s, a constant 5 N m load
        data = d.model_dump(mode="json", exclude_none=True)
        data["pulleys"][0]["drive"]["profile"] = {"type": "constant", "value": 10.0}
        data["pulleys"][1]["drive"]["profile"] = {"type": "constant", "value": -5.0}
        d = parse_drive(data, name=d.name)
    return d


def _run(drive):
    out = simulate(drive, progress=False, t_end=N_STEPS * H)
    assert out.success, out.integration.message
    return out, out.dataset()


@pytest.fixture(scope="module")
def runs():
    return {th: _run(_drive(theta=th)) for th in (0.5, 0.6)}


def test_samples_carry_the_energy_flows_and_the_summary_their_balance(runs):
    out, ds = runs[0.6]
    for name in ENERGY_TERMS + ("body_kinetic_energy_J",):
        assert name in ds and ds[name].attrs["units"] == "J"
    assert ds["drive_work_J"].values[0] == 0.0  # sums from the start
    eb = out.summary["energy_balance"]
    assert set(eb) == {"run", "window"} and eb["run"]["t1_s"] == pytest.approx(N_STEPS * H)
    assert "residual / work of the drives" in format_energy_balance(eb["run"])


@pytest.mark.parametrize("theta", [0.5, 0.6])
def test_step_energy_identity_holds_to_round_off(runs, theta):
    """W_drive + W_body + W_belt + W_N + W_T = dKE_belt + dKE_bodies + D_num, the energy identity of
    the theta-method's step (kinetic energies from the sampled states)."""
    b = energy_balance(runs[theta][1])
    assert b["drive_work_J"] > 0.1  # the driver spins the belt up: a real test
    assert abs(b["bookkeeping_residual_J"]) < 1e-9 * b["drive_work_J"]


def test_drive_work_is_speed_times_torque_impulse_and_load_times_angle():
    out, ds = _run(_drive(constant=True))
    t = ds["time"].values
    i0, i1 = 10, len(t) - 1
    tq = ds["drive_torque_Nm"].values  # interval means of the impulses since the previous sample
    th = ds["theta_rad"].values
    dt = np.diff(t)[i0:i1]
    w_driver = 10.0 * float(np.sum(tq[i0 + 1:i1 + 1, 0] * dt))
    w_load = -5.0 * float(th[i1, 1] - th[i0, 1])
    w = float(ds["drive_work_J"].values[i1] - ds["drive_work_J"].values[i0])
    assert w_driver > 0 > w_load
    assert w == pytest.approx(w_driver + w_load, rel=1e-9)


def test_one_steps_damping_dissipation_is_the_elements_dissipated_power():
    sysm = with_moreau(build(_drive()))
    k, y, st = moreau_steps(sysm.model, sysm.data, sysm.y0.copy(), 0.0, H, 0, 300, sysm.par)
    assert st == 0
    e0 = sysm.par.energy.copy()
    k, y1, st = moreau_steps(sysm.model, sysm.data, y, 0.0, H, 300, 301, sysm.par)
    assert st == 0
    nq = sysm.model.layout.nq
    th = sysm.par.theta
    v_th = (1.0 - th) * y[nq:2 * nq] + th * y1[nq:2 * nq]
    conn = sysm.model.belt.conn
    E = gather_elements(np.ascontiguousarray(y[:nq]), conn)
    Ed = gather_elements(np.ascontiguousarray(v_th), conn)
    expected = H * sysm.element.dissipation(E, Ed)
    got = sysm.par.energy[ENERGY_TERMS.index("damping_dissipation_J")] - e0[ENERGY_TERMS.index("damping_dissipation_J")]
    assert expected > 0
    assert got == pytest.approx(expected, rel=1e-9)


def test_theta_one_half_closes_the_balance_and_theta_above_loses_the_methods_dissipation(runs):
    half = energy_balance(runs[0.5][1])
    assert half["numerical_dissipation_J"] == 0.0
    assert half["relative_residual"] < 1e-3
    b = energy_balance(runs[0.6][1])
    assert b["numerical_dissipation_J"] > 0.0
    # the residual is the method's dissipation less the quadrature error (to round-off), and
    # larger than theta = 1/2's
    assert b["residual_J"] == pytest.approx(b["numerical_dissipation_J"] - b["quadrature_error_J"],
                                            abs=1e-9 * b["drive_work_J"])
    assert b["relative_residual"] > 3 * half["relative_residual"]


def test_a_resumed_run_is_balanced_from_its_resume_on():
    """The sums restart from zero at a resume (they are not checkpointed): the balance uses only
    the samples after it."""
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    flows = {"time": t, "drive_work_J": np.array([0.0, 1.0, 2.0, 0.5, 1.5]),
             "kinetic_energy_J": np.array([0.0, 1.0, 2.0, 2.5, 3.5])}
    for k in ("body_force_work_J", "belt_force_work_J", "damping_dissipation_J", "normal_contact_work_J",
              "friction_work_J", "numerical_dissipation_J", "body_kinetic_energy_J", "strain_energy_J"):
        flows[k] = np.zeros_like(t)
    whole = energy_balance(flows)
    assert whole["drive_work_J"] == pytest.approx(1.5) and whole["residual_J"] == pytest.approx(-2.0)
    after = energy_balance(flows, resumed_at=0.2)  # from the first sample after the resume
    assert after["t0_s"] == pytest.approx(0.3) and after["drive_work_J"] == pytest.approx(1.0)
    assert after["residual_J"] == pytest.approx(0.0)
    assert energy_balance(flows, (0.0, 0.4), resumed_at=0.35) is None  # one sample left
