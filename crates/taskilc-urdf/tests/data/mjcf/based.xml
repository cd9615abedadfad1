<mujoco model="based">
  <!-- a chain on a floating, turned base (its free joint held at its file pose): the base
       body's frame is the world's, gravity turned into it; a mocap body beside it -->
  <option gravity="0.5 1 -9"/>
  <worldbody>
    <body name="target" mocap="true" pos="1 1 1"><geom size="0.05" contype="0" conaffinity="0"/></body>
    <body name="float" pos="0.3 -0.2 0.8" euler="20 -30 45">
      <freejoint/>
      <geom type="box" size="0.1 0.1 0.1"/>
      <body name="base" pos="0 0 0.1" zaxis="1 1 0">
        <geom type="cylinder" size="0.05 0.02"/>
        <body name="l1" pos="0 0 0.05">
          <joint name="j1" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 0 0.1 0.2" size="0.03"/>
          <body name="l2" pos="0 0.1 0.2">
            <joint name="j2" axis="1 0 0" pos="0 0 0.01"/>
            <geom type="capsule" fromto="0 0 0 0 0.2 0" size="0.02"/>
            <body name="l3" pos="0 0.2 0" euler="0 90 0">
              <joint name="j3" axis="0 1 0"/>
              <geom type="box" size="0.02 0.02 0.06" pos="0 0 0.06"/>
              <site name="end" pos="0 0 0.12"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
