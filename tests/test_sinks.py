"""The sinks of pipeline.io: one protocol, picked by the output's suffix, and each resumes an
interrupted run from exactly the blocks it finished."""

import pytest
import xarray as xr
from support.cli_cases import SDE

import pipeline.runs as runs
from pipeline.ensemble import run_ensemble
from pipeline.io.netcdf import NetCDFSink
from pipeline.io.shards import ShardFolder
from pipeline.io.sinks import Sink, open_sink
from pipeline.io.zarrstore import ZarrSink
from pipeline.point import resolve, scene_key
from pipeline.scene import validate

KINDS = [("r.nc", False, NetCDFSink), ("r.nc", True, ShardFolder), ("r.zarr", False, ZarrSink)]


@pytest.mark.parametrize("name,keep,kind", KINDS)
def test_the_output_suffix_picks_the_sink_and_every_sink_speaks_the_protocol(
    tmp_path, name, keep, kind
):
    point = resolve(validate(SDE))
    sink = open_sink(tmp_path / name, point, scene_key(point.scene), keep_shards=keep)
    assert type(sink) is kind
    for method in Sink.__dict__:
        if not method.startswith("_"):
            assert callable(getattr(sink, method)), method
    assert [len(b) for b in sink.todo()] == [100, 100, 100]  # nothing done yet
    sink.discard()


@pytest.mark.parametrize("name,keep,kind", KINDS)
def test_an_interrupted_run_leaves_its_sink_needing_exactly_the_blocks_not_finished(
    tmp_path, monkeypatch, name, keep, kind
):
    point = resolve(validate(SDE))
    real, done = runs.compute_block, []

    def interrupted(point, block, write, parts=None):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append(block)
        return real(point, block, write, parts)

    monkeypatch.setattr(runs, "compute_block", interrupted)
    out = tmp_path / name
    with pytest.raises(KeyboardInterrupt):
        run_ensemble(point, out, threads=1, keep_shards=keep)
    monkeypatch.setattr(runs, "compute_block", real)
    counted = []
    sink = open_sink(out, point, scene_key(point.scene), keep_shards=keep)
    todo = list(sink.todo(counted.append))
    assert done == [range(0, 100), range(100, 200)]
    assert todo == [range(200, 300)] and counted == [100, 100]
    sink.discard()
    result = run_ensemble(point, out, threads=1, keep_shards=keep)
    clean = run_ensemble(point, tmp_path / ("clean" + out.suffix), threads=1)
    if kind is ShardFolder:
        resumed = xr.open_mfdataset(str(result / "r*.nc"), engine="netcdf4")
    else:
        resumed = xr.open_dataset(result, engine="zarr" if kind is ZarrSink else "netcdf4")
    with resumed, xr.open_dataset(clean, engine="zarr" if kind is ZarrSink else None) as c:
        xr.testing.assert_equal(resumed.sigma_bar.load(), c.sigma_bar.load())
