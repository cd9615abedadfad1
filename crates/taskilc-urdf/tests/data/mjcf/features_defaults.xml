<mujoco>
  <default>
    <site size="0.01"/>
    <default class="small">
      <joint armature="0.05" damping="0.1"/>
      <geom type="sphere" size="0.02" density="500"/>
      <motor armature="0.002"/>
      <position armature="0.003" gear="5"/>
    </default>
  </default>
</mujoco>
