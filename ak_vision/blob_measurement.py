"""Sub-pixel measurement of one colour blob: area-weighted centroid, moments and centroid covariance.

Each pixel near the blob gets a weight w = clip(score / full_score, 0, 1), its estimated disc coverage
(see colour_segmentation). full_score is the median score of the blob's seed pixels, so the weights
adapt to the rendered shading. Centroid = sum(w p) / sum(w); soft area = sum(w) [px^2].
Noise model: the score noise sigma is measured (robust MAD) on the ring of pixels around the blob;
a weight error dw on pixel i moves the centroid by dw (p_i - c) / sum(w), so
Cov(c) = sigma_w^2 sum_i (p_i - c)(p_i - c)^T / sum(w)^2 over the support, plus a floor for the
digitisation of hard-edged renders (QUANTISATION_STD).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .colour_segmentation import ColourSpec, colour_score

RING_MARGIN = 3             # px around the seed bounding box used for the support and the noise ring
# px, 1-sigma centroid error per axis of a hard-edged disc of ~7 px radius: RMS 0.065-0.070 px
# measured on 120 discs in PyBullet TinyRenderer images (0.04 px on hard-edged numpy renders).
QUANTISATION_STD = 0.07
MIN_RING_PIXELS = 12


@dataclass(frozen=True)
class BlobMeasurement:
    centroid: np.ndarray      # (u, v) px
    covariance: np.ndarray    # 2x2 px^2, from pixel noise and digitisation only
    area: float               # soft area, px^2
    seed_area: int            # seed pixels, px^2
    moments: np.ndarray       # 2x2 weighted second central moments, px^2
    noise_sigma: float        # measured score noise, grey levels
    touches_border: bool


def dilate3(mask: np.ndarray) -> np.ndarray:
    """Binary dilation by a 3x3 square (numpy shifts: faster than scipy.ndimage for small masks)."""
    out = mask.copy()
    out[1:, :] |= mask[:-1, :]
    out[:-1, :] |= mask[1:, :]
    rows = out.copy()
    out[:, 1:] |= rows[:, :-1]
    out[:, :-1] |= rows[:, 1:]
    return out


def measure_blob(patch: np.ndarray, seed: np.ndarray, origin: tuple[int, int], image_shape: tuple[int, int],
                 spec: ColourSpec) -> BlobMeasurement:
    """Measure the blob whose seed pixels are `seed` (bool, same size as the RGB `patch`).

    origin = (u, v) of the patch's top-left pixel in the image; image_shape = (height, width).
    The patch must extend at least RING_MARGIN px beyond the seed where the image allows.
    """
    score = colour_score(patch, spec).astype(float)
    support = dilate3(dilate3(seed))  # includes the anti-aliased rim pixels below the seed threshold
    full_score = float(np.median(score[seed]))
    raw = score / full_score
    w = np.clip(raw, 0.0, 1.0) * support
    area = float(w.sum())
    u0, v0 = origin
    vv, uu = np.mgrid[v0:v0 + patch.shape[0], u0:u0 + patch.shape[1]].astype(float)
    cu = float((w * uu).sum() / area)
    cv = float((w * vv).sum() / area)
    du, dv = uu - cu, vv - cv
    moments = np.array([[(w * du * du).sum(), (w * du * dv).sum()],
                        [(w * du * dv).sum(), (w * dv * dv).sum()]]) / area
    ring = score[~support]
    if ring.size >= MIN_RING_PIXELS:
        noise = float(1.4826 * np.median(np.abs(ring - np.median(ring))))
    else:
        noise = 0.0
    # Only weights inside (0, 1) respond to noise; clipped ones do not move the centroid.
    live = (support & (raw > 0.0) & (raw < 1.0)).astype(float)
    spread = np.array([[(live * du * du).sum(), (live * du * dv).sum()],
                       [(live * du * dv).sum(), (live * dv * dv).sum()]])
    cov = (noise / full_score) ** 2 * spread / area ** 2 + QUANTISATION_STD ** 2 * np.eye(2)
    ys, xs = np.nonzero(seed)
    height, width = image_shape
    touches = (u0 + xs.min() == 0 or v0 + ys.min() == 0
               or u0 + xs.max() == width - 1 or v0 + ys.max() == height - 1)
    return BlobMeasurement(np.array([cu, cv]), cov, area, int(seed.sum()), moments, noise, bool(touches))
