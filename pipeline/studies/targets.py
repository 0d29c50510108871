"""Run a benchmark once per code target, each in a fresh process, into one record.

numba compiles for the CPU it runs on unless ``NUMBA_CPU_NAME`` names another: ``haswell``
is AVX2 with FMA (what an AMD Zen 3 or an older Xeon runs), on any machine that has it. The
target is fixed when a process compiles, so each target needs a process of its own; the
numba cache keeps each target's machine code apart.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path


def tree_commit(tree: str | os.PathLike) -> str:
    """The commit a source tree is checked out at, with '-dirty' if its ``pipeline/`` has
    changes ('' outside git): what an A/B benchmark records of each tree it times."""

    def git(*args: str) -> str:
        done = subprocess.run(["git", "-C", str(tree), *args], capture_output=True, text=True)
        return done.stdout.strip()

    head = git("rev-parse", "HEAD")
    return head + ("-dirty" if head and git("status", "--porcelain", "--", "pipeline") else "")


def record_head(benchmark: str) -> dict[str, str]:
    """What every benchmark record starts with: what it measures, the date, the machine, the
    commit of the code measured (``-dirty`` when it is not the commit) and the code target
    numba compiled for."""
    from datetime import UTC, datetime

    from ..provenance import git_commit, machine_line

    return {
        "benchmark": benchmark,
        "date": datetime.now(UTC).date().isoformat(),
        "machine": machine_line(),
        "commit": git_commit(),
        "numba_cpu_name": os.environ.get("NUMBA_CPU_NAME", "native"),
    }


def target_environment(target: str) -> dict[str, str]:
    """The environment of a process compiling for ``target`` ("native": numba's choice)."""
    env = dict(os.environ)
    env.pop("NUMBA_CPU_NAME", None)
    if target != "native":
        env["NUMBA_CPU_NAME"] = target
    return env


def by_target(
    script: str | Path, targets: list[str], passed: list[str], path: Path
) -> dict[str, dict]:
    """{target: the JSON record ``script`` wrote} for each target, in order, written into
    ``path`` as ``{"targets": ...}``: ``script`` runs as ``python script *passed --out FILE``
    in a process compiling for that target."""
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for target in targets:
            part = Path(tmp) / f"{target}.json"
            print(f"== target {target}", flush=True)
            cmd = [sys.executable, str(script), *passed, "--out", str(part)]
            subprocess.run(cmd, env=target_environment(target), check=True)
            out[target] = json.loads(part.read_text())
    _write(path, {"targets": out})
    return out


def write_record(record: dict, out: Path | None, default: Path) -> None:
    """One process's measurement: into ``out`` as it is (a process :func:`by_target`
    started), else into ``default`` keyed by its code target, the form of by_target's file."""
    _write(out or default, record if out else {"targets": {record["numba_cpu_name"]: record}})


def _write(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2))
    print(f"wrote {path}")
