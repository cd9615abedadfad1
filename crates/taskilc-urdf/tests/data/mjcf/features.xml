<!-- A made-up arm using most of what the MJCF reader reads: nested default classes with class
     and childclass, frames, every way to write an orientation (degrees, eulerseq "zXy"), joint
     anchors off the body origin and unnormalised axes, every primitive geom (fromto too), geoms
     outside the inertia groups, bodies fixed on the chain, side subtrees with slide, ball and
     free joints held at their file pose, an include, actuators adding armature. -->
<mujoco model="features">
  <compiler eulerseq="zXy" boundmass="0.01" boundinertia="1e-5"/>
  <option gravity="0.3 -0.4 -9.6" timestep="0.001"/>
  <include file="features_defaults.xml"/>
  <default>
    <joint damping="0.05 0 0" armature="0.01"/>
    <geom density="800"/>
    <default class="big">
      <joint armature="0.2" damping="0.3" frictionloss="0.1"/>
      <geom type="capsule" size="0.04"/>
      <default class="bigger">
        <geom density="1200"/>
      </default>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="pedestal" pos="0.1 0.2 0.3" euler="0 0 30">
      <geom type="cylinder" size="0.1 0.05"/>
      <frame pos="0 0 0.05" quat="2 0 0 0.3">
        <body name="upper" pos="0 0.01 0.02" axisangle="1 1 0 20" childclass="big">
          <joint name="shoulder" axis="0 0 2" pos="0.01 0 -0.02" range="-100 120"/>
          <geom fromto="0 0 0 0.3 0.02 0.01"/>
          <geom type="sphere" size="0.06" pos="0.01 0 0" class="bigger"/>
          <geom type="box" size="0.03 0.02 0.01" pos="0.15 0 0.05" euler="10 20 30" mass="0.2"/>
          <geom type="sphere" size="0.5" group="6"/>
          <geom type="box" size="0.5 0.5 0.5" mass="0"/>
          <body name="strut" pos="0.3 0 0" xyaxes="0 1 0 -1 0.2 0">
            <geom type="ellipsoid" fromto="0 0 0 0 0 0.1" size="0.03"/>
            <frame pos="0.05 0 0.1" zaxis="0 1 1">
              <body name="fore" pos="0 0 0.02" quat="0.9 0.1 0.2 0.3">
                <joint name="elbow" axis="1 2 3" pos="0 0.02 0" class="small" range="-90 90"/>
                <geom type="cylinder" fromto="0 0 0 0.25 0 0" size="0.03"/>
                <geom type="ellipsoid" size="0.02 0.03 0.04" pos="0.1 0.01 0" zaxis="1 0 1"/>
                <body name="side" pos="0.1 0.05 0" euler="10 0 0">
                  <joint name="side_slide" type="slide" axis="0 1 0"/>
                  <geom type="box" size="0.02 0.01 0.03" mass="0.1"/>
                  <body name="side_ball" pos="0 0.05 0">
                    <joint type="ball"/>
                    <geom type="sphere" size="0.015"/>
                    <body name="empty" pos="0.02 0.03 0.01" euler="0 10 0"/>
                  </body>
                </body>
                <body name="wrist" pos="0.25 0 0" euler="0 -90 0">
                  <joint name="wrist" axis="0 1 0" damping="0.02"/>
                  <inertial pos="0.01 0.02 0.03" euler="5 10 15" mass="0.3" diaginertia="1e-4 2e-4 2.5e-4"/>
                  <geom type="box" size="0.1 0.1 0.1"/>
                  <include file="features_hand.xml"/>
                </body>
              </body>
            </frame>
          </body>
        </body>
      </frame>
    </body>
    <body name="ball" pos="1 0 0.5">
      <freejoint/>
      <geom type="sphere" size="0.05"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="shoulder" gear="10"/>
    <position joint="elbow" class="small" kp="1"/>
    <general joint="wrist" gear="-3" armature="0.001"/>
  </actuator>
  <sensor>
    <jointpos joint="shoulder"/>
  </sensor>
</mujoco>
