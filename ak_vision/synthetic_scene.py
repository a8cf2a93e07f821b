"""Tiny numpy renderer of the marker hat seen by the lab camera (for tests and the speed bench).

Grey floor, white plate, red and blue discs, drawn by intersecting supersampled pixel rays with the
(possibly tilted) hat plane, so edges are anti-aliased and the ground truth is exact. Optional
Gaussian blur and Gaussian pixel noise. Not a model of the robot body: only the hat is drawn.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter
from scipy.optimize import brentq

from .camera_model import PinholeCamera, rpy_matrix
from .markers import MarkerGeometry

FLOOR_RGB = (0.5, 0.5, 0.5)
PLATE_RGB = (1.0, 1.0, 1.0)
RED_RGB = (1.0, 0.0, 0.0)
BLUE_RGB = (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class HatPose:
    """Hat centre (midpoint of the disc centres) in world [m] and its orientation [rad]."""
    x: float
    y: float
    yaw: float
    z: float = 0.57
    roll: float = 0.0
    pitch: float = 0.0

    @property
    def rotation(self) -> np.ndarray:
        return rpy_matrix(self.roll, self.pitch, self.yaw)

    def disc_centres(self, geometry: MarkerGeometry) -> tuple[np.ndarray, np.ndarray]:
        """World positions of the red (front) and blue (back) disc centres."""
        c = np.array([self.x, self.y, self.z])
        half = self.rotation[:, 0] * geometry.separation / 2.0
        return c + half, c - half


def render_hat(camera: PinholeCamera, hat: HatPose, geometry: MarkerGeometry = MarkerGeometry(),
               supersample: int = 4, light: float = 1.0, blur_sigma: float = 0.0,
               noise_sigma: float = 0.0, rng: np.random.Generator | None = None,
               floor_rgb: tuple = FLOOR_RGB) -> np.ndarray:
    """RGB uint8 image (H, W, 3). noise_sigma is in [0, 1] intensity units (8/255 = 8 grey levels)."""
    if supersample < 1:
        raise ValueError(f"supersample must be >= 1, got {supersample}")
    intr = camera.intrinsics
    img = np.empty((intr.height, intr.width, 3), np.float32)
    img[:] = np.asarray(floor_rgb) * light
    rot = hat.rotation
    centre = np.array([hat.x, hat.y, hat.z])
    half_l, half_w = geometry.plate_length / 2.0, geometry.plate_width / 2.0
    corners = np.array([centre + rot @ np.array([sx * half_l, sy * half_w, 0.0])
                        for sx in (-1, 1) for sy in (-1, 1)])
    uv = camera.project(corners)
    u0 = max(int(math.floor(uv[:, 0].min())) - 2, 0)
    u1 = min(int(math.ceil(uv[:, 0].max())) + 2, intr.width - 1)
    v0 = max(int(math.floor(uv[:, 1].min())) - 2, 0)
    v1 = min(int(math.ceil(uv[:, 1].max())) + 2, intr.height - 1)
    if u0 <= u1 and v0 <= v1:
        img[v0:v1 + 1, u0:u1 + 1] = _render_roi(camera, centre, rot, geometry, supersample,
                                                u0, u1, v0, v1, light, floor_rgb)
    if blur_sigma > 0.0:
        img = gaussian_filter(img, sigma=(blur_sigma, blur_sigma, 0.0), mode="nearest").astype(np.float32)
    if noise_sigma > 0.0:
        rng = rng if rng is not None else np.random.default_rng(0)
        img += noise_sigma * rng.standard_normal(img.shape, dtype=np.float32)
    img *= 255.0
    np.rint(img, out=img)
    return np.clip(img, 0, 255).astype(np.uint8)


def _render_roi(camera: PinholeCamera, centre: np.ndarray, rot: np.ndarray, geometry: MarkerGeometry,
                s: int, u0: int, u1: int, v0: int, v1: int, light: float, floor_rgb: tuple) -> np.ndarray:
    offsets = (np.arange(s) + 0.5) / s - 0.5  # sub-pixel sample positions around each pixel centre
    us = (np.arange(u0, u1 + 1)[:, None] + offsets[None, :]).reshape(-1)
    vs = (np.arange(v0, v1 + 1)[:, None] + offsets[None, :]).reshape(-1)
    uu, vv = np.meshgrid(us, vs)
    d = camera.ray(np.stack((uu, vv), axis=-1))
    normal = rot[:, 2]
    t = ((centre - camera.centre) @ normal) / (d @ normal)
    hit = camera.centre + t[..., None] * d
    local = (hit - centre) @ rot  # hat-frame coordinates of the ray/plane intersection
    lx, ly = local[..., 0], local[..., 1]
    colour = np.empty(lx.shape + (3,))
    colour[:] = floor_rgb
    on_plate = (np.abs(lx) <= geometry.plate_length / 2.0) & (np.abs(ly) <= geometry.plate_width / 2.0)
    colour[on_plate] = PLATE_RGB
    r2 = geometry.disc_radius ** 2
    half = geometry.separation / 2.0
    colour[(lx - half) ** 2 + ly ** 2 <= r2] = RED_RGB
    colour[(lx + half) ** 2 + ly ** 2 <= r2] = BLUE_RGB
    colour *= light
    h, w = v1 - v0 + 1, u1 - u0 + 1
    return colour.reshape(h, s, w, s, 3).mean(axis=(1, 3))


def cover_disc(img: np.ndarray, centre_px, radius_px: float, fraction: float, angle: float,
               rgb=(70, 70, 70)) -> np.ndarray:
    """A copy of `img` with `fraction` of a disc's area (centre (u, v), radius in px) hidden behind a
    straight edge (an arm) coming from direction `angle` [rad] in the image."""
    # The chord at signed distance c * r from the centre cuts off this share of the disc's area.
    chord = brentq(lambda c: (math.acos(c) - c * math.sqrt(1 - c * c)) / math.pi - fraction, -1.0, 1.0)
    vv, uu = np.mgrid[0:img.shape[0], 0:img.shape[1]]
    du, dv = uu - centre_px[0], vv - centre_px[1]
    beyond = du * math.cos(angle) + dv * math.sin(angle) >= chord * radius_px
    out = img.copy()
    out[beyond & (du ** 2 + dv ** 2 <= (1.5 * radius_px) ** 2)] = rgb
    return out
