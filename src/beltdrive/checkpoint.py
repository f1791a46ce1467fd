"""Checkpoints of a run: the whole solver state, saved atomically, and what a resume checks.

A checkpoint (``DIR/checkpoint.npz``, NumPy ``.npz``) holds everything the continuation of a run
depends on, so that ``beltdrive run DRIVE --out DIR --resume`` continues bit for bit:

* the step index ``k``, the time ``t`` [s] and the state ``y`` after step k;
* every array of the engine's :class:`~beltdrive.engine.model.Data` (warm-start memory, the
  caches of the LCP assembly and the structured solve, the counters), as ``data_<field>``;
* the number of samples in ``results.nc`` at that step (the file is flushed before the
  checkpoint is written) and the state of the failure checks (:mod:`beltdrive.diagnose`);
* the hashes that identify the run (:func:`drive_hash`, :func:`run_hash`) and the options behind
  them (``t_end_s``), the step ``h`` and the number of steps.

It is written to a temporary file, flushed to disk and renamed, so that ``checkpoint.npz`` is
always a whole checkpoint.  A large 1-D data array is written without its trailing zeros (its
length in ``meta["trimmed"]``) and padded back on reading: the LCP's caches are allocated for
every possible contact point (4 P^2 and ``LCP_CACHE_SLOTS`` P^2 numbers, 151 MB at 384
elements) and mostly unused (a Moreau-Jean run does not use them at all).  ``DIR/failure_state.npz`` (the state a failing run stopped in) has the
same layout plus ``failure_kind`` and ``failure_message``: :func:`load` reads both.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .model import Drive

__all__ = ["CHECKPOINT", "FAILURE_STATE", "FORMAT", "ResumeError", "Checkpoint", "drive_hash", "run_hash", "save",
           "load", "check_resumable"]

CHECKPOINT = "checkpoint.npz"
FAILURE_STATE = "failure_state.npz"
FORMAT = "beltdrive-checkpoint-2"
#: the formats :func:`load` reads (1: every data array whole)
READABLE_FORMATS = ("beltdrive-checkpoint-1", FORMAT)
#: 1-D data arrays of at least this many entries are written without their trailing zeros
TRIM_MIN_SIZE = 4096
#: drive-file keys that do not change the run (left out of the drive's hash)
NOT_HASHED = {"solver": ("progress",), "output": ("chunk_samples", "checkpoint_interval_s")}


class ResumeError(ValueError):
    """A run that cannot be resumed (no checkpoint, another drive file or options); the message
    says why (exit status 2)."""


def _canonical_drive(drive: Drive) -> dict:
    d = drive.model_dump(mode="json")
    for section, keys in NOT_HASHED.items():
        for key in keys:
            d.get(section, {}).pop(key, None)
    return d


def drive_hash(drive: Drive) -> str:
    """SHA-256 of the resolved drive (every default filled in, as JSON with sorted keys), without
    the keys that do not change the run (:data:`NOT_HASHED`)."""
    text = json.dumps(_canonical_drive(drive), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def run_options(t_end: float) -> dict:
    """The command-line options that change the run (``--t-end``), as stored."""
    return {"t_end_s": float(t_end)}


def run_hash(drive: Drive, t_end: float) -> str:
    """SHA-256 of the drive's hash and the run options (:func:`run_options`)."""
    text = drive_hash(drive) + json.dumps(run_options(t_end), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass
class Checkpoint:
    """The content of a checkpoint (see the module's docstring)."""

    k: int
    t: float
    y: np.ndarray
    data: dict
    n_samples: int
    h: float
    n_steps: int
    t_end_s: float
    drive_sha256: str
    run_sha256: str
    monitor: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    resumed_from_t_s: list = field(default_factory=list)
    failure_kind: str | None = None
    failure_message: str | None = None

    def restore_data(self, template):
        """The engine's Data with this checkpoint's arrays (types and shapes checked against
        ``template``, a Data of the same model)."""
        arrays = []
        for name, ref in zip(template._fields, template):
            a = np.asarray(self.data[name])
            if a.shape != ref.shape or a.dtype != ref.dtype:
                raise ResumeError(f"checkpoint: data field {name} has shape {a.shape} {a.dtype}, "
                                  f"the drive needs {ref.shape} {ref.dtype}")
            arrays.append(np.array(a, copy=True))
        return type(template)(*arrays)


def save(path: str | Path, ck: Checkpoint) -> None:
    """Write ``ck`` to ``path`` atomically (temporary file in the same folder, fsync, rename)."""
    path = Path(path)
    meta = {"format": FORMAT, "k": ck.k, "t": ck.t, "n_samples": ck.n_samples, "h": ck.h, "n_steps": ck.n_steps,
            "t_end_s": ck.t_end_s, "drive_sha256": ck.drive_sha256, "run_sha256": ck.run_sha256,
            "monitor": ck.monitor, "wall_time_s": ck.wall_time_s, "resumed_from_t_s": ck.resumed_from_t_s,
            "failure_kind": ck.failure_kind, "failure_message": ck.failure_message}
    arrays, trimmed = {}, {}
    for k, v in ck.data.items():
        a = np.asarray(v)
        if a.ndim == 1 and a.size >= TRIM_MIN_SIZE:
            nz = a[::-1] != 0
            keep = a.size - int(np.argmax(nz)) if nz.any() else 0
            if keep < a.size:
                trimmed[k] = int(a.size)
                a = a[:keep]
        arrays[f"data_{k}"] = a
    meta["trimmed"] = trimmed
    tmp = path.with_name("." + path.name + ".partial")
    try:
        with open(tmp, "wb") as f:
            np.savez(f, meta=np.array(json.dumps(meta)), y=np.asarray(ck.y, dtype=float), **arrays)
            f.flush()
            os.fsync(f.fileno())
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(path)


def load(path: str | Path) -> Checkpoint:
    """Read a checkpoint (or a failure state) written by :func:`save`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            y = z["y"].copy()
            data = {k[5:]: z[k].copy() for k in z.files if k.startswith("data_")}
    except (OSError, ValueError, KeyError) as exc:
        raise ResumeError(f"{path}: not a readable checkpoint ({exc})") from None
    if meta.get("format") not in READABLE_FORMATS:
        raise ResumeError(f"{path}: unknown checkpoint format {meta.get('format')!r} (expected {FORMAT})")
    for k, n in (meta.get("trimmed") or {}).items():  # the trailing zeros save() left out
        if k not in data or data[k].ndim != 1 or data[k].size > int(n):
            raise ResumeError(f"{path}: not a readable checkpoint (data field {k} does not fit its length {n})")
        a = np.zeros(int(n), dtype=data[k].dtype)
        a[:data[k].size] = data[k]
        data[k] = a
    return Checkpoint(k=int(meta["k"]), t=float(meta["t"]), y=y, data=data, n_samples=int(meta["n_samples"]),
                      h=float(meta["h"]), n_steps=int(meta["n_steps"]), t_end_s=float(meta["t_end_s"]),
                      drive_sha256=meta["drive_sha256"], run_sha256=meta["run_sha256"],
                      monitor=meta.get("monitor", {}), wall_time_s=float(meta.get("wall_time_s", 0.0)),
                      resumed_from_t_s=list(meta.get("resumed_from_t_s", [])),
                      failure_kind=meta.get("failure_kind"), failure_message=meta.get("failure_message"))


def check_resumable(out_dir: str | Path, drive: Drive, t_end: float) -> Checkpoint:
    """The checkpoint of ``out_dir`` if ``drive`` and ``t_end`` are those it was written for.

    Raises
    ------
    ResumeError
        No checkpoint, no results.nc, or a checkpoint of another drive file or ``--t-end``.
    """
    out = Path(out_dir)
    p = out / CHECKPOINT
    if not p.is_file():
        if (out / "summary.json").is_file():
            try:
                s = json.loads((out / "summary.json").read_text())
            except (OSError, ValueError):
                s = {}
            if s.get("complete"):
                raise ResumeError(f"--resume: {out} holds a complete run (summary.json: status {s.get('status')!r});"
                                  " there is nothing to resume")
        raise ResumeError(f"--resume: {out} holds no checkpoint ({CHECKPOINT}); nothing to resume "
                          "(run without --resume to start the run)")
    ck = load(p)
    if ck.drive_sha256 != drive_hash(drive):
        raise ResumeError(f"--resume: {p} was written for another drive file (sha256 {ck.drive_sha256[:12]}..., "
                          f"this drive file resolves to {drive_hash(drive)[:12]}...); resume with the drive "
                          "file the run was started with, or start a new run (--force, or another --out)")
    if ck.run_sha256 != run_hash(drive, t_end):
        raise ResumeError(f"--resume: {p} was written for t_end = {ck.t_end_s:.9g} s, not {t_end:.9g} s "
                          "(--t-end must be the same as when the run was started)")
    if not (out / "results.nc").is_file():
        raise ResumeError(f"--resume: {out} holds {CHECKPOINT} but no results.nc")
    from .results import ResultsFile

    try:
        n = ResultsFile(out / "results.nc", {}, exists=True).n_samples()
    except (OSError, RuntimeError, KeyError) as exc:
        raise ResumeError(f"--resume: {out / 'results.nc'} cannot be read ({exc}); start a new run") from None
    if n < ck.n_samples:
        raise ResumeError(f"--resume: {out / 'results.nc'} holds {n} samples, the checkpoint was written after "
                          f"{ck.n_samples}; start a new run")
    return ck
