"""Normalised time profiles (phase 0..1 in, 0..1 out) for the swing foot, blends and ramps."""
from __future__ import annotations

import math

RAMP_SHARE = 0.2    # hip-roll compensation ramps in/out over this share of the single support


def smoothstep(u: float) -> float:
    """0 -> 1 with zero slope at both ends."""
    u = min(1.0, max(0.0, u))
    return u * u * (3.0 - 2.0 * u)


def travel_profile(phi: float) -> float:
    """Cycloid: horizontal progress of the swing foot, zero velocity at lift-off and touch-down."""
    phi = min(1.0, max(0.0, phi))
    return phi - math.sin(2.0 * math.pi * phi) / (2.0 * math.pi)


def lift_profile(phi: float) -> float:
    """Swing-foot height over the single support: 0 at both ends, 1 at mid-swing."""
    phi = min(1.0, max(0.0, phi))
    return 0.5 * (1.0 - math.cos(2.0 * math.pi * phi))


def hold_ramp(phi: float) -> float:
    """1 over the middle of the single support, smooth ramps of RAMP_SHARE at each end."""
    return smoothstep(phi / RAMP_SHARE) * smoothstep((1.0 - phi) / RAMP_SHARE)
