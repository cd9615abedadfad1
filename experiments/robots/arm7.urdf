<?xml version="1.0"?>
<!-- A seven-joint anthropomorphic arm (shoulder, elbow and wrist: axes z y z y z y z, upright
     at q = 0), of the size and mass of a light industrial arm (20 kg, 1.2 m tall stretched).
     Each link is a solid cylinder along its own z: I_xx = I_yy = m (3 r^2 + l^2) / 12 about its
     centre of mass, I_zz = m r^2 / 2. Written for taskilc (experiments/arm7-circle.toml); its
     numbers are plausible, not those of a product. Limits in rad, N m and rad/s. -->
<robot name="arm7">
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="5.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial>
    <visual><geometry><cylinder radius="0.08" length="0.15"/></geometry></visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="320" velocity="1.7"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 0 0.1"/><mass value="4.0"/>
      <inertia ixx="0.0169333" ixy="0" ixz="0" iyy="0.0169333" iyz="0" izz="0.0072"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="320" velocity="1.7"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0 0 0.1"/><mass value="4.0"/>
      <inertia ixx="0.0169333" ixy="0" ixz="0" iyy="0.0169333" iyz="0" izz="0.0072"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="176" velocity="1.75"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0 0 0.1"/><mass value="3.0"/>
      <inertia ixx="0.0122688" ixy="0" ixz="0" iyy="0.0122688" iyz="0" izz="0.0045375"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.055" length="0.2"/></geometry></visual>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="176" velocity="2.2"/>
  </joint>
  <link name="link4">
    <inertial><origin xyz="0 0 0.1"/><mass value="2.7"/>
      <inertia ixx="0.0110419" ixy="0" ixz="0" iyy="0.0110419" iyz="0" izz="0.00408375"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.055" length="0.2"/></geometry></visual>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="110" velocity="2.6"/>
  </joint>
  <link name="link5">
    <inertial><origin xyz="0 0 0.09"/><mass value="1.7"/>
      <inertia ixx="0.0056525" ixy="0" ixz="0" iyy="0.0056525" iyz="0" izz="0.002125"/></inertial>
    <visual><origin xyz="0 0 0.09"/><geometry><cylinder radius="0.05" length="0.18"/></geometry></visual>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.18" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="40" velocity="3.1"/>
  </joint>
  <link name="link6">
    <inertial><origin xyz="0 0 0.0"/><mass value="1.8"/>
      <inertia ixx="0.002085" ixy="0" ixz="0" iyy="0.002085" iyz="0" izz="0.00225"/></inertial>
    <visual><origin xyz="0 0 0.0"/><geometry><cylinder radius="0.05" length="0.08"/></geometry></visual>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543" upper="3.0543" effort="40" velocity="3.1"/>
  </joint>
  <link name="link7">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.3"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.00016" iyz="0" izz="0.00024"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.04" length="0.04"/></geometry></visual>
  </link>
  <!-- the flange: a frame 0.045 m beyond joint 7, where a tool is bolted on -->
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/><child link="flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>
</robot>
