"""The files a command writes beside its result (CSV tables, an HTML report): checked before
any work by the rule the result file follows. A file binstress did not write is never
replaced without ``--force``; no such file is one of the command's inputs or its result.

binstress knows its own: a report carries ``<meta name="generator" content="binstress">``;
a CSV folder keeps a manifest (``.binstress-files.json``) of the tables it wrote there and
their SHA-256, and a table is ours while its bytes still match.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path

from .errors import OutputPathError

GENERATOR_META = '<meta name="generator" content="binstress">'
MANIFEST = ".binstress-files.json"


def _same(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve()
    except OSError:  # pragma: no cover - a loop of links
        return False


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def is_our_report(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError:
        return False
    return GENERATOR_META.encode() in head


def _manifest(folder: Path) -> dict[str, str]:
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return {}
    return {str(k): str(v) for k, v in data.items()} if isinstance(data, dict) else {}


def is_our_table(path: Path) -> bool:
    rec = _manifest(path.parent).get(path.name)
    try:
        return rec is not None and rec == _sha256(path)
    except OSError:
        return False


def check_report(
    report: str, inputs: Iterable[str | Path], others: Iterable[Path], force: bool
) -> Path:
    """The ``--report`` file: an .html name in a folder that exists, not a folder, not an
    input nor another output of the command, and not a file binstress did not write."""
    r = Path(report)
    if str(report).strip() == "" or r.suffix.lower() not in (".html", ".htm"):
        raise OutputPathError(f"--report {report}: the report is HTML, give a .html file")
    for p in [*inputs, *others]:
        if _same(r, Path(p)):
            raise OutputPathError(f"--report {report}: is an input or another output")
    if r.is_dir():
        raise OutputPathError(f"--report {report}: is a folder")
    if not r.parent.resolve().is_dir():
        raise OutputPathError(f"--report {report}: its folder does not exist")
    if r.exists() and not force and not is_our_report(r):
        raise OutputPathError(
            f"--report {report}: exists and is not a binstress report; give another file, "
            "or --force to replace it"
        )
    return r


def check_csv_folder(
    folder: str, inputs: Iterable[str | Path], others: Iterable[Path], force: bool
) -> Path:
    """The ``--csv`` folder: new, or a folder whose CSV files binstress wrote (its
    manifest); not an input, not another output, not under a file."""
    d = Path(folder)
    if str(folder).strip() == "":
        raise OutputPathError("--csv '': give a folder for the CSV tables")
    for p in [*inputs, *others]:
        if _same(d, Path(p)):
            raise OutputPathError(f"--csv {folder}: is an input or another output")
    if d.exists() and not d.is_dir():
        raise OutputPathError(f"--csv {folder}: exists and is not a folder")
    if not d.parent.resolve().is_dir():
        raise OutputPathError(f"--csv {folder}: its parent folder does not exist")
    if d.is_dir():
        for p in [*inputs, *others]:
            if Path(p).exists() and _same(Path(p).parent, d) and Path(p).suffix == ".csv":
                raise OutputPathError(
                    f"--csv {folder}: holds {Path(p).name}, an input or output of this command"
                )
        if not force:
            foreign = sorted(p.name for p in d.glob("*.csv") if not is_our_table(p))
            if foreign:
                raise OutputPathError(
                    f"--csv {folder}: holds {foreign[0]}, which binstress did not write; give "
                    "another folder, or --force to replace its tables"
                )
    return d


def record_tables(folder: Path, paths: Iterable[Path]) -> None:
    """Add the tables just written to the folder's manifest."""
    folder = Path(folder)
    man = _manifest(folder)
    for p in paths:
        man[Path(p).name] = _sha256(Path(p))
    from .htmlreport import write_bytes_atomic

    write_bytes_atomic(folder / MANIFEST, json.dumps(man, indent=1, sort_keys=True).encode())


def write_tables(frames: dict, folder: Path) -> list[Path]:
    """Each table (a pandas DataFrame) as ``folder/NAME.csv``, written whole, and the
    folder's manifest updated: the tables are then binstress's own to replace."""
    from .htmlreport import write_bytes_atomic

    folder = Path(folder)
    folder.mkdir(exist_ok=True)
    written = []
    for name, frame in frames.items():
        path = folder / f"{name}.csv"
        write_bytes_atomic(path, frame.to_csv(index=False).encode())
        written.append(path)
    record_tables(folder, written)
    return written
