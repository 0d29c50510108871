# snakemake --profile profiles/slurm : one SLURM job per workflow job (sweep point, product,
# figure). Needs `pip install snakemake-executor-plugin-slurm`; edit account/partition.
executor: slurm
jobs: 100
latency-wait: 30
retries: 1
default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  runtime: 60        # minutes
  mem_mb: 4000
  cpus_per_task: 4
set-threads:
  run_point: 4
  run_scene: 4
