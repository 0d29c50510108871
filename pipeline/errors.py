"""Every exception and warning binstress raises, in one place.

A leaf module: it imports nothing from the package, so the physics modules can raise these
without importing orchestration. The command line maps them to exit codes: the input
errors (:class:`SceneError` and its kinds) to 2, the runtime failures to 1.
"""

from __future__ import annotations


class SceneError(ValueError):
    """A scene that cannot be run; the one-line message names key, value and what is allowed."""


class InadmissibleSceneError(SceneError):
    """A scene whose parameters leave the hyperbolic, admissible regime (a bound is named)."""


class UnsafePathError(SceneError):
    """A path that would escape the folder it must stay in."""


class ResultFileError(SceneError):
    """A result file that cannot be read as one (missing, empty, not NetCDF, too large)."""


class OutputPathError(SceneError):
    """An output path that cannot be written (a folder, under a file, not writable)."""


class LockedError(RuntimeError):
    """Another run is writing the same output."""


class SchedulerError(RuntimeError):
    """No Dask scheduler answered at the given address."""


class NonFiniteError(FloatingPointError):
    """A march produced NaN or inf; the message says where (realization, depth, node)."""


class NonFiniteStressError(NonFiniteError):
    """The equilibrium march produced NaN or inf; the message says where."""


class CapWarning(UserWarning):
    """Many states needed the return map onto the capped cone."""


class ResolutionWarning(UserWarning):
    """A correlation length below the grid spacing: the field is not resolved by the grid."""


class AccuracyWarning(UserWarning):
    """A depth step that a scheme takes stably but inaccurately (the bound is named)."""


class PrecisionWarning(UserWarning):
    """A float32 run whose rounding error is estimated to pass the scheme's error."""


class UnboundedMomentWarning(RuntimeWarning):
    """eps^2 >= 2 alpha: the second moment of the friction-noise SDE grows without bound."""


class ShardWarning(UserWarning):
    """Shards left by an earlier run were not reused (another computation's, or damaged)."""
