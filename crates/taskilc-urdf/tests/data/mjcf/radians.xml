<mujoco model="radians">
  <!-- angles in radians, fixed-axis Euler angles, inertia from the geoms only (the inertials
       ignored), bounded masses (a massless body's centre of mass at its own pos), a balanced
       inertia, geoms outside the default groups counted -->
  <compiler angle="radian" eulerseq="XYZ" inertiafromgeom="true" boundmass="0.05"
            boundinertia="2e-4" balanceinertia="true" inertiagrouprange="0 7"/>
  <option gravity="0 -9.81 0"/>
  <worldbody>
    <body name="a" pos="0 0 1" euler="0.3 -0.2 0.1">
      <joint name="a" axis="1 0 0" range="-1.2 0.7"/>
      <inertial pos="0 0 0" mass="100" diaginertia="1 1 1"/>
      <geom type="box" size="0.2 0.05 0.05" pos="0.2 0 0" group="7"/>
      <body name="fixed" pos="0.4 0 0" axisangle="0 0 1 0.5">
        <body name="massless" pos="0.1 0.2 0.3" euler="0 0 0.4"/>
        <body name="b" pos="0.1 0 0" quat="0.8 0 0.6 0">
          <joint name="b" axis="0 1 0" pos="0 0 0.05"/>
          <geom type="ellipsoid" size="0.1 0.02 0.03" pos="0.1 0 0" euler="0.1 0.2 0.3"/>
          <geom type="cylinder" size="0.01 0.2" pos="0.2 0 0" zaxis="1 0 0" mass="0.2"/>
          <body name="c" pos="0.3 0 0" xyaxes="0 0 1 0 1 0">
            <joint name="c" axis="0 0 1"/>
            <inertial pos="0.05 0 0" mass="0.001" diaginertia="1e-6 1e-6 1e-6"/>
            <body name="tip" pos="0.1 0 0">
              <inertial pos="0 0 0" mass="0.5" diaginertia="0.01 0.01 0.03"/>
              <geom type="sphere" size="0.02" mass="0.01"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
