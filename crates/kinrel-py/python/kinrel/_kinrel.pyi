"""Type stubs of the native module kinrel._kinrel (see the docstrings of each object)."""

from os import PathLike
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._results import AnalysisResult, MapResult, PathResult

_Path = Union[str, PathLike]
_Vec = Union[Sequence[float], npt.NDArray[np.float64]]
_Names = Union[str, Sequence[str]]

__version__: str

class KinrelError(Exception):
    """Base class of kinrel's errors that are not value errors."""

class StudyError(ValueError):
    """A study or robot file (or text) that cannot be parsed or has a value out of its domain."""

class InputError(ValueError):
    """A value given from Python out of its domain (shape, NaN, joint count, limits)."""

class UnreachableError(ValueError):
    """A target out of the robot's reach within its joint limits."""

class MethodError(KinrelError):
    """A method that cannot answer here (singular, not applicable, not converged, cancelled)."""

class FileError(OSError):
    """A file that cannot be read."""

class Robot:
    """A serial robot (file units: length_unit, angle_unit)."""

    @staticmethod
    def dh(
        rows: Sequence[Union[Sequence[float], Dict[str, Any]]],
        convention: str = "standard",
        length_unit: str = "m",
        angle_unit: str = "rad",
        name: Optional[str] = None,
        home: Optional[_Vec] = None,
    ) -> Robot:
        """A robot from DH rows: (a, d, alpha[, theta]) or dicts with a, d, alpha, theta, kind, limits."""
    @staticmethod
    def from_urdf(
        path: _Path,
        base_link: str,
        tip_link: str,
        length_unit: str = "m",
        angle_unit: str = "rad",
        name: Optional[str] = None,
        home: Optional[_Vec] = None,
    ) -> Robot:
        """A robot from a URDF file, the chain from base_link to tip_link."""
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int:
        """Independent joints: the length of every q (a URDF joint with <mimic> is derived)."""
    @property
    def joint_names(self) -> List[str]:
        """Every joint's name, base to tip, the joints that mimic others included."""
    @property
    def length_unit(self) -> str: ...
    @property
    def angle_unit(self) -> str: ...
    @property
    def home(self) -> npt.NDArray[np.float64]: ...
    def fk(self, q: _Vec) -> npt.NDArray[np.float64]:
        """The 4×4 end-effector pose at q (one value per independent joint)."""
    def fk_many(self, Q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """n×dof configurations → n×4×4 poses (parallel, GIL released)."""
    def jacobian(self, q: _Vec) -> npt.NDArray[np.float64]:
        """The 6×dof geometric Jacobian, rows [ω; v], by independent joint (a mimic's column
        added to its master's times the multiplier)."""
    def ik(
        self,
        position: _Vec,
        orientation: Optional[npt.ArrayLike] = None,
        starts: Optional[int] = None,
        seed: Optional[int] = None,
        from_q: Optional[_Vec] = None,
    ) -> List[Dict[str, Any]]:
        """Every distinct solution within the limits: dicts with q, residual, rotation_residual, converged."""

class Marginal:
    """One input's distribution, file units."""

    @property
    def name(self) -> str: ...
    @property
    def family(self) -> str: ...
    @property
    def mean(self) -> float: ...
    @property
    def std(self) -> float: ...
    @property
    def support(self) -> Tuple[float, float]: ...
    def ppf(self, p: Union[float, npt.ArrayLike]) -> Any:
        """The quantile function."""
    def cdf(self, x: Union[float, npt.ArrayLike]) -> Any:
        """The cumulative distribution function."""
    def pdf(self, x: Union[float, npt.ArrayLike]) -> Any:
        """The density."""
    def sample(self, n: int, seed: int = 0, stream: int = 0) -> npt.NDArray[np.float64]:
        """n samples from stream `stream` of `seed`."""

class ErrorModel:
    """The pose error δp = [δr; δt] as a function of the study's uncertain inputs (file units)."""

    @property
    def input_names(self) -> List[str]: ...
    @property
    def dim(self) -> int: ...
    @property
    def kind(self) -> str: ...
    @property
    def nominal(self) -> npt.NDArray[np.float64]: ...
    @property
    def q(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def position(self) -> npt.NDArray[np.float64]: ...
    @property
    def length_unit(self) -> str: ...
    @property
    def angle_unit(self) -> str: ...
    def linear_map(self) -> npt.NDArray[np.float64]:
        """∂δp/∂x at the nominal inputs, 6×n."""
    def evaluate(self, X: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """n×dim inputs → n×6 pose errors (parallel, GIL released)."""
    def pose_error(self, x: _Vec) -> npt.NDArray[np.float64]:
        """One input vector → its 6 pose errors."""
    def distributions(self, sample_fuzzy_as: str = "triangular") -> List[Marginal]:
        """Each input's distribution as kinrel samples it."""

class Study:
    """A validated study."""

    @staticmethod
    def load(path: _Path) -> Study:
        """Reads and validates a study file."""
    @staticmethod
    def from_toml(text: str, path: Optional[_Path] = None) -> Study:
        """Parses and validates a study's TOML text."""
    @property
    def file(self) -> Path: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def input_names(self) -> List[str]: ...
    @property
    def methods(self) -> List[str]: ...
    @property
    def analyses(self) -> List[Tuple[str, Dict[str, List[float]]]]: ...
    def analyze(
        self,
        position: Optional[_Vec] = None,
        q: Optional[_Vec] = None,
        methods: Optional[_Names] = None,
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        e_max: Optional[float] = None,
        model: Optional[str] = None,
        sample_fuzzy_as: Optional[str] = None,
        target_cov: Optional[float] = None,
        target_pf: Optional[float] = None,
        orientation: Optional[_Vec] = None,
    ) -> AnalysisResult:
        """Reliability at one pose (kinrel analyze --json)."""
    def path(
        self,
        methods: Optional[_Names] = None,
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        e_max: Optional[float] = None,
        model: Optional[str] = None,
        sample_fuzzy_as: Optional[str] = None,
        target_cov: Optional[float] = None,
        target_pf: Optional[float] = None,
    ) -> PathResult:
        """Reliability along the study's [path] (kinrel path --json)."""
    def map(
        self,
        metric: _Names,
        plane: str,
        range: Sequence[float],
        step: float,
        offset: float = 0.0,
        force: bool = False,
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        e_max: Optional[float] = None,
        model: Optional[str] = None,
        sample_fuzzy_as: Optional[str] = None,
        target_cov: Optional[float] = None,
        target_pf: Optional[float] = None,
    ) -> MapResult:
        """A metric over a workspace grid (kinrel map)."""
    def run(self, out_dir: Optional[_Path] = None, force: bool = False) -> Path:
        """Everything the study asks for, written to out_dir as `kinrel run` writes it."""
    def error_model(
        self,
        position: Optional[_Vec] = None,
        q: Optional[_Vec] = None,
        exact: bool = True,
        orientation: Optional[_Vec] = None,
    ) -> ErrorModel:
        """The pose-error model at one pose."""
