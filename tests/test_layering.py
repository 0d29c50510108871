"""The package's architecture, as a specification: imports run one way, scenes load without
the kernels, and there are no import cycles."""

import re
import subprocess
import sys
from pathlib import Path

from pipeline import sources

ROOT = Path(__file__).resolve().parents[1]

PHYSICS = [
    m
    for m in sources.modules()
    if m == "pipeline.streams"
    or m.startswith(
        ("pipeline.equilibrium.", "pipeline.janssen.", "pipeline.qmodel.", "pipeline.hopper.")
    )
]
ORCHESTRATION = ("runs", "ensemble", "store", "cli", "models", "provenance", "products")
ORCHESTRATION += ("figures", "studies", "scene")


def fresh_python(code: str) -> str:
    """What ``code`` prints in a new interpreter (so sys.modules starts empty)."""
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    )
    return res.stdout.strip()


def test_the_physics_modules_import_nothing_from_orchestration():
    assert len(PHYSICS) >= 8
    for m in PHYSICS:
        bad = [n for n in sources.imports(m) if n.split(".")[1:2] in [[o] for o in ORCHESTRATION]]
        assert not bad, f"{m} imports {bad}"


def test_the_package_has_no_import_cycles():
    assert sources.cycles() == []


def test_the_cycle_walker_finds_a_cycle_when_there_is_one(monkeypatch):
    fake = {
        "pipeline.a": {"pipeline.b"},
        "pipeline.b": {"pipeline.c"},
        "pipeline.c": {"pipeline.a"},
    }
    monkeypatch.setattr(sources, "modules", lambda: sorted(fake))
    monkeypatch.setattr(sources, "imports", lambda m: frozenset(fake[m]))
    assert sources.cycles() == [["pipeline.a", "pipeline.b", "pipeline.c", "pipeline.a"]]


def test_validating_an_equilibrium_scene_does_not_import_numba():
    code = (
        "import sys\n"
        "from pipeline.scene import load_scene\n"
        "s = load_scene('params/scenes/fig7.yaml')\n"
        "assert s.model == 'equilibrium'\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'xarray', 'dask')))\n"
    )
    assert fresh_python(code) == "[]"


def test_an_inadmissible_scene_is_still_refused_without_the_kernel():
    code = (
        "import sys\n"
        "from pipeline.scene import load_scene\n"
        "from pipeline.errors import SceneError\n"
        "try:\n"
        "    load_scene('params/scenes/fig7.yaml', ['wall=coulomb', 'material.delta=25'])\n"
        "except SceneError as e:\n"
        "    print('refused:', e)\n"
        "assert 'numba' not in sys.modules\n"
    )
    out = fresh_python(code)
    assert out.startswith("refused:") and "delta" in out


def test_a_rule_depends_on_the_modules_it_runs_and_not_on_others():
    study = sources.files("pipeline.studies.sde_accuracy")
    names = {Path(f).relative_to(ROOT / "pipeline").as_posix() for f in study}
    assert {
        "janssen/sde.py",
        "streams.py",
        "janssen/closed_forms.py",
        "studies/sde_accuracy.py",
    } <= names
    assert "scene.py" not in names and "equilibrium/kernel.py" not in names


def test_every_model_offers_the_same_interface():
    from pipeline.models.base import Model
    from pipeline.models.registry import SPECS, models
    from pipeline.models.spec import ModelSpec
    from pipeline.scene import MODELS as SCENE_MODELS

    assert set(SPECS) == set(SCENE_MODELS) and len(SPECS) >= 4
    for name, model in models().items():
        spec = SPECS[name]
        assert isinstance(spec, ModelSpec) and spec.name == name
        assert isinstance(model, Model) and model.name == name
        assert spec.scene.model_fields["model"].annotation.__args__ == (name,)
        assert callable(spec.check) and callable(spec.load)
        assert spec.fields or not model.simulates  # closed forms keep no realizations
        assert set(spec.sweep) <= set(
            spec.scene.model_fields["sweep"].annotation.__args__[0].model_fields
        )


def test_scene_py_names_no_model():
    from pipeline.models.registry import SPECS

    text = (ROOT / "pipeline" / "scene.py").read_text()
    for name in SPECS:
        for form in {name, name.replace("-", "_")}:
            assert not re.search(rf"\b{re.escape(form)}\b", text), f"scene.py names {form!r}"
    # and neither does the shared schema
    shared = (ROOT / "pipeline" / "schema.py").read_text()
    assert not any(re.search(rf"\b{re.escape(n)}\b", shared) for n in SPECS)


def test_no_module_outside_a_models_package_imports_its_physics():
    # a model's physics: its own package of pipeline.models and the physics package it runs
    physics = {
        "equilibrium": "pipeline.equilibrium",
        "janssen": "pipeline.janssen",
        "qmodel": "pipeline.qmodel",
    }
    allowed = {
        "pipeline.equilibrium": ("pipeline.equilibrium", "pipeline.models.equilibrium"),
        "pipeline.janssen": ("pipeline.janssen", "pipeline.models.janssen"),
        "pipeline.qmodel": ("pipeline.qmodel", "pipeline.models.qmodel"),
    }
    # the engineering loads (their scene checks the step as the janssen-sde scene does), the
    # studies and the products use the physics as libraries
    libraries = ("pipeline.loads", "pipeline.silo", "pipeline.studies", "pipeline.products")
    for m in sources.modules():
        for pkg in physics.values():
            if m.startswith(allowed[pkg]) or m.startswith(libraries):
                continue
            bad = [n for n in sources.imports(m) if n == pkg or n.startswith(pkg + ".")]
            assert not bad, f"{m} imports {bad}"


def test_no_jitted_function_takes_more_than_twelve_parameters():
    # the kernels' arrays travel in named bundles (pipeline.equilibrium.kernel: Setup,
    # Outputs, WallState, FieldState, EdgeWork); a long positional list is where a swapped
    # argument hides
    import importlib
    import inspect

    from numba.core.registry import CPUDispatcher

    from pipeline.inner import REGISTERED

    seen = 0
    for name in sources.modules():
        module = importlib.import_module(name)
        for f in vars(module).values():
            if isinstance(f, CPUDispatcher) and f.py_func.__module__ == name:
                f = f.py_func
            elif not (any(f is g for g in REGISTERED) and f.__module__ == name):
                continue
            seen += 1
            n = len(inspect.signature(f).parameters)
            assert n <= 12, f"{name}.{f.__name__} takes {n} parameters"
    assert seen > 40


def test_an_inner_function_is_called_from_python_through_its_entry_only():
    # an inner function (pipeline.inner) has no Python entry of its own: entry() compiles
    # one with the function's registered options; anything else is refused by name
    import numba
    import pytest

    from pipeline.equilibrium import fields, noise
    from pipeline.inner import REGISTERED, entry

    assert noise.fill_uniform in REGISTERED and not isinstance(
        noise.fill_uniform, numba.core.registry.CPUDispatcher
    )
    assert isinstance(entry(fields.read), numba.core.registry.CPUDispatcher)
    assert entry(fields.read) is entry(fields.read)
    with pytest.raises(ValueError, match="centered_cdf_array is not an inner function"):
        entry(fields.centered_cdf_array)
