"""Hashes of what the models compute, over walls, couplings, effects, layouts and precisions.

A tool for refactoring, not a test: ``python tests/support/same_numbers.py > before.json`` on one
commit, the same on another, and ``diff`` the two. Floating-point results differ between
processors (vector width, FMA contraction), so the hashes are compared on one machine, never
committed as expected values.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import sys

import numpy as np

from pipeline.point import resolve
from pipeline.runs import run, run_all
from pipeline.scene import validate

EQ_EFFECTS = {
    "none": {},
    "friction": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "density": {"density": {"zeta": 0.2}},
    "fields": {
        "internal_friction": {"zeta": 0.1, "correlation_length": 0.1},
        "wall_friction": {"zeta": 0.1, "correlation_length": 0.2},
        "density": {"zeta": 0.1, "correlation_length": {"x": 0.2, "y": 0.05}},
    },
}
FIELDS = ["sigma_xx", "sigma_xy", "sigma_yy"]


def digest(ds) -> dict[str, str]:
    out = {}
    for name in sorted(ds.data_vars):
        a = np.ascontiguousarray(ds[name].values)
        out[name] = hashlib.sha256(a.tobytes()).hexdigest()[:16]
    for name in sorted(ds.coords):
        c = ds[name]
        out[f"coord:{name}"] = (
            f"{c.dims} "
            + hashlib.sha256(np.ascontiguousarray(c.values).tobytes()).hexdigest()[:16]
            + f" {sorted(c.attrs.items())}"
        )
    for name in ("cap_events",):
        if name in ds.attrs:
            out[f"attr:{name}"] = str(ds.attrs[name])
    return out


def equilibrium_cases(geometry: str = "plane"):
    """Every wall, coupling, effect set, layout and precision of the plane bin, or of the
    round one (``axisymmetric``: its wall is one ring, so periodic is not among them)."""
    plane = geometry == "plane"
    walls = ["coulomb", "paper"] + (["periodic"] if plane else [])
    couplings = ["coefficient", "conservative"]
    for wall, coupling, (ename, eff), n, precision in itertools.product(
        walls, couplings, EQ_EFFECTS.items(), (3, 40), ("float64", "float32")
    ):
        if ename == "none" and n > 3:
            continue
        fields = [*FIELDS]
        if ename == "fields":
            fields += ["phi_field", "rho_field"] + ([] if wall == "periodic" else ["delta_field"])
        scene = {
            "name": f"{'eq' if plane else 'round'}_{wall}_{coupling}_{ename}_{n}_{precision}",
            "model": "equilibrium",
            **({} if plane else {"geometry": geometry}),
            "material": {"phi": 30, "delta": 12},
            "effects": eff,
            "grid": {"dx": 0.05, "depth": 4.0, "precision": precision},
            "wall": wall,
            "coupling": coupling,
            "ensemble": {"realizations": n, "seed": 11},  # 3: node layout, 40: realizations
            "output": {"fields": fields, "x": "all", "y_every": 3},
        }
        yield scene


def janssen_cases():
    for scheme, precision, eff in itertools.product(
        ("euler", "milstein"),
        ("float64", "float32"),
        (
            {"friction_noise": {"eps": 0.3}},
            {"density_noise": {"eps": 0.3}},
            {"friction_noise": {"eps": 0.2}, "density_noise": {"eps": 0.1}},
        ),
    ):
        yield {
            "name": f"sde_{scheme}_{precision}_{'_'.join(eff)}",
            "model": "janssen-sde",
            "material": {"phi": 30, "delta": 15},
            "effects": eff,
            "grid": {"depth": 3, "dy": 0.01, "scheme": scheme, "precision": precision},
            "ensemble": {"realizations": 300, "chunk": 128, "seed": 3},
        }
    for precision in ("float64", "float32"):
        yield {
            "name": f"ou_{precision}",
            "model": "janssen-sde",
            "material": {"phi": 30, "delta": 15},
            "effects": {
                "friction_noise": {"eps": 0.3, "correlation_length": 0.2},
                "density_noise": {"eps": 0.1, "correlation_length": 0.5},
            },
            "grid": {"depth": 3, "dy": 0.01, "precision": precision},
            "ensemble": {"realizations": 300, "chunk": 128, "seed": 3},
        }
    yield {
        "name": "closed",
        "model": "janssen",
        "material": {"phi": 30, "delta": 15},
        "effects": {"friction_noise": {"eps": 0.3}, "density_noise": {"eps": 0.1}},
        "grid": {"depth": 5, "dy": 0.01},
    }


def sweep_cases():
    yield {
        "name": "sweep_eq",
        "model": "equilibrium",
        "material": {"phi": 30, "delta": 12},
        "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
        "grid": {"dx": 0.1, "depth": 2.0, "dy": 0.005},
        "ensemble": {"realizations": 8, "seed": 2},
        "output": {"fields": ["sigma_yy"], "x": [0.0], "y_every": 4},
        "sweep": {"zeta": [0.05, 0.1]},
    }
    yield {
        "name": "sweep_eq_ell",
        "model": "equilibrium",
        "material": {"phi": 30, "delta": 12},
        "effects": {"internal_friction": {"zeta": 0.1, "correlation_length": 0.2}},
        "grid": {"dx": 0.1, "depth": 2.0},
        "ensemble": {"realizations": 8, "seed": 2},
        "output": {"fields": ["sigma_yy"], "x": [0.0], "y_every": 4},
        "sweep": {"ell": [0.1, 0.3]},
    }
    yield {
        "name": "sweep_sde",
        "model": "janssen-sde",
        "material": {"phi": 30, "delta": 15},
        "effects": {"friction_noise": {"eps": 0.3, "correlation_length": 0.2}},
        "grid": {"depth": 2, "dy": 0.01},
        "ensemble": {"realizations": 50, "seed": 3},
        "sweep": {"eps": [0.1, 0.2], "ell": [0.1, 0.5]},
    }
    yield {
        "name": "sweep_janssen",
        "model": "janssen",
        "material": {"phi": 30, "delta": 15},
        "effects": {"friction_noise": {"eps": 0.3}},
        "grid": {"depth": 2, "dy": 0.01},
        "sweep": {"phi": [20, 30], "eps": [0.1, 0.2]},
    }


def main() -> None:
    out = {}
    for raw in itertools.chain(
        equilibrium_cases(), equilibrium_cases("axisymmetric"), janssen_cases()
    ):
        out[raw["name"]] = digest(run(resolve(validate(raw))))
        print(raw["name"], file=sys.stderr)
    for raw in sweep_cases():
        out[raw["name"]] = digest(run_all(validate(raw)))
        print(raw["name"], file=sys.stderr)
    json.dump(out, sys.stdout, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
