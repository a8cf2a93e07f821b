"""The "dead by construction" test: a genome whose planned walk cannot finish within the timeout.

The planner is injected (ak_motion.footsteps.planned_duration(genome, primitive, target) -> s in
process; over ROS the orchestrator may pass a function that asks the walk node), so the GA core
does not depend on the walk engine.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping

from nao_evo.controllers import ControllerTarget

PlannedDuration = Callable[[Mapping[str, float], str, float], float]


def duration_viability(planned_duration: PlannedDuration, target: ControllerTarget,
                       timeout_s: float) -> Callable[[Mapping[str, float]], bool]:
    """viable(genome): the planned duration of the target motion is finite and <= timeout_s."""
    if not (math.isfinite(timeout_s) and timeout_s > 0):
        raise ValueError(f"timeout_s must be a positive number of seconds, got {timeout_s!r}")

    def viable(genome: Mapping[str, float]) -> bool:
        duration = planned_duration(genome, target.controller, target.target)
        return math.isfinite(duration) and duration <= timeout_s

    return viable
