<!-- Test model (ours): a small quadrotor driven by body-wrench motors — one thrust motor and three moment
     motors on one site at the CoM (gear "0 0 1 0 0 0" and "0 0 0 -1 0 0" ...), RK4 at 2 ms, no lag. -->
<mujoco model="wrench_quad">
  <compiler autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.002" integrator="RK4"/>
  <worldbody>
    <body name="quad" pos="0 0 1">
      <freejoint/>
      <inertial pos="0 0 0" mass="0.027" diaginertia="2.3951e-5 2.3951e-5 3.2347e-5"/>
      <geom type="box" size=".02 .02 .005" contype="0" conaffinity="0"/>
      <site name="actuation"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="body_thrust" site="actuation" gear="0 0 1 0 0 0" ctrlrange="0 0.35"/>
    <motor name="x_moment" site="actuation" gear="0 0 0 -1 0 0" ctrlrange="-0.001 0.001"/>
    <motor name="y_moment" site="actuation" gear="0 0 0 0 -1 0" ctrlrange="-0.001 0.001"/>
    <motor name="z_moment" site="actuation" gear="0 0 0 0 0 -1" ctrlrange="-0.001 0.001"/>
  </actuator>
</mujoco>
