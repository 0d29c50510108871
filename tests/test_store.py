"""Result files explain themselves, open with plain xarray, and are never left half written."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr

from pipeline.cli import main
from pipeline.errors import UnsafePathError
from pipeline.point import resolve
from pipeline.runs import run, run_all
from pipeline.scene import apply_overrides, validate
from pipeline.store import safe_output_path, to_physical, write_atomic

SDE = {
    "name": "store_test",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3}, "density_noise": {"eps": 0.1}},
    "grid": {"depth": 2.0, "dy": 0.01, "scheme": "milstein"},
    "ensemble": {"realizations": 23, "chunk": 23, "seed": 9},
    "output": {"y_every": 5},
    "bin": {"width_m": 2.0, "density_kg_m3": 800.0},
}


def test_sde_result_is_labelled_and_self_describing():
    ds = run(resolve(validate(SDE)))
    assert ds.sigma_bar.dims == ("realization", "y")
    assert ds.sizes == {"realization": 23, "y": 41}
    np.testing.assert_allclose(ds.y.values, np.arange(41) * 0.05)
    # CF units: "1" with the scale named (UDUNITS cannot parse "rho g D")
    assert ds.sigma_bar.attrs["units"] == "1" and ds.sigma_bar.attrs["stress_scale"] == "rho g D"
    assert ds.y.attrs["units"] == "1" and ds.y.attrs["length_scale"] == "D"
    assert float(ds.phi) == 30 and ds.phi.attrs["units"] == "degree"
    for key in (
        "Conventions",
        "source",
        "history",
        "references",
        "scene_yaml",
        "seed",
        "random_stream_scheme",
        "binstress_version",
        "numpy_version",
        "numba_version",
    ):
        assert key in ds.attrs, key
    assert validate(__import__("yaml").safe_load(ds.attrs["scene_yaml"])) == validate(SDE)


@pytest.mark.parametrize("chunk", [1, 7, 23])
def test_realizations_are_identical_whatever_the_chunking(chunk):
    whole = run(resolve(validate(SDE)))
    other = run(resolve(validate(apply_overrides(SDE, [f"ensemble.chunk={chunk}"]))))
    xr.testing.assert_identical(whole.sigma_bar, other.sigma_bar)


def test_realizations_are_identical_whatever_the_outputs_kept():
    every = run(resolve(validate(apply_overrides(SDE, ["output.y_every=1"]))))
    listed = run(resolve(validate(apply_overrides(SDE, ["output.y=[0.5, 1.7]"]))))
    xr.testing.assert_identical(
        every.sigma_bar.sel(y=[0.5, 1.7], method="nearest").drop_vars("y"),
        listed.sigma_bar.drop_vars("y"),
    )


def test_file_round_trips_and_opens_in_an_interpreter_that_never_imports_binstress(tmp_path):
    ds = run(resolve(validate(SDE)))
    path = write_atomic(ds, tmp_path / "r.nc")
    assert [p.name for p in tmp_path.iterdir()] == ["r.nc"]
    with xr.open_dataset(path) as back:
        xr.testing.assert_identical(back.load(), ds)
    code = textwrap.dedent(f"""
        import sys, xarray as xr
        ds = xr.open_dataset({str(path)!r})
        assert ds.sigma_bar.dims == ("realization", "y")
        assert ds.attrs["seed"] == "9"
        assert "binstress" not in sys.modules and "pipeline" not in sys.modules
        print(float(ds.sigma_bar.mean()))
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert float(res.stdout) == pytest.approx(float(ds.sigma_bar.mean()), rel=1e-15)


def test_a_failed_write_leaves_no_file(tmp_path, monkeypatch):
    ds = run(resolve(validate(SDE)))

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", boom)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(ds, tmp_path / "r.nc")
    assert list(tmp_path.iterdir()) == []


def test_results_convert_to_si_units_with_the_recorded_scale():
    ds = run(resolve(validate(SDE)))
    si = to_physical(ds)
    scale = 800.0 * 9.81 * 2.0
    assert si.attrs["stress_scale_Pa"] == pytest.approx(scale)
    np.testing.assert_allclose(si.sigma_bar, ds.sigma_bar * scale)
    np.testing.assert_allclose(si.y, ds.y * 2.0)
    assert si.sigma_bar.attrs["units"] == "Pa" and si.y.attrs["units"] == "m"


def test_paths_that_escape_the_output_folder_are_refused(tmp_path):
    assert safe_output_path("a/b.nc", root=tmp_path) == tmp_path.resolve() / "a" / "b.nc"
    for bad in ("../x.nc", "/etc/passwd", "a/../../x.nc"):
        with pytest.raises(UnsafePathError, match="escapes the output folder"):
            safe_output_path(bad, root=tmp_path)


def test_sweep_is_one_dataset_with_the_swept_axes_as_dimensions():
    raw = apply_overrides(
        SDE, ["sweep.phi=[20, 30]", "sweep.delta=[10, 15]", "effects={friction_noise: {eps: 0.2}}"]
    )
    ds = run_all(validate(raw))
    assert set(ds.sigma_bar.dims) == {"phi", "delta", "realization", "y"}
    one = run(
        resolve(
            validate(apply_overrides(raw, ["sweep=null", "material.phi=20", "material.delta=15"]))
        )
    )
    np.testing.assert_array_equal(ds.sigma_bar.sel(phi=20, delta=15).values, one.sigma_bar.values)


def test_cli_run_and_show(tmp_path, capsys):
    scene = tmp_path / "s.yaml"
    scene.write_text(__import__("yaml").safe_dump(SDE))
    out = tmp_path / "o.nc"
    assert main(["run", str(scene), "-o", str(out)]) == 0
    assert main(["show", str(out)]) == 0
    text = capsys.readouterr().out
    assert "sigma_bar('realization', 'y')" in text and "seed 9" in text
    assert main(["show", str(tmp_path / "missing.nc")]) == 2
