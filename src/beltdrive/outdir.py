"""The output folder of a run: checked before the run starts, never overwritten by accident.

``beltdrive run`` calls :func:`prepare_out_dir` after the drive file has been validated and
before anything is compiled or integrated:

* a folder that cannot be created, is not a folder, or cannot be written is an
  :class:`OutputDirError` whose message names the folder and the reason (exit status 2);
* a folder that already holds a run's files (:data:`RUN_FILES`: ``results.nc``,
  ``summary.json``, ``checkpoint.npz``, ``failure_state.npz``) is refused unless ``force`` or
  ``resume`` is given.

With ``force`` the old files stay untouched until the new run's integration starts (after the
drive file, the folder and the kernels are ready): then every run file and what was derived from
the old results (:data:`DERIVED`: the figures of ``beltdrive plot``, the CSV files of
``beltdrive export``, the default animation) are removed at once, and the new run writes its own
files, so that a folder never mixes two runs.  Only ``resume`` continues (appends to) the files
of the run in the folder.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from pathlib import Path

__all__ = ["OutputDirError", "RESULT_FILES", "RUN_FILES", "DERIVED", "prepare_out_dir", "holds_results", "remove_derived"]

#: the files a run's results are in
RESULT_FILES = ("results.nc", "summary.json")
#: every file a run writes (a new run in the folder replaces them all; ``--resume`` continues them)
RUN_FILES = RESULT_FILES + ("checkpoint.npz", "failure_state.npz")
#: what other commands derive from a run's results, inside its folder (removed with the old results)
DERIVED = ("plots", "csv", "drive.gif", "drive.mp4")


class OutputDirError(ValueError):
    """An output folder that cannot be used; the message names the folder and the reason."""


def holds_results(path: str | Path) -> bool:
    """Whether ``path`` is a folder that holds a run's results."""
    p = Path(path)
    return p.is_dir() and any((p / f).exists() for f in RUN_FILES)


def _reason(exc: OSError) -> str:
    return exc.strerror or errno.errorcode.get(exc.errno or 0, str(exc))


def prepare_out_dir(path: str | Path, force: bool = False, resume: bool = False) -> Path:
    """Create ``path`` if needed and check that a run can write its results there.

    ``resume``: the folder must exist and is expected to hold the run's files (the checkpoint is
    checked by :func:`beltdrive.checkpoint.check_resumable`).

    Raises
    ------
    OutputDirError
        The folder exists as a file, cannot be created or written, or already holds results
        and ``force`` is false.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputDirError(f"--out {p}: exists and is not a folder")
    if resume and not p.is_dir():
        raise OutputDirError(f"--out {p}: no such folder; --resume continues the run in an existing folder")
    if holds_results(p) and not force and not resume:
        found = ", ".join(f for f in RUN_FILES if (p / f).exists())
        raise OutputDirError(f"--out {p}: already holds results ({found}); use --force to replace them "
                             "or choose another folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        where = f" ({exc.filename})" if exc.filename and str(exc.filename) != str(p) else ""
        raise OutputDirError(f"--out {p}: cannot create the folder: {_reason(exc)}{where}") from None
    try:  # a folder that exists may still not be writable (permissions, read-only file system)
        fd, probe = tempfile.mkstemp(prefix=".beltdrive-write-test-", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputDirError(f"--out {p}: cannot write into the folder: {_reason(exc)}") from None
    return p


def remove_derived(path: str | Path) -> list[str]:
    """Remove the files derived from earlier results in ``path`` (:data:`DERIVED`); returns their names."""
    p = Path(path)
    gone = []
    for name in DERIVED:
        q = p / name
        if q.is_dir() and not q.is_symlink():
            shutil.rmtree(q)
            gone.append(name)
        elif q.exists() or q.is_symlink():
            q.unlink()
            gone.append(name)
    return gone
