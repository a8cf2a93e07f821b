"""Fall detector on synthetic IMU streams (orientation quaternion + gyro), no simulator."""
import math

import numpy as np
import pytest

from ak_motion.fall_detector import FALLEN_TILT, FallDetector, tilt_from_quaternion

DT = 0.02


def pitch_quaternion(angle, yaw=0.0):
    """x y z w of R_z(yaw) R_y(angle)."""
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(angle / 2), math.sin(angle / 2)
    return np.array([-sy * sp, cy * sp, sy * cp, cy * cp])


def feed(detector, tilts, yaw=0.0):
    results = []
    for k, tilt in enumerate(tilts):
        rate = (tilt - tilts[k - 1]) / DT if k else 0.0
        results.append(detector.update(k * DT, pitch_quaternion(tilt, yaw), np.array([0.0, rate, 0.0])))
    return results


def test_tilt_from_quaternion():
    assert tilt_from_quaternion([0, 0, 0, 1]) == pytest.approx(0.0)
    assert tilt_from_quaternion(pitch_quaternion(0.3, yaw=2.0)) == pytest.approx(0.3)
    with pytest.raises(ValueError, match="quaternion"):
        tilt_from_quaternion([0, 0, 0, 0])


def test_walking_sway_and_a_full_torso_lean_are_not_falls():
    t = np.arange(0, 10, DT)
    # StandInit 0.10 rad + 20 deg torso pitch (locus 9's limit) + 0.05 rad of sway at 1 Hz.
    tilts = 0.10 + math.radians(20) + 0.05 * np.sin(2 * math.pi * t)
    assert not any(feed(FallDetector(), list(tilts), yaw=0.7))


def test_slow_lean_past_the_limit_is_a_fall():
    tilts = list(np.linspace(0.1, 1.0, 400))            # 8 s slow lean
    results = feed(FallDetector(), tilts)
    first = results.index(True)
    assert tilts[first] >= FALLEN_TILT
    assert tilts[first - 1] < FALLEN_TILT


def test_fast_tipping_is_caught_before_the_fallen_tilt():
    t = np.arange(0, 1.0, DT)
    tilts = list(0.1 + 0.5 * 9.81 / 0.27 * 0.05 * t ** 2)   # accelerating topple
    results = feed(FallDetector(), tilts)
    first = results.index(True)
    assert tilts[first] < FALLEN_TILT


def test_a_single_noisy_sample_does_not_trigger():
    tilts = [0.1] * 50 + [0.6] + [0.1] * 50             # a glitch in the orientation alone
    detector = FallDetector()
    results = []
    for k, tilt in enumerate(tilts):
        results.append(detector.update(k * DT, pitch_quaternion(tilt), np.zeros(3)))
    assert not any(results)


def test_latches_until_reset():
    d = FallDetector()
    feed(d, [0.1, 1.2])
    assert d.fallen
    assert d.update(1.0, pitch_quaternion(0.1), np.zeros(3))
    d.reset()
    assert not d.update(2.0, pitch_quaternion(0.1), np.zeros(3))


def test_bad_gyro_is_refused():
    with pytest.raises(ValueError, match="gyro"):
        FallDetector().update(0.0, [0, 0, 0, 1], [0.0, math.nan, 0.0])


def test_reset_while_lying_waits_until_the_robot_is_upright_again():
    detector = FallDetector()
    assert feed(detector, [0.1, 0.5, 1.0, 1.5, 1.5])[-1]  # falls over
    detector.reset()                                      # re-armed while still lying on the floor
    assert not any(feed(detector, [1.5] * 10))            # still lying: not a new fall
    assert not any(feed(detector, [0.1] * 5))             # put back on its feet: armed again
    assert feed(detector, [0.1, 0.4, 0.9, 1.2])[-1]       # and the next fall is seen
