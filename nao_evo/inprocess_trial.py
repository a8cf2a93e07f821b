"""One try of a genome in process: NaoWorld + WalkController, no ROS (the benchmark/GA fast path).

The controller sees only the world's sensors; simulator ground truth is read only for the result.
The result's pose is the torso's displacement from its own start pose, in the start heading frame
(x forward, y left, yaw counter-clockwise), so start-pose jitter does not count as error; this is
what the lab camera's before/after marker measurement gives too.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
import time
from typing import Mapping

import numpy as np

from ak_motion.fall_detector import tilt_from_quaternion
from ak_motion.footsteps import check_primitive
from ak_motion.walk_controller import DONE, FALLEN, TIMEOUT, WalkController
from nao_evo.trial_params import START_SETTLE_S
from nao_sim_node.variation import TryVariation
from nao_sim_node.world import NaoWorld

SETTLE_S = 0.5              # s of standing after the walk before the pose is measured
FELL_TILT = 0.8             # rad of ground-truth torso tilt (or ...)
FELL_HEIGHT = 0.20          # m of torso height: below either, the try fell
MOVED_DISTANCE = 0.02       # m: less displacement (and less than MOVED_ANGLE of turn) = did not move
MOVED_ANGLE = 0.05          # rad
_DIRECTIONS = {"walk_forward": (1.0, 0.0), "walk_backward": (-1.0, 0.0),
               "walk_left": (0.0, 1.0), "walk_right": (0.0, -1.0)}
_TURN_SIGNS = {"turn_left": 1.0, "turn_right": -1.0}


@dataclass(frozen=True)
class TrialResult:
    primitive: str
    target: float               # m or rad as commanded
    final_pose: tuple[float, float, float]   # displacement x [m], y [m], yaw [rad] in the start frame
    world_pose: tuple[float, float, float]   # final torso x, y, yaw in `world`
    reached: float              # along the primitive's direction: m (walks) or rad (turns), signed
    distance_error: float       # m from the target point (turns: the position drift)
    heading_error: float        # rad, final yaw minus target yaw (walks: target 0), wrapped
    time_to_finish: float       # s of sim time from the first walk tick to the end (timeout if none)
    fell: bool
    timed_out: bool
    moved: bool
    status: str                 # the controller's final state
    sim_time: float             # s simulated in total
    wall_time: float            # s

    @property
    def delta_d(self) -> float:
        """Formula 1's deviation: cm for walks, deg for turns."""
        if self.primitive in _TURN_SIGNS:
            return abs(math.degrees(self.heading_error))
        return self.distance_error * 100.0


_WORLDS: dict[tuple[str, float | None], NaoWorld] = {}


def _world(floor: str, friction: float | None) -> NaoWorld:
    """One world per floor per process, reset for each try (building one costs ~0.1 s)."""
    key = (floor, friction)
    if key not in _WORLDS:
        _WORLDS[key] = NaoWorld(floor=floor, friction=friction)
    return _WORLDS[key]


def _yaw(q) -> float:
    x, y, z, w = (float(v) for v in q)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def run_trial(genome: Mapping[str, float], primitive: str, target: float, floor: str = "carpet",
              seed: int = 0, variation: TryVariation | None = None, timeout_s: float = 20.0,
              friction: float | None = None) -> TrialResult:
    """Walk one primitive on one floor and measure the outcome from ground truth."""
    target = check_primitive(primitive, target)
    wall0 = time.perf_counter()
    world = _world(floor, friction)
    world.reset(seed=seed, variation=variation)
    controller = WalkController(genome, timeout_s=timeout_s, control_dt=world.control_dt)
    start = world.ground_truth()
    p0, yaw0 = start.position.copy(), _yaw(start.orientation)
    controller.tick(world.sensors())
    fell = False
    settle_ticks = int(round(SETTLE_S / world.control_dt))
    start_tick = int(round(START_SETTLE_S / world.control_dt))   # stand still first, as over ROS
    limit = START_SETTLE_S + timeout_s + SETTLE_S + 1.0
    while world.time < limit:
        if world.tick == start_tick:
            controller.command(primitive, target)
        command = controller.tick(world.sensors())
        # As in the sim node's lock-step, a command drives the joints from the next tick on: this step
        # runs the previous tick's command (StandInit, as reset left it, at the first tick).
        world.step()
        world.set_command(command.positions, command.stiffness)
        truth = world.ground_truth()
        if tilt_from_quaternion(truth.orientation) > FELL_TILT or truth.position[2] < FELL_HEIGHT \
                or world.fault() is not None:
            fell = True
            break
        state = controller.status.state
        if state in (DONE, TIMEOUT, FALLEN):
            settle_ticks -= 1
            if settle_ticks < 0:
                break
    status = controller.status
    truth = world.ground_truth()
    fell = fell or status.state == FALLEN
    c, s = math.cos(yaw0), math.sin(yaw0)
    d = truth.position - p0
    dx, dy = c * d[0] + s * d[1], -s * d[0] + c * d[1]
    dyaw = math.remainder(_yaw(truth.orientation) - yaw0, math.tau)
    if primitive in _TURN_SIGNS:
        sign = _TURN_SIGNS[primitive]
        reached = sign * dyaw
        heading_error = math.remainder(dyaw - sign * target, math.tau)
        distance_error = math.hypot(dx, dy)
    else:
        ux, uy = _DIRECTIONS[primitive]
        reached = dx * ux + dy * uy
        distance_error = math.hypot(dx - ux * target, dy - uy * target)
        heading_error = dyaw
    timed_out = status.state == TIMEOUT or (status.state not in (DONE, FALLEN) and not fell)
    moved = math.hypot(dx, dy) > MOVED_DISTANCE or abs(dyaw) > MOVED_ANGLE
    return TrialResult(primitive, target, (dx, dy, dyaw),
                       (float(truth.position[0]), float(truth.position[1]), _yaw(truth.orientation)),
                       reached, distance_error, heading_error,
                       status.elapsed if status.state == DONE else timeout_s, fell, timed_out, moved,
                       status.state, world.time, time.perf_counter() - wall0)
