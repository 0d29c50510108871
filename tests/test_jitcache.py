"""numba's cache checks only a function's own file; binstress keys the cache folder by every
file jitted code comes from (pipeline.jitcache), so that an edit to a callee in another file
recompiles its callers instead of running stale code."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from pipeline import jitcache

ROOT = Path(__file__).resolve().parents[1]


def copy_package(tmp: Path) -> Path:
    shutil.copytree(
        ROOT / "pipeline", tmp / "pipeline", ignore=shutil.ignore_patterns("__pycache__")
    )
    return tmp / "pipeline"


def test_the_cache_folder_follows_the_kernels_sources_and_nothing_else(tmp_path, monkeypatch):
    pkg = copy_package(tmp_path)
    monkeypatch.setattr(jitcache, "ROOT", pkg)
    first = jitcache.cache_dir()
    (pkg / "cli.py").write_text((pkg / "cli.py").read_text() + "\n# an edit\n")
    assert jitcache.cache_dir() == first  # orchestration: no recompile
    vec = pkg / "vecmath.py"
    vec.write_text(vec.read_text() + "\n# an edit\n")
    assert jitcache.cache_dir() != first  # a callee of every kernel: a new folder


def test_a_callee_edited_in_another_file_is_recompiled(tmp_path):
    # the stale-cache case: a cached kernel calling a function of another file
    pkg = copy_package(tmp_path)
    (pkg / "equilibrium" / "probe_callee.py").write_text(
        "import numba\n\n\n@numba.njit(cache=True)\ndef g(x):\n    return x + 1\n"
    )
    (pkg / "equilibrium" / "probe_caller.py").write_text(
        "import numba\n\nfrom .probe_callee import g\n\n\n"
        "@numba.njit(cache=True)\ndef f(x):\n    return 2 * g(x)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(tmp_path)
    code = "import pipeline.equilibrium.probe_caller as m; print(m.f(1))"

    def run() -> str:
        res = subprocess.run(
            [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
        )
        assert res.returncode == 0, res.stderr
        return res.stdout.strip()

    assert run() == "4"
    callee = pkg / "equilibrium" / "probe_callee.py"
    callee.write_text(callee.read_text().replace("x + 1", "x + 100"))
    assert run() == "202"
    # one folder: the earlier version's was removed
    assert len(list((pkg / "__pycache__").glob("numba-*"))) == 1


def test_the_cache_key_covers_every_module_with_jitted_code_found_by_looking(tmp_path, monkeypatch):
    """Every module that imports numba, and what it imports of the package, transitively:
    a new physics package is covered without a list to update (the q-model was not)."""
    from pipeline import jitcache

    names = {str(p.relative_to(jitcache.ROOT)) for p in jitcache.jit_sources()}
    assert {"qmodel/kernel.py", "equilibrium/kernel.py", "janssen/sde.py", "vecmath.py"} <= names
    assert "precision.py" in names  # imported by jitted modules: its constants are compiled in
    assert "cli.py" not in names and "figures.py" not in names
    assert "compiling.py" not in names  # numba's event API in a function: no kernel of its own
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "k.py").write_text("import numba\nfrom ..consts import C\nfrom . import h\n")
    (pkg / "consts.py").write_text("C = 1\n")
    (pkg / "sub" / "h.py").write_text("from ..deep import D\n")
    (pkg / "deep.py").write_text("D = 2\n")
    (pkg / "other.py").write_text("import xarray\n")
    monkeypatch.setattr(jitcache, "ROOT", pkg)
    found = {str(p.relative_to(pkg)) for p in jitcache.jit_sources()}
    assert found == {"sub/k.py", "consts.py", "sub/h.py", "deep.py", "sub/__init__.py"}
    before = jitcache.jit_source_hash()
    (pkg / "deep.py").write_text("D = 3\n")
    assert jitcache.jit_source_hash() != before
