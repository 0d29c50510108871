# binstress workflow: scenes -> runs -> products -> figures, every step through the CLI.
# Configuration: params/config.yaml (validated against params/config.schema.yaml).
from snakemake.utils import min_version, validate

min_version("8.0")


configfile: "params/config.yaml"


report: "pipeline/rules/report/workflow.rst"


validate(config, "params/config.schema.yaml")


include: "pipeline/rules/common.smk"
include: "pipeline/rules/janssen.smk"
include: "pipeline/rules/figures.smk"
include: "pipeline/rules/loads.smk"
include: "pipeline/rules/hopper.smk"
include: "pipeline/rules/qmodel.smk"


rule all:
    input:
        ALL_FIGURES,
    default_target: True


onsuccess:
    print(f"binstress: figures in {FIGURES}/: " + ", ".join(sorted(config["figures"])))
