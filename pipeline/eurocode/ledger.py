"""The calculation's record: every formula used, where it comes from, and its value."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Step:
    """One evaluated formula of the calculation."""

    part: str  # which part of the silo and situation ("vertical wall, filling", ...)
    symbol: str  # the code's symbol
    formula: str  # as the code writes it, in plain text
    value: float | str
    unit: str
    clause: str  # clause and equation of EN 1991-4:2006 (as recalled)
    case: str = ""  # the load case of Table 3.1, if the value depends on it


class Ledger(list):
    """The steps of one calculation, in the order they were made."""

    def add(
        self,
        part: str,
        symbol: str,
        formula: str,
        value,
        unit: str,
        clause: str,
        case: str = "",
    ):
        """Record one step; returns ``value`` so that a formula is recorded where it is used."""
        self.append(Step(part, symbol, formula, value, unit, clause, case))
        return value

    def rows(self) -> list[dict]:
        return [s.__dict__ for s in self]
