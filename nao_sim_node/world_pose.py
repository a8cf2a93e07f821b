"""Start-pose geometry of NaoWorld: soles flat, feet midpoint at the (jittered) origin.

PyBullet places a body by its base inertial frame; these helpers go between that frame and the
URDF torso link frame (walk facts traps 6 and 7).
"""
from __future__ import annotations

import numpy as np
import pybullet as pb


Pose = tuple[tuple[float, ...], tuple[float, ...]]     # (position xyz, quaternion xyzw)


def link_frame_from_inertial(com_pos, com_orn, local_inertial: Pose) -> Pose:
    """Torso link frame pose from the base inertial pose; local_inertial = getDynamicsInfo(...)[3:5]."""
    inv_pos, inv_orn = pb.invertTransform(local_inertial[0], local_inertial[1])
    return pb.multiplyTransforms(com_pos, com_orn, inv_pos, inv_orn)


def inertial_from_link_frame(link_pos, link_orn, local_inertial: Pose) -> Pose:
    return pb.multiplyTransforms(link_pos, link_orn, local_inertial[0], local_inertial[1])


def base_pose_for_stand(robot: int, link_index: dict[str, int], local_inertial: Pose,
                        xy_offset: tuple[float, float], yaw: float, client: int) -> Pose:
    """Base inertial pose that puts the current joint posture's soles flat on z = 0, their midpoint
    at xy_offset and the sole heading at yaw. Joint angles must already be set."""
    # Sole poses in the torso link frame: place the torso at the identity first.
    pos0, orn0 = inertial_from_link_frame((0, 0, 0), (0, 0, 0, 1), local_inertial)
    pb.resetBasePositionAndOrientation(robot, pos0, orn0, physicsClientId=client)
    soles = [pb.getLinkState(robot, link_index[name], computeForwardKinematics=1, physicsClientId=client)
             for name in ("l_sole", "r_sole")]
    mid = (np.array(soles[0][4]) + np.array(soles[1][4])) / 2.0
    sole_orn = soles[0][5]                    # both soles share one orientation in a symmetric posture
    inv_pos, inv_orn = pb.invertTransform(mid.tolist(), sole_orn)   # torso in the mid-sole frame
    mid_world = (float(xy_offset[0]), float(xy_offset[1]), 0.0)
    heading = pb.getQuaternionFromEuler((0.0, 0.0, yaw))
    torso_pos, torso_orn = pb.multiplyTransforms(mid_world, heading, inv_pos, inv_orn)
    return inertial_from_link_frame(torso_pos, torso_orn, local_inertial)
