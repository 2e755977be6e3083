"""The SDA10F-like robot's joints, controller groups and nominal configurations.

Controller conventions (ROS-Industrial ``motoman_driver``, cell-facts section 1): groups
r1 = left arm, r2 = right arm, b1 = torso; a trajectory lists each group's joints contiguously,
in controller order. dexlift plans the torso and the working arm; the other arm stays parked.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

ARM_JOINT_SUFFIXES = ("1_s", "2_l", "3_e", "4_u", "5_r", "6_b", "7_t")
TORSO_JOINT = "torso_joint_b1"


def arm_joints(side: str) -> list[str]:
    """``arm_<side>_joint_1_s`` ... ``arm_<side>_joint_7_t``."""
    return [f"arm_{side}_joint_{s}" for s in ARM_JOINT_SUFFIXES]


def controller_groups() -> dict[str, list[str]]:
    """The motoman_driver groups, in controller order."""
    return {"r1": arm_joints("left"), "r2": arm_joints("right"), "b1": [TORSO_JOINT]}


def planned_joints(working_arm: str) -> list[str]:
    """The joints a plan moves: the working arm's group, then the torso (each contiguous)."""
    return [*arm_joints(working_arm), TORSO_JOINT]


PARKED_ARM = {"1_s": np.pi / 2, "2_l": 0.6, "3_e": 0.0, "4_u": -1.2, "5_r": 0.0, "6_b": 0.0,
              "7_t": 0.0}
"""The idle arm's parked pose (rad): upper arm down beside the torso, elbow bent, the flange
about 0.45 m out from the robot's centre plane at z = 0.5 m, clear of the table."""

READY_ARM = {"1_s": np.pi / 2, "2_l": 1.2, "3_e": 0.0, "4_u": -1.8, "5_r": 0.0, "6_b": 0.0,
             "7_t": 0.0}
"""The working arm's starting guess (rad), elbow down and the forearm forward; IK refines it."""


def nominal_positions(plant: MultibodyPlant, working_arm: str) -> np.ndarray:
    """Positions of the robot model instance: the working arm ready, the other arm parked."""
    robot = plant.GetModelInstanceByName("sda10f")
    q = np.zeros(plant.num_positions(robot))
    offset = plant.GetJointByName(TORSO_JOINT, robot).position_start()
    for side in ("left", "right"):
        pose = READY_ARM if side == working_arm else PARKED_ARM
        for suffix, value in pose.items():
            joint = plant.GetJointByName(f"arm_{side}_joint_{suffix}", robot)
            q[joint.position_start() - offset] = value
    return q
