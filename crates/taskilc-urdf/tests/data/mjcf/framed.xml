<mujoco model="framed">
  <!-- frames placing a body, and, inside the body, its joint, geom and site; a hinged root
       body at the world's origin above it -->
  <worldbody>
    <body name="root">
      <joint name="r" axis="1 0 0"/>
      <geom size="0.05" mass="0.5" pos="0 0 -0.1"/>
      <frame pos="1 0 0" euler="0 0 90">
        <body pos="0 1 0">
          <frame pos="0 0 0.5" euler="90 0 0">
            <joint name="j" pos="0.1 0 0"/>
            <geom size="0.1" mass="2" pos="0 0.2 0"/>
            <site name="s" pos="0.3 0 0"/>
          </frame>
        </body>
      </frame>
    </body>
  </worldbody>
</mujoco>
