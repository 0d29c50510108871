"""The first result in seconds: cold and warm runs, ``binstress warm``, the quick commands.

    python benchmarks/bench_first_result.py [--rounds 5] [--before TREE [--paired]]

Every figure is a fresh ``binstress`` process, as a user starts one. With ``--before`` (a
source tree, e.g. ``git worktree add /tmp/before HEAD~1``), every run and command is timed
on that tree's code too, in the same run, so that the ratios are read on one machine state
(this VM's speed drifts by 2x within an hour). With ``--paired`` the two cold runs of a
scene run at the same time, one on each core, so that a drift of the machine's speed hits
both alike (a compile is one thread); their ratio is then the figure to read, and each
scene is paired ``--pairs`` times. ``python -c "import xarray"`` is timed
beside the quick commands: the floor under any command that opens a result.

- **Cold and warm runs.** Each scene of the table below runs with an empty
  ``NUMBA_CACHE_DIR`` (nothing compiled), then again on that cache: the wall time of each,
  and whether stderr carried the line that says the kernels compile (it must in the cold
  run, and must not in the warm one).
- **binstress warm**, from an empty cache (every model's default kernels), then again.
- **Quick commands**, warm: ``binstress --help``, ``validate`` and ``show``; the median of
  ``--rounds`` runs.

Writes data/benchmarks/first_result.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "data" / "benchmarks" / "first_result.json"

EQUILIBRIUM = {
    "name": "first_equilibrium",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15, "state": "passive"},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.02, "depth": 2},
    "wall": "paper",
    "ensemble": {"realizations": 100, "seed": 1},
    "output": {"fields": ["sigma_yy"], "x": [0.0]},
}
SCENES = {
    "tour (janssen_friction.yaml, 1,000 realizations)": (
        yaml.safe_load((ROOT / "params" / "scenes" / "janssen_friction.yaml").read_text()),
        ["--set", "ensemble.realizations=1000"],
    ),
    "equilibrium (phi 30, delta 15, paper wall, random friction, dx 0.02, depth 2, 100)": (
        EQUILIBRIUM,
        [],
    ),
    "the same, round bin": (EQUILIBRIUM | {"name": "first_round", "geometry": "axisymmetric"}, []),
    "q-model (64 x 64, 100 realizations)": (
        {
            "name": "first_qmodel",
            "model": "qmodel",
            "lattice": {"width": 64, "depth": 64, "neighbours": 2},
            "q": {"distribution": "uniform"},
            "ensemble": {"realizations": 100, "seed": 1},
            "output": {"fields": ["w"]},
        },
        [],
    ),
}
SAYS = "compiling the"
PAIRED_NOTE = "; paired: the cold runs of both trees at once, one a core"


def command(tree: Path | None) -> list[str]:
    """``binstress`` of the installed package, or of the source tree ``tree``."""
    if tree is None:
        return ["binstress"]
    boot = f"import sys; sys.path.insert(0, {str(tree)!r}); from pipeline.entry import main; "
    return [sys.executable, "-c", boot + "sys.exit(main())"]


def timed(args: list[str], env: dict, tree: Path | None = None) -> tuple[float, str]:
    return timed_together([(args, env, tree)])[0]


def timed_together(runs: list[tuple[list[str], dict, Path | None]]) -> list[tuple[float, str]]:
    """Start every run at once; the wall time and output of each."""
    t = time.perf_counter()
    procs = [
        subprocess.Popen([*command(tree), *args], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
        for args, env, tree in runs
    ]  # fmt: skip
    out = []
    for (args, _, _), proc in zip(runs, procs, strict=True):
        stdout, stderr = proc.communicate()
        took = time.perf_counter() - t
        if proc.returncode != 0:
            raise SystemExit(f"{args}: exit {proc.returncode}: {stderr.strip()}")
        out.append((took, stderr + stdout))
    return out


def paired(pairs: int, path: Path, tmp: Path, i: int, trees: dict, extra: list) -> dict:
    """``pairs`` cold runs of the scene by both trees at once: each side's times, and the
    median of now / before."""
    times: dict[str, list[float]] = {side: [] for side in trees}
    for k in range(pairs):
        runs = []
        for side, tree in trees.items():
            cache = tmp / f"paired{i}_{k}_{side}"
            cmd = ["run", str(path), "-o", str(tmp / f"paired{i}_{side}.nc"), "--force", *extra]
            runs.append((cmd, os.environ | {"NUMBA_CACHE_DIR": str(cache)}, tree))
        for side, (took, _) in zip(trees, timed_together(runs), strict=True):
            times[side].append(round(took, 2))
    ratios = [a / b for a, b in zip(times["now"], times["before"], strict=True)]
    ratio = round(statistics.median(ratios), 3)
    print(f"  paired cold runs: now {times['now']} s, before {times['before']} s, "
          f"now / before {ratio} (median of {pairs})")  # fmt: skip
    return {"now": times["now"], "before": times["before"], "now_over_before": ratio}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--before", type=Path, help="a source tree to time beside this one")
    ap.add_argument("--paired", action="store_true", help="cold runs of both trees at once")
    ap.add_argument("--pairs", type=int, default=3, help="paired cold runs per scene")
    args = ap.parse_args()
    if args.paired and not args.before:
        raise SystemExit("--paired needs --before TREE")
    trees = {"now": None} | ({"before": args.before.resolve()} if args.before else {})
    sys.path.insert(0, str(ROOT))
    from pipeline.provenance import machine_line
    from pipeline.studies.targets import tree_commit

    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for i, (label, (scene, extra)) in enumerate(SCENES.items()):
            path = tmp / f"scene{i}.yaml"
            path.write_text(yaml.safe_dump(scene))
            row = {"scene": label}
            if args.paired:
                row["paired_cold_s"] = paired(args.pairs, path, tmp, i, trees, extra)
            for side, tree in trees.items():
                env = os.environ | {"NUMBA_CACHE_DIR": str(tmp / f"cache{i}_{side}")}
                cmd = ["run", str(path), "-o", str(tmp / f"out{i}.nc"), "--force", *extra]
                cold, said_cold = timed(cmd, env, tree)
                warm, said_warm = timed(cmd, env, tree)
                key = "" if side == "now" else "before_"
                row |= {
                    f"{key}cold_s": round(cold, 2),
                    f"{key}warm_s": round(warm, 2),
                    f"{key}cold_says_compiling": SAYS in said_cold,
                    f"{key}warm_says_compiling": SAYS in said_warm,
                }
                said = f"said: cold {SAYS in said_cold}, warm {SAYS in said_warm}"
                print(f"{label[:60]:60s} {side:6s} cold {cold:6.1f} s  warm {warm:5.1f} s  {said}")
            runs.append(row)

        env = os.environ | {"NUMBA_CACHE_DIR": str(tmp / "cache_warm")}
        warm_cold, warm_out = timed(["warm"], env)
        warm_again, _ = timed(["warm"], env)
        print(f"binstress warm: {warm_cold:.1f} s from an empty cache, {warm_again:.1f} s again")
        print("  " + warm_out.strip().replace("\n", "\n  "))

        quick = {}
        out_nc = tmp / "out1.nc"
        scene1 = tmp / "scene1.yaml"
        for name, cmd in (
            ("binstress --help", ["--help"]),
            ("binstress validate SCENE", ["validate", str(scene1)]),
            ("binstress show FILE", ["show", str(out_nc)]),
        ):
            for side, tree in trees.items():
                times = [timed(cmd, env, tree)[0] for _ in range(args.rounds)]
                key = name if side == "now" else f"{name} (before)"
                quick[key] = round(statistics.median(times), 3)
                print(f"{key:37s} {quick[key]:.3f} s (median of {args.rounds})")
        ref = []
        for _ in range(args.rounds):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-c", "import xarray"], check=True)
            ref.append(time.perf_counter() - t)
        xr_line = 'python -c "import xarray"'
        quick[xr_line] = round(statistics.median(ref), 3)
        print(f"{xr_line:37s} {quick[xr_line]:.3f} s")

    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "benchmark": "first result: cold and warm runs, binstress warm, quick commands",
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "machine": machine_line(),
                "commit": tree_commit(ROOT),
                "before": str(args.before) if args.before else None,
                "before_commit": tree_commit(args.before) if args.before else None,
                "runs": runs,
                "warm_command_s": {
                    "empty_cache": round(warm_cold, 1),
                    "again": round(warm_again, 1),
                },
                "warm_command_output": warm_out.strip().splitlines(),
                "quick_commands_s": quick,
                "timing": f"wall time of a fresh process; quick commands: median of {args.rounds}"
                + PAIRED_NOTE * args.paired,
            },
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
