"""Where numba keeps the compiled kernels: a cache folder keyed by the kernels' sources.

numba's own cache checks only the file of the function it compiled: a kernel whose callees
live in other files (the one block loop of :mod:`pipeline.equilibrium.march` calls both
layouts; every kernel calls :mod:`pipeline.streams` and :mod:`pipeline.vecmath`) would go on
running the old callees after an edit, silently. Keyed by a hash of every file that jitted
code comes from, a cache never outlives the code it was compiled from; editing the
orchestration (scene, cli, ...) recompiles nothing.

It reads the files and sets ``NUMBA_CACHE_DIR`` (or numba's config, where numba is already
imported); it imports no numba itself. A ``NUMBA_CACHE_DIR`` the user set is kept.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
PREFIX = "numba-"
# a kernel module imports numba at its top; a function that reaches for numba's event API
# (pipeline.compiling) compiles nothing of its own
_NUMBA = re.compile(rb"^(?:import numba|from numba)", re.M)
_RELATIVE = re.compile(rb"^[ \t]*from (\.+)([\w.]*) import (\([^)]*\)|[^\n]*)", re.M)


def _relative_imports(f: Path) -> set[Path]:
    """The package's files that ``f`` imports relatively (``from .x import y``)."""
    out: set[Path] = set()
    for dots, mod, names in _RELATIVE.findall(f.read_bytes()):
        base = f.parent
        for _ in range(len(dots) - 1):
            base = base.parent
        target = base.joinpath(*mod.decode().split(".")) if mod else base
        if target.with_suffix(".py").is_file():
            out.add(target.with_suffix(".py"))
            continue
        for name in re.split(rb"[\s,()]+", names):  # from . import a, b: modules a, b
            if name and (target / (name.decode() + ".py")).is_file():
                out.add(target / (name.decode() + ".py"))
        if (target / "__init__.py").is_file():
            out.add(target / "__init__.py")
    return out


def jit_sources() -> list[Path]:
    """The files jitted code is compiled from, found by looking: every module of the package
    that imports numba at its top, and every module of the package those import,
    transitively (their constants and helpers are frozen into the compiled code)."""
    todo = [f for f in ROOT.rglob("*.py")
            if "__pycache__" not in f.parts and _NUMBA.search(f.read_bytes())]  # fmt: skip
    found: set[Path] = set()
    while todo:
        f = todo.pop()
        if f in found:
            continue
        found.add(f)
        todo.extend(_relative_imports(f) - found)
    return sorted(found)


def jit_source_hash() -> str:
    """sha256 over the files jitted code is compiled from (path and text)."""
    h = hashlib.sha256()
    for f in jit_sources():
        h.update(str(f.relative_to(ROOT)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def cache_dir() -> Path:
    """The cache folder of the kernels as they are on disk now."""
    return ROOT / "__pycache__" / f"{PREFIX}{jit_source_hash()[:16]}"


def configure() -> None:
    """Point numba's cache at :func:`cache_dir` (unless the user chose a folder), and remove
    the folders of earlier versions of the kernels."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    try:
        folder = cache_dir()
    except OSError:  # an unreadable source tree: numba's default then
        return
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    config = sys.modules.get("numba.core.config")
    if config is not None:  # numba imported before binstress: its config is read already
        config.CACHE_DIR = str(folder)
    try:
        for old in folder.parent.glob(f"{PREFIX}*"):
            if old != folder:
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass
