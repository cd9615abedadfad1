<?xml version="1.0"?>
<!-- A chain that uses what real descriptions use: a world link above the base, joint origins
     with rpy, axes off the coordinate axes and not of unit length, inertial frames with rpy and
     off-diagonal inertia, fixed joints with rpy in the middle of the chain and after the tip,
     a massless frame, an off-chain subtree on a revolute joint (held at zero), a continuous
     joint, a link with no inertial on a fixed joint. -->
<robot name="twisted">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="1 2 3" rpy="0.3 0.2 0.1"/>
  </joint>
  <link name="base">
    <inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.4"/>
    <axis xyz="0 0 2"/>
    <limit lower="-2" upper="2" effort="30" velocity="3"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 0.02 0.15" rpy="0.1 -0.2 0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.025" iyz="0.0015" izz="0.01"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.03 0.3" rpy="1.5707963 0 0.2"/>
    <axis xyz="1 1 0"/>
    <limit lower="-2.5" upper="1.5" effort="20" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.12 0 0.01" rpy="0 0.5 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.011"/>
    </inertial>
  </link>
  <!-- the second half of link 2, rigidly bolted on with a twist -->
  <joint name="l2_extension" type="fixed">
    <parent link="l2"/><child link="l2b"/>
    <origin xyz="0.25 0.01 0" rpy="0.2 0.1 -0.3"/>
  </joint>
  <link name="l2b">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0.3 0 0.1"/>
      <mass value="0.7"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.0035"/>
    </inertial>
  </link>
  <!-- a camera on a pan joint off the chain: held at zero, its mass rides on link 2 -->
  <joint name="camera_pan" type="revolute">
    <parent link="l2"/><child link="camera"/>
    <origin xyz="0.1 0 0.05" rpy="0 0 0.7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="camera">
    <inertial>
      <origin xyz="0.02 0 0.01"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="camera_lens" type="fixed">
    <parent link="camera"/><child link="lens"/>
    <origin xyz="0.04 0.01 0" rpy="0 0.3 0"/>
  </joint>
  <link name="lens">
    <inertial>
      <origin xyz="0.01 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="j3" type="continuous">
    <parent link="l2b"/><child link="l3"/>
    <origin xyz="0.1 0 0" rpy="0 -0.4 0"/>
    <axis xyz="0 0.6 0.8"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.08 0.01 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="flange" type="fixed">
    <parent link="l3"/><child link="hand"/>
    <origin xyz="0.16 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="hand"/><child link="tcp"/>
    <origin xyz="0 0 0.07"/>
  </joint>
  <link name="tcp"/>
</robot>
