"""Robot floor pose (x, y, yaw) in `world` from the two hat discs, with a 3x3 covariance, or NotVisible.

The red centroid is back-projected onto its plane z = h_red and the blue one onto z = h_blue
(MarkerGeometry.disc_heights: marker_height -+ the tilt drop; equal for a level hat). Position =
midpoint of the two points (the hat centre's floor projection), yaw = atan2 of (red - blue).
The covariance propagates the per-disc pixel covariances (noise, digitisation, occlusion inflation),
marker_height_std and hat_pitch_std through this map by its analytic Jacobian (first order; the map
is smooth and nearly linear at these error sizes).

Height is not refined from the apparent separation: with this camera 1 cm of height changes the
separation by only 0.12 px, and on real TinyRenderer images (hard edges, tilted hat) the height so
obtained was 2-9 cm off (docs/vision.md). `height_from_separation` is still reported as a diagnostic.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .camera_model import CameraIntrinsics, CameraPose, PinholeCamera
from .marker_detector import OK, BlobChecks, MarkerDetection, MarkerDetector
from .markers import MarkerGeometry

SEPARATION_MISMATCH = "separation_mismatch"
RAY_MISSES_PLANE = "ray_misses_plane"


@dataclass(frozen=True)
class Estimate:
    x: float                       # m, hat centre's floor projection in world
    y: float
    yaw: float                     # rad in (-pi, pi], direction blue -> red (the robot's x axis)
    covariance: np.ndarray         # 3x3 over (x, y, yaw): m^2, m rad, rad^2
    red_px: np.ndarray             # (u, v) centroids used
    blue_px: np.ndarray
    separation: float              # m, horizontal distance of the back-projected disc centres
    height_from_separation: float  # m, diagnostic only (see module docstring)

    @property
    def pose(self) -> np.ndarray:
        return np.array([self.x, self.y, self.yaw])

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(np.diag(self.covariance))


@dataclass(frozen=True)
class NotVisible:
    """No pose. reason: "<colour>_<status>" with status missing, partly_hidden, not_a_disc or ambiguous
    (e.g. "red_missing", "blue_ambiguous"), or "separation_mismatch", or "ray_misses_plane"."""
    reason: str
    detail: str                    # human-readable, with the measured numbers
    detection: MarkerDetection | None = None


class MarkerPoseEstimator:
    def __init__(self, camera_intrinsics: CameraIntrinsics, camera_pose: CameraPose,
                 marker_geometry: MarkerGeometry = MarkerGeometry(), checks: BlobChecks = BlobChecks(),
                 separation_tolerance: float = 0.1):
        if not 0.0 < separation_tolerance < 1.0:
            raise ValueError(f"separation_tolerance must be in (0, 1) (a fraction of the separation), "
                             f"got {separation_tolerance}")
        self.camera = PinholeCamera(camera_intrinsics, camera_pose)
        self.geometry = marker_geometry
        self.detector = MarkerDetector(self.camera, marker_geometry, checks)
        self.separation_tolerance = separation_tolerance

    def estimate(self, rgb: np.ndarray) -> Estimate | NotVisible:
        """Pose from one RGB uint8 image (H, W, 3) of the camera's size; NotVisible says why not."""
        detection = self.detector.detect(rgb)
        for part, other in ((detection.red, detection.blue), (detection.blue, detection.red)):
            if part.status != OK:
                detail = part.detail + (f"; {other.detail}" if other.status != OK else "")
                return NotVisible(f"{part.colour}_{part.status}", detail, detection)
        red, blue = detection.red.blob, detection.blue.blob
        return self._pose(red.centroid, blue.centroid, red.covariance, blue.covariance, detection)

    def pose_from_pixels(self, red_px: np.ndarray, blue_px: np.ndarray,
                         red_cov: np.ndarray, blue_cov: np.ndarray) -> Estimate | NotVisible:
        """The geometric part alone, for disc centroids found elsewhere (covariances in px^2)."""
        return self._pose(np.asarray(red_px, float).reshape(2), np.asarray(blue_px, float).reshape(2),
                          np.asarray(red_cov, float).reshape(2, 2), np.asarray(blue_cov, float).reshape(2, 2),
                          None)

    def _points(self, z: np.ndarray) -> np.ndarray:
        """Back-projected disc centres (2, 3) for z = (u_r, v_r, u_b, v_b, marker_height, hat_pitch)."""
        h_red, h_blue = self.geometry.disc_heights(z[4], z[5])
        return np.array([self.camera.back_project(z[0:2], h_red), self.camera.back_project(z[2:4], h_blue)])

    def _pose_of(self, z: np.ndarray) -> np.ndarray:
        red, blue = self._points(z)
        delta = red - blue
        return np.array([0.5 * (red[0] + blue[0]), 0.5 * (red[1] + blue[1]), math.atan2(delta[1], delta[0])])

    def _pose(self, red_px: np.ndarray, blue_px: np.ndarray, red_cov: np.ndarray, blue_cov: np.ndarray,
              detection: MarkerDetection | None) -> Estimate | NotVisible:
        g = self.geometry
        z = np.concatenate((red_px, blue_px, [g.marker_height, g.hat_pitch]))
        try:
            pts = self._points(z)
        except ValueError as exc:
            return NotVisible(RAY_MISSES_PLANE, str(exc), detection)
        separation = float(np.linalg.norm(pts[0, :2] - pts[1, :2]))
        expected = g.floor_separation(g.hat_pitch)
        if abs(separation / expected - 1.0) > self.separation_tolerance:
            return NotVisible(SEPARATION_MISMATCH,
                              f"disc centres {separation:.3f} m apart at marker_height {g.marker_height:.3f} m, "
                              f"expected {expected:.3f} m +- {self.separation_tolerance:.0%}", detection)
        cov_in = np.zeros((6, 6))
        cov_in[0:2, 0:2] = red_cov
        cov_in[2:4, 2:4] = blue_cov
        cov_in[4, 4] = g.marker_height_std ** 2
        cov_in[5, 5] = g.hat_pitch_std ** 2
        jac = self._jacobian(z)
        cov = jac @ cov_in @ jac.T
        pose = self._pose_of(z)
        return Estimate(float(pose[0]), float(pose[1]), float(pose[2]), 0.5 * (cov + cov.T),
                        red_px.copy(), blue_px.copy(), separation, self._height_from_separation(red_px, blue_px))

    def _jacobian(self, z: np.ndarray) -> np.ndarray:
        """d(x, y, yaw)/d(u_r, v_r, u_b, v_b, marker_height, hat_pitch), analytic (3x6)."""
        g = self.geometry
        h_red, h_blue = g.disc_heights(z[4], z[5])
        dh_dpitch = 0.5 * g.separation * math.cos(z[5])      # red goes down, blue up, as the hat pitches
        j_red = self.camera.back_project_jacobian(z[0:2], h_red)     # 2x3: d(x, y)/d(u, v, plane_z)
        j_blue = self.camera.back_project_jacobian(z[2:4], h_blue)
        red, blue = self._points(z)
        delta = red[:2] - blue[:2]
        grad_yaw = np.array([-delta[1], delta[0]]) / float(delta @ delta)
        # Columns of d(P_red, P_blue)/dz, stacked as 4 rows (x_r, y_r, x_b, y_b).
        dp = np.zeros((4, 6))
        dp[0:2, 0:2] = j_red[:, :2]
        dp[2:4, 2:4] = j_blue[:, :2]
        dp[0:2, 4] = j_red[:, 2]
        dp[2:4, 4] = j_blue[:, 2]
        dp[0:2, 5] = -dh_dpitch * j_red[:, 2]
        dp[2:4, 5] = dh_dpitch * j_blue[:, 2]
        pose_of_points = np.zeros((3, 4))
        pose_of_points[0:2, 0:2] = pose_of_points[0:2, 2:4] = 0.5 * np.eye(2)
        pose_of_points[2, 0:2], pose_of_points[2, 2:4] = grad_yaw, -grad_yaw
        return pose_of_points @ dp

    def _height_from_separation(self, red_px: np.ndarray, blue_px: np.ndarray) -> float:
        # Back-projection scales about the camera centre: |P_r - P_b| = (C_z - h) |q_r - q_b|, q = ray xy / ray z.
        d = self.camera.ray(np.array([red_px, blue_px]))
        gap = float(np.linalg.norm(d[0, :2] / d[0, 2] - d[1, :2] / d[1, 2]))
        if gap <= 0.0:
            return float("nan")
        return float(self.camera.centre[2] - self.geometry.floor_separation(self.geometry.hat_pitch) / gap)
