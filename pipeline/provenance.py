"""What made a result: code, libraries, machine, scene, seed; as NetCDF global attributes.

Every result records the full scene YAML, the seed, the random-stream scheme, the package
version, the hash of the package's source files, the git commit when there is one, the
versions of the numerical libraries, and the machine it ran on (read from the machine).
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import shlex
import subprocess
import sys
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any

from . import __version__
from .precision import compute_precision
from .sources import source_hash

REFERENCE = (
    "E. B. Pitman, Forces on bins: the effect of random friction (1997); "
    "H. A. Janssen, Z. Ver. Dtsch. Ing. 39 (1895) 1045"
)


@cache
def git_commit() -> str:
    """The commit of the package's checkout, with '-dirty' if a tracked file outside
    ``data/`` is modified (results written under data/ do not change the code that made
    them); '' outside git. Read once a process, like the source hash: the code that runs is
    the code that was imported (git calls for every block would cost the run path)."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            [
                "git",
                "-C",
                str(here),
                "status",
                "--porcelain",
                "--untracked-files=no",
                "--",
                ":(top)",
                ":(top,exclude)data",
            ],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""
    return rev + ("-dirty" if dirty else "")


@cache
def library_versions() -> dict[str, str]:
    from importlib.metadata import version

    return {f"{name}_version": version(name) for name in ("numpy", "numba", "scipy", "xarray")} | {
        "python_version": sys.version.split()[0]
    }


@cache
def _cpuinfo() -> dict[str, str]:
    """The first processor's entries of /proc/cpuinfo, keys lower-cased ({} where there is
    none)."""
    found: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, sep, value = line.partition(":")
            key = key.strip().lower()
            if sep and key not in found:
                found[key] = value.strip()
    except OSError:
        pass
    return found


def cpu_model() -> str:
    """The processor's model name as the kernel reports it (``lscpu``'s 'Model name')."""
    return _cpuinfo().get("model name") or platform.processor() or platform.machine()


def cpu_flags() -> str:
    """The vector extensions that decide kernel speed (AVX2, AVX-512) present on this CPU."""
    flags = set(_cpuinfo().get("flags", "").split())
    return " ".join(f for f in ("sse4_2", "avx", "avx2", "fma", "avx512f") if f in flags)


def cpu_generation() -> str:
    """'family 26 model 2': what tells one CPU generation from another where the model name
    does not (a cloud VM's 'AMD EPYC' is Zen 1 to Zen 5); '' if the kernel does not say."""
    info = _cpuinfo()
    if "cpu family" not in info or "model" not in info:
        return ""
    return f"family {info['cpu family']} model {info['model']}"


def machine() -> dict[str, str | int]:
    """The machine a result or timing was made on, read from the machine itself."""
    return {
        "machine_cpu": cpu_model(),
        "machine_cpu_flags": cpu_flags(),
        "machine_cores": os.cpu_count() or 1,
        "machine_platform": platform.platform(),
    }


def machine_line() -> str:
    """One line for docs and benchmark files: 'AMD EPYC (family 26 model 2), 2 cores (avx2
    avx512f)'."""
    m, gen = machine(), cpu_generation()
    cpu = f"{m['machine_cpu']} ({gen})" if gen else m["machine_cpu"]
    return f"{cpu}, {m['machine_cores']} cores ({m['machine_cpu_flags']})"


def code_version() -> dict[str, str]:
    """binstress version, source hash, git commit and library versions: what made a result."""
    return {
        "binstress_version": __version__,
        "source_sha256": source_hash(),
        "git_commit": git_commit(),
        **library_versions(),
    }


def provenance(scene, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Global attributes (CF-1.11 plus provenance) for a result of ``scene`` (a validated
    :data:`pipeline.scene.Scene`; taken as it is, so that provenance needs no scene code)."""
    from .streams import STREAM_SCHEME  # with the kernels' numba: only a run makes provenance

    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    command = shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else ""
    attrs: dict[str, Any] = {
        "Conventions": "CF-1.11",
        "title": f"binstress {scene.model} run of scene {scene.name!r}",
        "institution": "binstress",
        "source": f"binstress {__version__}",
        "history": f"{now}: {command}",
        "references": REFERENCE,
        "comment": scene.description or "",
        "scene_name": scene.name,
        "scene_model": scene.model,
        "scene_yaml": scene.yaml(),
        "seed": str(scene.ensemble.seed),
        "random_stream_scheme": STREAM_SCHEME,
        # arithmetic of the kernel (grid.precision), not the stored dtype (storage_dtype)
        "compute_precision": compute_precision(scene),
        **code_version(),
        **machine(),
    }
    if scene.bin is not None:
        attrs["stress_scale_Pa"] = scene.bin.stress_scale_pa
        attrs["length_scale_m"] = scene.bin.width_m
    if extra:
        attrs.update(extra)
    return attrs
