"""Colour scores for the red and blue discs, robust to shading and to blending with the white plate.

The score of a pixel for a colour is the primary channel minus the larger other channel, in grey
levels (red: r - max(g, b); blue: b - max(r, g)). Grey floor and white plate score about 0 at any
brightness, and a pixel that is a fraction a of disc and 1 - a of plate or floor scores about
a * (score of pure disc): the score is a coverage measure, which the area-weighted centroid uses.
A hue gate (the two other channels about equal) rejects orange, magenta, cyan and the like.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CHANNEL = {"r": 0, "g": 1, "b": 2}


@dataclass(frozen=True)
class ColourSpec:
    """One marker colour: the dominant channel and the seed thresholds (grey levels, 0..255)."""
    name: str
    primary: str
    seed_contrast: float = 60.0   # min score of a seed pixel; about 5 sigma above 8/255 noise
    hue_tolerance: float = 0.5    # max |other1 - other2| / score of a seed pixel

    def __post_init__(self) -> None:
        if self.primary not in CHANNEL:
            raise ValueError(f"primary must be one of {sorted(CHANNEL)}, got {self.primary!r}")
        if not 0.0 < self.seed_contrast < 255.0:
            raise ValueError(f"seed_contrast must be in (0, 255) grey levels, got {self.seed_contrast}")
        if self.hue_tolerance <= 0.0:
            raise ValueError(f"hue_tolerance must be > 0, got {self.hue_tolerance}")

    @property
    def others(self) -> tuple[int, int]:
        p = CHANNEL[self.primary]
        o = [c for c in range(3) if c != p]
        return o[0], o[1]


RED = ColourSpec("red", "r")
BLUE = ColourSpec("blue", "b")


def colour_score(rgb: np.ndarray, spec: ColourSpec) -> np.ndarray:
    """Score image (int16, grey levels) of an RGB uint8 image or image patch."""
    a, b = spec.others
    primary = rgb[..., CHANNEL[spec.primary]].astype(np.int16)
    return primary - np.maximum(rgb[..., a], rgb[..., b]).astype(np.int16)


def seed_mask(rgb: np.ndarray, spec: ColourSpec) -> np.ndarray:
    """Pixels that are confidently of this colour (bool)."""
    a, b = spec.others
    primary = rgb[..., CHANNEL[spec.primary]].astype(np.int16)
    oa = rgb[..., a].astype(np.int16)
    ob = rgb[..., b].astype(np.int16)
    score = primary - np.maximum(oa, ob)
    return (score >= spec.seed_contrast) & (np.abs(oa - ob) <= spec.hue_tolerance * score)
