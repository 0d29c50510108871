"""Where a run's blocks are computed: this process's threads, or a dask cluster.

An executor maps a run's blocks (the ones its sink still needs, :mod:`pipeline.io`) to
tasks and hands each finished block to the sink; it knows nothing of the sink's kind.

- :class:`Threads`: a plain thread pool (the kernel releases the GIL). Blocks are submitted
  in windows of :data:`WINDOW_PER_THREAD` per thread and start in the order submitted; the
  last blocks of a window run in tapered pieces (:func:`pipeline.chunking.taper`), so the
  threads end the window together.
- :class:`Cluster`: a ``dask.distributed`` client, of N local single-threaded worker
  processes or an existing scheduler, with about two tasks per worker thread in flight.

Realization r is the same numbers on all of them: its random streams are keyed by (seed, r),
never by the task that runs it.
"""

from __future__ import annotations

import itertools
import logging
import os
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed

import xarray as xr

from . import chunking
from .errors import SchedulerError
from .point import RunPoint

SCHEDULER_TIMEOUT_S = 5

# Blocks per thread submitted at once (a window); nothing of a finished block stays in
# memory, so a window only bounds the queue of a large run.
WINDOW_PER_THREAD = 256

#: compute(point, block, write, parts) runs a block (or assembles it from its pieces,
#: ``parts``), hands it to ``write`` and returns how many realizations it finished
Compute = Callable[[RunPoint, range, Callable, "list[xr.Dataset] | None"], int]
#: piece(point, block): a piece of a block, computed apart
Piece = Callable[[RunPoint, range], xr.Dataset]


class _Assembly:
    """The pieces of one block: the task that finishes the last one assembles the block."""

    def __init__(self, point: RunPoint, block: range, n: int, write, compute: Compute):
        self.point, self.block, self.write, self.compute = point, block, write, compute
        self.parts: list = [None] * n
        self.left = n
        self.lock = threading.Lock()

    def run(self, piece: Piece, i: int, sub: range) -> int:
        ds = piece(self.point, sub)
        with self.lock:
            self.parts[i] = ds
            self.left -= 1
            last = self.left == 0
        if not last:
            return 0
        parts, self.parts = self.parts, []
        return self.compute(self.point, self.block, self.write, parts)


class Threads:
    """``n`` threads of this process."""

    def __init__(self, n: int | None = None):
        self.n = n or max(1, os.cpu_count() or 1)

    def window(self, point: RunPoint, batch: list[range], write, compute: Compute,
               piece: Piece) -> list[tuple]:  # fmt: skip
        """The tasks of a window of blocks, in the order to start them: the whole blocks,
        then the pieces of the window's last ``n`` blocks, largest first, tapered down to
        1/(4 n**2) of their realizations but not below chunking.MIN_PIECE (the kernel is
        slower on small blocks). One thread never splits; a run of one block is all pieces."""
        n = self.n
        tail = len(batch) - min(n, len(batch)) if n > 1 else len(batch)
        total = sum(len(b) for b in batch[tail:])
        size = max(1, min(chunking.MIN_PIECE, total), -(-total // (4 * n * n)))
        wholes, pieces = [], []
        for i, block in enumerate(batch):
            subs = chunking.taper(block, size) if i >= tail else [block]
            if len(subs) == 1:
                wholes.append((compute, point, block, write, None))
                continue
            whole = _Assembly(point, block, len(subs), write, compute)
            pieces += [(len(s), (whole.run, piece, k, s)) for k, s in enumerate(subs)]
        pieces.sort(key=lambda sk: -sk[0])  # stable: block order among equal sizes
        return wholes + [task for _, task in pieces]

    def map(self, point: RunPoint, sink, progress, compute: Compute, piece: Piece) -> None:
        """Compute every block ``sink`` still needs; ``progress(n)`` as blocks finish."""
        write = sink.writer(self.n)
        todo = sink.todo(progress)
        pool = ThreadPoolExecutor(self.n, thread_name_prefix="binstress")
        try:
            while batch := list(itertools.islice(todo, WINDOW_PER_THREAD * self.n)):
                tasks = self.window(point, batch, write, compute, piece)
                for fut in as_completed([pool.submit(*task) for task in tasks]):
                    n = fut.result()
                    if n and progress is not None:
                        progress(n)
        except BaseException:
            # the tasks not started are dropped; the running ones finish their block (its
            # shard or store block is whole) while the error is reported
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)

    def close(self) -> None:
        pass


def check_address(address: str) -> None:
    """Refuse, in one line, a tcp scheduler address that is not HOST:PORT; other protocols
    (tls://, ucx://) are left to dask."""
    text = address.strip()
    proto, sep, rest = text.partition("://")
    if sep and proto != "tcp":
        return
    host, sep, port = (rest if sep else text).rpartition(":")
    if not sep or not port.isdigit() or not host.strip("[]"):
        raise SchedulerError(
            f"--scheduler {address!r}: not an address; give HOST:PORT or tcp://HOST:PORT"
        )


def _handshake(address: str, timeout: float) -> None:
    """Open and close one comm to ``address`` (distributed.comm.connect, its handshake
    included) within ``timeout`` seconds; raises what distributed raises."""
    import asyncio

    from distributed.comm import connect as comm_connect

    url = address.strip() if "://" in address else f"tcp://{address.strip()}"

    async def once() -> None:
        comm = await comm_connect(url, timeout=timeout)
        await comm.close()

    asyncio.run(asyncio.wait_for(once(), timeout))


def _client_at(scheduler: str):
    """A Client of the scheduler at ``scheduler``: distributed's comm handshake first, then
    its Client, each bounded, so that a silent listener, a server of another protocol or a
    peer that stalls each end as one line within the timeout, and no Client (which would
    make itself the process's default, for xarray's locks too) is made for an address that
    is no scheduler."""
    from distributed import Client

    check_address(scheduler)
    box: dict = {}

    def make() -> None:
        try:
            _handshake(scheduler, SCHEDULER_TIMEOUT_S)
            box["client"] = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
        except Exception as exc:  # reported below, in one line
            box["error"] = exc

    thread = threading.Thread(target=make, daemon=True)
    thread.start()
    thread.join(SCHEDULER_TIMEOUT_S + 1.0)
    if "client" in box:
        return box["client"]
    exc = box.get("error")
    why = (
        f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
        if exc
        else "the handshake did not finish"
    )
    raise SchedulerError(
        f"--scheduler {scheduler!r}: no Dask scheduler answered within "
        f"{SCHEDULER_TIMEOUT_S} s (none there, or not one that speaks Dask's protocol; {why})"
    )


class Cluster:
    """A dask.distributed cluster: ``workers`` local single-threaded processes, or the one
    at ``scheduler``."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        self.local = scheduler is None
        if scheduler is not None:
            self.client = _client_at(scheduler)
            return
        from distributed import Client, LocalCluster

        # the workers' own log at error level: a cancelled task on Ctrl-C or SIGTERM is not
        # worth two lines of warning beside binstress's one
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)  # fmt: skip
        self.client = Client(cluster)

    def map(self, point: RunPoint, sink, progress, compute: Compute, piece: Piece) -> None:
        """Keep about two tasks per worker thread in flight, submitting as they finish; the
        sink takes each finished block in this process meanwhile (:meth:`Sink.landed`)."""
        from distributed import as_completed

        write = sink.writer(None)
        todo: Iterator[range] = sink.todo(progress)
        window = 2 * max(1, sum(self.client.nthreads().values()))
        blocks = {}

        def submit(block: range):
            fut = self.client.submit(compute, point, block, write, None, pure=False)
            blocks[fut.key] = block
            return fut

        running = as_completed([submit(b) for b in itertools.islice(todo, window)])
        for fut in running:
            fut.result()
            block = blocks.pop(fut.key)
            sink.landed(block)
            if progress is not None:
                progress(len(block))
            nxt = next(todo, None)
            if nxt is not None:
                running.add(submit(nxt))

    def close(self) -> None:
        """Close the client, and the local cluster it started, if any."""
        cluster = getattr(self.client, "cluster", None)
        self.client.close()
        if cluster is not None and self.local:
            cluster.close()


def open_executor(workers: int | None = None, scheduler: str | None = None,
                  threads: int | None = None) -> Threads | Cluster:  # fmt: skip
    """A cluster for ``workers`` local processes or the scheduler at ``scheduler`` (or
    ``DASK_SCHEDULER_ADDRESS``), else ``threads`` of this process. A scheduler that does not
    answer fails here, fast, before any work."""
    scheduler = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if scheduler is None and not workers:
        return Threads(threads)
    return Cluster(workers, scheduler)
