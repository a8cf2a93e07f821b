"""Pinhole camera: intrinsics, extrinsic pose in `world`, projection and ray/plane back-projection.

Conventions (documented in docs/vision.md):
- Pixel coordinates (u, v): u to the right (column), v down (row), pixel *centres* at integer values,
  (0, 0) = centre of the top-left pixel. So the image centre is ((W-1)/2, (H-1)/2).
- Camera body frame (REP-103, like a ROS `camera_link`): x along the viewing direction, y left, z up.
  Its orientation in `world` is R = Rz(yaw) @ Ry(pitch) @ Rx(roll) (fixed-axis roll, pitch, yaw as in
  URDF `rpy` and tf). pitch = +pi/2 looks straight down.
- Optical frame (REP-103 `_optical`): z forward, x right, y down; R_body_optical is the standard
  rpy(-pi/2, 0, -pi/2).
- Distortion is ignored (the simulated camera has none; a real camera's images are rectified first).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Columns = optical x, y, z axes expressed in the camera body frame.
R_BODY_OPTICAL = np.array([[0.0, 0.0, 1.0],
                           [-1.0, 0.0, 0.0],
                           [0.0, -1.0, 0.0]])

# The fixed lab camera of the simulated world (nao_sim_node/lab_camera.py).
LAB_WIDTH = 640
LAB_HEIGHT = 480
LAB_HFOV = math.radians(30.0)
LAB_POSITION = (0.25, 0.0, 4.0)
LAB_RPY = (0.0, math.pi / 2.0, math.pi / 2.0)  # looking down, image right = world +x


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return value


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics in pixels (CameraInfo K without distortion)."""
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        for name in ("fx", "fy", "cx", "cy"):
            _finite(name, getattr(self, name))
        if self.fx <= 0.0 or self.fy <= 0.0:
            raise ValueError(f"fx and fy must be > 0, got fx={self.fx}, fy={self.fy}")
        if int(self.width) != self.width or int(self.height) != self.height \
                or self.width <= 0 or self.height <= 0:
            raise ValueError(f"width and height must be positive integers, got {self.width} x {self.height}")

    @classmethod
    def from_fov(cls, width: int, height: int, hfov: float) -> "CameraIntrinsics":
        """Square pixels, principal point at the image centre; hfov in rad, in (0, pi)."""
        hfov = _finite("hfov", hfov)
        if not 0.0 < hfov < math.pi:
            raise ValueError(f"hfov must be in (0, pi) rad, got {hfov}")
        f = (width / 2.0) / math.tan(hfov / 2.0)
        return cls(f, f, (width - 1) / 2.0, (height - 1) / 2.0, int(width), int(height))

    @classmethod
    def from_k(cls, k: np.ndarray | list[float], width: int, height: int) -> "CameraIntrinsics":
        """From a CameraInfo-style K (3x3 or its 9 row-major values)."""
        k = np.asarray(k, dtype=float).reshape(-1)
        if k.size != 9:
            raise ValueError(f"K must have 9 values (3x3 row-major), got {k.size}")
        if abs(k[1]) > 1e-9 or abs(k[3]) > 1e-9 or abs(k[6]) > 1e-9 or abs(k[7]) > 1e-9 or abs(k[8] - 1.0) > 1e-9:
            raise ValueError(f"K must be [[fx,0,cx],[0,fy,cy],[0,0,1]] (no skew), got {k.tolist()}")
        return cls(float(k[0]), float(k[4]), float(k[2]), float(k[5]), int(width), int(height))

    @property
    def k(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) @ Ry(pitch) @ Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@dataclass(frozen=True)
class CameraPose:
    """Camera body frame in `world`: position [m] and roll, pitch, yaw [rad] (see module docstring)."""
    x: float = LAB_POSITION[0]
    y: float = LAB_POSITION[1]
    z: float = LAB_POSITION[2]
    roll: float = LAB_RPY[0]
    pitch: float = LAB_RPY[1]
    yaw: float = LAB_RPY[2]

    def __post_init__(self) -> None:
        for name in ("x", "y", "z", "roll", "pitch", "yaw"):
            _finite(name, getattr(self, name))

    @classmethod
    def from_optical_rotation(cls, position: np.ndarray, r_world_optical: np.ndarray) -> "CameraPose":
        """From a camera centre and a world <- optical rotation (columns = optical axes in world),
        e.g. a tf lookup or nao_sim_node.lab_camera.CameraModel. At pitch = +-pi/2 (looking straight
        down or up) roll and yaw are not separable; roll is then set to 0."""
        p = np.asarray(position, dtype=float).reshape(-1)
        r = np.asarray(r_world_optical, dtype=float)
        if p.size != 3 or r.shape != (3, 3):
            raise ValueError(f"position must have 3 values and r_world_optical shape (3, 3), got {p.size}, {r.shape}")
        if not np.allclose(r @ r.T, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0.0:
            raise ValueError("r_world_optical must be a proper rotation matrix")
        b = r @ R_BODY_OPTICAL.T  # world <- body
        pitch = math.asin(max(-1.0, min(1.0, -b[2, 0])))
        if abs(b[2, 0]) < 1.0 - 1e-9:
            roll = math.atan2(b[2, 1], b[2, 2])
            yaw = math.atan2(b[1, 0], b[0, 0])
        else:  # gimbal lock: put the whole rotation about the vertical into yaw
            roll = 0.0
            yaw = math.atan2(-b[0, 1], b[1, 1])
        return cls(float(p[0]), float(p[1]), float(p[2]), roll, pitch, yaw)

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])

    @property
    def r_world_body(self) -> np.ndarray:
        return rpy_matrix(self.roll, self.pitch, self.yaw)

    @property
    def r_world_optical(self) -> np.ndarray:
        return self.r_world_body @ R_BODY_OPTICAL


def lab_camera_intrinsics() -> CameraIntrinsics:
    """640 x 480, HFOV 30 deg: fx = fy = 320 / tan(15 deg) = 1194.25 px, cx = 319.5, cy = 239.5."""
    return CameraIntrinsics.from_fov(LAB_WIDTH, LAB_HEIGHT, LAB_HFOV)


class PinholeCamera:
    """Projection world -> pixel and back-projection pixel -> point on a horizontal plane z = h."""

    def __init__(self, intrinsics: CameraIntrinsics, pose: CameraPose):
        self.intrinsics = intrinsics
        self.pose = pose
        self._c = pose.position
        self._r = pose.r_world_optical  # columns: optical axes in world

    @property
    def centre(self) -> np.ndarray:
        return self._c.copy()

    def project(self, points_world: np.ndarray) -> np.ndarray:
        """(N, 3) or (3,) world points -> (N, 2) or (2,) pixels; raises if a point is behind the camera."""
        p = np.asarray(points_world, dtype=float)
        single = p.ndim == 1
        p = np.atleast_2d(p)
        if p.shape[1] != 3:
            raise ValueError(f"points_world must have shape (N, 3), got {p.shape}")
        q = (p - self._c) @ self._r  # optical-frame coordinates
        if np.any(q[:, 2] <= 1e-9):
            raise ValueError("points_world: a point is at or behind the camera (optical z <= 0)")
        i = self.intrinsics
        uv = np.column_stack((i.fx * q[:, 0] / q[:, 2] + i.cx, i.fy * q[:, 1] / q[:, 2] + i.cy))
        return uv[0] if single else uv

    def ray(self, uv: np.ndarray) -> np.ndarray:
        """Unnormalised viewing ray directions in world for (N, 2) or (2,) pixels."""
        uv = np.asarray(uv, dtype=float)
        i = self.intrinsics
        m = np.stack(((uv[..., 0] - i.cx) / i.fx, (uv[..., 1] - i.cy) / i.fy, np.ones(uv.shape[:-1])), axis=-1)
        return m @ self._r.T

    def back_project(self, uv: np.ndarray, plane_z: float) -> np.ndarray:
        """Intersection of the pixel rays with the plane z = plane_z; (N, 3) or (3,).

        Raises if a ray does not hit the plane in front of the camera.
        """
        d = self.ray(uv)
        dz = d[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (plane_z - self._c[2]) / dz
        if np.any(~np.isfinite(t)) or np.any(t <= 0.0):
            raise ValueError(f"uv: a pixel ray does not reach the plane z = {plane_z} m in front of the camera")
        return self._c + t[..., None] * d

    def back_project_jacobian(self, uv: np.ndarray, plane_z: float) -> np.ndarray:
        """d(x, y)/d(u, v, plane_z) of back_project at one pixel: a 2x3 matrix [m/px, m/px, m/m]."""
        uv = np.asarray(uv, dtype=float).reshape(2)
        d = self.ray(uv)
        i = self.intrinsics
        dd_du = self._r[:, 0] / i.fx
        dd_dv = self._r[:, 1] / i.fy
        depth = plane_z - self._c[2]
        jac = np.empty((2, 3))
        for col, dd in enumerate((dd_du, dd_dv)):
            jac[:, col] = depth * (dd[:2] * d[2] - d[:2] * dd[2]) / d[2] ** 2
        jac[:, 2] = d[:2] / d[2]
        return jac

    def plane_to_image_jacobian(self, uv: np.ndarray, plane_z: float) -> np.ndarray:
        """d(u, v)/d(x, y) for points of the plane z = plane_z near pixel uv (2x2, px/m)."""
        return np.linalg.inv(self.back_project_jacobian(uv, plane_z)[:, :2])
