# Shared wildcards, paths and the generic run/product rules; everything goes through the CLI.
import os

RUNS = "data/runs"
PRODUCTS = "data/products"
FIGURES = "data/figures"
ZETA = config["zeta"]  # default spread; a figure may sweep its own list `zeta`
EFFECTS = config["effects"]  # templates: ZETA is replaced by the point's zeta
PRODUCT_NAMES = "moments|profiles|cross-section|saturation|spectrum|histogram"


wildcard_constraints:
    scene=r"[A-Za-z0-9][A-Za-z0-9_-]*",
    wall=r"coulomb|paper|periodic",
    effects="|".join(EFFECTS),
    phi=r"[0-9]+(\.[0-9]+)?",
    delta=r"[0-9]+(\.[0-9]+)?",
    zeta=r"[0-9]+(\.[0-9]+)?",
    product=PRODUCT_NAMES,


# The package modules each step runs: editing one reruns the steps that use it, and only those.
# (Paths beside the Snakefile, so a workflow run in another --directory still tracks them.)
_PKG = os.path.join(workflow.basedir, "pipeline")
CODE_RUN = [
    f"{_PKG}/{m}.py" for m in ("scene", "runs", "sde", "streams", "janssen", "store", "ensemble")
] + [f"{_PKG}/equilibrium/{m}.py" for m in ("constitutive", "walls", "problem", "kernel",
                                             "noise", "solver")]
CODE_PRODUCTS = [f"{_PKG}/{m}.py" for m in ("products", "janssen", "store")]
CODE_FIGURES = [f"{_PKG}/figures.py"]


def figure_files(name):
    return [f"{FIGURES}/{name}.png", f"{FIGURES}/{name}.pdf"]


def as_list(v):
    return v if isinstance(v, list) else [v]


def point_name(wall, effects, phi, delta, zeta):
    return f"{wall}_{effects}_phi{phi}_delta{delta}_zeta{zeta}"


def figure_points(fig):
    """(wall, effects, phi, delta, zeta) of every run a figure needs, in config order."""
    f = config["figures"][fig]
    return [(w, e, p, d, z) for w in f["walls"] for e in as_list(f["effects"])
            for p in f["phi"] for d in f["delta"] for z in f.get("zeta", [ZETA])]


def point_products(fig, product):
    scene = config["figures"][fig]["scene"]
    return [f"{PRODUCTS}/{scene}/{point_name(*pt)}.{product}.nc" for pt in figure_points(fig)]


ALL_FIGURES = [f for name in config["figures"] for f in figure_files(name)]


rule run_scene:
    """One scene file as it stands -> one result file (written atomically by the CLI)."""
    input:
        scene="params/scenes/{scene}.yaml",
        code=CODE_RUN,
    output:
        f"{RUNS}/{{scene}}.nc",
    log:
        "data/logs/run_{scene}.log",
    threads: workflow.cores
    shell:
        "binstress run {input.scene} --threads {threads} -o {output} 2> {log}"


rule run_point:
    """One sweep point of a scene: wall, effects, phi, delta and zeta from the wildcards."""
    input:
        scene="params/scenes/{scene}.yaml",
        code=CODE_RUN,
    output:
        f"{RUNS}/{{scene}}/{{wall}}_{{effects}}_phi{{phi}}_delta{{delta}}_zeta{{zeta}}.nc",
    params:
        effects=lambda w: EFFECTS[w.effects].replace("ZETA", w.zeta),
    log:
        "data/logs/{scene}/{wall}_{effects}_phi{phi}_delta{delta}_zeta{zeta}.log",
    threads: workflow.cores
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
