<!-- Toy plug-in vehicle for tests/test_plugin_vehicle.py: a free-floating disc with one hinge-jointed
     flywheel about its z axis and one motor, zero gravity.  Yaw dynamics: J_b ψ̈ = −τ (reaction torque). -->
<mujoco model="toy">
  <option timestep="0.001" integrator="RK4" gravity="0 0 0"/>
  <worldbody>
    <body name="toy" pos="0 0 0">
      <freejoint name="toy_free"/>
      <geom name="disc" type="cylinder" size="0.3 0.05" mass="10" rgba="0.3 0.5 0.8 1"/>
      <body name="flywheel" pos="0 0 0.1">
        <joint name="spin" type="hinge" axis="0 0 1"/>
        <geom name="rotor" type="cylinder" size="0.1 0.02" mass="1" rgba="0.9 0.6 0.2 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor" joint="spin" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
