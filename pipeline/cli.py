"""The ``binstress`` command: validate, run, show, reduce, plot, study.

Exit status 0 on success, 2 for a scene or argument that is refused (one line on stderr
naming the key, the value and what is allowed), 1 for a failure during the run.
"""

from __future__ import annotations

import argparse
import errno
import os
import signal
import sys
import threading
import warnings
from pathlib import Path

from . import __version__
from .errors import LockedError, NonFiniteError, SceneError, SchedulerError
from .reductions import REDUCTIONS

DEFAULT_RUNS = Path("data") / "runs"
# figure name -> (function, number of inputs; None: any, with --label per input; "many": any,
# unlabelled, handed over as one list)
FIGURES = {
    "janssen-moments": ("janssen_moments", 2),
    "work-precision": ("work_precision", 1),
    "noise-grid": ("noise_grid", 1),
    "field-grid": ("field_grid_studies", "many"),
    "field-beyond": ("field_beyond", 1),
    "round-bins": ("round_bins", 1),
    "loads": ("loads", 1),
    "hopper-charts": ("hopper_charts", 1),
    "sde-accuracy": ("sde_accuracy", 1),
    "profiles": ("depth_profiles", None),
    "centerlines": ("depth_profiles", None),
    "cross-sections": ("cross_sections", None),
    "fluctuations": ("fluctuations", None),
    "spectra": ("spectra", None),
    "histogram": ("histogram", None),
    "qmodel-distribution": ("qmodel_distribution", 1),
    "contrast": ("distribution_contrast", None),
    "short-bin": ("short_bin", None),
}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="binstress", description="Loads and load fluctuations in bins of granular material."
    )
    p.add_argument("--version", action="version", version=f"binstress {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a scene and write its result to NetCDF")
    run.add_argument("scene", help="scene YAML file")
    run.add_argument("-o", "--output", help="result file (default data/runs/<name>.nc)")
    run.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scene key, e.g. --set material.phi=20 (repeatable)",
    )
    run.add_argument("--float32", action="store_true", help="store stresses as float32")
    run.add_argument(
        "--force", action="store_true", help="replace an output file that binstress did not write"
    )
    run.add_argument(
        "--compress",
        type=int,
        default=0,
        metavar="LEVEL",
        help="zlib level 1-9 of the result (default 0, uncompressed: zlib saves about a "
        "quarter on float64 stresses at 8x the write time)",
    )
    run.add_argument(
        "--allow-large",
        action="store_true",
        help="lift the soft limits (1e7 depth steps per realization, 1e13 cell updates, "
        "50 GB of output); free disk and memory are checked still",
    )
    run.add_argument(
        "--threads",
        type=int,
        metavar="N",
        help="threads of the default (threaded) scheduler; default: all cores",
    )
    run.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="run chunks on a local dask.distributed cluster of N processes",
    )
    run.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run chunks on the Dask cluster at ADDRESS (or DASK_SCHEDULER_ADDRESS)",
    )
    run.add_argument(
        "--shards",
        action="store_true",
        help="keep the per-chunk shard folder OUT.shards as the result "
        "(open with xarray.open_mfdataset) instead of one combined file",
    )

    val = sub.add_parser("validate", help="check a scene without running it")
    val.add_argument("scene")
    val.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")

    warm = sub.add_parser(
        "warm",
        help="compile the kernels into the cache ahead of the first run (images, CI)",
        description="Compiles the kernels a run of each named model compiles by default "
        "(float64; the plane bin's two layouts and the round bin; white and correlated "
        "noise) into numba's cache, by running small scenes; with --all, float32 and "
        "correlated fields too. Compiles nothing that the cache holds already.",
    )
    warm.add_argument("models", nargs="*", metavar="MODEL", help="default: every model")
    warm.add_argument("--all", dest="every", action="store_true", help="every variant")

    loads = sub.add_parser(
        "loads",
        help="silo design loads (EN 1991-4) of a scene with silo and bulk, in kPa",
        description="Prints every load case and part of EN 1991-4 (filling, discharge, "
        "patches, the vertical wall force, hopper or flat bottom) with the classification and "
        "the limitations, and writes them (and, for model janssen-sde, the stochastic loads "
        "beside them) to NetCDF.",
    )
    loads.add_argument("scene", help="scene YAML file with silo and bulk sections")
    loads.add_argument("-o", "--output", help="NetCDF file (default data/runs/NAME.loads.nc)")
    loads.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    loads.add_argument(
        "--csv", metavar="DIR", help="also write each table as DIR/NAME.csv, at every depth"
    )
    loads.add_argument(
        "--report", metavar="FILE.html", help="also write the calculation report (HTML)"
    )
    loads.add_argument(
        "--force", action="store_true", help="replace an output file that binstress did not write"
    )

    hop = sub.add_parser(
        "hopper",
        help="a hopper by Jenike's method: mass or funnel flow, arching, ratholes, their odds",
        description="Prints the mass-flow limit theta_c, the flow factor, the minimum outlet "
        "and the critical rathole of a hopper scene (and, with random wall friction, "
        "P(funnel flow), P(arching) and the margin a target needs), beside EN 1991-4's "
        "steep/shallow call, and writes them to NetCDF.",
    )
    hop.add_argument("scene", help="scene YAML file with hopper and bulk sections")
    hop.add_argument("-o", "--output", help="NetCDF file (default data/runs/NAME.hopper.nc)")
    hop.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    hop.add_argument("--csv", metavar="DIR", help="also write each table as DIR/NAME.csv")
    hop.add_argument("--report", metavar="FILE.html", help="also write the report (HTML)")
    hop.add_argument(
        "--force", action="store_true", help="replace an output file that binstress did not write"
    )

    exp = sub.add_parser(
        "export",
        help="write a Zarr store (run -o OUT.zarr) as one NetCDF file, to archive or share",
    )
    exp.add_argument("store", help="a finished store, OUT.zarr")
    exp.add_argument("-o", "--output", required=True, help="NetCDF file (.nc)")
    exp.add_argument("--compress", type=int, default=0, metavar="LEVEL", help="zlib level 0-9")
    exp.add_argument("--force", action="store_true", help="replace a file binstress did not write")

    show = sub.add_parser("show", help="print a summary of a result file")
    show.add_argument("file")

    red = sub.add_parser("reduce", help="reduce a result file to a product")
    red.add_argument("product", choices=sorted(REDUCTIONS), help="which product")
    red.add_argument("file", help="result file")
    red.add_argument("-o", "--output", required=True, help="product file (.nc)")
    red.add_argument(
        "--force", action="store_true", help="replace an output file that binstress did not write"
    )

    study = sub.add_parser(
        "study",
        help="run a study (accuracy, cost, the paper's claims) or print the docs' tables",
        description="Arguments after NAME go to the study: binstress study NAME --help.",
    )
    study.add_argument("name", help="work-precision, noise-grid, sde-accuracy, ensemble-cost, ...")
    study.add_argument("args", nargs=argparse.REMAINDER, help="the study's own arguments")

    plot = sub.add_parser("plot", help="draw a figure from product files")
    plot.add_argument("figure", choices=sorted(FIGURES), help="which figure")
    plot.add_argument("inputs", nargs="+", help="product files, in the order the figure takes")
    plot.add_argument("-o", "--output", required=True, help="figure path (.png and .pdf)")
    plot.add_argument(
        "--label",
        action="append",
        default=[],
        help="one per input, 'panel: curve' to group curves into panels",
    )
    plot.add_argument("--title", default="", help="figure title")
    return p


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    return f"binstress: warning: {message}\n"


def _fail(message: str, status: int = 2) -> int:
    print(f"binstress: error: {message}", file=sys.stderr)
    return status


def _progress_bar(total: int):
    from tqdm import tqdm

    return tqdm(total=total, unit="real", disable=not sys.stderr.isatty(), file=sys.stderr)


def _disarming(update):
    """``update``, and on its first call (a block finished) an interrupt becomes the
    exception the run handles (pipeline.interrupts)."""
    state = {"armed": True}

    def call(n: int) -> None:
        if state["armed"]:
            from .interrupts import disarm

            disarm()
            state["armed"] = False
        update(n)

    return call


def _cmd_run(args: argparse.Namespace, interrupt_armed: bool = False) -> int:
    from .compiling import announced
    from .models.registry import spec_of
    from .point import resolve_points
    from .runs import run_all, total_realizations
    from .scene import load_scene
    from .store import (
        check_output_path,
        clean_stale_temps,
        output_lock,
        safe_output_path,
        write_atomic,
    )

    cores = _cores()
    for flag in ("threads", "workers"):
        n = getattr(args, flag)
        if n is not None and n < 1:
            return _fail(f"--{flag} = {n}: must be at least 1")
        if n is not None and n > cores:
            return _fail(
                f"--{flag} = {n}: more than the {cores} cores this machine gives the run; "
                f"give at most {cores} (a larger cluster: --scheduler ADDRESS)"
            )
    if args.scheduler is not None and not args.scheduler.strip():
        return _fail("--scheduler = '': give a scheduler address such as tcp://host:8786")
    env = os.environ.get("DASK_SCHEDULER_ADDRESS")
    if args.scheduler is None and env is not None and not env.strip():
        return _fail(
            "DASK_SCHEDULER_ADDRESS = '': set but empty; unset it, or give a scheduler address "
            "such as tcp://host:8786"
        )
    if args.scheduler is not None and args.workers is not None:
        return _fail("--workers and --scheduler: give one (local processes, or a cluster)")
    if not 0 <= args.compress <= 9:
        return _fail(f"--compress = {args.compress}: must be a zlib level from 0 (none) to 9")
    scene = load_scene(args.scene, args.overrides)
    if args.output is not None:
        out = Path(args.output)
    else:
        out = safe_output_path(f"{scene.name}.nc", root=DEFAULT_RUNS)
    # before any work: nothing is made for a path we cannot or must not write
    out = check_output_path(out, inputs=(args.scene,), force=args.force, allow_store=True)
    store = out.suffix == ".zarr"
    if store and args.shards:
        return _fail(f"--shards with --output = {str(out)!r}: a store's blocks are its own "
                     "resume record (give OUT.nc for shards)")  # fmt: skip
    if store and getattr(getattr(scene, "output", None), "reduce", "none") == "moments":
        return _fail(f"--output = {str(out)!r}: a moments-only run is a few numbers; write it "
                     "to a .nc file (a store is for ensembles of fields)")  # fmt: skip
    from .limits import check

    points = resolve_points(scene)  # each point's problem and chunk, once
    e = check(
        points,
        out,
        float32=args.float32,
        allow_large=args.allow_large,
        keep_shards=args.shards or store,  # a store is written once, as kept shards are
    )
    if len(points) > 1:
        print(f"binstress: note: a sweep of {len(points)} points: {_cost(e, points)}",
              file=sys.stderr)  # fmt: skip
    for point in points:
        if point.note:
            print(f"binstress: note: {point.note}", file=sys.stderr)
    chunked = any(p.simulates for p in points)
    with (
        output_lock(out),
        _progress_bar(total_realizations(points)) as bar,
        announced(
            scene.model,
            spec_of(scene).compile_seconds,
            lambda line: bar.write(line, file=sys.stderr),
        ),
    ):
        clean_stale_temps(out)
        progress = _disarming(bar.update) if interrupt_armed else bar.update
        try:
            if chunked:
                from .ensemble import run_ensemble, run_sweep

                kw = dict(
                    workers=args.workers,
                    scheduler=args.scheduler,
                    float32=args.float32,
                    progress=progress,
                    threads=args.threads,
                    compress=args.compress,
                )
                if scene.sweep is not None:
                    result = run_sweep(scene, out, points, **kw)
                else:
                    result = run_ensemble(points[0], out, keep_shards=args.shards, **kw)
            else:
                result = write_atomic(
                    run_all(scene, progress=progress, points=points),
                    out,
                    float32=args.float32,
                    complevel=args.compress,
                )
        except NonFiniteError as exc:
            return _fail(str(exc), status=1)
        except KeyboardInterrupt as exc:
            how = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
            if out.suffix == ".zarr":
                from .io.zarrstore import store_state

                kept = f"{store_state(out)['blocks_recorded']} finished block(s) recorded in"
            else:
                kept = f"{_kept_shards(out)} finished chunk(s) kept beside"
            return _fail(
                f"{how}: {kept} {str(out)!r}; run the same command again to resume from them",
                status=143 if isinstance(exc, Terminated) else 130,
            )
        except OSError as exc:
            return _fail(_os_error_line(exc, out) + "; finished chunks are kept, run the same "
                         "command again to resume", status=1)  # fmt: skip
    print(str(result))
    return 0


class Terminated(KeyboardInterrupt):
    """SIGTERM (what a batch scheduler sends), handled as an interrupt: cleanup, one line."""


def _on_sigterm(signum, frame) -> None:
    raise Terminated


def _os_error_line(exc: OSError, out: Path | str) -> str:
    """One line for an error of the file system met while writing ``out``."""
    where = exc.filename or str(out)
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return f"no space left on device writing {str(where)!r}; free space"
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return f"cannot write {str(where)!r} ({exc.strerror}); make it writable"
    return f"writing {str(where)!r} failed: {exc.strerror or exc}"


def _cores() -> int:
    """Cores this process may run on (its affinity, as a batch scheduler sets it)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _kept_shards(out: Path) -> int:
    folders = [out.with_name(out.name + ".shards"), out.with_name(out.name + ".points")]
    return sum(len(list(f.rglob("r*.nc"))) for f in folders if f.is_dir())


def _load_loads_scene(path, overrides):
    from .scene import apply_overrides, read_yaml
    from .silo import is_loads_scene, validate_loads

    raw = apply_overrides(read_yaml(path), overrides)
    return validate_loads(raw) if is_loads_scene(raw) else None


def _cmd_loads(args: argparse.Namespace) -> int:
    from .loads import design, stochastic_loads
    from .store import (
        check_output_path,
        clean_stale_temps,
        output_lock,
        safe_output_path,
        write_atomic,
    )

    scene = _load_loads_scene(args.scene, args.overrides)
    if scene is None:
        return _fail(f"{args.scene}: has no silo and bulk sections (binstress loads needs both)")
    out = (
        Path(args.output)
        if args.output is not None
        else safe_output_path(f"{scene.name}.loads.nc", root=DEFAULT_RUNS)
    )
    out = check_output_path(out, inputs=(args.scene,), force=args.force)
    extra = _check_extras(args, out)
    calc = design(scene)  # validates the depth grid before any ensemble
    if scene.stochastic:
        from .loads import check_ensemble_size

        check_ensemble_size(scene)
    ds = calc.ds
    if scene.silo.shape == "plane":
        from .loads import plane_equilibrium

        ds = ds.merge(plane_equilibrium(scene, ds), combine_attrs="no_conflicts")
    if scene.stochastic:
        import xarray as xr

        ds = xr.merge([stochastic_loads(scene, calc.ds), ds], combine_attrs="override")
    with output_lock(out):  # the file first: a reader of the table may stop early (| head)
        clean_stale_temps(out)
        written = write_atomic(ds, out)
    if args.csv is not None:
        from .eurocode.report import write_csv

        write_csv(ds, extra["csv"])
    if args.report is not None:
        from .eurocode.report import write_report

        write_report(calc, ds, extra["report"])
    print(_loads_table(ds))
    print(str(written))
    for path in extra.values():
        print(str(path))
    return 0


def _check_extras(args: argparse.Namespace, out: Path) -> dict:
    """The --csv folder and the --report file, checked before any work by the rule of -o:
    not an input, not the NetCDF output, not a file binstress did not write (without
    --force)."""
    from .outputs import check_csv_folder, check_report

    extra = {}
    inputs = (args.scene,)
    if args.csv is not None:
        others = [out] + ([Path(args.report)] if args.report is not None else [])
        extra["csv"] = check_csv_folder(args.csv, inputs, others, args.force)
    if args.report is not None:
        others = [out] + ([Path(args.csv)] if args.csv is not None else [])
        extra["report"] = check_report(args.report, inputs, others, args.force)
    return extra


def _cmd_hopper(args: argparse.Namespace) -> int:
    from .hopperdesign.scene import validate_hopper
    from .scene import apply_overrides, read_yaml
    from .store import (
        check_output_path,
        clean_stale_temps,
        output_lock,
        safe_output_path,
        write_atomic,
    )

    scene = validate_hopper(apply_overrides(read_yaml(args.scene), args.overrides))
    out = (
        Path(args.output)
        if args.output is not None
        else safe_output_path(f"{scene.name}.hopper.nc", root=DEFAULT_RUNS)
    )
    out = check_output_path(out, inputs=(args.scene,), force=args.force)
    extra = _check_extras(args, out)
    from .hopperdesign.design import design
    from .hopperdesign.report import attributes, console, write_csv, write_report

    calc = design(scene)
    calc.ds.attrs.update(attributes(calc))
    with output_lock(out):
        clean_stale_temps(out)
        written = write_atomic(calc.ds, out)
    if "csv" in extra:
        write_csv(calc.ds, extra["csv"])
    if "report" in extra:
        write_report(calc, extra["report"])
    print(console(calc))
    print(str(written))
    for path in extra.values():
        print(str(path))
    return 0


def _loads_table(ds) -> str:
    from .eurocode.tables import console

    z = ds.z.values
    lines = [console(ds)]
    a = ds.attrs
    if "p_h_mean" in ds:
        lines.append(
            f"stochastic (cov {a['cov']:g}, ell {a['correlation_length_m']:g} m, "
            f"{a['realizations']} realizations): at z = {z[-1]:g} m mean "
            f"{float(ds.p_h_mean[-1]):.4g} kPa, 95% {float(ds.p_h_q95[-1]):.4g}, "
            f"q95/mean {float(ds.q95_over_mean[-1]):.4g} vs 1 + C_pf = {a['one_plus_C_pf']:.4g}, "
            f"P(p_h > p_hf) = {float(ds.exceed_filling[-1]):.3g}, "
            f"P(p_h > (1 + C_pf) p_hf) = {float(ds.exceed_patch[-1]):.3g}; "
            f"clipped friction steps {a['clipped_rate_steps']}"
        )
    return "\n".join(lines)


def _cmd_validate(args: argparse.Namespace) -> int:
    from .scene import load_scene

    loads = _load_loads_scene(args.scene, args.overrides)
    if loads is not None:
        print(f"{args.scene}: valid design-load scene {loads.name!r} ({loads.model})")
        return 0
    from .limits import check
    from .point import resolve_points

    scene = load_scene(args.scene, args.overrides)
    points = resolve_points(scene)
    # every check a run makes before its work, but the free disk (no output is named)
    e = check(points, None)
    extra = f", {len(points)} sweep points" if len(points) > 1 else ""
    print(f"{args.scene}: valid {scene.model} scene {scene.name!r}{extra} ({_cost(e, points)})")
    return 0


def _cmd_warm(args: argparse.Namespace) -> int:
    import time

    from .compiling import compiling_models, warm

    known = compiling_models()
    for name in args.models:
        if name not in known:
            return _fail(f"MODEL = {name!r}: not a model with kernels; give any of "
                         f"{', '.join(known)}")  # fmt: skip
    for name in args.models or known:
        t = time.perf_counter()
        n = warm(name, every=args.every)
        done = f"{n} kernels compiled" if n else "in the cache already"
        print(f"{name}: {done} ({time.perf_counter() - t:.1f} s)")
    return 0


def _cost(e, points) -> str:
    from .limits import human

    n = sum(p.realizations for p in points)
    return f"{n} realizations, {e.cells:.3g} cell updates, {human(e.output_bytes)} of output"


def _cmd_show(args: argparse.Namespace) -> int:
    import numpy as np

    from .io.zarrstore import is_binstress_store
    from .store import open_result

    path = Path(args.file)
    if path.is_dir() and not is_binstress_store(path):
        return _show_folder(path)
    with open_result(path, dask=False) as ds:
        a = ds.attrs
        print(f"{path}: {a.get('title', '(no title)')}")
        print(
            f"  made by {a.get('source', '?')} (commit {a.get('git_commit') or 'unknown'}), "
            f"seed {a.get('seed', '?')}"
        )
        print("  dims: " + ", ".join(f"{d}={n}" for d, n in ds.sizes.items()))
        scalars = [
            f"{k}={ds[k].item():g}"
            for k in ds.coords
            if ds[k].ndim == 0 and np.issubdtype(ds[k].dtype, np.number)
        ]
        if scalars:
            print("  parameters: " + ", ".join(scalars))
        for name, var in ds.data_vars.items():
            head = f"  {name}{tuple(var.dims)} [{var.attrs.get('units', '')}] " + str(
                var.attrs.get("long_name", "")
            )
            if not np.issubdtype(var.dtype, np.number) or var.size == 0:
                print(f"{head}: {var.dtype}, {var.size} values")
                continue
            try:
                v = var.values
            except Exception as exc:  # a colleague's variable netCDF4 cannot decode
                print(f"{head}: {var.dtype}, {var.size} values, not readable here ({exc})")
                continue
            if v.dtype.kind == "O":  # variable-length (VLEN) arrays, as xarray reads them
                print(f"{head}: {var.size} variable-length values (not summarised)")
                continue
            print(
                f"{head}: min {np.nanmin(v):.6g}, mean {np.nanmean(v):.6g}, max {np.nanmax(v):.6g}"
            )
    return 0


def _show_folder(path: Path) -> int:
    """A shard folder (``run --shards``): complete (its manifest) or what an interrupted run
    left; any other folder is refused."""
    from .io.shards import shard_folder_state

    state = shard_folder_state(path)
    if state["complete"]:
        print(
            f"{path}: complete shard folder of scene {state.get('scene_name', '?')!r}: "
            f"{state['realizations']} realizations in {state['shards']} shards of "
            f"{state['chunk']} (seed {state.get('seed', '?')}, commit "
            f"{state.get('git_commit') or 'unknown'}); open with {state['open_with']}"
        )
        if state["shard_files"] != state["shards"]:
            return _fail(
                f"{path}: holds {state['shard_files']} shard files, its manifest lists "
                f"{state['shards']}: not the folder the run left",
                status=1,
            )
        return 0
    if state["shard_files"] == 0:
        return _fail(f"file = {str(path)!r}: a folder, not a NetCDF file or a shard folder")
    print(
        f"{path}: INCOMPLETE shard folder: {state['shard_files']} shard file(s) and no "
        "manifest (the run did not finish); run the same command again to complete it"
    )
    return 1


def _cmd_export(args: argparse.Namespace) -> int:
    from .store import check_output_path, clean_stale_temps, open_result, output_lock, write_atomic

    if not 0 <= args.compress <= 9:
        return _fail(f"--compress = {args.compress}: must be a zlib level from 0 (none) to 9")
    if not Path(args.store).is_dir():
        return _fail(f"store = {args.store!r}: not a Zarr store (a folder OUT.zarr)")
    out = check_output_path(Path(args.output), inputs=(args.store,), force=args.force)
    with open_result(args.store) as ds, output_lock(out):
        clean_stale_temps(out)
        chunk = int(ds.chunks["realization"][0]) if "realization" in ds.chunks else 256
        float32 = ds.attrs.get("storage_dtype") == "float32"
        written = write_atomic(ds, out, float32=float32, realization_chunk=chunk,
                               complevel=args.compress)  # fmt: skip
    print(str(written))
    return 0


def _cmd_reduce(args: argparse.Namespace) -> int:
    from . import products
    from .store import check_output_path, open_result, write_atomic

    out = check_output_path(Path(args.output), inputs=(args.file,), force=args.force)
    with open_result(args.file) as ds:
        try:
            reduce = getattr(products, REDUCTIONS[args.product])
            product = _per_sweep_point(reduce, ds.load())
        except (ValueError, KeyError, AttributeError, IndexError, TypeError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            return _fail(
                f"reduce {args.product} {args.file!r}: this file does not hold what the product "
                f"needs ({type(exc).__name__}: {first})"
            )
    write_atomic(product, out)
    print(args.output)
    return 0


def _per_sweep_point(reduce, ds):
    """``reduce(ds)``, or for a combined sweep (attribute ``sweep_axes``) the product of
    each point, put back together along the swept axes (with the coordinates, such as
    alpha, that vary along them)."""
    import itertools

    import xarray as xr

    axes = [a for a in str(ds.attrs.get("sweep_axes", "")).split() if a in ds.dims]
    if not axes:
        return reduce(ds)
    along = {c: ds[c] for c in ds.coords if c not in axes and set(ds[c].dims) <= set(axes)}
    parts = []
    for index in itertools.product(*(range(ds.sizes[a]) for a in axes)):
        point = ds.isel(dict(zip(axes, index, strict=True)))
        part = reduce(point)
        part = part.drop_vars([c for c in (*axes, *along) if c in part.coords])
        values = {a: ds[a].values[i] for a, i in zip(axes, index, strict=True)}
        parts.append(part.expand_dims({a: [v] for a, v in values.items()}))
    out = xr.combine_by_coords(
        parts, data_vars="all", coords="different", compat="no_conflicts", join="outer",
        combine_attrs="drop_conflicts",
    )  # fmt: skip
    for a in axes:
        out[a].attrs = ds[a].attrs
    out = out.assign_coords(along)
    out.attrs = {**parts[0].attrs, "sweep_axes": " ".join(axes)}
    return out


def _cmd_study(args: argparse.Namespace) -> int:
    from .studies.registry import STUDIES

    if args.name not in STUDIES:
        return _fail(f"study = {args.name!r}: must be one of {', '.join(STUDIES)}")
    STUDIES[args.name].main(args.args)
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from . import figures
    from .store import open_result

    name, n_inputs = FIGURES[args.figure]
    out = Path(args.output)
    if out.suffix not in ("", ".png", ".pdf"):
        return _fail(
            f"--output = {args.output!r}: a figure is written as .png and .pdf; give "
            "NAME.png, NAME.pdf or NAME"
        )
    if n_inputs is not None and args.label:
        return _fail(f"plot {args.figure}: takes no --label (its curves are named by the figure)")
    if isinstance(n_inputs, int) and len(args.inputs) != n_inputs:
        return _fail(f"plot {args.figure}: takes {n_inputs} product files, got {len(args.inputs)}")
    if n_inputs is None and len(args.label) != len(args.inputs):
        return _fail(
            f"plot {args.figure}: give one --label per input ({len(args.inputs)} inputs,"
            f" {len(args.label)} labels)"
        )
    datasets = [open_result(p) for p in args.inputs]
    try:
        loaded = [d.load() for d in datasets]
        for path, ds in zip(args.inputs, loaded, strict=True):
            if ds.attrs.get("sweep_axes") and n_inputs is None:
                return _fail(
                    f"plot {args.figure}: {path!r} is a sweep over {ds.attrs['sweep_axes']}; "
                    "this figure draws one point per input (give the point files of "
                    "OUT.points/, or their products)"
                )
        func = getattr(figures, name)
        try:
            if n_inputs == "many":
                paths = func(loaded, args.output)
            elif n_inputs is not None:
                paths = func(*loaded, args.output)
            elif args.figure == "centerlines":
                paths = func(loaded, args.label, args.title, args.output, wall=False)
            else:
                paths = func(loaded, args.label, args.title, args.output)
        except (ValueError, KeyError, AttributeError, IndexError, TypeError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            return _fail(
                f"plot {args.figure}: the files given do not hold what this figure draws "
                f"({type(exc).__name__}: {first}); see docs/figures.md for the products each "
                "figure takes"
            )
    finally:
        for d in datasets:
            d.close()
    for p in paths:
        print(p)
    return 0


def main(argv: list[str] | None = None, interrupt_armed: bool = False) -> int:
    args = _parser().parse_args(argv)
    if interrupt_armed and args.command != "run":
        from .interrupts import disarm

        disarm()  # the command's own cleanup handles an interrupt from here
    handlers = {
        "run": _cmd_run,
        "validate": _cmd_validate,
        "warm": _cmd_warm,
        "show": _cmd_show,
        "loads": _cmd_loads,
        "hopper": _cmd_hopper,
        "reduce": _cmd_reduce,
        "export": _cmd_export,
        "plot": _cmd_plot,
        "study": _cmd_study,
    }
    saved = warnings.formatwarning
    sigterm = _install_sigterm()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.formatwarning = _one_line_warning
            if args.command == "run":
                return _cmd_run(args, interrupt_armed)
            return handlers[args.command](args)
    except (SceneError, SchedulerError) as exc:
        return _fail(str(exc))
    except LockedError as exc:
        return _fail(str(exc), status=1)
    except BrokenPipeError:
        # the reader of stdout went away (| head): end quietly; what the command writes to
        # files is written before its table is printed
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, Terminated)
        return _fail("terminated (SIGTERM)" if terminated else "interrupted",
                     status=143 if terminated else 130)  # fmt: skip
    except OSError as exc:
        if exc.errno is None:
            raise
        return _fail(_os_error_line(exc, getattr(args, "output", None) or ""), status=1)
    finally:
        warnings.formatwarning = saved
        if sigterm is not None:
            signal.signal(signal.SIGTERM, sigterm)


def _install_sigterm():
    """SIGTERM raises :class:`Terminated` in the main thread (None where it cannot be set:
    the command runs in another thread)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _on_sigterm)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
