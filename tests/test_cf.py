"""Every kind of result file passes the IOOS compliance checker's CF 1.11 suite with no errors
(its high-priority findings), so that tools beyond xarray read the units and coordinates."""

import json
from pathlib import Path

import pytest
import xarray as xr

from pipeline.cli import main

cc = pytest.importorskip("compliance_checker.runner")
SCENES = Path(__file__).resolve().parents[1] / "params" / "scenes"
BENCH = Path(__file__).resolve().parents[1] / "data" / "benchmarks"


def cf_errors(path: Path, tmp: Path) -> list[str]:
    cc.CheckSuite.load_all_available_checkers()
    report = tmp / (path.name + ".json")
    cc.ComplianceChecker.run_checker(
        str(path), ["cf:1.11"], 0, "normal", output_filename=str(report), output_format="json"
    )
    result = next(iter(json.loads(report.read_text()).values()))
    return [m for item in result["high_priorities"] for m in item["msgs"]]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cf")
    few = ["--set", "ensemble.realizations=4"]
    made = {}
    for kind, scene, extra in (
        ("janssen", "janssen_moments", []),
        ("janssen-sde", "janssen_friction", few),
        ("equilibrium", "fluct", [*few, "--set", "grid.depth=2"]),
        ("sweep", "janssen_moments", ["--set", "sweep={phi: [25, 30]}"]),
    ):
        out = d / f"{kind}.nc"
        assert main(["run", str(SCENES / f"{scene}.yaml"), "-o", str(out), *extra]) == 0
        made[kind] = out
    made["moments"] = d / "moments.nc"
    assert main(["reduce", "moments", str(made["janssen-sde"]), "-o", str(made["moments"])]) == 0
    deep = d / "deep.nc"  # the saturation window 20 < y < 50 on a coarse grid
    args = [*few, "--set", "grid.depth=50", "--set", "grid.dx=0.125"]
    assert main(["run", str(SCENES / "fluct.yaml"), "-o", str(deep), *args]) == 0
    for product in ("profiles", "spectrum", "histogram", "saturation"):
        made[product] = d / f"{product}.nc"
        assert main(["reduce", product, str(deep), "-o", str(made[product])]) == 0
    made["loads"] = d / "loads.nc"
    args = ["loads", str(SCENES / "wheat_stochastic.yaml"), "-o", str(made["loads"])]
    assert main([*args, "--set", "ensemble.realizations=50"]) == 0
    made["hopper"] = d / "hopper.nc"
    args = ["hopper", str(SCENES / "coal_hopper.yaml"), "-o", str(made["hopper"])]
    assert main([*args, "--set", "random.realizations=1000", "--set", "hopper.height_m=2"]) == 0
    return d, made


@pytest.mark.parametrize(
    "kind",
    [
        "janssen",
        "janssen-sde",
        "equilibrium",
        "sweep",
        "moments",
        "profiles",
        "spectrum",
        "histogram",
        "saturation",
        "loads",
        "hopper",
    ],
)
def test_result_files_pass_cf_1_11(files, kind):
    d, made = files
    assert cf_errors(made[kind], d) == []


@pytest.mark.parametrize("name", sorted(p.name for p in BENCH.glob("*.nc")))
def test_committed_study_files_pass_cf_1_11(name, tmp_path):
    assert cf_errors(BENCH / name, tmp_path) == []


def test_non_dimensional_units_are_1_with_the_scale_named(files):
    _, made = files
    with xr.open_dataset(made["equilibrium"]) as ds:
        v = ds.sigma_yy
        assert v.attrs["units"] == "1" and v.attrs["stress_scale"] == "rho g D"
        assert "rho g D" in v.attrs["long_name"]
        assert ds.y.attrs["units"] == "1" and ds.y.attrs["length_scale"] == "D"
        assert "_FillValue" not in ds.x.encoding or ds.x.encoding["_FillValue"] is None


def test_to_physical_reads_the_named_scale(tmp_path):
    from pipeline.store import open_result, to_physical

    out = tmp_path / "phys.nc"
    args = ["run", str(SCENES / "fluct.yaml"), "-o", str(out), "--set", "ensemble.realizations=2"]
    args += ["--set", "grid.depth=1", "--set", "bin={width_m: 3, density_kg_m3: 800}"]
    assert main(args) == 0
    with open_result(out) as ds:
        phys = to_physical(ds.load())
    assert phys.sigma_yy.attrs["units"] == "Pa" and phys.y.attrs["units"] == "m"
    assert "stress_scale" not in phys.sigma_yy.attrs
    scale = 800 * 9.81 * 3
    ratio = float(phys.sigma_yy.isel(y=-1, x=0, realization=0)) / float(
        ds.sigma_yy.isel(y=-1, x=0, realization=0)
    )
    assert ratio == pytest.approx(scale)
