"""nhmm drops its own stale numba cache, and only its own (nhmm.compiled.fresh_cache).

numba checks a cached kernel against its own file only; a law edited in its module must
not leave the kernels that compile it in stale. The test writes fake cache files where
numba would keep them, changes the sources' digest, and checks which files go.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from nhmm import compiled


def _tree(tmp: Path) -> Path:
    root = tmp / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "a.py").write_text("x = 1\n")
    (root / "sub" / "b.py").write_text("y = 2\n")
    return root


def test_a_source_change_drops_the_default_cache(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    root = _tree(tmp_path)
    assert not compiled.fresh_cache(root)  # first look: nothing cached, the stamp written
    cached = [d / "k.nbi" for d in compiled.cache_folders(root)]
    for f in cached:
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("index")
    assert not compiled.fresh_cache(root)  # unchanged sources: the cache stays
    assert all(f.exists() for f in cached)
    (root / "sub" / "b.py").write_text("y = 3\n")  # a law edited in its module
    assert compiled.fresh_cache(root)
    assert not any(f.exists() for f in cached)


def test_a_shared_cache_dir_keeps_other_projects(tmp_path, monkeypatch):
    root = _tree(tmp_path)
    shared = tmp_path / "numba-cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(shared))
    compiled.fresh_cache(root)
    ours = [d / "k.nbc" for d in compiled.cache_folders(root)]
    theirs = shared / "other_0123" / "k.nbc"
    for f in [*ours, theirs]:
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("code")
    (root / "a.py").write_text("x = 2\n")
    assert compiled.fresh_cache(root)
    assert not any(f.exists() for f in ours) and theirs.exists()
    shutil.rmtree(shared)
