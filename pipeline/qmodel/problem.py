"""The discrete q-model problem, derived once from a scene (pure data).

Layer d = 1 ... D of L sites: w(d, i) = g(d, i) + sum_j q(d-1, j -> i) w(d-1, j), w(0, .) = 0,
with g a site's own weight (1, or 1 + zeta u with the density effect; u uniform on
[-1/2, 1/2]) and q(d, j -> .) the fractions site j of layer d passes to its N neighbours
below (they sum to 1). N = 2 is the staggered lattice: site j passes to j and j + 1 below
from an even layer, to j - 1 and j from an odd one (the stagger; in a periodic bin a
relabelling of the fixed offset j, j + 1, the same law layer by layer), N = 3 passes to
j - 1, j, j + 1. At a wall, of what a site would pass outside the bin a fraction
``transfer`` is carried by the wall and the rest goes to the edge site; periodic bins wrap.
"""

from __future__ import annotations

from dataclasses import dataclass

# q distributions (the kernel's codes)
FIXED, UNIFORM, DIRICHLET = 0, 1, 2
DISTRIBUTIONS = {"fixed": FIXED, "uniform": UNIFORM, "dirichlet": DIRICHLET}

# Philox streams of the model (pipeline.streams: counter = (layer, site, realization,
# stream)): the density effect's uniforms, and the q draws of component i at attempt k of
# the gamma sampler at STREAM_Q + MAX_ATTEMPTS i + k
STREAM_DENSITY = 1
STREAM_Q = 16
MAX_ATTEMPTS = 16  # Marsaglia-Tsang accepts with probability >= 0.95 for alpha >= 1


@dataclass(frozen=True)
class QProblem:
    """A q-model lattice problem (weights in units of one site's own mean weight).

    Attributes
    ----------
    width : int
        Sites in a layer, L.
    depth : int
        Layers, D.
    neighbours : int
        N, the sites below a site passes weight to (2 or 3).
    distribution : int
        FIXED (q = 1/N), UNIFORM (uniform on the simplex, Dirichlet(1, ..., 1)) or DIRICHLET.
    alpha : float
        The Dirichlet parameter (1 for UNIFORM; unused for FIXED).
    periodic : bool
        Periodic bin (no walls).
    transfer : float
        Fraction of what would leave the bin that a wall carries (walls only).
    zeta : float
        Relative spread of a site's own weight (0: every site weighs 1).
    """

    width: int
    depth: int
    neighbours: int
    distribution: int
    alpha: float
    periodic: bool
    transfer: float
    zeta: float

    @property
    def cells(self) -> int:
        """Site updates of a realization."""
        return self.width * self.depth
