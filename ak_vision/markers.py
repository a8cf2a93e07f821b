"""Geometry of the marker hat worn on the robot's head.

A flat white plate (plate_length along the robot's x, plate_width along y) facing up, with a red disc
centred at +separation/2 (front) and a blue disc at -separation/2 (back) along the robot's x axis.
`marker_height` is the height of the disc centres above the floor [m] with the robot in StandInit;
the pose estimator intersects the pixel rays with that plane. `marker_height_std` [m] is its
1-sigma uncertainty (posture sway, calibration), propagated into the pose covariance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

# Initial value from the brief ("about 0.57 m"); overwrite with the value measured in docs/world.md.
DEFAULT_MARKER_HEIGHT = 0.57


@dataclass(frozen=True)
class MarkerGeometry:
    disc_radius: float = 0.02
    separation: float = 0.12
    marker_height: float = DEFAULT_MARKER_HEIGHT
    marker_height_std: float = 0.01
    plate_length: float = 0.18
    plate_width: float = 0.07

    def __post_init__(self) -> None:
        for name in ("disc_radius", "separation", "marker_height", "marker_height_std",
                     "plate_length", "plate_width"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value!r}")
        for name in ("disc_radius", "separation", "plate_length", "plate_width"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"{name} must be > 0 m, got {getattr(self, name)}")
        if self.marker_height_std < 0.0:
            raise ValueError(f"marker_height_std must be >= 0 m, got {self.marker_height_std}")
        if self.separation <= 2.0 * self.disc_radius:
            raise ValueError(f"separation ({self.separation} m) must exceed the disc diameter "
                             f"({2.0 * self.disc_radius} m): the discs would overlap")

    @property
    def disc_area(self) -> float:
        return math.pi * self.disc_radius ** 2
