"""How many realizations a task runs: ``ensemble.chunk: auto``, sized from the problem.

Every block of an ensemble pays a fixed cost besides its kernel time: its shard (a NetCDF
file: HDF5 create, write, close and a rename), its labelling into a Dataset, its checksum
and its write into the result file (docs/performance-history.md, the run path, has it measured).
On a cheap problem a block of 256 realizations is a fraction of a second of kernel, and that
fixed cost a visible share of a run. ``auto`` doubles the
chunk from 256 while a block stays under :data:`TARGET_CELLS` cell updates (about a second
of one core) and a task under :data:`TASK_BYTES`, up to :data:`CEILING`: costly problems
keep 256 (256 realizations of the Fig. 7 problem are 3e8 cell updates, 2.7 s), cheap ones
get up to 4096.

The chunk is a function of the scene alone, never of the machine, so that a run resumed
elsewhere finds its shards; realization r is the same numbers whatever the chunk. A run
point resolves it once (:func:`pipeline.point.resolve`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # at run time this module imports nothing: the Snakefile reads MIN_PIECE
    from .models.base import Footprint

FLOOR = 256  # the fixed default before auto, and the chunk of every costly problem
CEILING = 4096  # bounds a shard's size and the granularity of resume and progress
# cell updates a block may reach: 1.2 s of one core at the kernel's 1.1e8 per second
TARGET_CELLS = 2**27
# what one task may hold while it runs [bytes]: two tasks on 2 cores are half a GB
TASK_BYTES = 2**28
# A window's last blocks run in pieces of about this many realizations at the least
# (pipeline.ensemble): the realization-innermost kernel keeps most of its large-R rate at
# 64 and loses much more below (docs/performance-history.md). So a run
# of R realizations keeps ceil(R / MIN_PIECE) threads busy, whatever its chunk.
MIN_PIECE = 64


def auto_chunk(footprint: Footprint, item_bytes: int = 8) -> int:
    """The chunk for a problem whose realization costs ``footprint``.

    Parameters
    ----------
    footprint : Footprint
        One realization's cell updates and the values a task holds for it.
    item_bytes : int
        Bytes of one working value (8 in float64, 4 for a float32 kernel).

    Returns
    -------
    int
        A power of two times :data:`FLOOR`, at most :data:`CEILING`.
    """
    per_real = (footprint.kept + footprint.working) * item_bytes
    chunk = FLOOR
    while (
        chunk < CEILING
        and 2 * chunk * footprint.cells <= TARGET_CELLS
        and 2 * chunk * per_real <= TASK_BYTES
    ):
        chunk *= 2
    return chunk


def split_block(block: range, parts: int) -> list[range]:
    """``block`` as at most ``parts`` consecutive sub-ranges of near-equal size."""
    parts = max(1, min(parts, len(block)))
    q, r = divmod(len(block), parts)
    out, a = [], block.start
    for i in range(parts):
        b = a + q + (i < r)
        out.append(range(a, b))
        a = b
    return out


def taper(block: range, piece: int) -> list[range]:
    """``block`` as consecutive pieces that halve in size down to about ``piece``.

    Half of what is left is one piece while at least four ``piece`` remain; the rest is
    ``ceil(rest / piece)`` near-equal pieces (:func:`split_block`), at most ``piece`` each.
    Started largest first, the large pieces keep the kernel at its rate and the small ones
    even out the threads' ends."""
    out, start, rest = [], block.start, len(block)
    while rest >= 4 * piece:
        half = rest // 2
        out.append(range(start, start + half))
        start, rest = start + half, rest - half
    return out + split_block(range(start, block.stop), -(-rest // piece))
