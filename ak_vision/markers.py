"""Geometry of the marker hat worn on the robot's head.

A flat white plate (plate_length along the robot's x, plate_width along y) facing up, with a red disc
centred at +separation/2 (front) and a blue disc at -separation/2 (back) along the robot's x axis.
`marker_height` is the height above the floor [m] of the midpoint of the two disc top-face centres
with the robot in its measuring posture (StandInit). `hat_pitch` [rad] is the hat's forward tilt
about the robot's y axis in that posture (REP-103 sign: positive = front disc lower); it puts the
red disc (separation/2) sin(hat_pitch) below and the blue disc as much above marker_height. The
*_std fields are 1-sigma uncertainties (posture sway, calibration) propagated into the covariance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

# Measured in the simulated world (urdf/nao.urdf, NaoWorld.link_pose("marker_hat") at StandInit:
# hat frame z 0.56356 m, pitched 0.100 rad with the torso; disc top faces 0.004 m above the hat frame).
DEFAULT_MARKER_HEIGHT = 0.5675
DEFAULT_HAT_PITCH = 0.10
# Hat centre (disc midpoint) ahead of the feet midpoint in StandInit [m], same measurement:
# disc centres at x 0.0939 / -0.0255 with the feet midpoint at the origin (TravelTracker hat_offset).
SIM_HAT_FORWARD_OFFSET = 0.0342


@dataclass(frozen=True)
class MarkerGeometry:
    disc_radius: float = 0.02
    separation: float = 0.12
    marker_height: float = DEFAULT_MARKER_HEIGHT
    marker_height_std: float = 0.01
    hat_pitch: float = DEFAULT_HAT_PITCH
    hat_pitch_std: float = 0.02
    plate_length: float = 0.18
    plate_width: float = 0.07

    def __post_init__(self) -> None:
        for name in ("disc_radius", "separation", "marker_height", "marker_height_std", "hat_pitch",
                     "hat_pitch_std", "plate_length", "plate_width"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value!r}")
        for name in ("disc_radius", "separation", "plate_length", "plate_width"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"{name} must be > 0 m, got {getattr(self, name)}")
        if self.marker_height_std < 0.0 or self.hat_pitch_std < 0.0:
            raise ValueError(f"marker_height_std and hat_pitch_std must be >= 0, got "
                             f"{self.marker_height_std}, {self.hat_pitch_std}")
        if abs(self.hat_pitch) >= math.pi / 4.0:
            raise ValueError(f"hat_pitch must be in (-pi/4, pi/4) rad (the plate faces up), got {self.hat_pitch}")
        if self.separation <= 2.0 * self.disc_radius:
            raise ValueError(f"separation ({self.separation} m) must exceed the disc diameter "
                             f"({2.0 * self.disc_radius} m): the discs would overlap")

    @property
    def disc_area(self) -> float:
        return math.pi * self.disc_radius ** 2

    def disc_heights(self, marker_height: float, hat_pitch: float) -> tuple[float, float]:
        """Heights of the red and blue disc centres [m] for a given midpoint height and tilt."""
        drop = 0.5 * self.separation * math.sin(hat_pitch)
        return marker_height - drop, marker_height + drop

    def floor_separation(self, hat_pitch: float) -> float:
        """Horizontal distance of the disc centres [m] (shortened by the tilt)."""
        return self.separation * math.cos(hat_pitch)
