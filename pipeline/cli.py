"""The ``binstress`` command: validate, run, show, reduce, plot, study.

Exit status 0 on success, 2 for a scene or argument that is refused (one line on stderr
naming the key, the value and what is allowed), 1 for a failure during the run.
"""

from __future__ import annotations

import argparse
import errno
import sys
import warnings
from pathlib import Path

from . import __version__
from .errors import LockedError, NonFiniteError, SceneError, SchedulerError
from .scene import load_scene, sweep_points
from .store import (
    check_output_path,
    clean_stale_temps,
    open_result,
    output_lock,
    safe_output_path,
    write_atomic,
)

DEFAULT_RUNS = Path("data") / "runs"
# product name -> (module attribute path); resolved lazily so `binstress --help` stays fast
REDUCTIONS = {
    "moments": "ensemble_moments",
    "profiles": "profiles",
    "cross-section": "cross_section",
    "saturation": "saturation_stats",
    "spectrum": "spectrum",
    "histogram": "histogram",
}
# figure name -> (function, number of inputs; None: any, with --label per input)
FIGURES = {
    "janssen-moments": ("janssen_moments", 2),
    "work-precision": ("work_precision", 1),
    "noise-grid": ("noise_grid", 1),
    "sde-accuracy": ("sde_accuracy", 1),
    "profiles": ("depth_profiles", None),
    "centerlines": ("depth_profiles", None),
    "cross-sections": ("cross_sections", None),
    "fluctuations": ("fluctuations", None),
    "spectra": ("spectra", None),
    "histogram": ("histogram", None),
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

    show = sub.add_parser("show", help="print a summary of a result file")
    show.add_argument("file")

    red = sub.add_parser("reduce", help="reduce a result file to a product")
    red.add_argument("product", choices=sorted(REDUCTIONS), help="which product")
    red.add_argument("file", help="result file")
    red.add_argument("-o", "--output", required=True, help="product file (.nc)")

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


def _cmd_run(args: argparse.Namespace) -> int:
    from .runs import effective_realizations, run_all, total_realizations

    for flag in ("threads", "workers"):
        n = getattr(args, flag)
        if n is not None and n < 1:
            return _fail(f"--{flag} = {n}: must be at least 1")
    scene = load_scene(args.scene, args.overrides)
    if args.output:
        out = Path(args.output)
    else:
        out = safe_output_path(f"{scene.name}.nc", root=DEFAULT_RUNS)
    out = check_output_path(out)  # before any work: nothing is made for a path we cannot write
    from .limits import check

    check(scene, out, float32=args.float32, allow_large=args.allow_large)
    for point in sweep_points(scene):
        note = effective_realizations(point)[1]
        if note:
            print(f"binstress: note: {note}", file=sys.stderr)
    chunked = scene.model != "janssen"
    with output_lock(out), _progress_bar(total_realizations(scene)) as bar:
        clean_stale_temps(out)
        try:
            if chunked:
                from .ensemble import run_ensemble, run_sweep

                kw = dict(
                    workers=args.workers,
                    scheduler=args.scheduler,
                    float32=args.float32,
                    progress=bar.update,
                    threads=args.threads,
                )
                if scene.sweep is not None:
                    result = run_sweep(scene, out, **kw)
                else:
                    result = run_ensemble(scene, out, keep_shards=args.shards, **kw)
            else:
                result = write_atomic(
                    run_all(scene, progress=bar.update), out, float32=args.float32
                )
        except NonFiniteError as exc:
            return _fail(str(exc), status=1)
        except KeyboardInterrupt:
            kept = _kept_shards(out)
            return _fail(
                f"interrupted: {kept} finished chunk(s) kept beside {str(out)!r}; run the same "
                "command again to resume from them",
                status=130,
            )
        except OSError as exc:
            if exc.errno in (errno.ENOSPC, errno.EDQUOT):
                where = exc.filename or str(out)
                return _fail(
                    f"no space left on device writing {where!r}; finished chunks are kept, "
                    "free space and run the same command again to resume",
                    status=1,
                )
            raise
    print(str(result))
    return 0


def _kept_shards(out: Path) -> int:
    folders = [out.with_name(out.name + ".shards"), out.with_name(out.name + ".points")]
    return sum(len(list(f.rglob("r*.nc"))) for f in folders if f.is_dir())


def _cmd_validate(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene, args.overrides)
    points = sweep_points(scene)
    extra = f", {len(points)} sweep points" if len(points) > 1 else ""
    print(f"{args.scene}: valid {scene.model} scene {scene.name!r}{extra}")
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    import numpy as np

    path = Path(args.file)
    with open_result(path) as ds:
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
            v = var.values
            print(
                f"{head}: min {np.nanmin(v):.6g}, mean {np.nanmean(v):.6g}, max {np.nanmax(v):.6g}"
            )
    return 0


def _cmd_reduce(args: argparse.Namespace) -> int:
    from . import products

    out = check_output_path(Path(args.output))
    with open_result(args.file) as ds:
        try:
            product = getattr(products, REDUCTIONS[args.product])(ds.load())
        except (ValueError, KeyError, AttributeError, IndexError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            return _fail(
                f"reduce {args.product} {args.file!r}: this file does not hold what the product "
                f"needs ({type(exc).__name__}: {first})"
            )
    write_atomic(product, out)
    print(args.output)
    return 0


def _cmd_study(args: argparse.Namespace) -> int:
    from .studies.registry import STUDIES

    if args.name not in STUDIES:
        return _fail(f"study = {args.name!r}: must be one of {', '.join(STUDIES)}")
    STUDIES[args.name].main(args.args)
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from . import figures

    name, n_inputs = FIGURES[args.figure]
    if n_inputs is not None and len(args.inputs) != n_inputs:
        return _fail(f"plot {args.figure}: takes {n_inputs} product files, got {len(args.inputs)}")
    if n_inputs is None and len(args.label) != len(args.inputs):
        return _fail(
            f"plot {args.figure}: give one --label per input ({len(args.inputs)} inputs,"
            f" {len(args.label)} labels)"
        )
    datasets = [open_result(p) for p in args.inputs]
    try:
        loaded = [d.load() for d in datasets]
        func = getattr(figures, name)
        if n_inputs is not None:
            paths = func(*loaded, args.output)
        elif args.figure == "centerlines":
            paths = func(loaded, args.label, args.title, args.output, wall=False)
        else:
            paths = func(loaded, args.label, args.title, args.output)
    finally:
        for d in datasets:
            d.close()
    for p in paths:
        print(p)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    handlers = {
        "run": _cmd_run,
        "validate": _cmd_validate,
        "show": _cmd_show,
        "reduce": _cmd_reduce,
        "plot": _cmd_plot,
        "study": _cmd_study,
    }
    saved = warnings.formatwarning
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.formatwarning = _one_line_warning
            return handlers[args.command](args)
    except (SceneError, SchedulerError) as exc:
        return _fail(str(exc))
    except LockedError as exc:
        return _fail(str(exc), status=1)
    finally:
        warnings.formatwarning = saved


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
