<!--
  The shipped satellite's three wheels (bus x, y, z; I_s = 0.7259e-4 kg m², lag 0.1 s, ±1 N m) plus a fourth,
  skewed wheel along (1, 1, 1)/sqrt(3), written for mjatt's tests.  The fourth wheel is a plain <motor> (no
  lag: the torque it applies is its command) with the same ±1 N m and the same disc.  The bus is the
  shipped bus, so J = diag(50, 75, 100) + I_t (I − a aᵀ) for the fourth wheel's transverse inertia (products
  −I_t/3 = −1.2098e-5 kg m²).
-->
<mujoco model="satellite-fourth-wheel">
  <compiler angle="radian" autolimits="true"/>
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
      <body name="wheel_x">
        <inertial pos="0 0 0" mass="0.058" diaginertia="0.7259e-4 3.6295e-5 3.6295e-5"/>
        <joint name="wheel_x" class="wheel" axis="1 0 0"/>
      </body>
      <body name="wheel_y">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 0.7259e-4 3.6295e-5"/>
        <joint name="wheel_y" class="wheel" axis="0 1 0"/>
      </body>
      <body name="wheel_z">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="wheel_z" class="wheel" axis="0 0 1"/>
      </body>
      <body name="wheel_s" zaxis="1 1 1">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="wheel_s" class="wheel" axis="0 0 1"/>
        <geom type="cylinder" size="0.05 0.01" pos="0 0 0.6"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="wheel_x" class="wheel" joint="wheel_x"/>
    <general name="wheel_y" class="wheel" joint="wheel_y"/>
    <general name="wheel_z" class="wheel" joint="wheel_z"/>
    <motor name="wheel_s" joint="wheel_s" ctrlrange="-1 1"/>
    <general name="disturbance_x" class="disturbance" site="imu" gear="0 0 0 1 0 0"/>
    <general name="disturbance_y" class="disturbance" site="imu" gear="0 0 0 0 1 0"/>
    <general name="disturbance_z" class="disturbance" site="imu" gear="0 0 0 0 0 1"/>
  </actuator>
</mujoco>
