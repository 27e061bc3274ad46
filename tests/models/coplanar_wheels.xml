<!--
  A spacecraft whose three wheels all lie in the bus x-y plane (axes x, y and (1, 1, 0)/sqrt(2)), written
  for mjatt's tests: no wheel torque can turn it about z (rank 2), and mjatt refuses it before the run.
-->
<mujoco model="coplanar-wheels">
  <option timestep="0.001" integrator="RK4" gravity="0 0 0"/>
  <default>
    <joint type="hinge"/>
    <general dyntype="filter" dynprm="0.1" ctrlrange="-1 1"/>
  </default>
  <worldbody>
    <body name="bus">
      <freejoint/>
      <inertial pos="0 0 0" mass="100" diaginertia="50 75 100"/>
      <body name="a"><inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 5e-5 5e-5"/><joint name="a" axis="1 0 0"/></body>
      <body name="b"><inertial pos="0 0 0" mass="0.05" diaginertia="5e-5 1e-4 5e-5"/><joint name="b" axis="0 1 0"/></body>
      <body name="c" zaxis="1 1 0"><inertial pos="0 0 0" mass="0.05" diaginertia="5e-5 5e-5 1e-4"/><joint name="c" axis="0 0 1"/></body>
    </body>
  </worldbody>
  <actuator>
    <general name="a" joint="a"/>
    <general name="b" joint="b"/>
    <general name="c" joint="c"/>
  </actuator>
</mujoco>
