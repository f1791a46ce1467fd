"""`beltdrive run` on a tiny ring writes results.nc and summary.json with the documented content."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from beltdrive.cli import main

from _foundation_util import RING_TOML_TEMPLATE

# stability.stable_step: 2.0e-4 s for this ring
RING_TOML = RING_TOML_TEMPLATE.format(step=2.0e-5, t_end=2.0e-3, out=2.0e-4)


@pytest.fixture()
def ring_file(tmp_path):
    p = tmp_path / "tiny_ring.toml"
    p.write_text(RING_TOML)
    return p


def test_cli_run_writes_results_and_summary(ring_file, tmp_path, capsys):
    xr = pytest.importorskip("xarray")
    out = tmp_path / "out"
    rc = main(["run", str(ring_file), "--out", str(out), "--no-progress"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "reached t_end" in cap.out

    with xr.open_dataset(out / "results.nc") as ds:
        for var in ["theta_rad", "omega_rad_s", "drive_torque_Nm", "belt_torque_Nm", "axial_force_N",
                    "kinetic_energy_J", "strain_energy_J", "nodes", "bp_x_m"]:
            assert var in ds.variables, var
        t = ds["time"].values
        np.testing.assert_allclose(t, np.arange(11) * 2e-4, atol=1e-15)  # t = 0 and every 10 steps
        assert ds["nodes"].shape == (11, 8, 4)
        assert ds["axial_force_N"].shape == (11, 8)  # one point per element (default)
        assert ds["time"].attrs["units"] == "s" and ds["axial_force_N"].attrs["units"] == "N"
        np.testing.assert_allclose(ds["bp_x_m"].values, (np.arange(8) + 0.5) / 8)
        # initial state: ring of radius R = L0 / (2 pi), i.e. at its natural length: no tension up
        # to the 8-element Hermite circle, whose mid-element stretch is short by ~2e-4
        # (measured -1.97 N = -2e-4 EA); tolerance 5e-4 EA = 5 N
        r0 = np.hypot(ds["nodes"].values[0, :, 0], ds["nodes"].values[0, :, 1])
        np.testing.assert_allclose(r0, 0.159154943, rtol=1e-9)
        assert np.max(np.abs(ds["axial_force_N"].values[0])) < 5.0
        # kinetic energy at t = 0: 0.5 * rho A L0 v^2 (rigid rotation at 10 m/s); the 8-element
        # Hermite curve lies slightly inside the circle between nodes (measured -1.0e-3): 3e-3
        assert ds["kinetic_energy_J"].values[0] == pytest.approx(0.5 * 1036e-4 * 1.0 * 100.0, rel=3e-3)
        F = ds["axial_force_N"].values
        t_rec = t

    s = json.loads((out / "summary.json").read_text())
    assert {"drive", "t_end_s", "window_s", "pulleys", "belt", "performance"} <= set(s)
    assert s["drive"] == "tiny_ring"
    assert s["t_end_s"] == pytest.approx(2e-3, rel=1e-12)
    assert s["pulleys"] == {}
    assert set(s["belt"]) >= {"axial_force_mean_N"}
    assert set(s["performance"]) >= {"wall_time_s", "steps", "rhs_evaluations"}
    assert s["performance"]["steps"] == 100
    assert s["performance"]["rhs_evaluations"] == 400  # 4 per RK4 step; sampling not counted
    assert s["performance"]["wall_time_s"] > 0
    # default window: the last third of the run; the mean is over the samples inside it
    assert s["window_s"] == pytest.approx([2e-3 * 2 / 3, 2e-3])
    sel = t_rec >= 2e-3 * 2 / 3 - 1e-12
    assert s["belt"]["axial_force_mean_N"] == pytest.approx(float(np.mean(F[sel])), rel=1e-12)
    assert s["belt"]["axial_force_mean_N"] > 1.0  # the spinning ring is being stretched


def test_cli_run_t_end_override(ring_file, tmp_path, capsys):
    out = tmp_path / "short"
    assert main(["run", str(ring_file), "--out", str(out), "--t-end", "4e-4", "--no-progress"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["performance"]["steps"] == 20
    assert s["t_end_s"] == pytest.approx(4e-4)
    assert s["window_s"][1] == pytest.approx(4e-4)
    assert main(["run", str(ring_file), "--t-end", "-1", "--no-progress"]) == 2
    assert "--t-end" in capsys.readouterr().err
    # shorter than one step (2e-5 s): refused as solver.t_end_s would be in the file
    assert main(["run", str(ring_file), "--out", str(tmp_path / "one"), "--t-end", "1e-5", "--no-progress"]) == 2
    assert "--t-end: must not be smaller than solver.step_s (2e-05 s)" in capsys.readouterr().err


def test_cli_engine_option(ring_file, tmp_path, capsys):
    """`--engine compiled` is the default and the only engine (summary.json says so); the
    reference NumPy code is the tests' oracle, not an engine of the CLI."""
    out = tmp_path / "compiled"
    assert main(["run", str(ring_file), "--out", str(out), "--no-progress", "--engine", "compiled"]) == 0
    assert json.loads((out / "summary.json").read_text())["performance"]["engine"] == "compiled"
    with pytest.raises(SystemExit) as exc:
        main(["run", str(ring_file), "--out", str(tmp_path / "python"), "--no-progress", "--engine", "python"])
    assert exc.value.code == 2


def test_output_to_a_closed_pipe_ends_without_a_traceback(ring_file, tmp_path):
    """``beltdrive report DIR | head``: when the reader goes away the command stops quietly
    (exit status 1), not with a BrokenPipeError traceback."""
    out = tmp_path / "out"
    assert main(["run", str(ring_file), "--out", str(out), "--no-progress"]) == 0
    r, w = os.pipe()
    os.close(r)  # nobody reads
    with os.fdopen(w, "w") as sink:
        proc = subprocess.run([sys.executable, "-m", "beltdrive.cli", "report", str(out)], stdout=sink,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    assert "Traceback" not in proc.stderr and "BrokenPipeError" not in proc.stderr, proc.stderr
    assert proc.returncode == 1
