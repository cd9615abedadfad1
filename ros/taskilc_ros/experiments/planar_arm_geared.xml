<!-- The paper's planar four-joint arm (Table I, as examples/mujoco/planar_arm.xml) with the rotor
     inertia of geared joint motors: armature 3e-3 kg m^2 on every joint (a rotor of 3.3e-6 kg m^2
     through a 30:1 gear; MuJoCo adds it to the diagonal of H, taskilc's MJCF reader does the
     same). The links, masses and inertias are Table I's. Without it the last link (6.9e-5 kg m^2
     about its joint) makes the paper's gains unstable below about 680 Hz; with it they are stable
     at 250 Hz, the rate of a ROS 2 node on two cores, even with a command held one or two
     samples late. No joint damping or friction (the damping C of eq. 2 is the controller's), no
     contacts; joints about z with relative angles, the arm in the horizontal plane, so gravity
     along -z does no work on it. The ROS nodes' experiment lissajous-250hz.toml reads this file,
     and the simulated robot node (taskilc_ros.sim) integrates it. -->
<mujoco model="planar4-geared">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.00025" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="q1" type="hinge" axis="0 0 1" armature="0.003"/>
      <inertial pos="0.14 0 0" mass="1.407" diaginertia="9.758e-3 9.758e-3 9.758e-3"/>
      <geom type="capsule" fromto="0 0 0 0.28 0 0" size="0.012" rgba="0.3 0.4 0.7 1"/>
      <body name="link2" pos="0.28 0 0">
        <joint name="q2" type="hinge" axis="0 0 1" armature="0.003"/>
        <inertial pos="0.14 0 0" mass="1.078" diaginertia="7.370e-3 7.370e-3 7.370e-3"/>
        <geom type="capsule" fromto="0 0 0 0.28 0 0" size="0.01" rgba="0.3 0.5 0.7 1"/>
        <body name="link3" pos="0.28 0 0">
          <joint name="q3" type="hinge" axis="0 0 1" armature="0.003"/>
          <inertial pos="0.0475 0 0" mass="0.2423" diaginertia="2.004e-4 2.004e-4 2.004e-4"/>
          <geom type="capsule" fromto="0 0 0 0.095 0 0" size="0.008" rgba="0.3 0.6 0.7 1"/>
          <body name="link4" pos="0.095 0 0">
            <joint name="q4" type="hinge" axis="0 0 1" armature="0.003"/>
            <inertial pos="0.045 0 0" mass="0.02552" diaginertia="1.780e-5 1.780e-5 1.780e-5"/>
            <geom type="capsule" fromto="0 0 0 0.09 0 0" size="0.006" rgba="0.3 0.7 0.7 1"/>
            <site name="tip" pos="0.09 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
