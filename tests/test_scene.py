"""Scenes are validated before any work: each class of bad input gets one clear line."""

from pathlib import Path

import pytest
import yaml

from pipeline.cli import main
from pipeline.scene import (
    SceneError,
    apply_overrides,
    load_scene,
    random_effects,
    sweep_points,
    validate,
)

SDE = {
    "name": "t",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3}},
    "grid": {"depth": 1.0, "dy": 0.01, "scheme": "euler"},
    "ensemble": {"realizations": 8, "chunk": 3, "seed": 5},
}
EQ = {
    "name": "e",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.02, "depth": 10, "cfl": 0.5},
}


def with_(base, override):
    return apply_overrides(base, [override])


@pytest.mark.parametrize(
    "base,override,pattern",
    [
        (SDE, "materal={phi: 30, delta: 15}", r"materal: unknown key; did you mean 'material'\?"),
        (SDE, "grid.sheme=euler", r"grid\.sheme: unknown key; did you mean 'scheme'\?"),
        (SDE, "material.phi=thirty", r"material\.phi = 'thirty': .*number"),
        (SDE, "material.phi=95", r"material\.phi = 95: .*less than 90"),
        (SDE, "material.phi=0", r"material\.phi = 0: .*greater than 0"),
        (SDE, "material.delta=-1", r"material\.delta = -1: .*greater than or equal to 0"),
        (SDE, "material.state=loose", r"material\.state = 'loose': .*'passive' or 'active'"),
        (SDE, "effects.friction_noise.eps=-0.1", r"effects\.friction_noise\.eps = -0\.1"),
        (SDE, "ensemble.realizations=0", r"ensemble\.realizations = 0: .*greater than or equal"),
        (SDE, "grid.depth=0", r"grid\.depth = 0: .*greater than 0"),
        (SDE, "grid.dy=0.03", r"grid\.dy = 0\.03: must divide grid\.depth = 1\.0"),
        (SDE, "grid.scheme=rk4", r"grid\.scheme = 'rk4': .*'euler' or 'milstein'"),
        (SDE, "model=janssen_sde", r"model = 'janssen_sde': must be one of .*did you mean"),
        (SDE, "name=../evil", r"name = '\.\./evil': .*pattern"),
        (SDE, "output.y=[0.5, 2.0]", r"output\.y = \[0\.5, 2\.0\]: depths must lie in"),
        (
            SDE,
            "effects.internal_friction={zeta: 0.1}",
            r"effects\.internal_friction: not an effect of model 'janssen-sde' "
            r"\(it belongs to model 'equilibrium'\)",
        ),
        (
            EQ,
            "effects.friction_noise={eps: 0.1}",
            r"effects\.friction_noise: not an effect of model 'equilibrium'",
        ),
        (EQ, "grid.cfl=0.6", r"grid\.cfl = 0\.6: .*less than or equal to 0\.5"),
        (EQ, "grid.dx=0.03", r"grid\.dx = 0\.03: must divide the bin width"),
        (EQ, "wall=sticky", r"wall = 'sticky': .*'coulomb', 'paper' or 'periodic'"),
        (
            EQ,
            "effects.internal_friction.zeta=5",
            r"effects\.internal_friction\.zeta = 5\.0: phi\*\(1 \+ zeta/2\) = 105 "
            r"must stay below 90",
        ),
        (
            SDE,
            "sweep.zeta=[0.1]",
            r"sweep\.zeta: not a sweep axis of model 'janssen-sde'; allowed: phi, delta, "
            r"eps, ell",
        ),
        (EQ, "sweep.eps=[0.1]", r"sweep\.eps: not a sweep axis of model 'equilibrium'"),
    ],
)
def test_bad_scenes_are_refused_with_one_line_naming_key_value_and_rule(base, override, pattern):
    with pytest.raises(SceneError, match=pattern) as info:
        validate(with_(base, override))
    assert "\n" not in str(info.value)


def test_a_valid_scene_is_frozen_and_typed():
    scene = validate(SDE)
    assert scene.material.phi == 30.0 and scene.grid.scheme == "euler"
    with pytest.raises(Exception, match="frozen"):
        scene.material.phi = 20  # type: ignore[misc]


def test_effects_with_zero_strength_are_not_random():
    assert random_effects(validate(SDE)) == ["friction_noise"]
    assert random_effects(validate(with_(SDE, "effects.friction_noise.eps=0"))) == []


def test_sweeps_expand_to_one_validated_scene_per_combination():
    raw = with_(with_(SDE, "sweep.phi=[20, 30]"), "sweep.eps=[0.1, 0.2, 0.3]")
    points = sweep_points(validate(raw))
    assert len(points) == 6
    assert {(p.material.phi, p.effects.friction_noise.eps) for p in points} == {
        (phi, eps) for phi in (20.0, 30.0) for eps in (0.1, 0.2, 0.3)
    }
    assert len({p.name for p in points}) == 6


def test_yaml_is_read_with_a_safe_loader(tmp_path):
    evil = tmp_path / "evil.yaml"
    evil.write_text("name: !!python/object/apply:os.system ['echo pwned > /tmp/pwned']\n")
    with pytest.raises(SceneError, match="not valid YAML"):
        load_scene(evil)


def write(tmp_path: Path, raw: dict) -> Path:
    p = tmp_path / "scene.yaml"
    p.write_text(yaml.safe_dump(raw))
    return p


def test_cli_refuses_bad_scene_with_status_2_and_writes_nothing(tmp_path, capsys):
    scene = write(tmp_path, with_(SDE, "material.phi=95"))
    out = tmp_path / "out.nc"
    assert main(["run", str(scene), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("binstress: error: material.phi = 95")
    assert len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == [scene]


def test_cli_set_overrides_are_validated_too(tmp_path, capsys):
    scene = write(tmp_path, SDE)
    assert main(["validate", str(scene), "--set", "grid.dy=0.3"]) == 2
    assert "grid.dy = 0.3" in capsys.readouterr().err
    assert main(["validate", str(scene), "--set", "material.phi=20"]) == 0


def test_equilibrium_delta_beyond_the_wall_bound_is_refused_with_the_bound_and_alternatives():
    with pytest.raises(SceneError, match=r"delta must be below 19\.10660535 degrees.*wall: paper"):
        validate(with_(EQ, "material.delta=19.2"))
    validate(with_(EQ, "material.delta=19.0"))
    validate(with_(with_(EQ, "material.delta=19.2"), "wall=paper"))


def test_the_wall_friction_field_of_a_periodic_bin_is_refused():
    periodic = with_(EQ, "wall=periodic")
    with pytest.raises(SceneError, match=r"'delta_field' .* wall = 'periodic' has none"):
        validate(with_(periodic, "output.fields=[sigma_yy,delta_field]"))
    validate(with_(periodic, "output.fields=[sigma_yy,phi_field]"))


def test_a_given_dy_above_the_stable_limit_is_refused():
    with pytest.raises(SceneError, match=r"grid\.dy = 0\.01: above the stable limit"):
        validate(with_(EQ, "grid.dy=0.01"))


def test_deterministic_scene_runs_one_realization_and_says_so(tmp_path, capsys):
    import xarray as xr

    raw = with_(SDE, "effects={}")
    out = tmp_path / "det.nc"
    assert main(["run", str(write(tmp_path, raw)), "-o", str(out)]) == 0
    assert "running 1 realization" in capsys.readouterr().err
    with xr.open_dataset(out) as ds:
        assert ds.sizes["realization"] == 1
