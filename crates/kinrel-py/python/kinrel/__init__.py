"""kinrel: kinematic reliability of robotic manipulators, from Python.

How reliably does a manipulator reach where it is told, given joint clearances, actuator errors
and link tolerances? This package is the Rust library kinrel as a native module: the same
numbers as the ``kinrel`` command line (same seed, same bits), numpy arrays in and out.

- :class:`Study` — a study file (TOML): ``analyze``, ``path``, ``map``, ``error_model``.
- :class:`Robot` — a serial robot from DH rows or URDF: ``fk``, ``fk_many``, ``jacobian``, ``ik``.
- :class:`ErrorModel` — the pose error as a vectorised function of the uncertain inputs, for
  other tools' algorithms (OpenTURNS, SALib, …), with each input's :class:`Marginal`.

Values are in the study's file units (its length unit and angle unit), as in the CLI's output.
Errors are raised as :class:`StudyError`, :class:`InputError`, :class:`UnreachableError`
(all ``ValueError``), :class:`MethodError` (a :class:`KinrelError`) and :class:`FileError`
(an ``OSError``), with the library's messages.
"""

from ._kinrel import (
    ErrorModel,
    FileError,
    InputError,
    KinrelError,
    Marginal,
    MethodError,
    Robot,
    Study,
    StudyError,
    UnreachableError,
    __version__,
)
from ._results import AnalysisResult, MapResult, MethodResult, PathResult

__all__ = [
    "AnalysisResult",
    "ErrorModel",
    "FileError",
    "InputError",
    "KinrelError",
    "MapResult",
    "Marginal",
    "MethodError",
    "MethodResult",
    "PathResult",
    "Robot",
    "Study",
    "StudyError",
    "UnreachableError",
    "__version__",
]
