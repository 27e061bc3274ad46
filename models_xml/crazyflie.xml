<!--
  Crazyflie 2.0 nano quadrotor of paper 001 ("Trajectory Tracking Control Performance Analysis of a
  Quadrotor in the Presence of External Disturbances"), eq 1-6 and Table II.

  Units: SI (m, kg, s, N, N m).  Quaternions scalar-first (w, x, y, z).  World z up, gravity 9.81 m/s^2
  along -z.  Body frame: x forward, y left, z up (thrust direction); the body origin is the centre of mass.

  Mass and inertia (Table II, Foerster's identification)
    m = 0.028 kg, I = diag(16.571710, 16.655602, 29.261652) e-6 kg m^2 (the paper's diagonal form).
    Identified full tensor (documented alternative, not the paper's model): replace the diaginertia
    attribute of the <inertial> below by
        fullinertia="16.571710e-6 16.655602e-6 29.261652e-6 0.830806e-6 0.718277e-6 1.800197e-6"
    (order Ixx Iyy Izz Ixy Ixz Iyz).  MuJoCo then diagonalises it and stores a rotated inertial frame
    (body_iquat); qpos/qvel still refer to the body frame, so nothing else changes.  The analytic model
    (mjatt/vehicles/crazyflie/analytic.py) takes the same 3x3 tensor.  (A diagonal-inertia LQR reproduces the
    published K to 6.8 % of max|K|, the full tensor to 4.5 %: the paper's K evidently used it.)
    The geoms below are drawing only: inertiafromgeom="false", the <inertial> is the whole story.

  Rotor layout (reproduces eq 4 exactly)
    Rotor sites r1 = (a, -a), r2 = (-a, -a), r3 = (-a, a), r4 = (a, a) in the body x-y plane,
    a = l / sqrt(2) = 0.046 m (l = 0.065 m adjacent-rotor spacing; eq 4's moment arm).  Each rotor is one
    actuator on its site with gear (0, 0, 1, 0, 0, -/+kappa): a force f_i along body z at the site (roll
    torque y_i f_i, pitch torque -x_i f_i) plus the reaction yaw torque -kappa f_i for rotors 1 and 3
    (propellers spinning about +z, counter-clockwise seen from above) and +kappa f_i for rotors 2 and 4
    (clockwise), kappa = 0.006 m (Table II).  Same-sign yaw rotors sit on a diagonal.  Hence
    qfrc_actuator = [U1 U2 U3 U4] of eq 4 for thrusts f (tests/test_crazyflie.py pins it).

  Rotor actuators rotor1..rotor4: ctrl = commanded rotor thrust f_d,i [N], ctrlrange [0, K_F Omega_max^2]
    = [0, 1.61e-8 * 3050^2] = [0, 0.14977] N (Omega_min = 0).  The activation is the actual thrust f_i.
    * The lag is on thrust, not on rotor speed Omega as the paper's eq 6 writes: a MuJoCo actuator's
      force is linear in its activation (gain * act), so f = K_F Omega^2 with a lagged Omega would need a
      user callback.  Linearised about hover both lags are the same first-order lag with T_rot
      (delta f = 2 K_F Omega_h delta Omega); they differ only at large thrust changes.
      mjatt/vehicles/crazyflie/analytic.py implements both (lag="thrust" matches this file, lag="omega" is eq 6).
    * T_rot = 0.05 s (Table II) as dyntype="filter", not "filterexact": under the RK4 integrator MuJoCo
      4.0.1 integrates a "filter" activation with RK4 itself (4th order), while "filterexact" is fed the
      RK4-averaged act_dot and applies the exponential decay again, making the lag first-order accurate
      (effective tau = tau + h/2).  "filterexact" is exact only under Euler/implicit (tests/test_physics.py).
    Controllers also clip their thrust commands to this range and report it; mjatt can switch
    actuator_ctrllimited at run time like the satellite's.

  disturbance_x/y/z: external moments d_phi, d_theta, d_psi of eq 2 [N m] about the body x/y/z axes
    (site imu, frame = body frame), evaluated at every RK4 stage, never limited.  Set by the scenario's
    disturbances only (paper: band-limited white noise, mjatt/disturbances/band_limited.py).

  Options: RK4, timestep 1 ms (= T_rot / 50), fluid drag off (density = viscosity = 0; the paper has none),
  contacts off (free flight; nothing to collide with).
-->
<mujoco model="crazyflie">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81" density="0" viscosity="0">
    <flag contact="disable"/>
  </option>

  <default>
    <geom contype="0" conaffinity="0" group="1"/>
    <site group="3"/>
    <default class="arm">
      <geom type="capsule" size="0.0025" rgba="0.15 0.15 0.15 1"/>
    </default>
    <default class="motor">
      <geom type="cylinder" size="0.0035 0.005" rgba="0.3 0.3 0.3 1"/>
    </default>
    <default class="prop_ccw">
      <!-- rotors 1 and 3: reaction yaw torque -kappa f -->
      <geom type="cylinder" size="0.0225 0.0008" rgba="0.2 0.45 0.9 0.45"/>
    </default>
    <default class="prop_cw">
      <!-- rotors 2 and 4: reaction yaw torque +kappa f -->
      <geom type="cylinder" size="0.0225 0.0008" rgba="0.9 0.35 0.2 0.45"/>
    </default>
    <default class="rotor">
      <!-- ctrl = commanded thrust [N]; act = thrust through the T_rot = 0.05 s lag (see header). -->
      <general dyntype="filter" dynprm="0.05" gaintype="fixed" gainprm="1" biastype="none"
               ctrlrange="0 0.14977" ctrllimited="true"/>
    </default>
    <default class="disturbance">
      <general dyntype="none" gaintype="fixed" gainprm="1" biastype="none" ctrllimited="false"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <body name="crazyflie" pos="0 0 1">
      <freejoint name="crazyflie"/>
      <!-- kg, kg m^2 about the body axes (Table II); full-tensor alternative in the header. -->
      <inertial pos="0 0 0" mass="0.028" diaginertia="16.571710e-6 16.655602e-6 29.261652e-6"/>

      <geom name="frame" type="box" size="0.014 0.014 0.004" rgba="0.85 0.85 0.85 1"/>
      <geom name="nose" type="box" pos="0.016 0 0" size="0.003 0.003 0.002" rgba="0.9 0.1 0.1 1"/>
      <geom name="arm1" class="arm" fromto="0 0 0  0.046 -0.046 0"/>
      <geom name="arm2" class="arm" fromto="0 0 0 -0.046 -0.046 0"/>
      <geom name="arm3" class="arm" fromto="0 0 0 -0.046  0.046 0"/>
      <geom name="arm4" class="arm" fromto="0 0 0  0.046  0.046 0"/>
      <geom name="motor1" class="motor" pos=" 0.046 -0.046 0.003"/>
      <geom name="motor2" class="motor" pos="-0.046 -0.046 0.003"/>
      <geom name="motor3" class="motor" pos="-0.046  0.046 0.003"/>
      <geom name="motor4" class="motor" pos=" 0.046  0.046 0.003"/>
      <geom name="prop1" class="prop_ccw" pos=" 0.046 -0.046 0.009"/>
      <geom name="prop2" class="prop_cw" pos="-0.046 -0.046 0.009"/>
      <geom name="prop3" class="prop_ccw" pos="-0.046  0.046 0.009"/>
      <geom name="prop4" class="prop_cw" pos=" 0.046  0.046 0.009"/>

      <site name="imu" pos="0 0 0" size="0.004"/>
      <!-- thrust application points, frames aligned with the body (thrust along body z) -->
      <site name="rotor1" pos=" 0.046 -0.046 0" size="0.003"/>
      <site name="rotor2" pos="-0.046 -0.046 0" size="0.003"/>
      <site name="rotor3" pos="-0.046  0.046 0" size="0.003"/>
      <site name="rotor4" pos=" 0.046  0.046 0" size="0.003"/>
    </body>
  </worldbody>

  <actuator>
    <general name="rotor1" class="rotor" site="rotor1" gear="0 0 1 0 0 -0.006"/>
    <general name="rotor2" class="rotor" site="rotor2" gear="0 0 1 0 0 0.006"/>
    <general name="rotor3" class="rotor" site="rotor3" gear="0 0 1 0 0 -0.006"/>
    <general name="rotor4" class="rotor" site="rotor4" gear="0 0 1 0 0 0.006"/>
    <general name="disturbance_x" class="disturbance" site="imu" gear="0 0 0 1 0 0"/>
    <general name="disturbance_y" class="disturbance" site="imu" gear="0 0 0 0 1 0"/>
    <general name="disturbance_z" class="disturbance" site="imu" gear="0 0 0 0 0 1"/>
  </actuator>

  <sensor>
    <gyro name="body_gyro" site="imu"/>                                   <!-- p, q, r [rad/s], body frame -->
    <framequat name="body_quat" objtype="body" objname="crazyflie"/>      <!-- w, x, y, z, body -> world -->
    <framepos name="body_pos" objtype="site" objname="imu"/>              <!-- m, world frame (CoM) -->
    <framelinvel name="body_linvel" objtype="site" objname="imu"/>        <!-- m/s, world frame -->
    <accelerometer name="body_accel" site="imu"/>                         <!-- specific force, body frame -->
  </sensor>

  <keyframe>
    <!-- Hover at 1 m: level, at rest, every rotor commanded and already producing m g / 4
         = 0.028 * 9.81 / 4 = 0.06867 N (act = ctrl), disturbances off. -->
    <key name="hover"
         qpos="0 0 1  1 0 0 0"
         qvel="0 0 0  0 0 0"
         act="0.06867 0.06867 0.06867 0.06867"
         ctrl="0.06867 0.06867 0.06867 0.06867  0 0 0"/>
  </keyframe>
</mujoco>
