"""Runs that lose nothing (issue 14, items 1-3): results.nc written while the run proceeds, a
readable file after SIGINT / SIGTERM / SIGKILL, checkpoints and ``--resume`` reproducing the
uninterrupted run bit for bit, refused resumes, and the failures a run diagnoses (non-finite
state, penetration, unsolved LCP, energy growth) with their message, exit status and saved state.

The subprocess runs reuse the Numba cache on disk (compiled once per tree)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from beltdrive.checkpoint import CHECKPOINT, FAILURE_STATE, load
from beltdrive.cli import main

from _foundation_util import BELT_MATERIAL_TOML, RING_TOML_TEMPLATE

netCDF4 = pytest.importorskip("netCDF4")
h5py = pytest.importorskip("h5py")

SRC = str(Path(__file__).resolve().parents[1] / "src")

#: two pulleys, 10 elements, speed ramp on the driver, torque on the driven pulley
TWO_PULLEY = """
name = "tiny_two"
[belt]
""" + BELT_MATERIAL_TOML + """elements = 10
initial_tension_N = 300.0
[[pulleys]]
name = "driver"
center_m = [0.0, 0.0]
radius_m = 0.05
inertia_kg_m2 = 1e-3
drive = {{ kind = "speed", profile = {{ type = "ramp", value = 30.0, ramp_time_s = 0.01 }} }}
[[pulleys]]
name = "driven"
center_m = [0.25, 0.0]
radius_m = 0.05
inertia_kg_m2 = 1e-3
drive = {{ kind = "torque", profile = {{ type = "constant", value = -1.0 }} }}
{contact}
[solver]
step_s = 2e-5
t_end_s = {t_end}
output_interval_s = 2e-4
{solver}
[output]
chunk_samples = 10
checkpoint_interval_s = 0
"""

RING = RING_TOML_TEMPLATE


def _write(tmp_path, name, text) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "NUMBA_NUM_THREADS"):
        env[v] = "1"
    return env


def _samples(path: Path) -> int:
    """Samples in results.nc, read with plain netCDF4 (0 while it does not exist or is being written)."""
    try:
        with netCDF4.Dataset(path) as nc:
            return len(nc.dimensions["time"])
    except (OSError, KeyError, RuntimeError):
        return 0


def _read_all(path: Path) -> dict:
    """Every variable of results.nc with plain netCDF4 (no masking)."""
    out = {}
    with netCDF4.Dataset(path) as nc:
        for name, var in nc.variables.items():
            var.set_auto_mask(False)
            assert "units" in var.ncattrs() and "long_name" in var.ncattrs(), name
            out[name] = np.array(var[:])
        out["_time_vars"] = {n for n, v in nc.variables.items() if v.dimensions[:1] == ("time",)}
        out["_attrs"] = {a: nc.getncattr(a) for a in nc.ncattrs()}
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run (in this process) of the drive the signal tests interrupt."""
    d = tmp_path_factory.mktemp("ref")
    drive = _write(d, "drive.toml", TWO_PULLEY.format(t_end=0.04, contact="", solver=""))
    rc = main(["run", str(drive), "--out", str(d / "out"), "--no-progress"])
    assert rc == 0
    return drive, d / "out"


def _assert_same_results(a: dict, b: dict, n: int | None = None) -> float:
    """All variables equal (bit for bit) over the first n samples; the max abs difference."""
    worst = 0.0
    time_vars = a.get("_time_vars", TIME_VARS)
    for name, va in a.items():
        if name == "_time_vars":
            continue
        if name == "_attrs":
            continue
        vb = b[name]
        if va.ndim and n is not None and name in time_vars:
            va, vb = va[:n], vb[:n]
        assert va.shape == vb.shape, name
        if va.dtype.kind == "f":
            np.testing.assert_array_equal(va, vb, err_msg=name)  # NaN == NaN here
            both = np.isfinite(va) & np.isfinite(vb)
            worst = max(worst, float(np.max(np.abs(va[both] - vb[both]), initial=0.0)))
        else:
            np.testing.assert_array_equal(va, vb, err_msg=name)
    return worst


TIME_VARS = {"time", "theta_rad", "omega_rad_s", "drive_torque_Nm", "belt_torque_Nm", "axial_force_N",
             "kinetic_energy_J", "strain_energy_J", "nodes", "contact_pulley", "contact_wrap_angle_rad",
             "contact_set", "lambda_N_N", "lambda_T_N", "f_N_N_m", "f_T_N_m", "gT_dot_m_s", "gN_m",
             "span_tension_N"}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["SIGINT", "SIGTERM", "SIGKILL"])
def test_signal_leaves_readable_results_and_resume_reproduces_the_run(reference, tmp_path, sig, capsys):
    drive, ref_dir = reference
    ref = _read_all(ref_dir / "results.nc")
    n_total = ref["time"].size
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "beltdrive.cli", "run", str(drive), "--out", str(out),
                             "--no-progress"], env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while _samples(out / "results.nc") < 20 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    expected_rc = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -signal.SIGKILL}[sig]
    assert proc.returncode == expected_rc, err

    # readable with plain netCDF4 and h5py, every sample up to the last written is the reference's
    part = _read_all(out / "results.nc")
    n = part["time"].size
    assert 20 <= n < n_total
    _assert_same_results(part, ref, n)
    with h5py.File(out / "results.nc", "r") as h:
        assert h["time"].shape == (n,) and h["nodes"].shape[0] == n
        np.testing.assert_array_equal(h["omega_rad_s"][...], ref["omega_rad_s"][:n])
        assert h["omega_rad_s"].attrs["units"] == b"rad s-1"
    assert part["_attrs"]["complete"] == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    if sig == signal.SIGKILL:
        assert summary["status"] == "running"  # written when the run started: a killed run never looks done
        assert part["_attrs"]["status"] == -1
    else:
        name = "SIGINT" if sig == signal.SIGINT else "SIGTERM"
        assert summary["status"] == "interrupted" and name in summary["message"], summary["message"]
        assert summary["checkpoint"] == CHECKPOINT and "--resume" in err
        assert part["_attrs"]["status"] == 3
    ck = load(out / CHECKPOINT)
    assert 0 < ck.n_samples <= n
    assert main(["report", str(out)]) == 2  # stopped before the averaging window: said, no traceback
    assert "resume it with beltdrive run ... --resume" in capsys.readouterr().err  # it left a checkpoint

    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--resume"]) == 0  # in this process
    whole = _read_all(out / "results.nc")
    assert whole["time"].size == n_total
    assert _assert_same_results(whole, ref) == 0.0
    assert whole["_attrs"]["complete"] == 1 and whole["_attrs"]["status"] == 0
    s, r = (json.loads((d / "summary.json").read_text()) for d in (out, ref_dir))
    assert s["resumed_from_t_s"] == [pytest.approx(ck.t, abs=0)]
    for d in (s, r):
        for key in ("wall_time_s", "compile_time_s", "kernels_compiled"):
            d["performance"].pop(key)
        d.pop("resumed_from_t_s")
    assert s == r  # window means, counters, spans: identical
    assert not (out / CHECKPOINT).exists()  # a complete run keeps no checkpoint


def test_resume_refused_with_another_drive_or_t_end(tmp_path, capsys):
    drive = _write(tmp_path, "drive.toml", TWO_PULLEY.format(t_end=0.004, contact="", solver=""))
    out = tmp_path / "out"
    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--resume"]) == 2
    assert "no such folder" in capsys.readouterr().err
    out.mkdir()
    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--resume"]) == 2
    assert "holds no checkpoint" in capsys.readouterr().err
    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--resume", "--force"]) == 2
    assert "exclude each other" in capsys.readouterr().err
    # a run stopped part-way (an LCP failure is provoked below; here: the shortened --t-end of
    # a complete run is refused, then an interrupted run is emulated by keeping its checkpoint)
    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--force"]) == 0
    capsys.readouterr()
    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--resume"]) == 2
    assert "complete run" in capsys.readouterr().err
    from beltdrive import checkpoint
    from beltdrive.model import load_drive

    ck = checkpoint.Checkpoint(k=10, t=2e-4, y=np.zeros(3), data={}, n_samples=2, h=2e-5, n_steps=200, t_end_s=0.004,
                               drive_sha256=checkpoint.drive_hash(load_drive(drive)),
                               run_sha256=checkpoint.run_hash(load_drive(drive), 0.004))
    checkpoint.save(out / CHECKPOINT, ck)
    changed = _write(tmp_path, "changed.toml", TWO_PULLEY.format(t_end=0.004, contact="", solver="")
                     .replace("value = -1.0", "value = -2.0"))
    assert main(["run", str(changed), "--out", str(out), "--no-progress", "--resume"]) == 2
    err = capsys.readouterr().err
    assert "another drive file" in err and "sha256" in err
    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--resume", "--t-end", "0.003"]) == 2
    assert "--t-end must be the same" in capsys.readouterr().err
    # settings that do not change the run may change
    cosmetic = _write(tmp_path, "cosmetic.toml", TWO_PULLEY.format(t_end=0.004, contact="", solver="progress = false")
                      .replace("chunk_samples = 10", "chunk_samples = 7"))
    assert checkpoint.check_resumable(out, load_drive(cosmetic), 0.004).k == 10


def _failed(out: Path, kind: str, err: str) -> dict:
    """The checks every provoked failure must pass; returns summary.json's failure block."""
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "failed" and s["complete"] is False
    f = s["failure"]
    assert f["kind"] == kind
    assert f["message"] in err and "t = " in f["message"] and "; where: " in f["message"]
    assert f["message"].endswith("what to try: " + f["advice"])
    assert f["state_file"] == FAILURE_STATE
    st = load(out / FAILURE_STATE)
    assert st.failure_kind == kind and np.all(np.isfinite(st.y))
    assert abs(st.t - f["t_s"]) <= 2 * st.h + 1e-12 or st.t <= f["t_s"]
    n = _samples(out / "results.nc")
    assert n >= 1  # the samples up to the failure are kept
    with netCDF4.Dataset(out / "results.nc") as nc:
        assert nc.getncattr("complete") == 0 and nc.getncattr("status") != 0
    return f


def test_absurd_step_stops_with_non_finite_state(tmp_path, capsys):
    drive = _write(tmp_path, "ring.toml", RING.format(step=2e-2, t_end=1.0, out=0.5))  # 100 x the stable step
    out = tmp_path / "out"
    assert main(["run", str(drive), "--out", str(out), "--no-progress"]) == 1
    err = capsys.readouterr().err
    f = _failed(out, "non_finite", err)
    assert "no longer finite" in f["what"] and "smaller solver.step_s" in f["advice"]
    assert "belt node" in f["message"] and f["where"]["first_non_finite"]["node"] >= 0
    # the failure measures the drive's stable step and says how far the step is beyond it
    assert 50 < f["where"]["step_to_stable"] < 200
    assert f["advice"].startswith("solver.step_s = 0.02 s is ") and "times the stable RK4 step" in f["advice"]
    # the report of the failed run says what to do: mend the step and run again, no --resume
    assert main(["report", str(out)]) == 2
    err = capsys.readouterr().err
    assert "it failed and leaves no checkpoint; solver.step_s = 0.02 s is " in err
    assert err.rstrip().endswith("then run it again with beltdrive run ... --force)") and "--resume" not in err


def test_unstable_step_stops_with_energy_growth(tmp_path, capsys):
    # 1.3 x the stable step, sampled every step: the energy grows exponentially but stays finite
    # for a few steps; the same ring at 0.9 x the stable step runs through
    ok = _write(tmp_path, "ok.toml", RING.format(step=1.8e-4, t_end=0.02, out=1.8e-4))
    assert main(["run", str(ok), "--out", str(tmp_path / "ok"), "--no-progress"]) == 0
    drive = _write(tmp_path, "ring.toml", RING.format(step=2.6e-4, t_end=0.02, out=2.6e-4))
    out = tmp_path / "out"
    assert main(["run", str(drive), "--out", str(out), "--no-progress"]) == 1
    f = _failed(out, "energy_growth", capsys.readouterr().err)
    assert f["where"]["energy_J"] > 10 * f["where"]["reference_J"]
    assert "element" in f["message"] and "node" in f["message"]
    # the stable step measured on the linearised drive agrees with what the two runs show: the
    # step that grows (2.6e-4 s) is beyond it, the one that runs through (1.8e-4 s) within it
    assert 1.8e-4 < f["where"]["stable_step_s"] < 2.6e-4
    # (the run steps with h = 0.02 s / 77, within 0.2 % of solver.step_s)
    assert f["where"]["step_to_stable"] == pytest.approx(0.02 / 77 / f["where"]["stable_step_s"], rel=1e-9)
    assert "times the stable RK4 step" in f["advice"]


def test_tiny_penalty_stops_at_the_penetration_bound(tmp_path, capsys):
    # with the default K_p = 5e6 N/m this coarse mesh penetrates 1.44 mm at most (the initial
    # Hermite shape on R = 0.05 m); with K_p = 10 N/m the belt sinks to 3.3 mm by 0.02 s
    bound = "max_penetration_m = 3e-3"
    stiff = _write(tmp_path, "stiff.toml", TWO_PULLEY.format(t_end=0.03, contact="", solver=bound))
    assert main(["run", str(stiff), "--out", str(tmp_path / "stiff"), "--no-progress"]) == 0  # default K_p
    capsys.readouterr()
    soft = _write(tmp_path, "soft.toml", TWO_PULLEY.format(t_end=0.03, solver=bound,
                                                           contact="[contact]\npenalty_stiffness_N_m = 10.0"))
    out = tmp_path / "out"
    assert main(["run", str(soft), "--out", str(out), "--no-progress"]) == 1
    f = _failed(out, "penetration", capsys.readouterr().err)
    assert f["where"]["max_penetration_m"] > 3e-3 and f["t_s"] > 0.005
    assert f["where"]["pulley"] in ("driver", "driven") and f["where"]["element"] in range(10)
    assert "stiffer contact.penalty_stiffness_N_m" in f["advice"]


def test_forced_lcp_failure_stops_with_its_message(tmp_path):
    """Test-only hook: an acceptance tolerance below zero (ContactModel.check_tol) rejects every
    LCP solution, so the warm start and both Lemke runs fail on the first LCP with contact."""
    from beltdrive.engine.build import build
    from beltdrive.model import load_drive
    from beltdrive.simulation import simulate

    drive = load_drive(_write(tmp_path, "d.toml", TWO_PULLEY.format(t_end=0.002, contact="", solver="")))
    sysm = build(drive)
    sysm.model = sysm.model._replace(contact=sysm.model.contact._replace(check_tol=-1.0))
    out = tmp_path / "out"
    outcome = simulate(drive, out_dir=out, progress=False, system=sysm)
    assert not outcome.success
    f = _failed(out, "lcp_failed", outcome.integration.message)
    assert "not solved by Lemke's algorithm (check failed)" in f["what"]
    assert f["where"]["lcp_size"] > 0 and {c["pulley"] for c in f["where"]["contacts"]} == {"driver", "driven"}


def test_recorder_memory_is_bounded_by_the_chunk(tmp_path, monkeypatch):
    from beltdrive.model import load_drive
    from beltdrive.results import Recorder
    from beltdrive.simulation import simulate

    held = []
    orig = Recorder.flush

    def flush(self):
        held.append(len(self.times))
        orig(self)

    monkeypatch.setattr(Recorder, "flush", flush)
    drive = load_drive(_write(tmp_path, "d.toml", TWO_PULLEY.format(t_end=0.01, contact="", solver="")
                              .replace("checkpoint_interval_s = 0", "checkpoint_interval_s = 1000")))
    out = simulate(drive, out_dir=tmp_path / "out", progress=False)
    assert out.success and max(held) <= 10 and _samples(tmp_path / "out" / "results.nc") == 51
    assert len(out.recorder.times) == 0


def test_resume_from_an_older_checkpoint_rewrites_the_later_samples(reference, tmp_path, monkeypatch, interrupt_at):
    """A kill between an append and the next checkpoint leaves samples after the checkpoint's:
    the resumed run writes them again (identical) and goes on.  Emulated in this process: the run
    is stopped (as by SIGINT) at t = 0.006 s and its checkpoint replaced by the one of 0.002 s."""
    import shutil

    from beltdrive import simulation
    from beltdrive.model import load_drive

    drive_file, ref_dir = reference
    ref = _read_all(ref_dir / "results.nc")
    out = tmp_path / "out"
    saved = tmp_path / "early.npz"
    orig_ck = simulation._Run.checkpoint

    def checkpoint(self, k, t, y):
        orig_ck(self, k, t, y)
        if not saved.exists() and t >= 0.002 - 1e-12:
            shutil.copy(out / CHECKPOINT, saved)

    interrupt_at(0.006)
    monkeypatch.setattr(simulation._Run, "checkpoint", checkpoint)
    drive = load_drive(drive_file)
    first = simulation.simulate(drive, out_dir=out, progress=False)
    assert first.summary["status"] == "interrupted"
    monkeypatch.undo()
    n_killed = _samples(out / "results.nc")
    shutil.copy(saved, out / CHECKPOINT)
    assert load(out / CHECKPOINT).n_samples < n_killed
    again = simulation.simulate(drive, out_dir=out, progress=False, resume=True)
    assert again.success
    assert _assert_same_results(_read_all(out / "results.nc"), ref) == 0.0


def test_the_driver_loop_takes_another_stepper(tmp_path):
    """integrate(..., stepper=...) runs any stepper with rk4_steps' signature (the plug for a
    second integrator); wrapping rk4_steps gives the same trajectory, one call per sample."""
    from beltdrive.engine.build import build
    from beltdrive.engine.integrate import SaveAt, integrate, rk4_steps
    from beltdrive.model import load_drive

    drive = load_drive(_write(tmp_path, "d.toml", TWO_PULLEY.format(t_end=0.002, contact="", solver="")))
    calls = []

    def stepper(model, data, y, t0, h, k0, k1):
        calls.append((k0, k1))
        return rk4_steps(model, data, y, t0, h, k0, k1)

    ends = []
    for st in (rk4_steps, stepper):
        s = build(drive)
        res = integrate(s.model, s.data, s.y0, 0.002, 2e-5, SaveAt(every=10), lambda t, y: None, stepper=st)
        assert res.success and res.steps == 100
        ends.append(res.y)
    np.testing.assert_array_equal(ends[0], ends[1])
    assert calls == [(k, k + 10) for k in range(0, 100, 10)]


def test_a_folder_holding_a_checkpoint_is_refused_without_force_and_replaced_whole_with_it(tmp_path, capsys):
    drive = _write(tmp_path, "drive.toml", TWO_PULLEY.format(t_end=0.002, contact="", solver=""))
    out = tmp_path / "out"
    out.mkdir()
    (out / CHECKPOINT).write_bytes(b"a checkpoint of another run")
    (out / FAILURE_STATE).write_bytes(b"a failure state of another run")
    assert main(["run", str(drive), "--out", str(out), "--no-progress"]) == 2
    assert "already holds results (checkpoint.npz, failure_state.npz)" in capsys.readouterr().err
    assert (out / CHECKPOINT).read_bytes() == b"a checkpoint of another run"
    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--force"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["results.nc", "summary.json"]


def test_a_keyboard_interrupt_inside_the_run_keeps_the_chunks_and_the_last_checkpoint(reference, tmp_path,
                                                                                        monkeypatch):
    """A second Ctrl-C raises KeyboardInterrupt wherever the run is (here: inside a sample, as
    the recorder takes it): the chunks written and the last checkpoint stay and --resume
    reproduces the run."""
    from beltdrive import simulation
    from beltdrive.model import load_drive
    from beltdrive.results import Recorder

    drive_file, ref_dir = reference
    ref = _read_all(ref_dir / "results.nc")
    out = tmp_path / "out"
    orig = Recorder.__call__

    def call(self, t, y):
        if t >= 0.0063 - 1e-12:
            raise KeyboardInterrupt
        orig(self, t, y)

    monkeypatch.setattr(Recorder, "__call__", call)
    drive = load_drive(drive_file)
    first = simulation.simulate(drive, out_dir=out, progress=False)
    monkeypatch.undo()
    assert first.summary["status"] == "interrupted" and "second interrupt" in first.summary["message"]
    n = _samples(out / "results.nc")
    assert n == 30 and load(out / CHECKPOINT).n_samples == 30  # chunks of 10: t <= 0.0058 s
    _assert_same_results(_read_all(out / "results.nc"), ref, n)
    assert simulation.simulate(drive, out_dir=out, progress=False, resume=True).success
    assert _assert_same_results(_read_all(out / "results.nc"), ref) == 0.0


def test_a_checkpoint_leaves_out_trailing_zeros_and_reads_back_whole(tmp_path):
    """A large 1-D data array (the LCP's caches: allocated for every possible point, mostly
    zeros) is written without its trailing zeros and padded back on reading: the data read back
    equal the data written, dtype and shape included; the file holds the used part only; a
    checkpoint of the earlier format (every array whole) still reads."""
    from beltdrive import checkpoint

    n = 1_000_000
    used = np.zeros(n)
    used[:1000] = np.arange(1000) + 0.5
    used[5000] = -1.0  # a stale entry beyond the used prefix is kept
    data = {"gbuf": used, "cbuf": np.zeros(n), "memN": np.ones(7, dtype=bool), "ckey": np.arange(5000, dtype=np.int64)}
    ck = checkpoint.Checkpoint(k=3, t=1e-4, y=np.arange(4.0), data=data, n_samples=1, h=1e-5, n_steps=9, t_end_s=1e-3,
                               drive_sha256="a", run_sha256="b")
    checkpoint.save(tmp_path / "c.npz", ck)
    assert (tmp_path / "c.npz").stat().st_size < 200_000  # against 16 MB whole
    back = checkpoint.load(tmp_path / "c.npz")
    assert set(back.data) == set(data)
    for k, v in data.items():
        assert back.data[k].dtype == v.dtype and back.data[k].shape == v.shape
        np.testing.assert_array_equal(back.data[k], v)
    # the earlier format: no "trimmed" in the meta, every array whole
    meta = {"format": "beltdrive-checkpoint-1", "k": 3, "t": 1e-4, "n_samples": 1, "h": 1e-5, "n_steps": 9,
            "t_end_s": 1e-3, "drive_sha256": "a", "run_sha256": "b"}
    with open(tmp_path / "old.npz", "wb") as f:
        np.savez(f, meta=np.array(json.dumps(meta)), y=np.arange(4.0), **{f"data_{k}": v for k, v in data.items()})
    old = checkpoint.load(tmp_path / "old.npz")
    np.testing.assert_array_equal(old.data["gbuf"], used)


def test_a_resumed_moreau_jean_run_is_the_uninterrupted_one(tmp_path, monkeypatch, interrupt_at):
    """A Moreau-Jean run (the paper's drive, 20 elements, 2.5e-4 s steps, 40 ms) stopped as by
    SIGINT at half the run and resumed from its checkpoint, whose LCP caches (which Moreau-Jean
    leaves empty) are written without their zeros: it ends in the uninterrupted run's state,
    bit for bit."""
    import tomllib

    from beltdrive import checkpoint, simulation
    from beltdrive.model import parse_drive

    data = tomllib.loads((Path(__file__).resolve().parents[1] / "examples" / "cepon2009_moreau.toml").read_text())
    data["belt"]["elements"] = 20
    data["solver"].update(t_end_s=0.04, output_interval_s=2e-3)
    data["output"] = {"window_s": [0.02, 0.04]}
    d = parse_drive(data, name="mj")
    ref = simulation.simulate(d, out_dir=tmp_path / "ref")
    assert ref.success
    interrupt_at(0.02)
    first = simulation.simulate(d, out_dir=tmp_path / "cut")
    assert first.summary["status"] == "interrupted"
    monkeypatch.undo()
    ck = np.load(tmp_path / "cut" / CHECKPOINT)
    saved = json.loads(str(ck["meta"]))["trimmed"]
    assert {"gbuf", "cbuf"} <= set(saved) and ck["data_gbuf"].size == 0  # written without their zeros
    assert checkpoint.load(tmp_path / "cut" / CHECKPOINT).data["gbuf"].size == saved["gbuf"]
    again = simulation.simulate(d, out_dir=tmp_path / "cut", resume=True)
    assert again.success
    np.testing.assert_array_equal(again.integration.y, ref.integration.y)


def test_lcp_failure_advice_names_too_many_contact_points():
    """An LCP failure of a drive with more than two contact points per element says that they
    over-constrain a sticking element (a 0.025 m motor at 60 elements with four points per
    element failed its first LCP so, 2026-12-25); with the default two it gives the usual advice."""
    from types import SimpleNamespace

    from beltdrive.diagnose import ADVICE, lcp_failure
    from beltdrive.engine.constants import C_FAILED_SIZE

    counters = np.zeros(C_FAILED_SIZE + 8)
    counters[C_FAILED_SIZE] = 437
    for points, named in (([0.125, 0.375, 0.625, 0.875], True), ([0.25, 0.75], False)):
        system = SimpleNamespace(data=SimpleNamespace(counters=counters),
                                 drive=SimpleNamespace(contact=SimpleNamespace(points=points)))
        f = lcp_failure(system, 0.0, np.zeros(4), 5e-6)  # its sampling fails on this stand-in: no text
        assert f.kind == "lcp_failed" and "size 437" in f.what
        assert f.advice.endswith(ADVICE["lcp_failed"])
        assert ("contact.points has 4 points per element" in f.advice) == named
        assert f.where.get("points_per_element") == (4 if named else None)
