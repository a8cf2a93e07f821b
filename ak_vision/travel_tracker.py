"""How far the robot has travelled since a reference pose, from successive pose estimates.

Heading change accumulates across +-pi by unwrapping each new yaw against the previous one, so
successive updates must differ by less than pi in heading (at 50 Hz, or even 2 Hz, a NAO turn is
far below that). update() ignores NotVisible results, so the last seen pose is kept.

The estimator measures the hat centre, which sits `hat_offset` (x forward, y left, m) from the point
whose travel is wanted (e.g. the feet midpoint, the `world` origin convention). With the offset
given, every pose is moved to that point first, so turning in place about it gives distance 0
instead of the hat's arc (2 |offset| sin(turn / 2): 4.8 cm for 90 deg with the sim's 0.034 m).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Union

import numpy as np

from .pose_estimator import Estimate, NotVisible

PoseLike = Union[Estimate, Sequence[float]]


@dataclass(frozen=True)
class Travel:
    distance: float          # m, straight-line floor distance from the reference position
    forward: float           # m, displacement along the reference heading
    left: float              # m, displacement to the left of the reference heading
    heading_change: float    # rad, unwrapped (a full left turn gives +2 pi)
    distance_std: float      # m, from the two poses' covariances (nan if unknown)


def _pose3(pose: PoseLike) -> tuple[np.ndarray, np.ndarray | None]:
    """(x, y, yaw) and an optional 3x3 covariance from an Estimate-like object or a 3-sequence."""
    cov = None
    if hasattr(pose, "x") and hasattr(pose, "yaw"):
        cov = getattr(pose, "covariance", None)
        cov = None if cov is None else np.asarray(cov, float).reshape(3, 3)
        p = np.array([pose.x, pose.y, pose.yaw], float)
    else:
        p = np.asarray(pose, dtype=float).reshape(-1)
    if p.size != 3 or not np.all(np.isfinite(p)):
        raise ValueError(f"pose must be (x, y, yaw) finite values or an Estimate, got {pose!r}")
    return p, cov


class TravelTracker:
    def __init__(self, hat_offset: tuple[float, float] = (0.0, 0.0)) -> None:
        offset = np.asarray(hat_offset, dtype=float).reshape(-1)
        if offset.size != 2 or not np.all(np.isfinite(offset)):
            raise ValueError(f"hat_offset must be (forward, left) finite metres, got {hat_offset!r}")
        self.hat_offset = offset
        self._ref: np.ndarray | None = None
        self._ref_cov: np.ndarray | None = None
        self._last: np.ndarray | None = None
        self._last_cov: np.ndarray | None = None
        self._unwrapped_yaw = 0.0

    @property
    def has_reference(self) -> bool:
        return self._ref is not None

    def _reference_point(self, pose: PoseLike) -> tuple[np.ndarray, np.ndarray | None]:
        """Pose of the tracked point (hat pose minus the rotated hat_offset), covariance propagated."""
        p, cov = _pose3(pose)
        ox, oy = self.hat_offset
        c, s = math.cos(p[2]), math.sin(p[2])
        q = np.array([p[0] - (ox * c - oy * s), p[1] - (ox * s + oy * c), p[2]])
        if cov is None:
            return q, None
        jac = np.array([[1.0, 0.0, ox * s + oy * c], [0.0, 1.0, -ox * c + oy * s], [0.0, 0.0, 1.0]])
        return q, jac @ cov @ jac.T

    def set_reference(self, pose: PoseLike) -> None:
        """Start measuring from this pose (an Estimate or (x, y, yaw))."""
        p, cov = self._reference_point(pose)
        self._ref, self._ref_cov = p, cov
        self._last, self._last_cov = p, cov
        self._unwrapped_yaw = float(p[2])

    def update(self, pose: PoseLike | NotVisible) -> bool:
        """Feed the newest pose; returns False (and changes nothing) for a pose-less result."""
        if self._ref is None:
            raise RuntimeError("TravelTracker.update() before set_reference()")
        if isinstance(pose, NotVisible):
            return False
        p, cov = self._reference_point(pose)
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
