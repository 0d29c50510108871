"""The Janssen family: the one-dimensional slice balance of Janssen (1895) and its stochastic
forms (Pitman 1997, section 2).

- :mod:`.closed_forms`: the Janssen mean (eq. jansensoln), the exact moments of the Itô forms
  with random wall friction (eq. randomjansen) and random density (eq. randomdensity), and of
  their Ornstein-Uhlenbeck (correlated) forms;
- :mod:`.sde`: Euler-Maruyama and Milstein ensembles of the Itô forms (numba);
- :mod:`.ou`: ensembles of the Ornstein-Uhlenbeck form, exact AR(1) noise and Heun (numba).

Physics only: nothing here imports the scene, the models or the orchestration.
"""
