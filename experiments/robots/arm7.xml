<!-- The seven-joint arm of arm7.urdf written as MJCF (MuJoCo's XML) for taskilc
     (experiments/arm7-mjcf-circle.toml): the same links, written as solid cylinders whose mass
     is given (MuJoCo, and taskilc's reader, derive each link's inertia from its geom:
     I_xx = I_yy = m (3 r^2 + l^2) / 12, I_zz = m r^2 / 2, the numbers arm7.urdf states), and
     what a URDF file cannot say: each joint's armature (the reflected inertia of its motor and
     gearing, kg m^2) and viscous damping (N m s/rad), by default class. Angles in degrees, as
     MuJoCo reads them unless told otherwise; forces in N m. Plausible numbers, not a product's. -->
<mujoco model="arm7">
  <compiler angle="degree" autolimits="true"/>
  <option gravity="0 0 -9.81" integrator="RK4" timestep="0.001"/>

  <default>
    <joint type="hinge" armature="0.05" damping="0.5"/>
    <geom type="cylinder" contype="0" conaffinity="0" rgba="0.8 0.8 0.85 1"/>
    <default class="wrist">
      <joint armature="0.01" damping="0.1"/>
      <geom rgba="0.3 0.3 0.35 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="1 1 0.1" rgba="0.9 0.9 0.9 1"/>
    <!-- the base stands on the floor: rigidly part of the world -->
    <body name="base">
      <geom name="base" size="0.08 0.075" pos="0 0 0.075" mass="5"/>
      <body name="link1" pos="0 0 0.15">
        <joint name="joint1" axis="0 0 1" range="-170 170" actuatorfrcrange="-320 320"/>
        <geom name="link1" size="0.06 0.1" pos="0 0 0.1" mass="4"/>
        <body name="link2" pos="0 0 0.2">
          <joint name="joint2" axis="0 1 0" range="-120 120" actuatorfrcrange="-320 320"/>
          <geom name="link2" fromto="0 0 0 0 0 0.2" size="0.06" mass="4"/>
          <body name="link3" pos="0 0 0.2">
            <joint name="joint3" axis="0 0 1" range="-170 170" actuatorfrcrange="-176 176"/>
            <geom name="link3" fromto="0 0 0 0 0 0.2" size="0.055" mass="3"/>
            <body name="link4" pos="0 0 0.2">
              <joint name="joint4" axis="0 -1 0" range="-120 120" actuatorfrcrange="-176 176"/>
              <geom name="link4" fromto="0 0 0 0 0 0.2" size="0.055" mass="2.7"/>
              <body name="link5" pos="0 0 0.2" childclass="wrist">
                <joint name="joint5" axis="0 0 1" range="-170 170" actuatorfrcrange="-110 110"/>
                <geom name="link5" fromto="0 0 0 0 0 0.18" size="0.05" mass="1.7"/>
                <body name="link6" pos="0 0 0.18">
                  <joint name="joint6" axis="0 1 0" range="-120 120" actuatorfrcrange="-40 40"/>
                  <geom name="link6" size="0.05 0.04" mass="1.8"/>
                  <body name="link7" pos="0 0 0.08">
                    <joint name="joint7" axis="0 0 1" range="-175 175" actuatorfrcrange="-40 40"/>
                    <geom name="link7" size="0.04 0.02" pos="0 0 0.02" mass="0.3"/>
                    <!-- the flange, 0.045 m beyond joint 7, and a 0.10 m tool bolted on it -->
                    <body name="flange" pos="0 0 0.045">
                      <site name="tool" pos="0 0 0.10" size="0.01"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor joint="joint1"/>
    <motor joint="joint2"/>
    <motor joint="joint3"/>
    <motor joint="joint4"/>
    <motor joint="joint5"/>
    <motor joint="joint6"/>
    <motor joint="joint7"/>
  </actuator>
</mujoco>
