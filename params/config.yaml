# What `snakemake --cores 2` builds: every figure below, from the scenes in params/scenes/.
# Runs are named {wall}_{effects}_phi{phi}_delta{delta}_zeta{zeta}; `effects` names an entry
# of `effects` here. Sweeps are the lists under each figure (phi, delta, and zeta, which
# defaults to the `zeta` below): one job per point.

zeta: 0.1
effects:
  none: "{}"
  both: "{internal_friction: {zeta: ZETA}, wall_friction: {zeta: ZETA}}"
  internal: "{internal_friction: {zeta: ZETA}}"
  wall: "{wall_friction: {zeta: ZETA}}"

figures:
  janssen_moments:
    friction: janssen_friction
    density: janssen_density
  fig2a: {scene: profile, effects: none, walls: [paper, coulomb], phi: [30], delta: [15]}
  fig2b: {scene: profile, effects: both, walls: [paper, coulomb], phi: [30], delta: [15]}
  fig3: {scene: profile, effects: [none, both], walls: [paper, coulomb], phi: [30], delta: [15]}
  fig4a: {scene: profile, effects: both, walls: [paper], phi: [15, 20, 25, 30], delta: [15]}
  # phi = 15 with delta = 15 is not admissible on a Coulomb wall (delta < 13.19 there)
  fig4a_coulomb: {scene: profile, effects: both, walls: [coulomb], phi: [20, 25, 30], delta: [15]}
  fig4b: {scene: profile, effects: both, walls: [paper, coulomb], phi: [30], delta: [5, 10, 15]}
  fig5: {scene: fluct, effects: both, walls: [paper, coulomb], phi: [30], delta: [15, 5]}
  # beyond the paper: the fluctuations against the spread of the random friction
  fig5_zeta: {scene: fluct, effects: both, walls: [paper], phi: [30], delta: [15], zeta: [0.05, 0.1, 0.2]}
  fig6: {scene: fluct, effects: [none, both, internal, wall], walls: [paper, coulomb], phi: [30], delta: [15]}
  fig7: {scene: fig7, walls: [paper]}   # the run is params/scenes/fig7.yaml as it stands
  # silo design loads in kPa (binstress loads, docs/loads.md): the EN 1991-4 load cases
  # and the stochastic wall pressure of a wheat silo with random wall friction
  loads: {scene: wheat_stochastic}
  # hoppers by Jenike's radial stress field (docs/hopper.md): the cone's mass-flow chart and
  # P(funnel flow) against the design margin for random wall friction
  hopper_charts: {}
  # the q-model beside the continuum (docs/qmodel.md): its P(v) against depth, the paper's
  # Figure 7 contrast, and the short bin of Mueth et al. (1998)
  qmodel_distribution: {scene: qmodel_deep}
  qmodel_contrast:
    scenes: [fig7, fig7_field, qmodel_fig7]
    labels: ["continuum, node-wise friction", "continuum, friction field ell 0.1", "q-model, 50 sites, 50 widths"]
  short_bin:
    scenes: [shortbin_friction, shortbin_density, shortbin_density_field, qmodel_shortbin]
    labels: ["continuum, random friction", "continuum, random density", "continuum, density field ell 0.1", "q-model, walls"]
  # beyond the paper: correlated friction (binstress study field-beyond, committed result)
  field_beyond: {}
  # round (axisymmetric) bins beside the plane slot (binstress study round-bins, committed)
  round_bins: {}
  # what accuracy costs (docs/accuracy.md), drawn from the committed study results under
  # data/benchmarks/; `snakemake --cores 2 studies` reruns the studies (binstress study NAME)
  accuracy: {}       # work-precision: error vs seconds, deterministic solver
  noise_grid: {}     # noise-grid: fluctuation amplitude vs dx
  field_grid: {}     # field-grid: the same with correlated friction, beside the node-wise
  sde_accuracy: {}   # sde-accuracy: EM / Milstein errors, Monte Carlo error
