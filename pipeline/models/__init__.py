"""The models binstress runs, each behind the same interface (:class:`~.base.Model`).

``janssen`` (closed forms), ``janssen-sde`` (Monte Carlo of the stochastic Janssen
equations) and ``equilibrium`` (the Mohr-Coulomb stress field) each turn a validated scene
into a problem, run a block of realizations into a labelled :class:`xarray.Dataset`, and
finish a combined result. :mod:`.registry` is the one table that names them; the
controllers (:mod:`pipeline.runs`, :mod:`pipeline.ensemble`) call nothing else.
"""
