<!--
  The shipped satellite (models_xml/satellite.xml: J = diag(50, 75, 100) kg m², I_s = 0.7259e-4 kg m²,
  I_t = I_s / 2, lag 0.1 s, ±1 N m) with its wheel bodies rotated, written for mjatt's tests:

    wheel_x  body turned +90° about z: its joint axis "1 0 0" (local x) is the bus +y axis
    wheel_y  body turned −90° about z: its joint axis "0 1 0" (local y) is the bus +x axis
    wheel_z  body turned 180° about x: its joint axis "0 0 1" (local z) is the bus −z axis

  Each wheel's inertia is given in its own (rotated) frame, spin inertia along its joint axis.  The
  wheels are the same three wheels on the same three bus axes, so this is the same physics as the shipped
  model: read right, it flies the same numbers (read by names alone, "wheel_x" would be the x wheel).
-->
<mujoco model="satellite-rotated-wheels">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 0">
    <flag contact="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0"/>
    <default class="wheel">
      <joint type="hinge" damping="0" armature="0" frictionloss="0"/>
      <general dyntype="filter" dynprm="0.1" gaintype="fixed" gainprm="1" biastype="none" ctrlrange="-1 1"/>
    </default>
    <default class="disturbance">
      <general dyntype="none" gaintype="fixed" gainprm="1" biastype="none" ctrllimited="false"/>
    </default>
  </default>
  <worldbody>
    <body name="bus">
      <freejoint name="bus"/>
      <inertial pos="0 0 0" mass="120" diaginertia="49.99992741 74.99992741 99.99992741"/>
      <geom type="box" size="0.5 0.4 0.3"/>
      <site name="imu"/>
      <body name="wheel_x" euler="0 0 90">
        <inertial pos="0 0 0" mass="0.058" diaginertia="0.7259e-4 3.6295e-5 3.6295e-5"/>
        <joint name="wheel_x" class="wheel" axis="1 0 0"/>
        <geom type="cylinder" size="0.05 0.01" pos="0.45 0 0" zaxis="1 0 0"/>
      </body>
      <body name="wheel_y" euler="0 0 -90">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 0.7259e-4 3.6295e-5"/>
        <joint name="wheel_y" class="wheel" axis="0 1 0"/>
        <geom type="cylinder" size="0.05 0.01" pos="0 0.55 0" zaxis="0 1 0"/>
      </body>
      <body name="wheel_z" euler="180 0 0">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="wheel_z" class="wheel" axis="0 0 1"/>
        <geom type="cylinder" size="0.05 0.01" pos="0 0 0.35" zaxis="0 0 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="wheel_x" class="wheel" joint="wheel_x"/>
    <general name="wheel_y" class="wheel" joint="wheel_y"/>
    <general name="wheel_z" class="wheel" joint="wheel_z"/>
    <general name="disturbance_x" class="disturbance" site="imu" gear="0 0 0 1 0 0"/>
    <general name="disturbance_y" class="disturbance" site="imu" gear="0 0 0 0 1 0"/>
    <general name="disturbance_z" class="disturbance" site="imu" gear="0 0 0 0 0 1"/>
  </actuator>
</mujoco>
