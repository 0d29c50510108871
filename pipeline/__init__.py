"""binstress: loads and load fluctuations in bins of granular material.

Reproduces and extends E. B. Pitman, *Forces on bins: the effect of random friction* (1997):
Janssen theory and its stochastic forms (:mod:`pipeline.janssen`),
scenes (:mod:`pipeline.scene`), runs to labelled xarray datasets (:mod:`pipeline.runs`) and
NetCDF results with provenance (:mod:`pipeline.store`).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("binstress")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

from . import jitcache

jitcache.configure()  # before any kernel is compiled or loaded (pipeline.jitcache says why)

__all__ = ["__version__"]
