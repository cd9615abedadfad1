<!-- The paper's planar four-joint arm (Table I) as an MJCF model, for MuJoCo to be the plant
     that taskilc's controller drives (learn_in_mujoco.py). Written from the table's values:
     link lengths l_i, centres of mass l_ci along each link, masses m_i and inertias I_i about
     the centre of mass, about the vertical. Joints about z with relative angles, the arm in the
     horizontal plane (gravity along -z does no work on it), no joint damping, armature or
     friction (the joint damping C of eq. 2 is the controller's), no contacts. The inertia
     about the link's own x and y axes does not enter planar motion; it is set to I_i so that
     the inertia tensor is physical. -->
<mujoco model="planar4">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.00025" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="q1" type="hinge" axis="0 0 1"/>
      <inertial pos="0.14 0 0" mass="1.407" diaginertia="9.758e-3 9.758e-3 9.758e-3"/>
      <geom type="capsule" fromto="0 0 0 0.28 0 0" size="0.012" rgba="0.3 0.4 0.7 1"/>
      <body name="link2" pos="0.28 0 0">
        <joint name="q2" type="hinge" axis="0 0 1"/>
        <inertial pos="0.14 0 0" mass="1.078" diaginertia="7.370e-3 7.370e-3 7.370e-3"/>
        <geom type="capsule" fromto="0 0 0 0.28 0 0" size="0.01" rgba="0.3 0.5 0.7 1"/>
        <body name="link3" pos="0.28 0 0">
          <joint name="q3" type="hinge" axis="0 0 1"/>
          <inertial pos="0.0475 0 0" mass="0.2423" diaginertia="2.004e-4 2.004e-4 2.004e-4"/>
          <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.008" rgba="0.3 0.6 0.7 1"/>
          <body name="link4" pos="0.095 0 0">
            <joint name="q4" type="hinge" axis="0 0 1"/>
            <inertial pos="0.045 0 0" mass="0.02552" diaginertia="1.780e-5 1.780e-5 1.780e-5"/>
            <geom type="capsule" fromto="0 0 0 0.09 0 0" size="0.006" rgba="0.3 0.7 0.7 1"/>
            <site name="tip" pos="0.09 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
