"""What every study's command line shares: one-line refusals before any work, and bounded
arguments (a study is a batch of runs, refused as a run would be).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from ..errors import SceneError


class StudyParser(argparse.ArgumentParser):
    """An argument parser whose refusals are one line, ``binstress: error: ...``, exit 2."""

    def error(self, message: str) -> NoReturn:
        print(f"binstress: error: {self.prog}: {message}", file=sys.stderr)
        raise SystemExit(2)


def parser(name: str, description: str | None = None) -> StudyParser:
    return StudyParser(prog=f"binstress study {name}", description=description)


def count(least: int, what: str):
    """An argparse type: a whole number >= ``least`` (``what`` says why)."""

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: not a whole number") from None
        if n < least:
            raise argparse.ArgumentTypeError(f"{n}: must be at least {least} ({what})")
        return n

    return parse


REALIZATIONS = count(2, "a spread needs two realizations")


def length(text: str) -> float:
    """An argparse type: a finite length > 0 [D]."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: not a number") from None
    if not 0 < x < float("inf"):
        raise argparse.ArgumentTypeError(f"{x!r}: must be a finite length > 0 [D]")
    return x


def grid_sizes(
    known: Sequence[int], lo: int | None, hi: int | None, lo_flag: str = "--min-nx"
) -> list[int]:
    """The study's grids (``known``, coarse to fine) between ``lo`` and ``hi``; refuses a
    bound outside them or an empty range, so a study never marches an unbounded grid."""
    allowed = ", ".join(map(str, known))
    for flag, v in ((lo_flag, lo), ("--max-nx", hi)):
        if v is not None and v not in known:
            raise SceneError(f"{flag} = {v}: must be one of the study's grids {allowed}")
    lo = known[0] if lo is None else lo
    hi = known[-1] if hi is None else hi
    if lo > hi:
        raise SceneError(f"{lo_flag} = {lo}, --max-nx = {hi}: the coarsest grid must not exceed "
                         "the finest")  # fmt: skip
    return [n for n in known if lo <= n <= hi]


def output_file(text: str, suffix: str = ".nc") -> Path:
    """A study's output, checked as a run's is (before any work)."""
    from ..store import check_output_path

    out = Path(text)
    if suffix == ".nc":
        return check_output_path(out)
    if out.suffix != suffix:
        raise SceneError(f"--output = {text!r}: must end in {suffix}")
    return out
