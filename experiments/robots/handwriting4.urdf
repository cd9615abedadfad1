<?xml version="1.0"?>
<!-- The hand-writing robot of Section IV, as reconstructed in experiments/handwriting-circle.toml
     (docs/reconstruction.md): a column turning about the vertical, then shoulder, elbow and wrist
     about parallel horizontal axes; link 4 is the pen. z up, the paper is the plane z = 0 and
     the base stands on it at the origin. The same robot as kind = "serial" in that file.

     The file also carries what real descriptions carry and the dynamics ignore: a world link
     above the base (the chain starts at base_link = "base"), meshes by package:// path (never
     read), and the pen tip as a massless frame on a fixed joint. -->
<robot name="handwriting4">
  <link name="world"/>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0.3 -0.2 0.75" rpy="0 0 0.5"/>
  </joint>
  <link name="base">
    <visual>
      <geometry><mesh filename="package://handwriting_description/meshes/base.stl"/></geometry>
    </visual>
  </link>

  <joint name="column_joint" type="revolute">
    <parent link="base"/>
    <child link="column"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="2.0" velocity="6.0"/>
  </joint>
  <!-- a solid cylinder of 0.20 kg, 0.10 m high, radius 0.01 m: Ixx = Iyy = m (3 r^2 + h^2) / 12, Izz = m r^2 / 2 -->
  <link name="column">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.2"/>
      <inertia ixx="0.00017166666666666673" ixy="0" ixz="0" iyy="0.00017166666666666673" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://handwriting_description/meshes/column.dae"/></geometry>
    </visual>
  </link>

  <!-- shoulder: about -y of the column, so that a positive angle raises the arm -->
  <joint name="shoulder_joint" type="revolute">
    <parent link="column"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="2.5" effort="2.0" velocity="6.0"/>
  </joint>
  <!-- uniform rods along x: m l^2 / 12 across, nothing about their own axis -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.08 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.00032" iyz="0" izz="0.00032"/>
    </inertial>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.16 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="0.5" effort="1.0" velocity="6.0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.07 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.00019600000000000002" iyz="0" izz="0.00019600000000000002"/>
    </inertial>
  </link>

  <joint name="wrist_joint" type="revolute">
    <parent link="forearm"/>
    <child link="pen"/>
    <origin xyz="0.14 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="1.5" effort="0.5" velocity="6.0"/>
  </joint>
  <link name="pen">
    <inertial>
      <origin xyz="0.025 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.041666666666667e-05" iyz="0" izz="1.041666666666667e-05"/>
    </inertial>
  </link>

  <joint name="pen_tip_joint" type="fixed">
    <parent link="pen"/>
    <child link="pen_tip"/>
    <origin xyz="0.05 0 0"/>
  </joint>
  <link name="pen_tip"/>
</robot>
