"""A store is read only when whole and only while no run writes it: readers (show, export,
reduce) verify the metadata digest and every block's record before they use the data, hold
the store against writers while they read, and a writer never starts under a reader."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from pipeline.cli import main
from pipeline.store import open_result, output_lock

EQ = {
    "name": "rd",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "wall": "paper",  # no return map (a Coulomb wall caps 1 %): these tests are about stores
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.05, "depth": 2.0},
    "ensemble": {"realizations": 40, "chunk": 10, "seed": 7},
    "output": {"fields": ["sigma_yy"], "y_every": 5},
}


def cli(capsys, *argv) -> tuple[int, str]:
    status = main([str(a) for a in argv])
    return status, capsys.readouterr().err.strip()


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    d = tmp_path_factory.mktemp("readers")
    scene = d / "s.yaml"
    scene.write_text(yaml.safe_dump(EQ))
    store = d / "k.zarr"
    assert main(["run", str(scene), "-o", str(store)]) == 0
    ref = d / "ref.nc"
    assert main(["export", str(store), "-o", str(ref)]) == 0
    return d, scene, store, ref


@pytest.fixture
def store(made, tmp_path):
    _, scene, s, ref = made
    copy = tmp_path / "k.zarr"
    shutil.copytree(s, copy)
    return scene, copy, ref


def _readers(capsys, s: Path, tmp: Path) -> list[tuple[int, str, Path]]:
    out = []
    for cmd, o in (("export", tmp / "e.nc"), ("reduce", tmp / "p.nc")):
        argv = ["export", s, "-o", o] if cmd == "export" else ["reduce", "profiles", s, "-o", o]
        status, err = cli(capsys, *argv)
        out.append((status, err, o))
    status, err = cli(capsys, "show", s)
    out.append((status, err, None))
    return out


def test_a_store_with_a_chunk_file_removed_is_refused_by_every_reader(capsys, store, tmp_path):
    _, s, _ = store
    chunk = next(p for p in (s / "sigma_yy" / "c").rglob("*") if p.is_file())
    chunk.unlink()
    for status, err, o in _readers(capsys, s, tmp_path):
        assert status == 2 and "missing or damaged" in err and "\n" not in err, err
        assert o is None or not o.exists()
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_store_whose_metadata_changed_is_refused_and_a_rerun_rebuilds_it(capsys, store, tmp_path):
    scene, s, ref = store
    meta = s / "sigma_yy" / "zarr.json"
    m = json.loads(meta.read_text())
    m.setdefault("attributes", {})["scale_factor"] = 2.0
    meta.write_text(json.dumps(m))
    for status, err, _ in _readers(capsys, s, tmp_path):
        assert status == 2 and "metadata (a zarr.json) changed" in err, err
    with pytest.warns(UserWarning, match="metadata changed"):
        assert main(["run", str(scene), "-o", str(s)]) == 0
    with open_result(s) as ds, xr.open_dataset(ref) as r:
        np.testing.assert_array_equal(ds.sigma_yy.values, r.sigma_yy.values)


def test_a_garbled_metadata_file_is_one_line_not_a_traceback(capsys, store, tmp_path):
    _, s, _ = store
    (s / "zarr.json").write_text("{not json")
    for status, err, _ in _readers(capsys, s, tmp_path):
        assert status == 2 and "\n" not in err and "Traceback" not in err, err


def test_no_run_starts_writing_a_store_that_is_being_read(capsys, store):
    scene, s, _ = store
    with open_result(s) as ds:
        status, err = cli(capsys, "run", scene, "-o", s, "--set", "ensemble.seed=99")
        assert status == 1 and "writing or reading it" in err
        assert float(ds.sigma_yy.isel(realization=0).sum()) != 0  # still ours to read
    with pytest.warns(UserWarning, match="emptied the store, which held 4 block"):
        status, _ = cli(capsys, "run", scene, "-o", s, "--set", "ensemble.seed=99")
    assert status == 0  # once the reader is done


def test_no_reader_reads_a_store_that_is_being_written(capsys, store, tmp_path):
    _, s, _ = store
    with output_lock(s):
        status, err = cli(capsys, "export", s, "-o", tmp_path / "e.nc")
    assert status == 2 and "a binstress run is writing it" in err
    assert not (tmp_path / "e.nc").exists()


def test_an_output_inside_the_input_store_is_refused(capsys, store):
    _, s, _ = store
    status, err = cli(capsys, "export", s, "-o", s / "x.nc")
    assert status == 2 and "inside this command's input" in err
    assert not (s / "x.nc").exists()
