"""RK4 with ``output.contact_forces = "interval_mean"``: the samples hold the mean of the stages'
contact forces (RK4's weights) over the output interval, the trajectory is RK4's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine.build import build
from beltdrive.engine.integrate import RK4_WEIGHTS
from beltdrive.engine.rhs import evaluate
from beltdrive.model import DriveFileError, load_drive, parse_drive
from beltdrive.simulation import simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
H = 5e-6
EVERY = 20
N_STEPS = 120


def _drive(forces=None, every=EVERY):
    d = load_drive(EXAMPLES / "cepon2009_steady.toml")
    return d.model_copy(update={
        "belt": d.belt.model_copy(update={"elements": 12}),
        "solver": d.solver.model_copy(update={"step_s": H, "output_interval_s": every * H}),
        "output": d.output.model_copy(update={"contact_forces": forces, "window_s": None})})


def _run(forces):
    out = simulate(_drive(forces), progress=False, t_end=N_STEPS * H)
    assert out.success, out.integration.message
    rec = out.recorder
    return out, np.asarray(rec.times), {k: np.stack(rec.data[k]) for k in rec.data if k != "nodes"}


@pytest.fixture(scope="module")
def runs():
    return _run(None), _run("interval_mean")


def test_the_trajectory_is_rk4s_to_the_last_bit(runs):
    (plain, t0, a), (mean, t1, b) = runs
    assert type(mean.system).__name__ == "Rk4MeanSystem" and type(plain.system).__name__ == "System"
    np.testing.assert_array_equal(t0, t1)
    np.testing.assert_array_equal(plain.integration.y, mean.integration.y)
    for key in ("theta_rad", "omega_rad_s", "axial_force_N", "contact_set", "contact_pulley", "gN_m",
                "span_tension_N", "drive_torque_Nm"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert plain.summary["contact_force_samples"] == {"kind": "at_sample"}
    assert mean.summary["contact_force_samples"] == {"kind": "interval_mean", "interval_s": pytest.approx(EVERY * H),
                                                     "steps": EVERY}


def test_a_sample_holds_the_weighted_stage_forces_over_the_interval(runs):
    """The same steps by hand (the engine's ``evaluate`` at RK4's four stage states, the state
    advanced in Python): each sample's normal and tangential force of every point closed at
    the sample, and its hub loads, are sum(b_i h lambda_i) / (EVERY h)."""
    (_, _, at), (mean, times, rec) = runs
    d = _drive()
    sysm = build(d)
    model, data = sysm.model, sysm.data.copy()
    y = sysm.y0.copy()
    P = sysm.points.n
    npul = len(sysm.names)
    accN, accT, accF = np.zeros(P), np.zeros(P), np.zeros((npul, 2))
    j = 1
    for k in range(N_STEPS):
        t = k * H
        stages = ((0.0, None), (0.5, 0), (0.5, 1), (1.0, 2))
        ds = []
        for (c, prev), w in zip(stages, RK4_WEIGHTS):
            ys = y if prev is None else y + c * H * ds[prev]
            ev = evaluate(model, data, t + c * H, ys)
            assert ev.status == 0
            idx = ev.kin.idx
            accN[idx] += w * H * ev.forces.lamN
            accT[idx] += w * H * ev.forces.lamT
            for i, p in enumerate(ev.kin.pulley):
                accF[p] -= w * H * (ev.kin.m[i] * ev.forces.lamN[i] + ev.kin.t[i] * ev.forces.lamT[i])
            ds.append(ev.dy)
        y = y + (H / 6.0) * (((ds[0] + 2.0 * ds[1]) + 2.0 * ds[2]) + ds[3])
        if (k + 1) % EVERY == 0:
            assert times[j] == pytest.approx((k + 1) * H, abs=1e-15)
            on = rec["contact_pulley"][j] >= 0
            assert on.sum() > 10
            dt = EVERY * H
            np.testing.assert_allclose(rec["lambda_N_N"][j][on], accN[on] / dt, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(rec["lambda_T_N"][j][on], accT[on] / dt, rtol=1e-9, atol=1e-9)
            np.testing.assert_array_equal(rec["lambda_N_N"][j][~on], 0.0)
            np.testing.assert_allclose(rec["hub_load_x_N"][j], accF[:, 0] / dt, rtol=1e-9)
            np.testing.assert_allclose(rec["hub_load_y_N"][j], accF[:, 1] / dt, rtol=1e-9)
            # the forces per unit length over the same point lengths as the sample's own forces
            with np.errstate(invalid="ignore", divide="ignore"):
                np.testing.assert_allclose((rec["f_N_N_m"][j] / rec["lambda_N_N"][j])[on],
                                           (at["f_N_N_m"][j] / at["lambda_N_N"][j])[on], rtol=1e-12)
            accN[:] = accT[:] = accF[:] = 0.0
            j += 1
    assert j == len(times)
    # the first sample (no time before it) holds the forces of its state
    np.testing.assert_array_equal(rec["lambda_N_N"][0], at["lambda_N_N"][0])
    # and the means are not the forces at the sample: the test would not see a stepper that
    # recorded those (they differ by 5e-4 of the largest force here, measured: 1e5 times the
    # comparisons' rtol above)
    assert np.max(np.abs(rec["lambda_N_N"][1:] - at["lambda_N_N"][1:])) > 1e-5 * np.max(at["lambda_N_N"])


def test_the_keys_that_do_not_fit_the_integrator_are_refused():
    d = load_drive(EXAMPLES / "cepon2009_steady.toml").model_dump(mode="json")
    d["output"]["contact_forces"] = "last_step"
    with pytest.raises(DriveFileError, match=r"output\.contact_forces: \"last_step\" is for solver\.integrator"):
        parse_drive(d)
    d = load_drive(EXAMPLES / "cepon2009_moreau.toml").model_dump(mode="json")
    d["output"]["contact_forces"] = "at_sample"
    with pytest.raises(DriveFileError, match=r"output\.contact_forces: \"at_sample\" is for solver\.integrator"):
        parse_drive(d)
    assert load_drive(EXAMPLES / "cepon2009_moreau.toml").contact_force_kind == "interval_mean"
    assert load_drive(EXAMPLES / "cepon2009_steady.toml").contact_force_kind == "at_sample"


def test_a_results_file_without_the_attribute_is_read_as_before():
    """Files written before ``contact_force_kind`` was an attribute: RK4's forces at the sample
    (their drive_json says "interval_mean", the old default), Moreau-Jean's of its key."""
    import xarray as xr

    from beltdrive.report import contact_force_samples

    ds = xr.Dataset(coords={"time": np.arange(5) * 1e-3})
    old = _drive().model_copy(update={"output": _drive().output.model_copy(update={"contact_forces": "interval_mean"})})
    assert contact_force_samples(ds, old) == {"kind": "at_sample"}
    ds.attrs["contact_force_kind"] = "interval_mean"
    assert contact_force_samples(ds, old)["kind"] == "interval_mean"


def test_the_report_says_what_the_samples_are(tmp_path):
    from beltdrive.report import format_report, steady_report

    out = simulate(_drive("interval_mean"), out_dir=tmp_path, progress=False, t_end=N_STEPS * H)
    assert out.success, out.integration.message
    text = format_report(steady_report(tmp_path))
    assert "means over each 0.1 ms output interval (20 RK4 steps)" in text
    assert 'output.contact_forces = "at_sample" records the sampled state\'s' in text


def test_a_resumed_run_records_the_same_means(tmp_path, monkeypatch, interrupt_at):
    """A run stopped (as by SIGINT) after its sample at half the run and resumed from its
    checkpoint writes the results of the uninterrupted run, bit for bit: the sums restart at
    every sample, and a checkpoint is taken at a sample."""
    import xarray as xr

    from beltdrive import simulation

    d = _drive("interval_mean")
    d = d.model_copy(update={"solver": d.solver.model_copy(update={"t_end_s": N_STEPS * H})})
    ref = simulation.simulate(d, out_dir=tmp_path / "ref", progress=False)
    assert ref.success
    interrupt_at(0.5 * N_STEPS * H)
    first = simulation.simulate(d, out_dir=tmp_path / "cut", progress=False)
    assert first.summary["status"] == "interrupted"
    monkeypatch.undo()
    again = simulation.simulate(d, out_dir=tmp_path / "cut", progress=False, resume=True)
    assert again.success
    with xr.open_dataset(tmp_path / "ref" / "results.nc") as a, xr.open_dataset(tmp_path / "cut" / "results.nc") as b:
        assert a.sizes["time"] == b.sizes["time"] == N_STEPS // EVERY + 1
        for key in ("lambda_N_N", "lambda_T_N", "f_T_N_m", "hub_load_x_N", "omega_rad_s"):
            np.testing.assert_array_equal(a[key].values, b[key].values, err_msg=key)


def test_the_mean_hub_loads_are_the_time_average_of_the_instant_ones_on_a_three_pulley_drive():
    """An independent check on another layout (three pulleys, a back-side tensioner on its arm):
    the interval-mean hub loads of samples every 20 steps are the trapezoidal time average of
    the hub loads sampled at every step (RK4's forces at the sample) once the start-up's impacts
    are over (after 100 steps): in the median interval to 1e-5 of the largest hub load (the rule's
    own error where the forces are smooth), in the RMS over the intervals to 1e-3 (where contact
    events fall inside an interval); the forces at the sample differ from that average by ten
    times more (the check tells the two apart)."""
    d = load_drive(EXAMPLES / "tensioner_three_pulley.toml")
    h, n, every = 3e-6, 400, 20

    def run(forces, ev):
        dd = d.model_copy(update={
            "belt": d.belt.model_copy(update={"elements": 24}),
            "solver": d.solver.model_copy(update={"step_s": h, "output_interval_s": ev * h}),
            "output": d.output.model_copy(update={"contact_forces": forces, "window_s": None})})
        out = simulate(dd, progress=False, t_end=n * h)
        assert out.success, out.integration.message
        return {k: np.stack(out.recorder.data[k]) for k in ("hub_load_x_N", "hub_load_y_N")}

    at, mean = run(None, 1), run("interval_mean", every)
    scale = np.hypot(at["hub_load_x_N"], at["hub_load_y_N"]).max()
    for key in ("hub_load_x_N", "hub_load_y_N"):
        F = at[key]
        e_mean, e_at = [], []
        for j in range(100 // every + 1, n // every + 1):
            k0 = (j - 1) * every
            trap = (0.5 * F[k0] + F[k0 + 1:k0 + every].sum(axis=0) + 0.5 * F[k0 + every]) / every
            e_mean.append(np.abs(mean[key][j] - trap).max())
            e_at.append(np.abs(F[k0 + every] - trap).max())
        assert np.median(e_mean) <= 1e-5 * scale, (key, np.median(e_mean), scale)
        assert np.sqrt(np.mean(np.square(e_mean))) <= 1e-3 * scale, (key, e_mean, scale)
        assert np.median(e_at) >= 1e-4 * scale, (key, np.median(e_at), scale)
