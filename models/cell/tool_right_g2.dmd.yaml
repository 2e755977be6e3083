# The tool on the right arm's flange: ATI Nano17 (with its adapter) and gripper G2.
# nano17_mount's frame is on the flange face with z along the flange's z (outwards);
# the gripper's gripper_mount sits on the sensor's tool face, its z towards the grid face.
directives:
- add_model:
    name: nano17
    file: package://dexlift/nano17/nano17.sdf
- add_weld:
    parent: sda10f::arm_right_link_tool0
    child: nano17::nano17_mount
- add_model:
    name: gripper
    file: package://dexlift/gripper/g2.sdf
- add_weld:
    parent: nano17::nano17_tool_face
    child: gripper::gripper_mount
