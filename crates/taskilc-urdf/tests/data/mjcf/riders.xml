<mujoco model="riders">
  <!-- what rides on the moving body "arm": a fixed body on the chain (carrying the hinged
       tip), a slide-jointed subtree with a hinged and a ball-jointed body; a stand below the
       joint and a free body at the world that are not the robot's -->
  <worldbody>
    <body name="stand">
      <geom size="0.1" mass="5"/>
      <body name="arm">
        <joint name="j"/>
        <geom size="0.1" mass="1"/>
        <body name="bracket" pos="1 0 0" euler="0 0 90">
          <geom size="0.1" mass="2" pos="0 1 0"/>
          <body name="tip"><joint name="k" axis="1 0 0"/><geom size="0.05" mass="0.5" pos="0.1 0 0"/></body>
        </body>
        <body name="slider" pos="0 0 1">
          <joint type="slide"/>
          <geom size="0.1" mass="3"/>
          <body name="hinged"><joint axis="1 0 0"/><geom size="0.1" mass="1"/></body>
          <body name="ball"><joint type="ball"/><geom size="0.1" mass="1"/></body>
        </body>
      </body>
    </body>
    <body name="other" pos="5 5 5"><freejoint/><geom size="0.1" mass="10"/></body>
  </worldbody>
</mujoco>
