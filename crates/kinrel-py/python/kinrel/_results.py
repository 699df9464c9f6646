"""Result objects: the CLI's JSON documents with attribute access.

Each result keeps the document the library produced (``to_dict()`` returns a copy, equal to
``kinrel … --json``) and exposes its keys as attributes; a key a result does not have (a method
that gives no ``beta``, say) reads as ``None``.
"""

from __future__ import annotations

import copy
from typing import Any, Dict, List, Optional

import numpy as np


class _Document:
    """A JSON document (dict) with its keys as attributes."""

    _data: Dict[str, Any]

    def __init__(self, data: Dict[str, Any]) -> None:
        object.__setattr__(self, "_data", data)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return self._data.get(name)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def keys(self) -> List[str]:
        """The document's keys."""
        return list(self._data)

    def to_dict(self) -> Dict[str, Any]:
        """A deep copy of the document, equal to the CLI's JSON output."""
        return copy.deepcopy(self._data)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._data!r})"


class MethodResult(_Document):
    """One method's result: ``method``, ``pf``, ``pf_ci95``, ``beta``, ``design_points``,
    ``moments``, ``alpha_f``, ``e_alpha0``, ``e_at_pf``, ``evaluations``, ``seconds``, … (the
    entries of ``results`` in ``kinrel analyze --json``; file units)."""


class AnalysisResult(_Document):
    """The reliability at one pose (``kinrel analyze --json``): ``position``, ``q``,
    ``response``, ``e_max``, ``length_unit``, ``angle_unit`` and ``results``, one
    :class:`MethodResult` per method (also by name: ``result["form"]`` or ``result.method("form")``)."""

    @property
    def results(self) -> List[MethodResult]:  # type: ignore[override]
        """Every method's result, in the order run."""
        return [MethodResult(r) for r in self._data["results"]]

    def method(self, name: str) -> MethodResult:
        """The result of the method named ``name`` ("mcs", "form", …)."""
        for r in self._data["results"]:
            if r["method"] == name:
                return MethodResult(r)
        raise KeyError(f"no result of method `{name}`: the methods run are {[r['method'] for r in self._data['results']]}")

    def __getitem__(self, key: str) -> Any:
        if key in self._data:
            return self._data[key]
        return self.method(key)

    @property
    def pf(self) -> Dict[str, Optional[float]]:
        """Each method's probability of failure, by method name."""
        return {r["method"]: r.get("pf") for r in self._data["results"]}


class PathResult(_Document):
    """The reliability along a path (``kinrel path --json``): ``points`` (each with its pose and
    ``results``), ``table`` (the SOFM paper's Eq. 31 accuracy and time per method), ``path_mcs``
    (the series system by Monte Carlo)."""

    def pf(self, method: str) -> np.ndarray:
        """The probability of failure of ``method`` at every point of the path (NaN where the
        method gives none)."""
        out = []
        for p in self._data["points"]:
            v = next((r.get("pf") for r in p["results"] if r["method"] == method), None)
            out.append(np.nan if v is None else v)
        return np.array(out, dtype=np.float64)


class MapResult:
    """A metric over a workspace grid (``kinrel map``).

    ``axes`` maps each spanned axis name ("x", "y", "z") to its nodes; ``values`` maps each
    column ("e_t", "e_r", "dexterity", "pf", "alpha_f", …) to an array of shape
    ``(n_last, …, n_first)`` — ``(n_y, n_x)`` for the xy plane, ready for
    ``matplotlib.pyplot.pcolormesh(x, y, values)`` — with NaN where the node is out of reach.
    """

    def __init__(self, data: Dict[str, Any]) -> None:
        self.plane: str = data["plane"]
        self.offset: float = data["offset"]
        self.axes: Dict[str, np.ndarray] = dict(data["axes"])
        self.values: Dict[str, np.ndarray] = dict(data["values"])
        self.reachable: int = data["reachable"]
        self.nodes: int = data["nodes"]
        self.length_unit: str = data["length_unit"]

    @property
    def columns(self) -> List[str]:
        """The value columns, in the CLI's CSV order."""
        return list(self.values)

    def __getitem__(self, column: str) -> np.ndarray:
        return self.values[column]

    def to_rows(self) -> List[List[float]]:
        """The reachable nodes as the CLI's CSV rows: the coordinates, then every column, in
        grid order (first axis fastest)."""
        names = list(self.axes)
        grids = np.meshgrid(*[self.axes[n] for n in reversed(names)], indexing="ij")
        coords = [g.ravel() for g in reversed(grids)]
        cols = [v.ravel() for v in self.values.values()]
        rows = []
        reach = None
        for c in cols:
            ok = ~np.isnan(c)
            reach = ok if reach is None else (reach | ok)
        if reach is None:
            return rows
        for k in np.flatnonzero(reach):
            rows.append([float(c[k]) for c in coords] + [float(c[k]) for c in cols])
        return rows

    def __repr__(self) -> str:
        return f"MapResult(plane={self.plane!r}, columns={self.columns}, reachable={self.reachable}/{self.nodes})"
