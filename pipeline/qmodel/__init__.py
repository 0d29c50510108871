"""The q-model of Coppersmith, Liu, Majumdar, Narayan and Witten (1996), the discrete model
Pitman (1997) sets his continuum beside: scalar weights on a lattice, each site passing its
weight to the sites below in random fractions q.

- :mod:`.problem`: the discrete problem (lattice, distribution of q, walls) and its streams;
- :mod:`.kernel`: the march down the layers, realizations innermost (numba).

Physics only: nothing here imports the scene, the models or the orchestration.
"""
