"""The fixed lab camera: pinhole model, its pose in world and the OpenGL matrices PyBullet needs.

Optical frame convention (ROS): z_opt along the optical axis, x_opt to image right, y_opt to image
bottom; pixel (u, v) = (column, row), pixel centres at integer coordinates.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

# TinyRenderer shows at pixel (u, v) what a pinhole puts at (u - 0.5, v + 0.5) (measured: it samples
# pixel corners, and PyBullet flips rows); the projection matrix pre-shifts by this so images obey (fx, fy, cx, cy).
TINY_RENDERER_PIXEL_SHIFT = (0.5, -0.5)

# A camera looking straight down with yaw 0: image top = world +x, image right = world -y.
LOOKING_DOWN = np.array([[0.0, -1.0, 0.0],      # columns: x_opt, y_opt, z_opt in world
                         [-1.0, 0.0, 0.0],
                         [0.0, 0.0, -1.0]])
# The lab camera is turned a quarter turn (yaw pi/2: image right = world +x, image top = world +y) so
# that the long image side lies along the walks (x from -0.59 to 1.09 m at hat height).
LAB_YAW = math.pi / 2.0


def _yaw_rotation(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True, eq=False)
class CameraModel:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    position: np.ndarray      # optical centre in world [m]
    rotation: np.ndarray      # world <- optical (columns = optical axes in world)
    near: float = 0.5         # clip planes [m] for rendering only
    far: float = 10.0

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"width/height must be > 0, got {self.width}x{self.height}")
        rot = np.asarray(self.rotation, dtype=float)
        if rot.shape != (3, 3) or not np.allclose(rot @ rot.T, np.eye(3), atol=1e-9) or np.linalg.det(rot) < 0:
            raise ValueError("rotation must be a 3x3 proper rotation matrix (world <- optical)")
        if not 0 < self.near < self.far:
            raise ValueError(f"need 0 < near < far, got near={self.near}, far={self.far}")
        object.__setattr__(self, "position", np.asarray(self.position, dtype=float).reshape(3))
        object.__setattr__(self, "rotation", rot)

    @classmethod
    def looking_down(cls, position: tuple[float, float, float] = (0.25, 0.0, 4.0), hfov_deg: float = 30.0,
                     width: int = 640, height: int = 480, yaw: float = LAB_YAW) -> "CameraModel":
        """Square pixels, fx = fy = (W/2)/tan(HFOV/2), principal point at the image centre; the camera
        body is turned by yaw [rad] about world z (REP-103 yaw of a camera whose body x looks down)."""
        if not 0.0 < hfov_deg < 180.0:
            raise ValueError(f"hfov_deg must be in (0, 180), got {hfov_deg}")
        f = (width / 2.0) / math.tan(math.radians(hfov_deg) / 2.0)
        return cls(int(width), int(height), f, f, (width - 1) / 2.0, (height - 1) / 2.0,
                   np.asarray(position, dtype=float), _yaw_rotation(yaw) @ LOOKING_DOWN)

    @property
    def intrinsic_matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def hfov_rad(self) -> float:
        return 2.0 * math.atan((self.width / 2.0) / self.fx)

    def world_to_optical(self, points_world: np.ndarray) -> np.ndarray:
        return (np.atleast_2d(points_world) - self.position) @ self.rotation

    def project(self, points_world: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 2) pixel (u, v); NaN for points behind the camera."""
        p = self.world_to_optical(points_world)
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.stack([self.fx * p[:, 0] / p[:, 2] + self.cx, self.fy * p[:, 1] / p[:, 2] + self.cy], axis=1)
        uv[p[:, 2] <= 0] = np.nan
        return uv

    def view_matrix(self) -> list[float]:
        """OpenGL view matrix (column-major 16 floats): GL camera x = x_opt, y = -y_opt, z = -z_opt."""
        r_world_gl = self.rotation * np.array([1.0, -1.0, -1.0])
        view = np.eye(4)
        view[:3, :3] = r_world_gl.T
        view[:3, 3] = -r_world_gl.T @ self.position
        return view.T.reshape(-1).tolist()

    def projection_matrix(self) -> list[float]:
        """OpenGL frustum whose NDC [-1, 1] spans the pixel edges [-0.5, W - 0.5] x [-0.5, H - 0.5],
        shifted by TINY_RENDERER_PIXEL_SHIFT so the rendered image matches the pinhole model."""
        n, f = self.near, self.far
        cx = self.cx - TINY_RENDERER_PIXEL_SHIFT[0]
        cy = self.cy - TINY_RENDERER_PIXEL_SHIFT[1]
        left = -n * (cx + 0.5) / self.fx
        right = n * (self.width - 0.5 - cx) / self.fx
        top = n * (cy + 0.5) / self.fy
        bottom = -n * (self.height - 0.5 - cy) / self.fy
        proj = np.array([
            [2 * n / (right - left), 0.0, (right + left) / (right - left), 0.0],
            [0.0, 2 * n / (top - bottom), (top + bottom) / (top - bottom), 0.0],
            [0.0, 0.0, -(f + n) / (f - n), -2 * f * n / (f - n)],
            [0.0, 0.0, -1.0, 0.0]])
        return proj.T.reshape(-1).tolist()


LAB_CAMERA = CameraModel.looking_down()
