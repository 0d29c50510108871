"""``ensemble.chunk: auto`` (the default): a chunk sized from the problem's cost, resolved once
per run point and written into the scene the point runs, and never a change to any
realization's numbers."""

import numpy as np
import pytest
import yaml

from pipeline import chunking
from pipeline.point import resolve, resolve_points
from pipeline.runs import run
from pipeline.scene import apply_overrides, validate

# the run-path benchmark's problem: 1.2e5 cell updates a realization
CHEAP = {
    "name": "cheap",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.02, "depth": 5.0},
    "wall": "paper",
    "ensemble": {"realizations": 2200, "seed": 1},
    "output": {"fields": ["sigma_yy"], "x": [0.0], "y_every": 1},
}
SDE = {
    "name": "sde",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3}},
    "grid": {"depth": 1.0, "dy": 0.01, "scheme": "euler"},
    "ensemble": {"realizations": 12, "seed": 5},
}


def chunk(raw) -> int:
    return resolve(validate(raw)).chunk


def cells(raw) -> int:
    return resolve(validate(raw)).footprint.cells


def test_auto_is_the_default_and_the_point_records_the_chunk_it_resolved():
    assert validate(CHEAP).ensemble.chunk == "auto"  # as written
    point = resolve(validate(CHEAP))
    assert isinstance(point.chunk, int) and point.scene.ensemble.chunk == point.chunk
    assert yaml.safe_load(point.scene.yaml())["ensemble"]["chunk"] == point.chunk
    # the recorded scene reruns as itself: same chunk, same key
    again = resolve(validate(yaml.safe_load(point.scene.yaml())))
    assert again.scene == point.scene and again.chunk == point.chunk


def test_a_point_builds_its_problem_once(monkeypatch):
    from pipeline.models.equilibrium import model as eq

    scene = validate(CHEAP)  # validation checks admissibility with a problem of its own
    built = []
    real = eq.build_problem
    monkeypatch.setattr(eq, "build_problem", lambda **kw: built.append(1) or real(**kw))
    point = resolve(scene)
    assert point.footprint.cells > 0 and point.prepared.problem is point.problem
    run(point)
    assert len(built) == 1  # chunk, footprint, prepared state and the run share it


def test_a_cheap_problem_gets_blocks_of_about_the_target_cost():
    c = chunk(CHEAP)
    assert c > chunking.FLOOR
    assert c * cells(CHEAP) <= chunking.TARGET_CELLS < 2 * c * cells(CHEAP)


def test_a_costly_problem_keeps_the_floor():
    # depth 50: ten times the cells, a block of 256 is already past the target
    deep = apply_overrides(CHEAP, ["grid.depth=50.0"])
    assert chunking.FLOOR * cells(deep) > chunking.TARGET_CELLS
    assert chunk(deep) == chunking.FLOOR


def test_a_tiny_problem_stops_at_the_ceiling():
    assert chunk(SDE) == chunking.CEILING


def test_what_a_task_holds_bounds_the_chunk():
    # every field at every node and level: a realization holds megabytes, not cells' worth
    raw = apply_overrides(
        CHEAP,
        [
            "grid.depth=0.5",
            "output.fields=[sigma_xx, sigma_xy, sigma_yy]",
            "output.x=all",
        ],
    )
    point = resolve(validate(raw))
    f, c = point.footprint, point.chunk
    assert 2 * c * f.cells <= chunking.TARGET_CELLS  # the cost alone would double it
    assert 2 * c * (f.kept + f.working) * 8 > chunking.TASK_BYTES


def test_a_float32_kernel_holds_half_and_may_take_twice_the_chunk():
    raw = apply_overrides(
        CHEAP, ["grid.depth=0.5", "output.fields=[sigma_xx, sigma_xy, sigma_yy]", "output.x=all"]
    )
    c64 = chunk(raw)
    c32 = chunk(apply_overrides(raw, ["grid.precision=float32"]))
    assert c32 == 2 * c64


def test_an_explicit_chunk_is_kept():
    assert chunk(apply_overrides(CHEAP, ["ensemble.chunk=7"])) == 7


def test_sweep_points_resolve_their_own_chunk():
    # phi 20 and 40 have different depth steps, so different costs a realization (and they
    # line up on one depth axis only on requested depths)
    scene = validate(
        apply_overrides(CHEAP, ["sweep.phi=[20, 40]", "grid.depth=2.0", "output.y=[0.5, 1]"])
    )
    assert scene.ensemble.chunk == "auto"  # the base is no problem of its own
    points = resolve_points(scene)
    for point in points:
        assert point.chunk == chunking.auto_chunk(point.footprint)
        assert point.scene.ensemble.chunk == point.chunk
    assert len({p.chunk for p in points}) == 2


@pytest.mark.parametrize("bad", [0, -3, 1.5, "big", True])
def test_a_chunk_that_is_neither_a_count_nor_auto_is_refused(bad):
    with pytest.raises(Exception, match=r"ensemble\.chunk = .*: must be a whole number >= 1 or"):
        validate(apply_overrides(SDE, [f"ensemble.chunk={bad!r}".replace("'", "")]))


def test_the_auto_chunk_changes_no_number():
    auto = run(resolve(validate(SDE)))  # one block of 12
    five = run(resolve(validate(apply_overrides(SDE, ["ensemble.chunk=5"]))))
    np.testing.assert_array_equal(auto.sigma_bar.values, five.sigma_bar.values)
