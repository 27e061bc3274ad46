<!--
  Rigid satellite bus with three reaction wheels (Chakrabarti 2019, paper 000).

  Units: SI (m, kg, s, N m).  Quaternions scalar-first (w, x, y, z).

  Inertia convention (the one thesis eq 11 is exact for):
    J = bus body inertia + transverse inertia of the three wheels = diag(50, 75, 100) kg m^2,
    i.e. J excludes the wheels' spin-axis inertia I_s.  The wheel spin momentum
    h_w,i = I_s (omega . a_i + Omega_i) carries the rest, where Omega_i is the hinge rate.
  Each wheel is a disc: I_s = 0.7259e-4 kg m^2 (thesis Table 1), transverse I_t = I_s / 2 = 3.6295e-5.
  Every wheel centre of mass sits at the bus origin, so no parallel-axis terms enter and the system
  centre of mass is the bus origin.  Hence the bus body's own inertia is
    diag(50, 75, 100) - 2 I_t = diag(49.99992741, 74.99992741, 99.99992741).
  The wheel discs are *drawn* 0.35-0.55 m out along their axes; a disc centred on its own spin axis looks the
  same wherever it sits on that axis, and the drawing does not enter the inertia (explicit <inertial>).

  Bus mass (120 kg) and wheel mass (0.058 kg, a 5 cm disc) are not given by the thesis: they are ours and
  do not affect attitude motion (no gravity, no forces).

  Actuators
    wheel_x/y/z: ctrl = wheel motor torque command T_w [N m] (stator -> rotor), through the first-order
      lag tau_w = 0.1 s.  dyntype="filter", not "filterexact": under the RK4 integrator MuJoCo 4.0.1
      integrates a "filter" activation with RK4 itself (4th order: act error 3e-12 after a 0.5 s step),
      while "filterexact" receives the RK4-averaged act_dot and applies the exponential decay a second
      time, which makes the lag first-order accurate (effective tau = tau + h/2; act error 1.7e-4 N m,
      and the PD cross-check off by 1.9e-4 rad/s).  "filterexact" is exact only under Euler/implicit.
      (tests/test_physics.py pins both facts.)  The activation is hdot_w, and the bus
      feels T_c = -hdot_w (thesis eq 6, 9).  ctrlrange is the +-1 N m wheel limit of Table 1; scenarios
      decide whether it is enforced (mjatt switches actuator_ctrllimited at run time).
    disturbance_x/y/z: external torque on the bus [N m] about the bus x/y/z axes (site frame = body
      frame), evaluated at every RK4 stage, never limited.  Set by the scenario's disturbances only.
-->
<mujoco model="satellite">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.001" integrator="RK4" gravity="0 0 0">
    <flag contact="disable"/>
  </option>

  <default>
    <geom contype="0" conaffinity="0" group="1"/>
    <default class="wheel">
      <!-- Hinge without damping, friction or armature: the wheels are ideal, as in thesis eq 9. -->
      <joint type="hinge" damping="0" armature="0" frictionloss="0"/>
      <geom type="cylinder" size="0.05 0.01" rgba="0.85 0.55 0.1 1"/>
      <general dyntype="filter" dynprm="0.1" gaintype="fixed" gainprm="1" biastype="none"
               ctrlrange="-1 1" ctrllimited="true"/>
    </default>
    <default class="disturbance">
      <general dyntype="none" gaintype="fixed" gainprm="1" biastype="none" ctrllimited="false"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 5" dir="0 0 -1"/>
    <body name="bus" pos="0 0 0">
      <freejoint name="bus"/>
      <!-- kg, kg m^2 about the bus axes; see the header for why 2 I_t is taken off. -->
      <inertial pos="0 0 0" mass="120" diaginertia="49.99992741 74.99992741 99.99992741"/>
      <geom name="bus" type="box" size="0.5 0.4 0.3" rgba="0.7 0.72 0.78 1"/>
      <geom name="panel_pos" type="box" pos="0 1.3 0" size="0.4 0.9 0.01" rgba="0.1 0.2 0.6 1"/>
      <geom name="panel_neg" type="box" pos="0 -1.3 0" size="0.4 0.9 0.01" rgba="0.1 0.2 0.6 1"/>
      <site name="imu" pos="0 0 0" size="0.02"/>

      <body name="wheel_x" pos="0 0 0">
        <!-- spin axis x: I_s on xx, I_t on yy and zz -->
        <inertial pos="0 0 0" mass="0.058" diaginertia="0.7259e-4 3.6295e-5 3.6295e-5"/>
        <joint name="wheel_x" class="wheel" axis="1 0 0"/>
        <geom name="wheel_x" class="wheel" pos="0.55 0 0" zaxis="1 0 0"/>
        <geom name="wheel_x_mark" type="box" pos="0.56 0 0.03" size="0.003 0.004 0.02" rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="wheel_y" pos="0 0 0">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 0.7259e-4 3.6295e-5"/>
        <joint name="wheel_y" class="wheel" axis="0 1 0"/>
        <geom name="wheel_y" class="wheel" pos="0 0.45 0" zaxis="0 1 0"/>
        <geom name="wheel_y_mark" type="box" pos="0 0.46 0.03" size="0.004 0.003 0.02" rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="wheel_z" pos="0 0 0">
        <inertial pos="0 0 0" mass="0.058" diaginertia="3.6295e-5 3.6295e-5 0.7259e-4"/>
        <joint name="wheel_z" class="wheel" axis="0 0 1"/>
        <geom name="wheel_z" class="wheel" pos="0 0 0.35" zaxis="0 0 1"/>
        <geom name="wheel_z_mark" type="box" pos="0.03 0 0.36" size="0.02 0.004 0.003" rgba="0.1 0.1 0.1 1"/>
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

  <sensor>
    <gyro name="bus_gyro" site="imu"/>                              <!-- rad/s, bus frame -->
    <framequat name="bus_quat" objtype="body" objname="bus"/>        <!-- w, x, y, z -->
    <jointvel name="wheel_x_speed" joint="wheel_x"/>                 <!-- rad/s, relative to the bus -->
    <jointvel name="wheel_y_speed" joint="wheel_y"/>
    <jointvel name="wheel_z_speed" joint="wheel_z"/>
    <subtreeangmom name="angmom" body="bus"/>                        <!-- N m s, world frame -->
  </sensor>

  <keyframe>
    <!-- Thesis Table 1: q = (0.5, 0.5, 0.5, 0.5) (scalar-last in the thesis; symmetric, so the same
         numbers w-first), omega = (0.02, -0.07, 0.05) rad/s, h_w = 0.  Zero absolute wheel momentum
         needs the hinge rates Omega_i = -omega_i. -->
    <key name="thesis"
         qpos="0 0 0  0.5 0.5 0.5 0.5  0 0 0"
         qvel="0 0 0  0.02 -0.07 0.05  -0.02 0.07 -0.05"
         act="0 0 0"/>
  </keyframe>
</mujoco>
