"""The q-model (Coppersmith et al. 1996) as binstress computes it: exact conservation laws,
the deterministic case, the approach of its variance to the mean-field 1/N, and the
promises every model keeps (chunking, streams, one-line refusals)."""

import numpy as np
import pytest

from pipeline.errors import SceneError
from pipeline.point import resolve
from pipeline.runs import run
from pipeline.scene import apply_overrides, validate

BASE = {
    "name": "q",
    "model": "qmodel",
    "lattice": {"width": 16, "depth": 40, "neighbours": 2},
    "q": {"distribution": "uniform"},
    "ensemble": {"realizations": 24, "seed": 3},
    "output": {"fields": ["w"]},
}


def q(*overrides: str):
    return run(resolve(validate(apply_overrides(BASE, list(overrides)))))


@pytest.mark.parametrize(
    "sets",
    [
        [],
        ["lattice.neighbours=3"],
        ["q={distribution: dirichlet, alpha: 0.5}"],
        ["q={distribution: dirichlet, alpha: 3}", "lattice.neighbours=3"],
    ],
)
def test_a_periodic_layer_holds_exactly_its_own_weight_above(sets):
    ds = q(*sets)
    total = ds.w.sum("x")  # every site kept: the whole layer
    expected = ds.layer * 16.0
    np.testing.assert_allclose(total, expected.broadcast_like(total), rtol=1e-12)
    assert float(ds.w.min()) > 0


@pytest.mark.parametrize("n", [2, 3])
def test_fixed_fractions_give_the_hydrostatic_weight_at_every_site(n):
    ds = q("q={distribution: fixed}", f"lattice.neighbours={n}", "ensemble.realizations=1")
    depth = ds.layer.broadcast_like(ds.w).astype(float)
    if n == 2:
        np.testing.assert_array_equal(ds.w, depth)  # halves of whole numbers: exact
    else:
        np.testing.assert_allclose(ds.w, depth, rtol=1e-13)


def test_frictionless_walls_lose_no_weight():
    ds = q("wall={transfer: 0}", "output.fields=[w, wall_load]")
    np.testing.assert_allclose(ds.w.sum("x"), (ds.layer * 16.0).broadcast_like(ds.w.sum("x")))
    assert float(abs(ds.wall_load).max()) == 0.0


@pytest.mark.parametrize("n", [2, 3])
def test_with_walls_what_a_layer_gains_is_its_weight_less_what_the_walls_carry(n):
    ds = q("wall={transfer: 0.4}", "output.fields=[w, wall_load]", f"lattice.neighbours={n}")
    total = ds.w.sum("x").values  # (realization, layer): every site kept
    carried = ds.wall_load.sum("wall").values
    assert carried[:, 1:].min() > 0  # the walls carry load from the second layer on
    assert carried[:, 0].max() == 0  # nothing above the first layer
    # sum w(d) + what the walls take from layer d - 1 = sum w(d - 1) + the L own weights
    np.testing.assert_allclose(total[:, 1:] + carried[:, 1:], total[:, :-1] + 16.0, rtol=1e-12)


def test_wall_transfer_saturates_the_mean_like_janssen():
    # a narrow deep bin (8 sites, 50 widths): the weight reaching the walls balances the
    # weight added; a layer's mean total then stops growing (it grew by the 8 own weights)
    ds = q("lattice.width=8", "lattice.depth=400", "wall={transfer: 0.5}",
           "ensemble.realizations=50")  # fmt: skip
    growth = np.diff(ds.w.sum("x").mean("realization").values)
    assert growth[:10].mean() > 6 and abs(growth[-50:].mean()) < 0.05 * growth[:10].mean()


def test_the_walls_carry_load_on_both_sides_of_the_staggered_lattice():
    ds = q("wall={transfer: 1}", "output.fields=[wall_load]", "ensemble.realizations=200")
    per = ds.wall_load.sum("y")  # (realization, wall): what each wall carried in all
    left, right = (per.sel(wall=s).values for s in ("left", "right"))
    assert left.mean() > 0 and right.mean() > 0
    se = np.std(left - right, ddof=1) / np.sqrt(len(left))
    assert abs(left.mean() - right.mean()) < 4 * se  # symmetric in law


def test_the_variance_moves_towards_the_mean_field_one_over_n_as_the_pack_deepens():
    # v = w / mean at the bottom layer; the mean-field law for uniform q has variance 1/N
    # (P(v) = N^N v^(N-1) e^(-Nv) / (N-1)!); at finite depth it is below and rises
    out = {}
    for depth in (8, 128):
        ds = q(
            "lattice.width=64",
            f"lattice.depth={depth}",
            "ensemble.realizations=300",
            f"output.y=[{depth / 64}]",
        )
        v = ds.w.isel(y=0) / depth
        per = v.var("x", ddof=1).values  # one number a realization (sites are correlated)
        out[depth] = (per.mean(), per.std(ddof=1) / np.sqrt(len(per)))
    (shallow, se_s), (deep, se_d) = out[8], out[128]
    assert deep - shallow > 4 * np.hypot(se_s, se_d)
    assert deep < 0.5 + 4 * se_d


def test_realizations_do_not_depend_on_the_chunk():
    a = q("ensemble.chunk=5", "q={distribution: dirichlet, alpha: 2}")
    b = q("ensemble.chunk=24", "q={distribution: dirichlet, alpha: 2}")
    np.testing.assert_array_equal(a.w.values, b.w.values)


def test_the_density_effect_draws_from_a_stream_of_its_own():
    # w is linear in the own weights g = 1 + zeta u for fixed q: with the same q and u,
    # w(2 zeta) - w(0) = 2 (w(zeta) - w(0)); a density stream that moved q would break it
    w0 = q().w.values
    w1 = q("effects={density: {zeta: 0.3}}").w.values
    w2 = q("effects={density: {zeta: 0.6}}").w.values
    assert np.abs(w1 - w0).max() > 0.01
    np.testing.assert_allclose(w2 - w0, 2 * (w1 - w0), rtol=1e-9, atol=1e-9)


def test_fixed_fractions_without_density_draw_nothing_and_run_once():
    point = resolve(validate(apply_overrides(BASE, ["q={distribution: fixed}"])))
    assert point.realizations == 1 and "no random effect" in point.note


@pytest.mark.parametrize(
    "sets,pattern",
    [
        (["q={distribution: dirichlet}"], r"q\.alpha: give the Dirichlet parameter"),
        (["q={distribution: uniform, alpha: 2}"], r"q\.alpha = 2\.0: only the Dirichlet"),
        (["output.fields=[wall_load]"], r"output\.fields: 'wall_load' .* 'periodic' has none"),
        (["lattice.neighbours=4"], r"lattice\.neighbours = 4"),
        (["lattice.width=1"], r"lattice\.width = 1"),
        (["wall={transfer: 1.5}"], r"wall: transfer = 1\.5: must lie in \[0, 1\]"),
        (["wall=sticky"], r"wall = 'sticky': must be 'periodic' or \{transfer: f\}"),
        (["output.y=[100]"], r"output\.y = \[100\.0\]: depths must lie in \[0, lattice"),
        (["material={phi: 30, delta: 10}"], r"material: the q-model has no friction"),
        (["sweep={phi: [20]}"], r"sweep\.phi: not a sweep axis of model 'qmodel'"),
    ],
)
def test_bad_q_scenes_are_refused_in_one_line(sets, pattern):
    with pytest.raises(SceneError, match=pattern) as info:
        validate(apply_overrides(BASE, sets))
    assert "\n" not in str(info.value)


def test_a_sweep_over_the_transfer_combines_along_it():
    from pipeline.runs import run_all

    scene = validate(
        apply_overrides(
            BASE,
            ["wall={transfer: 0.1}", "sweep={transfer: [0.1, 0.5]}", "ensemble.realizations=4"],
        )
    )
    ds = run_all(scene)
    assert list(ds.transfer.values) == [0.1, 0.5]
    deep = ds.w.isel(y=-1).mean(["realization", "x"])
    assert float(deep.sel(transfer=0.5)) < float(deep.sel(transfer=0.1))  # more carried


def test_the_result_is_labelled_like_the_continuum():
    ds = q("output.x=[0.0]", "output.y_every=7")
    assert ds.w.dims == ("realization", "y", "x")
    assert int(ds.layer[-1]) == 40  # the bottom layer is always kept
    np.testing.assert_allclose(ds.y, ds.layer / 16)
    assert ds.x.attrs["length_scale"] == "D" and abs(float(ds.x[0])) <= 0.5 / 16
    assert ds.attrs["q_distribution"] == "uniform" and ds.attrs["scene_model"] == "qmodel"


def test_the_cli_reduces_and_draws_the_q_model(tmp_path):
    import yaml

    from pipeline.cli import main as cli

    scene = tmp_path / "q.yaml"
    raw = apply_overrides(BASE, ["output.y=[0.5, 2.5]", "ensemble.realizations=40"])
    scene.write_text(yaml.safe_dump(raw))
    run_nc, prod = tmp_path / "q.nc", tmp_path / "q.distribution.nc"
    assert cli(["run", str(scene), "-o", str(run_nc)]) == 0
    assert cli(["reduce", "distribution", str(run_nc), "-o", str(prod)]) == 0
    out = tmp_path / "qd.png"
    assert cli(["plot", "qmodel-distribution", str(prod), "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000
    for kind in ("contrast", "short-bin"):
        fig = tmp_path / f"{kind}.png"
        args = ["plot", kind, str(prod), str(prod), "--label", "a", "--label", "b", "-o", str(fig)]
        assert cli(args) == 0 and fig.stat().st_size > 10_000


@pytest.mark.parametrize("alpha", [1e-3, 0.01])
def test_a_small_dirichlet_alpha_runs_deep_and_keeps_every_layer_whole(alpha):
    """The boost U^(1/alpha) underflows there (every draw of a site 0: 0/0 before); its
    logarithm does not, and the layer still holds exactly its own weight above."""
    ds = q(f"q={{distribution: dirichlet, alpha: {alpha}}}", "lattice.depth=2000")
    total = ds.w.sum("x")
    np.testing.assert_allclose(total, (ds.layer * 16.0).broadcast_like(total), rtol=1e-9)
    assert np.isfinite(ds.w.values).all()


def test_small_alpha_fractions_have_the_dirichlet_variance():
    """N = 2: a site of layer 2 gets q from one parent and 1 - q' from the other, both
    Beta(alpha, alpha): Var w = 2 / (4 (2 alpha + 1)). Every other site is independent of
    the next; the standard error is that of a variance, sqrt((mu_4 - sigma^4) / n)."""
    alpha = 1e-3
    ds = q(f"q={{distribution: dirichlet, alpha: {alpha}}}", "lattice.width=64",
           "lattice.depth=2", "ensemble.realizations=400")  # fmt: skip
    w = ds.w.sel(layer=2).values[:, ::2].ravel() - 2.0  # layer 1 is the top: weight 1
    var, mu4 = float(np.mean(w * w)), float(np.mean(w**4))
    se = np.sqrt((mu4 - var * var) / w.size)
    assert abs(var - 2.0 / (4.0 * (2.0 * alpha + 1.0))) <= 4 * se
