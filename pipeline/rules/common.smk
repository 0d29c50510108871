# Shared wildcards and paths: runs, products and figures all live under data/.

RUNS = "data/runs"
PRODUCTS = "data/products"
FIGURES = "data/figures"


wildcard_constraints:
    scene=r"[A-Za-z0-9][A-Za-z0-9_.-]*",


# The package modules each step runs: editing one reruns the steps that use it, and only those.
CODE_RUN = [f"pipeline/{m}.py" for m in ("scene", "runs", "sde", "streams", "janssen", "store")]
CODE_PRODUCTS = ["pipeline/products.py", "pipeline/janssen.py", "pipeline/store.py"]
CODE_FIGURES = ["pipeline/figures.py"]


def figure_files(name):
    return [f"{FIGURES}/{name}.png", f"{FIGURES}/{name}.pdf"]


ALL_FIGURES = [f for name in config["figures"] for f in figure_files(name)]


rule run_scene:
    """One scene file -> one result file (NetCDF, written atomically by the CLI)."""
    input:
        scene="params/scenes/{scene}.yaml",
        code=CODE_RUN,
    output:
        f"{RUNS}/{{scene}}.nc",
    log:
        "data/logs/run_{scene}.log",
    shell:
        "binstress run {input.scene} -o {output} 2> {log}"


rule moments:
    """Ensemble mean and std with Monte Carlo errors, beside the exact moments."""
    input:
        run=f"{RUNS}/{{scene}}.nc",
        code=CODE_PRODUCTS,
    output:
        f"{PRODUCTS}/{{scene}}_moments.nc",
    log:
        "data/logs/moments_{scene}.log",
    shell:
        "binstress reduce moments {input.run} -o {output} 2> {log}"
