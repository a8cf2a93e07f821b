"""TravelTracker arithmetic: distances, reference-frame displacement, unwrapped heading change."""
import math

import numpy as np
import pytest

from ak_vision.pose_estimator import Estimate, NotVisible
from ak_vision.travel_tracker import TravelTracker


def _estimate(x, y, yaw, std=0.001):
    cov = np.diag([std ** 2, std ** 2, 1e-6])
    return Estimate(x, y, yaw, cov, np.zeros(2), np.zeros(2), 0.12, 0.57)


def _tracked(poses):
    tracker = TravelTracker()
    tracker.set_reference(poses[0])
    for p in poses[1:]:
        assert tracker.update(p)
    return tracker.travel()


def test_walk_forward_from_the_origin():
    t = _tracked([(0.0, 0.0, 0.0), (0.3, 0.01, 0.02), (0.75, 0.0, 0.0)])
    assert t.distance == pytest.approx(0.75)
    assert t.forward == pytest.approx(0.75) and t.left == pytest.approx(0.0, abs=1e-12)
    assert t.heading_change == pytest.approx(0.0)


def test_displacement_is_in_the_reference_heading_frame():
    # Facing +y (yaw pi/2): a step to world +y is forward, to world +x is to the right.
    t = _tracked([(1.0, 2.0, math.pi / 2), (1.0, 2.5, math.pi / 2)])
    assert (t.forward, t.left) == (pytest.approx(0.5), pytest.approx(0.0, abs=1e-12))
    t = _tracked([(1.0, 2.0, math.pi / 2), (1.3, 2.0, math.pi / 2)])
    assert (t.forward, t.left) == (pytest.approx(0.0, abs=1e-12), pytest.approx(-0.3))
    # Sideways left 0.3 m and backward 0.3 m from heading 30 deg.
    a = math.radians(30)
    t = _tracked([(0.0, 0.0, a), (-0.3 * math.sin(a), 0.3 * math.cos(a), a)])
    assert t.left == pytest.approx(0.3) and t.forward == pytest.approx(0.0, abs=1e-12)
    t = _tracked([(0.0, 0.0, a), (-0.3 * math.cos(a), -0.3 * math.sin(a), a)])
    assert t.forward == pytest.approx(-0.3) and t.distance == pytest.approx(0.3)


def test_ninety_degree_turn_in_place():
    yaws = np.linspace(0.0, math.pi / 2, 10)
    t = _tracked([(0.0, 0.0, y) for y in yaws])
    assert t.heading_change == pytest.approx(math.pi / 2)
    assert t.distance == pytest.approx(0.0)
    t = _tracked([(0.0, 0.0, -y) for y in yaws])
    assert t.heading_change == pytest.approx(-math.pi / 2)


def test_turns_across_plus_minus_pi_accumulate():
    # From 170 deg turning left by 90 deg: estimates wrap to negative yaws.
    yaws = [math.remainder(math.radians(170) + k * math.radians(10), 2 * math.pi) for k in range(10)]
    assert min(yaws) < 0 < max(yaws)
    t = _tracked([(0.0, 0.0, y) for y in yaws])
    assert t.heading_change == pytest.approx(math.radians(90))
    # A full turn right in 8 steps: -2 pi, not 0.
    yaws = [math.remainder(0.3 - k * math.pi / 4, 2 * math.pi) for k in range(9)]
    assert _tracked([(0.0, 0.0, y) for y in yaws]).heading_change == pytest.approx(-2 * math.pi)


def test_not_visible_updates_are_ignored():
    tracker = TravelTracker()
    tracker.set_reference(_estimate(0.0, 0.0, 0.0))
    assert tracker.update(_estimate(0.4, 0.0, 0.1))
    assert not tracker.update(NotVisible("red_missing", "no red disc in the image"))
    t = tracker.travel()
    assert t.distance == pytest.approx(0.4) and t.heading_change == pytest.approx(0.1)


def test_distance_uncertainty_from_both_covariances():
    tracker = TravelTracker()
    tracker.set_reference(_estimate(0.0, 0.0, 0.0, std=0.001))
    tracker.update(_estimate(0.75, 0.0, 0.0, std=0.002))
    assert tracker.travel().distance_std == pytest.approx(math.sqrt(0.001 ** 2 + 0.002 ** 2))
    assert math.isnan(_tracked([(0, 0, 0), (1, 0, 0)]).distance_std)   # plain tuples carry no covariance


def test_new_reference_restarts_the_count():
    tracker = TravelTracker()
    tracker.set_reference((0.0, 0.0, 0.0))
    tracker.update((0.5, 0.0, 3.0))
    tracker.set_reference((0.5, 0.0, 3.0))
    t = tracker.travel()
    assert t.distance == 0.0 and t.heading_change == 0.0


def test_hat_offset_makes_a_turn_in_place_stay_in_place():
    offset = 0.0342
    hat = [(offset * math.cos(y), offset * math.sin(y), y) for y in np.linspace(0.0, math.pi / 2, 5)]
    plain = _tracked(hat)
    assert plain.distance == pytest.approx(2 * offset * math.sin(math.pi / 4))   # the hat's chord
    tracker = TravelTracker(hat_offset=(offset, 0.0))
    tracker.set_reference(hat[0])
    for p in hat[1:]:
        tracker.update(p)
    t = tracker.travel()
    assert t.distance == pytest.approx(0.0, abs=1e-12)
    assert t.heading_change == pytest.approx(math.pi / 2)


def test_hat_offset_adds_the_heading_uncertainty_to_the_distance():
    cov = np.diag([0.0, 0.0, 0.01 ** 2])       # heading only
    ref = Estimate(0.0, 0.0, 0.0, cov, np.zeros(2), np.zeros(2), 0.12, 0.57)
    end = Estimate(0.0, 0.5, 0.0, cov, np.zeros(2), np.zeros(2), 0.12, 0.57)
    tracker = TravelTracker(hat_offset=(0.1, 0.0))
    tracker.set_reference(ref)
    tracker.update(end)
    # A heading error d moves the tracked point sideways (here along y) by 0.1 d, in each pose.
    assert tracker.travel().distance_std == pytest.approx(math.sqrt(2) * 0.1 * 0.01)


def test_misuse_raises():
    tracker = TravelTracker()
    assert not tracker.has_reference
    with pytest.raises(RuntimeError, match="set_reference"):
        tracker.travel()
    with pytest.raises(RuntimeError, match="set_reference"):
        tracker.update((0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="pose must be"):
        tracker.set_reference((0.0, 0.0))
    with pytest.raises(ValueError, match="pose must be"):
        tracker.set_reference((0.0, float("nan"), 0.0))
    with pytest.raises(ValueError, match="hat_offset"):
        TravelTracker(hat_offset=(0.1,))
