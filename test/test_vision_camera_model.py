"""Pinhole camera model: lab defaults, axis conventions, projection round trips, Jacobians, bad input."""
import math

import numpy as np
import pytest

from ak_vision.camera_model import (CameraIntrinsics, CameraPose, PinholeCamera, lab_camera_intrinsics,
                                    rpy_matrix)


@pytest.fixture
def lab():
    return PinholeCamera(lab_camera_intrinsics(), CameraPose())


def test_lab_intrinsics_follow_the_brief():
    i = lab_camera_intrinsics()
    assert i.fx == pytest.approx(320.0 / math.tan(math.radians(15.0)))
    assert i.fx == pytest.approx(1194.2563, abs=1e-3)
    assert i.fy == i.fx
    assert (i.cx, i.cy, i.width, i.height) == (319.5, 239.5, 640, 480)


def test_lab_pose_axes(lab):
    r = CameraPose().r_world_optical
    np.testing.assert_allclose(r[:, 0], [1, 0, 0], atol=1e-12)    # image right = world +x
    np.testing.assert_allclose(r[:, 1], [0, -1, 0], atol=1e-12)   # image down = world -y
    np.testing.assert_allclose(r[:, 2], [0, 0, -1], atol=1e-12)   # optical axis = world -z
    np.testing.assert_allclose(lab.project([0.25, 0.0, 0.0]), [319.5, 239.5], atol=1e-9)
    u_fwd, v_fwd = lab.project([0.35, 0.0, 0.0])
    u_left, v_left = lab.project([0.25, 0.1, 0.0])
    assert u_fwd > 319.5 and v_fwd == pytest.approx(239.5)       # +x is right in the image
    assert v_left < 239.5 and u_left == pytest.approx(319.5)     # +y is up in the image


def test_matches_the_world_camera_model_if_present(lab):
    lab_camera = pytest.importorskip("nao_sim_node.lab_camera")
    cam = lab_camera.LAB_CAMERA
    np.testing.assert_allclose(cam.rotation, CameraPose().r_world_optical, atol=1e-12)
    np.testing.assert_allclose(cam.position, CameraPose().position)
    np.testing.assert_allclose([cam.fx, cam.fy, cam.cx, cam.cy], [lab.intrinsics.fx, lab.intrinsics.fy, 319.5, 239.5])
    pts = np.array([[0.0, 0.0, 0.0], [0.9, -0.4, 0.57], [-0.4, 0.6, 0.3]])
    np.testing.assert_allclose(cam.project(pts), lab.project(pts), atol=1e-9)


@pytest.mark.parametrize("pose", [CameraPose(), CameraPose(1.0, -0.5, 3.0, 0.1, 1.2, 0.7),
                                  CameraPose(-2.0, 0.3, 2.5, -0.2, 0.6, -2.5)])
def test_project_back_project_round_trip(pose):
    cam = PinholeCamera(lab_camera_intrinsics(), pose)
    rng = np.random.default_rng(1)
    uv = rng.uniform([0, 0], [639, 479], size=(20, 2))
    pts = cam.back_project(uv, 0.4)
    np.testing.assert_allclose(pts[:, 2], 0.4)
    np.testing.assert_allclose(cam.project(pts), uv, atol=1e-8)


def test_back_project_jacobian_matches_finite_differences(lab):
    cam = PinholeCamera(lab_camera_intrinsics(), CameraPose(0.2, 0.1, 3.0, 0.05, 1.1, 0.4))
    uv, h = np.array([100.0, 400.0]), 0.5
    jac = cam.back_project_jacobian(uv, h)
    num = np.empty((2, 3))
    for k, step in enumerate(([1e-4, 0.0, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, 1e-6])):
        s = np.array(step)
        plus = cam.back_project(uv + s[:2], h + s[2])[:2]
        minus = cam.back_project(uv - s[:2], h - s[2])[:2]
        num[:, k] = (plus - minus) / (2 * np.linalg.norm(s))
    np.testing.assert_allclose(jac, num, rtol=1e-5, atol=1e-10)
    # Lab camera: one pixel on the marker plane is depth / f metres.
    np.testing.assert_allclose(np.abs(lab.back_project_jacobian([319.5, 239.5], 0.5)[:, :2]),
                               np.array([[1, 0], [0, 1]]) * 3.5 / lab.intrinsics.fx, atol=1e-12)


@pytest.mark.parametrize("rpy", [(0.0, math.pi / 2, 0.0), (0.0, math.pi / 2, 0.8), (0.3, 0.9, -2.0),
                                 (-0.2, -0.4, 3.0)])
def test_from_optical_rotation_round_trip(rpy):
    pose = CameraPose(0.1, 0.2, 3.0, *rpy)
    back = CameraPose.from_optical_rotation(pose.position, pose.r_world_optical)
    np.testing.assert_allclose(back.r_world_optical, pose.r_world_optical, atol=1e-9)
    np.testing.assert_allclose(back.position, pose.position)


def test_rpy_matrix_is_z_y_x():
    r = rpy_matrix(0.3, -0.2, 1.1)
    rx = np.array([[1, 0, 0], [0, math.cos(0.3), -math.sin(0.3)], [0, math.sin(0.3), math.cos(0.3)]])
    ry = np.array([[math.cos(-0.2), 0, math.sin(-0.2)], [0, 1, 0], [-math.sin(-0.2), 0, math.cos(-0.2)]])
    rz = np.array([[math.cos(1.1), -math.sin(1.1), 0], [math.sin(1.1), math.cos(1.1), 0], [0, 0, 1]])
    np.testing.assert_allclose(r, rz @ ry @ rx, atol=1e-12)


def test_from_k_and_bad_input():
    i = CameraIntrinsics.from_k([500, 0, 320, 0, 510, 240, 0, 0, 1], 640, 480)
    assert (i.fx, i.fy, i.cx, i.cy) == (500, 510, 320, 240)
    with pytest.raises(ValueError, match="K must"):
        CameraIntrinsics.from_k([500, 1, 320, 0, 510, 240, 0, 0, 1], 640, 480)
    with pytest.raises(ValueError, match="fx and fy"):
        CameraIntrinsics(-1.0, 1.0, 0.0, 0.0, 10, 10)
    with pytest.raises(ValueError, match="width and height"):
        CameraIntrinsics(1.0, 1.0, 0.0, 0.0, 0, 10)
    with pytest.raises(ValueError, match="hfov"):
        CameraIntrinsics.from_fov(640, 480, 4.0)
    with pytest.raises(ValueError, match="pitch"):
        CameraPose(pitch=float("nan"))


def test_rays_that_miss_the_plane_raise(lab):
    with pytest.raises(ValueError, match="does not reach the plane"):
        lab.back_project([300.0, 200.0], 5.0)   # plane above the camera
    with pytest.raises(ValueError, match="behind the camera"):
        lab.project([0.0, 0.0, 4.5])
