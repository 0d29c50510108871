"""Session plumbing for the kernel IR guard (tests/test_kernel_guards.py).

Its subprocess compiles every kernel afresh (an empty NUMBA_CACHE_DIR, so that the IR can be
read): minutes of single-threaded compiling. It is started as soon as the guard's tests are
collected, so that it runs on the second core while the rest of the suite runs on the
first; the guard's fixture then waits for it.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
_IR: dict = {}


def _start() -> None:
    cache = tempfile.mkdtemp(prefix="binstress_ir_cache_")
    _IR["cache"] = cache
    _IR["proc"] = subprocess.Popen(
        [sys.executable, str(HERE / "kernel_ir.py")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "NUMBA_CACHE_DIR": cache},
    )


def pytest_collection_finish(session):
    if any("test_kernel_guards.py" in item.nodeid for item in session.items):
        _start()


def pytest_sessionfinish(session, exitstatus):
    proc = _IR.pop("proc", None)
    if proc is not None and proc.poll() is None:
        proc.kill()
        proc.communicate()
    if "cache" in _IR:
        shutil.rmtree(_IR.pop("cache"), ignore_errors=True)


@pytest.fixture(scope="session")
def ir():
    """What tests/kernel_ir.py found in the compiled kernels (a dict of facts)."""
    if "proc" not in _IR:
        _start()
    out, err = _IR["proc"].communicate(timeout=1200)
    if _IR["proc"].returncode != 0:
        raise RuntimeError(f"tests/kernel_ir.py failed:\n{err}")
    return json.loads(out.strip().splitlines()[-1])
