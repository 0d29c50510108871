# The stochastic Janssen figure: exact moments against Monte Carlo, both noise kinds.

JM = config["figures"].get("janssen_moments")


rule figure_janssen_moments:
    input:
        friction=f"{PRODUCTS}/{JM['friction']}_moments.nc",
        density=f"{PRODUCTS}/{JM['density']}_moments.nc",
        code=CODE_FIGURES,
    output:
        figure_files("janssen_moments"),
    log:
        "data/logs/figure_janssen_moments.log",
    shell:
        "binstress plot janssen-moments {input.friction} {input.density} "
        "-o {FIGURES}/janssen_moments.png > {log} 2>&1"
