<?xml version="1.0"?>
<!-- loadshare's UR5-class arm with its collision cylinders replaced by coarse meshes named by
     package:// (STL, COLLADA and OBJ in turn, scaled from one unit prism): the shipped example of
     a meshed robot description. The upper arm and forearm are drawn from <visual> meshes (COLLADA,
     OBJ) in their URDF colours, the other links from their visual cylinders. The meshes are in
     assets/packages/loadshare_ur5_description. -->
<!--
  ur5.urdf: a 6-DoF UR5-class arm, written for the loadshare project (no meshes: boxes and
  cylinders only, roughly the size of the real links). Fixed base; world = base_link frame, z up.

  Sources of the numbers:
  * Kinematics: Universal Robots' published DH parameters for the UR5 (CB3)
      d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 (m),
    laid out in the link frames of ROS-Industrial's ur_description (ur5_robot.urdf, BSD licence;
    cross-checked against the copy shipped with example-robot-data), which splits d4 into the
    shoulder offset 0.13585 and the elbow offset -0.1197 (0.13585 - 0.1197 + 0.093 = 0.10915).
  * Masses: Universal Robots' published link masses for the UR5
      3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg (links 1..6); base 4.0 kg (ur_description).
  * Centres of mass: ur_description (upper arm 0.28 m and forearm 0.25 m along the link axis,
    the others at the link frame origin).
  * Inertia tensors: uniform solid cylinders about the centre of mass, computed by us with
      I_axial = m r^2 / 2,   I_transverse = m (3 r^2 + L^2) / 12,
    r = 0.06 m (ur_description's link radius) and L = the link length
    (base 0.089 with r = 0.075, shoulder 0.15, upper arm 0.425, forearm 0.39225, wrists 0.12,
    flange L = 0.0345 with r = 0.0375). The shoulder tensor equals ur_description's; its wrist
    tensors (e.g. izz = 0.21942 kg m^2 for a 1.2 kg wrist, i.e. r = 0.6 m) are not used.
  * Limits: UR5 technical specifications: +-360 deg on every joint (the elbow is restricted
    to +-180 deg as in ur_description, where the arm would otherwise hit itself), 180 deg/s
    (pi rad/s) on every joint; rated torques 150 N m (base, shoulder, elbow) and 28 N m (wrists).
  * tool0: the flange frame, 0.0823 m (d6) beyond the wrist 3 axis, z out of the flange
    (ur_description's tool0).
-->
<robot name="ur5_meshed">
  <material name="ur_grey"><color rgba="0.7 0.7 0.7 1"/></material>
  <material name="ur_blue"><color rgba="0.2 0.4 0.8 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0445" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.008265333333" ixy="0" ixz="0" iyy="0.008265333333" iyz="0" izz="0.01125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0445" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.089"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0445" rpy="0 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.stl" scale="0.075 0.075 0.089"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>

  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.stl" scale="0.06 0.06 0.15"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>

  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.1338858354" ixy="0" ixz="0" iyy="0.1338858354" iyz="0" izz="0.0151074"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2125" rpy="0 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.dae" scale="0.06 0.06 0.425"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.2125" rpy="0 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.dae" scale="0.06 0.06 0.425"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793"/>
  </joint>

  <link name="forearm_link">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.03121680352" ixy="0" ixz="0" iyy="0.03121680352" iyz="0" izz="0.004095"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.196125" rpy="0 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.obj" scale="0.05 0.05 0.39225"/></geometry>
      <material name="ur_blue"><color rgba="0.15 0.35 0.75 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.196125" rpy="0 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.dae" scale="0.05 0.05 0.39225"/></geometry>
    </collision>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>

  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
    <visual>
      <origin xyz="0 0.093 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0.093 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.obj" scale="0.045 0.045 0.12"/></geometry>
    </collision>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>

  <link name="wrist_2_link">
    <!-- cylinder along y (the wrist 3 axis): iyy is the axial moment -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0021942" iyz="0" izz="0.0025599"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09465" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09465" rpy="1.5707963267948966 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.obj" scale="0.045 0.045 0.12"/></geometry>
    </collision>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>

  <link name="wrist_3_link">
    <!-- flange disc along y -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="0.0001321171875" iyz="0" izz="8.4695925e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.06505 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.0345"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0.06505 0" rpy="1.5707963267948966 0 0"/>
      <geometry><mesh filename="package://loadshare_ur5_description/meshes/prism16.stl" scale="0.0375 0.0375 0.0345"/></geometry>
    </collision>
  </link>

  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
  </joint>

  <link name="tool0"/>
</robot>
