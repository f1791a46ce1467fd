"""Numba's on-disk cache, kept consistent with the engine's sources.

Numba (0.68) validates a cached kernel against the source file of that kernel only: a kernel
compiled into another one (``rhs`` calls ``contact_kinematics``, ``solve_lcp``, ...) is not
tracked, so after an edit or an upgrade that changes ``engine/contact.py`` but not
``engine/rhs.py`` the cache would silently serve the old ``rhs``.  This module closes that gap:
the engine's sources are hashed as a whole (every ``*.py`` under :mod:`beltdrive.engine`), the
hash is kept in a stamp file beside the cached kernels, and when it differs every cached
kernel of the engine is deleted, so that the next call compiles from the present sources
(announced by :mod:`beltdrive.kernel_cache`).
"""

from __future__ import annotations

import hashlib
import importlib
import os
import pkgutil
from pathlib import Path

__all__ = ["STAMP_NAME", "source_digest", "cache_dirs", "invalidate_stale", "guard"]

#: name of the stamp file written beside the cached kernels
STAMP_NAME = "beltdrive-engine-sources.sha256"

_ENGINE_DIR = Path(__file__).resolve().parent


def source_digest(root: Path = _ENGINE_DIR) -> str:
    """sha256 over the relative path and content of every ``*.py`` file under ``root``."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def cache_dirs() -> list[Path]:
    """The folders Numba caches the engine's kernels in (``__pycache__`` next to the sources, or
    ``NUMBA_CACHE_DIR``, or the user-wide cache where the package folder is not writable), read
    from the compiled functions themselves.  Imports every engine module (cheap: nothing is
    compiled at import)."""
    import beltdrive.engine as engine

    dirs: set[Path] = set()
    for info in pkgutil.walk_packages(engine.__path__, prefix="beltdrive.engine."):
        module = importlib.import_module(info.name)
        for obj in vars(module).values():
            cache = getattr(obj, "_cache", None)
            path = getattr(cache, "_cache_path", None)
            if isinstance(path, str) and getattr(obj, "__module__", None) == info.name:
                dirs.add(Path(path))
    return sorted(dirs)


def invalidate_stale(digest: str, dirs: list[Path]) -> list[Path]:
    """Delete the cached kernels (``*.nbi``, ``*.nbc``) of every folder in ``dirs`` whose stamp is
    not ``digest``, then write the stamp.  Returns the files deleted.  A folder that cannot be
    written is left alone (Numba then compiles in memory)."""
    removed: list[Path] = []
    for d in dirs:
        stamp = d / STAMP_NAME
        try:
            if stamp.read_text().strip() == digest:
                continue
        except OSError:
            pass
        try:
            d.mkdir(parents=True, exist_ok=True)
            for f in list(d.glob("*.nbi")) + list(d.glob("*.nbc")):
                try:
                    f.unlink()
                    removed.append(f)
                except FileNotFoundError:  # another process removed it first
                    pass
            tmp = d / f"{STAMP_NAME}.{os.getpid()}.tmp"
            tmp.write_text(digest + "\n")
            os.replace(tmp, stamp)
        except OSError:
            continue
    return removed


_done = False


def guard() -> list[Path]:
    """Run :func:`invalidate_stale` once per process for the installed engine (nothing when the
    JIT is disabled).  Called when :mod:`beltdrive.engine` is imported."""
    global _done
    if _done or os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return []
    _done = True
    try:
        return invalidate_stale(source_digest(), cache_dirs())
    except Exception:  # noqa: BLE001 - never stop a run over the cache; Numba still checks its own
        return []
