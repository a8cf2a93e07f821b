"""The 36 loci of the walk genome (paper, Table 1): names, ranges, units and meaning.

This table is the single definition of the genome space. The ak_motion node declares one ROS
parameter per locus from it (descriptor ranges = the min/max columns), the walk engine reads a
genome through it, and the GA gets its bounds from it (or, over ROS, from describe_parameters).
Pure Python: no rclpy import.

Names are Table 1's, with two typos fixed so that they are valid, unambiguous ROS parameter
names: locus 15 ``pLipYawPitchStiffness`` -> ``LHipYawPitchStiffness`` and locus 29
``LShoulderPitch Stiffness`` -> ``LShoulderPitchStiffness``.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Mapping


@dataclass(frozen=True)
class Locus:
    index: int          # Table 1 locus number
    name: str           # ROS parameter name
    low: float          # Table 1 minimum (inclusive)
    high: float         # Table 1 maximum (inclusive)
    unit: str           # SI unit (or 'deg' where NaoQi 1.x takes degrees, as Table 1's ranges do)
    meaning: str        # what the walk engine does with it
    is_int: bool = False

    @property
    def span(self) -> float:
        return self.high - self.low

    def description(self) -> str:
        return f"Table 1 locus {self.index} [{self.unit}]: {self.meaning}"


def _stiffness(index: int, joint: str) -> Locus:
    return Locus(index, f"{joint}Stiffness", 0.0, 1.0, "1",
                 f"stiffness of {joint} during the walk: fraction of the joint's maximum motor "
                 f"torque the servo may use (NaoQi semantics, 0 = limp)")


LOCI: tuple[Locus, ...] = (
    Locus(0, "MaxStepLength", 0.001, 0.09, "m",
          "longest forward/backward step; the planner uses ceil(distance/MaxStepLength) equal steps"),
    Locus(1, "MaxStepHeight", 0.001, 0.08, "m", "peak height of the swing foot above the floor"),
    Locus(2, "MaxSideStepLength", 0.001, 0.06, "m",
          "longest sideways step; the planner uses ceil(distance/MaxSideStepLength) equal steps"),
    Locus(3, "MaxTurnAngle", 0.001, 1.0, "rad",
          "largest yaw change per step in turns (the engine caps it at the hip's reach, 0.5 rad)"),
    Locus(4, "zmpOffsetX", 0.001, 0.05, "m",
          "forward shift of the ZMP reference inside the support foot, from the ankle"),
    Locus(5, "zmpOffsetY", -0.05, 0.05, "m",
          "inward (towards the other foot) shift of the ZMP reference inside the support foot"),
    Locus(6, "pLHipRollBacklashCompensator", 0.0, 15.0, "deg",
          "extra LHipRoll angle added while the left leg supports alone, against hip sag"),
    Locus(7, "pRHipRollBacklashCompensator", -15.0, 0.0, "deg",
          "extra RHipRoll angle added while the right leg supports alone, against hip sag"),
    Locus(8, "pHipHeight", 0.001, 0.9, "m",
          "height of the hip joints above the soles during the walk, clamped to the leg's "
          "reachable band (see docs/walk_engine.md)"),
    Locus(9, "pTorsoYOrientation", -20.0, 20.0, "deg", "torso pitch during the walk (positive leans forward)"),
    Locus(10, "pShoulderMedian", 1.5, 1.9, "rad", "ShoulderPitch angle the arm swings about"),
    Locus(11, "pShoulderAmplitude", 0.1, 0.5, "rad",
          "ShoulderPitch swing amplitude, in counter-phase with the leg on the same side"),
    Locus(12, "pElbowAmplitude", 1.5, 1.9, "rad",
          "Table 1 gives this locus the shoulder-median range; the engine uses it as the ElbowYaw "
          "hold angle magnitude (StandInit: 1.39), i.e. how far the forearms are turned inward"),
    Locus(13, "pElbowMedian", 0.1, 0.5, "rad",
          "ElbowRoll median bend magnitude; the elbow bends further by half the shoulder "
          "swing as the arm swings forward"),
    Locus(14, "pArmsEnable", 0.0, 1.0, "1",
          "arm swing switch: values >= 0.5 swing the arms, below they hold the median posture"),
    _stiffness(15, "LHipYawPitch"),
    _stiffness(16, "RHipYawPitch"),
    _stiffness(17, "LKneePitch"),
    _stiffness(18, "RKneePitch"),
    _stiffness(19, "LHipRoll"),
    _stiffness(20, "RHipRoll"),
    _stiffness(21, "LHipPitch"),
    _stiffness(22, "RHipPitch"),
    _stiffness(23, "LAnkleRoll"),
    _stiffness(24, "RAnkleRoll"),
    _stiffness(25, "LAnklePitch"),
    _stiffness(26, "RAnklePitch"),
    _stiffness(27, "LShoulderRoll"),
    _stiffness(28, "RShoulderRoll"),
    _stiffness(29, "LShoulderPitch"),
    _stiffness(30, "RShoulderPitch"),
    _stiffness(31, "LElbowYaw"),
    _stiffness(32, "RElbowYaw"),
    _stiffness(33, "LElbowRoll"),
    _stiffness(34, "RElbowRoll"),
    Locus(35, "SampleRate", 18, 27, "samples",
          "motion cycles of 20 ms per step: step period = SampleRate x 0.02 s", is_int=True),
)

NAMES: tuple[str, ...] = tuple(locus.name for locus in LOCI)
BY_NAME: dict[str, Locus] = {locus.name: locus for locus in LOCI}
assert [locus.index for locus in LOCI] == list(range(36))


class GenomeError(ValueError):
    """A genome value that Table 1 does not allow; the message names the locus and its range."""


def check_value(name: str, value) -> float | int:
    """Validate one locus value; return it as float (or int for integer loci). Raises GenomeError."""
    locus = BY_NAME.get(name)
    if locus is None:
        raise GenomeError(f"unknown locus '{name}'; valid loci: {', '.join(NAMES)}")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        kind = "an integer" if locus.is_int else "a number"
        raise GenomeError(f"{name} must be {kind} in [{locus.low:g}, {locus.high:g}], got {value!r}")
    if locus.is_int and not float(value).is_integer():
        raise GenomeError(f"{name} must be an integer in [{locus.low:g}, {locus.high:g}], got {value!r}")
    if not math.isfinite(value) or not (locus.low <= value <= locus.high):
        raise GenomeError(f"{name} must be in [{locus.low:g}, {locus.high:g}] {locus.unit}, got {value!r}")
    return int(value) if locus.is_int else float(value)


def check_genome(values: Mapping[str, float]) -> dict[str, float | int]:
    """Validate a complete genome (all 36 loci, nothing else). Raises GenomeError."""
    missing = [n for n in NAMES if n not in values]
    if missing:
        raise GenomeError(f"genome lacks loci: {', '.join(missing)}")
    return {name: check_value(name, values[name]) for name in NAMES}
