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
