"""Per-try variation of a world reset, so that repeated tries of one genome are not identical runs.

A TryVariation holds one realisation (the jitter actually applied); TryVariation.sample draws one
from a seeded numpy Generator (the GA's single source of randomness).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
import math

import numpy as np


@dataclass(frozen=True)
class TryVariation:
    start_xy_jitter_m: tuple[float, float] = (0.0, 0.0)  # start offset of the feet midpoint in world [m]
    start_yaw_jitter_rad: float = 0.0                    # start heading about world z [rad]
    friction_scale: float = 1.0                          # floor friction multiplier
    motor_strength_scale: float = 1.0                    # multiplier on every joint's maximum torque
    imu_noise_std: float = 0.0                           # gyro white noise [rad/s]
    accel_noise_std: float = 0.0                         # accelerometer white noise [m/s^2]
    joint_noise_std: float = 0.0                         # joint encoder white noise [rad]

    def __post_init__(self) -> None:
        if len(self.start_xy_jitter_m) != 2:
            raise ValueError(f"start_xy_jitter_m must be (dx, dy), got {self.start_xy_jitter_m!r}")
        object.__setattr__(self, "start_xy_jitter_m", tuple(float(v) for v in self.start_xy_jitter_m))
        for f in fields(self):
            values = getattr(self, f.name)
            for v in (values if isinstance(values, tuple) else (values,)):
                if not math.isfinite(v):
                    raise ValueError(f"TryVariation.{f.name} must be finite, got {values!r}")
        for name in ("friction_scale", "motor_strength_scale"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"TryVariation.{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("imu_noise_std", "accel_noise_std", "joint_noise_std"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"TryVariation.{name} must be >= 0, got {getattr(self, name)!r}")

    @property
    def has_sensor_noise(self) -> bool:
        return self.imu_noise_std > 0 or self.accel_noise_std > 0 or self.joint_noise_std > 0

    @classmethod
    def sample(cls, rng: np.random.Generator, xy_std_m: float = 0.005, yaw_std_rad: float = 0.01,
               friction_spread: float = 0.05, motor_spread: float = 0.03, imu_noise_std: float = 0.005,
               accel_noise_std: float = 0.05, joint_noise_std: float = 0.0005) -> "TryVariation":
        """Gaussian start jitter, uniform scales in [1 - spread, 1 + spread], fixed noise levels."""
        for name, spread in (("friction_spread", friction_spread), ("motor_spread", motor_spread)):
            if not 0.0 <= spread < 1.0:
                raise ValueError(f"{name} must be in [0, 1), got {spread!r}")
        dx, dy = rng.normal(0.0, xy_std_m, size=2)
        return cls(start_xy_jitter_m=(float(dx), float(dy)),
                   start_yaw_jitter_rad=float(rng.normal(0.0, yaw_std_rad)),
                   friction_scale=float(rng.uniform(1.0 - friction_spread, 1.0 + friction_spread)),
                   motor_strength_scale=float(rng.uniform(1.0 - motor_spread, 1.0 + motor_spread)),
                   imu_noise_std=imu_noise_std, accel_noise_std=accel_noise_std,
                   joint_noise_std=joint_noise_std)


    @classmethod
    def from_seed(cls, seed: int) -> "TryVariation":
        """The variation of a try seed (an integer >= 0): drawn by sample() from a Generator on
        SeedSequence(seed, spawn_key=(0,)), so the GA, the sim node and in-process trials agree; the
        sensor noise comes from NaoWorld.reset(seed=seed), an independent stream."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"try seed must be an integer >= 0, got {seed!r}")
        sequence = np.random.SeedSequence(int(seed), spawn_key=(VARIATION_STREAM,))
        return cls.sample(np.random.Generator(np.random.PCG64(sequence)))


VARIATION_STREAM = 0  # child stream of a try seed that draws its variation
NO_VARIATION = TryVariation()
