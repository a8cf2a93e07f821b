"""Arm posture during the walk from the five arm loci (Table 1 loci 10-14).

sigma in [-1, 1] is the left foot's lead over the right foot along the torso's x axis, divided by
the plan's straight step length: +1 when the left foot is a full step ahead. Arms swing in
counter-phase with the leg on their side, so a positive sigma swings the left arm back (larger
ShoulderPitch) and the right arm forward. Side steps and turns have no straight step: sigma = 0
and the arms hold their median posture.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

SHOULDER_ROLL = 0.30     # rad, StandInit's outward roll, held (no locus sets it)
WRIST_YAW = 0.0          # rad, StandInit
HAND = 0.25              # opening fraction, StandInit

ARM_JOINTS: tuple[str, ...] = ("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll",
                               "LWristYaw", "LHand", "RShoulderPitch", "RShoulderRoll", "RElbowYaw",
                               "RElbowRoll", "RWristYaw", "RHand")


@dataclass(frozen=True)
class ArmParameters:
    shoulder_median: float      # pShoulderMedian [rad]
    shoulder_amplitude: float   # pShoulderAmplitude [rad]
    elbow_yaw: float            # pElbowAmplitude [rad], the ElbowYaw hold magnitude
    elbow_roll: float           # pElbowMedian [rad], the ElbowRoll median bend magnitude
    enabled: bool               # pArmsEnable >= 0.5

    @classmethod
    def from_genome(cls, genome: Mapping[str, float]) -> "ArmParameters":
        return cls(float(genome["pShoulderMedian"]), float(genome["pShoulderAmplitude"]),
                   float(genome["pElbowAmplitude"]), float(genome["pElbowMedian"]),
                   float(genome["pArmsEnable"]) >= 0.5)


def arm_positions(params: ArmParameters, sigma: float) -> tuple[float, ...]:
    """The 12 arm joint angles (ARM_JOINTS order) for swing signal sigma."""
    s = max(-1.0, min(1.0, sigma)) if params.enabled else 0.0
    swing = params.shoulder_amplitude * s
    left_pitch = params.shoulder_median + swing
    right_pitch = params.shoulder_median - swing
    # An arm swinging forward (pitch below the median) bends its elbow by half the swing.
    left_roll = -(params.elbow_roll + 0.5 * max(0.0, -swing))
    right_roll = params.elbow_roll + 0.5 * max(0.0, swing)
    return (left_pitch, SHOULDER_ROLL, -params.elbow_yaw, left_roll, WRIST_YAW, HAND,
            right_pitch, -SHOULDER_ROLL, params.elbow_yaw, right_roll, -WRIST_YAW, HAND)
