# A tiny workflow configuration for the end-to-end test (coarse grids, few realizations).
zeta: 0.1
effects:
  none: "{}"
  both: "{internal_friction: {zeta: ZETA}, wall_friction: {zeta: ZETA}}"
figures:
  janssen_moments: {friction: sde_friction, density: sde_density}
  fig2a: {scene: profile, effects: none, walls: [paper, coulomb], phi: [30], delta: [15]}
  fig5: {scene: fluct, effects: both, walls: [paper], phi: [30], delta: [15, 5]}
  fig7: {scene: fig7, walls: [paper]}
