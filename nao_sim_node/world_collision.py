"""Which robot links collide with each other in NaoWorld.

Only the two legs (thighs, tibias, feet) collide with each other, so crossing legs in turns and
narrow stances push apart; every other self pair is off because the primitive shapes of
neighbouring links (torso/thigh, bicep/torso) overlap by design. Every link still hits the floor.
"""
from __future__ import annotations

import pybullet as pb

LEFT_LEG = ("LThigh", "LTibia", "l_ankle")
RIGHT_LEG = ("RThigh", "RTibia", "r_ankle")


def colliding_leg_pairs() -> list[tuple[str, str]]:
    return [(a, b) for a in LEFT_LEG for b in RIGHT_LEG]


def configure_self_collision(robot: int, link_index: dict[str, int], legs_collide: bool, client: int) -> None:
    """Disables every self pair of links with collision shapes except left leg vs right leg."""
    colliders = [link for link in link_index.values()
                 if pb.getCollisionShapeData(robot, link, physicsClientId=client)]
    allowed = {frozenset((link_index[a], link_index[b])) for a, b in colliding_leg_pairs()} if legs_collide else set()
    for i, a in enumerate(colliders):
        for b in colliders[i + 1:]:
            if frozenset((a, b)) not in allowed:
                pb.setCollisionFilterPair(robot, robot, a, b, 0, physicsClientId=client)
