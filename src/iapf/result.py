"""What a planning run returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .field.simulate import TrapEvent
from .metrics import Metrics
from .status import Status

__all__ = ["PlanResult"]


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Outcome of :func:`iapf.plan`.

    Attributes
    ----------
    status : Status
        Truthy only when the goal was reached.
    method : str
        The name of the registered planner that ran (:data:`iapf.planners.PLANNERS`).
    path : (N, 2) float64
        Robot positions in metres, start first.
    targets : (K, 2) float64
        Intermediate target points the run used, in order (empty for the classic APF).
    trap_events : tuple of TrapEvent
    metrics : Metrics
    config : object
        The frozen config the run used.
    reference_path : (M, 2) float64 or None
        The A* path the targets came from, metres.
    forces : (N - 1, 2) float64
        Resultant force at each step (empty for ``astar``).
    target_index : (N - 1,) int64 or None
        The target each step headed for, as an index into ``targets`` (-1: the goal, when
        the run had no targets).
    attraction : (N - 1, 2) float64 or None
        The point each step was attracted to: the goal, or for the improved method with
        targets the look-ahead point on the chain of targets.
    """

    status: Status
    method: str
    path: NDArray[np.float64]
    targets: NDArray[np.float64]
    trap_events: tuple[TrapEvent, ...]
    metrics: Metrics
    config: Any
    reference_path: NDArray[np.float64] | None = None
    forces: NDArray[np.float64] | None = None
    target_index: NDArray[np.int64] | None = None
    attraction: NDArray[np.float64] | None = None

    def __bool__(self) -> bool:
        return bool(self.status)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary: status, method, path, targets, trap events, measures."""
        return {
            "status": self.status.value,
            "method": self.method,
            "path": self.path.tolist(),
            "targets": self.targets.tolist(),
            "trap_events": [{"iteration": t.iteration, "xy": list(t.xy)} for t in self.trap_events],
            **self.metrics.as_dict(),
        }
