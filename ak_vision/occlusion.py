"""How much a partly hidden disc's centroid may have moved, from how much of its area is missing.

Hiding an area fraction f of a disc of radius r moves the centroid by f / (1 - f) * d, where d <= r
is the distance of the hidden part's centroid from the disc centre; d = r is the worst case (a thin
cut at the rim), so f / (1 - f) * r is used as a 1-sigma bound, isotropic because the direction of
the cut is unknown. Two references for the missing area, each with a dead band for the scatter of
unhidden discs (renderer edge rules, noise):
- the expected disc area at marker_height (absolute: unhidden ratios 0.95-1.12 were measured);
- the other disc, scaled by the expected areas (relative: both discs share the camera and renderer).
"""
from __future__ import annotations

import math

ABSOLUTE_DEADBAND = 0.05
PAIR_DEADBAND = 0.03
MAX_FRACTION = 0.9


def missing_fraction(area_ratio: float, deadband: float) -> float:
    """Area fraction taken as hidden for an area ratio (measured / reference)."""
    return min(max(0.0, 1.0 - area_ratio - deadband), MAX_FRACTION)


def occlusion_std(fraction: float, radius_px: float) -> float:
    """1-sigma centroid displacement [px] for a hidden area fraction of a disc of radius_px."""
    fraction = min(max(fraction, 0.0), MAX_FRACTION)
    return fraction / (1.0 - fraction) * radius_px


def pair_ratios(area_a: float, expected_a: float, area_b: float, expected_b: float) -> tuple[float, float]:
    """Each disc's area relative to the other's (both normalised by their expected areas)."""
    rel = (area_a / expected_a) / (area_b / expected_b)
    return min(rel, 1.0) if math.isfinite(rel) else 0.0, min(1.0 / rel, 1.0) if rel > 0 else 0.0
