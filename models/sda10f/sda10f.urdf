<?xml version="1.0"?>
<!--
  SDA10F-like dual-arm robot (15 revolute joints: torso b1 + 2 x 7 arm joints) for dexlift.

  Kinematics (joint origins, rpy, axes, position and velocity limits) are the numbers of
  /work/shared/reference/cell-facts.md section 1, i.e. the BSD-licensed ROS-Industrial
  motoman_sda10f_support description ("standard Yaskawa model"). The ROS mimic joint
  torso_joint_b2 is deliberately absent (not a physical axis; see README.md).

  ESTIMATES (no public numbers; see README.md): every mass, inertia, shape size,
  acceleration limit (drake:acceleration, rad/s^2) and effort limit (N*m).
  Shapes are primitives; inertias are those of the link's shapes as uniform solids.
  Units: m, rad, kg, s.  Written by the dexlift project; this file is generated from a
  table of world-frame shapes at q = 0 and checked by tests/test_models.py.
-->
<robot name="sda10f" xmlns:drake="http://drake.mit.edu">
  <!-- base pedestal on the floor: base plate + column (shapes, mass: estimates) -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.34428" rpy="0 0 0"/>
      <mass value="70"/>
      <inertia ixx="5.1176" ixy="0" ixz="0" iyy="5.1176" iyz="0" izz="1.33101"/>
    </inertial>
    <visual name="base_link_visual_0">
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.56 0.56 0.04"/></geometry>
      <material name="base_link_color"><color rgba="0.35 0.35 0.38 1"/></material>
    </visual>
    <collision name="base_link_collision_0">
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.56 0.56 0.04"/></geometry>
    </collision>
    <visual name="base_link_visual_1">
      <origin xyz="0 0 0.42" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.76"/></geometry>
      <material name="base_link_color"><color rgba="0.35 0.35 0.38 1"/></material>
    </visual>
    <collision name="base_link_collision_1">
      <origin xyz="0 0 0.42" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.76"/></geometry>
    </collision>
  </link>
  <!-- stationary torso bearing housing; frame 1.2 m above base_link (shoulder plane) -->
  <link name="torso_base_link">
    <inertial>
      <origin xyz="0 0 -0.35" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.0723333" ixy="0" ixz="0" iyy="0.0723333" iyz="0" izz="0.128"/>
    </inertial>
    <visual name="torso_base_link_visual_0">
      <origin xyz="0 0 -0.35" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16" length="0.1"/></geometry>
      <material name="torso_base_link_color"><color rgba="0.35 0.35 0.38 1"/></material>
    </visual>
    <collision name="torso_base_link_collision_0">
      <origin xyz="0 0 -0.35" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="torso_base_joint" type="fixed">
    <parent link="base_link"/>
    <child link="torso_base_link"/>
    <origin xyz="0 0 1.2" rpy="0 0 0"/>
  </joint>
  <!-- rotating torso (box); both arms hang off this link -->
  <link name="torso_link_b1">
    <inertial>
      <origin xyz="0.03 0 -0.07" rpy="0 0 0"/>
      <mass value="60"/>
      <inertia ixx="1.78" ixy="0" ixz="0" iyy="1.636" iyz="0" izz="1.3"/>
    </inertial>
    <visual name="torso_link_b1_visual_0">
      <origin xyz="0.03 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.34 0.38 0.46"/></geometry>
      <material name="torso_link_b1_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="torso_link_b1_collision_0">
      <origin xyz="0.03 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.34 0.38 0.46"/></geometry>
    </collision>
  </link>
  <!-- torso rotation B1: limits/velocity from cell-facts 1; acceleration, effort: estimates -->
  <joint name="torso_joint_b1" type="revolute">
    <parent link="torso_base_link"/>
    <child link="torso_link_b1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.2689" effort="600" drake:acceleration="5.5"/>
  </joint>
  <!-- left arm link_1_s (shapes, mass: estimates) -->
  <link name="arm_left_link_1_s">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.0312667" ixy="0" ixz="0" iyy="0.0312667" iyz="0" izz="0.04"/>
    </inertial>
    <visual name="arm_left_link_1_s_visual_0">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.13"/></geometry>
      <material name="arm_left_link_1_s_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_left_link_1_s_collision_0">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.13"/></geometry>
    </collision>
  </link>
  <joint name="arm_left_joint_1_s" type="revolute">
    <parent link="torso_link_b1"/>
    <child link="arm_left_link_1_s"/>
    <origin xyz="0.1 0.265 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="2.9671" effort="300" drake:acceleration="7.5"/>
  </joint>
  <!-- left arm link_2_l (shapes, mass: estimates) -->
  <link name="arm_left_link_2_l">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="7"/>
      <inertia ixx="0.0315438" ixy="0" ixz="0" iyy="0.0315438" iyz="0" izz="0.0252875"/>
    </inertial>
    <visual name="arm_left_link_2_l_visual_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.18"/></geometry>
      <material name="arm_left_link_2_l_color"><color rgba="0.15 0.35 0.75 1"/></material>
    </visual>
    <collision name="arm_left_link_2_l_collision_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="arm_left_joint_2_l" type="revolute">
    <parent link="arm_left_link_1_s"/>
    <child link="arm_left_link_2_l"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.9199" upper="1.9199" velocity="2.9671" effort="300" drake:acceleration="7.5"/>
  </joint>
  <!-- left arm link_3_e (shapes, mass: estimates) -->
  <link name="arm_left_link_3_e">
    <inertial>
      <origin xyz="0 0 0.098" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.09811" ixy="0" ixz="0" iyy="0.0956464" iyz="0" izz="0.0232918"/>
    </inertial>
    <visual name="arm_left_link_3_e_visual_0">
      <origin xyz="0 0 0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.25"/></geometry>
      <material name="arm_left_link_3_e_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_left_link_3_e_collision_0">
      <origin xyz="0 0 0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.25"/></geometry>
    </collision>
    <visual name="arm_left_link_3_e_visual_1">
      <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
      <material name="arm_left_link_3_e_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_left_link_3_e_collision_1">
      <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="arm_left_joint_3_e" type="revolute">
    <parent link="arm_left_link_2_l"/>
    <child link="arm_left_link_3_e"/>
    <origin xyz="0 0.36 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.9671" effort="150" drake:acceleration="7.5"/>
  </joint>
  <!-- left arm link_4_u (shapes, mass: estimates) -->
  <link name="arm_left_link_4_u">
    <inertial>
      <origin xyz="0 0.075 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.0112812" ixy="0" ixz="0" iyy="0.0105625" iyz="0" izz="0.0112812"/>
    </inertial>
    <visual name="arm_left_link_4_u_visual_0">
      <origin xyz="0 0.075 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
      <material name="arm_left_link_4_u_color"><color rgba="0.15 0.35 0.75 1"/></material>
    </visual>
    <collision name="arm_left_link_4_u_collision_0">
      <origin xyz="0 0.075 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="arm_left_joint_4_u" type="revolute">
    <parent link="arm_left_link_3_e"/>
    <child link="arm_left_link_4_u"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3562" upper="2.3562" velocity="2.9671" effort="150" drake:acceleration="7.5"/>
  </joint>
  <!-- left arm link_5_r (shapes, mass: estimates) -->
  <link name="arm_left_link_5_r">
    <inertial>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.01985" ixy="0" ixz="0" iyy="0.01985" iyz="0" izz="0.0108"/>
    </inertial>
    <visual name="arm_left_link_5_r_visual_0">
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.17"/></geometry>
      <material name="arm_left_link_5_r_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_left_link_5_r_collision_0">
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.17"/></geometry>
    </collision>
  </link>
  <joint name="arm_left_joint_5_r" type="revolute">
    <parent link="arm_left_link_4_u"/>
    <child link="arm_left_link_5_r"/>
    <origin xyz="0 0.36 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="3.4907" effort="60" drake:acceleration="9"/>
  </joint>
  <!-- left arm link_6_b (shapes, mass: estimates) -->
  <link name="arm_left_link_6_b">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00923333" ixy="0" ixz="0" iyy="0.00923333" iyz="0" izz="0.0072"/>
    </inertial>
    <visual name="arm_left_link_6_b_visual_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="arm_left_link_6_b_color"><color rgba="0.15 0.35 0.75 1"/></material>
    </visual>
    <collision name="arm_left_link_6_b_collision_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>
  <joint name="arm_left_joint_6_b" type="revolute">
    <parent link="arm_left_link_5_r"/>
    <child link="arm_left_link_6_b"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9199" upper="1.9199" velocity="3.4907" effort="60" drake:acceleration="9"/>
  </joint>
  <!-- left arm link_7_t (shapes, mass: estimates) -->
  <link name="arm_left_link_7_t">
    <inertial>
      <origin xyz="0 0 -0.0475" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00251667" ixy="0" ixz="0" iyy="0.00251667" iyz="0" izz="0.002025"/>
    </inertial>
    <visual name="arm_left_link_7_t_visual_0">
      <origin xyz="0 0 -0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.095"/></geometry>
      <material name="arm_left_link_7_t_color"><color rgba="0.25 0.25 0.25 1"/></material>
    </visual>
    <collision name="arm_left_link_7_t_collision_0">
      <origin xyz="0 0 -0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.095"/></geometry>
    </collision>
  </link>
  <joint name="arm_left_joint_7_t" type="revolute">
    <parent link="arm_left_link_6_b"/>
    <child link="arm_left_link_7_t"/>
    <origin xyz="0 0.155 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="6.9813" effort="30" drake:acceleration="17.5"/>
  </joint>
  <!-- left flange frame tool0 (no geometry, no mass): z out of the flange -->
  <link name="arm_left_link_tool0"/>
  <joint name="arm_left_joint_tool0" type="fixed">
    <parent link="arm_left_link_7_t"/>
    <child link="arm_left_link_tool0"/>
    <origin xyz="0 0 0" rpy="0 0 3.14159265359"/>
  </joint>
  <!-- right arm link_1_s (shapes, mass: estimates) -->
  <link name="arm_right_link_1_s">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.0312667" ixy="0" ixz="0" iyy="0.0312667" iyz="0" izz="0.04"/>
    </inertial>
    <visual name="arm_right_link_1_s_visual_0">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.13"/></geometry>
      <material name="arm_right_link_1_s_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_right_link_1_s_collision_0">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.13"/></geometry>
    </collision>
  </link>
  <joint name="arm_right_joint_1_s" type="revolute">
    <parent link="torso_link_b1"/>
    <child link="arm_right_link_1_s"/>
    <origin xyz="0.1 -0.265 0" rpy="1.57079632679 0 -3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="2.9671" effort="300" drake:acceleration="7.5"/>
  </joint>
  <!-- right arm link_2_l (shapes, mass: estimates) -->
  <link name="arm_right_link_2_l">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="7"/>
      <inertia ixx="0.0315438" ixy="0" ixz="0" iyy="0.0315438" iyz="0" izz="0.0252875"/>
    </inertial>
    <visual name="arm_right_link_2_l_visual_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.18"/></geometry>
      <material name="arm_right_link_2_l_color"><color rgba="0.15 0.35 0.75 1"/></material>
    </visual>
    <collision name="arm_right_link_2_l_collision_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="arm_right_joint_2_l" type="revolute">
    <parent link="arm_right_link_1_s"/>
    <child link="arm_right_link_2_l"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9199" upper="1.9199" velocity="2.9671" effort="300" drake:acceleration="7.5"/>
  </joint>
  <!-- right arm link_3_e (shapes, mass: estimates) -->
  <link name="arm_right_link_3_e">
    <inertial>
      <origin xyz="0 0 0.098" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.09811" ixy="0" ixz="0" iyy="0.0956464" iyz="0" izz="0.0232918"/>
    </inertial>
    <visual name="arm_right_link_3_e_visual_0">
      <origin xyz="0 0 0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.25"/></geometry>
      <material name="arm_right_link_3_e_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_right_link_3_e_collision_0">
      <origin xyz="0 0 0.17" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.25"/></geometry>
    </collision>
    <visual name="arm_right_link_3_e_visual_1">
      <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
      <material name="arm_right_link_3_e_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_right_link_3_e_collision_1">
      <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="arm_right_joint_3_e" type="revolute">
    <parent link="arm_right_link_2_l"/>
    <child link="arm_right_link_3_e"/>
    <origin xyz="0 0.36 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.9671" effort="150" drake:acceleration="7.5"/>
  </joint>
  <!-- right arm link_4_u (shapes, mass: estimates) -->
  <link name="arm_right_link_4_u">
    <inertial>
      <origin xyz="0 0.075 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.0112812" ixy="0" ixz="0" iyy="0.0105625" iyz="0" izz="0.0112812"/>
    </inertial>
    <visual name="arm_right_link_4_u_visual_0">
      <origin xyz="0 0.075 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
      <material name="arm_right_link_4_u_color"><color rgba="0.15 0.35 0.75 1"/></material>
    </visual>
    <collision name="arm_right_link_4_u_collision_0">
      <origin xyz="0 0.075 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="arm_right_joint_4_u" type="revolute">
    <parent link="arm_right_link_3_e"/>
    <child link="arm_right_link_4_u"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.3562" upper="2.3562" velocity="2.9671" effort="150" drake:acceleration="7.5"/>
  </joint>
  <!-- right arm link_5_r (shapes, mass: estimates) -->
  <link name="arm_right_link_5_r">
    <inertial>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.01985" ixy="0" ixz="0" iyy="0.01985" iyz="0" izz="0.0108"/>
    </inertial>
    <visual name="arm_right_link_5_r_visual_0">
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.17"/></geometry>
      <material name="arm_right_link_5_r_color"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision name="arm_right_link_5_r_collision_0">
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.17"/></geometry>
    </collision>
  </link>
  <joint name="arm_right_joint_5_r" type="revolute">
    <parent link="arm_right_link_4_u"/>
    <child link="arm_right_link_5_r"/>
    <origin xyz="0 0.36 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="3.4907" effort="60" drake:acceleration="9"/>
  </joint>
  <!-- right arm link_6_b (shapes, mass: estimates) -->
  <link name="arm_right_link_6_b">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00923333" ixy="0" ixz="0" iyy="0.00923333" iyz="0" izz="0.0072"/>
    </inertial>
    <visual name="arm_right_link_6_b_visual_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="arm_right_link_6_b_color"><color rgba="0.15 0.35 0.75 1"/></material>
    </visual>
    <collision name="arm_right_link_6_b_collision_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>
  <joint name="arm_right_joint_6_b" type="revolute">
    <parent link="arm_right_link_5_r"/>
    <child link="arm_right_link_6_b"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.9199" upper="1.9199" velocity="3.4907" effort="60" drake:acceleration="9"/>
  </joint>
  <!-- right arm link_7_t (shapes, mass: estimates) -->
  <link name="arm_right_link_7_t">
    <inertial>
      <origin xyz="0 0 -0.0475" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00251667" ixy="0" ixz="0" iyy="0.00251667" iyz="0" izz="0.002025"/>
    </inertial>
    <visual name="arm_right_link_7_t_visual_0">
      <origin xyz="0 0 -0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.095"/></geometry>
      <material name="arm_right_link_7_t_color"><color rgba="0.25 0.25 0.25 1"/></material>
    </visual>
    <collision name="arm_right_link_7_t_collision_0">
      <origin xyz="0 0 -0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.095"/></geometry>
    </collision>
  </link>
  <joint name="arm_right_joint_7_t" type="revolute">
    <parent link="arm_right_link_6_b"/>
    <child link="arm_right_link_7_t"/>
    <origin xyz="0 0.155 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="6.9813" effort="30" drake:acceleration="17.5"/>
  </joint>
  <!-- right flange frame tool0 (no geometry, no mass): z out of the flange -->
  <link name="arm_right_link_tool0"/>
  <joint name="arm_right_joint_tool0" type="fixed">
    <parent link="arm_right_link_7_t"/>
    <child link="arm_right_link_tool0"/>
    <origin xyz="0 0 0" rpy="0 0 3.14159265359"/>
  </joint>
  <!-- One simple transmission per joint: Drake makes a JointActuator named
       <joint>_actuator with the joint's effort limit (an estimate). -->
  <transmission name="torso_joint_b1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="torso_joint_b1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="torso_joint_b1_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_left_joint_1_s_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_left_joint_1_s"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_left_joint_1_s_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_left_joint_2_l_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_left_joint_2_l"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_left_joint_2_l_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_left_joint_3_e_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_left_joint_3_e"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_left_joint_3_e_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_left_joint_4_u_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_left_joint_4_u"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_left_joint_4_u_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_left_joint_5_r_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_left_joint_5_r"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_left_joint_5_r_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_left_joint_6_b_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_left_joint_6_b"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_left_joint_6_b_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_left_joint_7_t_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_left_joint_7_t"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_left_joint_7_t_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_right_joint_1_s_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_right_joint_1_s"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_right_joint_1_s_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_right_joint_2_l_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_right_joint_2_l"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_right_joint_2_l_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_right_joint_3_e_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_right_joint_3_e"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_right_joint_3_e_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_right_joint_4_u_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_right_joint_4_u"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_right_joint_4_u_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_right_joint_5_r_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_right_joint_5_r"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_right_joint_5_r_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_right_joint_6_b_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_right_joint_6_b"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_right_joint_6_b_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="arm_right_joint_7_t_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_right_joint_7_t"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_right_joint_7_t_actuator"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <!-- Collision filters (Drake already filters parent/child pairs and welded bodies).
       core: base, torso and both shoulder housings (S and L links) overlap at q = 0 and
       cannot meaningfully collide with each other. skip_*: each arm link with the link two
       steps down the chain. Upper arm (link_3_e), forearm (4_u, 5_r) and wrist (6_b, 7_t)
       stay collidable with the torso, the base and the other arm. -->
  <drake:collision_filter_group name="core">
    <drake:member link="base_link"/>
    <drake:member link="torso_base_link"/>
    <drake:member link="torso_link_b1"/>
    <drake:member link="arm_left_link_1_s"/>
    <drake:member link="arm_right_link_1_s"/>
    <drake:member link="arm_left_link_2_l"/>
    <drake:member link="arm_right_link_2_l"/>
    <drake:ignored_collision_filter_group name="core"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_left_skip_1_s_3_e">
    <drake:member link="arm_left_link_1_s"/>
    <drake:member link="arm_left_link_3_e"/>
    <drake:ignored_collision_filter_group name="arm_left_skip_1_s_3_e"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_left_skip_2_l_4_u">
    <drake:member link="arm_left_link_2_l"/>
    <drake:member link="arm_left_link_4_u"/>
    <drake:ignored_collision_filter_group name="arm_left_skip_2_l_4_u"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_left_skip_3_e_5_r">
    <drake:member link="arm_left_link_3_e"/>
    <drake:member link="arm_left_link_5_r"/>
    <drake:ignored_collision_filter_group name="arm_left_skip_3_e_5_r"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_left_skip_4_u_6_b">
    <drake:member link="arm_left_link_4_u"/>
    <drake:member link="arm_left_link_6_b"/>
    <drake:ignored_collision_filter_group name="arm_left_skip_4_u_6_b"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_left_skip_5_r_7_t">
    <drake:member link="arm_left_link_5_r"/>
    <drake:member link="arm_left_link_7_t"/>
    <drake:ignored_collision_filter_group name="arm_left_skip_5_r_7_t"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_right_skip_1_s_3_e">
    <drake:member link="arm_right_link_1_s"/>
    <drake:member link="arm_right_link_3_e"/>
    <drake:ignored_collision_filter_group name="arm_right_skip_1_s_3_e"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_right_skip_2_l_4_u">
    <drake:member link="arm_right_link_2_l"/>
    <drake:member link="arm_right_link_4_u"/>
    <drake:ignored_collision_filter_group name="arm_right_skip_2_l_4_u"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_right_skip_3_e_5_r">
    <drake:member link="arm_right_link_3_e"/>
    <drake:member link="arm_right_link_5_r"/>
    <drake:ignored_collision_filter_group name="arm_right_skip_3_e_5_r"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_right_skip_4_u_6_b">
    <drake:member link="arm_right_link_4_u"/>
    <drake:member link="arm_right_link_6_b"/>
    <drake:ignored_collision_filter_group name="arm_right_skip_4_u_6_b"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="arm_right_skip_5_r_7_t">
    <drake:member link="arm_right_link_5_r"/>
    <drake:member link="arm_right_link_7_t"/>
    <drake:ignored_collision_filter_group name="arm_right_skip_5_r_7_t"/>
  </drake:collision_filter_group>
</robot>
