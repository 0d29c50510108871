"""The ``binstress`` command's entry point: interrupts armed (:mod:`.interrupts`) before the
command's modules load, then the command."""

from __future__ import annotations

import sys

from .interrupts import arm


def main() -> int:
    arm()
    from .cli import main as command

    return command(sys.argv[1:], interrupt_armed=True)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
