"""Parameter studies: many independent runs of one drive, in parallel on Dask.

``beltdrive sweep DRIVE.toml --set KEY=V1,V2 [--set ...] --out DIR`` runs the
full factorial of the ``--set`` values.  KEY is a dotted path into the drive
file; pulleys are addressed by name (``pulleys.driven.friction``).  Every
combination is validated like a drive file before any run starts.

Each run writes ``DIR/<run>/``: ``drive.toml`` (the resolved drive file: every
default written out, so that the file alone reproduces the run),
``results.nc``, ``summary.json`` (those of ``beltdrive run``) and ``run.json``
(where and how long it ran, and what the worker's Numba kernels did).  A run
whose ``summary.json`` says ``ok`` and whose ``drive.toml`` holds the same
resolved drive is complete and is skipped when the study is started again.

The runs go to a ``dask.distributed`` cluster: by default a local cluster of
processes, one single-threaded worker per core; ``--scheduler ADDRESS`` sends
them to an existing cluster (its workers must import ``beltdrive`` and see
``DIR``: a shared file system).  :func:`run_jobs` is the machinery that
``beltdrive reproduce`` uses as well.

``DIR/sweep.nc`` holds every run's summary as an xarray dataset with the swept
keys as dimensions (missing or failed values NaN, ``status`` per run), and
``DIR/sweep.csv`` the same as a table, one row per run.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import logging
import os
import re
import socket
import sys
import time
import tomllib
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Sequence

from .model import Drive, DriveFileError, parse_drive
from .toml_writer import drive_dict, drive_toml

__all__ = [
    "Job",
    "RunResult",
    "parse_set",
    "apply_setting",
    "plan_sweep",
    "run_name",
    "run_job",
    "is_complete",
    "run_jobs",
    "flatten_summary",
    "collect",
    "write_collection",
    "add_parser",
    "run_cli",
]

THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


@dataclass(frozen=True)
class Job:
    """One run of a study: its folder name under the study's root and its drive."""

    name: str
    drive: Drive
    point: dict = field(default_factory=dict)  # swept key -> value


@dataclass
class RunResult:
    """What a run left: ``status`` "ok", "failed" (the simulation stopped; results so far are
    written) or "error" (it could not run at all); ``skipped``: it had completed before."""

    name: str
    status: str
    message: str
    skipped: bool = False
    summary: dict | None = None
    info: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


# --------------------------------------------------------------------------- --set parsing
def _split_values(text: str) -> list[str]:
    """Split at commas outside brackets, braces and quotes."""
    parts, depth, quote, cur = [], 0, None, []
    for ch in text:
        if quote:
            cur.append(ch)
            if ch == quote:
                quote = None
            continue
        if ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append("".join(cur).strip())
            cur = []
            continue
        cur.append(ch)
    parts.append("".join(cur).strip())
    return parts


def _parse_value(text: str) -> Any:
    """A TOML value (``0.4``, ``1e5``, ``true``, ``[0, 0]``, ``"lemke"``); a bare word is a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_set(spec: str) -> tuple[str, list]:
    """``"KEY=V1,V2,..."`` -> (KEY, [V1, V2, ...]).  Raises DriveFileError on a malformed spec."""
    if "=" not in spec:
        raise DriveFileError(f"--set {spec}: expected KEY=V1,V2,...")
    key, _, vals = spec.partition("=")
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise DriveFileError(f"--set {spec}: empty key")
    texts = _split_values(vals)
    if any(t == "" for t in texts):
        raise DriveFileError(f"--set {key}: empty value in {vals!r}")
    values = [_parse_value(t) for t in texts]
    if len({json.dumps(v, sort_keys=True) for v in values}) != len(values):
        raise DriveFileError(f"--set {key}: a value is given twice")
    return key, values


def apply_setting(data: dict, key: str, value: Any) -> None:
    """Set the dotted ``key`` in the drive-file dict ``data`` (in place).

    ``pulleys.NAME.rest`` addresses the pulley named NAME.  Missing tables are
    created; whether the key exists is decided by the drive model when the
    result is validated.
    """
    parts = key.split(".")
    node: Any = data
    rest = parts
    if parts[0] == "pulleys":
        if len(parts) < 3:
            raise DriveFileError(f"--set {key}: give a pulley name and a key, e.g. pulleys.NAME.friction")
        pulleys = data.get("pulleys", [])
        match = [p for p in pulleys if isinstance(p, dict) and p.get("name") == parts[1]]
        if not match:
            names = ", ".join(repr(p.get("name")) for p in pulleys if isinstance(p, dict))
            raise DriveFileError(f"--set {key}: no pulley named {parts[1]!r} (the drive has {names or 'none'})")
        node = match[0]
        rest = parts[2:]
    for i, part in enumerate(rest[:-1]):
        nxt = node.get(part)
        if nxt is None:
            nxt = node[part] = {}
        elif not isinstance(nxt, dict):
            where = ".".join(parts[: len(parts) - len(rest) + i + 1])
            raise DriveFileError(f"--set {key}: {where} is a value, not a table")
        node = nxt
    node[rest[-1]] = value


def _format_value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return "-".join(_format_value(x) for x in v)
    return str(v)


def run_name(point: dict) -> str:
    """Folder name of a run from its swept values: ``belt.elements-32_pulleys.driven.friction-0.4``."""
    if not point:
        return "run"
    name = "_".join(f"{k}-{_format_value(v)}" for k, v in point.items())
    return "".join(c if c.isalnum() or c in "._-+" else "-" for c in name)


def plan_sweep(base: dict, sets: Sequence[tuple[str, list]], name: str = "drive") -> list[Job]:
    """Every combination of ``sets`` applied to the drive-file dict ``base``, validated.

    Raises
    ------
    DriveFileError
        Listing every key or value that is not valid (``--set KEY=VALUE: field: reason``),
        before anything runs.
    """
    keys = [k for k, _ in sets]
    dup = {k for k in keys if keys.count(k) > 1}
    if dup:
        raise DriveFileError(f"--set {sorted(dup)[0]}: given more than once")
    errors: list[str] = []
    seen: set[str] = set()

    def note(point: dict, exc: DriveFileError) -> None:
        where = ", ".join(f"{k}={_format_value(v)}" for k, v in point.items())
        pnames = [p.get("name") for p in base.get("pulleys", []) if isinstance(p, dict)]
        for line in str(exc).splitlines():
            line = re.sub(r"^pulleys\.(\d+)\.", lambda m: f"pulleys.{pnames[int(m.group(1))]}."
                          if int(m.group(1)) < len(pnames) else m.group(0), line)
            msg = line if line.startswith("--set") else f"--set {where}: {line}"
            if msg not in seen:
                seen.add(msg)
                errors.append(msg)

    def build(point: dict) -> Drive:
        data = json.loads(json.dumps(base))
        for k, v in point.items():
            apply_setting(data, k, v)
        _follow_end_time(data, point)
        drive = parse_drive(data, name=name)
        _check_geometry(drive)
        return drive

    # every key and value on its own first, so that every bad one is named
    for key, vals in sets:
        for v in vals:
            try:
                build({key: v})
            except DriveFileError as exc:
                note({key: v}, exc)
                if "no pulley named" in str(exc) or "give a pulley name" in str(exc):
                    break
    if errors:
        raise DriveFileError("\n".join(errors))
    jobs: list[Job] = []
    for combo in itertools.product(*[vals for _, vals in sets]):
        point = dict(zip(keys, combo))
        try:
            drive = build(point)
        except DriveFileError as exc:
            note(point, exc)
            continue
        jobs.append(Job(name=run_name(point), drive=drive, point=point))
    if errors:
        raise DriveFileError("\n".join(errors))
    return jobs


def _follow_end_time(data: dict, point: dict) -> None:
    """A swept ``solver.t_end_s`` without ``output.window_s``: a window of the file that ends after
    the new end time keeps its length and ends at it (as ``beltdrive run --t-end`` does)."""
    t_end = point.get("solver.t_end_s")
    if not isinstance(t_end, (int, float)) or "output.window_s" in point:
        return
    win = (data.get("output") or {}).get("window_s")
    if isinstance(win, list) and len(win) == 2 and all(isinstance(x, (int, float)) for x in win) and win[1] > t_end > 0:
        data["output"]["window_s"] = [max(0.0, t_end - (win[1] - win[0])), float(t_end)]


def _check_geometry(drive: Drive) -> None:
    """The checks ``beltdrive run`` makes when it builds the drive, before any run starts: the
    belt path exists (:func:`beltdrive.engine.build.belt_path_of`) and a tensioner arm balances
    the mounted belt somewhere in its range (:func:`beltdrive.layout_steady.rest_state`)."""
    if not drive.pulleys:
        return
    from .analytic import AnalyticError
    from .engine.build import belt_path_of
    from .geometry import GeometryError
    from .layout_steady import rest_state

    try:
        if any(p.tensioner is not None for p in drive.pulleys):
            rest_state(drive)  # its message names the field
        else:
            belt_path_of(drive)
    except GeometryError as exc:
        field_ = "belt.route" if drive.belt.route is not None else "pulleys"
        raise DriveFileError(f"{field_}: {exc}") from None
    except AnalyticError as exc:
        raise DriveFileError(str(exc)) from None


# --------------------------------------------------------------------------- one run (worker side)
def _compile(drive: Drive):
    """The compiled drive, as ``beltdrive run`` builds it."""
    from .cli import _compile as compile_for_run

    return compile_for_run(drive, "compiled")


def numba_cache_stats() -> dict:
    """Numba cache hits and misses of this process's compiled kernels: a miss is a kernel this
    process compiled, a hit one it loaded from the cache on disk."""
    from .kernel_cache import _dispatchers

    hits = misses = 0
    for obj in _dispatchers():
        stats = getattr(obj, "stats", None)
        if stats is not None and hasattr(stats, "cache_hits"):
            hits += sum(stats.cache_hits.values())
            misses += sum(stats.cache_misses.values())
    return {"cache_hits": int(hits), "cache_misses": int(misses)}


def run_job(drive_text: str, out_dir: str) -> dict:
    """Run one resolved drive file (TOML text) into ``out_dir``; the task a Dask worker executes.

    Writes ``drive.toml`` first and ``summary.json`` last (a stale summary is removed before the
    run), so that an interrupted run never looks complete.  Returns ``run.json``'s content.
    """
    t_start = time.perf_counter()
    c_start = time.process_time()
    for var in THREAD_VARS:
        os.environ.setdefault(var, "1")
    from .simulation import simulate

    from .checkpoint import ResumeError, check_resumable

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    drive = parse_drive(tomllib.loads(drive_text))
    # An interrupted run of the same resolved drive continues from its checkpoint (issue 11:
    # an interrupted study resumes); anything else starts afresh.
    resume = False
    if (out / "checkpoint.npz").exists() and (out / "drive.toml").exists() \
            and (out / "drive.toml").read_text() == drive_text:
        try:
            check_resumable(out, drive, drive.solver.t_end_s)
            resume = True
        except ResumeError:
            resume = False
    (out / "summary.json").unlink(missing_ok=True)
    (out / "run.json").unlink(missing_ok=True)
    (out / "drive.toml").write_text(drive_text)
    before = numba_cache_stats()
    system = _compile(drive)
    t_compiled = time.perf_counter()
    outcome = simulate(drive, out_dir=out, progress=False, system=system, resume=resume)
    after = numba_cache_stats()
    info = {
        "status": "ok" if outcome.success else "failed",
        "resumed": resume,
        "message": outcome.integration.message,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "engine": outcome.summary["performance"].get("engine"),
        "compile_s": t_compiled - t_start,
        "wall_s": time.perf_counter() - t_start,
        "cpu_s": time.process_time() - c_start,
        "numba_before_run": before,
        "numba_after_run": after,
    }
    (out / "run.json").write_text(json.dumps(info, indent=2) + "\n")
    return info


def _same_drive(path: Path, drive: Drive) -> bool:
    try:
        other = parse_drive(tomllib.loads(path.read_text()))
    except (OSError, tomllib.TOMLDecodeError, DriveFileError):
        return False
    return drive_dict(other) == drive_dict(drive)


def is_complete(run_dir: Path, drive: Drive) -> bool:
    """The run in ``run_dir`` finished (``summary.json`` status ok, ``results.nc`` present) with
    the same resolved drive."""
    s = run_dir / "summary.json"
    if not s.is_file() or not (run_dir / "results.nc").is_file():
        return False
    try:
        status = json.loads(s.read_text()).get("status")
    except (OSError, json.JSONDecodeError):
        return False
    return status == "ok" and _same_drive(run_dir / "drive.toml", drive)


# --------------------------------------------------------------------------- many runs (client side)
@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A ``dask.distributed`` client: of the cluster at ``scheduler``, or of a local cluster of
    ``workers`` processes (default: one per core) with one thread each."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    for var in THREAD_VARS:  # inherited by the worker processes
        os.environ.setdefault(var, "1")
    n = workers if workers else (os.cpu_count() or 1)
    with warnings.catch_warnings():  # "Port 8787 is already in use": another cluster's; a free port is taken
        warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def expected_cost(drive: Drive) -> float:
    """A relative cost of a run for the order of submission: steps x elements^1.5 (the measured
    growth of the cost of one right-hand side with the element count)."""
    return drive.solver.t_end_s / drive.solver.step_s * drive.belt.elements ** 1.5


def _load_summary(run_dir: Path) -> dict | None:
    try:
        return json.loads((run_dir / "summary.json").read_text())
    except (OSError, json.JSONDecodeError):
        return None


def _load_info(run_dir: Path) -> dict:
    try:
        return json.loads((run_dir / "run.json").read_text())
    except (OSError, json.JSONDecodeError):
        return {}


def run_jobs(jobs: Sequence[Job], root: str | Path, scheduler: str | None = None, workers: int | None = None,
             progress: bool = True, header: str = "", log=None, client=None) -> dict[str, RunResult]:
    """Run ``jobs`` into ``root/<job.name>/`` on Dask, skipping those already complete.

    A run that fails is reported (``log``, default stderr) by name with its message while the
    others go on.  ``client``: an existing Dask client to use (else one is made from
    ``scheduler``/``workers``, see :func:`dask_client`).  Returns a :class:`RunResult` per job.
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    say = log if log is not None else (lambda msg: print(msg, file=sys.stderr, flush=True))
    names = [j.name for j in jobs]
    if len(set(names)) != len(names):
        raise ValueError("job names must be unique")
    results: dict[str, RunResult] = {}
    todo: list[tuple[Job, str]] = []
    for job in jobs:
        d = root / job.name
        if is_complete(d, job.drive):
            s = _load_summary(d)
            results[job.name] = RunResult(job.name, "ok", s.get("message", "") if s else "", skipped=True,
                                          summary=s, info=_load_info(d))
        else:
            todo.append((job, drive_toml(job.drive, header=header)))
    if todo:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), unit="run", disable=not progress,
                   desc="runs", file=sys.stderr, dynamic_ncols=True)
        n_failed = 0

        def run_all(cl) -> None:
            nonlocal n_failed
            from dask.distributed import as_completed

            futures = {}
            # the longest runs first, so that they do not start last on an otherwise idle cluster
            for job, text in sorted(todo, key=lambda jt: -expected_cost(jt[0].drive)):
                fut = cl.submit(run_job, text, str((root / job.name).resolve()), pure=False,
                                key=f"beltdrive-run-{job.name}-{time.time_ns()}")
                futures[fut] = job
            for fut in as_completed(list(futures)):
                job = futures[fut]
                d = root / job.name
                try:
                    info = fut.result()
                    res = RunResult(job.name, info["status"], info["message"], summary=_load_summary(d),
                                    info=info)
                except Exception as exc:  # noqa: BLE001 - reported by name, the others go on
                    msg = f"{type(exc).__name__}: {exc}"
                    res = RunResult(job.name, "error", msg, summary=_load_summary(d))
                    (d / "error.txt").parent.mkdir(parents=True, exist_ok=True)
                    (d / "error.txt").write_text(msg + "\n")
                results[job.name] = res
                if not res.ok:
                    n_failed += 1
                    bar.write(f"run {job.name} {res.status}: {res.message}", file=sys.stderr)
                bar.set_postfix(failed=n_failed, refresh=False)
                bar.update(1)

        try:
            if client is not None:
                run_all(client)
            else:
                with dask_client(scheduler, workers if workers else min(len(todo), os.cpu_count() or 1)) as cl:
                    run_all(cl)
        finally:
            bar.close()
    skipped = sum(r.skipped for r in results.values())
    if skipped:
        say(f"{skipped} of {len(jobs)} runs had completed with the same drive file and were skipped")
    return {j.name: results[j.name] for j in jobs}


# --------------------------------------------------------------------------- collection
def flatten_summary(s: dict | None) -> dict[str, Any]:
    """One level of scalars from a ``summary.json``: ``<pulley>_omega_mean_rad_s``,
    ``span_<from>_<to>_tension_mean_N`` (and the span's other keys), ``contact_<counter>``,
    ``performance_<key>``, ..."""
    out: dict[str, Any] = {}
    if not s:
        return out

    def put(prefix: str, v: Any) -> None:
        if isinstance(v, dict):
            for k, x in v.items():
                put(f"{prefix}_{k}" if prefix else k, x)
        elif isinstance(v, bool):
            out[prefix] = int(v)
        elif isinstance(v, (int, float, str)) or v is None:
            out[prefix] = v

    for key, val in s.items():
        if key == "pulleys" and isinstance(val, dict):
            for name, p in val.items():
                put(name, p)
        elif key == "spans" and isinstance(val, list):
            for sp in val:  # tension_mean_N, and the span's vibration (tension_std_N, tension_line_Hz, ...)
                for k, x in sp.items():
                    if k not in ("from", "to"):
                        put(f"span_{sp.get('from')}_{sp.get('to')}_{k}", x)
        elif key == "window_s" and isinstance(val, list) and len(val) == 2:
            out["window_start_s"], out["window_end_s"] = val
        else:
            put(key, val)
    return out


def collect(jobs: Sequence[Job], results: dict[str, RunResult], sets: Sequence[tuple[str, list]]):
    """The study as an xarray Dataset (swept keys as dimensions) and as table rows."""
    import numpy as np
    import xarray as xr

    keys = [k for k, _ in sets]
    shape = tuple(len(v) for _, v in sets)
    rows = []
    flat: dict[str, dict[str, Any]] = {}
    for job in jobs:
        r = results.get(job.name)
        f = flatten_summary(r.summary if r else None)
        f.pop("status", None)
        f.pop("message", None)
        flat[job.name] = f
        row = {"run": job.name}
        row.update({k: job.point[k] for k in keys})
        row["status"] = r.status if r else "missing"
        row["message"] = r.message if r else ""
        row.update(f)
        rows.append(row)
    variables: list[str] = []
    for f in flat.values():
        for k in f:
            if k not in variables:
                variables.append(k)
    index = {}
    for job in jobs:
        index[job.name] = tuple(vals.index(job.point[k]) for k, vals in sets)

    def coord(vals: list):
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            return np.asarray(vals)
        return np.asarray([_format_value(v) for v in vals], dtype=str)

    data_vars = {}
    for name in variables:
        vals = [flat[j.name].get(name) for j in jobs]
        numeric = all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in vals)
        arr = np.full(shape, np.nan) if numeric else np.full(shape, "", dtype=object)
        for j, v in zip(jobs, vals):
            if v is not None:
                arr[index[j.name]] = v if numeric else str(v)
        data_vars[name] = (keys, arr if numeric else arr.astype(str))
    for name in ("run", "status", "message"):
        arr = np.full(shape, "", dtype=object)
        for row, j in zip(rows, jobs):
            arr[index[j.name]] = row[name]
        data_vars[name] = (keys, arr.astype(str))
    ds = xr.Dataset(data_vars, coords={k: (k, coord(v)) for k, v in sets})
    ds.attrs["title"] = "beltdrive sweep: the runs' summaries, swept keys as dimensions"
    ds.attrs["source"] = "beltdrive"
    return ds, rows


def write_collection(root: str | Path, ds, rows: list[dict], stem: str = "sweep") -> None:
    """Write ``root/<stem>.nc`` and ``root/<stem>.csv``."""
    root = Path(root)
    ds.to_netcdf(root / f"{stem}.nc")
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    with open(root / f"{stem}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in cols})


# --------------------------------------------------------------------------- CLI
def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``beltdrive sweep``."""
    p = subparsers.add_parser(
        "sweep",
        help="run a parameter study (full factorial of --set values) in parallel on Dask",
        description="Run DRIVE for every combination of the --set values, in parallel on a dask.distributed "
        "cluster (default: a local cluster, one single-threaded worker process per core). Each run writes "
        "DIR/<run>/ (drive.toml: the resolved drive file, results.nc, summary.json, run.json); DIR/sweep.nc "
        "holds every run's summary with the swept keys as dimensions, DIR/sweep.csv the same as a table. "
        "Runs that completed before with the same resolved drive file are skipped, so an interrupted study "
        "resumes. Exit status 0 all runs ok, 1 a run failed, 2 invalid input.",
    )
    p.add_argument("drive", metavar="DRIVE", help="drive file (TOML)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="dotted key of the drive file and its values, e.g. belt.elements=32,40,60, "
                   "pulleys.driven.friction=0.4,0.8 (pulleys by name), contact.penalty_stiffness_N_m=1e5,5e6, "
                   "solver.t_end_s=0.5; repeat for a full factorial")
    p.add_argument("--out", metavar="DIR", required=True, help="study folder")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="address of an existing Dask scheduler (tcp://HOST:PORT); its workers must import "
                   "beltdrive and see DIR")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: one per core, at most one per run)")
    p.add_argument("--no-progress", action="store_true", help="do not show the progress bar")
    p.set_defaults(func=run_cli)
    return p


def run_cli(args: argparse.Namespace) -> int:
    """``beltdrive sweep``: 0 every run ok, 1 a run failed, 2 invalid input."""
    path = Path(args.drive)
    try:
        if args.workers is not None and args.workers < 1:
            raise DriveFileError("--workers: must be at least 1")
        try:
            base = tomllib.loads(path.read_text())
        except OSError as exc:
            raise DriveFileError(f"{path}: cannot read file ({exc.strerror})") from None
        except tomllib.TOMLDecodeError as exc:
            raise DriveFileError(f"{path}: not valid TOML ({exc})") from None
        sets = [parse_set(s) for s in args.sets]
        jobs = plan_sweep(base, sets, name=path.stem)
    except DriveFileError as exc:
        print(f"error: {path}:\n  " + str(exc).replace("\n", "\n  "), file=sys.stderr)
        return 2
    out = Path(args.out)
    print(f"sweep: {len(jobs)} run{'s' if len(jobs) != 1 else ''} of {path} into {out}/", file=sys.stderr)
    t0 = time.perf_counter()
    try:
        results = run_jobs(jobs, out, scheduler=args.scheduler, workers=args.workers,
                           progress=not args.no_progress, header=f"resolved drive file of beltdrive sweep {path.name}")
    except KeyboardInterrupt:
        print(f"sweep: interrupted; the completed runs are kept in {out}/, the same command resumes", file=sys.stderr)
        return 130
    ds, rows = collect(jobs, results, sets)
    write_collection(out, ds, rows)
    bad = [r for r in results.values() if not r.ok]
    print(f"sweep: {len(jobs) - len(bad)} of {len(jobs)} runs ok in {time.perf_counter() - t0:.1f} s; "
          f"{out}/sweep.nc, {out}/sweep.csv", file=sys.stderr)
    for r in bad:
        print(f"error: run {r.name} {r.status}: {r.message}", file=sys.stderr)
    return 1 if bad else 0
