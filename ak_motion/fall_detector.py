"""Fall detection from the torso IMU only (orientation and gyro), never from simulator ground truth.

Tilt = angle between the torso's z axis and the world's vertical. A walk may pitch the torso by up
to 20 deg (locus 9) on top of StandInit's 5.7 deg and sway a little, so the thresholds sit well
above that: fallen when the tilt passes FALLEN_TILT, or when it passes FALLING_TILT while still
growing faster than FALLING_RATE (a fall in progress, caught early enough to go limp).
"""
from __future__ import annotations

import math

import numpy as np

FALLEN_TILT = 0.80      # rad (46 deg)
FALLING_TILT = 0.55     # rad (32 deg)
FALLING_RATE = 1.5      # rad/s of tilt growth
UPRIGHT_TILT = 0.35     # rad (20 deg): below it a robot that was put back counts as standing again


def tilt_from_quaternion(q_xyzw) -> float:
    """Angle [rad] between the body z axis and world z for a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in q_xyzw)
    n = x * x + y * y + z * z + w * w
    if not (n > 0.0 and math.isfinite(n)):
        raise ValueError(f"imu_orientation must be a finite non-zero quaternion (x, y, z, w), got {q_xyzw!r}")
    zz = 1.0 - 2.0 * (x * x + y * y) / n
    return math.acos(min(1.0, max(-1.0, zz)))


class FallDetector:
    """Latches once a fall is seen; reset() re-arms it.

    After reset() the detector stays disarmed until the torso reads upright (tilt < UPRIGHT_TILT):
    the robot is reset while it still lies on the floor (ak_motion's ~/reset comes before the world's
    reset, or before a person stands it up), and those readings must not count as a new fall."""

    def __init__(self, fallen_tilt: float = FALLEN_TILT, falling_tilt: float = FALLING_TILT,
                 falling_rate: float = FALLING_RATE) -> None:
        if not (0.0 < falling_tilt <= fallen_tilt < math.pi):
            raise ValueError("need 0 < falling_tilt <= fallen_tilt < pi [rad]")
        self.fallen_tilt = fallen_tilt
        self.falling_tilt = falling_tilt
        self.falling_rate = falling_rate
        self.reset()

    def reset(self) -> None:
        self.armed = False
        self.fallen = False
        self.tilt = 0.0
        self.tilt_rate = 0.0
        self._last: tuple[float, float] | None = None

    def update(self, time: float, imu_orientation, gyro) -> bool:
        """Feed one IMU reading (time [s], quaternion x y z w, gyro [rad/s] in the torso frame)."""
        tilt = tilt_from_quaternion(imu_orientation)
        g = np.asarray(gyro, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gyro must be 3 finite angular rates [rad/s], got {gyro!r}")
        if self._last is not None and time > self._last[0]:
            self.tilt_rate = (tilt - self._last[1]) / (time - self._last[0])
        self._last = (time, tilt)
        self.tilt = tilt
        if not self.armed:
            self.armed = tilt < UPRIGHT_TILT
            return False
        # The gyro's horizontal part bounds how fast the torso can be tipping; it guards the
        # finite difference against a single noisy sample.
        tipping = min(self.tilt_rate, float(math.hypot(g[0], g[1])) + 1e-9)
        if tilt >= self.fallen_tilt or (tilt >= self.falling_tilt and tipping >= self.falling_rate):
            self.fallen = True
        return self.fallen
