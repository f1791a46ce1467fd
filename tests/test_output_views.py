"""Output safety, honest timing, portable results.nc, and the commands that show a run
(`plot`, `animate`, `export`), on a tiny two-pulley drive (12 elements, 5 ms)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from beltdrive.cli import main

from _foundation_util import BELT_MATERIAL_TOML

TINY = """
name = "tiny"

[belt]
""" + BELT_MATERIAL_TOML + """elements = 12
initial_tension_N = {T0}

[[pulleys]]
name = "driver"
center_m = [0.0, 0.0]
radius_m = 0.08125
inertia_kg_m2 = 0.02
drive = {{ kind = "speed", profile = {{ type = "ramp", value = 20.0, ramp_time_s = 0.002 }} }}

[[pulleys]]
name = "driven"
center_m = [0.253, 0.0]
radius_m = 0.08125
inertia_kg_m2 = 0.02
drive = {{ kind = "torque", profile = {{ type = "ramp", value = -5.0, ramp_time_s = 0.002 }} }}

[solver]
step_s = 1.0e-5
t_end_s = 0.005
output_interval_s = 2.5e-4
"""


def _drive_file(tmp_path, T0="300.0", name="tiny.toml"):
    p = tmp_path / name
    p.write_text(TINY.format(T0=T0))
    return p


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """One finished run of the tiny drive (compiled engine)."""
    tmp = tmp_path_factory.mktemp("tiny")
    out = tmp / "run"
    assert main(["run", str(_drive_file(tmp)), "--out", str(out), "--no-progress"]) == 0
    return out


# --------------------------------------------------------------------------- output safety
def _no_simulation(monkeypatch):
    def boom(*a, **k):  # pragma: no cover - must not be reached
        raise AssertionError("the run started")

    monkeypatch.setattr("beltdrive.simulation.simulate", boom)


def test_output_folder_that_cannot_be_created(tmp_path, capsys, monkeypatch):
    """--out below a file: exit 2 before the run starts, the message names the folder and the reason."""
    drive = _drive_file(tmp_path)
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    _no_simulation(monkeypatch)
    bad = blocker / "sub" / "run"
    assert main(["run", str(drive), "--out", str(bad), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "cannot create the folder" in err and "Not a directory" in err
    assert "Traceback" not in err
    # --out naming an existing file
    assert main(["run", str(drive), "--out", str(blocker), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert str(blocker) in err and "not a folder" in err


def test_output_folder_that_cannot_be_written(tmp_path, monkeypatch):
    """A folder that exists but takes no file (permissions, read-only file system; provoked here
    by the probe file failing, since the tests may run as root)."""
    import errno
    import tempfile

    from beltdrive.outdir import OutputDirError, prepare_out_dir

    def refuse(*a, **k):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(OutputDirError, match=r"--out .*ro: cannot write into the folder: Permission denied"):
        prepare_out_dir(tmp_path / "ro")


def test_existing_results_need_force(run_dir, tmp_path, capsys, monkeypatch):
    """A folder with results is refused without --force (untouched); with --force the new results
    replace the old ones whole and the figures/CSV made from the old ones are removed."""
    import shutil

    out = tmp_path / "again"
    shutil.copytree(run_dir, out)
    (out / "plots").mkdir()
    (out / "plots" / "speeds.png").write_bytes(b"old")
    (out / "csv").mkdir()
    before = {f: (out / f).read_bytes() for f in ("results.nc", "summary.json")}
    drive = _drive_file(tmp_path)
    with monkeypatch.context() as m:
        _no_simulation(m)
        assert main(["run", str(drive), "--out", str(out), "--no-progress", "--t-end", "0.002"]) == 2
    err = capsys.readouterr().err
    assert str(out) in err and "--force" in err and "Traceback" not in err
    assert {f: (out / f).read_bytes() for f in before} == before
    assert (out / "plots" / "speeds.png").exists()

    assert main(["run", str(drive), "--out", str(out), "--no-progress", "--t-end", "0.002", "--force"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["t_end_s"] == pytest.approx(0.002)
    assert not (out / "plots").exists() and not (out / "csv").exists()
    assert sorted(p.name for p in out.iterdir()) == ["results.nc", "summary.json"]  # no temporary files


@pytest.mark.parametrize("T0", ["-10.0", "0.0", "nan"])
def test_initial_tension_must_be_positive(tmp_path, capsys, T0):
    drive = _drive_file(tmp_path, T0=T0)
    assert main(["run", str(drive), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    reason = "should be a finite number" if T0 == "nan" else "must be positive"
    assert "belt.initial_tension_N" in err and reason in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------- timing and feedback
def test_summary_times_compilation_apart(run_dir):
    perf = json.loads((run_dir / "summary.json").read_text())["performance"]
    assert perf["engine"] == "compiled"
    assert isinstance(perf["kernels_compiled"], bool)
    assert perf["compile_time_s"] >= 0.0 and perf["wall_time_s"] > 0.0


def test_compilation_announced_only_when_cold(monkeypatch, capsys):
    from beltdrive import kernel_cache

    monkeypatch.setattr(kernel_cache, "_announced", False)
    monkeypatch.setattr(kernel_cache, "cold_kernels", lambda: [])
    assert kernel_cache.announce_if_cold() is False
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(kernel_cache, "cold_kernels", lambda: ["rk4_chunk"])
    assert kernel_cache.announce_if_cold() is True
    assert "compiling kernels, first run on this machine" in capsys.readouterr().err
    assert kernel_cache.announce_if_cold() is False  # once per process


def test_kernel_cache_is_read(run_dir):
    """After a compiled run the kernels are in Numba's on-disk cache, and the check finds them."""
    from beltdrive import kernel_cache
    from beltdrive.engine.integrate import rk4_steps

    assert kernel_cache._is_cached(rk4_steps)
    assert kernel_cache.cold_kernels() == []


def test_progress_bar_shows_simulated_time(capsys):
    from beltdrive.engine.integrate import ProgressBar

    import time

    bar = ProgressBar(100, True, time.perf_counter(), t_span=(0.0, 0.05))
    bar.update(50, 0.025)
    bar.close()
    err = capsys.readouterr().err
    assert "t = 0.02500/0.05000 s simulated" in err and "sim-s/s" in err


# --------------------------------------------------------------------------- results.nc elsewhere
def test_results_nc_with_netcdf4(run_dir):
    netCDF4 = pytest.importorskip("netCDF4")
    with netCDF4.Dataset(run_dir / "results.nc") as nc:
        assert nc.data_model == "NETCDF4_CLASSIC"
        assert {"time", "pulley", "cp", "span", "node", "bp"} <= set(nc.dimensions)
        for name, var in nc.variables.items():
            assert var.ncattrs(), name
            assert getattr(var, "units", None) is not None, name
            assert getattr(var, "long_name", ""), name
            assert all(var.dimensions), name
            assert var.dtype != str and var.dtype.kind not in "uO", (name, var.dtype)  # no vlen, unsigned
            assert not (var.dtype.kind == "i" and var.dtype.itemsize > 4), name
        assert nc.variables["omega_rad_s"].units == "rad s-1"
        assert nc.variables["omega_rad_s"].dimensions == ("time", "pulley")
        assert nc.variables["pulley"].dtype == np.dtype("S1")  # stored as characters
        assert nc.variables["pulley"].dimensions == ("pulley", "pulley_strlen")
        assert [str(n) for n in nc.variables["pulley"][:]] == ["driver", "driven"]
        assert json.loads(nc.getncattr("drive_json"))["name"] == "tiny"


def test_results_nc_with_h5py(run_dir):
    h5py = pytest.importorskip("h5py")
    with h5py.File(run_dir / "results.nc", "r") as f:
        seen = 0
        for name, obj in f.items():
            attrs = dict(obj.attrs)
            if str(attrs.get("NAME", b"")).find("This is a netCDF dimension but not a netCDF variable") >= 0:
                continue  # a dimension without a variable (the length of the pulley names)
            seen += 1
            assert "units" in attrs and "long_name" in attrs, name
            assert h5py.check_string_dtype(obj.dtype) is None or obj.dtype.kind == "S", name  # no vlen strings
        assert seen >= 20
        omega = f["omega_rad_s"][...]
        assert omega.shape == (21, 2)
        assert f["omega_rad_s"].attrs["units"] in (b"rad s-1", "rad s-1")
        np.testing.assert_allclose(omega[-1, 0], 20.0, rtol=1e-12)  # the prescribed driver speed


# --------------------------------------------------------------------------- plot, animate, export
def _is_png(p):
    return p.stat().st_size > 1000 and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_writes_the_figures(run_dir, tmp_path, capsys):
    out = tmp_path / "plots"
    assert main(["plot", str(run_dir), "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["belt_energy.png", "span_tensions.png", "speeds.png", "torques.png", "wrap_driven.png",
                     "wrap_driver.png"]
    assert all(_is_png(out / n) for n in names)
    assert main(["plot", str(run_dir), "--window", "1", "2"]) == 2
    assert "no samples" in capsys.readouterr().err


def test_view_commands_reject_a_folder_without_results(tmp_path, capsys):
    for cmd in (["plot"], ["animate"], ["export", "--csv"]):
        assert main(cmd[:1] + [str(tmp_path / "nothing")] + cmd[1:]) == 2
        err = capsys.readouterr().err
        assert "nothing" in err and "Traceback" not in err


def test_animate_writes_gif_mp4_and_a_frame(run_dir, tmp_path):
    from PIL import Image

    gif = tmp_path / "drive.gif"
    assert main(["animate", str(run_dir), "--out", str(gif), "--max-frames", "4", "--dpi", "40"]) == 0
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 4
    png = tmp_path / "frame.png"
    assert main(["animate", str(run_dir), "--out", str(png), "--at", "0.004"]) == 0
    assert _is_png(png)
    assert main(["animate", str(run_dir), "--out", str(tmp_path / "x.avi")]) == 2
    pytest.importorskip("imageio_ffmpeg")
    mp4 = tmp_path / "drive.mp4"
    assert main(["animate", str(run_dir), "--out", str(mp4), "--max-frames", "3", "--dpi", "40"]) == 0
    assert mp4.stat().st_size > 1000 and mp4.read_bytes()[4:8] == b"ftyp"


def test_frames_thinned_evenly():
    from beltdrive.animate import frame_indices

    t = np.arange(101) * 0.01
    idx = frame_indices(t, None, None, 11)
    np.testing.assert_array_equal(idx, np.arange(0, 101, 10))
    idx = frame_indices(t, 0.2, 0.3, 100)
    np.testing.assert_allclose(t[idx], np.arange(20, 31) * 0.01)


def test_export_csv(run_dir, tmp_path, capsys):
    xr = pytest.importorskip("xarray")
    out = tmp_path / "csv"
    assert main(["export", str(run_dir)]) == 2
    assert "--csv" in capsys.readouterr().err
    assert main(["export", str(run_dir), "--csv", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["axial_force.csv", "timeseries.csv", "wrap_driven.csv",
                                                     "wrap_driver.csv"]
    with (out / "timeseries.csv").open() as f:
        rows = list(csv.reader(f))
    head, data = rows[0], np.array(rows[1:], dtype=float)
    assert head[0] == "time [s]"
    assert "driver angular velocity [rad/s]" in head and "driven drive torque [N m]" in head
    assert "span driven -> driver tension [N]" in head and "belt kinetic energy [J]" in head
    assert all(h.endswith("]") for h in head)
    s = json.loads((run_dir / "summary.json").read_text())
    with xr.open_dataset(run_dir / "results.nc") as ds:
        assert data.shape == (ds.sizes["time"], len(head))
        np.testing.assert_allclose(data[:, 0], ds["time"].values, rtol=1e-9)
        np.testing.assert_allclose(data[:, head.index("driven angular velocity [rad/s]")],
                                   ds["omega_rad_s"].values[:, 1], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(data[:, head.index("driver hub load [N]")], ds["hub_load_N"].values[:, 0],
                                   rtol=1e-9, atol=1e-9)
        assert "driven hub load y [N]" in head
        j = [f"{sp['from']} -> {sp['to']}" for sp in s["spans"]].index("driven -> driver")
        np.testing.assert_allclose(data[:, head.index("span driven -> driver tension [N]")],
                                   ds["span_tension_N"].values[:, j], rtol=1e-9)
        ax = np.array(list(csv.reader((out / "axial_force.csv").open()))[1:], dtype=float)
        np.testing.assert_allclose(ax[:, 1:], ds["axial_force_N"].values, rtol=1e-9)
        from beltdrive.report import zones_along_wrap

        z = zones_along_wrap(ds, 0, tuple(s["window_s"]))
    with (out / "wrap_driver.csv").open() as f:
        rows = list(csv.reader(f))
    assert rows[0][:3] == ["wrap angle from [deg]", "wrap angle to [deg]", "normal force [N/m]"]
    assert len(rows) - 1 == len(z["edges_deg"]) - 1
    np.testing.assert_allclose([float(r[2]) for r in rows[1:]], z["f_N_mean_N_m"], rtol=1e-9, atol=1e-9)
    assert {r[6] for r in rows[1:]} <= {"stick", "slip", ""}
    assert {r[6] for r in rows[1:]} - {""} == {lab for lab, _, _ in z["zones"]}


def test_a_run_without_nodes_or_contact_is_reported_and_refused_clearly(tmp_path, capsys):
    """A run with output.nodes = false has no belt to animate (animate stopped with a KeyError
    traceback before 2026-12-25); a run with contact.enabled = false has no contact variables
    (report stopped with "No variable named 'contact_pulley'"): both say what they lack."""
    f = _drive_file(tmp_path)
    f.write_text(f.read_text() + "\n[output]\nnodes = false\n")
    out = tmp_path / "no_nodes"
    assert main(["run", str(f), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["animate", str(out), "--out", str(tmp_path / "f.png")]) == 2
    err = capsys.readouterr().err
    assert "recorded no belt nodes" in err and "output.nodes = true" in err and "Traceback" not in err
    assert main(["report", str(out)]) == 0  # the report needs no nodes
    capsys.readouterr()
    g = _drive_file(tmp_path, name="free.toml")
    g.write_text(g.read_text() + "\n[contact]\nenabled = false\n")
    out = tmp_path / "no_contact"
    assert main(["run", str(g), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["report", str(out)]) == 0
    assert "no contact (contact.enabled = false)" in capsys.readouterr().out
