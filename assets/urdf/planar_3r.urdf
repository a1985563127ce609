<?xml version="1.0"?>
<!--
  planar_3r.urdf: the textbook planar 3R arm (e.g. Siciliano, Sciavicco, Villani, Oriolo,
  "Robotics: Modelling, Planning and Control", Springer 2009, sections 2.9.1 and 7.3.2;
  Spong, Hutchinson, Vidyasagar, "Robot Modeling and Control", 2006, section 7.4), written
  for the loadshare project. Parameters chosen by us for easy hand checks:
  * three links of length l = 1 m along their local x axis, joints turning about local z;
  * each link a uniform solid rod of mass m = 1 kg, radius r = 0.01 m, centre of mass at
    l/2 = 0.5 m: I_xx = m r^2 / 2 = 5e-5, I_yy = I_zz = m (3 r^2 + l^2) / 12
    = 0.08335833333333333 kg m^2 (the slender-rod m l^2 / 12 = 1/12 plus the radius term);
  * a `tool` frame at the tip of link 3 (x = 1 m in link3);
  * limits: +-pi rad, 3 rad/s, 50 N m on every joint.
  The arm is mounted so that its plane is VERTICAL: the fixed joint `mount` turns the arm's
  x-y plane into the world x-z plane (Rot_x(pi/2)), so gravity (0, 0, -9.81) in the world acts
  along -y of the arm plane and the textbook gravity torques apply
  (G_1 = m g [l/2 c1 + (l c1 + l/2 c12) + (l c1 + l c12 + l/2 c123)], ...).
-->
<robot name="planar_3r">
  <material name="rod"><color rgba="0.8 0.5 0.2 1"/></material>

  <link name="base"/>

  <joint name="mount" type="fixed">
    <parent link="base"/>
    <child link="link0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
  </joint>

  <link name="link0">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.1"/></geometry>
      <material name="rod"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="link0"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="50" velocity="3"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="5e-05" ixy="0" ixz="0" iyy="0.08335833333333333" iyz="0" izz="0.08335833333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="1"/></geometry>
      <material name="rod"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="1"/></geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="50" velocity="3"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="5e-05" ixy="0" ixz="0" iyy="0.08335833333333333" iyz="0" izz="0.08335833333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="1"/></geometry>
      <material name="rod"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="1"/></geometry>
    </collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="50" velocity="3"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="5e-05" ixy="0" ixz="0" iyy="0.08335833333333333" iyz="0" izz="0.08335833333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="1"/></geometry>
      <material name="rod"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="1"/></geometry>
    </collision>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tool"/>
</robot>
