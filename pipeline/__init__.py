"""binstress: loads and load fluctuations in bins of granular material.

Reproduces and extends E. B. Pitman, *Forces on bins: the effect of random friction* (1997):
Janssen theory and its stochastic forms (:mod:`pipeline.janssen`),
scenes (:mod:`pipeline.scene`), runs to labelled xarray datasets (:mod:`pipeline.runs`) and
NetCDF results with provenance (:mod:`pipeline.store`).
"""

from . import jitcache

jitcache.configure()  # before any kernel is compiled or loaded (pipeline.jitcache says why)

__all__ = ["__version__"]


def __getattr__(name: str):
    # the version is looked up when asked for: importlib.metadata costs a tenth of a
    # second, which the command's entry (pipeline.entry) should not wait for
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            v = version("binstress")
        except PackageNotFoundError:  # a source tree that was never installed
            v = "0+unknown"
        globals()["__version__"] = v
        return v
    raise AttributeError(f"module 'pipeline' has no attribute {name!r}")
