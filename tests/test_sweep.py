"""beltdrive sweep: planning and validation of --set, runs on a dask.distributed LocalCluster,
resume, failing runs, sweep.nc / sweep.csv; the TOML writer of the resolved drive files."""

from __future__ import annotations

import csv
import json
import os
import tomllib
from pathlib import Path

import numpy as np
import pytest

from beltdrive.model import DriveFileError, load_drive, parse_drive
from beltdrive.sweep import apply_setting, collect, parse_set, plan_sweep, run_jobs, write_collection
from beltdrive.toml_writer import drive_toml, dumps

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "cepon2009_steady.toml"


def tiny_dict() -> dict:
    """The paper's drive with 8 elements for 3 ms (a few hundred steps)."""
    d = tomllib.loads(EXAMPLE.read_text())
    d["name"] = "tiny"
    d["belt"]["elements"] = 8
    d["solver"] = {"step_s": 1.0e-5, "t_end_s": 0.003, "output_interval_s": 1.0e-3}
    d["output"] = {"window_s": [0.001, 0.003]}
    return d


@pytest.fixture(scope="module")
def client():
    """A dask.distributed LocalCluster of 2 single-threaded worker processes."""
    from beltdrive.sweep import dask_client

    with dask_client(workers=2) as cl:
        yield cl


# --------------------------------------------------------------------------- TOML writer
def test_resolved_drive_file_reads_back_as_the_same_drive():
    drive = load_drive(EXAMPLE)
    text = drive_toml(drive, header="resolved")
    assert text.startswith("# resolved\n")
    back = parse_drive(tomllib.loads(text))
    assert back == drive
    # every default is written out
    data = tomllib.loads(text)
    assert data["contact"]["points"] == [0.25, 0.75]
    assert data["solver"]["integrator"] == "rk4"


def test_toml_writer_scalars_and_nesting():
    data = {"a": 1, "b": 1e-5, "c": "x\"y", "d": [1.5, 2.0], "t": {"k": True, "inline": {"p": {"q": -1.0}}},
            "arr": [{"name": "n1", "v": 0.1}, {"name": "n2", "v": 0.2}], "none": None}
    back = tomllib.loads(dumps(data))
    data.pop("none")
    assert back == data


# --------------------------------------------------------------------------- --set
def test_parse_set_values():
    assert parse_set("belt.elements=32,40,60") == ("belt.elements", [32, 40, 60])
    assert parse_set("contact.penalty_stiffness_N_m=1e5,5e6") == ("contact.penalty_stiffness_N_m", [1e5, 5e6])
    assert parse_set("pulleys.driven.center_m=[0.25, 0],[0.3, 0]") == ("pulleys.driven.center_m", [[0.25, 0], [0.3, 0]])
    assert parse_set("contact.lcp_solver=warm,lemke") == ("contact.lcp_solver", ["warm", "lemke"])
    for bad in ("belt.elements", "belt.elements=", "belt.elements=32,,40", "=1", "belt.elements=32,32"):
        with pytest.raises(DriveFileError):
            parse_set(bad)


def test_apply_setting_addresses_pulleys_by_name():
    d = tiny_dict()
    apply_setting(d, "pulleys.driven.friction", 0.4)
    apply_setting(d, "pulleys.driver.drive.profile.value", 50.0)
    apply_setting(d, "contact.lcp_solver", "lemke")
    assert d["pulleys"][1]["friction"] == 0.4 and d["pulleys"][0]["friction"] == 0.8
    assert d["pulleys"][0]["drive"]["profile"]["value"] == 50.0
    drive = parse_drive(d)
    assert drive.pulleys[1].friction == 0.4 and drive.contact.lcp_solver == "lemke"


def test_plan_is_the_full_factorial_with_the_swept_values():
    jobs = plan_sweep(tiny_dict(), [("belt.elements", [8, 10]), ("pulleys.driven.friction", [0.4, 0.8, 1.2])])
    assert len(jobs) == 6
    assert len({j.name for j in jobs}) == 6
    for j in jobs:
        assert j.drive.belt.elements == j.point["belt.elements"]
        assert j.drive.pulleys[1].friction == j.point["pulleys.driven.friction"]
        assert j.drive.pulleys[0].friction == 0.8


@pytest.mark.parametrize("spec, expect", [
    ("belt.elemnts=8,10", "belt.elemnts: unknown key"),
    ("pulleys.idler.friction=0.5", "no pulley named 'idler'"),
    ("pulleys.driven.friction=-1", "pulleys.driven.friction: Input should be greater than or equal to 0"),
    ("belt.elements=2", "belt.elements"),
    ("solver.step_s=fast", "solver.step_s"),
    ("pulleys.driven.center_m=[0.1, 0]", "overlap"),
    ("belt.density_kg_m3.x=1", "belt.density_kg_m3 is a value"),
])
def test_bad_keys_and_values_are_rejected_before_any_run(tmp_path, capsys, spec, expect):
    from beltdrive.cli import main

    f = tmp_path / "tiny.toml"
    f.write_text(dumps(tiny_dict()))
    out = tmp_path / "study"
    rc = main(["sweep", str(f), "--set", "belt.elements=8", "--set", spec, "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2
    assert expect in err
    assert "Traceback" not in err
    assert not out.exists()  # nothing ran


def test_every_bad_setting_is_named():
    with pytest.raises(DriveFileError) as exc:
        plan_sweep(tiny_dict(), [("belt.elemnts", [8]), ("pulleys.driven.friction", [0.5, -1.0]),
                                 ("solver.t_end_s", [-1.0])])
    msg = str(exc.value)
    assert "belt.elemnts" in msg and "friction=-1" in msg and "solver.t_end_s" in msg


# --------------------------------------------------------------------------- runs on Dask
def test_sweep_on_a_local_cluster_writes_runs_collection_and_resumes(tmp_path, client):
    from beltdrive.simulation import simulate
    from beltdrive.sweep import _compile

    # this process compiles the kernels if the on-disk cache is cold ...
    small = parse_drive(tiny_dict())
    assert simulate(small, system=_compile(small), t_end=2e-5, progress=False).success
    sets = [("belt.elements", [8, 10])]
    jobs = plan_sweep(tiny_dict(), sets, name="tiny")
    res = run_jobs(jobs, tmp_path, client=client, progress=False)
    assert all(r.ok and not r.skipped for r in res.values())
    worker_pids = set(client.run(os.getpid).values())
    assert {r.info["pid"] for r in res.values()} <= worker_pids  # ran in the cluster's processes
    assert os.getpid() not in worker_pids
    for r in res.values():  # ... and the workers load them from it: no compilation in a run
        assert r.info["numba_after_run"]["cache_misses"] == 0
        assert r.info["numba_after_run"]["cache_hits"] > 0
        assert r.info["engine"] == "compiled"
    for j in jobs:
        d = tmp_path / j.name
        assert (d / "results.nc").is_file() and (d / "summary.json").is_file()
        assert parse_drive(tomllib.loads((d / "drive.toml").read_text())) == j.drive
    ds, rows = collect(jobs, res, sets)
    write_collection(tmp_path, ds, rows)

    import xarray as xr

    sw = xr.load_dataset(tmp_path / "sweep.nc")
    assert sw["driver_torque_mean_Nm"].dims == ("belt.elements",)
    assert list(sw["belt.elements"].values) == [8, 10]
    for j in jobs:
        s = json.loads((tmp_path / j.name / "summary.json").read_text())
        sel = sw.sel({"belt.elements": j.point["belt.elements"]})
        assert float(sel["driver_torque_mean_Nm"]) == s["pulleys"]["driver"]["torque_mean_Nm"]
        assert float(sel["speed_loss_rad_s"]) == s["speed_loss_rad_s"]
        assert str(sel["status"].values) == "ok"
    with open(tmp_path / "sweep.csv") as fh:
        table = list(csv.DictReader(fh))
    assert [int(r["belt.elements"]) for r in table] == [8, 10]
    assert float(table[1]["span_driven_driver_tension_mean_N"]) == pytest.approx(
        float(sw.sel({"belt.elements": 10})["span_driven_driver_tension_mean_N"]), rel=1e-12)

    # the same study again: both runs are skipped, nothing is rewritten
    stamps = {j.name: (tmp_path / j.name / "results.nc").stat().st_mtime_ns for j in jobs}
    again = run_jobs(plan_sweep(tiny_dict(), sets, name="tiny"), tmp_path, client=client, progress=False)
    assert all(r.skipped and r.ok for r in again.values())
    assert {j.name: (tmp_path / j.name / "results.nc").stat().st_mtime_ns for j in jobs} == stamps
    # another resolved drive in the same folder is not taken as complete
    changed = tiny_dict()
    changed["solver"]["t_end_s"] = 0.002
    changed["output"]["window_s"] = [0.001, 0.002]
    third = run_jobs(plan_sweep(changed, [("belt.elements", [8])], name="tiny"), tmp_path, client=client,
                     progress=False)
    assert not third[jobs[0].name].skipped and third[jobs[0].name].ok
    assert json.loads((tmp_path / jobs[0].name / "summary.json").read_text())["t_end_s"] == pytest.approx(0.002)


def test_a_failing_run_is_reported_by_name_while_the_other_completes(tmp_path, capsys):
    from beltdrive.cli import main

    f = tmp_path / "tiny.toml"
    f.write_text(dumps(tiny_dict()))
    out = tmp_path / "study"
    # a step of 1 ms diverges (the stable step of this belt is ~2e-5 s)
    rc = main(["sweep", str(f), "--set", "solver.step_s=1e-5,1e-3", "--out", str(out), "--workers", "2",
               "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 1
    # the unstable step is stopped by the energy-growth check (or, past it, as a non-finite state)
    assert "run solver.step_s-0.001 failed: " in err and "try a smaller solver.step_s" in err
    good = json.loads((out / "solver.step_s-1e-05" / "summary.json").read_text())
    bad = json.loads((out / "solver.step_s-0.001" / "summary.json").read_text())
    assert good["status"] == "ok" and bad["status"] == "failed"

    import xarray as xr

    sw = xr.load_dataset(out / "sweep.nc")
    assert list(sw["status"].values) == ["ok", "failed"]
    assert np.isfinite(float(sw["driver_torque_mean_Nm"].sel({"solver.step_s": 1e-5})))


def test_scheduler_option_sends_the_runs_to_an_existing_cluster(tmp_path, client, capsys):
    from beltdrive.cli import main

    f = tmp_path / "tiny.toml"
    f.write_text(dumps(tiny_dict()))
    out = tmp_path / "study"
    address = client.scheduler.address
    rc = main(["sweep", str(f), "--set", "belt.elements=8", "--out", str(out), "--scheduler", address,
               "--no-progress"])
    assert rc == 0, capsys.readouterr().err
    info = json.loads((out / "belt.elements-8" / "run.json").read_text())
    assert info["pid"] in set(client.run(os.getpid).values())


def test_a_swept_end_time_takes_the_window_along():
    d = tiny_dict()
    d["solver"]["t_end_s"] = 1.5
    d["output"]["window_s"] = [1.0, 1.5]
    jobs = plan_sweep(d, [("solver.t_end_s", [0.5, 2.0])])
    assert jobs[0].drive.output.window_s == (0.0, 0.5)  # same length, ending at the new end time
    assert jobs[1].drive.output.window_s == (1.0, 1.5)  # still inside the run: unchanged
    both = plan_sweep(d, [("solver.t_end_s", [0.5]), ("output.window_s", [[0.2, 0.5]])])
    assert both[0].drive.output.window_s == (0.2, 0.5)


def test_an_interrupted_run_of_a_study_continues_from_its_checkpoint(tmp_path, monkeypatch):
    """run_job on a folder that holds the checkpoint of an interrupted run of the same resolved
    drive resumes it (``resumed`` in run.json) and ends with the results of an uninterrupted run;
    a folder of another drive starts afresh."""
    import signal

    import netCDF4

    from beltdrive import simulation
    from beltdrive.sweep import run_job

    d = tiny_dict()
    d["solver"]["t_end_s"] = 0.006
    d["output"] = {"window_s": [0.002, 0.006], "chunk_samples": 2, "checkpoint_interval_s": 0.0}
    text = drive_toml(parse_drive(d))
    ref = run_job(text, str(tmp_path / "ref"))
    assert ref["status"] == "ok" and ref["resumed"] is False

    orig = simulation._Run.monitor

    def monitor(self, k, t, y):
        if t >= 0.004 - 1e-12:
            self.stop.signum = signal.SIGINT
        return orig(self, k, t, y)

    monkeypatch.setattr(simulation._Run, "monitor", monitor)
    first = run_job(text, str(tmp_path / "run"))
    monkeypatch.undo()
    assert first["status"] == "failed" and (tmp_path / "run" / "checkpoint.npz").exists()
    again = run_job(text, str(tmp_path / "run"))
    assert again["status"] == "ok" and again["resumed"] is True

    def read(p):
        with netCDF4.Dataset(p) as nc:
            return {k: np.array(v[:]) for k, v in nc.variables.items()}

    a, b = read(tmp_path / "ref" / "results.nc"), read(tmp_path / "run" / "results.nc")
    assert a.keys() == b.keys() and len(a["time"]) == 7
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    # another drive in the same folder: a fresh run, not a resume
    d["belt"]["initial_tension_N"] = 500.0
    other = run_job(drive_toml(parse_drive(d)), str(tmp_path / "run"))
    assert other["status"] == "ok" and other["resumed"] is False


def test_a_tensioner_without_equilibrium_is_rejected_before_any_run(tmp_path, capsys):
    """A swept preload that drives the arm against its stop (no balance with the mounted belt
    anywhere in its range) is named, as ``beltdrive run`` names it, before any run starts (no
    worker tracebacks)."""
    from beltdrive.cli import main

    example = Path(__file__).resolve().parents[1] / "examples" / "tensioner_three_pulley.toml"
    out = tmp_path / "study"
    rc = main(["sweep", str(example), "--set", "pulleys.tensioner.tensioner.preload_Nm=-12,-40",
               "--set", "solver.t_end_s=0.001", "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "preload_Nm=-40" in err and "no equilibrium in its range" in err and "preload_Nm=-12" not in err
    assert "Traceback" not in err and not out.exists()
