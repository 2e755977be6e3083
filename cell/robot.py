"""The SDA10F-like robot's joints, controller groups and nominal configurations.

Controller conventions (ROS-Industrial ``motoman_driver``, cell-facts section 1): groups
r1 = left arm, r2 = right arm, b1 = torso; a trajectory lists each group's joints contiguously,
in controller order. dexlift plans the torso and the working arm; the other arm stays parked.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

WRIST_SWEPT_RADIUS_M = 0.080
"""How far below the tool axis the wrist reaches when T1's turn has laid the tool horizontal
(m): measured in the cell at the end of the turn, link 6_b's collision cylinder (0.06 m radius,
0.13 m long, across the tool axis) reaches 0.072 m below the TCP; 8 mm margin covers the
planner's 3 mm minimum distance. T1 turns at this radius plus its clearance in the cell."""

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

READY_ARM = {"1_s": 1.322, "2_l": 0.134, "3_e": 1.36, "4_u": -0.572, "5_r": 1.244, "6_b": -1.215,
             "7_t": 0.123}
READY_TORSO = 0.633
"""The working arm's and torso's starting guess (rad) for IK: the right arm's collision-free
grasp configuration of the default placement, found by seeded random-restart IK as the seed
from which warm-started IK follows both T1 and T2 of material 4 with the largest margin to the
joint limits (0.31 rad). The left arm uses it mirrored (torso angle negated)."""


def nominal_positions(plant: MultibodyPlant, working_arm: str) -> np.ndarray:
    """Positions of the robot model instance: the working arm ready, the other arm parked.

    Joints that were locked (welded) in this plant are skipped.
    """
    robot = plant.GetModelInstanceByName("sda10f")
    q = np.zeros(plant.num_positions(robot))
    offset = plant.GetJointByName(TORSO_JOINT, robot).position_start()
    q[0] = READY_TORSO if working_arm == "right" else -READY_TORSO
    for side in ("left", "right"):
        pose = READY_ARM if side == working_arm else PARKED_ARM
        for suffix, value in pose.items():
            name = f"arm_{side}_joint_{suffix}"
            if plant.HasJointNamed(name, robot):
                joint = plant.GetJointByName(name, robot)
                q[joint.position_start() - offset] = value
    return q
