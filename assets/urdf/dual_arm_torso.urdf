<?xml version="1.0"?>
<!--
  dual_arm_torso.urdf: a synthetic test robot written for the loadshare project (not a real
  product; every number is our own choice, picked to be physically plausible). It exercises
  what serial arms do not:
  * a TREE: a torso on one revolute waist joint carries a 4-DoF left arm and a 3-DoF right arm
    (and a head camera frame), so the torso link has three child joints;
  * joint ORDER: the right arm comes first in this file, but Pinocchio / urdfdom (and
    loadshare) visit the children of a link in ascending order of joint name:
    head_camera_joint (fixed), l_shoulder_yaw, right_mount (fixed), giving the model order
    waist, l_shoulder_yaw, l_shoulder_pitch, l_elbow, l_wrist_roll, r_shoulder, r_elbow, r_slide;
  * FIXED-JOINT MERGING: the camera (on the torso), the right arm's mount link and both tool
    links carry mass that must be merged into the moving body they are welded to; r_base has no
    <inertial> at all (massless);
  * a CONTINUOUS joint without <limit> (l_wrist_roll: unbounded position, effort and velocity),
    a PRISMATIC joint (r_slide), a negative axis (l_elbow about -y) and an axis that is not a
    coordinate axis (r_shoulder about (0, 0.6, 0.8));
  * INERTIAL ORIGINS with non-zero rpy (torso, l_upper, l_fore, r_upper, r_slider, left_tool,
    head_camera) and non-zero rpy on joint origins (right_mount, r_shoulder, right_tool).
  Inertia tensors are those of solid boxes (I = m (b^2 + c^2) / 12, ...) in the inertial frame,
  so they are positive definite and satisfy the triangle inequality.
  Tool frames: left_tool (end of the left arm), right_tool (end of the right arm).
-->
<robot name="dual_arm_torso">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="red"><color rgba="0.8 0.2 0.2 1"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 1"/></material>

  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.2"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.5"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.5"/></geometry>
    </collision>
  </link>

  <joint name="waist" type="revolute">
    <parent link="pedestal"/>
    <child link="torso"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="200" velocity="1.5"/>
  </joint>

  <link name="torso">
    <!-- box 0.25 x 0.4 x 0.5 m, 12 kg, slightly tilted -->
    <inertial>
      <origin xyz="0.01 0.0 0.25" rpy="0.05 -0.1 0.2"/>
      <mass value="12"/>
      <inertia ixx="0.41" ixy="0" ixz="0" iyy="0.3125" iyz="0" izz="0.2225"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.25 0.4 0.5"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.25 0.4 0.5"/></geometry>
    </collision>
  </link>

  <!-- ===================== right arm (first in the file, last in the model) ============ -->
  <joint name="right_mount" type="fixed">
    <parent link="torso"/>
    <child link="r_base"/>
    <origin xyz="0 -0.22 0.45" rpy="0.3 0 0"/>
  </joint>

  <link name="r_base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="red"/>
    </visual>
  </link>

  <joint name="r_shoulder" type="revolute">
    <parent link="r_base"/>
    <child link="r_upper"/>
    <origin xyz="0 -0.04 0" rpy="0 0 -0.4"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.0" upper="2.0" effort="60" velocity="2.0"/>
  </joint>

  <link name="r_upper">
    <!-- box 0.3 x 0.07 x 0.07 m, 2.0 kg -->
    <inertial>
      <origin xyz="0.15 0 0.01" rpy="0 0.1 0.05"/>
      <mass value="2.0"/>
      <inertia ixx="0.0016333333333333334" ixy="0" ixz="0" iyy="0.015816666666666666" iyz="0" izz="0.015816666666666666"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.07 0.07"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.07 0.07"/></geometry>
    </collision>
  </link>

  <joint name="r_elbow" type="revolute">
    <parent link="r_upper"/>
    <child link="r_fore"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="2.4" effort="40" velocity="2.5"/>
  </joint>

  <link name="r_fore">
    <!-- box 0.25 x 0.06 x 0.06 m, 1.2 kg -->
    <inertial>
      <origin xyz="0.12 0.005 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00072" ixy="0" ixz="0" iyy="0.0066099999999999995" iyz="0" izz="0.0066099999999999995"/>
    </inertial>
    <visual>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.06 0.06"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.06 0.06"/></geometry>
    </collision>
  </link>

  <joint name="r_slide" type="prismatic">
    <parent link="r_fore"/>
    <child link="r_slider"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.15" effort="100" velocity="0.3"/>
  </joint>

  <link name="r_slider">
    <!-- box 0.1 x 0.04 x 0.04 m, 0.5 kg -->
    <inertial>
      <origin xyz="0.05 0 0" rpy="0.2 0.3 0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.00013333333333333334" ixy="0" ixz="0" iyy="0.00048333333333333334" iyz="0" izz="0.00048333333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.04 0.04"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.04 0.04"/></geometry>
    </collision>
  </link>

  <joint name="right_tool_joint" type="fixed">
    <parent link="r_slider"/>
    <child link="right_tool"/>
    <origin xyz="0.1 0 0.02" rpy="0 1.5707963267948966 0"/>
  </joint>

  <link name="right_tool">
    <!-- box 0.05 x 0.05 x 0.03 m, 0.2 kg -->
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.666666666666667e-05" ixy="0" ixz="0" iyy="5.666666666666667e-05" iyz="0" izz="8.333333333333334e-05"/>
    </inertial>
  </link>

  <!-- ===================== left arm ===================================================== -->
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder"/>
    <origin xyz="0 0.22 0.45" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="80" velocity="2.0"/>
  </joint>

  <link name="l_shoulder">
    <!-- box 0.08 x 0.08 x 0.1 m, 1.5 kg -->
    <inertial>
      <origin xyz="0 0.02 0.03" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0020500000000000006" ixy="0" ixz="0" iyy="0.0020500000000000006" iyz="0" izz="0.0016000000000000003"/>
    </inertial>
    <visual>
      <origin xyz="0 0.02 0.03" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.1"/></geometry>
      <material name="green"/>
    </visual>
    <collision>
      <origin xyz="0 0.02 0.03" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.1"/></geometry>
    </collision>
  </link>

  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper"/>
    <origin xyz="0 0.06 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="80" velocity="2.0"/>
  </joint>

  <link name="l_upper">
    <!-- box 0.07 x 0.07 x 0.32 m, 2.2 kg, along -z -->
    <inertial>
      <origin xyz="0.005 0 -0.16" rpy="0.1 -0.05 0.3"/>
      <mass value="2.2"/>
      <inertia ixx="0.019671666666666667" ixy="0" ixz="0" iyy="0.019671666666666667" iyz="0" izz="0.0017966666666666669"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.32"/></geometry>
      <material name="green"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.32"/></geometry>
    </collision>
  </link>

  <joint name="l_elbow" type="revolute">
    <parent link="l_upper"/>
    <child link="l_fore"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.1" upper="2.6" effort="50" velocity="2.5"/>
  </joint>

  <link name="l_fore">
    <!-- cylinder-like box 0.06 x 0.06 x 0.28 m, 1.3 kg -->
    <inertial>
      <origin xyz="0 0.004 -0.14" rpy="-0.2 0 0.15"/>
      <mass value="1.3"/>
      <inertia ixx="0.008883333333333334" ixy="0" ixz="0" iyy="0.008883333333333334" iyz="0" izz="0.00078"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.28"/></geometry>
      <material name="green"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.28"/></geometry>
    </collision>
  </link>

  <joint name="l_wrist_roll" type="continuous">
    <parent link="l_fore"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.28" rpy="0 1.5707963267948966 0"/>
    <axis xyz="1 0 0"/>
  </joint>

  <link name="l_hand">
    <!-- box 0.08 x 0.1 x 0.04 m, 0.6 kg, off the roll axis so that the roll matters -->
    <inertial>
      <origin xyz="-0.03 0.01 0.02" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00058" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.00082"/>
    </inertial>
    <visual>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.1 0.04"/></geometry>
      <material name="green"/>
    </visual>
    <collision>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.1 0.04"/></geometry>
    </collision>
  </link>

  <joint name="left_tool_joint" type="fixed">
    <parent link="l_hand"/>
    <child link="left_tool"/>
    <origin xyz="-0.09 0.0 0.01" rpy="0 -1.5707963267948966 0"/>
  </joint>

  <link name="left_tool">
    <!-- box 0.04 x 0.04 x 0.06 m, 0.25 kg, tilted -->
    <inertial>
      <origin xyz="0.0 0.01 0.03" rpy="0.4 0.2 -0.3"/>
      <mass value="0.25"/>
      <inertia ixx="0.00010833333333333334" ixy="0" ixz="0" iyy="0.00010833333333333334" iyz="0" izz="6.666666666666667e-05"/>
    </inertial>
  </link>

  <!-- ===================== head camera (a massive fixed link on the torso) ============== -->
  <joint name="head_camera_joint" type="fixed">
    <parent link="torso"/>
    <child link="head_camera"/>
    <origin xyz="0.08 0 0.58" rpy="0 0.35 0"/>
  </joint>

  <link name="head_camera">
    <!-- box 0.05 x 0.15 x 0.04 m, 0.4 kg -->
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0.25"/>
      <mass value="0.4"/>
      <inertia ixx="0.0008033333333333333" ixy="0" ixz="0" iyy="0.00013666666666666666" iyz="0" izz="0.0008333333333333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.15 0.04"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
</robot>
