"""The estimator on the world's own TinyRenderer images of the URDF robot, against ground truth.

Truth, two ways that must agree:
- the marker_hat link pose (NaoWorld.link_pose): disc top-face centres at (+-0.06, 0, 0.004) in it;
- NaoWorld.ground_truth() (torso) + the hat offset (0, 0, 0.1265 + 0.118 + 0.004) in the torso frame
  (URDF HeadYaw origin, marker_hat_joint origin, disc top face), valid with the head joints at 0.
Compared: the floor projection of the two disc centres' midpoint (x, y) and the heading of red - blue.
"""
import math

import numpy as np
import pytest

world_mod = pytest.importorskip("nao_sim_node.world")
from nao_sim_node.variation import TryVariation  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from ak_vision.camera_model import CameraIntrinsics, CameraPose  # noqa: E402
from ak_vision.markers import SIM_HAT_FORWARD_OFFSET, MarkerGeometry  # noqa: E402
from ak_vision.pose_estimator import Estimate, MarkerPoseEstimator  # noqa: E402
from ak_vision.travel_tracker import TravelTracker  # noqa: E402

DISC_TOP = 0.004
HAT_IN_TORSO = np.array([0.0, 0.0, 0.1265 + 0.118 + DISC_TOP])
# (dx, dy, yaw) start offsets: StandInit at the origin, then spread over the visible area.
PLACEMENTS = [(0.0, 0.0, 0.0), (0.7, 0.3, 1.0), (-0.3, -0.4, 2.5), (0.5, -0.5, -2.0), (0.2, 0.4, 3.1)]


@pytest.fixture(scope="module")
def world():
    w = world_mod.NaoWorld(floor="carpet")
    yield w
    w.close()


@pytest.fixture(scope="module")
def estimator(world):
    cam = world.camera_model
    intr = CameraIntrinsics(cam.fx, cam.fy, cam.cx, cam.cy, cam.width, cam.height)
    return MarkerPoseEstimator(intr, CameraPose.from_optical_rotation(cam.position, cam.rotation), MarkerGeometry())


def _truth_from_hat_link(world):
    p, q = world.link_pose("marker_hat")
    r = Rotation.from_quat(q).as_matrix()
    red, blue = p + r @ [0.06, 0.0, DISC_TOP], p + r @ [-0.06, 0.0, DISC_TOP]
    d = red - blue
    return 0.5 * (red + blue), math.atan2(d[1], d[0])


def _truth_from_torso(world):
    gt = world.ground_truth()
    r = Rotation.from_quat(gt.orientation).as_matrix()
    return gt.position + r @ HAT_IN_TORSO, math.atan2(r[1, 0], r[0, 0])


def test_marker_height_default_matches_the_urdf_robot(world):
    world.reset()
    mid, _ = _truth_from_hat_link(world)
    assert mid[2] == pytest.approx(MarkerGeometry().marker_height, abs=1e-3), \
        "urdf/nao.urdf changed: update DEFAULT_MARKER_HEIGHT in ak_vision/markers.py"
    _, q = world.link_pose("marker_hat")
    assert Rotation.from_quat(q).as_euler("xyz")[1] == pytest.approx(MarkerGeometry().hat_pitch, abs=5e-3)


@pytest.mark.parametrize("placement", PLACEMENTS)
def test_estimate_matches_ground_truth(world, estimator, placement):
    dx, dy, yaw = placement
    world.reset(variation=TryVariation(start_xy_jitter_m=(dx, dy), start_yaw_jitter_rad=yaw))
    hat_mid, hat_yaw = _truth_from_hat_link(world)
    torso_mid, torso_yaw = _truth_from_torso(world)
    np.testing.assert_allclose(torso_mid, hat_mid, atol=1e-4)     # the two truths agree
    assert math.remainder(torso_yaw - hat_yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-4)
    est = estimator.estimate(world.render_camera())
    assert isinstance(est, Estimate), est
    err = np.array([est.x - hat_mid[0], est.y - hat_mid[1], math.remainder(est.yaw - hat_yaw, 2 * math.pi)])
    assert math.hypot(err[0], err[1]) < 2e-3, err
    assert math.degrees(abs(err[2])) < 0.3, err
    assert np.all(np.abs(err) < 3.0 * est.std)


def test_estimate_after_the_robot_settles(world, estimator):
    world.reset(variation=TryVariation(start_xy_jitter_m=(0.4, -0.2), start_yaw_jitter_rad=-0.7))
    for _ in range(25):   # 0.5 s holding StandInit
        world.step()
    hat_mid, hat_yaw = _truth_from_hat_link(world)
    est = estimator.estimate(world.render_camera())
    assert isinstance(est, Estimate), est
    assert math.hypot(est.x - hat_mid[0], est.y - hat_mid[1]) < 2e-3
    assert math.degrees(abs(math.remainder(est.yaw - hat_yaw, 2 * math.pi))) < 0.3


def _placed_estimate(world, estimator, dx, dy, yaw):
    world.reset(variation=TryVariation(start_xy_jitter_m=(dx, dy), start_yaw_jitter_rad=yaw))
    est = estimator.estimate(world.render_camera())
    assert isinstance(est, Estimate), est
    return est


def test_hat_offset_constant_matches_the_robot(world, estimator):
    est = _placed_estimate(world, estimator, 0.0, 0.0, 0.0)
    assert est.x == pytest.approx(SIM_HAT_FORWARD_OFFSET, abs=1e-3)
    assert est.y == pytest.approx(0.0, abs=1e-3)


@pytest.mark.parametrize("end, travel", [
    ((0.75, 0.0, 0.0), (0.75, 0.75, 0.0, 0.0)),                  # walk forward 0.75 m
    ((-0.3, 0.0, 0.0), (0.3, -0.3, 0.0, 0.0)),                   # walk backward 0.3 m
    ((0.0, 0.3, 0.0), (0.3, 0.0, 0.3, 0.0)),                     # walk left 0.3 m
    ((0.0, 0.0, math.pi / 2), (0.0, 0.0, 0.0, math.pi / 2)),     # turn left 90 deg in place
])
def test_travel_between_two_placements(world, estimator, end, travel):
    # The feet midpoint is placed exactly (start offset of reset), so the travel is known exactly.
    tracker = TravelTracker(hat_offset=(SIM_HAT_FORWARD_OFFSET, 0.0))
    tracker.set_reference(_placed_estimate(world, estimator, 0.0, 0.0, 0.0))
    tracker.update(_placed_estimate(world, estimator, *end))
    t = tracker.travel()
    distance, forward, left, turn = travel
    assert t.distance == pytest.approx(distance, abs=2e-3)
    assert t.forward == pytest.approx(forward, abs=2e-3) and t.left == pytest.approx(left, abs=2e-3)
    assert math.degrees(abs(t.heading_change - turn)) < 0.3
