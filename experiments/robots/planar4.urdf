<?xml version="1.0"?>
<!-- The planar four-joint arm of the paper (Table I): joints about the vertical z, link i along its
     own x axis, a thin bar (no moment about its own axis). The same robot as kind = "planar" in
     experiments/lissajous.toml; a tool frame on a fixed joint marks the endpoint. -->
<robot name="planar4">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.14 0 0" rpy="0 0 0"/>
      <mass value="1.407"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.009758" iyz="0" izz="0.009758"/>
    </inertial>
    <visual>
      <origin xyz="0.14 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.28"/></geometry>
    </visual>
  </link>
  <joint name="joint1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.14 0 0" rpy="0 0 0"/>
      <mass value="1.078"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.00737" iyz="0" izz="0.00737"/>
    </inertial>
    <visual>
      <origin xyz="0.14 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.28"/></geometry>
    </visual>
  </link>
  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.28 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.0475 0 0" rpy="0 0 0"/>
      <mass value="0.2423"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.0002004" iyz="0" izz="0.0002004"/>
    </inertial>
    <visual>
      <origin xyz="0.0475 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.095"/></geometry>
    </visual>
  </link>
  <joint name="joint3" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.28 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="0.02552"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.78e-05" iyz="0" izz="1.78e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.045 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.09"/></geometry>
    </visual>
  </link>
  <joint name="joint4" type="continuous">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.095 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link4"/>
    <child link="tool"/>
    <origin xyz="0.09 0 0" rpy="0 0 0"/>
  </joint>
</robot>
