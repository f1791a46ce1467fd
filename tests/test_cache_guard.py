"""The engine's Numba cache is cleared when any engine source changes (Numba alone validates a
kernel against its own file only, so a change in a callee would be served stale)."""

from __future__ import annotations

from pathlib import Path

from beltdrive.engine import cache_guard, contact, rhs
from beltdrive.engine.lcp import solve


def _fake_cache(d: Path) -> list[Path]:
    d.mkdir(parents=True, exist_ok=True)
    files = [d / "rhs.rhs-10.py311.nbi", d / "rhs.rhs-10.py311.1.nbc", d / "contact.x-5.py311.nbi"]
    for f in files:
        f.write_bytes(b"compiled")
    (d / "rhs.cpython-311.pyc").write_bytes(b"bytecode")
    return files


def test_a_changed_digest_clears_the_cached_kernels_and_only_them(tmp_path):
    d1, d2 = tmp_path / "engine" / "__pycache__", tmp_path / "lcp" / "__pycache__"
    f1, f2 = _fake_cache(d1), _fake_cache(d2)
    removed = cache_guard.invalidate_stale("aaa", [d1, d2])
    assert sorted(removed) == sorted(f1 + f2)
    assert (d1 / "rhs.cpython-311.pyc").exists()  # Python's bytecode is not Numba's
    assert (d1 / cache_guard.STAMP_NAME).read_text().strip() == "aaa"
    # same sources: kernels compiled since are kept
    kept = _fake_cache(d1)
    assert cache_guard.invalidate_stale("aaa", [d1, d2]) == []
    assert all(f.exists() for f in kept)
    # another source: cleared again
    assert sorted(cache_guard.invalidate_stale("bbb", [d1])) == sorted(kept)


def test_the_digest_follows_every_engine_source(tmp_path):
    root = tmp_path / "engine"
    (root / "lcp").mkdir(parents=True)
    (root / "rhs.py").write_text("x = 1\n")
    (root / "lcp" / "solve.py").write_text("y = 2\n")
    d0 = cache_guard.source_digest(root)
    (root / "lcp" / "solve.py").write_text("y = 3\n")  # a callee in a subpackage
    d1 = cache_guard.source_digest(root)
    assert d1 != d0
    (root / "lcp" / "solve.py").write_text("y = 2\n")
    assert cache_guard.source_digest(root) == d0
    assert len(cache_guard.source_digest()) == 64


def test_the_cache_folders_are_those_numba_uses():
    dirs = set(cache_guard.cache_dirs())
    for disp in (rhs.rhs, contact.contact_kinematics, solve.solve_lcp):
        assert Path(disp._cache._cache_path) in dirs
