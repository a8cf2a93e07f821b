"""Pose estimator on synthetic renders with known hat poses: accuracy, noise, covariance, failures."""
import math

import numpy as np
import pytest

from ak_vision.camera_model import CameraPose, lab_camera_intrinsics
from ak_vision.markers import MarkerGeometry
from ak_vision.pose_estimator import SEPARATION_MISMATCH, Estimate, MarkerPoseEstimator, NotVisible
from ak_vision.synthetic_scene import HatPose, cover_disc, render_hat

GEOMETRY = MarkerGeometry()
# Hat-centre region where both whole discs stay in view for any heading (docs/vision.md):
# marker plane footprint x in [-0.44, 0.94], y in [-0.92, 0.92], minus 0.08 m of disc reach and
# 0.02 m so that no disc touches the image border.
X_RANGE, Y_RANGE = (-0.34, 0.84), (-0.5, 0.5)


@pytest.fixture(scope="module")
def estimator():
    return MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), GEOMETRY)


def _hat(x, y, yaw):
    return HatPose(x, y, yaw, GEOMETRY.marker_height, pitch=GEOMETRY.hat_pitch)


def _error(est, hat):
    return np.array([est.x - hat.x, est.y - hat.y, math.remainder(est.yaw - hat.yaw, 2 * math.pi)])


def _random_hats(n, seed):
    rng = np.random.default_rng(seed)
    return [_hat(rng.uniform(*X_RANGE), rng.uniform(*Y_RANGE), rng.uniform(-math.pi, math.pi)) for _ in range(n)]


def _grid_hats():
    return [_hat(x, y, yaw) for x in (X_RANGE[0], 0.25, X_RANGE[1]) for y in (-0.5, 0.0, 0.5)
            for yaw in (0.0, 2.2, -1.9)]


def test_clean_accuracy_across_the_walking_area(estimator):
    pos, head = [], []
    for hat in _grid_hats() + _random_hats(15, seed=11):
        est = estimator.estimate(render_hat(estimator.camera, hat, GEOMETRY))
        assert isinstance(est, Estimate), est
        err = _error(est, hat)
        pos.append(math.hypot(err[0], err[1]))
        head.append(abs(err[2]))
    assert max(pos) < 1e-3
    assert math.degrees(max(head)) < 0.2


def test_hard_edged_renders_stay_within_a_third_of_a_millimetre(estimator):
    # Hard edges = TinyRenderer-like digitisation; its centroid error is the floor of the covariance.
    for hat in _random_hats(12, seed=5):
        est = estimator.estimate(render_hat(estimator.camera, hat, GEOMETRY, supersample=1))
        err = _error(est, hat)
        assert math.hypot(err[0], err[1]) < 0.4e-3
        assert math.degrees(abs(err[2])) < 0.35
        assert np.all(np.abs(err) < 3.5 * est.std)


def test_noisy_images_bounded_and_inside_the_covariance(estimator):
    rng = np.random.default_rng(7)
    for hat in _random_hats(12, seed=3):
        img = render_hat(estimator.camera, hat, GEOMETRY, noise_sigma=8 / 255, blur_sigma=0.5, rng=rng)
        est = estimator.estimate(img)
        assert isinstance(est, Estimate), est
        err = _error(est, hat)
        assert math.hypot(err[0], err[1]) < 0.5e-3
        assert math.degrees(abs(err[2])) < 0.2
        assert np.all(np.abs(err) < 3.0 * est.std)


def test_covariance_noise_part_matches_the_scatter():
    geometry = MarkerGeometry(marker_height_std=0.0, hat_pitch_std=0.0)   # pixel terms only
    est = MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), geometry)
    hat = _hat(0.1, -0.3, 2.0)
    clean_std = est.estimate(render_hat(est.camera, hat, geometry)).std
    rng = np.random.default_rng(5)
    errs, stds = [], []
    for _ in range(25):
        e = est.estimate(render_hat(est.camera, hat, geometry, noise_sigma=24 / 255, rng=rng))
        errs.append(_error(e, hat))
        stds.append(e.std)
    scatter = np.std(errs, axis=0)
    predicted = np.mean(stds, axis=0)
    noise_part = np.sqrt(predicted ** 2 - clean_std ** 2)   # minus the digitisation floor
    assert np.all(predicted > clean_std)                    # the covariance responds to noise
    assert np.all(scatter < predicted)                      # never over-confident
    assert np.all((noise_part > 0.5 * scatter) & (noise_part < 2.0 * scatter)), (noise_part, scatter)


def test_covariance_depends_on_where_the_robot_is(estimator):
    # The height uncertainty moves points radially from the camera's nadir (0.25, 0): more at the edge.
    nadir = estimator.estimate(render_hat(estimator.camera, _hat(0.25, 0.0, 0.0), GEOMETRY))
    edge = estimator.estimate(render_hat(estimator.camera, _hat(0.8, 0.5, 0.0), GEOMETRY))
    assert edge.std[0] > 3 * nadir.std[0] and edge.std[1] > 3 * nadir.std[1]
    # ~ marker_height_std * offset / depth
    assert edge.std[1] == pytest.approx(0.01 * 0.5 / (4.0 - GEOMETRY.marker_height), rel=0.2)


def _cover_red(img, est, hat, fraction, angle):
    """Hide `fraction` of the red disc's area behind a straight edge (an arm) at `angle`."""
    red, _ = hat.disc_centres(GEOMETRY)
    r_px = GEOMETRY.disc_radius * est.camera.intrinsics.fx / (4.0 - red[2])
    return cover_disc(img, est.camera.project(red), r_px, fraction, angle)


def test_partly_hidden_marker_is_bounded_or_not_visible(estimator):
    hat = _hat(0.5, 0.2, 0.9)
    base = render_hat(estimator.camera, hat, GEOMETRY)
    full = estimator.estimate(base)
    rng = np.random.default_rng(4)
    outcomes = {}
    for fraction in np.arange(0.05, 0.96, 0.05):
        for angle in rng.uniform(0, 2 * math.pi, size=3):
            est = estimator.estimate(_cover_red(base, estimator, hat, fraction, angle))
            if isinstance(est, NotVisible):
                assert est.reason in ("red_partly_hidden", "red_missing")
                outcomes[round(fraction, 2)] = "not_visible"
                continue
            err = _error(est, hat)
            assert np.all(np.abs(err) < 3.0 * est.std), (fraction, err, est.std)   # never far off unannounced
            assert est.std[2] > full.std[2]                                         # and less sure
            outcomes[round(fraction, 2)] = "estimate"
    assert outcomes[0.1] == "estimate" and outcomes[0.5] == "not_visible"


def test_missing_marker_is_not_visible(estimator):
    img = np.full((480, 640, 3), 128, np.uint8)
    res = estimator.estimate(img)
    assert isinstance(res, NotVisible) and res.reason == "red_missing"
    assert "no blue disc" in res.detail


def test_marker_out_of_view_is_not_visible(estimator):
    for hat in (_hat(-0.75, 0.0, 0.0), _hat(1.25, 0.0, 0.0), _hat(0.3, 0.8, 1.0)):
        res = estimator.estimate(render_hat(estimator.camera, hat, GEOMETRY))
        assert isinstance(res, NotVisible), hat
        assert res.reason.split("_", 1)[1] in ("missing", "partly_hidden")


def test_two_red_blobs_are_not_visible(estimator):
    hat = _hat(0.3, -0.1, 1.2)
    img = render_hat(estimator.camera, hat, GEOMETRY)
    red, _ = hat.disc_centres(GEOMETRY)
    u, v = np.round(estimator.camera.project(red)).astype(int)
    img[300:320, 50:70] = img[v - 10:v + 10, u - 10:u + 10]
    res = estimator.estimate(img)
    assert isinstance(res, NotVisible) and res.reason == "red_ambiguous"


def test_inconsistent_separation_is_not_visible(estimator):
    res = estimator.pose_from_pixels([300.0, 200.0], [300.0, 300.0], np.eye(2) * 0.01, np.eye(2) * 0.01)
    assert isinstance(res, NotVisible) and res.reason == SEPARATION_MISMATCH
    ok = estimator.pose_from_pixels([340.2, 239.5], [298.8, 239.5], np.eye(2) * 0.01, np.eye(2) * 0.01)
    assert isinstance(ok, Estimate)
    assert ok.yaw == pytest.approx(0.0, abs=1e-9)   # red right of blue in the image = facing +x


def test_level_hat_geometry():
    geometry = MarkerGeometry(hat_pitch=0.0)
    est = MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), geometry)
    hat = HatPose(0.6, -0.4, -2.5, geometry.marker_height)
    res = est.estimate(render_hat(est.camera, hat, geometry))
    err = _error(res, hat)
    assert math.hypot(err[0], err[1]) < 1e-3 and math.degrees(abs(err[2])) < 0.2
    assert res.separation == pytest.approx(0.12, abs=1e-3)
    # Ignoring a real 0.1 rad tilt biases the heading here by ~1 deg: the reason hat_pitch exists.
    tilted = HatPose(0.6, -0.4, -2.5, geometry.marker_height, pitch=0.1)
    biased = est.estimate(render_hat(est.camera, tilted, geometry))
    assert math.degrees(abs(_error(biased, tilted)[2])) > 0.3


def test_bad_parameters_are_rejected():
    with pytest.raises(ValueError, match="separation_tolerance"):
        MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), GEOMETRY, separation_tolerance=2.0)
    with pytest.raises(ValueError, match="disc_radius"):
        MarkerGeometry(disc_radius=-0.01)
    with pytest.raises(ValueError, match="hat_pitch"):
        MarkerGeometry(hat_pitch=1.0)
    with pytest.raises(ValueError, match="separation"):
        MarkerGeometry(separation=0.03)


def test_camera_turned_a_quarter_turn_covers_the_whole_walking_area():
    # Suggested lab set-up: long image side along world x (yaw +pi/2: image right = world +x).
    pose = CameraPose(0.25, 0.0, 4.0, 0.0, math.pi / 2, math.pi / 2)
    np.testing.assert_allclose(pose.r_world_optical[:, 0], [1, 0, 0], atol=1e-12)
    est = MarkerPoseEstimator(lab_camera_intrinsics(), pose, GEOMETRY)
    for hat in (_hat(-0.5, -0.5, 0.4), _hat(1.0, 0.5, -2.8), _hat(1.0, -0.5, math.pi / 2)):
        res = est.estimate(render_hat(est.camera, hat, GEOMETRY))
        assert isinstance(res, Estimate), res
        err = _error(res, hat)
        assert math.hypot(err[0], err[1]) < 1e-3 and math.degrees(abs(err[2])) < 0.2


def test_covariance_is_the_first_order_propagation_of_the_inputs():
    # Finite differences through the public API: pixels via pose_from_pixels, height/tilt via geometry.
    red_px, blue_px = np.array([210.0, 120.0]), np.array([240.0, 150.0])
    red_cov, blue_cov = np.array([[0.02, 0.005], [0.005, 0.03]]), np.diag([0.01, 0.04])

    def pose(r, b, height=GEOMETRY.marker_height, pitch=GEOMETRY.hat_pitch):
        geometry = MarkerGeometry(marker_height=height, hat_pitch=pitch)
        est = MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), geometry)
        return est.pose_from_pixels(r, b, red_cov, blue_cov).pose

    cols = []
    for k in range(4):
        step = np.zeros(4)
        step[k] = 1e-3
        r_p, b_p = red_px + step[:2], blue_px + step[2:]
        r_m, b_m = red_px - step[:2], blue_px - step[2:]
        cols.append((pose(r_p, b_p) - pose(r_m, b_m)) / 2e-3)
    h, p = GEOMETRY.marker_height, GEOMETRY.hat_pitch
    cols.append((pose(red_px, blue_px, height=h + 1e-4) - pose(red_px, blue_px, height=h - 1e-4)) / 2e-4)
    cols.append((pose(red_px, blue_px, pitch=p + 1e-4) - pose(red_px, blue_px, pitch=p - 1e-4)) / 2e-4)
    jac = np.column_stack(cols)
    cov_in = np.zeros((6, 6))
    cov_in[0:2, 0:2], cov_in[2:4, 2:4] = red_cov, blue_cov
    cov_in[4, 4], cov_in[5, 5] = GEOMETRY.marker_height_std ** 2, GEOMETRY.hat_pitch_std ** 2
    est = MarkerPoseEstimator(lab_camera_intrinsics(), CameraPose(), GEOMETRY)
    got = est.pose_from_pixels(red_px, blue_px, red_cov, blue_cov).covariance
    np.testing.assert_allclose(got, jac @ cov_in @ jac.T, rtol=1e-5, atol=1e-14)
