"""Working arrays reused from block to block (pipeline.buffers) and files written past the
page cache (pipeline.direct_io): reuse only of memory handed out and handed back whole,
page alignment, and files that hold exactly their bytes, whole or not at all."""

import errno
import os

import numpy as np
import pytest

from pipeline import buffers, direct_io


@pytest.fixture(autouse=True)
def empty_pool():
    buffers.clear()
    yield
    buffers.clear()


def test_memory_given_back_is_handed_out_again_aligned():
    a = buffers.take((300, 1000), np.float64)
    assert a.ctypes.data % buffers.ALIGN == 0 and a.flags.c_contiguous
    where = a.ctypes.data
    buffers.give(a.reshape(-1, 10))  # a view of the whole of it
    assert buffers.held_bytes() >= a.nbytes
    b = buffers.take((200, 1000), np.float64)  # smaller, within the slack
    assert b.ctypes.data == where and buffers.held_bytes() == 0


def test_only_whole_arrays_the_pool_handed_out_come_back():
    mine = np.empty((300, 1000))
    buffers.give(mine)  # never handed out: ignored
    a = buffers.take((300, 1000), np.float64)
    buffers.give(a[1:])  # a part: ignored
    buffers.give(a.T)  # not C-contiguous: ignored
    assert buffers.held_bytes() == 0
    buffers.give(a, a)  # twice: once
    assert buffers.held_bytes() == a.nbytes
    c = buffers.take((300, 1000), np.float64)
    d = buffers.take((300, 1000), np.float64)
    assert c.ctypes.data != d.ctypes.data  # one buffer serves one array at a time


def test_a_much_larger_buffer_does_not_serve_a_small_request_nor_small_sizes_pool():
    big = buffers.take((1000, 1000), np.float64)
    buffers.give(big)
    small = buffers.take((300, 1000), np.float64)  # 8 MB buffer for 2.4 MB: too much slack
    assert small.ctypes.data != big.ctypes.data
    tiny = buffers.take((10,), np.float64)  # below MIN_BYTES: numpy's own
    buffers.give(tiny)
    assert buffers.held_bytes() == big.nbytes


def test_the_pool_holds_at_most_its_limit_dropping_the_oldest(monkeypatch):
    monkeypatch.setattr(buffers, "MAX_BYTES", 4_000_000)
    arrays = [buffers.take((200, 1000), np.float64) for _ in range(3)]  # 1.6 MB each
    buffers.give(*arrays)
    assert buffers.held_bytes() == 2 * arrays[0].nbytes
    # the oldest went: the last two given back are what is handed out
    kept = {buffers.take((200, 1000), np.float64).ctypes.data for _ in range(2)}
    assert kept == {a.ctypes.data for a in arrays[1:]}


@pytest.mark.parametrize("direct", [True, False])
@pytest.mark.parametrize("n", [1, 511, 4096, 4097, 3 * 4096 + 5, 300_001])
@pytest.mark.parametrize("aligned", [True, False])
def test_a_written_file_holds_the_data_then_the_tail(tmp_path, monkeypatch, direct, n, aligned):
    monkeypatch.setattr(direct_io, "DIRECT", direct)
    data = buffers.aligned_empty((n + 1,), np.uint8)
    data[:] = np.arange(n + 1) % 251
    data = data[:n] if aligned else data[1:]
    path = tmp_path / "c" / "0" / "0"
    direct_io.write_file(path, data, b"\x01\x02\x03\x04")
    assert path.read_bytes() == data.tobytes() + b"\x01\x02\x03\x04"
    assert sorted(p.name for p in path.parent.iterdir()) == ["0"]


def test_a_write_that_fails_leaves_no_file(tmp_path, monkeypatch):
    real = os.write
    calls = []

    def full(fd, view):
        calls.append(len(view))
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd, view[: len(view) // 2])

    monkeypatch.setattr(direct_io.os, "write", full)
    data = buffers.aligned_empty((5 * 4096 + 3,), np.uint8)
    path = tmp_path / "chunk"
    with pytest.raises(OSError, match="No space"):
        direct_io.write_file(path, data, b"tail")
    assert list(tmp_path.iterdir()) == []


def test_a_file_system_that_refuses_direct_writes_gets_the_same_bytes(tmp_path, monkeypatch):
    real_open = os.open

    def no_direct(path, flags, mode=0o777):
        if flags & getattr(os, "O_DIRECT", 0):
            raise OSError(errno.EINVAL, "Invalid argument")
        return real_open(path, flags, mode)

    monkeypatch.setattr(direct_io.os, "open", no_direct)
    data = buffers.aligned_empty((3 * 4096,), np.float64)
    data[:] = np.linspace(0, 1, data.size)
    path = tmp_path / "f"
    direct_io.write_file(path, data, b"")
    assert path.read_bytes() == data.tobytes()
