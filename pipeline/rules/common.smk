# Shared wildcards, paths and the generic run/product rules; everything goes through the CLI.
import os
import sys

import yaml
from snakemake.exceptions import WorkflowError

RUNS = "data/runs"
PRODUCTS = "data/products"
FIGURES = "data/figures"
ZETA = config["zeta"]  # default spread; a figure may sweep its own list `zeta`
EFFECTS = config["effects"]  # templates: ZETA is replaced by the point's zeta
PRODUCT_NAMES = "moments|profiles|cross-section|saturation|spectrum|histogram|distribution"


wildcard_constraints:
    scene=r"[A-Za-z0-9][A-Za-z0-9_-]*",
    wall=r"coulomb|paper|periodic",
    effects="|".join(EFFECTS),
    phi=r"[0-9]+(\.[0-9]+)?",
    delta=r"[0-9]+(\.[0-9]+)?",
    zeta=r"[0-9]+(\.[0-9]+)?",
    product=PRODUCT_NAMES,


# The package files each step runs, read from the import graph of the module behind it
# (pipeline.sources): editing one reruns the steps that really run it, and only those.
sys.path.insert(0, workflow.basedir)
from pipeline import sources, sweeps  # noqa: E402
from pipeline.errors import SceneError  # noqa: E402
from pipeline.scene import read_yaml  # noqa: E402
from pipeline.chunking import MIN_PIECE  # noqa: E402
from pipeline.jitcache import jit_source_hash  # noqa: E402

CODE_RUN = sources.files("pipeline.ensemble")
CODE_PRODUCTS = sources.files("pipeline.products")
CODE_FIGURES = sources.files("pipeline.figures")


# Report captions (snakemake --report): claim, measured, verdict per figure
REPORT = os.path.join(workflow.basedir, "pipeline", "rules", "report")
with open(os.path.join(REPORT, "captions.yaml")) as _f:
    CAPTIONS = yaml.safe_load(_f)


def figure_output(name, category, subcategory=None):
    """The PNG (in the report, with its caption) and PDF of a figure."""
    png = report(f"{FIGURES}/{name}.png", caption=os.path.join(REPORT, "caption.rst"),
                 category=category, subcategory=subcategory or name, labels={"figure": name})
    return {"png": png, "pdf": f"{FIGURES}/{name}.pdf"}


def caption(name, title):
    c = CAPTIONS.get(name, {"claim": "", "measured": "", "verdict": ""})
    return {"title": title, **c}


def figure_files(name):
    return [f"{FIGURES}/{name}.png", f"{FIGURES}/{name}.pdf"]


def as_list(v):
    return v if isinstance(v, list) else [v]


POINT_AXES = ("wall", "effects", "phi", "delta", "zeta")


def point_name(*values):
    """The run name of a point (pipeline.sweeps.label, as scene sweeps name theirs)."""
    return sweeps.label(dict(zip(POINT_AXES, values, strict=True)))


def figure_points(fig):
    """(wall, effects, phi, delta, zeta) of every run a figure needs, in config order:
    the figure's sweep expanded by pipeline.sweeps, the same expansion scene sweeps use."""
    f = config["figures"][fig]
    axes = {"wall": f["walls"], "effects": as_list(f["effects"]), "phi": f["phi"],
            "delta": f["delta"], "zeta": f.get("zeta", [ZETA])}
    sweeps.check(axes, where=f"config figures.{fig}")
    return [tuple(p.values()) for p in sweeps.expand(axes)]


def point_products(fig, product):
    scene = config["figures"][fig]["scene"]
    return [f"{PRODUCTS}/{scene}/{point_name(*pt)}.{product}.nc" for pt in figure_points(fig)]


ALL_FIGURES = [f for name in config["figures"] for f in figure_files(name)]


def machine_cores():
    """The cores this invocation was given (--cores), or 1 where none is: `snakemake
    --report`, `--lint` and `-n` run no job, and snakemake refuses to read `workflow.cores`
    without --cores."""
    try:
        return workflow.cores
    except WorkflowError:
        return 1


def run_threads(scene, effects=None):
    """Cores a run can use: one per task it can run at once, at most all. Its last blocks run
    in pieces of MIN_PIECE realizations, so a run of R keeps ceil(R / MIN_PIECE) threads busy
    (or one per chunk, if more); a deterministic run (effects 'none', or a scene without
    random effects) is one task. A one-task job asks for one core, so that snakemake runs two
    of them side by side instead of one with a core idle."""
    try:  # one line for a scene that does not read, not PyYAML's traceback
        raw = read_yaml(f"params/scenes/{scene}.yaml")
    except SceneError as exc:
        raise WorkflowError(f"binstress: {exc}") from None
    listed = raw.get("effects") or {}
    if effects == "none" or (effects is None and not listed):
        return 1
    ens = raw.get("ensemble") or {}
    n = int(ens.get("realizations", 1))
    tasks = -(-n // MIN_PIECE)
    if ens.get("chunk", "auto") != "auto":
        tasks = max(tasks, -(-n // int(ens["chunk"])))
    return max(1, min(machine_cores(), tasks))


# The kernels compiled into numba's cache once, before any run or study: the first jobs side
# by side would each compile the same kernels at the same time. The file is named by the
# kernels' source hash (the cache folder's key, pipeline.jitcache), so it is made again when,
# and only when, the kernels change; ancient(): a run waits for it, and its own code inputs
# decide whether it reruns.
WARM = f"data/warm/kernels-{jit_source_hash()[:16]}.txt"


rule warm_kernels:
    output:
        WARM,
    log:
        "data/logs/warm_kernels.log",
    threads: 1
    shell:
        "binstress warm > {output} 2> {log}"


rule run_scene:
    """One scene file as it stands -> one result file (written atomically by the CLI)."""
    input:
        scene="params/scenes/{scene}.yaml",
        code=CODE_RUN,
        warm=ancient(WARM),
    output:
        f"{RUNS}/{{scene}}.nc",
    log:
        "data/logs/run_{scene}.log",
    threads: lambda w: run_threads(w.scene)
    shell:
        "binstress run {input.scene} --threads {threads} -o {output} 2> {log}"


rule run_point:
    """One sweep point of a scene: wall, effects, phi, delta and zeta from the wildcards."""
    input:
        scene="params/scenes/{scene}.yaml",
        code=CODE_RUN,
        warm=ancient(WARM),
    output:
        f"{RUNS}/{{scene}}/{{wall}}_{{effects}}_phi{{phi}}_delta{{delta}}_zeta{{zeta}}.nc",
    params:
        effects=lambda w: EFFECTS[w.effects].replace("ZETA", w.zeta),
    log:
        "data/logs/{scene}/{wall}_{effects}_phi{phi}_delta{delta}_zeta{zeta}.log",
    threads: lambda w: run_threads(w.scene, w.effects)
    shell:
        "binstress run {input.scene} --threads {threads} --set wall={wildcards.wall} "
        "--set material.phi={wildcards.phi} --set material.delta={wildcards.delta} "
        "--set 'effects={params.effects}' -o {output} 2> {log}"


rule product_scene:
    input:
        run=f"{RUNS}/{{scene}}.nc",
        code=CODE_PRODUCTS,
    output:
        f"{PRODUCTS}/{{scene}}.{{product}}.nc",
    log:
        "data/logs/{scene}.{product}.log",
    shell:
        "binstress reduce {wildcards.product} {input.run} -o {output} 2> {log}"


rule product_point:
    input:
        run=f"{RUNS}/{{scene}}/{{wall}}_{{effects}}_phi{{phi}}_delta{{delta}}_zeta{{zeta}}.nc",
        code=CODE_PRODUCTS,
    output:
        f"{PRODUCTS}/{{scene}}/{{wall}}_{{effects}}_phi{{phi}}_delta{{delta}}_zeta{{zeta}}"
        ".{product}.nc",
    log:
        "data/logs/{scene}/{wall}_{effects}_phi{phi}_delta{delta}_zeta{zeta}.{product}.log",
    shell:
        "binstress reduce {wildcards.product} {input.run} -o {output} 2> {log}"
