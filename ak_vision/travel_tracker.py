"""How far the robot has travelled since a reference pose, from successive pose estimates.

Heading change accumulates across +-pi by unwrapping each new yaw against the previous one, so
successive updates must differ by less than pi in heading (at 50 Hz, or even 2 Hz, a NAO turn is
far below that). update() ignores NotVisible results, so the last seen pose is kept.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .pose_estimator import NotVisible


@dataclass(frozen=True)
class Travel:
    distance: float          # m, straight-line floor distance from the reference position
    forward: float           # m, displacement along the reference heading
    left: float              # m, displacement to the left of the reference heading
    heading_change: float    # rad, unwrapped (a full left turn gives +2 pi)
    distance_std: float      # m, from the two poses' covariances (nan if unknown)


def _pose3(pose) -> tuple[np.ndarray, np.ndarray | None]:
    """(x, y, yaw) and an optional 3x3 covariance from an Estimate-like object or a 3-sequence."""
    if hasattr(pose, "x") and hasattr(pose, "yaw"):
        cov = getattr(pose, "covariance", None)
        return np.array([pose.x, pose.y, pose.yaw], float), None if cov is None else np.asarray(cov, float)
    p = np.asarray(pose, dtype=float).reshape(-1)
    if p.size != 3 or not np.all(np.isfinite(p)):
        raise ValueError(f"pose must be (x, y, yaw) finite values or an Estimate, got {pose!r}")
    return p, None


class TravelTracker:
    def __init__(self) -> None:
        self._ref: np.ndarray | None = None
        self._ref_cov: np.ndarray | None = None
        self._last: np.ndarray | None = None
        self._last_cov: np.ndarray | None = None
        self._unwrapped_yaw = 0.0

    @property
    def has_reference(self) -> bool:
        return self._ref is not None

    def set_reference(self, pose) -> None:
        """Start measuring from this pose (an Estimate or (x, y, yaw))."""
        p, cov = _pose3(pose)
        self._ref, self._ref_cov = p, cov
        self._last, self._last_cov = p, cov
        self._unwrapped_yaw = float(p[2])

    def update(self, pose) -> bool:
        """Feed the newest pose; returns False (and changes nothing) for a pose-less result."""
        if self._ref is None:
            raise RuntimeError("TravelTracker.update() before set_reference()")
        if isinstance(pose, NotVisible):
            return False
        p, cov = _pose3(pose)
        self._unwrapped_yaw += math.remainder(p[2] - self._last[2], 2.0 * math.pi)
        self._last, self._last_cov = p, cov
        return True

    def travel(self) -> Travel:
        if self._ref is None:
            raise RuntimeError("TravelTracker.travel() before set_reference()")
        d = self._last[:2] - self._ref[:2]
        c, s = math.cos(self._ref[2]), math.sin(self._ref[2])
        dist = float(math.hypot(d[0], d[1]))
        return Travel(dist, float(c * d[0] + s * d[1]), float(-s * d[0] + c * d[1]),
                      float(self._unwrapped_yaw - self._ref[2]), self._distance_std(d, dist))

    def _distance_std(self, d: np.ndarray, dist: float) -> float:
        if self._ref_cov is None or self._last_cov is None:
            return float("nan")
        cov = self._ref_cov[:2, :2] + self._last_cov[:2, :2]  # independent images
        if dist < 1e-9:
            return float(math.sqrt(max(np.linalg.eigvalsh(cov)[-1], 0.0)))
        g = d / dist
        return float(math.sqrt(max(g @ cov @ g, 0.0)))
