# What `snakemake --cores 2` builds: every figure listed here, from the scenes it names.
# Scene files live in params/scenes/<name>.yaml.
figures:
  janssen_moments:
    friction: janssen_friction
    density: janssen_density
