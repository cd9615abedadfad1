<mujoco>
  <body name="palm" pos="0.05 0 0" childclass="small">
    <geom pos="0.02 0 0"/>
    <geom type="capsule" fromto="0 -0.03 0 0 0.03 0" size="0.01"/>
    <site name="tcp" pos="0.06 0.01 0" euler="0 90 0"/>
    <body name="finger" pos="0.04 0.02 0">
      <joint name="finger" axis="0 0 1" range="0 45"/>
      <geom type="capsule" fromto="0 0 0 0.03 0 0"/>
    </body>
  </body>
</mujoco>
