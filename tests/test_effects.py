"""The equilibrium random effects are one table (pipeline.equilibrium.effects): the scene, the
problem, the kernel's correlation view, the labelling and the products all read it."""

import typing

from pipeline.equilibrium import kernel, solver
from pipeline.equilibrium.effects import EFFECTS, OUTPUTS
from pipeline.equilibrium.problem import build_problem
from pipeline.janssen.sde import STREAM_DENSITY_NOISE, STREAM_FRICTION_NOISE
from pipeline.models.equilibrium.scene import EquilibriumEffects, EquilibriumOutput
from pipeline.models.registry import SPECS
from pipeline.point import resolve
from pipeline.products import _FIELDS
from pipeline.runs import run
from pipeline.scene import validate


def test_the_scene_lists_exactly_the_tables_effects_and_outputs():
    assert list(EquilibriumEffects.model_fields) == [e.name for e in EFFECTS]
    (literal,) = typing.get_args(EquilibriumOutput.model_fields["fields"].annotation)[:1]
    assert set(OUTPUTS) <= set(typing.get_args(literal))
    assert set(OUTPUTS) <= set(SPECS["equilibrium"].fields) <= set(_FIELDS)


def test_each_effect_has_streams_of_its_own():
    streams = [s for e in EFFECTS for s in (e.stream, e.field_stream)]
    assert len(set(streams)) == len(streams)
    assert STREAM_FRICTION_NOISE != STREAM_DENSITY_NOISE


def test_the_problem_and_the_kernels_correlation_view_have_a_field_per_effect():
    kw = {f"zeta_{e.symbol}": 0.1 for e in EFFECTS}
    kw.update(ell_phi=(0.1, 0.2), ell_delta=0.3, ell_rho=(0.2, 0.05))
    p = build_problem(30, 10, **kw)
    c = solver.correlation(p)
    assert set(c._fields) == set(kernel.Correlation._fields)
    for e in EFFECTS:
        assert getattr(p, f"zeta_{e.symbol}") == 0.1 and getattr(c, e.symbol) is True


def test_a_result_labels_every_effects_field_from_the_table():
    raw = {
        "name": "eff",
        "model": "equilibrium",
        "material": {"phi": 30, "delta": 10},
        "effects": {e.name: {"zeta": 0.1, "correlation_length": 0.2} for e in EFFECTS},
        "grid": {"dx": 0.1, "depth": 1.0},
        "ensemble": {"realizations": 2, "seed": 1},
        "output": {"fields": ["sigma_yy", *OUTPUTS]},
    }
    ds = run(resolve(validate(raw)))
    for e in EFFECTS:
        var = ds[e.output]
        assert var.attrs["units"] == e.units and var.attrs["long_name"] == e.long_name
        assert float(ds[f"zeta_{e.label}"]) == 0.1
        assert ("wall" in var.dims) == (e.acts == "walls")
        # the values spread around the nominal by at most zeta/2 (u in [-1/2, 1/2])
        nominal = {"phi": 30.0, "delta": 10.0, None: 1.0}[e.nominal]
        assert abs(var.values / nominal - 1).max() <= 0.05 + 1e-12
