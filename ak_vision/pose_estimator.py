"""Robot floor pose (x, y, yaw) in `world` from the two hat discs, with a 3x3 covariance, or NotVisible.

Both disc centroids are back-projected onto the plane z = marker_height. Position = midpoint of the
two points (the hat centre's floor projection), yaw = atan2 of (red - blue). The covariance propagates
the per-disc pixel covariances (noise, digitisation, occlusion inflation) and marker_height_std through
the back-projection by a numeric Jacobian (the map is smooth and nearly linear at this scale).

Height refinement (refine_height=True, off by default): the separation seen in the image gives the
height h_sep = C_z - separation / |q_red - q_blue| (q = ray xy / ray z), fused with the prior
marker_height by inverse variances. Off by default because a tilted hat (the StandInit torso pitch)
shortens the apparent separation and biases h_sep by centimetres, more than the prior's error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .camera_model import CameraIntrinsics, CameraPose, PinholeCamera
from .marker_detector import OK, BlobChecks, MarkerDetection, MarkerDetector
from .markers import MarkerGeometry

SEPARATION_MISMATCH = "separation_mismatch"
OUT_OF_PLANE = "ray_misses_plane"


@dataclass(frozen=True)
class Estimate:
    x: float                       # m, hat centre's floor projection in world
    y: float
    yaw: float                     # rad in (-pi, pi], direction blue -> red (the robot's x axis)
    covariance: np.ndarray         # 3x3 over (x, y, yaw): m^2, m rad, rad^2
    red_px: np.ndarray             # (u, v) centroids used
    blue_px: np.ndarray
    separation: float              # m, distance of the back-projected disc centres
    marker_height: float           # m, plane height used
    height_from_separation: float  # m, diagnostic (see module docstring)

    @property
    def pose(self) -> np.ndarray:
        return np.array([self.x, self.y, self.yaw])

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(np.diag(self.covariance))


@dataclass(frozen=True)
class NotVisible:
    reason: str                    # e.g. "red_missing", "blue_ambiguous", "separation_mismatch"
    detail: str
    detection: MarkerDetection | None = None


class MarkerPoseEstimator:
    def __init__(self, camera_intrinsics: CameraIntrinsics, camera_pose: CameraPose,
                 marker_geometry: MarkerGeometry = MarkerGeometry(), checks: BlobChecks = BlobChecks(),
                 separation_tolerance: float = 0.1, refine_height: bool = False):
        if not 0.0 < separation_tolerance < 1.0:
            raise ValueError(f"separation_tolerance must be in (0, 1) (a fraction of the separation), "
                             f"got {separation_tolerance}")
        self.camera = PinholeCamera(camera_intrinsics, camera_pose)
        self.geometry = marker_geometry
        self.detector = MarkerDetector(self.camera, marker_geometry, checks)
        self.separation_tolerance = separation_tolerance
        self.refine_height = refine_height

    def estimate(self, rgb: np.ndarray) -> Estimate | NotVisible:
        detection = self.detector.detect(rgb)
        for part in (detection.red, detection.blue):
            if part.status != OK:
                other = detection.blue if part is detection.red else detection.red
                detail = part.detail + (f"; {other.detail}" if other.status != OK else "")
                return NotVisible(f"{part.colour}_{part.status}", detail, detection)
        red, blue = detection.red.blob, detection.blue.blob
        try:
            return self._pose(red.centroid, blue.centroid, red.covariance, blue.covariance, detection)
        except ValueError as exc:
            return NotVisible(OUT_OF_PLANE, str(exc), detection)

    def pose_from_pixels(self, red_px: np.ndarray, blue_px: np.ndarray,
                         red_cov: np.ndarray, blue_cov: np.ndarray) -> Estimate | NotVisible:
        """The geometric part alone, for centroids found elsewhere (covariances in px^2)."""
        return self._pose(np.asarray(red_px, float), np.asarray(blue_px, float),
                          np.asarray(red_cov, float), np.asarray(blue_cov, float), None)

    def _height(self, z: np.ndarray, prior_weight: float) -> tuple[float, float]:
        """Plane height for the input vector z = (u_r, v_r, u_b, v_b, h0), and h_sep."""
        h_sep = self._height_from_separation(z[0:2], z[2:4])
        if prior_weight >= 1.0:
            return float(z[4]), h_sep
        return prior_weight * z[4] + (1.0 - prior_weight) * h_sep, h_sep

    def _height_from_separation(self, red_px: np.ndarray, blue_px: np.ndarray) -> float:
        d = self.camera.ray(np.array([red_px, blue_px]))
        q = d[:, :2] / d[:, 2:3]
        gap = float(np.linalg.norm(q[0] - q[1]))
        if gap <= 0.0:
            return float("nan")
        return float(self.camera.centre[2] - self.geometry.separation / gap)

    def _pose_of(self, z: np.ndarray, prior_weight: float) -> np.ndarray:
        h, _ = self._height(z, prior_weight)
        pts = self.camera.back_project(np.array([z[0:2], z[2:4]]), h)
        mid = 0.5 * (pts[0] + pts[1])
        delta = pts[0] - pts[1]
        return np.array([mid[0], mid[1], math.atan2(delta[1], delta[0])])

    def _pose(self, red_px: np.ndarray, blue_px: np.ndarray, red_cov: np.ndarray, blue_cov: np.ndarray,
              detection: MarkerDetection | None) -> Estimate | NotVisible:
        g = self.geometry
        z = np.concatenate((red_px, blue_px, [g.marker_height]))
        cov_in = np.zeros((5, 5))
        cov_in[0:2, 0:2] = red_cov
        cov_in[2:4, 2:4] = blue_cov
        cov_in[4, 4] = g.marker_height_std ** 2
        prior_weight = 1.0
        if self.refine_height:
            jac_h = _numeric_jacobian(lambda zz: np.array([self._height_from_separation(zz[0:2], zz[2:4])]), z)
            var_sep = float(jac_h @ cov_in @ jac_h.T)
            var_0 = g.marker_height_std ** 2
            prior_weight = var_sep / (var_sep + var_0) if var_sep + var_0 > 0.0 else 1.0
        h, h_sep = self._height(z, prior_weight)
        pts = self.camera.back_project(np.array([red_px, blue_px]), h)
        separation = float(np.linalg.norm(pts[0, :2] - pts[1, :2]))
        if abs(separation / g.separation - 1.0) > self.separation_tolerance:
            return NotVisible(SEPARATION_MISMATCH,
                              f"disc centres {separation:.3f} m apart on the plane z = {h:.3f} m, expected "
                              f"{g.separation:.3f} m +- {self.separation_tolerance:.0%}", detection)
        pose = self._pose_of(z, prior_weight)
        jac = _numeric_jacobian(lambda zz: self._pose_of(zz, prior_weight), z, wrap_last=True)
        cov = jac @ cov_in @ jac.T
        return Estimate(float(pose[0]), float(pose[1]), float(pose[2]), 0.5 * (cov + cov.T),
                        red_px.copy(), blue_px.copy(), separation, float(h), h_sep)


def _numeric_jacobian(f, z: np.ndarray, wrap_last: bool = False) -> np.ndarray:
    # Steps: 1e-3 px for pixels, 1e-4 m for the height; central differences.
    steps = np.array([1e-3, 1e-3, 1e-3, 1e-3, 1e-4])
    cols = []
    for i, step in enumerate(steps):
        zp, zm = z.copy(), z.copy()
        zp[i] += step
        zm[i] -= step
        diff = np.atleast_1d(f(zp) - f(zm))
        if wrap_last:
            diff[-1] = math.remainder(diff[-1], 2.0 * math.pi)
        cols.append(diff / (2.0 * step))
    return np.column_stack(cols)
