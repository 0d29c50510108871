"""A first run says that the kernels compile, a warm one says nothing, and ``binstress warm``
fills the cache ahead of time."""

from __future__ import annotations

import os
import subprocess

import numba
import numpy as np
import pytest
import yaml

from pipeline.compiling import announced, message

SCENE = {
    "name": "first",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.2}},
    "grid": {"depth": 1, "dy": 0.01},
    "ensemble": {"realizations": 16, "seed": 1},
}
LINE = "binstress: compiling the janssen-sde kernels for this CPU (first run only"


def binstress(*args, cache):
    env = os.environ | {"NUMBA_CACHE_DIR": str(cache)}
    return subprocess.run(["binstress", *args], env=env, capture_output=True, text=True)


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "first.yaml"
    path.write_text(yaml.safe_dump(SCENE))
    return path


def test_a_cold_run_says_it_compiles_and_a_warm_run_says_nothing(tmp_path, scene):
    cache = tmp_path / "cache"
    cold = binstress("run", str(scene), "-o", str(tmp_path / "a.nc"), cache=cache)
    assert cold.returncode == 0, cold.stderr
    assert cold.stderr.count(LINE) == 1  # once, however many kernels compile
    warm = binstress("run", str(scene), "-o", str(tmp_path / "b.nc"), cache=cache)
    assert warm.returncode == 0, warm.stderr
    assert "compiling" not in warm.stderr


def test_warm_fills_the_cache_a_first_run_then_uses(tmp_path, scene):
    cache = tmp_path / "cache"
    first = binstress("warm", "janssen-sde", cache=cache)
    assert first.returncode == 0, first.stderr
    assert "janssen-sde:" in first.stdout and "kernels compiled" in first.stdout
    again = binstress("warm", "janssen-sde", cache=cache)
    assert "in the cache already" in again.stdout
    run = binstress("run", str(scene), "-o", str(tmp_path / "a.nc"), cache=cache)
    assert run.returncode == 0, run.stderr
    assert "compiling" not in run.stderr


def test_warm_refuses_a_model_without_kernels(tmp_path):
    res = binstress("warm", "janssen", cache=tmp_path / "cache")
    assert res.returncode == 2
    assert res.stderr.strip() == (
        "binstress: error: MODEL = 'janssen': not a model with kernels; give any of "
        "equilibrium, janssen-sde, qmodel"
    )


def test_the_line_is_said_once_for_many_compiles_and_only_within_the_block():
    said = []

    @numba.njit
    def first(a):
        return a + 1

    @numba.njit
    def second(a):
        return a * 2

    with announced("test", 12.0, said.append):
        first(np.ones(2))
        second(np.ones(2))
        first(np.ones(2))  # compiled already: no event
    assert said == [message("test", 12.0)]
    assert (
        said[0] == "binstress: compiling the test kernels for this CPU (first run only, about 12 s)"
    )
    first(np.ones(2, np.int64))  # a compile outside the block: nothing said
    assert len(said) == 1
